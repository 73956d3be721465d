"""`fleet validate FILE.jsonl`: read a MultiPlan+ file and check every reference plan."""

from __future__ import annotations

from pathlib import Path

import typer


def register(app: typer.Typer) -> None:
    app.command("validate")(validate)


def validate(
    path: Path = typer.Argument(..., help="MultiPlan+ JSON-lines file"),
    details: bool = typer.Option(False, "--details", help="list every violation and skipped line"),
    strict: bool = typer.Option(False, "--strict", help="an unreadable record is fatal"),
    strict_world: bool = typer.Option(False, "--strict-world",
                                      help="strict semantics (ground robots stay on ws_ground)"),
) -> None:
    """Summarise records read and skipped, plans valid, and violations by MRED code.

    Exit 0 when every plan is valid, 1 when violations were found, 2 on unreadable input."""
    from rich.table import Table

    from fleet_lab.validate import validate_file

    from ..output import console

    report = validate_file(path, strict_lines=strict, strict_world=strict_world)
    table = Table(title=f"fleet validate {path}", show_header=False)
    table.add_row("lines", str(report.lines))
    table.add_row("records read", str(report.records))
    table.add_row("records skipped", str(len(report.skipped)))
    table.add_row("plans valid", f"{report.valid_plans} / {report.records}")
    for code, n in sorted(report.by_code.items()):
        table.add_row(f"violations {code}", str(n))
    console.print(table)
    if details:
        for err in report.skipped:
            console.print(f"[yellow]skipped[/] {err}", highlight=False)
        for v in report.violations:
            console.print(f"[red]{v.code}[/] {v.record_id} step {v.step}: {v.action!r}: "
                          f"{v.message}", highlight=False)
    raise typer.Exit(1 if report.violations else 0)
