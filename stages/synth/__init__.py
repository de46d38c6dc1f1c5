"""Synthetic grasp-and-lift demonstrations in a real recording format, with ground truth.

``imitate synth OUTDIR`` (and ``make demo``) write, for every bottle position and each arm, a Vicon
Nexus Trajectories CSV in the layout of the UE ADL recordings (``ue_adl/ADL001DR1.csv``) with:

- a 4-marker hand cluster (``RHAN1-4`` / ``LHAN1-4``), index tip ``*FTP``, thumb tip ``*THUM``
  and thumb base ``*FB`` on both hands (the other hand rests on the table),
- torso markers ``STRN``, ``RSHO1-4``, ``LSHO1-4`` (symmetric about the sagittal plane x = 0),
- three bottle markers ``BTL1-3`` (cap centre and two on its shoulder: a full object pose);

minimum-jerk reach -> grasp -> lift (by 0.12-0.17 m, or by the height a position gives) -> hold
(see :mod:`stages.synth._demo`), physiological tremor,
marker noise of about 1 mm RMS, two to four gaps of 20-60 ms. A left-arm file is the mirror image
(x -> -x) of a right-arm motion drawn for the mirrored bottle position with its own random draws.
Alongside each ``<name>.csv``:

- ``<name>_truth.csv``: per frame ``frame, t`` (s), the hand pose ``x, y, z`` (m, the cluster
  centroid) and ``qx, qy, qz, qw`` (hand frame: y along the fingers, z dorsal, x = y x z, which
  points laterally for the right hand and medially for the left: the mirror image of a
  right-handed frame, ``M R M``, is right-handed again), the
  ``aperture`` (m), the bottle pose and the ``phase`` label; a generic CSV that
  :func:`stages.ingest._csv.read_csv` reads;
- ``<name>_manually_segmented.json``: the true phases (reach, grasp, lift, hold) in the format
  and under the name of vmci's label files (``start index``, ``end index`` = Vicon ``Frame``
  numbers, ``label``), so that ``imitate ingest --segments auto`` picks them up as it does for
  the real labelled recordings;

and ``synth_manifest.json`` listing every demonstration with its arm, bottle position and lift
(m).
Everything is a function of the seed (``numpy.random.default_rng([seed, i, a])`` for bottle
position i and arm a): the same seed gives byte-identical files.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from imitate.stages.errors import InputError
from imitate.stages.synth._demo import SynthDemo, make_demo, mirror_demo
from imitate.stages.synth._observe import observe
from imitate.stages.synth._write import (
    format_segments_json,
    format_truth_csv,
    format_vicon_csv,
    write_bytes,
)

__all__ = [
    "DEFAULT_POSITIONS",
    "LIFT_RANGE",
    "MARKER_ORDER",
    "SUBJECT",
    "SynthDemo",
    "SynthFile",
    "make_demo",
    "mirror_demo",
    "synthesize",
    "write_synthetic",
]

#: bottle positions (m, capture frame, right arm; mirrored in x for the left arm), each with
#: how far the person lifts the bottle (m) where it is given (else drawn in 0.12-0.17 m): at the
#: third position the person lifts less (8 cm), at the fifth more (26 cm), so that a robot that
#: imitates the person lifts less and more there too (``data/demo.toml``)
DEFAULT_POSITIONS: tuple[tuple[float, ...], ...] = (
    (0.20, 0.25),
    (0.10, 0.30),
    (0.30, 0.32, 0.08),
    (0.20, 0.40),
    (0.06, 0.26, 0.26),
)
#: the lift heights a position may ask for (m)
LIFT_RANGE = (0.03, 0.40)
SUBJECT = "SYN001"
#: column order of the Vicon file (as in the UE ADL files: right side, left side, trunk, extras)
MARKER_ORDER = (
    "RSHO1", "RSHO2", "RSHO3", "RSHO4", "RHAN1", "RHAN2", "RHAN3", "RHAN4", "RFTP",
    "LSHO1", "LSHO2", "LSHO3", "LSHO4", "LHAN1", "LHAN2", "LHAN3", "LHAN4", "LFTP",
    "STRN", "RFB", "RTHUM", "LFB", "LTHUM", "BTL1", "BTL2", "BTL3",
)  # fmt: skip


@dataclass(frozen=True)
class SynthFile:
    """One written demonstration: its name, arm, bottle position (m) and gaps."""

    name: str
    arm: str
    bottle: tuple[float, float, float]
    frames: int
    duration: float
    gaps: tuple[tuple[str, int, int], ...]
    segments: tuple[tuple[str, int, int], ...]
    lift: tuple[float, float, float] = (0.0, 0.0, 0.0)  # the lift's displacement (m)


def synthesize(
    seed: int = 0,
    positions: Sequence[tuple[float, ...]] = DEFAULT_POSITIONS,
    arms: Sequence[str] = ("right", "left"),
    rate: float = 100.0,
    noise_mm: float = 0.6,
) -> list[tuple[str, SynthDemo, dict[str, np.ndarray], list[tuple[str, int, int]]]]:
    """The demonstrations in memory: (name, truth, observed markers in mm, gaps) for each.

    Demonstration k (position index i, arm a) uses ``default_rng([seed, i, a])``; the left-arm
    motion is the mirror of the right-arm motion at the mirrored position with its own draws.
    A position is ``(x, y)`` or ``(x, y, lift)`` (m): the lift height, in :data:`LIFT_RANGE`.
    """
    if not positions:
        raise InputError(None, "synth: no bottle positions")
    for a in arms:
        if a not in ("right", "left"):
            raise InputError(None, f"synth: arm must be 'right' or 'left', not {a!r}")
    if not (np.isfinite(rate) and 20 <= rate <= 1000):
        raise InputError(None, f"synth: rate must be 20-1000 Hz, not {rate!r}")
    out = []
    for i, pos in enumerate(positions):
        if len(pos) not in (2, 3):
            raise InputError(None, f"synth: a position is X,Y or X,Y,LIFT (m), not {pos!r}")
        x, y = pos[0], pos[1]
        if not (np.isfinite(x) and np.isfinite(y) and 0.05 <= np.hypot(x - 0.2, y) <= 0.6):
            raise InputError(
                None, f"synth: bottle position {x:g},{y:g} m is not 0.05-0.6 m from the rest hand"
            )
        lift = None if len(pos) == 2 else float(pos[2])
        if lift is not None and not (np.isfinite(lift) and
                                     LIFT_RANGE[0] <= lift <= LIFT_RANGE[1]):
            raise InputError(None, f"synth: lift {lift:g} m at {x:g},{y:g} is not "
                                   f"{LIFT_RANGE[0]:g}-{LIFT_RANGE[1]:g} m")
        for a_index, arm in enumerate(("right", "left")):
            if arm not in arms:
                continue
            rng = np.random.default_rng([seed, i, a_index])
            demo = make_demo((1000.0 * x, 1000.0 * y), rng, rate=rate,
                             lift_height=None if lift is None else 1000.0 * lift)
            if arm == "left":
                demo = mirror_demo(demo)
            observed, gaps = observe(demo.markers, rng, arm, noise_mm=noise_mm)
            out.append((f"synth_{arm}_{i + 1:02d}", demo, observed, gaps))
    return out


def _truth_columns(demo: SynthDemo) -> dict[str, np.ndarray]:
    cols = {"t": demo.t, "aperture": demo.aperture / 1000.0}
    for k, c in enumerate("xyz"):
        cols[c] = demo.hand_position[:, k] / 1000.0
        cols[f"bottle_{c}"] = demo.bottle_position[:, k] / 1000.0
    for k, c in enumerate(("qx", "qy", "qz", "qw")):
        cols[c] = demo.hand_orientation[:, k]
        cols[f"bottle_{c}"] = demo.bottle_orientation[:, k]
    return cols


def _phases(demo: SynthDemo) -> list[str]:
    labels = ["rest"] * demo.t.size
    for label, a, b in demo.segments:
        for k in range(a, b + 1):
            labels[k] = label
    return labels


def write_synthetic(
    outdir: str | os.PathLike[str],
    seed: int = 0,
    positions: Sequence[tuple[float, ...]] = DEFAULT_POSITIONS,
    arms: Sequence[str] = ("right", "left"),
    rate: float = 100.0,
    noise_mm: float = 0.6,
) -> list[SynthFile]:
    """Write the demonstrations, their ground truth and the manifest into ``outdir``.

    Returns
    -------
    list of SynthFile
    """
    out = Path(outdir)
    if out.exists() and not out.is_dir():
        raise InputError(os.fspath(outdir), "exists and is not a directory")
    demos = list(synthesize(seed, positions, arms, rate, noise_mm))  # bad arguments: no folder
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, demo, observed, gaps in demos:
        write_bytes(out / f"{name}.csv", format_vicon_csv(SUBJECT, rate, MARKER_ORDER, observed))
        write_bytes(
            out / f"{name}_truth.csv", format_truth_csv(_truth_columns(demo), _phases(demo))
        )
        write_bytes(out / f"{name}_manually_segmented.json", format_segments_json(demo.segments))
        bottle = tuple(round(float(v) / 1000.0, 6) for v in demo.bottle)
        written.append(
            SynthFile(
                name=name,
                arm=demo.arm,
                bottle=bottle,  # type: ignore[arg-type]
                frames=int(demo.t.size),
                duration=float(demo.t[-1]),
                gaps=tuple(gaps),
                segments=tuple(demo.segments),
                lift=tuple(round(float(v) / 1000.0, 6) for v in demo.lift),  # type: ignore[arg-type]
            )
        )
    manifest = {
        "generator": "imitate synth",
        "seed": seed,
        "rate_hz": rate,
        "noise_mm_per_axis": noise_mm,
        "subject": SUBJECT,
        "units": "file: mm; truth and manifest: m, s",
        "demos": [
            {
                "name": f.name,
                "file": f"{f.name}.csv",
                "truth": f"{f.name}_truth.csv",
                "segments": f"{f.name}_manually_segmented.json",
                "arm": f.arm,
                "bottle": list(f.bottle),
                "lift_m": list(f.lift),
                "frames": f.frames,
                "duration_s": round(f.duration, 6),
                "gaps": [
                    {"marker": m, "first_frame": a + 1, "last_frame": b + 1} for m, a, b in f.gaps
                ],
            }
            for f in written
        ],
    }
    text = json.dumps(manifest, indent=1, sort_keys=True) + "\n"
    write_bytes(out / "synth_manifest.json", text.encode("utf-8"))
    return written
