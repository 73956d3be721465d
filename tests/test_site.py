import pytest
from pydantic import ValidationError

from protocol.site import RobotCard, RobotKind, Site, SkillSchema, kind_from_name
from protocol.skills import schema_from_signature, signature_from_schema


def site(**kw):
    base = {"workspaces": [{"name": "ws_ground", "positions": ["position#1", "position#2"]},
                           {"name": "ws_table", "positions": ["position#3"]}],
            "objects": [{"name": "obj_cup", "position": "position#3", "weight": 100}],
            "users": [{"name": "user#1", "position": "position#1"}]}
    base.update(kw)
    return Site.model_validate(base)


def test_site_helpers():
    s = site()
    assert s.workspace_of("position#3") == "ws_table"
    assert s.position_names() == ["position#1", "position#2", "position#3"]


@pytest.mark.parametrize("change, needle", [
    ({"objects": [{"name": "obj_cup", "position": "position#9", "weight": 1}]}, "position#9"),
    ({"objects": [{"name": "cup", "position": "position#1", "weight": 1}]}, "not a object"),
    ({"workspaces": [{"name": "ws_a", "positions": ["position#1"]},
                     {"name": "ws_b", "positions": ["position#1"]}], "objects": [], "users": []},
     "both"),
    ({"objects": [{"name": "obj_cup", "position": "position#1", "weight": -5}]}, "weight"),
])
def test_bad_sites_name_the_problem(change, needle):
    with pytest.raises(ValidationError, match=needle):
        site(**change)


def test_signature_schema_round_trip():
    for sig in ["moveto(name, position#x)", "pick(name)", "place(position#x)", "wipe(name)"]:
        assert signature_from_schema(schema_from_signature(sig)) == sig
    assert SkillSchema.from_signature("moveto(name, position#x)").arg_kinds == (
        "object_or_none", "position")


def test_card_accepts_signatures_and_openai_tools():
    tool = SkillSchema.from_signature("pick(name)").to_openai_tool()
    card = RobotCard(name="RO_ARM", skills=[tool, "place(position#x)"], workload=100,
                     position="position#3")
    assert card.name == "ro_arm" and card.skill_names == ["pick", "place"]
    with pytest.raises(ValidationError, match="repeat"):
        RobotCard(name="ro_arm", skills=["pick(name)", "pick(name)"], workload=1,
                  position="position#1")


def test_kind_from_name():
    assert kind_from_name("ro_carwitharm") is RobotKind.CARWITHARM
    assert kind_from_name("ro_car2") is RobotKind.CAR
    assert kind_from_name("ro_drone_1") is RobotKind.DRONE
    assert kind_from_name("ro_vacuum") is RobotKind.OTHER
