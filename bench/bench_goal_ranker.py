"""Does the learned goal ranker (fleet_planner/symbolic/ranker.py) help? Cross-validation on the
hand-written dev tasks and a check on fresh generated tasks, for the full feature set and for a
ranking on the evidence alone (no rule prior: no rule flag, confidence, swap kinds or score
drops). Prints the share of tasks whose goal set (or signal) is right with the rules and with the
ranker, against the most any ranker over these candidates could reach. No held-out file is read.

    nice -n 10 .venv/bin/python bench/bench_goal_ranker.py [--generated 300] [--check 200]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT)]

from fleet_lab.evaluation import ranker as T  # noqa: E402
from fleet_lab.evaluation.calibrate import records  # noqa: E402
from fleet_planner.symbolic import ranker as R  # noqa: E402
from fleet_planner.symbolic.embeddings import default_embedder  # noqa: E402

EVIDENCE = ("cosine", "recall", "dest_after_source", "dest_after_dest", "feasible")


def only(tasks: list[T.Task], keep: tuple[str, ...] | None) -> list[T.Task]:
    if keep is None:
        return tasks
    drop = [i for i, name in enumerate(R.FEATURES) if name not in keep]
    out = []
    for t in tasks:
        x = t.x.copy()
        x[:, drop] = 0.0
        out.append(T.Task(x, t.ok, t.feasible_ref, t.impractical, t.rule_ok))
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--generated", type=int, default=300)
    ap.add_argument("--check", type=int, default=200)
    args = ap.parse_args()
    human = ROOT / "fleet_lab" / "data" / "human"
    emb = default_embedder()
    hand = T.tasks(records([human / "dev.jsonl", human / "dev_b.jsonl"], 0, 0), emb)
    gen = T.tasks(records([], args.generated, 0), emb)
    fresh = T.tasks(records([], args.check, 1), emb)
    for label, keep in (("full features", None), ("evidence only", EVIDENCE)):
        h, g, f = only(hand, keep), only(gen, keep), only(fresh, keep)
        print(f"{label}: 5-fold CV on dev+dev_b (+{len(g)} generated in training): "
              f"{T.cross_validate(h, g, 5).line()}")
        print(f"{label}: fresh generated (seed 1), trained on all: "
              f"{T.summary(T.picks(T.fit(h + g), f)).line()}")


if __name__ == "__main__":
    main()
