"""The `fleet` command: mounts each package's commands from fleet_cli/commands/ lazily.

Every module there has `register(app)` and imports its package only inside the command bodies,
so `fleet --help` stays fast.
"""

from __future__ import annotations

import importlib
import pkgutil
import sys

import typer

from . import commands

app = typer.Typer(
    name="fleet",
    help="Distributed edge fleet controller: plan, run and score missions for robot teams.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)


@app.callback()
def _root() -> None:
    """Distributed edge fleet controller: plan, run and score missions for robot teams."""


def _mount() -> None:
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        module = importlib.import_module(f"{commands.__name__}.{info.name}")
        module.register(app)


def main(argv: list[str] | None = None) -> None:
    from protocol.errors import FleetError

    _mount()
    try:
        app(args=argv, prog_name="fleet")
    except FleetError as exc:
        typer.echo(f"{type(exc).__name__}: {exc}", err=True)
        sys.exit(2)
    except KeyboardInterrupt:
        typer.echo("interrupted", err=True)
        sys.exit(130)


if __name__ == "__main__":
    main()
