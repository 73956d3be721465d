"""deploy/ security configs for real: mutual TLS and access control on a `fleet router` process.

Certificates come from deploy/tls/make-certs.sh (openssl) in a tmp dir; each router and client
config is the deploy file itself with only its certificate paths and endpoint pointed at the
tmp dir and a free loopback port. Clients open their sessions through the fleet's one config
builder (fleet_bus.zenoh_config) with `config_file`, as `--zenoh-config` does.
"""

from __future__ import annotations

import shutil
import subprocess
import threading
from pathlib import Path

import pytest
import yaml
import zenoh
from fleetproc import ROOT, Fleet, wait_until

from fleet_bus.client import FleetClient
from fleet_bus.zenoh_config import ConnectError, open_session, settings_from
from fleet_observer.store import Store
from protocol import messages as M
from protocol.keys import Keys

DEPLOY = ROOT / "deploy"
MAKE_CERTS = DEPLOY / "tls" / "make-certs.sh"
CERT_DIR = "/etc/fleet/tls"
KEYS = Keys("fleet/default")  # the namespace the ACL file is written for
ROLES = ("ro_dog1", "ro_arm1", "planner", "observer", "operator")
SITE = {"workspaces": [{"name": "ws_ground", "positions": ["position#1", "position#2"]},
                       {"name": "ws_table", "positions": ["position#3"]}],
        "objects": [{"name": "obj_cup", "position": "position#3", "weight": 200}]}


def test_every_deploy_config_loads_in_zenoh():
    files = sorted(DEPLOY.glob("*.json5"))
    assert {f.name for f in files} >= {"zenohd.json5", "zenohd-tls.json5", "zenohd-acl.json5",
                                       "robot-tls.json5"}
    for path in files:
        zenoh.Config.from_file(str(path))  # raises on an unknown key or a wrong type


def test_deploy_files_say_what_they_promise():
    for name in ("zenohd-tls.json5", "zenohd-acl.json5"):
        conf = zenoh.Config.from_file(str(DEPLOY / name))
        assert conf.get_json("transport/link/tls/enable_mtls") == "true", name
        assert conf.get_json("transport/link/protocols") == '["tls"]', name
        assert conf.get_json("scouting/multicast/enabled") == "false", name
    acl = zenoh.Config.from_file(str(DEPLOY / "zenohd-acl.json5"))
    assert acl.get_json("access_control/enabled") == "true"
    assert acl.get_json("access_control/default_permission") == '"deny"'
    client = zenoh.Config.from_file(str(DEPLOY / "robot-tls.json5"))
    assert client.get_json("transport/link/tls/enable_mtls") == "true"  # or no cert is sent


# certificates and configs in tmp

@pytest.fixture(scope="module")
def certs(tmp_path_factory) -> Path:
    if shutil.which("openssl") is None:
        pytest.skip("openssl is not installed: deploy/tls/make-certs.sh needs it")
    out = tmp_path_factory.mktemp("certs")
    _make_certs(out / "fleet", *ROLES)
    _make_certs(out / "rogue", "ro_dog1")  # the right CN, signed by another CA
    return out


