"""Scoring speed of `fleet eval` on one core: 20,000 generated records, a noisy predictions file.

Prints records per second for loading the references alone (the baseline: JSON + pydantic
validation, which any evaluation pays) and for the whole scoring path of
`fleet eval DATA --predictions P` without the terminal: load references and predictions, run
the reference and the prediction through the world model, metrics, rubric judge, one JSON line
per sample written and flushed. The target is 20,000 records in under 20 s.

    .venv/bin/python bench/bench_eval.py [--records 20000] [--seed 0]
"""

from __future__ import annotations

import argparse
import json
import os
import random
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from fleet_lab.datagen.generate import Config, generate  # noqa: E402
from fleet_lab.evaluation.judge import RubricJudge  # noqa: E402
from fleet_lab.evaluation.predictions import read_predictions  # noqa: E402
from fleet_lab.evaluation.runner import (  # noqa: E402
    Options,
    Planner,
    RunDir,
    evaluate_planner,
    quiet_gc,
    settle,
)
from fleet_lab.evaluation.scoring import prepare  # noqa: E402
from fleet_lab.multiplan import load  # noqa: E402

BUDGET_S = 20.0


def noisy(plan: list[str], rng: random.Random) -> list[str]:
    """A planner that is right about half the time and wrong in every MRED way otherwise."""
    plan = list(plan)
    x = rng.random()
    if x < 0.1 and plan:
        plan = plan[:-1]
    elif x < 0.2 and len(plan) > 1:
        plan[0], plan[1] = plan[1], plan[0]
    elif x < 0.3:
        plan = ["LoAError()"]
    elif x < 0.4 and plan:
        plan[0] = plan[0].replace("ro_", "ro_x", 1)
    elif x < 0.5:
        plan = [*plan, "ro_ghost.pick(obj_nothing)", "this is not an action"]
    return [*plan, "endPlanning()"]


def make_files(folder: Path, records: int, seed: int) -> tuple[Path, Path]:
    data, preds = folder / "data.jsonl", folder / "pred.jsonl"
    rng = random.Random(seed)
    with data.open("w") as fd, preds.open("w") as fp:
        for rec in generate(Config(tasks=records, seed=seed)):
            fd.write(json.dumps(rec) + "\n")
            fp.write(json.dumps({"id": rec["id"], "plan": noisy(rec["Planning"], rng)}) + "\n")
    return data, preds


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--records", type=int, default=20_000)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})  # one core
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        t0 = time.perf_counter()
        data, preds = make_files(folder, args.records, args.seed)
        print(f"generated {args.records} records in {time.perf_counter() - t0:.1f} s")

        t0 = time.perf_counter()
        n = len(load(data).records)
        base_s = time.perf_counter() - t0

        t0 = time.perf_counter()
        with quiet_gc():  # as fleet eval does
            records = load(data).records
            planner = Planner("noisy", predictions=read_predictions(preds))
            run = RunDir.open(folder / "run", data, "rubric")
            run.register(planner, str(preds), Options())
            refs = [prepare(r) for r in records]
            settle()
            summary = evaluate_planner(run, refs, planner, RubricJudge(), Options())
        score_s = time.perf_counter() - t0
    print(f"baseline, multiplan.load of the references alone, default GC: {n / base_s:,.0f} records/s "
          f"({base_s:.2f} s)")
    print(f"score (load + predictions + world model + metrics + rubric + write): "
          f"{n / score_s:,.0f} records/s ({score_s:.2f} s for {n})")
    print(f"ratio score/baseline time: {score_s / base_s:.2f}x; "
          f"budget {BUDGET_S:.0f} s for 20,000 -> {score_s * 20_000 / n / BUDGET_S:.2f} of budget")
    print(f"sanity: ASR {summary.asr:.1f}, GCS {summary.gcs:.1f}, EE {summary.rates['EE']:.1f}")


if __name__ == "__main__":
    main()
