"""The one place a zenoh.Config is built: from CLI options, a fleet/robot file section and env.

Every role (router, agent, planner, observer, operator CLI, tests, benchmarks) opens its session
through `open_session(ZenohSettings)`. Libraries never build a config themselves: the agent
runtime and the services take an open session, and `fleet_cli` builds it here for every role,
the agent included (robot_agent may not import fleet_planner; the CLI, which knows every role,
may). sim_world keeps its own tiny equivalent because it cannot import this package.

Precedence: defaults < zenoh JSON5 file < file section (robot.yaml `zenoh:`) < environment
(FLEET_ZENOH_*) < CLI options. Multicast scouting is off unless asked for: a fleet names its
endpoints explicitly. Two exceptions, so that settings apply to the role they name: a zenoh file
given on the command line or in the environment brings its own endpoints (a robot file's
`connect:` does not replace the TLS file's `tls/` endpoint), and a router takes no
FLEET_ZENOH_CONNECT / FLEET_ZENOH_MODE (those are for the clients) and never dials an endpoint
it listens on. A file that allows only tls/ links with a plain endpoint is refused at once.
A router listening without TLS anywhere but loopback is named by `plain_exposure()`.

Lease: `lease_s` (default 3 s) is the transport lease this node announces. A peer that hears
nothing from it for that long closes the link, which withdraws its liveliness tokens; a process
that dies on the same host closes its sockets at once, so its token goes sooner.
"""

from __future__ import annotations

import json
import logging
import os
import re
import time
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import zenoh

from protocol.errors import FleetError

log = logging.getLogger(__name__)

DEFAULT_ROUTER = "tcp/127.0.0.1:7447"
DEFAULT_LISTEN = "tcp/127.0.0.1:7447"  # a router that names no endpoint stays on loopback
DEFAULT_LEASE_S = 3.0
MODES = ("client", "peer", "router")
_ENDPOINT = re.compile(r"^[a-z][a-z0-9\-]*/[^\s]+$")
_FIELDS = ("mode", "connect", "listen", "config_file", "multicast_scouting", "lease_s",
           "connect_timeout_s")
_ATTEMPT_S = 1.0  # one zenoh.open attempt; between attempts Ctrl-C and SIGTERM get through


class ZenohConfigError(FleetError, ValueError):
    """Zenoh settings that cannot make a session (a bad endpoint, mode or file)."""


class ConnectError(FleetError, ConnectionError):
    """No zenoh session could be opened (no router at the endpoints, say)."""


@dataclass(frozen=True, slots=True)
class ZenohSettings:
    """How one process joins the fleet's zenoh network."""

    mode: str = "client"
    connect: tuple[str, ...] = ()
    listen: tuple[str, ...] = ()
    config_file: str | None = None
    multicast_scouting: bool = False
    lease_s: float = DEFAULT_LEASE_S
    # How long open_session keeps trying to reach a router; None: until it is up (services).
    connect_timeout_s: float | None = None
    extra: Mapping[str, Any] = field(default_factory=dict)  # raw JSON5 key -> value overrides

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise ZenohConfigError(f"zenoh mode {self.mode!r}: use one of {', '.join(MODES)}")
        for what in ("connect", "listen"):
            for endpoint in getattr(self, what):
                if not isinstance(endpoint, str) or not _ENDPOINT.match(endpoint):
                    raise ZenohConfigError(
                        f"{what} endpoint {endpoint!r}: write PROTOCOL/ADDRESS such as "
                        f"{DEFAULT_ROUTER}")
        if not isinstance(self.lease_s, int | float) or not 0.2 <= self.lease_s <= 600:
            raise ZenohConfigError(f"lease_s {self.lease_s!r}: give seconds between 0.2 and 600")
        if self.connect_timeout_s is not None and not 0 < self.connect_timeout_s <= 3600:
            raise ZenohConfigError(f"connect_timeout_s {self.connect_timeout_s!r}: give seconds "
                                   "between 0 and 3600, or leave it out to wait")
        if self.config_file is not None and not Path(self.config_file).is_file():
            raise ZenohConfigError(f"zenoh config file {self.config_file!r} does not exist")

    @property
    def endpoints(self) -> tuple[str, ...]:
        """Where this node connects: the config file's endpoints, else (a client) the default
        router."""
        if self.connect or self.mode != "client":
            return self.connect
        return _file_endpoints(self.config_file, "connect", self.mode) or (DEFAULT_ROUTER,)

    @property
    def listen_endpoints(self) -> tuple[str, ...]:
        """Where this node listens: the config file's endpoints, else (a router) DEFAULT_LISTEN."""
        if self.listen or self.mode != "router":
            return self.listen
        return _file_endpoints(self.config_file, "listen", self.mode) or (DEFAULT_LISTEN,)

    def with_overrides(self, **values: Any) -> ZenohSettings:
        """A copy with the given fields replaced; None values are ignored."""
        return replace(self, **{k: v for k, v in values.items() if v is not None})


