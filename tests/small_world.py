"""The smallest hand-off world, shared by tests: a dog, an arm on a shelf, a cup."""

from protocol.site import RobotCard, Site

SITE = Site.model_validate({
    "workspaces": [{"name": "ws_ground", "positions": ["position#1", "position#2"]},
                   {"name": "ws_shelf", "positions": ["position#3"]}],
    "objects": [{"name": "obj_cup", "position": "position#3", "weight": 50}],
})
DOG = RobotCard(name="ro_dog", kind="dog", skills=["moveto(name, position#x)"], workload=500,
                position="position#1")
ARM = RobotCard(name="ro_arm", kind="arm", skills=["pick(name)", "place(position#x)"],
                workload=100, position="position#3")
# the hand-off that brings the cup to position#2
PLAN = ["ro_dog.moveto(none, position#3)", "ro_arm.pick(obj_cup)", "ro_arm.place(position#3)",
        "ro_dog.moveto(obj_cup, position#2)", "endPlanning()"]
