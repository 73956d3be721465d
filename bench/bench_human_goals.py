"""The issue-11 targets on a `fleet eval` run of the hand-written set (fleet_lab/data/human).

Reads the run folder's samples and the data file and prints, per planner: goal-condition success
on feasible tasks, impractical signals on feasible tasks, successes with no action on tasks that
ask for a change (annotated goals that do not hold at the start), the right signal on impractical
tasks, and how often the planner would have asked the operator.

    .venv/bin/fleet eval fleet_lab/data/human/heldout.jsonl -b symbolic --out runs/h
    .venv/bin/python bench/bench_human_goals.py runs/h fleet_lab/data/human/heldout.jsonl

The second batch (tasks_b.txt) is scored the same way on dev_b.jsonl / heldout_b.jsonl, the
third (tasks_c.txt, held out whole) on heldout_c.jsonl; with FLEET_GOAL_RANKER=1 and a ranker
cached (`fleet eval train-ranker`), the same run scores the learned ranker's choices. The
would-ask rate counts the calibrator's questions too where one is cached (`fleet eval calibrate
fleet_lab/data/human/dev.jsonl fleet_lab/data/human/dev_b.jsonl`).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT)]

from fleet_lab.evaluation.scoring import prepare  # noqa: E402
from fleet_lab.multiplan import load  # noqa: E402


def figures(samples: Path, data: Path) -> dict[str, float]:
    refs = {r.id: prepare(r) for r in load(data).records}
    rows = [json.loads(line) for line in samples.read_text(encoding="utf-8").splitlines() if line]
    feasible = [d for d in rows if refs[d["id"]].goal.signal is None]
    impractical = [d for d in rows if refs[d["id"]].goal.signal is not None]
    change = [d for d in feasible if not (refs[d["id"]].goals and refs[d["id"]].goals.satisfied(
        refs[d["id"]].state))]

    def pct(part: int, whole: int) -> float:
        return 100.0 * part / whole if whole else 0.0

    # the mission reported success without doing anything, on a task that asks for a change
    no_action = [d for d in change if d["end"] == "succeeded" and all(
        s.endswith("()") and s[:1].isupper() or s.startswith("endPlanning") for s in d["plan"])]
    return {"records": len(rows), "feasible": len(feasible), "impractical": len(impractical),
            "gcs_feasible": pct(sum(bool(d["gcs"]) for d in feasible), len(feasible)),
            "gcs_all": pct(sum(bool(d["gcs"]) for d in rows), len(rows)),
            "false_impractical": pct(sum(d["ending"] == "impractical signal on a feasible task"
                                         for d in feasible), len(feasible)),
            "no_action_successes": len(no_action),
            "right_signal": pct(sum(bool(d["gcs"]) for d in impractical), len(impractical)),
            "would_ask": pct(sum(bool(d.get("asked")) for d in rows), len(rows))}


def main() -> None:
    run, data = Path(sys.argv[1]), Path(sys.argv[2])
    for samples in sorted((run / "samples").glob("*.jsonl")):
        f = figures(samples, data)
        print(f"{samples.stem}: {f['records']} records ({f['feasible']} feasible, "
              f"{f['impractical']} impractical): goal-condition success {f['gcs_all']:.1f}% "
              f"(feasible {f['gcs_feasible']:.1f}%), impractical signal on feasible "
              f"{f['false_impractical']:.1f}%, no-action successes {f['no_action_successes']}, "
              f"right signal on impractical {f['right_signal']:.1f}%, would ask {f['would_ask']:.1f}%")


if __name__ == "__main__":
    main()
