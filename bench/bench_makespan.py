"""Makespan of parallel against sequential dispatch, missions per second, planner memory.

One router; two planners in two namespaces, each with its own copy of the robots (kinematic
driver, durations as in deploy/robots: moves 0.6 s, pick/place 0.4 s, wipe 0.8 s): one runs
`--sequential` (the paper's one step at a time), the other the default parallel mode. The same
missions go to both, one at a time, alternating, so both see the same machine. Makespan is a
mission's first dispatch to its last result (from its events: the solver's one-off import comes
before the first dispatch, replanning during a mission counts). Tasks: the office demo (a
hand-off of the cup to the ground, the cup to the user and the wipe by one arm) and generated
multi-robot tasks (a seeded random site: two tables with an arm each, ground carriers, objects
to move across and within tables, two or three goals a mission).

Then 30 missions submitted at once to a parallel planner over the office fleet with short
durations (0.05 s): missions per second until all ended, and the planner's resident memory
before and after (VmRSS of its process).

    .venv/bin/python bench/bench_makespan.py [--generated 6 --seed 13]
"""

from __future__ import annotations

import argparse
import random
import sys
import tempfile
import time
import uuid
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

import yaml  # noqa: E402
from fleetproc import Fleet, robot, wait_until  # noqa: E402
from rich.progress import Progress  # noqa: E402

from fleet_bus.client import FleetClient  # noqa: E402
from protocol import messages as M  # noqa: E402
from protocol.keys import Keys  # noqa: E402

MOVE = ["moveto(name, position#x)"]
ARM = ["pick(name)", "place(position#x)", "wipe(name)"]
DURATIONS = {"moveto": 0.6, "pick": 0.4, "place": 0.4, "wipe": 0.8}
OFFICE_TASKS = [["obj_cup@position#2"], ["obj_cup@user#1", "wipe:obj_coffee"]]


def office_robots(s: float | None = None) -> list[dict]:
    d = {k: s for k in DURATIONS} if s is not None else DURATIONS
    return [robot("ro_dog1", "position#1", kind="dog", skills=MOVE, workload=3000, durations=d),
            robot("ro_arm1", "position#3", kind="arm", skills=ARM, durations=d),
            robot("ro_drone1", "position#2", kind="drone", skills=MOVE, workload=500,
                  durations=d)]


def generated(rng: random.Random, count: int) -> tuple[dict, list[dict], list[list[str]]]:
    """A site with two tables (an arm on each), a ground with two carriers, four objects; and
    `count` missions of 2-3 goals moving objects across or along the tables."""
    tables = {"ws_table_a": [f"position#{i}" for i in range(5, 9)],
              "ws_table_b": [f"position#{i}" for i in range(9, 13)]}
    site = {"name": "generated", "workspaces": [
        {"name": "ws_ground", "positions": [f"position#{i}" for i in range(1, 5)]},
        *({"name": n, "positions": ps} for n, ps in tables.items())], "objects": [
        {"name": f"obj_{n}", "position": p, "weight": 100} for n, p in
        (("box_a", "position#5"), ("cup_a", "position#6"), ("box_b", "position#9"),
         ("cup_b", "position#10"))]}
    robots = [robot("ro_arma", "position#7", kind="arm", skills=ARM, durations=DURATIONS),
              robot("ro_armb", "position#11", kind="arm", skills=ARM, durations=DURATIONS),
              robot("ro_dog1", "position#1", kind="dog", skills=MOVE, workload=3000,
                    durations=DURATIONS),
              robot("ro_dog2", "position#2", kind="dog", skills=MOVE, workload=3000,
                    durations=DURATIONS)]
    positions = [p for ps in tables.values() for p in ps] + ["position#3", "position#4"]
    tasks = []
    for _ in range(count):
        objects = rng.sample([o["name"] for o in site["objects"]], rng.choice((2, 3)))
        tasks.append([f"{o}@{rng.choice(positions)}" for o in objects])
    return site, robots, tasks


def start(fleet: Fleet, site: Path, robots: list[dict], *planner_args: str):
    namespace = f"bench/{uuid.uuid4().hex[:8]}"
    planner = fleet.spawn("planner", "planner", "--site", str(site), "--connect", fleet.endpoint,
                          "--namespace", namespace, "--no-warm-up", *planner_args,
                          role="planner").ready()
    fleet.agents(*robots, namespace=namespace)
    assert planner.wait_log(f"{robots[-1]['name']} joined", 30), planner.log()[-2000:]
    return planner, FleetClient(fleet.session(), Keys(namespace), timeout_s=10.0)


def run(client: FleetClient, goals: list[str], timeout: float = 120) -> M.MissionStatus:
    mid = client.submit(M.MissionRequest(goals=[M.GoalSpec.parse(g) for g in goals])).mission_id
    got: list[M.MissionStatus] = []
    assert wait_until(lambda: got.append(client.status(mid, with_events=True)) or
                      got[-1].state.finished, timeout, step=0.05), got[-1]
    return got[-1]


