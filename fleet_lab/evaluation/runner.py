"""Run planners over a MultiPlan+ file and score them, writing each sample as it is scored.

A run is a folder: `run.json` (the data file and its fingerprint, the judge, the planners) and
`samples/<planner>.jsonl`, one line per scored record (prediction + scores), appended and
flushed as each record is done. Run the same command on the same folder again and it resumes:
records already there are kept (a torn last line is dropped), the rest are scored.

Planners are loop.Backend instances (free-running: the planning loop from an empty memory, with
the world model as executor; teacher-forced: one proposal per reference prefix) or predictions
files made elsewhere (see predictions.py).
"""

from __future__ import annotations

import gc
import hashlib
import json
import re
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from fleet_planner.loop import (
    Attempt,
    Backend,
    Environment,
    InProcessExecutor,
    Mission,
    PlanningContext,
    PlanningLoop,
    StepRecord,
)
from fleet_planner.world import Verdict
from protocol.actions import ParseError, parse_action
from protocol.errors import FleetError
from protocol.messages import SkillErrorCode
from protocol.results import SkillOutcome

from ..multiplan import Record
from . import metrics as m
from .judge import Judge
from .predictions import Prediction
from .scoring import Reference, score

RUN_FILE = "run.json"


class EvalError(FleetError):
    """An evaluation that cannot go on; the message says why and how to resume."""


@dataclass(slots=True)
class Planner:
    label: str
    backend: Backend | None = None
    predictions: dict[str, Prediction] | None = None  # a record without a line: empty plan
    errors: int = 0  # records scored as failed because the backend raised (on_error="fail")

    @property
    def source(self) -> str:
        return "backend" if self.backend is not None else "predictions"


@dataclass(slots=True)
class Options:
    teacher_forced: bool = False
    retries: int = 0  # rejected proposals fed back per step (0: the raw planner output is scored)
    max_steps: int | None = None  # None: 2 x reference length + 5
    on_error: str = "stop"  # "stop": a backend that raises stops the run (resume later);
    # "fail": that record is scored as an empty plan, marked end="error: ...", and the run goes on


@dataclass(slots=True)
class Played:
    plan: list[str]
    next: list[str | None] | None = None
    rejected: int = 0
    end: str = ""
    seconds: float = 0.0
    reason: str = ""  # why the mission ended (a signal's reason among them)
    grounding: dict[str, Any] | None = None  # the backend's inferred goals, when it says them


# --- playing a backend -----------------------------------------------------------------------
def play_free(backend: Backend, record: Record, *, retries: int = 0,
              max_steps: int | None = None) -> Played:
    """Plan the record's mission from an empty memory; the plan is what executed, then the
    signal, or the proposal the loop gave up on."""
    fleet = list(record.robots)
    loop = PlanningLoop(backend, InProcessExecutor(), record.site, lambda: fleet,
                        max_retries=retries, max_failures=0)
    limit = max_steps or 2 * len(record.plan) + 5
    t0 = time.perf_counter()
    result = loop.run(Mission(record.task, max_steps=limit, reference_plan=None))
    plan = result.plan_text()
    last = result.steps[-1] if result.steps else None
    if not result.signal and last is not None and last.action is None and last.attempts:
        plan.append(last.attempts[-1].action or last.attempts[-1].raw)
    rejected = sum(1 for s in result.steps for a in s.attempts if a.code is not None)
    grounding = next((a.meta["grounding"] for s in result.steps for a in s.attempts
                      if isinstance(a.meta.get("grounding"), dict)), None)
    said = next((e.reason for e in result.events if getattr(e, "type", "") == "signal" and e.reason),
                "")  # a signal's own reason ("LoOError(obj_x is not in the environment ...)")
    return Played(plan, None, rejected, str(result.state), time.perf_counter() - t0,
                  said or result.reason, grounding)


def prefix_context(ref: Reference, prefix: Sequence[str]) -> tuple[Mission, PlanningContext]:
    """The loop's context after executing a reference prefix (rejected steps change nothing
    and are remembered as failed)."""
    record, state = ref.record, ref.state
    memory: list[StepRecord] = []
    for i, text in enumerate(prefix):
        try:
            action = parse_action(text)
        except ParseError as exc:
            memory.append(StepRecord(i, [Attempt(text, None, "parse", str(exc))]))
            continue
        verdict, state = state.step(action)
        code = None if verdict else str(verdict.code)
        memory.append(StepRecord(i, [Attempt(text, str(action), code, verdict.message)], action,
                                 f"tf-{i}", _teacher_outcome(verdict)))
    mission = Mission(record.task, max_steps=2 * len(record.plan) + 5)
    return mission, PlanningContext(mission, Environment(record.site, list(record.robots), state),
                                    memory, [])


def _teacher_outcome(verdict: Verdict) -> SkillOutcome:
    """A reference step the world model rejects is remembered as a failed precondition."""
    if verdict:
        return SkillOutcome.success()
    return SkillOutcome.failure(SkillErrorCode.PRECONDITION, f"{verdict.code}: {verdict.message}")


