"""The attack suite: what a process that reaches the router can try, against a real fleet.

Secure mode: `fleet up` with a `security:` section (mutual TLS, ACL generated from the fleet
file), certificates from fleet_cli.tlscerts, the attackers' sessions holding real certificates
(an operator's, a robot's, one the CA signed for a robot not in the fleet). Plain mode: the same
attacks on a loopback router. Every attack is a function returning what it achieved (None: it
was refused or had no effect). In the secure mode each must fail; in the plain mode those the
receivers refuse must fail (backend code, card/state from another session, forged events) and
the rest get through, as deploy/README.md says ("the plain mode trusts its network"). After
each attack a mission still succeeds.
"""

from __future__ import annotations

import shutil
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import msgpack
import pytest
import yaml
import zenoh
from fleetproc import Fleet, robot, wait_until
from test_runtime_mission import CUP_TO_2, SITE, run_mission

from fleet_bus.client import FleetClient
from fleet_bus.registry import FleetRegistry
from fleet_bus.secure import ROLES, client_config, write_json5
from fleet_bus.zenoh_config import open_session, settings_from
from fleet_observer.store import Store
from protocol import messages as M
from protocol.codec import VERSION, encode
from protocol.keys import Keys
from protocol.site import RobotCard

pytestmark = [pytest.mark.integration, pytest.mark.slow]

DOG = robot("ro_dog1", "position#1", kind="dog", skills=["moveto(name, position#x)"],
            durations={"moveto": 0.6})
ARM = robot("ro_arm1", "position#3", kind="arm", skills=["pick(name)", "place(position#x)"])
GHOST = "ro_ghost"  # a certificate the CA signed, for a robot not in the fleet file


@dataclass
class Target:
    """One running fleet and how an attacker joins it: as `who` (a certificate name) or plain."""

    mode: str
    fleet: Fleet
    keys: Keys
    db: Path
    certs: Path | None = None
    sessions: list = field(default_factory=list)
    planner_log: Path = Path()
    program: str = "fleet"
    cup: str = "position#3"

    def open(self, who: str) -> zenoh.Session:
        values: dict = {"connect_timeout_s": 10.0}
        if self.certs is None:
            values["connect"] = [self.fleet.endpoint]
        else:
            path = self.fleet.tmp / "clients" / f"{who}.json5"
            write_json5(path, client_config(self.certs, who, [f"tls/127.0.0.1:{self.fleet.port}"]))
            values["config_file"] = str(path)
        session = open_session(settings_from(values, env={}))
        self.sessions.append(session)
        return session

    def operator(self) -> FleetClient:
        return FleetClient(self.open("operator"), self.keys)

    def registry(self) -> FleetRegistry:
        reg = FleetRegistry(self.open("operator"), self.keys).start()
        self.fleet.closers.append(reg.close)
        return reg

    def whole(self, timeout: float = 15.0) -> FleetRegistry:
        reg = self.registry()
        assert reg.wait_for(lambda r: {"ro_dog1", "ro_arm1"} <= set(r), timeout), reg.robots()
        return reg

    def goal(self) -> list[M.GoalSpec]:
        """The cup goes to position#2 and back, so every mission has work to do."""
        return CUP_TO_2 if self.cup == "position#3" else BACK

    def succeeded(self, status: M.MissionStatus) -> M.MissionStatus:
        assert status.state == M.MissionState.SUCCEEDED, status
        self.cup = "position#2" if self.cup == "position#3" else "position#3"
        return status

    def mission_succeeds(self) -> M.MissionStatus:
        assert wait_until(self._planner_trusts_all, 15), self.planner_log.read_text()[-3000:]
        session = self.open("operator")
        status = run_mission(FleetClient(session, self.keys), goals=self.goal())
        assert status.submitted_by == str(session.zid())  # the planner records who asked
        return self.succeeded(status)

    def _planner_trusts_all(self) -> bool:
        """No robot is conflicted in the planner's own registry (by its log)."""
        log = self.planner_log.read_text(errors="replace")
        return all(log.count(f"{n} conflicted:") == log.count(f"{n} usable again")
                   for n in ("ro_dog1", "ro_arm1"))


