"""The skill-test world, shared by the sim tests and bench/bench_sim.py: a site with every kind of
furniture and objects light, heavy and awkward, and sim drivers that join a world process on
their own session (each as an agent would give it: `attach`, then `open`)."""

from __future__ import annotations

from protocol.keys import Keys
from protocol.site import RobotCard
from robot_agent.drivers.sim import SimDriver

SKILL_SITE = {
    "name": "simtest",
    "workspaces": [
        {"name": "ws_ground", "positions": [*(f"position#{i}" for i in range(1, 10)),
                                            "position#40", "position#41"]},
        {"name": "ws_table", "furniture": "table",
         "positions": [f"position#{i}" for i in range(10, 16)]},
        {"name": "ws_desk", "furniture": "desk",
         "positions": [f"position#{i}" for i in range(20, 24)]},
        {"name": "ws_shelf", "furniture": "shelf", "positions": ["position#30", "position#31"]},
    ],
    "objects": [
        {"name": "obj_box", "position": "position#10", "weight": 200},
        {"name": "obj_heavy", "position": "position#11", "weight": 5000},
        {"name": "obj_parcel", "position": "position#12", "weight": 800},
        {"name": "obj_cube", "position": "position#13", "weight": 150},
        {"name": "obj_crate", "position": "position#30", "weight": 300},
        {"name": "obj_spill", "position": "position#20", "weight": 80},
        {"name": "obj_jar", "position": "position#21", "weight": 300},
        {"name": "obj_button", "position": "position#22", "weight": 200},
        {"name": "obj_letter", "position": "position#3", "weight": 50},
        {"name": "obj_brick", "position": "position#4", "weight": 2000},
        {"name": "obj_pack", "position": "position#40", "weight": 250},
    ],
}
MOVE = "moveto(name, position#x)"
ARM = ["pick(name)", "place(position#x)", "wipe(name)", "unscrew(name)", "press(name)"]


def join_world(fleet, namespace: str, name: str, kind: str, position: str, workload: int,
               skills: list[str], **options) -> SimDriver:
    """A sim driver for `name`, joined to the world in `namespace` on a session of its own."""
    driver = SimDriver(**options)
    driver.attach(fleet.session(), Keys(namespace))
    driver.open(RobotCard(name=name, kind=kind, position=position, workload=workload,
                          skills=skills))
    return driver