def makespan(status: M.MissionStatus) -> float:
    sent = [e.stamp for e in status.events if isinstance(e.event, M.Dispatched)]
    back = [e.stamp for e in status.events if isinstance(e.event, M.Result)]
    return max(back) - min(sent) if sent and back else 0.0


def overlapped(status: M.MissionStatus) -> bool:
    """Two robots ran steps at the same time in this mission."""
    start = {e.event.step: e.stamp for e in status.events if isinstance(e.event, M.Dispatched)}
    robot = {e.event.step: e.event.call.robot for e in status.events
             if isinstance(e.event, M.Dispatched)}
    spans = [(robot[e.event.step], start[e.event.step], e.stamp) for e in status.events
             if isinstance(e.event, M.Result) and e.event.step in start]
    return any(r1 != r2 and a0 < b1 and b0 < a1 for r1, a0, a1 in spans for r2, b0, b1 in spans)


def compare(fleet: Fleet, site: Path, robots: list[dict], tasks: list[list[str]],
            label: str) -> list[tuple[float, float, bool]]:
    _, seq = start(fleet, site, robots, "--sequential")
    _, par = start(fleet, site, robots)
    out = []  # each planner keeps its own world: the same missions in the same order
    with Progress(transient=True) as progress:
        bar = progress.add_task(label, total=len(tasks))
        for goals in tasks:
            a, b = run(seq, goals), run(par, goals)
            if a.state == b.state == M.MissionState.SUCCEEDED:
                out.append((makespan(a), makespan(b), overlapped(b)))
            else:
                print(f"  {goals}: sequential {a.state} ({a.reason}), parallel {b.state} "
                      f"({b.reason}): left out")
            progress.advance(bar)
    return out


def rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return 0.0


def throughput(fleet: Fleet, site: Path, count: int = 30) -> tuple[float, float, float, int]:
    planner, client = start(fleet, site, office_robots(0.05))
    run(client, ["obj_coffee@position#6"])  # warm-up: the solver's one-off import
    before = rss_mb(planner.popen.pid)
    goals = ["obj_cup@position#6", "obj_cup@position#3", "obj_coffee@position#5",
             "obj_cup@position#2", "wipe:obj_coffee", "obj_coffee@position#4"]
    t0 = time.monotonic()
    ids = [client.submit(M.MissionRequest(goals=[M.GoalSpec.parse(goals[i % len(goals)])]))
           .mission_id for i in range(count)]
    assert wait_until(lambda: all(client.status(i).state.finished for i in ids), 300, step=0.1)
    elapsed = time.monotonic() - t0
    ok = sum(client.status(i).state == M.MissionState.SUCCEEDED for i in ids)
    return count / elapsed, before, rss_mb(planner.popen.pid), ok


def summary(label: str, runs: list[tuple[float, float, bool]]) -> None:
    for which, chosen in (("all", runs), ("where robots overlapped", [r for r in runs if r[2]])):
        if not chosen:
            continue
        seq, par = sum(r[0] for r in chosen), sum(r[1] for r in chosen)
        worst = max((b / a for a, b, _ in chosen if a), default=0.0)
        print(f"{label}, {which}: {len(chosen)} missions, makespan sequential {seq:.2f} s, "
              f"parallel {par:.2f} s: parallel/sequential {par / seq:.2f}x "
              f"({100 * (1 - par / seq):.0f}% shorter); worst single mission {worst:.2f}x")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--generated", type=int, default=6)
    ap.add_argument("--seed", type=int, default=13)
    args = ap.parse_args()
    site, robots, tasks = generated(random.Random(args.seed), args.generated)
    with tempfile.TemporaryDirectory() as tmp, Fleet(Path(tmp)) as fleet:
        fleet.router()
        office = ROOT / "deploy" / "sites" / "office.yaml"
        demo = compare(fleet, office, office_robots(), OFFICE_TASKS, "office demo")
        gen_site = Path(tmp) / "generated.yaml"
        gen_site.write_text(yaml.safe_dump(site))
        gen = compare(fleet, gen_site, robots, tasks, "generated tasks")
        rate, before, after, ok = throughput(fleet, office)
    for (a, b, _), goals in zip(demo, OFFICE_TASKS, strict=False):
        print(f"  office {goals}: sequential {a:.2f} s, parallel {b:.2f} s ({b / a:.2f}x)")
    summary("office demo", demo)
    summary(f"generated (seed {args.seed})", gen)
    print(f"30 missions submitted at once (office, 0.05 s skills, 4 at a time): {rate:.2f} "
          f"missions/s, {ok}/30 succeeded; planner RSS {before:.0f} MB before, {after:.0f} MB "
          f"after ({after / before:.2f}x)")


if __name__ == "__main__":
    main()
