"""Length units: the factor to metres, and a unit guessed from magnitudes when a file has none.

The guess uses the size of the coordinates: a capture volume is a few metres across, so marker
coordinates in metres stay below about 10, in millimetres they are in the hundreds or thousands.
The median over markers of the largest absolute coordinate above 20 reads as millimetres, else
metres. Centimetres are never guessed (they overlap both): they must come from the header or an
option. The decision is recorded as ``"inferred"``.
"""

from __future__ import annotations

import numpy as np

SCALE = {"m": 1.0, "cm": 0.01, "mm": 0.001}
#: how marker formats (Vicon CSV, TRC, C3D POINT:UNITS) spell a length unit -> its short name
UNIT_NAMES = {"mm": "mm", "cm": "cm", "m": "m", "millimeters": "mm", "meters": "m"}


def to_metres(unit: str) -> float:
    """Factor that converts ``unit`` (``"mm"``, ``"cm"``, ``"m"``) to metres."""
    try:
        return SCALE[unit]
    except KeyError:
        raise ValueError(f"unknown length unit {unit!r} (mm, cm or m)") from None


def infer_units(markers: dict[str, np.ndarray]) -> str:
    """Guess the unit of marker trajectories from their spatial spread.

    Parameters
    ----------
    markers : dict of str to ndarray, shape (T, 3)
        Positions, NaN for gaps.

    Returns
    -------
    str
        ``"mm"`` or ``"m"`` (``"mm"`` when nothing is finite, the motion-capture norm).
    """
    spans = []
    for p in markers.values():
        p = np.asarray(p, dtype=float)
        ok = np.isfinite(p).all(axis=1)
        if ok.sum() >= 2:
            spans.append(float(np.max(np.abs(p[ok]).max(axis=0))))
    if not spans:
        return "mm"
    s = float(np.median(spans))
    return "mm" if s > 20 else "m"