def _file_endpoints(path: str | None, what: str, mode: str) -> tuple[str, ...]:
    """The `what` ("connect" or "listen") endpoints a zenoh JSON5 file names for `mode`."""
    if not path:
        return ()
    try:
        named = zenoh.Config.from_file(path).get_json(f"{what}/endpoints")
    except zenoh.ZError as exc:
        raise ZenohConfigError(f"zenoh config file {path!r}: {exc}") from exc
    if named == zenoh.Config().get_json(f"{what}/endpoints"):
        return ()  # zenoh's built-in default, not the file's
    value = json.loads(named)
    if isinstance(value, dict):  # per-mode endpoints: {router: [...], peer: [...]}
        value = value.get(mode, [])
    return tuple(value)


def _split(value: Any, what: str) -> tuple[str, ...]:
    if isinstance(value, str):
        return tuple(p.strip() for p in value.split(",") if p.strip())
    if isinstance(value, list | tuple) and all(isinstance(v, str) for v in value):
        return tuple(value)
    raise ZenohConfigError(f"{what}: give an endpoint or a list of endpoints, got {value!r}")


def _coerce(section: Mapping[str, Any], origin: str) -> dict[str, Any]:
    """Validate a loose mapping (a YAML section, env, CLI) into ZenohSettings fields."""
    if not isinstance(section, Mapping):
        raise ZenohConfigError(f"{origin}: the zenoh section must be a mapping")
    out: dict[str, Any] = {}
    for key, value in section.items():
        if value is None:
            continue
        if key not in _FIELDS:
            raise ZenohConfigError(
                f"{origin}: unknown zenoh setting {key!r} (known: {', '.join(_FIELDS)})")
        if key in ("connect", "listen"):
            out[key] = _split(value, f"{origin}: {key}")
        elif key == "multicast_scouting":
            out[key] = _boolean(value, f"{origin}: {key}")
        elif key in ("lease_s", "connect_timeout_s"):
            out[key] = _number(value, f"{origin}: {key}")
        else:
            out[key] = str(value)
    return out


def _boolean(value: Any, what: str) -> bool:
    if isinstance(value, bool):
        return value
    if isinstance(value, str) and value.lower() in ("1", "true", "yes", "on", "0", "false",
                                                    "no", "off"):
        return value.lower() in ("1", "true", "yes", "on")
    raise ZenohConfigError(f"{what}: expected true or false, got {value!r}")


def _number(value: Any, what: str) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        raise ZenohConfigError(f"{what}: expected a number of seconds, got {value!r}") from None


def _from_env(env: Mapping[str, str]) -> dict[str, Any]:
    names = {"mode": "FLEET_ZENOH_MODE", "connect": "FLEET_ZENOH_CONNECT",
             "listen": "FLEET_ZENOH_LISTEN", "config_file": "FLEET_ZENOH_CONFIG",
             "lease_s": "FLEET_ZENOH_LEASE_S", "multicast_scouting": "FLEET_ZENOH_MULTICAST"}
    return _coerce({k: env[v] for k, v in names.items() if env.get(v)}, "environment")


def settings_from(cli: Mapping[str, Any] | None = None, section: Mapping[str, Any] | None = None,
                  *, env: Mapping[str, str] | None = None,
                  base: ZenohSettings | None = None) -> ZenohSettings:
    """Merge the sources in precedence order (see the module docstring)."""
    file_values = _coerce(section or {}, "zenoh section")
    env_values = _from_env(os.environ if env is None else env)
    cli_values = _coerce({k: v for k, v in (cli or {}).items() if v not in (None, ())},
                         "command line")
    if "config_file" in env_values or "config_file" in cli_values:
        for what in ("connect", "listen"):  # the zenoh file names the endpoints
            if file_values.pop(what, None):
                log.info("zenoh: the file section's %s is not used: the zenoh config file "
                         "names the endpoints", what)
    mode = cli_values.get("mode") or env_values.get("mode") or file_values.get("mode") or \
        (base.mode if base else "client")
    if mode == "router":
        for what in ("connect", "mode"):
            if env_values.pop(what, None):
                log.info("zenoh: FLEET_ZENOH_%s is for clients; the router ignores it",
                         what.upper())
    values = {**file_values, **env_values, **cli_values}
    try:
        settings = (base or ZenohSettings()).with_overrides(**values)
    except TypeError as exc:
        raise ZenohConfigError(str(exc)) from None
    return _checked(settings)


