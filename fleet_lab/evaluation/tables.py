"""The results table, shaped like the paper's Table I: one row per planner.

Columns: ASR, expert grade (its judge named in the header: "rubric" offline), UE, PoE, PlE, SE,
EE (share of samples, %), RPAS, then goal-condition success, exact match and teacher-forced
accuracy. The same rows go to CSV and JSON.
"""

from __future__ import annotations

import csv
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from .metrics import MRED_TYPES, Summary

PAPER = ("paper (32 unseen tasks): EmbodiedAgent ASR 74.01, expert 69.69, RPAS 71.85; "
         "DeepSeek-R1 RPAS 63.36; GPT-4o RPAS 20.14")


def _f(value: float | None) -> str:
    return "-" if value is None else f"{value:.2f}"


def columns(judge: str) -> list[str]:
    return ["planner", "n", "ASR", f"expert ({judge})", *MRED_TYPES, "RPAS", "GCS", "EM", "TF"]


def row(s: Summary) -> list[str]:
    return [s.planner, str(s.n), _f(s.asr), _f(s.expert), *(_f(s.rates[t]) for t in MRED_TYPES),
            _f(s.rpas), _f(s.gcs), _f(s.exact), _f(s.tf_accuracy)]


def rich_table(summaries: Sequence[Summary], judge: str, title: str = "fleet eval"):
    from rich.table import Table

    table = Table(title=title, caption=f"expert grade: {judge}"
                  + (" (deterministic, from the world model; not an LLM judge)" if judge == "rubric" else "")
                  + f"\nGCS goal-condition success, EM exact match, TF teacher-forced accuracy (%)\n{PAPER}")
    for i, name in enumerate(columns(judge)):
        table.add_column(name, justify="left" if i == 0 else "right")
    for s in summaries:
        table.add_row(*row(s))
    return table


def subtype_table(summaries: Sequence[Summary]):
    from rich.table import Table

    names = list(dict.fromkeys(t for s in summaries for t in s.subtype_rates))
    table = Table(title="MRED subtypes (% of samples)")
    table.add_column("planner")
    for name in names:
        table.add_column(name, justify="right")
    for s in summaries:
        table.add_row(s.planner, *(_f(s.subtype_rates.get(t, 0.0)) for t in names))
    return table


def write_csv(path: str | Path, summaries: Sequence[Summary], judge: str) -> None:
    subs = list(dict.fromkeys(t for s in summaries for t in s.subtype_rates))
    with Path(path).open("w", newline="", encoding="utf-8") as fh:
        out = csv.writer(fh)
        out.writerow([*columns(judge), "judge", *subs])
        for s in summaries:
            out.writerow([*row(s), judge, *(_f(s.subtype_rates.get(t, 0.0)) for t in subs)])


def as_json(summaries: Sequence[Summary], judge: str, extra: dict[str, Any] | None = None) -> dict[str, Any]:
    return {"judge": judge, "columns": columns(judge), "rows": [s.as_dict() for s in summaries],
            **(extra or {})}


def write_json(path: str | Path, summaries: Sequence[Summary], judge: str,
               extra: dict[str, Any] | None = None) -> None:
    Path(path).write_text(json.dumps(as_json(summaries, judge, extra), indent=2), encoding="utf-8")
