"""`fleet data generate` (MultiPlan+ records from the scenario catalogue) and `fleet data sft`
(next-action chat samples for fine-tuning)."""

from __future__ import annotations

import json
from pathlib import Path

import typer

data_app = typer.Typer(name="data", help="Make MultiPlan+ data sets and fine-tuning samples.",
                       no_args_is_help=True)


def register(app: typer.Typer) -> None:
    app.add_typer(data_app, name="data")


def _progress():
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from ..output import err_console

    return Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                    TimeRemainingColumn(), console=err_console, transient=True)


@data_app.command("generate")
def generate(
    out: Path = typer.Option(..., "--out", help="output MultiPlan+ JSON-lines file"),
    tasks: int = typer.Option(1000, "--tasks", min=1, help="number of records"),
    scenarios: int = typer.Option(100, "--scenarios", min=1, help="how many scenario types to use"),
    seed: int = typer.Option(0, "--seed", help="the same seed gives the same file"),
    impractical: float = typer.Option(0.2, "--impractical", min=0.0, max=0.5,
                                      help="share of impractical records (LoA, LoS, LoL, LoO in turn)"),
) -> None:
    """Records in the MultiPlan+ format, each reference plan produced and checked with the world model."""
    from collections import Counter

    from fleet_lab.datagen.generate import Config
    from fleet_lab.datagen.generate import generate as run

    from ..output import console

    config = Config(tasks=tasks, seed=seed, scenarios=scenarios, impractical_share=impractical)
    endings: Counter[str] = Counter()
    tmp = out.with_name(out.name + ".part")
    with _progress() as progress, tmp.open("w", encoding="utf-8") as fh:
        job = progress.add_task("generating", total=tasks)
        for data in run(config):
            fh.write(json.dumps(data) + "\n")
            last = data["Planning"][-1] if data["Planning"] else ""
            endings[last[:-2] if last.endswith("Error()") else "practical"] += 1
            progress.advance(job)
    tmp.replace(out)
    summary = ", ".join(f"{k} {v}" for k, v in sorted(endings.items()))
    console.print(f"wrote {tasks} records ({summary}) over {min(tasks, scenarios)} of the {scenarios} "
                  f"scenario types drawn to {out}", highlight=False)


@data_app.command("sft")
def sft(
    src: Path = typer.Argument(..., help="MultiPlan+ JSON-lines file"),
    out: Path = typer.Argument(..., help="output: one chat sample per line"),
    text_only: bool = typer.Option(False, "--text-only", help="no tools and tool calls, the action as text"),
    strict: bool = typer.Option(False, "--strict", help="an unreadable record is fatal"),
) -> None:
    """Next-action samples in chat format: system, user (mission + environment + memory),
    assistant (one tool call)."""
    from fleet_lab.datagen.sft import SftStats, sft_lines
    from fleet_lab.multiplan import load

    from ..output import console, err_console

    loaded = load(src, strict=strict)
    stats = SftStats()
    tmp = out.with_name(out.name + ".part")
    with _progress() as progress, tmp.open("w", encoding="utf-8") as fh:
        job = progress.add_task("samples", total=len(loaded.records))
        for line in sft_lines(_ticking(loaded.records, progress, job), stats, with_tools=not text_only):
            fh.write(json.dumps(line) + "\n")
    tmp.replace(out)
    for err in loaded.errors:
        err_console.print(f"[yellow]skipped[/] {err}", highlight=False)
    note = f"; {stats.text_only} kept as text only (no tool expresses the target)" if stats.text_only else ""
    console.print(f"wrote {stats.samples} samples from {stats.records} records to {out}"
                  f" ({len(loaded.errors)} records skipped{note})", highlight=False)


def _ticking(items, progress, job):
    for item in items:
        yield item
        progress.advance(job)
