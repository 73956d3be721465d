"""How `fleet up` knows a child is ready: the readiness tokens on the bus, not its log lines.

The router is ready when its log says it listens (it has no namespace to speak on). Every other
role is ready when its token is up: `NS/planner/ready/*` (the planner can plan: its backend
warmed up), `NS/observer/ready/*`, and for an agent process the liveliness token of each of its
robots (`NS/robot/{name}/alive`, declared last, once the robot serves its skills). Roles without
a token (the sim world) fall back to their ready line. The supervisor's own session opens
once the router is up.
"""

from __future__ import annotations

from pathlib import Path

import yaml

from fleet_bus.readiness import ready_members
from protocol.keys import Keys

LOG_READY = {"router": "listening on", "sim": "sim world ready"}
WHAT = {"router": "listening", "planner": "able to plan (backend warmed up)",
        "observer": "recording", "agent": "its robots on the bus", "sim": "world running"}


def robots_of(args: list[str]) -> list[str]:
    """The robot names an `agent` command line serves (from its --config files)."""
    names = []
    for flag, value in zip(args, args[1:], strict=False):
        if flag == "--config":
            try:
                data = yaml.safe_load(Path(value).read_text(encoding="utf-8"))
                names.append(str(data.get("name", "")))
            except (OSError, yaml.YAMLError, AttributeError):
                names.append("")
    return names


class ReadyWatch:
    """Answers `ready(role, args, log)`; `settings` make the session (opened on first need)."""

    def __init__(self, settings, namespace: str) -> None:
        self._settings = settings
        self.keys = Keys(namespace)
        self._session = None

    def close(self) -> None:
        if self._session is not None:
            self._session.close()
            self._session = None

    def ready(self, role: str, args: list[str], log: Path) -> bool:
        if role in LOG_READY or self._settings is None:
            from .supervisor import READY  # no router of ours: only the log can tell

            return READY[role] in log.read_text(errors="replace")
        session = self._open()
        if role == "agent":
            robots = robots_of(args)
            alive = {str(r.ok.key_expr) for r in session.liveliness().get(
                self.keys.any_robot_alive(), timeout=1.0) if r.ok is not None}
            return all(n and self.keys.robot_alive(n) in alive for n in robots)
        return bool(ready_members(session, self.keys, role))

    def _open(self):
        if self._session is None:
            from fleet_bus.zenoh_config import open_session

            self._session = open_session(self._settings)
        return self._session