def play_teacher(backend: Backend, ref: Reference) -> list[str | None]:
    """One proposal per next-action sample, from the world state after the reference prefix."""
    out: list[str | None] = []
    for sample in ref.samples:
        mission, ctx = prefix_context(ref, sample.prefix)
        backend.start(mission, ctx.env)
        proposal = backend.propose(ctx)
        out.append(str(proposal.action) if proposal.action is not None else proposal.raw)
    return out


def play(planner: Planner, ref: Reference, options: Options) -> Played:
    if planner.backend is None:
        pred = (planner.predictions or {}).get(ref.record.id)
        if pred is None:
            return Played([], None, end="missing")
        return Played(list(pred.plan), list(pred.next) if pred.next is not None else None)
    played = play_free(planner.backend, ref.record, retries=options.retries,
                       max_steps=options.max_steps)
    if options.teacher_forced:
        played.next = play_teacher(planner.backend, ref)
    return played


# --- the run folder --------------------------------------------------------------------------
def fingerprint(path: Path) -> str:
    digest = hashlib.sha1()
    with path.open("rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def slug(label: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", label).strip("._")[:80] or "planner"


@dataclass
class RunDir:
    path: Path
    meta: dict[str, Any]

    @classmethod
    def open(cls, path: str | Path, data: str | Path, judge: str, *, fresh: bool = False) -> RunDir:
        path, data = Path(path), Path(data).resolve()
        meta_path = path / RUN_FILE
        meta = {"data": str(data), "fingerprint": fingerprint(data), "judge": judge,
                "created": time.strftime("%Y-%m-%dT%H:%M:%S"), "planners": {}}
        if meta_path.is_file() and not fresh:
            old = cls.read_meta(path)
            if old.get("fingerprint") != meta["fingerprint"]:
                raise EvalError(f"{path} was made from another data file ({old.get('data')}); "
                                f"use --fresh to start over or another --out")
            if old.get("judge") != judge:
                raise EvalError(f"{path} was graded by judge {old.get('judge')!r}, not {judge!r}; "
                                f"use --fresh or another --out")
            meta = old
        elif fresh and (path / "samples").is_dir():
            for old_file in (path / "samples").glob("*.jsonl"):
                old_file.unlink()
        (path / "samples").mkdir(parents=True, exist_ok=True)
        run = cls(path, meta)
        run.save()
        return run

    @staticmethod
    def read_meta(path: str | Path) -> dict[str, Any]:
        meta_path = Path(path) / RUN_FILE
        if not meta_path.is_file():
            raise EvalError(f"{path} is not an evaluation run (no {RUN_FILE})")
        try:
            return json.loads(meta_path.read_text(encoding="utf-8"))
        except json.JSONDecodeError as exc:
            raise EvalError(f"{meta_path} is not JSON: {exc.msg}") from None

    def save(self) -> None:
        tmp = self.path / f"{RUN_FILE}.tmp"
        tmp.write_text(json.dumps(self.meta, indent=2), encoding="utf-8")
        tmp.replace(self.path / RUN_FILE)

    def register(self, planner: Planner, spec: str, options: Options) -> None:
        entry = {"file": f"samples/{slug(planner.label)}.jsonl", "source": planner.source,
                 "spec": spec, "teacher_forced": options.teacher_forced or None,
                 "retries": options.retries}
        old = self.meta["planners"].get(planner.label)
        if old is not None and (old.get("spec"), old.get("teacher_forced"), old.get("retries")) != (
                spec, entry["teacher_forced"], options.retries):
            raise EvalError(f"{self.path}: planner {planner.label!r} was run with other settings "
                            f"({old.get('spec')}); use --fresh or a different label")
        self.meta["planners"][planner.label] = entry
        self.save()

    def samples_file(self, label: str) -> Path:
        entry = self.meta["planners"].get(label)
        if entry is None:
            raise EvalError(f"{self.path} has no planner {label!r}; it has "
                            f"{', '.join(self.meta['planners']) or 'none'}")
        return self.path / entry["file"]

    def load_samples(self, label: str) -> list[dict[str, Any]]:
        """Lines scored so far; a torn or foreign line is dropped (and the file rewritten)."""
        path = self.samples_file(label)
        if not path.is_file():
            return []
        kept, dropped = [], False
        for line in path.read_text(encoding="utf-8", errors="replace").splitlines():
            try:
                data = json.loads(line)
                sample_score(data)
                kept.append(data)
            except (json.JSONDecodeError, KeyError, TypeError, ValueError):
                dropped = True
        if dropped:
            tmp = path.with_suffix(".tmp")
            tmp.write_text("".join(json.dumps(d) + "\n" for d in kept), encoding="utf-8")
            tmp.replace(path)
        return kept

    def asked(self, label: str) -> int:
        """Samples on which the planner would have asked the operator to choose its goals."""
        path = self.samples_file(label)
        if not path.is_file():
            return 0
        with path.open(encoding="utf-8") as fh:
            return sum(1 for line in fh if '"asked": true' in line)

    @contextmanager
    def appender(self, label: str) -> Iterator[IO[str]]:
        with self.samples_file(label).open("a", encoding="utf-8") as fh:
            yield fh


