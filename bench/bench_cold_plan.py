"""Cold `fleet plan --record` against `fleet validate` on the same record, in the same run.

Each command runs as a fresh process (nothing warm), `--repeat` times; printed: the median wall
time of each and their ratio. `fleet validate` loads the record and checks its plan with the
world model (no sentence model, no planner), so the ratio is what grounding and planning add.
The issue's target: a cold `fleet plan --record` under 2 s.

    .venv/bin/python bench/bench_cold_plan.py [--record fleet_lab/data/human/dev.jsonl:2] [--repeat 3]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def timed(args: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "fleet_cli", *args], cwd=ROOT, capture_output=True,
                   timeout=600, check=False)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--record", default="fleet_lab/data/human/dev.jsonl:2")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    path, _, index = args.record.rpartition(":")
    line = (ROOT / path).read_text(encoding="utf-8").splitlines()[int(index) - 1]
    with tempfile.TemporaryDirectory() as tmp:
        one = Path(tmp) / "one.jsonl"
        one.write_text(line + "\n", encoding="utf-8")
        plan = [timed(["plan", "--record", args.record, "--json"]) for _ in range(args.repeat)]
        validate = [timed(["validate", str(one)]) for _ in range(args.repeat)]
    p, v = statistics.median(plan), statistics.median(validate)
    print(f"cold fleet plan --record {args.record}: {p:.2f} s (median of {args.repeat}); "
          f"fleet validate on the same record: {v:.2f} s; ratio {p / v:.1f}x")


if __name__ == "__main__":
    main()
