"""`fleet eval DATA.jsonl --backend NAME ... --predictions FILE ...`: score planners with RPAS;
`fleet eval show RUN ID`: one sample, reference and predictions side by side."""

from __future__ import annotations

import time
from pathlib import Path

import typer
from typer.core import TyperGroup


class _RunByDefault(TyperGroup):
    """`fleet eval FILE ...` means `fleet eval run FILE ...`; `show` is the other subcommand."""

    def parse_args(self, ctx, args):
        if args and args[0] not in self.commands and args[0] not in ("--help", "-h"):
            args = ["run", *args]
        return super().parse_args(ctx, args)


eval_app = typer.Typer(name="eval", cls=_RunByDefault, no_args_is_help=True,
                       help="Score planners on a MultiPlan+ file (RPAS, MRED, goal-condition success).")


def register(app: typer.Typer) -> None:
    app.add_typer(eval_app, name="eval")


def _progress():
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from ..output import err_console

    return Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                    TimeRemainingColumn(), console=err_console, transient=True)


def _prediction_planner(spec: str):
    from fleet_lab.evaluation.predictions import read_predictions
    from fleet_lab.evaluation.runner import Planner

    label, eq, path = spec.partition("=")
    if not eq:
        label, path = Path(spec).stem, spec
    return Planner(label, predictions=read_predictions(path))


@eval_app.command("run")
def run(
    data: Path = typer.Argument(..., help="MultiPlan+ JSON-lines file with the reference plans"),
    backend: list[str] = typer.Option(
        [], "--backend", "-b", help="planner backend: symbolic, openai,model=M, hf,model_dir=D, or "
                                    "package.module:Factory; repeat for several"),
    predictions: list[str] = typer.Option(
        [], "--predictions", "-p", help="predictions file made elsewhere, FILE or LABEL=FILE; repeatable"),
    judge: str = typer.Option("rubric", "--judge",
                              help="expert judge: rubric (offline default) or llm,model=M"),
    teacher_forced: bool = typer.Option(
        False, "--teacher-forced", help="also ask backends for each next action given the reference prefix"),
    retries: int = typer.Option(
        0, "--retries", min=0, max=10,
        help="rejected proposals fed back per step (0 scores the raw planner output)"),
    max_steps: int | None = typer.Option(None, "--max-steps", min=1, help="default: 2 x reference + 5"),
    limit: int | None = typer.Option(None, "--limit", min=1, help="only the first N records"),
    out: Path | None = typer.Option(None, "--out",
                                    help="run folder (default runs/eval-TIME); reuse it to resume"),
    fresh: bool = typer.Option(False, "--fresh", help="discard what the run folder holds"),
    on_error: str = typer.Option("stop", "--on-error",
                                 help="a backend that raises: stop (resume later) or fail (score the "
                                      "record as an empty plan and go on)"),
) -> None:
    """Run backends free-running (and teacher-forced) or score predictions files; one table for all.

    Samples are written as they are scored: run the same command again to resume."""
    from fleet_lab.evaluation.runner import EvalError, Options, quiet_gc

    if not backend and not predictions:
        raise EvalError("name at least one --backend or --predictions file")
    if on_error not in ("stop", "fail"):
        raise EvalError(f"--on-error is stop or fail, not {on_error!r}")
    options = Options(teacher_forced, retries, max_steps, on_error)
    with quiet_gc():
        _run(data, backend, predictions, judge, options, limit, out, fresh)