def _make_certs(out: Path, *names: str) -> None:
    done = subprocess.run(["bash", str(MAKE_CERTS), str(out), *names], capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert all((out / f"{n}.key").is_file() for n in ("ca", "router", *names))


def _adapt(source: str, out: Path, swaps: dict[str, str]) -> Path:
    """The deploy file `source` with each key of `swaps` (which must occur) replaced."""
    text = (DEPLOY / source).read_text()
    for old, new in swaps.items():
        assert old in text, f"{source} no longer contains {old!r}"
        text = text.replace(old, new)
    out.write_text(text)
    return out


def _router_file(fleet: Fleet, source: str, certs: Path) -> Path:
    return _adapt(source, fleet.tmp / f"router-{source}", {
        CERT_DIR: str(certs / "fleet"), "tls/0.0.0.0:7447": _endpoint(fleet)})


def _client_file(fleet: Fleet, certs: Path, name: str, cert_dir: str = "fleet") -> Path:
    """robot-tls.json5 for `name`: the fleet's CA, and name's certificate from `cert_dir`."""
    path = _adapt("robot-tls.json5", fleet.tmp / f"client-{name}-{cert_dir}.json5", {
        "tls/fleet-router.lan:7447": _endpoint(fleet), "ro_dog1": name,
        f"{CERT_DIR}/ca.crt": str(certs / "fleet" / "ca.crt"), CERT_DIR: str(certs / cert_dir)})
    return path


def _no_cert_file(fleet: Fleet, certs: Path) -> Path:
    path = _client_file(fleet, certs, "ro_dog1")
    lines = [line for line in path.read_text().splitlines() if "connect_" not in line]
    path.write_text("\n".join(lines).replace("enable_mtls: true", "enable_mtls: false"))
    return path


def _endpoint(fleet: Fleet) -> str:
    return f"tls/127.0.0.1:{fleet.port}"


ROUTERS = ["fleet", "zenohd"]  # `fleet router` (Python zenoh) and Eclipse's zenohd binary


def _program(request) -> str:
    if request.param == "zenohd" and shutil.which("zenohd") is None:
        pytest.skip("zenohd is not on PATH (cargo install zenohd --version 1.10.2 --locked)")
    return request.param


def _router(fleet: Fleet, source: str, certs: Path, program: str = "fleet"):
    proc = fleet.spawn("router", "router", "--program", program, "--zenoh-config",
                       str(_router_file(fleet, source, certs)))
    return proc.ready()


class Clients:
    """One test's client sessions, each opened from a config file and closed at its end."""

    def __init__(self, fleet: Fleet, certs: Path) -> None:
        self.fleet, self.certs, self.sessions = fleet, certs, []

    def open(self, config_file: Path, timeout_s: float = 10.0) -> zenoh.Session:
        session = open_session(settings_from({"config_file": str(config_file),
                                              "connect_timeout_s": timeout_s}, env={}))
        self.sessions.append(session)
        return session

    def of(self, *names: str) -> list[zenoh.Session]:
        return [self.open(_client_file(self.fleet, self.certs, n)) for n in names]

    def close(self) -> None:
        for session in self.sessions:
            session.close()


def _routed(tmp_path_factory, certs: Path, source: str, program: str):
    with Fleet(tmp_path_factory.mktemp(source.split(".")[0] + "-" + program)) as fleet:
        _router(fleet, source, certs, program)
        yield fleet


@pytest.fixture(scope="module", params=ROUTERS)
def tls_fleet(request, tmp_path_factory, certs):
    yield from _routed(tmp_path_factory, certs, "zenohd-tls.json5", _program(request))


@pytest.fixture(scope="module", params=ROUTERS)
def acl_fleet(request, tmp_path_factory, certs):
    yield from _routed(tmp_path_factory, certs, "zenohd-acl.json5", _program(request))


@pytest.fixture
def tls(tls_fleet, certs):
    clients = Clients(tls_fleet, certs)
    yield clients
    clients.close()


@pytest.fixture
def acl(acl_fleet, certs):
    clients = Clients(acl_fleet, certs)
    yield clients
    clients.close()


# mutual TLS

def test_tls_router_serves_clients_with_fleet_certificates(tls):
    router = tls.fleet.procs[0]
    assert f"listening on {_endpoint(tls.fleet)}" in router.log()  # the file's, with no --listen
    robot, planner = tls.of("ro_dog1", "planner")
    got: list[str] = []
    heard = threading.Event()
    key, card = KEYS.robot_state("ro_dog1"), KEYS.robot_card("ro_dog1")
    with robot.declare_subscriber(key, lambda s: (got.append(s.payload.to_string()), heard.set())), \
            robot.declare_queryable(card, lambda q: q.reply(card, "card")):
        assert wait_until(lambda: _put_heard(planner, key, heard), 5)
        assert _answers(planner, card, 5.0) == ["card"]
    assert got and set(got) == {"over tls"}


def _put_heard(session: zenoh.Session, key: str, heard: threading.Event) -> bool:
    session.put(key, "over tls")  # again until the subscription has reached the router
    return heard.wait(0.2)


@pytest.mark.parametrize("client", ["no certificate", "another CA's certificate", "plain tcp"])
def test_tls_router_refuses_clients_without_a_fleet_certificate(tls, client):
    fleet, certs = tls.fleet, tls.certs
    if client == "no certificate":
        path = _no_cert_file(fleet, certs)
    elif client == "another CA's certificate":
        path = _client_file(fleet, certs, "ro_dog1", "rogue")
    else:
        path = fleet.tmp / "plain.json5"
        path.write_text(f'{{mode: "client", connect: {{endpoints: ["tcp/127.0.0.1:{fleet.port}"]}},'
                        f' scouting: {{multicast: {{enabled: false}}}}}}')
    with pytest.raises(ConnectError, match="cannot open a zenoh session"):
        tls.open(path, timeout_s=0.5)
    assert tls.of("ro_dog1")  # the router still serves the fleet


# access control by certificate common name

def test_acl_robot_writes_only_its_own_keys(acl):
    dog, arm, observer = acl.of("ro_dog1", "ro_arm1", "observer")
    states: list[tuple[str, str]] = []
    alive: list[str] = []
    with observer.declare_subscriber(KEYS.any_robot_state(), lambda s: states.append(
            (str(s.key_expr), s.payload.to_string()))), \
            observer.liveliness().declare_subscriber(
                KEYS.any_robot_alive(), lambda s: alive.append(str(s.key_expr)), history=True), \
            dog.liveliness().declare_token(KEYS.robot_alive("ro_arm1")), \
            dog.liveliness().declare_token(KEYS.robot_alive("ro_dog1")):
        # The forged put goes first on the same session: had it passed, it would come first.
        def sent() -> bool:
            dog.put(KEYS.robot_state("ro_arm1"), "forged by ro_dog1")
            dog.put(KEYS.robot_state("ro_dog1"), "dog")
            arm.put(KEYS.robot_state("ro_arm1"), "arm")
            return {"dog", "arm"} <= {p for _k, p in states}
        assert wait_until(sent, 5, step=0.2), states
        assert wait_until(lambda: KEYS.robot_alive("ro_dog1") in alive, 5), alive
    assert (KEYS.robot_state("ro_dog1"), "dog") in states
    assert (KEYS.robot_state("ro_arm1"), "arm") in states
    assert all(p != "forged by ro_dog1" for _k, p in states), states
    # not the token it declared for ro_arm1; ro_dog1's own may come twice (history and live,
    # or its undeclaration as the tokens close before the subscriber)
    assert set(alive) == {KEYS.robot_alive("ro_dog1")}, alive


def test_acl_only_the_planner_calls_robot_skills_and_robots_read_the_site(acl):
    dog, arm, planner, operator = acl.of("ro_dog1", "ro_arm1", "planner", "operator")
    pick, moveto, card = (KEYS.robot_skill("ro_arm1", "pick"), KEYS.robot_skill("ro_dog1", "moveto"),
                          KEYS.robot_card("ro_dog1"))
    with arm.declare_queryable(pick, lambda q: q.reply(pick, "arm")), \
            dog.declare_queryable(pick, lambda q: q.reply(pick, "impostor")), \
            dog.declare_queryable(moveto, lambda q: q.reply(moveto, "dog")), \
            dog.declare_queryable(card, lambda q: q.reply(card, "card")), \
            planner.declare_queryable(KEYS.site(), lambda q: q.reply(KEYS.site(), "site")):
        assert wait_until(lambda: _answers(planner, moveto, 1.0) == ["dog"], 5)
        assert _answers(planner, pick, 1.0) == ["arm"]  # never the impostor's queryable
        assert _answers(operator, moveto, 1.0) == []  # operators go through the planner
        assert _answers(arm, moveto, 1.0) == []  # one robot cannot call another
        assert _answers(arm, card, 1.0) == []
        assert _answers(operator, card, 2.0) == ["card"]  # the watchers read cards
        assert _answers(dog, KEYS.site(), 2.0) == ["site"]  # robots read the site


def _answers(session: zenoh.Session, key: str, timeout: float) -> list[str]:
    return sorted(r.ok.payload.to_string() for r in session.get(key, timeout=timeout) if r.ok)


@pytest.fixture(params=ROUTERS)
def program(request) -> str:
    return _program(request)


def test_acl_fleet_runs_a_mission_behind_tls_and_acl(tmp_path, certs, program):
    """The policy is complete: planner, agents and operator work through it end to end."""
    with Fleet(tmp_path) as fleet:
        clients = Clients(fleet, certs)
        fleet.closers.append(clients.close)
        _run_mission(fleet, clients, program)


def test_the_plain_deploy_config_serves_a_fleet(tmp_path, program):
    with Fleet(tmp_path) as fleet:
        path = _adapt("zenohd.json5", tmp_path / "zenohd.json5",
                      {"tcp/0.0.0.0:7447": fleet.endpoint})
        fleet.spawn("router", "router", "--program", program, "--zenoh-config", str(path)).ready()
        heard = threading.Event()
        a, b = fleet.session(), fleet.session()
        with b.declare_subscriber(KEYS.site(), lambda _s: heard.set()):
            assert wait_until(lambda: (a.put(KEYS.site(), b"x"), heard.wait(0.2))[1], 5)


def _run_mission(fleet: Fleet, clients: Clients, program: str = "fleet") -> None:
    site = fleet.tmp / "site.yaml"
    site.write_text(yaml.safe_dump(SITE))
    client = {n: _client_file(fleet, clients.certs, n) for n in ROLES}
    procs = [fleet.spawn("router", "router", "--program", program, "--zenoh-config",
                         str(_router_file(fleet, "zenohd-acl.json5", clients.certs))),
             planner := fleet.spawn("planner", "planner", "--site", str(site), "--no-warm-up",
                                    "--zenoh-config", str(client["planner"])),
             fleet.spawn("observer", "observer", "--db", str(db := fleet.tmp / "fleet.db"),
                         "--zenoh-config", str(client["observer"]))]
    for name, position, skills in (("ro_dog1", "position#1", ["moveto(name, position#x)"]),
                                   ("ro_arm1", "position#3", ["pick(name)", "place(position#x)"])):
        spec = {"name": name, "position": position, "workload": 1000, "skills": skills,
                "driver": {"type": "kinematic", "default_s": 0.05}, "state_period_s": 0.5,
                "namespace": KEYS.namespace, "zenoh": {"config_file": str(client[name])}}
        (robot_file := fleet.tmp / f"{name}.yaml").write_text(yaml.safe_dump(spec))
        procs.append(fleet.spawn(f"agent-{name}", "agent", "--config", str(robot_file)))
    fleet.ready(*procs)
    fleet.joined(planner, "ro_dog1", "ro_arm1")
    operator = FleetClient(clients.of("operator")[0], KEYS)
    accepted = operator.submit(M.MissionRequest(goals=[M.GoalSpec.parse("obj_cup@position#2")]))
    assert wait_until(lambda: operator.status(accepted.mission_id).state.finished, 30)
    status = operator.status(accepted.mission_id, with_events=True)
    assert status.state == "succeeded", (status, planner.log())
    assert [m.mission_id for m in operator.missions()] == [accepted.mission_id]
    assert wait_until(lambda: _recorded(db, accepted.mission_id) == len(status.events), 10)


def _recorded(db: Path, mission_id: str) -> int:
    """How many of the mission's events the observer has stored, once it saw the mission end."""
    with Store.reader(db) as store:
        row = store.mission(mission_id)
        return len(store.events(mission_id)) if row and row.state == "succeeded" else -1


# settings apply to the role they name

def test_a_router_ignores_the_clients_connect_variable_and_never_dials_itself():
    from fleet_bus.zenoh_config import settings_from

    env = {"FLEET_ZENOH_CONNECT": "tcp/127.0.0.1:7447", "FLEET_ZENOH_MODE": "client"}
    router = settings_from({"mode": "router"}, env=env)
    assert router.mode == "router" and router.connect == ()
    assert settings_from({}, env=env).endpoints == ("tcp/127.0.0.1:7447",)  # clients take it
    itself = settings_from({"mode": "router", "listen": ["tcp/127.0.0.1:7447"],
                            "connect": ["tcp/127.0.0.1:7447", "tcp/10.0.0.9:7447"]}, env={})
    assert itself.connect == ("tcp/10.0.0.9:7447",)


def test_a_zenoh_file_brings_its_own_endpoints_over_a_robot_files_connect(tmp_path):
    from fleet_bus.zenoh_config import ZenohConfigError, settings_from

    tls = tmp_path / "robot-tls.json5"
    tls.write_text((DEPLOY / "robot-tls.json5").read_text())
    section = yaml.safe_load((DEPLOY / "robots" / "ro_dog1.yaml").read_text())["zenoh"]
    assert section["connect"] == ["tcp/127.0.0.1:7447"]  # the example robot file's
    settings = settings_from({"config_file": str(tls)}, section, env={})
    assert settings.endpoints == ("tls/fleet-router.lan:7447",)
    with pytest.raises(ZenohConfigError, match="allows only tls/ links, but tcp/127.0.0.1:7447"):
        settings_from({"config_file": str(tls), "connect": ["tcp/127.0.0.1:7447"]}, env={})


def test_the_plain_mode_stays_on_loopback_and_warns_beyond_it(tmp_path):
    from fleet_bus.zenoh_config import plain_exposure, settings_from

    assert settings_from({"mode": "router"}, env={}).listen_endpoints == ("tcp/127.0.0.1:7447",)
    assert plain_exposure(settings_from({"mode": "router"}, env={})) == []
    wide = settings_from({"mode": "router", "listen": ["tcp/0.0.0.0:7447", "tls/0.0.0.0:7448"]},
                         env={})
    assert plain_exposure(wide) == ["tcp/0.0.0.0:7447"]
    with Fleet(tmp_path) as fleet:  # a real router told to listen wide, FLEET_ZENOH_CONNECT set
        from fleetproc import child_env

        env = child_env(FLEET_ZENOH_CONNECT=f"tcp/127.0.0.1:{fleet.port}")
        router = fleet.spawn("router", "router", "--listen", f"tcp/0.0.0.0:{fleet.port}", env=env)
        router.ready()
        assert "WITHOUT TLS" in router.log()
        session = fleet.session()
        assert session.info.routers_zid(), router.log()
        assert "unable to connect" not in router.log().lower()


def test_the_example_acl_is_the_one_fleet_up_generates():
    from fleet_bus.secure import example_router_file

    assert (DEPLOY / "zenohd-acl.json5").read_text() == example_router_file(), \
        "regenerate it: python -m fleet_bus.secure > deploy/zenohd-acl.json5"
