"""Writers: Vicon Nexus Trajectories CSV (exactly the UE ADL layout), ground truth, segments.

The Vicon file reproduces ``ue_adl/ADL001DR1.csv`` byte for byte in layout: a UTF-8 BOM,
``Trajectories``, the rate, ``,,Subject:Marker,,,...`` (every third column, with the trailing
comma Nexus writes), ``Frame,Sub Frame,X,Y,Z,...``, ``,,mm,mm,...``, rows ``frame,0,x,y,z,...``
with six decimals and empty cells for gaps, LF line ends and a closing blank line.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np

__all__ = ["format_segments_json", "format_truth_csv", "format_vicon_csv"]

TRUTH_COLUMNS = (
    "frame", "t", "x", "y", "z", "qx", "qy", "qz", "qw", "aperture",
    "bottle_x", "bottle_y", "bottle_z", "bottle_qx", "bottle_qy", "bottle_qz", "bottle_qw",
    "phase",
)  # fmt: skip


def _cells(values: np.ndarray, fmt: str) -> np.ndarray:
    """Formatted cells (T, K) of a float array; NaN -> empty."""
    flat = [("" if v != v else fmt % v) for v in values.ravel().tolist()]
    return np.array(flat, dtype=object).reshape(values.shape)


def format_vicon_csv(
    subject: str, rate: float, names: Sequence[str], markers: dict[str, np.ndarray]
) -> bytes:
    """The bytes of a Vicon Nexus Trajectories CSV (positions in mm)."""
    n = markers[names[0]].shape[0]
    rate_text = f"{rate:g}"
    lines = [
        "\ufeffTrajectories",
        rate_text,
        ",," + "".join(f"{subject}:{m},,," for m in names),
        "Frame,Sub Frame," + ",".join(["X,Y,Z"] * len(names)),
        ",," + ",".join(["mm,mm,mm"] * len(names)),
    ]
    data = np.concatenate([markers[m] for m in names], axis=1)
    cells = _cells(data, "%.6f")
    for k in range(n):
        lines.append(f"{k + 1},0," + ",".join(cells[k]))
    return ("\n".join(lines) + "\n\n").encode("utf-8")


def format_truth_csv(columns: dict[str, np.ndarray], phases: list[str]) -> bytes:
    """Ground truth as a generic CSV (SI units), one row per Vicon frame."""
    n = len(phases)
    out = [",".join(TRUTH_COLUMNS)]
    numeric = [c for c in TRUTH_COLUMNS if c not in ("frame", "phase")]
    cells = {c: _cells(np.asarray(columns[c], dtype=float), "%.9f") for c in numeric}
    for k in range(n):
        row = [str(k + 1)] + [cells[c][k] for c in numeric] + [phases[k]]
        out.append(",".join(row))
    return ("\n".join(out) + "\n").encode("utf-8")


def format_segments_json(segments: list[tuple[str, int, int]]) -> bytes:
    """Segments like vmci's ``*_manually_segmented.json``: start/end as Vicon ``Frame`` numbers."""
    items = [{"start index": a + 1, "end index": b + 1, "label": lab} for lab, a, b in segments]
    return (json.dumps(items) + "\n").encode("utf-8")


def write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename (no partial files)."""
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_bytes(data)
    tmp.replace(path)