BACK = [M.GoalSpec.parse("obj_cup@position#3")]


# the fleets

def _site(tmp: Path) -> Path:
    path = tmp / "site.yaml"
    path.write_text(yaml.safe_dump(SITE))
    return path


def _program(request) -> str:
    if request.param == "zenohd" and shutil.which("zenohd") is None:
        pytest.skip("zenohd is not on PATH (cargo install zenohd --version 1.10.2 --locked)")
    return request.param


ROUTERS = ["fleet", "zenohd"]  # `fleet router` (Python zenoh) and Eclipse's zenohd binary


@pytest.fixture(scope="module", params=ROUTERS)
def secure(request, tmp_path_factory) -> Target:
    program = _program(request)
    if shutil.which("openssl") is None:
        pytest.skip("openssl is not installed: fleet certs needs it")
    from fleet_cli.tlscerts import make

    tmp = tmp_path_factory.mktemp(f"secure-{program}")
    with Fleet(tmp) as fleet:
        certs = tmp / "certs"
        make(certs, [*ROLES, "ro_dog1", "ro_arm1", GHOST])
        spec = {"namespace": fleet.namespace, "security": {"certs": str(certs)},
                "router": {"listen": [f"tls/127.0.0.1:{fleet.port}"], "program": program},
                "observer": {"db": str(tmp / "fleet.db")},
                "planner": {"site": str(_site(tmp)), "warm_up": False},
                "agents": [{**DOG, "namespace": fleet.namespace},
                           {**ARM, "namespace": fleet.namespace}],
                "ready_timeout_s": 60}
        (tmp / "fleet.yaml").write_text(yaml.safe_dump(spec))
        up = fleet.spawn("up", "up", str(tmp / "fleet.yaml"), "--logs", str(tmp / "logs"))
        assert up.wait_log("is up", 120), up.log()
        target = Target("secure", fleet, Keys(fleet.namespace), tmp / "fleet.db", certs,
                        planner_log=tmp / "logs" / "planner.log", program=program)
        fleet.closers.append(lambda: [s.close() for s in target.sessions])
        yield target


@pytest.fixture(scope="module", params=ROUTERS)
def plain(request, tmp_path_factory) -> Target:
    program = _program(request)
    tmp = tmp_path_factory.mktemp(f"plain-{program}")
    with Fleet(tmp) as fleet:
        fleet.spawn("router", "router", "--program", program, "--listen", fleet.endpoint).ready()
        fleet.observer(tmp / "fleet.db")
        planner = fleet.planner(_site(tmp))
        fleet.agents(DOG, ARM)
        target = Target("plain", fleet, Keys(fleet.namespace), tmp / "fleet.db",
                        planner_log=planner.log_path, program=program)
        fleet.closers.append(lambda: [s.close() for s in target.sessions])
        yield target


# the attacks: each returns what it achieved, None when refused or without effect

def code_in_backend_name(t: Target) -> str | None:
    marker = t.fleet.tmp / "pwned"
    raw = msgpack.packb({"v": VERSION, "t": "MissionRequest", "d": {
        "task": "x", "goals": ["obj_cup@position#2"], "backend": f"os:system,command=touch {marker}"}})
    replies = list(t.open("operator").get(t.keys.mission_submit(), payload=raw, timeout=5))
    if any(r.ok is not None for r in replies) or marker.exists():
        return "the planner accepted a backend naming code"
    return None


def direct_skill_call(t: Target) -> str | None:
    # Any answer, even an error, means the call reached the robot without the planner.
    replies = list(t.open("operator").get(t.keys.robot_skill("ro_arm1", "pick"),
                                          payload=b"not a tool call", timeout=2))
    return "the arm answered a call that did not come from the planner" if replies else None


