"""MAVLink drones against physics: a zenoh router and a `fleet sim --mavlink` world process (OS
processes, loopback), whose simulated ArduCopter-like vehicles serve real TCP sockets. A planner
and an agent with the `mavlink` driver fly a mission; MAVProxy connects as a ground station; the
driver's failure causes are provoked the way they happen in the field: a parameter set over
MAVLink (SITL's SIM_GPS_DISABLE), a radio relay that goes silent or carries garbage, a ground
station that switches modes. One world serves the module; each vehicle is used by one group of
tests, which leave it on the ground.
"""

from __future__ import annotations

import contextlib
import math
import os
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import yaml
from fleetproc import Fleet, free_port, wait_until

os.environ.setdefault("MAVLINK20", "1")
from pymavlink import mavutil  # noqa: E402

from fleet_bus.client import FleetClient  # noqa: E402
from protocol import messages as M  # noqa: E402
from protocol.codec import decode, encode  # noqa: E402
from protocol.keys import Keys  # noqa: E402
from protocol.messages import SkillErrorCode  # noqa: E402
from protocol.sim import Layout, LayoutQuery, ObjectStates  # noqa: E402
from protocol.site import RobotCard  # noqa: E402
from robot_agent.drivers.mavlink import MavlinkDriver  # noqa: E402
from sim_world.mavlink_vehicle import ned_positions  # noqa: E402

pytestmark = [pytest.mark.integration, pytest.mark.slow]
mav = mavutil.mavlink
SITE = {"name": "mavtest", "workspaces": [
    {"name": "ws_ground", "positions": [f"position#{i}" for i in range(1, 9)]},
    {"name": "ws_table", "furniture": "table", "positions": ["position#10", "position#11"]}],
    # the brick stands where no drone lands: at position#8, a corner ro_drone2 lands at, a drone
    # came down on its edge and rested tilted 30 degrees (one run in two), and in CI the flights
    # after such a landing never climbed or never landed
    "objects": [{"name": "obj_letter", "position": "position#10", "weight": 50},
                {"name": "obj_brick", "position": "position#3", "weight": 2000}]}
MOVE = ["moveto(name, position#x)"]


class Relay:
    """A telemetry radio between the driver and the vehicle (TCP both sides) that can go
    silent (`cut`) or carry extra bytes to the driver (`inject`)."""

    def __init__(self, upstream: int) -> None:
        self.port = free_port()
        self.cut = threading.Event()
        self._up = upstream
        self._server = socket.create_server(("127.0.0.1", self.port))
        self._down: socket.socket | None = None
        self._upstream: socket.socket | None = None
        threading.Thread(target=self._accept, daemon=True).start()

    def _accept(self) -> None:
        down, _ = self._server.accept()
        up = socket.create_connection(("127.0.0.1", self._up))
        self._down, self._upstream = down, up
        for a, b in ((down, up), (up, down)):
            threading.Thread(target=self._pump, args=(a, b), daemon=True).start()

    def _pump(self, src: socket.socket, dst: socket.socket) -> None:
        while True:
            try:
                data = src.recv(4096)
                if not data:
                    return
                if not self.cut.is_set():
                    dst.sendall(data)
            except OSError:
                return

    def inject(self, data: bytes) -> None:
        self._down.sendall(data)

    def close(self) -> None:
        for s in (self._server, self._down, self._upstream):
            if s is not None:
                s.close()


def _text_of(m) -> str:
    raw = m.text
    return (raw.decode(errors="replace") if isinstance(raw, bytes) else str(raw)).split("\x00")[0]


