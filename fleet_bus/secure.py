"""The secure mode's zenoh configs: mutual TLS, and an ACL generated from who is in the fleet.

`fleet up` with a `security:` section writes these as JSON5 files (JSON is JSON5) next to its
logs: one for the router (TLS listener, mutual TLS, access control, default deny) and one per
node (its own certificate and key). Certificates come from `fleet certs` (CN = role or robot
name; the ACL's subjects match that CN). The trust model in words: deploy/README.md.

| subject | may |
|---|---|
| robot `ro_X` | its own `NS/robot/ro_X/**` (token, queryables, puts, replies; receives calls there),
  its readiness token, its sim channel `NS/sim/robot/ro_X/*`, ask the sim world and read the site |
| `planner` | watch; call robots; serve `NS/mission/**`, `NS/planner/**`, the site; publish events |
| `observer` | watch: robots' tokens, cards, states, mission events and statuses, the site |
| `operator` | watch; submit, answer and cancel missions (only through the planner) |
| `sim` | own `NS/sim/**` (the world process), read the site |

Limits (zenoh 1.10): a subject matches whole certificate CNs, so every robot has its own
subject and rules (generated here); zenoh reads the ACL only when the router starts, so adding
a robot restarts the router (clients reconnect by themselves, see deploy/README).
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from protocol.keys import Keys

ROLES = ("planner", "observer", "operator", "sim")  # the certificates every secure fleet has
ROUTER = "router"
_CLIENT_TOKENS = ("liveliness_token", "declare_queryable", "put", "delete", "reply")


def cert_files(certs: Path, name: str) -> tuple[Path, Path]:
    return certs / f"{name}.crt", certs / f"{name}.key"


def _tls(certs: Path, name: str, *, listen: bool) -> dict[str, Any]:
    crt, key = cert_files(certs, name)
    side = "listen" if listen else "connect"
    return {"root_ca_certificate": str(certs / "ca.crt"), f"{side}_certificate": str(crt),
            f"{side}_private_key": str(key), "enable_mtls": True,
            "close_link_on_expiration": True, **({} if listen else {"verify_name_on_connect": True})}


def router_config(certs: Path, listen: Iterable[str], namespace: str, robots: Iterable[str],
                  lease_ms: int = 3000) -> dict[str, Any]:
    """The router: tls/ links only, clients must show a certificate of the CA, ACL on."""
    return {"mode": "router", "listen": {"endpoints": list(listen)},
            "scouting": {"multicast": {"enabled": False}},
            "transport": {"link": {"protocols": ["tls"],
                                   "tx": {"lease": lease_ms, "keep_alive": 4},
                                   "tls": _tls(certs, ROUTER, listen=True)}},
            "plugins_loading": {"enabled": False},
            "access_control": acl(Keys(namespace), sorted(robots))}


def client_config(certs: Path, name: str, connect: Iterable[str]) -> dict[str, Any]:
    """A node (role or robot `name`) joining that router with its own certificate."""
    return {"mode": "client", "connect": {"endpoints": list(connect)},
            "scouting": {"multicast": {"enabled": False}},
            "transport": {"link": {"protocols": ["tls"], "tls": _tls(certs, name, listen=False)}}}


def write_json5(path: Path, config: dict[str, Any]) -> Path:
    """Write a config (mode 0600: it names key files) and return its path."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(config, indent=2))
    path.chmod(0o600)
    return path


def _rule(rid: str, flow: str, messages: list[str], keys: list[str]) -> dict[str, Any]:
    return {"id": rid, "permission": "allow", "flows": [flow], "messages": messages,
            "key_exprs": keys}


def _robot_rules(k: Keys, name: str) -> list[dict[str, Any]]:
    own, sim = f"{k.namespace}/robot/{name}/**", f"{k.namespace}/sim/robot/{name}"
    return [
        _rule(f"{name}-own", "ingress", list(_CLIENT_TOKENS), [own]),
        _rule(f"{name}-ready", "ingress", ["liveliness_token"], [k.ready("agent", name)]),
        _rule(f"{name}-calls", "egress", ["query"], [own]),
        _rule(f"{name}-sim-out", "ingress", ["put"], [f"{sim}/cmd"]),
        _rule(f"{name}-sim-in", "ingress", ["declare_subscriber"], [f"{sim}/obs"]),
        _rule(f"{name}-sim-obs", "egress", ["put"], [f"{sim}/obs"]),
        _rule(f"{name}-sim-learn", "egress", ["declare_subscriber"], [f"{sim}/cmd"]),
    ]


