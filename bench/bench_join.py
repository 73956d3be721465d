"""200 agents in a few processes join at once: seconds until the registry sees them all.

A `fleet router` process; this process runs the planner's FleetRegistry. Baseline, in the same
run: one agent in one process, timed the same way (spawn -> the registry has its card). Then
`--agents` agents spread over `--procs` processes (each agent its own zenoh session) are spawned
together. The ratio says how much longer 200 take than 1, start-up of the processes included.

    .venv/bin/python bench/bench_join.py [--agents 200 --procs 4]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

from fleetproc import Fleet, robot  # noqa: E402
from rich.progress import Progress  # noqa: E402

KINDS = ("dog", "car", "drone", "arm")


def join(fleet: Fleet, registry, names: list[str], procs: int, label: str) -> float:
    groups = [names[i::procs] for i in range(procs)]
    t0 = time.monotonic()
    for group in groups:
        fleet.agents(*(robot(n, f"position#{i + 1}", state_period_s=2.0)
                       for i, n in enumerate(group)), wait=False)
    with Progress(transient=True) as progress:
        task = progress.add_task(label, total=len(names))
        while True:
            seen = sum(1 for n in registry.robots() if n in names)
            progress.update(task, completed=seen)
            if seen == len(names):
                return time.monotonic() - t0
            if time.monotonic() - t0 > 300:
                raise SystemExit(f"{label}: only {seen}/{len(names)} joined in 300 s")
            time.sleep(0.02)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--agents", type=int, default=200)
    ap.add_argument("--procs", type=int, default=4)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp, Fleet(Path(tmp)) as fleet:
        fleet.router()
        registry = fleet.registry()
        one = join(fleet, registry, ["ro_base1"], 1, "1 agent")
        names = [f"ro_{KINDS[i % 4]}{i}" for i in range(args.agents)]
        many = join(fleet, registry, names, args.procs, f"{args.agents} agents")
    print(f"1 agent, 1 process        : registry complete after {one:.2f} s")
    print(f"{args.agents} agents, {args.procs} processes : registry complete after {many:.2f} s")
    print(f"ratio {args.agents} agents / 1 agent: {many / one:.2f}x")


if __name__ == "__main__":
    main()