class GroundStation:
    """The test's own MAVLink connection to a vehicle (a plain socket, parsed in bulk so it never
    falls behind the stream): reads its telemetry, sets parameters and modes. It sends no
    heartbeat, so the vehicle's GCS failsafe listens to the driver alone."""

    def __init__(self, port: int) -> None:
        self.sock = socket.create_connection(("127.0.0.1", port))
        self.out = mav.MAVLink(None, srcSystem=250, srcComponent=190)
        self.latest: dict[str, object] = {}
        self.texts: list[str] = []  # every STATUSTEXT, for what a failed test says happened
        threading.Thread(target=self._read, daemon=True).start()
        assert wait_until(lambda: "HEARTBEAT" in self.latest and
                          "LOCAL_POSITION_NED" in self.latest, 20)

    def _read(self) -> None:
        parser = mav.MAVLink(None)
        parser.robust_parsing = True
        while True:
            try:
                data = self.sock.recv(65536)
            except OSError:  # closed at the end of the test
                return
            if not data:
                return
            for m in parser.parse_buffer(data) or []:
                if m.get_type() != "BAD_DATA" and m.get_srcSystem() == 1:
                    self.latest[m.get_type()] = m
                    if m.get_type() == "STATUSTEXT":
                        self.texts.append(_text_of(m))

    @property
    def armed(self) -> bool:
        return bool(self.latest["HEARTBEAT"].base_mode & mav.MAV_MODE_FLAG_SAFETY_ARMED)

    @property
    def mode(self) -> int:
        return self.latest["HEARTBEAT"].custom_mode

    @property
    def altitude(self) -> float:
        return -self.latest["LOCAL_POSITION_NED"].z

    def write(self, data: bytes) -> None:
        self.sock.sendall(data)

    def param(self, name: str, value: float) -> None:
        """Set a parameter and wait for the vehicle's PARAM_VALUE echo, as a ground station does:
        bytes written just before this socket closes can be dropped with it (a reset discards what
        the vehicle had not read yet), which once left a later test flying without GPS."""
        def echoed() -> bool:
            pv = self.latest.get("PARAM_VALUE")
            return (pv is not None and str(pv.param_id).split("\x00")[0] == name
                    and math.isclose(pv.param_value, value, rel_tol=1e-6))
        for _ in range(5):
            self.write(self.out.param_set_encode(1, 1, name.encode(), value,
                                                 mav.MAV_PARAM_TYPE_REAL32).pack(self.out))
            if wait_until(echoed, 2):
                return
        raise AssertionError(f"the vehicle never echoed {name} = {value}: {self.report()}")

    def set_mode(self, mode: int) -> None:
        self.write(self.out.command_long_encode(1, 1, mav.MAV_CMD_DO_SET_MODE, 0, 1, mode,
                                                0, 0, 0, 0, 0).pack(self.out))

    def grounded(self, timeout: float = 60) -> None:
        assert wait_until(lambda: not self.armed and self.altitude < 0.2, timeout), self.report()

    def report(self) -> str:
        """What the vehicle says it is doing, for a failed wait."""
        return (f"mode {self.mode}, armed {self.armed}, altitude {self.altitude:.2f} m, "
                f"texts {self.texts[-8:]}")

    def close(self) -> None:
        with contextlib.suppress(OSError):
            self.sock.shutdown(socket.SHUT_RDWR)
        self.sock.close()


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("mavworld")
    site = tmp / "mavtest.yaml"
    site.write_text(yaml.safe_dump(SITE))
    ports = [free_port() for _ in range(5)]
    with Fleet(tmp) as fleet:
        fleet.router()
        proc = fleet.spawn(
            "sim", "sim", "--site", str(site), "--rtf", "3", "-e", fleet.endpoint,
            "-n", fleet.namespace,
            "--mavlink", f"ro_drone1=tcp:127.0.0.1:{ports[0]},udpout:127.0.0.1:{ports[1]},"
                         "at=position#10,workload=300",
            "--mavlink", f"ro_drone2=tcp:127.0.0.1:{ports[2]},tcp:127.0.0.1:{ports[3]},"
                         "at=position#4,workload=300,sysid=1",
            "--mavlink", f"ro_drone3=tcp:127.0.0.1:{ports[4]},at=position#2,autopilot=px4")
        assert proc.wait_log("sim world ready", 30), proc.log()
        assert wait_until(lambda: proc.log().count("MAVLink vehicle") == 3, 30), proc.log()
        replies = list(fleet.session().get(Keys(fleet.namespace).sim("layout"),
                                           payload=encode(LayoutQuery()), timeout=10))
        layout = decode(replies[0].ok.payload.to_bytes(), Layout)
        yield {"fleet": fleet, "site": site, "ports": ports, "layout": layout,
               "ned": ned_positions(layout), "sim": proc}
        assert proc.alive(), proc.log()