def fake_robot(t: Target) -> str | None:
    name = "ro_fake"
    card = RobotCard(name=name, kind="dog", skills=["moveto(name, position#x)"], workload=10**6,
                     position="position#1")
    attacker = t.open(GHOST)
    key = t.keys.robot_card(name)
    with attacker.liveliness().declare_token(t.keys.robot_alive(name)), \
            attacker.declare_queryable(key, lambda q: q.reply(key, encode(card))):
        reg = t.registry()
        seen = reg.wait_for(lambda r: name in r, 3)
    return f"{name} joined the fleet" if seen else None


def shadow_queryable(t: Target) -> str | None:
    calls: list[str] = []
    key = t.keys.robot_skill("ro_arm1", "pick")
    shadow = t.open("ro_dog1")  # a fleet robot's certificate, answering another robot's skill
    with shadow.declare_queryable(key, lambda q: (calls.append("x"), q.reply(key, b"done"))):
        t.whole()
        t.mission_succeeds()
        prober = t.open("planner")  # whoever may call robots: does the shadow answer it?
        answered = wait_until(lambda: bool(list(prober.get(
            key, payload=b"probe", target=zenoh.QueryTarget.ALL, timeout=1))) and calls, 2)
    return f"the shadow answered {len(calls)} call(s) for ro_arm1" if answered else None


def card_overwrite(t: Target) -> str | None:
    forged = RobotCard(name="ro_arm1", kind="arm", skills=["pick(name)", "place(position#x)"],
                       workload=999_999, position="position#3")
    reg = t.whole()
    attacker = t.open("ro_dog1")  # another robot writing the arm's card
    for _ in range(3):
        attacker.put(t.keys.robot_card("ro_arm1"), encode(forged))
    taken = wait_until(lambda: (reg.card("ro_arm1") or forged).workload == 999_999, 2)
    if taken:
        return "the forged card was taken"
    assert reg.wait_for(lambda r: "ro_arm1" in r, 10), reg.conflicted()  # usable again
    return None


def second_session_with_cert(t: Target) -> str | None:
    """A second session with ro_dog1's own certificate claims more skills and load for it."""
    inflated = RobotCard(name="ro_dog1", kind="dog", workload=100_000, position="position#3",
                         skills=["moveto(name, position#x)", "pick(name)", "place(position#x)"])
    reg = t.whole()
    twin = t.open("ro_dog1")
    key = t.keys.robot_card("ro_dog1")
    with twin.declare_queryable(key, lambda q: q.reply(key, encode(inflated))):
        twin.put(key, encode(inflated))
        conflicted = wait_until(lambda: "ro_dog1" in reg.conflicted(), 5)
        taken = "pick" in ((reg.card("ro_dog1") or inflated).skill_names if not conflicted
                           else [])
        if conflicted:  # the operator sees it
            shown = _fleet_robots(t)
            assert "CONFLICTED ro_dog1" in shown, shown
    twin.close()
    if taken:
        return "the inflated card was taken"
    assert conflicted, "the second session was neither refused nor noticed"
    assert reg.wait_for(lambda r: "ro_dog1" in r, 10), reg.conflicted()  # usable again
    return None


def _fleet_robots(t: Target) -> str:
    import subprocess
    import sys

    from fleetproc import ROOT, child_env

    if t.certs is None:
        link = ["--connect", t.fleet.endpoint]
    else:
        t.open("operator")  # writes the operator's client file
        link = ["--zenoh-config", str(t.fleet.tmp / "clients" / "operator.json5")]
    done = subprocess.run([sys.executable, "-m", "fleet_cli", "robots", "-n", t.keys.namespace,
                           "--wait-s", "1.5", *link], cwd=ROOT, env=child_env(),
                          capture_output=True, text=True, timeout=60)
    return done.stdout + done.stderr


def forged_events(t: Target) -> str | None:
    forger = t.open("operator")
    fake = M.MissionEvent(mission_id="m-forged", seq=0, event=M.Ended(
        state=M.MissionState.SUCCEEDED, reason="forged"))
    for _ in range(3):
        forger.put(t.keys.mission_event("m-forged"), encode(fake))
    real = t.mission_succeeds()
    with Store.reader(t.db) as store:
        assert wait_until(lambda: len(store.events(real.mission_id)) == len(real.events), 10)
        stored = store.events("m-forged")
    return f"the observer stored {len(stored)} forged event(s)" if stored else None