def sample_line(s: m.SampleScore, played: Played) -> dict[str, Any]:
    return {"id": s.id, "plan": played.plan, "next": played.next, "rejected": played.rejected,
            "end": played.end, "seconds": round(played.seconds, 4), "reason": played.reason,
            **_grounding_fields(played.grounding),
            "asr": s.asr, "exact": s.exact, "gcs": s.gcs, "types": list(s.types),
            "subtypes": list(s.subtypes), "ending": s.ending, "expert": s.expert,
            "expert_label": s.expert_label, "parts": s.expert_parts,
            "tf": [s.tf_correct, s.tf_total], "rpas": s.rpas}


def _grounding_fields(g: dict[str, Any] | None) -> dict[str, Any]:
    """The inferred goals, their confidence, the alternatives and whether the planner would
    have asked the operator (it went on with the best)."""
    if not g:
        return {}
    return {"goals": g.get("goals", []), "confidence": g.get("confidence"),
            "choices": g.get("choices", []), "asked": bool(g.get("ask")),
            "mentions": g.get("mentions", []), "notes": g.get("notes", [])}


def sample_score(d: dict[str, Any]) -> m.SampleScore:
    tf_correct, tf_total = d["tf"]
    gcs = None if d["gcs"] is None else bool(d["gcs"])
    return m.SampleScore(str(d["id"]), float(d["asr"]), bool(d["exact"]), gcs,
                         tuple(d["types"]), tuple(d["subtypes"]), str(d["ending"]),
                         float(d["expert"]), str(d["expert_label"]), dict(d["parts"]),
                         int(tf_correct), int(tf_total))


# --- the run ---------------------------------------------------------------------------------
Tick = Callable[[str], None]


def evaluate_planner(run: RunDir, refs: Sequence[Reference], planner: Planner, judge: Judge,
                     options: Options, tick: Tick | None = None) -> m.Summary:
    wanted = {ref.record.id for ref in refs}  # a resumed run may have scored a larger subset
    lines = [d for d in run.load_samples(planner.label) if d["id"] in wanted]
    done = {d["id"] for d in lines}
    scores = [sample_score(d) for d in lines]
    planner.errors = sum(1 for d in lines if str(d.get("end", "")).startswith("error"))
    with run.appender(planner.label) as out:
        for ref in refs:
            if ref.record.id not in done:
                scores.append(_score_one(run, planner, ref, judge, options, out, len(scores)))
            if tick is not None:
                tick(planner.label)
    return m.summarise(planner.label, scores)


def _score_one(run: RunDir, planner: Planner, ref: Reference, judge: Judge, options: Options,
               out: IO[str], kept: int) -> m.SampleScore:
    try:
        played = play(planner, ref, options)
    except Exception as exc:  # a backend's failure or bug must not lose what was scored so far
        if options.on_error != "fail":
            raise _stopped(run, planner, ref, kept, exc) from exc
        planner.errors += 1
        played = Played([], None, end=f"error: {type(exc).__name__}: {exc}"[:1000])
    try:
        result, _ = score(ref, played.plan, played.next, judge)
    except Exception as exc:
        raise _stopped(run, planner, ref, kept, exc) from exc
    out.write(json.dumps(sample_line(result, played)) + "\n")
    out.flush()
    return result


@contextmanager
def quiet_gc() -> Iterator[None]:
    """Bulk loading and scoring keep tens of thousands of objects alive that the cyclic GC
    would otherwise rescan again and again (it doubled the time to load 20,000 records): the
    collector waits while this runs, and what exists is frozen out of later collections."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        gc.unfreeze()
        if enabled:
            gc.enable()


def settle() -> None:
    """Inside quiet_gc: move what is loaded out of the collector's way, then let it run again for
    the short-lived objects of scoring."""
    gc.freeze()
    gc.enable()


def _stopped(run: RunDir, planner: Planner, ref: Reference, kept: int, exc: BaseException) -> EvalError:
    what = str(exc) if isinstance(exc, FleetError) else f"{type(exc).__name__}: {exc}"
    return EvalError(f"{planner.label} on record {ref.record.id}: {what}; {run.path} keeps {kept} "
                     f"scored sample(s): run the same command again to resume (or --on-error fail)")


def check_unique_ids(records: Sequence[Record]) -> None:
    seen: set[str] = set()
    for r in records:
        if r.id in seen:
            raise EvalError(f"record id {r.id!r} appears twice (line {r.line}); evaluation needs "
                            f"unique ids")
        seen.add(r.id)