def world_xy(world, robot: str) -> tuple[float, float]:
    """Where the world says a drone is (its latest observation)."""
    fleet = world["fleet"]
    got: list = []
    sub = fleet.session().declare_subscriber(Keys(fleet.namespace).sim("robot", robot, "obs"),
                                             lambda s: got.append(s.payload.to_bytes()))
    try:
        assert wait_until(lambda: got, 10)
    finally:
        sub.undeclare()
    from protocol.sim import Observation

    obs = decode(got[-1], Observation)
    return obs.base[0], obs.base[1]


def near(world, robot: str, position: str, tol: float = 0.25) -> bool:
    x, y = world_xy(world, robot)
    p = world["layout"].position(position).xyz
    return math.hypot(x - p[0], y - p[1]) < tol


# --- the mission --------------------------------------------------------------------------------
def test_a_mission_flies_the_drone_through_its_agent_over_tcp(world):
    """Planner and agents as processes: the arm (kinematic) hands the letter over, the agent with
    the mavlink driver flies it off the table; the world says where drone and letter are."""
    fleet = world["fleet"]
    planner = fleet.planner(world["site"])
    arm = {"name": "ro_arm1", "kind": "arm", "workload": 1000, "position": "position#11",
           "skills": ["pick(name)", "place(position#x)"],
           "driver": {"type": "kinematic", "default_s": 0.05}}
    drone = {"name": "ro_drone1", "kind": "drone", "workload": 300, "position": "position#10",
             "skills": MOVE, "state_period_s": 0.5,
             "driver": {"type": "mavlink", "connection": f"tcp:127.0.0.1:{world['ports'][0]}",
                        "altitude_m": 1.2, "positions": world["ned"],
                        "site": str(world["site"])}}
    fleet.agents(arm, drone)
    fleet.joined(planner, "ro_arm1", "ro_drone1")
    keys = Keys(fleet.namespace)
    states: list[bytes] = []
    fleet.session().declare_subscriber(keys.robot_state("ro_drone1"),
                                       lambda s: states.append(s.payload.to_bytes()))
    client = FleetClient(fleet.session(), keys, timeout_s=10)
    accepted = client.submit(M.MissionRequest(goals=[M.GoalSpec.parse("obj_letter@position#6")]))
    got: list[M.MissionStatus] = []
    assert wait_until(lambda: got.append(client.status(accepted.mission_id, with_events=True))
                      or got[-1].state.finished, 120, step=0.2), got[-1]
    status = got[-1]
    assert status.state == M.MissionState.SUCCEEDED, status
    assert any("ro_drone1" in a and "moveto" in a and "position#6" in a
               for a in status.executed), status.executed
    assert near(world, "ro_drone1", "position#6")
    replies = list(fleet.session().get(keys.sim("objects"), timeout=10))
    objects = {o.name: o for o in decode(replies[0].ok.payload.to_bytes(), ObjectStates).objects}
    assert objects["obj_letter"].support == "ro_drone1"  # it flew on the tray
    target = world["layout"].position("position#6").xyz
    assert math.dist(objects["obj_letter"].xyz[:2], target[:2]) < 0.3
    flying = [decode(b, M.RobotState) for b in states]
    last = flying[-1]  # the autopilot's view, published by the agent
    assert last.position == "position#6" and last.battery is not None
    assert last.gps_fix == 3 and last.armed is False and last.mode == "LAND", last
    assert any(s.busy and s.armed and s.mode == "GUIDED" for s in flying)


