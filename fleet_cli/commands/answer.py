"""`fleet answer MISSION N`: choose among the goals a mission asked about (its question event).

The planner publishes a `question` event with numbered choices when it is unsure which goals a
task means; the mission goes on with choice 1 meanwhile, and an answer re-targets it (the
backend replans for the chosen goals at its next step).
"""

from __future__ import annotations

from pathlib import Path

import typer

from .runtime import NS_HELP, _connect_opt, _zenoh_file_opt


def register(app: typer.Typer) -> None:
    app.command("answer")(answer)


def answer(
    mission_id: str = typer.Argument(..., help="mission id (as `fleet mission` printed it)"),
    choice: int = typer.Argument(..., min=1, max=9, help="the number of the chosen goals"),
    connect: list[str] = _connect_opt(),
    namespace: str = typer.Option(None, "--namespace", "-n", help=NS_HELP),
    zenoh_config: Path = _zenoh_file_opt(),
) -> None:
    """Answer a mission's question with the number of the goals you mean."""
    from ..operator import answer_mission
    from .runtime import _namespace, _operator_settings

    raise typer.Exit(answer_mission(_operator_settings(connect, zenoh_config, 5.0),
                                    _namespace(namespace), mission_id, choice))
