"""What the motion-capture system sees: marker noise and short occlusion gaps."""

from __future__ import annotations

import numpy as np

__all__ = ["GAP_CANDIDATES", "observe"]

#: markers that may be occluded (the moving hand, its fingers, the sternum and the bottle cap),
#: with the arm's side letter left out (R or L is prepended)
GAP_CANDIDATES = ("HAN1", "HAN2", "HAN3", "HAN4", "FTP", "THUM", "FB")


def observe(
    markers: dict[str, np.ndarray],
    rng: np.random.Generator,
    arm: str,
    noise_mm: float = 0.6,
    n_gaps: tuple[int, int] = (2, 4),
    gap_frames: tuple[int, int] = (2, 6),
) -> tuple[dict[str, np.ndarray], list[tuple[str, int, int]]]:
    """Add white Gaussian noise and a few short gaps to noise-free markers.

    Parameters
    ----------
    markers : dict of str to ndarray (T, 3)
        Noise-free positions (mm).
    rng : numpy.random.Generator
    arm : str
        ``"right"`` or ``"left"``: whose hand markers get the gaps.
    noise_mm : float
        Standard deviation per coordinate; the 3-D RMS is ``sqrt(3) * noise_mm`` (1.04 mm for the
        default 0.6 mm: optical systems such as Vicon report about 1 mm).
    n_gaps : (int, int)
        Inclusive range of the number of gaps per file.
    gap_frames : (int, int)
        Inclusive range of missing frames per gap (at 100 Hz: 20-60 ms, below the 0.1 s that
        ingest fills by default).

    Returns
    -------
    observed : dict of str to ndarray (T, 3)
        With NaN rows in the gaps.
    gaps : list of (marker, first missing index, last missing index)
    """
    side = "R" if arm == "right" else "L"
    out = {}
    for name in sorted(markers):  # a fixed order: the same draws whatever the dict order
        pts = markers[name]
        out[name] = pts + rng.normal(scale=noise_mm, size=pts.shape)
    n = next(iter(markers.values())).shape[0]
    candidates = [side + c for c in GAP_CANDIDATES if side + c in out] + [
        c for c in ("STRN", "BTL1") if c in out
    ]
    gaps = []
    for _ in range(int(rng.integers(n_gaps[0], n_gaps[1] + 1))):
        name = candidates[int(rng.integers(len(candidates)))]
        length = int(rng.integers(gap_frames[0], gap_frames[1] + 1))
        first = int(rng.integers(20, max(21, n - 20 - length)))
        out[name][first : first + length] = np.nan
        gaps.append((name, first, first + length - 1))
    return out, gaps