def test_mavproxy_connects_and_reads_mode_and_position(world):
    """A real ground station where the vehicle sends its UDP stream (as a GCS listens on
    14550): it sees a copter, its parameters, its home waypoint, sets its mode and prints its
    local position."""
    port = world["ports"][1]
    # param_ftp off: the vehicle speaks no MAVLink FTP, and MAVProxy's FTP attempt only times out
    commands = b"param fetch\nwp list\nmode GUIDED\nstatus LOCAL_POSITION_NED\nstatus HEARTBEAT\n"
    proc = subprocess.Popen([os.path.join(os.path.dirname(sys.executable), "mavproxy.py"),
                             f"--master=udpin:127.0.0.1:{port}", "--cmd", "set param_ftp 0",
                             "--state-basedir",
                             str(world["fleet"].tmp)], cwd=world["fleet"].tmp,
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, env={**os.environ, "MAVLINK20": "1"})
    out: list[str] = []
    reader = threading.Thread(target=lambda: out.extend(iter(proc.stdout.readline, b"")),
                              daemon=True)
    reader.start()
    text = lambda: b"".join(out).decode(errors="replace")  # noqa: E731
    try:
        assert wait_until(lambda: "Detected vehicle 1:1" in text(), 60), text()
        proc.stdin.write(commands)
        proc.stdin.flush()
        assert wait_until(lambda: "Mode GUIDED" in text() and "LOCAL_POSITION_NED {" in text()
                          and "21 parameters" in text(), 45), text()
    finally:
        proc.kill()  # MAVProxy's console ignores SIGTERM while its modules run
        proc.wait(10)
        reader.join(10)
        proc.stdin.close()
        proc.stdout.close()
    log = text()
    assert "Got COMMAND_ACK: DO_SET_MODE: ACCEPTED" in log
    assert "Saved 1 waypoints" in log
    line = next(x for x in log.splitlines() if "LOCAL_POSITION_NED {" in x)
    n = float(line.split("x : ")[1].split(",")[0])
    e = float(line.split("y : ")[1].split(",")[0])
    x, y = world_xy(world, "ro_drone1")
    assert math.hypot(n - y, e - x) < 0.1, line  # north = world y, east = world x


# --- the in-process driver against ro_drone2 ----------------------------------------------------
@pytest.fixture(scope="module")
def linked(world):
    relay = Relay(world["ports"][2])
    driver = MavlinkDriver(connection=f"tcp:127.0.0.1:{relay.port}", altitude_m=1.2,
                           positions=world["ned"], payloads={"obj_brick": 2000})
    driver.open(RobotCard(name="ro_drone2", kind="drone", position="position#4", workload=300,
                          skills=MOVE))
    yield driver, relay
    driver.close()
    relay.close()


@pytest.fixture
def drone(world, linked):
    """The driver, its radio relay and a fresh ground station (no backlog from earlier tests)."""
    gcs = GroundStation(world["ports"][3])
    yield (*linked, gcs)
    # a test that failed mid-flight leaves its flight running: the next test waits it out
    while BACKGROUND:
        BACKGROUND.pop().join(100)
    gcs.close()


def fly(driver, position: str, cancel: threading.Event | None = None, cargo: str = "none"):
    return driver.execute("moveto", [cargo, position], cancel or threading.Event(), 90.0)


def above(driver, height: float) -> bool:
    """Armed and this high, as the driver's own link says (the test's ground station may lag
    behind the stream on a loaded machine)."""
    t = driver.link.telemetry
    return t.armed and t.local is not None and -t.local[2] > height


