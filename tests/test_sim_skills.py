"""Physical skills over the real stack: a zenoh router and a `fleet sim --fast` world process
(OS processes, loopback), sim drivers in this process speaking NS/sim keys. One world serves the
whole module; each test brings its own robots (hot-added) and objects, so they do not meet.
"""

from __future__ import annotations

import math
import threading

import pytest
import yaml
from fleetproc import Fleet
from sim_site import ARM, MOVE, join_world
from sim_site import SKILL_SITE as SITE

from protocol.codec import decode, encode
from protocol.keys import Keys
from protocol.messages import ErrorReply, SkillErrorCode
from protocol.sim import Layout, LayoutQuery, ObjectStates, SpawnRequest
from robot_agent.drivers.sim import SimDriver

pytestmark = pytest.mark.integration



@pytest.fixture(scope="module")
def world(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("simworld")
    site = tmp / "simtest.yaml"
    site.write_text(yaml.safe_dump(SITE))
    with Fleet(tmp) as fleet:
        fleet.router()
        proc = fleet.spawn("sim", "sim", "--site", str(site), "--fast", "--seed", "3",
                           "-e", fleet.endpoint, "-n", fleet.namespace)
        assert proc.wait_log("sim world ready", 30), proc.log()
        drivers: list[SimDriver] = []
        yield fleet, drivers
        for d in drivers:
            d.close()
        assert proc.alive(), proc.log()


def join(world, name: str, kind: str, position: str, workload: int, skills) -> SimDriver:
    fleet, drivers = world
    d = join_world(fleet, fleet.namespace, name, kind, position, workload, skills)
    drivers.append(d)
    return d


def table_arm(world) -> SimDriver:
    """The one arm on the table (a second one would stand beside it, out of reach)."""
    found = [d for d in world[1] if d._card.name == "ro_arm1"]
    return found[0] if found else join(world, "ro_arm1", "arm", "position#15", 2000, ARM)


def run(d: SimDriver, skill: str, *args: str, cancel: threading.Event | None = None):
    return d.execute(skill, list(args), cancel or threading.Event(), 120.0)


def objects(world) -> dict:
    fleet, _ = world
    replies = list(fleet.session().get(Keys(fleet.namespace).sim("objects"), timeout=10))
    states = decode(replies[0].ok.payload.to_bytes(), ObjectStates)
    return {o.name: o for o in states.objects}


def layout(world) -> Layout:
    fleet, _ = world
    replies = list(fleet.session().get(Keys(fleet.namespace).sim("layout"),
                                       payload=encode(LayoutQuery()), timeout=10))
    return decode(replies[0].ok.payload.to_bytes(), Layout)


def _ok(out) -> None:
    assert out.ok, f"{out.code}: {out.message}"


def test_arm_picks_and_places_a_reachable_object(world):
    arm = table_arm(world)
    before = objects(world)["obj_cube"].xyz
    out = run(arm, "pick", "obj_cube")
    _ok(out)
    assert out.measured["lift_m"] > 0.1 and out.measured["sim_s"] > 0
    assert arm.state().holding == "obj_cube"
    held = objects(world)["obj_cube"]
    assert held.xyz[2] > before[2] + 0.1 and held.support is None  # really in the air
    _ok(run(arm, "place", "position#14"))
    target = layout(world).position("position#14").xyz
    cube = objects(world)["obj_cube"]
    assert math.dist(cube.xyz[:2], target[:2]) < 0.05 and cube.support == "ws_table"
    assert arm.state().holding is None


def test_pick_out_of_reach_fails_with_the_reason(world):
    arm = table_arm(world)
    out = run(arm, "pick", "obj_crate")  # on the shelf, metres away
    assert not out.ok and out.code is SkillErrorCode.UNREACHABLE
    assert "reach" in out.message


def test_overweight_object_is_not_lifted(world):
    arm = table_arm(world)
    z0 = objects(world)["obj_heavy"].xyz[2]
    out = run(arm, "pick", "obj_heavy")  # 5 kg for a 2 kg arm
    assert not out.ok and out.code is SkillErrorCode.TOO_HEAVY, out.message
    after = objects(world)["obj_heavy"]
    assert abs(after.xyz[2] - z0) < 0.01 and after.support == "ws_table"
    assert arm.state().holding is None


def test_handoff_moves_the_object_from_the_arm_to_the_destination(world):
    dog = join(world, "ro_dog1", "dog", "position#1", 1000, [MOVE])
    arm = table_arm(world)
    _ok(run(dog, "moveto", "none", "position#15"))
    _ok(run(arm, "pick", "obj_box"))
    out = run(arm, "place", "position#15")  # the dog stands there: onto its tray
    _ok(out)
    assert "ro_dog1" in out.message
    assert objects(world)["obj_box"].support == "ro_dog1"
    _ok(run(dog, "moveto", "obj_box", "position#6"))
    box = objects(world)["obj_box"]
    dest = layout(world).position("position#6").xyz
    assert math.dist(box.xyz[:2], dest[:2]) < 0.15 and box.support == "ro_dog1"
    assert dog.state().position == "position#6"


def test_carrier_cannot_move_a_load_over_its_workload(world):
    car = join(world, "ro_car1", "car", "position#2", 300, [MOVE])
    arm = table_arm(world)
    _ok(run(car, "moveto", "none", "position#10"))
    _ok(run(arm, "pick", "obj_parcel"))  # 800 g: the arm can, the car cannot
    _ok(run(arm, "place", "position#10"))
    out = run(car, "moveto", "obj_parcel", "position#7")
    assert not out.ok and out.code is SkillErrorCode.TOO_HEAVY and "tray" in out.message


def test_a_blocked_base_fails_unreachable(world):
    join(world, "ro_dog2", "dog", "position#8", 1000, [MOVE])
    dog = join(world, "ro_dog3", "dog", "position#9", 1000, [MOVE])
    out = run(dog, "moveto", "none", "position#8")
    assert not out.ok and out.code is SkillErrorCode.UNREACHABLE and "blocked" in out.message
    out = run(dog, "moveto", "obj_crate", "position#7")  # not aboard
    assert not out.ok and out.code is SkillErrorCode.PRECONDITION


def test_drone_takes_off_flies_and_lands_with_its_cargo(world):
    drone = join(world, "ro_drone1", "drone", "position#3", 300, [MOVE])
    out = run(drone, "moveto", "obj_letter", "position#31")
    _ok(out)
    assert out.measured["error_m"] < 0.12
    spot = layout(world).position("position#31").xyz
    letter = objects(world)["obj_letter"]
    assert math.dist(letter.xyz[:2], spot[:2]) < 0.15 and letter.xyz[2] > spot[2]
    assert letter.support == "ro_drone1"


def test_overloaded_drone_cannot_climb_but_a_load_within_its_workload_flies(world):
    drone = join(world, "ro_drone2", "drone", "position#4", 300, [MOVE])
    out = run(drone, "moveto", "obj_brick", "position#5")  # 2 kg on a 300 g drone
    assert not out.ok and out.code is SkillErrorCode.TOO_HEAVY and "fly" in out.message
    assert objects(world)["obj_brick"].support == "ro_drone2"  # still aboard, on the ground
    drone = join(world, "ro_drone3", "drone", "position#40", 300, [MOVE])
    _ok(run(drone, "moveto", "obj_pack", "position#41"))  # 250 g: most of its workload


def test_object_skills_succeed_by_physical_measure(world):
    arm = join(world, "ro_arm2", "arm", "position#23", 1000, ARM)
    out = run(arm, "wipe", "obj_spill")
    _ok(out)
    assert out.measured["rub_m"] >= 0.2
    assert objects(world)["obj_spill"].rub >= 0.2
    out = run(arm, "unscrew", "obj_jar")
    _ok(out)
    assert out.measured["twist_rad"] >= 1.0
    out = run(arm, "press", "obj_button")
    _ok(out)
    assert out.measured["press_n"] >= 4.0
    out = run(arm, "wipe", "obj_crate")
    assert not out.ok and out.code is SkillErrorCode.UNREACHABLE


def test_hot_add_during_a_running_skill_keeps_the_world(world):
    arm = next(d for d in world[1] if d._card.name == "ro_arm2")
    still = objects(world)["obj_heavy"].xyz
    result: list = []
    worker = threading.Thread(target=lambda: result.append(run(arm, "wipe", "obj_spill")))
    worker.start()
    newcomer = join(world, "ro_arm9", "arm", "position#30", 1000, ARM)  # joins mid-skill
    worker.join(60)
    _ok(result[0])
    assert math.dist(objects(world)["obj_heavy"].xyz, still) < 1e-3
    _ok(run(newcomer, "pick", "obj_crate"))


def test_cancel_stops_a_skill(world):
    dog = join(world, "ro_dog4", "dog", "position#5", 1000, [MOVE])
    cancel = threading.Event()
    cancel.set()
    out = run(dog, "moveto", "none", "position#7", cancel=cancel)
    assert not out.ok and out.code is SkillErrorCode.CANCELLED


def test_bad_requests_get_error_replies_and_the_world_keeps_serving(world):
    fleet, _ = world
    keys, session = Keys(fleet.namespace), fleet.session()
    reply = list(session.get(keys.sim("spawn"), payload=b"\x93garbage", timeout=10))[0]
    err = decode(reply.err.payload.to_bytes(), ErrorReply)
    assert err.code == "decode_error"
    bad = SpawnRequest(robot="ro_x", kind="dog", workload=10, position="position#99")
    reply = list(session.get(keys.sim("spawn"), payload=encode(bad), timeout=10))[0]
    err = decode(reply.err.payload.to_bytes(), ErrorReply)
    assert err.code == "bad_request" and "position#99" in err.message
    session.put(keys.sim("robot", "ro_dog1", "cmd"), b"not a command")
    assert layout(world).site == "simtest"


def test_a_seed_reproduces_a_lockstep_run_over_the_bus(tmp_path):
    """Two world processes with one seed, the same calls: the same physics to the last bit."""
    site = tmp_path / "simtest.yaml"
    site.write_text(yaml.safe_dump(SITE))
    finals = []
    with Fleet(tmp_path) as fleet:
        fleet.router()
        for run_no in range(2):
            ns = f"{fleet.namespace}-{run_no}"
            proc = fleet.spawn("sim", "sim", "--site", str(site), "--fast", "--seed", "7",
                               "-e", fleet.endpoint, "-n", ns)
            assert proc.wait_log("sim world ready", 30), proc.log()
            d = join_world(fleet, ns, "ro_arm1", "arm", "position#15", 1000, ARM)
            try:
                _ok(run(d, "pick", "obj_cube"))
                _ok(run(d, "place", "position#14"))
            finally:
                d.close()
            replies = list(fleet.session().get(Keys(ns).sim("objects"), timeout=10))
            finals.append(decode(replies[0].ok.payload.to_bytes(), ObjectStates))
    assert finals[0].tick == finals[1].tick > 0
    assert [o.xyz for o in finals[0].objects] == [o.xyz for o in finals[1].objects]


def test_a_paced_world_steps_on_its_own_and_serves_skills(tmp_path):
    """--rtf > 0: the world steps whether or not a controller is active, and publishes a clock."""
    site = tmp_path / "simtest.yaml"
    site.write_text(yaml.safe_dump(SITE))
    with Fleet(tmp_path) as fleet:
        fleet.router()
        proc = fleet.spawn("sim", "sim", "--site", str(site), "--rtf", "4", "-e", fleet.endpoint,
                           "-n", fleet.namespace)
        assert proc.wait_log("sim world ready", 30), proc.log()
        session = fleet.session()
        clocks: list = []
        with session.declare_subscriber(Keys(fleet.namespace).sim("clock"),
                                        lambda s: clocks.append(s.payload.to_bytes())):
            d = join_world(fleet, fleet.namespace, "ro_dog1", "dog", "position#1", 1000, [MOVE])
            try:
                _ok(run(d, "moveto", "none", "position#2"))
                assert d.state().position == "position#2"
            finally:
                d.close()
        from protocol.sim import SimClock

        ticks = [decode(c, SimClock) for c in clocks]
        assert ticks and not ticks[-1].fast and ticks[-1].robots == ["ro_dog1"]
        assert ticks[-1].t > ticks[0].t