def _run(data, backend, predictions, judge, options, limit, out, fresh):
    from fleet_lab.evaluation.judges import create_judge
    from fleet_lab.evaluation.runner import EvalError, Planner, RunDir, check_unique_ids
    from fleet_lab.evaluation.scoring import prepare
    from fleet_lab.multiplan import load
    from fleet_planner.backends import create_backend

    from ..output import console, err_console

    loaded = load(data)
    records = loaded.records[:limit] if limit else loaded.records
    if not records:
        raise EvalError(f"{data} holds no readable record")
    check_unique_ids(records)
    grader = create_judge(judge, allow_import=True)
    planners = [_prediction_planner(p) for p in predictions]
    for spec in backend:
        label, instance = create_backend(spec, allow_import=True)
        planners.append(Planner(label, backend=instance))
    labels = [p.label for p in planners]
    if len(set(labels)) != len(labels):
        raise EvalError(f"two planners share a label ({', '.join(labels)}): add label=NAME to a spec")
    # Only now that every input is known good: bad input leaves no run folder behind.
    folder = out or Path("runs") / time.strftime("eval-%Y%m%d-%H%M%S")
    run_dir = RunDir.open(folder, data, grader.label, fresh=fresh)
    specs = [*predictions, *backend]
    for planner, spec in zip(planners, specs, strict=True):
        run_dir.register(planner, spec, options)
    try:
        summaries = _evaluate(run_dir, records, planners, grader, options, prepare)
    finally:
        for thing in [grader, *(p.backend for p in planners)]:
            if hasattr(thing, "close"):
                thing.close()
    for err in loaded.errors:
        err_console.print(f"[yellow]skipped[/] {err}", highlight=False)
    _report(run_dir, summaries, grader.label, planners, records, console)


def _evaluate(run_dir, records, planners, grader, options, prepare):
    from fleet_lab.evaluation.runner import evaluate_planner, settle

    with _progress() as progress:
        job = progress.add_task("references", total=len(records))
        refs = []
        for record in records:
            refs.append(prepare(record))
            progress.advance(job)
        progress.remove_task(job)
        settle()
        summaries = []
        for planner in planners:
            job = progress.add_task(planner.label, total=len(refs))
            summaries.append(evaluate_planner(run_dir, refs, planner, grader, options,
                                              lambda _label, j=job: progress.advance(j)))
    broken = sum(1 for r in refs if r.goal.violations)
    return summaries, broken


def _report(run_dir, result, judge_label, planners, records, console) -> None:
    from rich.console import Console

    from fleet_lab.evaluation import charts, tables

    summaries, broken = result
    # a pipe or a log gets the whole table, not 80 columns of ellipses
    wide = console if console.is_terminal else Console(width=max(console.width, 150))
    wide.print(tables.rich_table(summaries, judge_label, f"fleet eval ({len(records)} records)"))
    if any(s.subtype_rates for s in summaries):
        wide.print(tables.subtype_table(summaries))
    ids = {r.id for r in records}
    for p in planners:
        if p.errors:
            console.print(f"[yellow]{p.label}: the backend raised on {p.errors} record(s), scored as "
                          f"empty plans (end 'error: ...' in samples/)[/]", highlight=False)
        if p.predictions is not None:
            missing = len(ids - set(p.predictions))
            if missing:
                console.print(f"[yellow]{p.label}: {missing} record(s) have no prediction and "
                              f"count as empty plans[/]", highlight=False)
    if broken:
        console.print(f"[yellow]{broken} reference plan(s) have steps the world model rejects; "
                      f"flagged and left out of goal-condition success[/]", highlight=False)
    asked = {p.label: run_dir.asked(p.label) for p in planners if p.backend is not None}
    for label, n in asked.items():
        if n:
            console.print(f"{label}: would have asked the operator on {n} of {len(records)} "
                          f"record(s) (low confidence or a near tie; scored with its best "
                          f"reading)", highlight=False)
    extra = {"data": run_dir.meta["data"], "records": len(records), "reference_violations": broken,
             "backend_errors": {p.label: p.errors for p in planners if p.backend is not None},
             "would_ask": asked}
    tables.write_csv(run_dir.path / "table.csv", summaries, judge_label)
    tables.write_json(run_dir.path / "table.json", summaries, judge_label, extra)
    written = ["table.csv", "table.json"]
    try:
        charts.bar_chart(run_dir.path / "chart.png", summaries, judge_label)
        written.append("chart.png")
    except ImportError:
        console.print("[yellow]matplotlib is not installed: no chart (pip install "
                      "fleet-controller[report])[/]", highlight=False)
    console.print(f"run folder {run_dir.path}: {', '.join(written)}, samples/", highlight=False)


@eval_app.command("show")
def show(
    run_folder: Path = typer.Argument(..., metavar="RUN", help="a run folder of fleet eval"),
    record_id: str = typer.Argument(..., metavar="ID", help="record id"),
    planner: list[str] = typer.Option([], "--planner", help="only these planners (labels)"),
) -> None:
    """Reference, predictions and world-model verdicts of one sample, side by side."""
    from rich.console import Console

    from fleet_lab.evaluation.show import sample_view

    from ..output import console

    wide = console if console.is_terminal else Console(width=max(console.width, 150))
    for renderable in sample_view(run_folder, record_id, planner):
        wide.print(renderable)


