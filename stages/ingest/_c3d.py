"""C3D (www.c3d.org) marker data, read with ezc3d (Michaud & Begon 2021, JOSS 6(58):2911).

3D points come from ``data/points`` (4 x markers x frames), labels from ``POINT:LABELS`` (plus
``LABELS2``... for more than 255 points), the unit from ``POINT:UNITS``, the rate from
``POINT:RATE``. A point whose residual is negative (the C3D convention for "not seen") or that is
NaN is a gap. A file without ``POINT:UNITS`` gets its unit inferred from the magnitudes.
"""

from __future__ import annotations

import os

import numpy as np

from stages.errors import InputError
from stages.ingest._checks import check_frames, unique_marker_names
from stages.ingest._raw import MarkerRecording

FORMAT = "c3d"
_UNITS = {"mm": "mm", "cm": "cm", "m": "m", "millimeters": "mm", "meters": "m"}


def sniff_c3d(head: bytes) -> bool:
    """True when ``head`` starts like a C3D file: byte 2 is the key 0x50 (C3D manual, sec. 2)."""
    return len(head) >= 512 and head[1] == 0x50 and 1 <= head[0] <= 127


def _value(group: dict, key: str) -> object:
    entry = group.get(key)
    return None if entry is None else entry.get("value")


def read_c3d(path: str | os.PathLike[str]) -> MarkerRecording:
    """Read the 3D points of a C3D file.

    Raises
    ------
    InputError
        Not a C3D file, ezc3d cannot parse it, no points, bad rate or unit.
    """
    try:
        head = open(path, "rb").read(512)
    except FileNotFoundError:
        raise InputError(path, "no such file") from None
    except IsADirectoryError:
        raise InputError(path, "is a directory, not a file") from None
    except OSError as e:
        raise InputError(path, f"cannot read: {e.strerror}") from None
    if not head:
        raise InputError(path, "empty file")
    if not sniff_c3d(head):
        raise InputError(path, "not a C3D file (no 0x50 key in the first block)")
    import ezc3d

    try:
        c = ezc3d.c3d(os.fspath(path), extract_forceplat_data=False)
        points = np.asarray(c["data"]["points"], dtype=float)
        residuals = np.asarray(c["data"]["meta_points"]["residuals"], dtype=float)
        params = c["parameters"]
        point = params["POINT"]
        labels = list(_value(point, "LABELS") or [])
        for extra in ("LABELS2", "LABELS3", "LABELS4"):
            labels += list(_value(point, extra) or [])
        rate_v = _value(point, "RATE")
        units_v = _value(point, "UNITS")
        first = int(c["header"]["points"]["first_frame"])
    except (RuntimeError, ValueError, KeyError, IndexError, TypeError, OSError, MemoryError) as e:
        msg = str(e).splitlines()[0][:80] if str(e) else type(e).__name__
        raise InputError(path, f"not a readable C3D file: {msg}") from None
    if points.ndim != 3 or points.shape[0] < 3 or points.shape[1] == 0 or points.shape[2] == 0:
        raise InputError(path, "C3D file has no 3D points")
    n = points.shape[1]
    if len(labels) < n:
        labels += [f"point{k + 1}" for k in range(len(labels), n)]
    names = unique_marker_names(path, [str(s) for s in labels[:n]])
    try:
        rate = float(np.asarray(rate_v, dtype=float).ravel()[0])
    except (TypeError, ValueError, IndexError):
        raise InputError(path, "POINT:RATE missing or not a number") from None
    if not np.isfinite(rate) or rate <= 0:
        raise InputError(path, f"POINT:RATE must be positive, got {rate}")
    units, source = None, "header"
    if units_v:
        u = str(list(units_v)[0]).strip().lower()
        if u not in _UNITS:
            raise InputError(path, f"POINT:UNITS {u!r} is not a length unit (mm, cm, m)")
        units = _UNITS[u]
    xyz = points[:3].transpose(1, 2, 0).copy()  # (markers, frames, 3)
    if residuals.shape == (1, n, points.shape[2]):
        xyz[residuals[0] < 0] = np.nan
    xyz[~np.isfinite(xyz).all(axis=2)] = np.nan
    markers = {name: xyz[k] for k, name in enumerate(names)}
    warnings: list[str] = []
    if units is None:
        from stages.ingest._units import infer_units

        units, source = infer_units(markers), "inferred"
        warnings.append(f"no POINT:UNITS: length unit inferred as {units!r} from the magnitudes")
    frames = check_frames(path, first + np.arange(points.shape[2]))
    t = (frames - frames[0]) / rate
    return MarkerRecording(
        path=os.fspath(path),
        t=t,
        frames=frames,
        markers=markers,
        units=units,
        units_source=source,
        rate=rate,
        start_time_ns=0,
        warnings=warnings,
        info={"format": FORMAT, "rate_hz": rate, "first_frame": int(frames[0]),
              "reader": f"ezc3d {getattr(ezc3d, '__version__', '')}".strip()},
    )
