"""The symbolic planner on generated MultiPlan+ tasks with known goals, against a baseline engine.

Tasks come from the project's generator (fleet_lab.datagen, the same as `fleet data
generate`); each record's goal is what its verified reference plan reaches (evaluation.diagnose:
final placements, object skills, or the impractical signal). By default only MultiPlan+-sized
tasks are kept (at most 10 positions, 4 robots, 3 objects); `--all-sizes` keeps every one.

Each task runs as a mission through the planning loop with the in-process executor. Printed:
goal-condition success, invalid steps (proposals the loop rejected), impractical-signal accuracy
per type, false signals on practical tasks, planning time percentiles (the planner call: compile
+ Fast Downward, its processes included; and the whole mission: grounding, feasibility, planning,
stepping), plan length against the reference. The baseline is the same pipeline with the
satisficing engine (LAMA-first) in the same process; the ratios are default / baseline.

    .venv/bin/python bench/bench_symbolic.py [--tasks 200] [--seed 0] [--all-sizes] [--no-baseline]
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT)]

from rich.progress import track  # noqa: E402

from fleet_lab.datagen.generate import Config, generate  # noqa: E402
from fleet_lab.evaluation.diagnose import at_goal, reference_goal  # noqa: E402
from fleet_lab.multiplan import Record, record_from_dict  # noqa: E402
from fleet_planner.loop import InProcessExecutor, Mission, PlanningLoop  # noqa: E402
from fleet_planner.symbolic.backend import SymbolicBackend  # noqa: E402
from fleet_planner.symbolic.embeddings import default_embedder  # noqa: E402
from fleet_planner.symbolic.solve import OPTIMAL, SATISFICING  # noqa: E402
from fleet_planner.world import WorldState  # noqa: E402

SIGNALS = ("LoAError", "LoSError", "LoLError", "LoOError")


@dataclass
class Outcome:
    record_id: str
    expected: str | None  # the reference's impractical signal, or None
    got: str | None
    success: bool
    invalid: int
    steps: int
    ref_steps: int
    plan_ms: float | None  # the first planner call (compile + FD), None when none was needed
    plan_cpu_ms: float | None  # its CPU time, FD's processes included (load-independent)
    mission_ms: float
    ground_ms: float


def multiplan_sized(record: Record) -> bool:
    positions = sum(len(w.positions) for w in record.site.workspaces)
    return positions <= 10 and len(record.robots) <= 4 and len(record.site.objects) <= 3


def tasks(n: int, seed: int, all_sizes: bool) -> list[Record]:
    out: list[Record] = []
    for data in generate(Config(tasks=n * 6, seed=seed)):
        record = record_from_dict(data)
        if all_sizes or multiplan_sized(record):
            out.append(record)
        if len(out) == n:
            break
    return out


def run_one(record: Record, engine: str) -> Outcome:
    state = WorldState.build(record.site, record.robots)
    goal = reference_goal(state, record.plan)
    backend = SymbolicBackend(engine=engine)
    loop = PlanningLoop(backend, InProcessExecutor(), record.site, lambda: record.robots)
    t0 = time.perf_counter()
    result = loop.run(Mission(record.task))
    mission_ms = (time.perf_counter() - t0) * 1e3
    got = result.signal if result.signal != "endPlanning" else None
    success = got == goal.signal if goal.signal else (got is None and at_goal(result.final, goal))
    invalid = sum(a.code is not None for s in result.steps for a in s.attempts)
    invalid += sum(s.result is not None and not s.result.ok for s in result.steps)
    first = backend.stats[0] if backend.stats else None
    return Outcome(record.id, goal.signal, got, success, invalid, len(result.executed()), goal.steps,
                   first.total_ms if first else None, first.cpu_ms if first else None, mission_ms,
                   backend.grounding.ms if backend.grounding else 0.0)


def pct(values: list[float], q: float) -> float:
    if not values:
        return float("nan")
    values = sorted(values)
    return values[min(len(values) - 1, round(q / 100 * (len(values) - 1)))]


def report(label: str, outs: list[Outcome]) -> dict[str, float]:
    n = len(outs)
    practical = [o for o in outs if o.expected is None]
    plan = [o.plan_ms for o in outs if o.plan_ms is not None]
    cpu = [o.plan_cpu_ms for o in outs if o.plan_cpu_ms is not None]
    mission = [o.mission_ms for o in outs]
    solved = [o for o in practical if o.success]
    length = sum(o.steps for o in solved) / max(1, sum(o.ref_steps for o in solved))
    print(f"\n== {label}: {n} tasks ({len(practical)} practical, {n - len(practical)} impractical)")
    print(f"goal-condition success   {sum(o.success for o in outs) / n:7.1%}  "
          f"(practical {len(solved)}/{len(practical)})")
    print(f"invalid steps            {sum(o.invalid for o in outs):7d}  "
          f"(of {sum(o.steps for o in outs)} executed)")
    for sig in SIGNALS:
        cases = [o for o in outs if o.expected == sig]
        false = sum(o.got == sig and o.expected != sig for o in outs)
        if cases:
            print(f"{sig:<10} accuracy     {sum(o.got == sig for o in cases) / len(cases):7.1%}  "
                  f"({sum(o.got == sig for o in cases)}/{len(cases)}; given wrongly {false})")
    print(f"signal on practical      {sum(o.got is not None for o in practical):7d}")
    print(f"planner call ms          p50 {pct(plan, 50):6.0f}  p90 {pct(plan, 90):6.0f}  "
          f"p99 {pct(plan, 99):6.0f}  (n={len(plan)})")
    print(f"planner call CPU ms      p50 {pct(cpu, 50):6.0f}  p90 {pct(cpu, 90):6.0f}  "
          f"p99 {pct(cpu, 99):6.0f}  (this process + Fast Downward's)")
    print(f"whole mission ms         p50 {pct(mission, 50):6.0f}  p90 {pct(mission, 90):6.0f}  "
          f"p99 {pct(mission, 99):6.0f}")
    print(f"grounding ms             p50 {pct([o.ground_ms for o in outs], 50):6.1f}")
    print(f"plan length / reference  {length:7.2f}  (solved practical tasks)")
    return {"p50": pct(plan, 50), "length": length, "success": sum(o.success for o in outs) / n}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tasks", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--all-sizes", action="store_true", help="keep tasks larger than MultiPlan+'s")
    ap.add_argument("--no-baseline", action="store_true", help="skip the LAMA-first baseline run")
    ap.add_argument("--failures", action="store_true", help="list the tasks that failed")
    args = ap.parse_args()
    records = tasks(args.tasks, args.seed, args.all_sizes)
    t0 = time.perf_counter()
    default_embedder().similarity(["warm up"], ["the model"])  # load once, outside the timings
    print(f"MiniLM loaded in {time.perf_counter() - t0:.1f} s; {len(records)} tasks, seed {args.seed}")
    run_one(records[0], OPTIMAL)  # first call pays unified-planning's import
    main_outs = [run_one(r, OPTIMAL) for r in track(records, description=f"symbolic ({OPTIMAL})")]
    ours = report(f"symbolic, {OPTIMAL}", main_outs)
    if args.failures:
        for o in (o for o in main_outs if not o.success or o.invalid):
            print(f"  failed {o.record_id}: expected {o.expected}, got {o.got}, invalid {o.invalid}")
    if args.no_baseline:
        return
    base_outs = [run_one(r, SATISFICING) for r in track(records, description=f"baseline ({SATISFICING})")]
    base = report(f"baseline, {SATISFICING}", base_outs)
    success = ours["success"] / max(base["success"], 1e-9)
    print(f"\nratio default/baseline: planner p50 {ours['p50'] / base['p50']:.2f}x, plan length "
          f"{ours['length'] / base['length']:.2f}x, success {success:.2f}x")
    ids = Counter(o.expected or "practical" for o in main_outs)
    print("task mix:", dict(ids))


if __name__ == "__main__":
    main()