def climbed(driver, gcs, height: float, box: list) -> None:
    """Wait for a flight in the background to be this high; if it ended first, or never got
    there, say what the flight and the vehicle reported."""
    wait_until(lambda: above(driver, height) or box, 30)
    assert above(driver, height), (f"flight outcome {box[0] if box else 'still running'}; "
                                   f"driver {driver.state()}; {gcs.report()}")


def far_target(world, driver) -> str:
    """Of the site's far corners, the one farther from where the drone is: a flight long enough
    for a test to interfere with it mid-way."""
    n, e, _ = driver.link.telemetry.local[:3]
    return max(("position#1", "position#8"),
               key=lambda p: math.hypot(world["ned"][p][0] - n, world["ned"][p][1] - e))


BACKGROUND: list[threading.Thread] = []  # flights a test started, joined before the next test


def in_background(fn, *args, **kw):
    box: list = []
    t = threading.Thread(target=lambda: box.append(fn(*args, **kw)), daemon=True)
    t.start()
    BACKGROUND.append(t)
    return t, box


def test_overweight_payload_is_refused_before_take_off(world, drone):
    driver, _, gcs = drone
    out = fly(driver, "position#5", cargo="obj_brick")
    assert not out.ok and out.code is SkillErrorCode.TOO_HEAVY, out
    assert "2000 g" in out.message and "300 g" in out.message and "not taking off" in out.message
    assert not gcs.armed


def test_refused_arm_names_the_command_ack_and_the_reason(world, drone):
    driver, _, gcs = drone
    gcs.param("SIM_GPS_DISABLE", 1)
    try:
        assert wait_until(lambda: gcs.latest.get("GPS_RAW_INT") is not None
                          and gcs.latest["GPS_RAW_INT"].fix_type < 3, 10)
        out = fly(driver, "position#5")
    finally:
        gcs.param("SIM_GPS_DISABLE", 0)
    assert not out.ok and out.code is SkillErrorCode.PRECONDITION, out
    assert "arm refused" in out.message and "MAV_RESULT_FAILED" in out.message, out.message
    assert "GPS" in out.message, out.message
    assert not gcs.armed and driver.state().position == "position#4"


def test_bad_mavlink_input_does_not_stop_the_driver(world, drone):
    """Garbage bytes, a vehicle with another system id and a stale LOCAL_POSITION_NED arrive on
    the driver's link during a flight; the flight still lands where it should."""
    driver, relay, gcs = drone
    forger = mavutil.mavlink.MAVLink(None, srcSystem=7, srcComponent=1)
    old = mavutil.mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
    t, box = in_background(fly, driver, "position#5")
    climbed(driver, gcs, 0.5, box)
    stranger = mavutil.mavlink.MAVLink(None, srcSystem=250, srcComponent=1)
    for _ in range(5):
        gcs.write(os.urandom(300))  # and at the vehicle: its flight goes on
        gcs.write(stranger.command_long_encode(9, 1, mav.MAV_CMD_COMPONENT_ARM_DISARM, 0,
                                                    0, 21196, 0, 0, 0, 0, 0).pack(stranger))
        relay.inject(os.urandom(300))
        relay.inject(bytes([0xFD, 9, 0, 0, 0]) + os.urandom(20))  # a torn v2 frame
        relay.inject(forger.heartbeat_encode(2, 3, 0x51, 6, 4, 3).pack(forger))
        relay.inject(old.local_position_ned_encode(1, 50.0, 50.0, -9.0, 0, 0, 0).pack(old))
        time.sleep(0.1)
    t.join(90)
    out = box[0]
    assert out.ok, out
    assert driver.state().position == "position#5" and near(world, "ro_drone2", "position#5")
    dropped = driver.link.telemetry.dropped
    # each kind was seen and dropped (garbage before a frame may swallow a few of them whole)
    assert dropped.get("bad_data", 0) and dropped.get("other_system", 0), dropped
    assert dropped.get("stale_or_bad_position", 0), dropped
    gcs.grounded()