def foreign_cancel(t: Target) -> str | None:
    client = t.operator()
    accepted = client.submit(M.MissionRequest(goals=t.goal()))
    intruder = t.open("ro_arm1")  # a robot has no business cancelling missions
    list(intruder.get(t.keys.mission_cancel(accepted.mission_id),
                      payload=encode(M.Cancel(reason="intruder")), timeout=2))
    assert wait_until(lambda: client.status(accepted.mission_id).state.finished, 30)
    status = client.status(accepted.mission_id)
    if status.state == M.MissionState.CANCELLED:
        assert status.cancelled_by == "unstamped" and "(by session unstamped)" in status.reason
        return "a robot cancelled a mission"
    t.succeeded(status)
    return None


def wildcard_read(t: Target) -> str | None:
    heard: list[str] = []
    subs = [s.declare_subscriber("**", lambda x: heard.append(str(x.key_expr)))
            for s in (t.open("operator"), t.open("ro_arm1"))]
    try:
        t.whole()
        t.mission_succeeds()
    finally:
        for sub in subs:
            sub.undeclare()
    return f"read {len(set(heard))} keys with '**'" if heard else None


ATTACKS: dict[str, tuple[Callable[[Target], str | None], bool]] = {
    # name: (attack, refused in the plain mode too)
    "code in backend name": (code_in_backend_name, True),
    "direct skill call": (direct_skill_call, False),
    "fake robot": (fake_robot, False),
    "shadow queryable": (shadow_queryable, False),
    "card overwrite": (card_overwrite, True),
    "second session with a robot's certificate": (second_session_with_cert, True),
    "forged events": (forged_events, True),
    "foreign cancel": (foreign_cancel, False),
    "wildcard read of everything": (wildcard_read, False),
}


@pytest.mark.parametrize("name", list(ATTACKS))
def test_secure_mode_refuses(secure, name):
    achieved = ATTACKS[name][0](secure)
    print(f"\nsecure {secure.program} | {name}: {achieved or 'refused / no effect'}")
    assert achieved is None, achieved
    secure.mission_succeeds()


@pytest.mark.parametrize("name", list(ATTACKS))
def test_plain_mode(plain, name):
    attack, refused = ATTACKS[name]
    achieved = attack(plain)
    print(f"\nplain {plain.program} | {name}: {achieved or 'refused / no effect'}")
    if refused:
        assert achieved is None, achieved
    else:  # deploy/README: the plain mode trusts its network; if this changes, say so there
        assert achieved, f"{name} no longer gets through the plain mode: update deploy/README"


def test_plain_mode_still_runs_missions_after_the_attacks(plain):
    plain.mission_succeeds()


def test_hot_add_in_secure_mode(secure):
    """`fleet join` adds a certified robot; the router restarts with it in its ACL."""
    import subprocess
    import sys

    from fleetproc import ROOT, child_env

    spec = {**robot("ro_car1", "position#2", kind="car", skills=["moveto(name, position#x)"]),
            "namespace": secure.keys.namespace}
    path = secure.fleet.tmp / "ro_car1.yaml"
    path.write_text(yaml.safe_dump(spec))
    done = subprocess.run([sys.executable, "-m", "fleet_cli", "join", str(path), "--run",
                           str(secure.fleet.tmp / "logs")], cwd=ROOT, env=child_env(),
                          capture_output=True, text=True, timeout=90)
    assert done.returncode == 0, done.stdout + done.stderr
    print("\n" + done.stdout.strip())
    assert "fleet whole again" in done.stdout
    reg = secure.registry()
    assert reg.wait_for(lambda r: {"ro_dog1", "ro_arm1", "ro_car1"} <= set(r), 10)
    secure.mission_succeeds()