@eval_app.command("calibrate")
def calibrate(
    data: list[Path] = typer.Argument(
        None, help="hand-written dev files with goals (never a held-out file)"),
    generated: int = typer.Option(300, "--generated", min=0, help="generated tasks to add"),
    seed: int = typer.Option(0, "--seed", help="generator seed"),
    embedder: str = typer.Option("default", "--embedder",
                                 help="default (MiniLM) or lexical (no model)"),
    out: Path | None = typer.Option(None, "--out", help="default: the user cache the planner reads"),
) -> None:
    """Train the goal-confidence calibrator the planner uses where it is cached (seconds on CPU)."""
    from fleet_lab.evaluation.calibrate import examples, records, train
    from fleet_planner.symbolic.embeddings import LexicalEmbedder, default_embedder

    from ..output import console

    recs = records(list(data or []), generated, seed)
    emb = LexicalEmbedder() if embedder == "lexical" else default_embedder()
    with _progress() as progress:
        bar = progress.add_task("grounding", total=len(recs))
        rows = examples(recs, emb, lambda: progress.advance(bar))
    names = ", ".join(p.name for p in data or []) or "no hand-written file"
    cal, report = train(rows, f"{names} + {generated} generated (seed {seed}), {emb.name}")
    path = cal.save(out)
    console.print(f"{report.examples} examples ({report.right:.1%} inferred right); Brier on the "
                  f"quarter left out of a check fit: heuristic confidence {report.brier_heuristic:.3f}, "
                  f"calibrated {report.brier_calibrated:.3f}; written to {path}", highlight=False)


@eval_app.command("train-ranker")
def train_ranker(
    data: list[Path] = typer.Argument(
        None, help="hand-written dev files with goals (never a held-out file)"),
    generated: int = typer.Option(300, "--generated", min=0, help="generated tasks to train on"),
    check: int = typer.Option(200, "--check", min=0,
                              help="fresh generated tasks (seed + 1) to judge it on"),
    folds: int = typer.Option(5, "--folds", min=2, help="cross-validation folds on the hand-written tasks"),
    seed: int = typer.Option(0, "--seed", help="generator seed"),
    cv_only: bool = typer.Option(False, "--cv-only", help="report only; write no model"),
    out: Path | None = typer.Option(None, "--out", help="default: the user cache the planner reads"),
) -> None:
    """Train the learned goal ranker the planner uses where it is cached (minutes on CPU), after
    reporting its cross-validation on the hand-written tasks and its result on fresh generated ones."""
    from fleet_lab.evaluation import ranker as T
    from fleet_lab.evaluation.calibrate import records
    from fleet_planner.symbolic.embeddings import default_embedder

    from ..output import console

    hand_recs = records(list(data or []), 0, seed)
    gen_recs, check_recs = records([], generated, seed), records([], check, seed + 1)
    emb = default_embedder()
    with _progress() as progress:
        bar = progress.add_task("grounding", total=len(hand_recs) + len(gen_recs) + len(check_recs))
        step = lambda: progress.advance(bar)  # noqa: E731
        hand, gen, fresh = (T.tasks(r, emb, step) for r in (hand_recs, gen_recs, check_recs))
    if hand:
        console.print(f"cross-validation ({folds} folds, hand-written): "
                      f"{T.cross_validate(hand, gen, folds).line()}", highlight=False)
    names = ", ".join(p.name for p in data or []) or "no hand-written file"
    model = T.fit([*hand, *gen], f"{names} + {generated} generated (seed {seed}), {emb.name}")
    if fresh:
        console.print(f"fresh generated (seed {seed + 1}): {T.summary(T.picks(model, fresh)).line()}",
                      highlight=False)
    if not cv_only:
        console.print(f"written to {model.save(out)}; the planner uses it only with "
                      "FLEET_GOAL_RANKER=1 (off by default: see fleet_planner/symbolic/ranker.py)",
                      highlight=False)
