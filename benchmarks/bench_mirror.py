"""Mirror correction on real data: ue_adl drinking, left arm mirrored onto the right.

For subjects ADL001 and ADL002 (Vicon, 100 Hz; hand clusters RHAN1-4 / LHAN1-4; torso STRN,
RSHO1-4, LSHO1-4), every trial D R 1-5 and D L 1-5 goes through the code users run:
``stages.ingest.ingest_file`` (units, filter, Kabsch hand pose, 3 % speed onset/offset trimming)
then ``stages.mirror.mirror`` (left trials reflected onto the right; all trials in the body
frame). :func:`stages.mirror._symmetry.symmetry_check` then compares every mirrored-left trial
with every right trial against the subject's repetition variability (right vs right, left vs
left), time-normalized between onset and offset or aligned by DTW, for absolute poses and for the
motion since onset. For context it also prints the cross difference without reflection and with
the wrong hand-frame convention (conjugate instead of the z flip of ingest's cluster frames), and
where the sternum lands in the body frame.

Run: ``.venv/bin/python benchmarks/bench_mirror.py`` (data: ``$IMITATE_DATA_DIR`` or
``../shared/data``). Prints a table; the goal is ratio <= 1.
"""

from __future__ import annotations

import sys

import numpy as np

from pipeline.datadir import data_dir
from stages.ingest import ingest_file
from stages.mirror import mirror
from stages.mirror._symmetry import symmetry_check

SUBJECTS = ("ADL001", "ADL002")


def ingested(subject: str, side: str) -> list:
    """The five drinking trials of one arm, as ingest gives them (frame ``capture``)."""
    root = data_dir() / "ue_adl"
    body = {"R": "RHAN", "L": "LHAN"}[side]
    return [ingest_file(root / f"{subject}D{side}{i}.csv", body=body) for i in range(1, 6)]


def _row(label: str, r: dict) -> str:
    c, rr, ll, q = r["cross"], r["right_right"], r["left_left"], r["ratio"]
    return (f"  {label:<22} {c[0] * 1e3:7.1f} {rr[0] * 1e3:7.1f} {ll[0] * 1e3:7.1f} {q[0]:6.2f}"
            f"   {c[1]:6.1f} {rr[1]:6.1f} {ll[1]:6.1f} {q[1]:6.2f}")  # fmt: skip


def main() -> int:
    if not (data_dir() / "ue_adl").is_dir():
        print(f"bench_mirror: skipped, no ue_adl data under {data_dir()}", file=sys.stderr)
        return 0
    print("mirrored-left vs right (cross) beside repetition variability (R-R, L-L); "
          "ratio = cross / mean(R-R, L-L pairs)")  # fmt: skip
    print(f"  {'':<22} {'position (mm)':^30}   {'orientation (deg)':^29}")
    print(f"  {'variant':<22} {'cross':>7} {'R-R':>7} {'L-L':>7} {'ratio':>6}"
          f"   {'cross':>6} {'R-R':>6} {'L-L':>6} {'ratio':>6}")  # fmt: skip
    for subject in SUBJECTS:
        raw_r, raw_l = ingested(subject, "R"), ingested(subject, "L")
        rights = [mirror(d) for d in raw_r]
        lefts = [mirror(d) for d in raw_l]
        print(subject)
        for relative in (False, True):
            for align in ("linear", "dtw"):
                label = ("since onset" if relative else "absolute") + f", {align}"
                print(_row(label, symmetry_check(rights, lefts, relative=relative, align=align)))
        unreflected = [mirror(d, reflect="never") for d in raw_l]
        print(_row("(no reflection)", symmetry_check(rights, unreflected)))
        conj = [mirror(d, hand_flip="conjugate") for d in raw_l]
        print(_row("(conjugate hand flip)", symmetry_check(rights, conj)))
        start_r = np.mean([d.position[0] for d in rights], axis=0) * 1e3
        start_l = np.mean([d.position[0] for d in lefts], axis=0) * 1e3
        print(f"  hand at onset (body frame, mm): right {np.round(start_r).tolist()}, "
              f"mirrored left {np.round(start_l).tolist()}")  # fmt: skip
        strn = [d.markers["STRN"][:, 1].mean() * 1e3 for d in rights + lefts]
        half = [d.markers["LSHO1"][:, 1].mean() * 1e3 for d in rights + lefts]
        print(f"  body frame: STRN y {min(strn):+.1f} .. {max(strn):+.1f} mm over 10 trials; "
              f"LSHO1 y {min(half):.1f} .. {max(half):.1f} mm")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