def _checked(settings: ZenohSettings) -> ZenohSettings:
    if settings.mode == "router" and set(settings.connect) & set(settings.listen_endpoints):
        own = sorted(set(settings.connect) & set(settings.listen_endpoints))
        log.warning("zenoh: the router listens on %s and will not dial it too", ", ".join(own))
        settings = replace(settings, connect=tuple(e for e in settings.connect if e not in own))
    if settings.config_file and _tls_only(settings.config_file):
        plain = [e for e in (*settings.endpoints, *settings.listen_endpoints)
                 if not e.startswith("tls/")]
        if plain:
            raise ZenohConfigError(
                f"{settings.config_file} allows only tls/ links, but {', '.join(plain)} is "
                "plain: write tls/HOST:PORT, or drop the --connect/--listen that names it")
    return settings


def _tls_only(path: str) -> bool:
    try:
        return json.loads(zenoh.Config.from_file(path).get_json("transport/link/protocols")) \
            == ["tls"]
    except (zenoh.ZError, ValueError):
        return False


_LOOPBACK = re.compile(r"^[a-z]+/(127\.\d+\.\d+\.\d+|localhost|\[::1\]):\d+$")


def plain_exposure(settings: ZenohSettings) -> list[str]:
    """The endpoints this node listens on without TLS beyond loopback (anyone who reaches them
    can read every key, announce a robot or call a skill)."""
    return [e for e in settings.listen_endpoints
            if not e.startswith(("tls/", "quic/", "unixsock-stream/")) and not _LOOPBACK.match(e)]


def build_config(settings: ZenohSettings, attempt_s: float = _ATTEMPT_S) -> zenoh.Config:
    """The zenoh.Config for these settings (one open attempt waits `attempt_s` for a router)."""
    try:
        conf = zenoh.Config.from_file(settings.config_file) if settings.config_file \
            else zenoh.Config()
        lease_ms = int(settings.lease_s * 1000)
        inserts: dict[str, Any] = {
            "mode": settings.mode,
            "scouting/multicast/enabled": settings.multicast_scouting,
            "transport/link/tx/lease": lease_ms,
            "transport/link/tx/keep_alive": 4,
            # Quick, bounded reconnection after a router restart (or its reopen on SIGHUP,
            # which `fleet join` uses): a try at 0.1, 0.25, 0.5 s, then every 0.5 s.
            "connect/retry": {"period_init_ms": 100, "period_max_ms": 500,
                              "period_increase_factor": 2},
            "connect/timeout_ms": max(1, int(attempt_s * 1000)),
            "connect/exit_on_failure": True,
        }
        if settings.endpoints:
            inserts["connect/endpoints"] = list(settings.endpoints)
        if settings.listen_endpoints:
            inserts["listen/endpoints"] = list(settings.listen_endpoints)
        inserts.update(settings.extra)
        for key, value in inserts.items():
            conf.insert_json5(key, json.dumps(value))
        return conf
    except zenoh.ZError as exc:
        raise ZenohConfigError(f"zenoh rejected the configuration: {exc}") from exc


def open_session(settings: ZenohSettings) -> zenoh.Session:
    """Open a session, retrying until a router answers or connect_timeout_s passes.

    The caller closes the session (use it as a context manager).
    """
    deadline = None if settings.connect_timeout_s is None \
        else time.monotonic() + settings.connect_timeout_s
    warned = False
    while True:
        left = _ATTEMPT_S if deadline is None else deadline - time.monotonic()
        try:
            session = zenoh.open(build_config(settings, max(0.05, min(_ATTEMPT_S, left))))
        except zenoh.ZError as exc:
            unreachable = "unable to connect" in str(exc).lower()
            if not unreachable or (deadline is not None and time.monotonic() >= deadline):
                raise ConnectError(_no_router(settings, exc)) from exc
            if not warned:
                log.warning("waiting for a zenoh router at %s", ", ".join(settings.endpoints))
                warned = True
            continue
        log.debug("zenoh session %s open (%s)", session.zid(), settings.mode)
        return session


def _no_router(settings: ZenohSettings, exc: Exception) -> str:
    where = ", ".join(settings.endpoints or settings.listen_endpoints) or "the configured endpoints"
    reason = str(exc).split(" at /")[0]
    return f"cannot open a zenoh session ({settings.mode}) at {where}: {reason}"
