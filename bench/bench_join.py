"""Agents join at once: seconds until the planner's registry sees them all, over one or two
meshed routers.

`fleet router` processes (with `--routers 2`: router B connects to router A, a mesh; agents are
split between them, the registry's session is on A, so half the fleet reaches it only through
the router-to-router link). This process runs the planner's FleetRegistry. Baseline, in the same
run: one agent in one process, timed the same way (spawn -> the registry has its card). Then
`--agents` agents spread over `--procs` processes (each agent its own zenoh session) are spawned
together. The ratio says how much longer N take than 1, start-up of the processes included.

    .venv/bin/python bench/bench_join.py [--agents 1000 --procs 4 --routers 2]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

from fleetproc import Fleet, free_port, robot  # noqa: E402
from rich.progress import Progress  # noqa: E402

KINDS = ("dog", "car", "drone", "arm")


def routers(fleet: Fleet, count: int) -> list[str]:
    """Router A (fleet.endpoint) and, for count 2, router B meshed with it: their endpoints."""
    fleet.router()
    endpoints = [fleet.endpoint]
    for _ in range(count - 1):
        endpoint = f"tcp/127.0.0.1:{free_port()}"
        fleet.spawn("router-b", "router", "--listen", endpoint, "--connect", fleet.endpoint,
                    role="router").ready()
        endpoints.append(endpoint)
    return endpoints


def spawn(fleet: Fleet, names: list[str], procs: int, endpoints: list[str],
          shared: bool = False) -> None:
    """`procs` agent processes, each on one router (round robin), `names` split among them;
    `shared`: each process's robots share one zenoh session."""
    for p in range(procs):
        group = names[p::procs]
        zenoh = {"connect": [endpoints[p % len(endpoints)]]}
        fleet.agents(*(robot(n, f"position#{i % 8 + 1}", state_period_s=5.0, zenoh=zenoh)
                       for i, n in enumerate(group)), wait=False,
                     extra=("--shared-session",) if shared else ())


def join(fleet: Fleet, registry, names: list[str], procs: int, endpoints: list[str],
         label: str, shared: bool = False) -> float:
    t0 = time.monotonic()
    spawn(fleet, names, procs, endpoints, shared)
    wanted = set(names)
    with Progress(transient=True) as progress:
        task = progress.add_task(label, total=len(names))
        while True:
            seen = len(wanted & registry.robots().keys())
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
    ap.add_argument("--routers", type=int, default=1, choices=(1, 2))
    ap.add_argument("--shared-session", action="store_true",
                    help="each agent process's robots share one session (needed past ~350 "
                    "robots per router: a zenoh router accepts no more client sessions here)")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp, Fleet(Path(tmp)) as fleet:
        endpoints = routers(fleet, args.routers)
        registry = fleet.registry()
        one = join(fleet, registry, ["ro_base1"], 1, endpoints[-1:], "1 agent")
        names = [f"ro_{KINDS[i % 4]}{i}" for i in range(args.agents)]
        many = join(fleet, registry, names, args.procs, endpoints, f"{args.agents} agents",
                    args.shared_session)
        t0 = time.perf_counter()
        cards = registry.cards()
        read_ms = (time.perf_counter() - t0) * 1e3
    where = f"{args.routers} router(s)" + (", shared sessions" if args.shared_session else "")
    print(f"1 agent, 1 process, on the last router       : registry complete after {one:.2f} s")
    print(f"{args.agents} agents, {args.procs} processes, {where}: registry complete after "
          f"{many:.2f} s")
    print(f"ratio {args.agents} agents / 1 agent: {many / one:.2f}x; reading all {len(cards)} "
          f"cards takes {read_ms:.1f} ms")


if __name__ == "__main__":
    main()
