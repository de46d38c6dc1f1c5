"""Ingest speed: ADL001DR1.csv (Vicon, 770 frames, 49 markers) -> a clean Demonstration.

Run: ``.venv/bin/python benchmarks/bench_ingest.py [--repeat N]``. Prints the median and best
wall time of the read alone and of the whole ingest (read, Kabsch fit, gaps, filter, trimming,
segments), after one warm-up call (imports). Goal (issue 3): well under a second.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from pipeline.datadir import data_dir
from stages.ingest import ingest, ingest_file, read_recording


def _time(fn, repeat: int) -> list[float]:
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=20)
    ap.add_argument("--file", default=None, help="recording (default: ue_adl/ADL001DR1.csv)")
    args = ap.parse_args()
    path = Path(args.file) if args.file else data_dir() / "ue_adl" / "ADL001DR1.csv"
    if not path.is_file():
        sys.exit(f"bench_ingest: {path} not found (set IMITATE_DATA_DIR)")
    t0 = time.perf_counter()
    demo = ingest_file(path)  # warm-up: imports
    first = time.perf_counter() - t0
    rec = read_recording(path)
    read = _time(lambda: read_recording(path), args.repeat)
    clean = _time(lambda: ingest(rec), args.repeat)
    full = _time(lambda: ingest_file(path), args.repeat)
    n = len(rec.t)
    print(f"bench_ingest: {path.name}: {n} frames, {len(rec.markers)} markers -> "
          f"{demo.n_samples} samples, {len(demo.segments)} segments")
    for name, ts in (("read", read), ("clean-up", clean), ("ingest_file", full)):
        print(f"  {name:12s} median {statistics.median(ts) * 1e3:7.1f} ms   best "
              f"{min(ts) * 1e3:7.1f} ms   ({args.repeat} runs)")
    print(f"  first call (with imports) {first * 1e3:.0f} ms")


if __name__ == "__main__":
    main()
