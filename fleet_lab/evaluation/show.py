"""`fleet eval show RUN ID`: one record's reference beside each planner's prediction, with the
world model's verdict on every predicted step and the sample's scores."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..multiplan import Record, RecordError, record_from_dict
from . import metrics as m
from .diagnose import diagnose
from .runner import EvalError, RunDir
from .scoring import prepare


def find_record(data: str | Path, record_id: str) -> Record:
    path = Path(data)
    if not path.is_file():
        raise EvalError(f"the run's data file {path} is gone")
    needle = json.dumps(record_id)
    with path.open(encoding="utf-8", errors="replace") as fh:
        for number, line in enumerate(fh, 1):
            if needle not in line:  # cheap filter before parsing
                continue
            try:
                data_ = json.loads(line)
            except json.JSONDecodeError:
                continue
            if isinstance(data_, dict) and str(data_.get("id")) == record_id:
                try:
                    return record_from_dict(data_, number)
                except RecordError as exc:
                    raise EvalError(f"record {record_id} cannot be read: {exc}") from None
    raise EvalError(f"{path} has no record {record_id!r}")


def find_sample(run: RunDir, label: str, record_id: str) -> dict[str, Any] | None:
    found = None
    for data in run.load_samples(label):
        if data["id"] == record_id:
            found = data
    return found


def _side_by_side(label: str, reference: Sequence[str], sample: dict[str, Any], record: Record):
    from rich.table import Table

    ref = prepare(record)
    plan = list(sample["plan"])
    diag = diagnose(ref.state, plan, ref.goal)
    same = m.common_prefix(m.canon_plan(plan), ref.canon)
    table = Table(title=f"{label}: {record.id}", caption=_caption(sample), caption_justify="left")
    for name in ("#", "reference", "", "prediction", "world model"):
        table.add_column(name)
    for i in range(max(len(reference), len(plan))):
        verdict = diag.steps[i] if i < len(diag.steps) else None
        mark = "=" if i < same else ""
        shown = "" if verdict is None else (
            "[green]ok[/]" if verdict.code is None else f"[red]{verdict.code}[/] {verdict.message}")
        table.add_row(str(i + 1), reference[i] if i < len(reference) else "", mark,
                      plan[i] if i < len(plan) else "", shown)
    return table


def _caption(s: dict[str, Any]) -> str:
    parts = ", ".join(f"{k} {v:.0f}" for k, v in s["parts"].items())
    tf = f"; teacher-forced {s['tf'][0]}/{s['tf'][1]}" if s["tf"][1] else ""
    return (f"ASR {100 * s['asr']:.1f}, exact {'yes' if s['exact'] else 'no'}, goal-condition "
            f"{'reached' if s['gcs'] else 'not reached'}, MRED {', '.join(s['types']) or 'none'}"
            f"{' (' + ', '.join(s['subtypes']) + ')' if s['subtypes'] else ''}; ending: "
            f"{s['ending'] or 'right'}\nexpert {s['expert']:.1f} ({s['expert_label']}: {parts}); "
            f"RPAS {s['rpas']:.1f}{tf}; rejected proposals {s.get('rejected', 0)}")


def sample_view(run_folder: str | Path, record_id: str, planners: Sequence[str] = ()) -> list[Any]:
    meta = RunDir.read_meta(run_folder)
    run = RunDir(Path(run_folder), meta)
    record = find_record(meta["data"], record_id)
    labels = list(planners) or list(meta["planners"])
    out: list[Any] = [f"[bold]{record.id}[/]: {record.task}  ({record.scenario})"]
    for label in labels:
        sample = find_sample(run, label, record_id)
        if sample is None:
            out.append(f"[yellow]{label}: not scored yet for {record_id}[/]")
            continue
        out.append(_side_by_side(label, record.plan, sample, record))
        out += _goal_lines(label, sample, record)
    return out


def _goal_lines(label: str, s: dict[str, Any], record: Record) -> list[str]:
    """What the planner took the task to mean: goals, confidence, other readings, the reason
    it ended (a signal's reason), and the annotated goals when the data has them."""
    out = []
    if "goals" in s:
        conf = f" (confidence {s['confidence']:.2f})" if s.get("confidence") is not None else ""
        out.append(f"{label} goals: {', '.join(s['goals']) or '(none)'}{conf}"
                   + ("; would have asked the operator" if s.get("asked") else ""))
        for i, choice in enumerate(s.get("choices", [])[1:], 2):
            out.append(f"  reading {i}: {', '.join(choice)}")
        out += [f"  note: {n}" for n in s.get("notes", [])]
    if s.get("reason"):
        out.append(f"{label} ended: {s.get('end', '')} ({s['reason']})")
    if record.goals:
        out.append(f"annotated goals: {', '.join(record.goals)}")
    return out
