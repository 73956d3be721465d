import pytest
import zenoh

from protocol.keys import InvalidKeyName, Keys

K = Keys("fleet/test")


def all_keys():
    return {
        "alive": K.robot_alive("ro_dog"),
        "card": K.robot_card("ro_dog"),
        "state": K.robot_state("ro_dog"),
        "skill": K.robot_skill("ro_dog", "moveto"),
        "cancel": K.robot_cancel("ro_dog"),
        "submit": K.mission_submit(),
        "event": K.mission_event("m-1"),
        "status": K.mission_status("m-1"),
        "mcancel": K.mission_cancel("m-1"),
        "site": K.site(),
        "sim": K.sim("ro_dog", "cmd"),
    }


def wildcards():
    return [K.any_robot_alive(), K.any_robot_card(), K.any_robot_state(), K.any_robot_skill(),
            K.any_robot_skill("ro_dog"), K.any_mission_event(), K.any_mission_status(), K.any_sim()]


@pytest.mark.parametrize("key", list(all_keys().values()) + wildcards())
def test_every_key_is_a_canonical_zenoh_key_expr(key):
    assert str(zenoh.KeyExpr(key)) == key


def test_literal_keys_follow_design():
    keys = all_keys()
    assert keys["alive"] == "fleet/test/robot/ro_dog/alive"
    assert keys["skill"] == "fleet/test/robot/ro_dog/skill/moveto"
    assert keys["event"] == "fleet/test/mission/m-1/event"
    assert keys["site"] == "fleet/test/site"


def test_wildcards_cover_their_keys():
    keys = all_keys()
    pairs = [(K.any_robot_alive(), keys["alive"]), (K.any_robot_card(), keys["card"]),
             (K.any_robot_state(), keys["state"]), (K.any_robot_skill(), keys["skill"]),
             (K.any_mission_event(), keys["event"]), (K.any_mission_status(), keys["status"]),
             (K.any_sim(), keys["sim"])]
    for wild, key in pairs:
        assert zenoh.KeyExpr(wild).includes(zenoh.KeyExpr(key)), (wild, key)
    assert not zenoh.KeyExpr(Keys("fleet/other").any_robot_alive()).intersects(
        zenoh.KeyExpr(keys["alive"]))


@pytest.mark.parametrize("bad", ["", "a*b", "ro/dog", "$x", "a?b", "pos#1", "a b"])
def test_bad_names_are_refused(bad):
    with pytest.raises(InvalidKeyName):
        K.robot_card(bad)


def test_bad_namespace():
    with pytest.raises(InvalidKeyName):
        Keys("fleet//x")


def test_parse_keys_back():
    assert K.parse_robot_key(K.robot_skill("ro_a", "pick")) == ("ro_a", "skill/pick")
    assert K.parse_mission_key(K.mission_event("abc")) == ("abc", "event")
    assert K.parse_mission_key(K.mission_submit()) is None
    assert K.parse_robot_key("other/robot/ro_a/card") is None
