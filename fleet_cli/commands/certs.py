"""`fleet certs DIR`: the secure mode's certificates (CA, router, roles, robots) with openssl."""

from __future__ import annotations

from pathlib import Path

import typer


def register(app: typer.Typer) -> None:
    app.command("certs")(certs)


def certs(
    out: Path = typer.Argument(..., help="folder for the certificates (made mode 0700; keep it "
                               "out of git)"),
    names: list[str] = typer.Argument(None, help="more robots or roles to certify (a robot "
                                      "added later: its name)"),
    fleet: Path = typer.Option(None, "--fleet", "-f", help="certify every robot of this fleet "
                               "file"),
    router_san: list[str] = typer.Option(None, "--router-san", help="a name clients use for the "
                                         "router, DNS:host or IP:addr (repeatable; default "
                                         "DNS:localhost, IP:127.0.0.1)"),
    days: int = typer.Option(825, "--days", help="validity of new certificates"),
    check: bool = typer.Option(False, "--check", help="only check the folder's certificates"),
) -> None:
    """Make a CA and the router's, each role's (planner, observer, operator, sim) and each
    robot's certificate; existing ones are kept, new ones are signed by the same CA."""
    from fleet_bus.secure import ROLES

    from ..output import console
    from ..supervisor import fleet_robots, load_fleet_file
    from ..tlscerts import DEFAULT_SANS, make
    from ..tlscerts import check as check_certs

    robots = fleet_robots(load_fleet_file(fleet), fleet.resolve().parent) if fleet else []
    wanted = [*ROLES, *robots, *(names or [])]
    if not check:
        for line in make(out, wanted, sans=router_san or DEFAULT_SANS,
                         days=days):
            console.print(line, highlight=False, soft_wrap=True)
    check_certs(out, wanted)
    console.print(f"certificates in {out} are valid for: {', '.join(dict.fromkeys(wanted))}",
                  highlight=False, soft_wrap=True)