def test_cancel_in_flight_holds_position_then_a_new_call_lands(world, drone):
    driver, _, gcs = drone
    cancel = threading.Event()
    target = far_target(world, driver)
    t, box = in_background(fly, driver, target, cancel)
    climbed(driver, gcs, 0.9, box)
    cancel.set()
    t.join(20)
    out = box[0]
    assert not out.ok and out.code is SkillErrorCode.CANCELLED, out
    assert "holding position in BRAKE" in out.message
    assert wait_until(lambda: driver.state().mode == "BRAKE", 5)
    time.sleep(1.0)  # it hovers: still armed and up a second later
    assert above(driver, 0.8) and driver.state().mode == "BRAKE"
    out = fly(driver, target)  # from the hover: GUIDED again, fly, land
    assert out.ok, out
    assert near(world, "ro_drone2", target)
    gcs.grounded()


def test_heartbeat_loss_in_flight_ends_the_skill_and_the_vehicle_fails_safe(world, drone):
    driver, relay, gcs = drone
    t, box = in_background(fly, driver, far_target(world, driver))
    climbed(driver, gcs, 0.9, box)
    relay.cut.set()
    try:
        t.join(20)
        out = box[0]
        assert not out.ok and out.code is SkillErrorCode.ROBOT_LOST, out
        assert "no HEARTBEAT" in out.message and "link lost" in out.message
        # the vehicle heard no GCS heartbeat for FS_GCS_TIMEOUT: RTL, then it lands at home
        assert wait_until(lambda: gcs.mode == 6, 30), gcs.report()  # what it did instead
        gcs.grounded(90)
    finally:
        relay.cut.clear()


def test_a_failsafe_mode_change_ends_the_skill_with_its_cause(world, drone):
    driver, _, gcs = drone
    assert wait_until(lambda: driver.link.telemetry.heartbeat_age(time.monotonic()) < 1.5, 10)
    t, box = in_background(fly, driver, far_target(world, driver))
    climbed(driver, gcs, 0.4, box)
    while t.is_alive():  # someone (a failsafe, the pilot) switches to LAND, and insists
        gcs.set_mode(9)
        t.join(0.3)
    out = box[0]
    assert not out.ok and out.code is SkillErrorCode.DRIVER_ERROR, out
    assert "failsafe" in out.message and "LAND" in out.message, out.message
    gcs.grounded(60)


def test_low_battery_in_flight_ends_the_skill_with_its_cause(world, drone):
    driver, _, gcs = drone
    # a battery good enough to arm (BATT_ARM_VOLT) and above the driver's 20 % to take off,
    # below BATT_LOW_VOLT once flying: the vehicle's battery failsafe fires in the climb
    for name, value in (("BATT_ARM_VOLT", 10.5), ("BATT_LOW_VOLT", 10.6),
                        ("SIM_BATT_VOLTAGE", 10.56)):
        gcs.param(name, value)
    assert wait_until(lambda: (driver.state().battery or 1) < 0.25, 10)
    try:
        out = fly(driver, far_target(world, driver))
        assert not out.ok and out.code is SkillErrorCode.DRIVER_ERROR, out
        assert "attery" in out.message, out.message  # the vehicle's failsafe text or ours
        assert wait_until(lambda: driver.state().mode == "RTL", 10)  # returning to launch
        gcs.grounded(60)
    finally:
        for name, value in (("SIM_BATT_VOLTAGE", 12.6), ("BATT_ARM_VOLT", 10.8),
                            ("BATT_LOW_VOLT", 10.5)):
            gcs.param(name, value)