def _shared_rules(k: Keys) -> list[dict[str, Any]]:
    ns = k.namespace
    robot, mission, site = f"{ns}/robot/**", f"{ns}/mission/**", k.site()
    ready, planner, sim = f"{ns}/*/ready/*", f"{ns}/planner/**", k.any_sim()
    watched = [robot, mission, site, ready, planner]
    return [
        # robots: read the site, ask the world process, learn where their puts are wanted
        _rule("robot-ask", "ingress", ["query"], [site, f"{ns}/sim/*"]),
        _rule("robot-answers", "egress", ["reply"], [site, f"{ns}/sim/*"]),
        _rule("robot-learn-subscribers", "egress", ["declare_subscriber"], [robot]),
        # watchers: planner, observer, operator
        _rule("watch-declare", "ingress", ["declare_subscriber", "declare_liveliness_subscriber",
                                           "liveliness_query"], [robot, mission, ready, planner]),
        _rule("watch-receive", "egress", ["put", "delete", "liveliness_token", "reply"], watched),
        _rule("watch-ask", "ingress", ["query"], [k.any_robot_card(), k.any_mission_status(),
                                                  site, k.planner_info()]),
        # planner: calls robots, serves missions, its own keys and the site, publishes events
        # (a standby planner asks the active one for statuses and the belief)
        _rule("planner-call-robots", "ingress", ["query"], [robot, mission, planner]),
        _rule("planner-serve", "ingress", list(_CLIENT_TOKENS), [mission, site, planner]),
        _rule("planner-ready", "ingress", ["liveliness_token"], [k.any_ready("planner")]),
        _rule("planner-served", "egress", ["query", "declare_subscriber"], [mission, site, planner]),
        # observer: its readiness token
        _rule("observer-ready", "ingress", ["liveliness_token"], [k.any_ready("observer")]),
        # operator: submits, answers and cancels missions (robots only through the planner)
        _rule("operator-missions", "ingress", ["query"], [
            k.mission_submit(), k.any_mission_cancel(), f"{ns}/mission/*/answer"]),
        # sim world: owns NS/sim/**
        _rule("sim-own", "ingress", [*_CLIENT_TOKENS, "declare_subscriber"], [sim]),
        _rule("sim-own-out", "egress", ["put", "delete", "query", "declare_subscriber"], [sim]),
        _rule("sim-site", "ingress", ["query"], [site]),
        _rule("sim-site-reply", "egress", ["reply"], [site]),
    ]


def acl(keys: Keys, robots: list[str]) -> dict[str, Any]:
    """The access_control section for this namespace and these robots (default deny)."""
    rules = _shared_rules(keys)
    policies = [
        {"id": "robots", "rules": ["robot-ask", "robot-answers", "robot-learn-subscribers"],
         "subjects": list(robots)},
        {"id": "watchers", "rules": ["watch-declare", "watch-receive", "watch-ask"],
         "subjects": ["planner", "observer", "operator"]},
        {"id": "planner", "subjects": ["planner"], "rules": [
            "planner-call-robots", "planner-serve", "planner-ready", "planner-served"]},
        {"id": "observer", "rules": ["observer-ready"], "subjects": ["observer"]},
        {"id": "operator", "rules": ["operator-missions"], "subjects": ["operator"]},
        {"id": "sim", "rules": ["sim-own", "sim-own-out", "sim-site", "sim-site-reply"],
         "subjects": ["sim"]},
    ]
    for name in robots:
        own = _robot_rules(keys, name)
        rules += own
        policies.append({"id": f"robot-{name}", "rules": [r["id"] for r in own],
                         "subjects": [name]})
    if not robots:
        policies = [p for p in policies if p["subjects"]]
    subjects = [{"id": n, "cert_common_names": [n]} for n in (*ROLES, *robots)]
    return {"enabled": True, "default_permission": "deny", "rules": rules,
            "subjects": subjects, "policies": policies}


EXAMPLE_HEADER = """\
// The fleet's router over mutual TLS with access control for the namespace fleet/default and
// the robots ro_dog1, ro_arm1: GENERATED by fleet_bus.secure (`python -m fleet_bus.secure >
// deploy/zenohd-acl.json5`), the same rules `fleet up` writes for a fleet file with a
// security: section (tests/test_deploy_security.py checks that the two agree).
// Subjects are certificate common names (fleet certs / deploy/tls/make-certs.sh: CN = robot or
// role). Everything not allowed is denied. The policy in words: deploy/README.md, "Security".
// Flows are seen from the router: ingress = what a subject sends, egress = what the router
// hands to it. Run: zenohd -c deploy/zenohd-acl.json5, or fleet router --zenoh-config ...
"""


def example_router_file() -> str:
    """deploy/zenohd-acl.json5: the example fleet's router config, as `fleet up` makes it."""
    config = router_config(Path("/etc/fleet/tls"), ["tls/0.0.0.0:7447"], "fleet/default",
                           ["ro_dog1", "ro_arm1"])
    return EXAMPLE_HEADER + json.dumps(config, indent=2) + "\n"


if __name__ == "__main__":
    print(example_router_file(), end="")