def test_the_px4_sequence_flies_an_offboard_vehicle(world):
    """The driver's PX4 message set (setpoints streamed, OFFBOARD, arm, climb by setpoint,
    NAV_LAND -> AUTO.LAND) against the simulated vehicle with PX4's modes and offboard rules."""
    driver = MavlinkDriver(connection=f"tcp:127.0.0.1:{world['ports'][4]}", autopilot="px4",
                           altitude_m=1.2, positions=world["ned"])
    driver.open(RobotCard(name="ro_drone3", kind="drone", position="position#2", workload=500,
                          skills=MOVE))
    try:
        assert driver.link.telemetry.autopilot == mav.MAV_AUTOPILOT_PX4
        assert driver.state().mode == "POSCTL"
        out = fly(driver, "position#7")
        assert out.ok, out
        assert near(world, "ro_drone3", "position#7")
        assert driver.state().mode == "AUTO.LAND" and driver.state().armed is False
    finally:
        driver.close()


def test_bad_mavlink_options_of_fleet_sim_name_the_part():
    from sim_world.mavlink_vehicle import VehicleSpecError, parse_vehicle_specs

    [spec] = parse_vehicle_specs(["ro_drone1=tcp:127.0.0.1:5760,udpout:127.0.0.1:14550,"
                                  "at=position#3,workload=800", "ro_drone1=udpin:0.0.0.0:14551"])
    assert [e[0] for e in spec.endpoints] == ["tcp", "udpout", "udpin"]
    assert spec.position == "position#3" and spec.workload == 800
    for bad, part in (("drone1=tcp:127.0.0.1:5760", "NAME=ENDPOINT"),
                      ("ro_drone1=serial:/dev/ttyUSB0:57600", "serial"),
                      ("ro_drone1=tcp:127.0.0.1:99999", "99999"),
                      ("ro_drone1=tcp:127.0.0.1:5760,workload=-3", "workload"),
                      ("ro_drone1=at=position#2", "no endpoint"),
                      ("ro_drone1=tcp:127.0.0.1:5760,autopilot=inav", "autopilot")):
        with pytest.raises(VehicleSpecError, match=part):
            parse_vehicle_specs([bad])


def test_robot_file_errors_name_the_field():
    with pytest.raises(ValueError, match="positions"):
        MavlinkDriver(connection="tcp:127.0.0.1:5760", positions={"kitchen": [0, 0, 0]})
    with pytest.raises(ValueError, match="origin"):
        MavlinkDriver(connection="tcp:127.0.0.1:5760",
                      positions={"position#1": {"lat": 1.0, "lon": 2.0, "alt": 3.0}})
    with pytest.raises(ValueError, match="autopilot"):
        MavlinkDriver(connection="udpin:0.0.0.0:14550", positions={"position#1": [0, 0, 0]},
                      autopilot="inav")
    d = MavlinkDriver(connection="/dev/ttyUSB0", baud=57600, positions={
        "position#1": {"lat": -35.0, "lon": 149.0001, "alt": 590.0}},
        origin={"lat": -35.0, "lon": 149.0, "alt": 584.0})
    n, e, down = d.config.ned["position#1"]
    assert abs(n) < 1e-6 and 9.0 < e < 9.2 and down == -6.0



def test_the_example_drone_fleet_file_matches_the_office_world():
    """deploy/fleets/drone-mavlink.yaml: valid, and its NED map is the office world's."""
    from fleet_cli.sitefiles import load_site
    from fleet_cli.supervisor import load_fleet_file
    from robot_agent.config import parse_agent_config
    from sim_world.layout import build_layout

    path = Path(__file__).resolve().parent.parent / "deploy" / "fleets" / "drone-mavlink.yaml"
    spec = load_fleet_file(path)
    [drone] = [a for a in spec.agents if isinstance(a, dict) and a["name"] == "ro_drone1"]
    config = parse_agent_config(drone, str(path))
    driver = MavlinkDriver(**config.driver.options)
    want = ned_positions(build_layout(load_site(spec.planner.site)))
    assert set(driver.config.ned) == set(want)
    for name, ned in want.items():
        assert math.dist(driver.config.ned[name], ned) < 0.01, name
