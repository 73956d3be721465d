import contextlib

import pytest
from hypothesis import given
from hypothesis import strategies as st

from protocol.actions import SIGNALS, Action, ParseError, canonical, parse_action


@pytest.mark.parametrize(
    "text, expected",
    [
        ("ro_drone.moveto(none, position#3)", "ro_drone.moveto(none,position#3)"),
        ("ro_drone.moveto(obj_box,position#5)", "ro_drone.moveto(obj_box,position#5)"),
        ("moveto(ro_drone, obj_box, position#5)", "ro_drone.moveto(obj_box,position#5)"),
        ("  RO_Drone . MoveTo ( 'obj_box' , \"position#5\" )  ", "ro_drone.moveto(obj_box,position#5)"),
        ("`ro_arm.pick(obj_cup)`", "ro_arm.pick(obj_cup)"),
        ("ro_arm.pick(obj_cup);", "ro_arm.pick(obj_cup)"),
        ("pick(ro_arm, obj_cup)", "ro_arm.pick(obj_cup)"),
        ("ro_arm.pick(obj_document, position#2)", "ro_arm.pick(obj_document,position#2)"),
        ("endPlanning()", "endPlanning()"),
        ("loaerror()", "LoAError()"),
        ("LoLError(obj_anvil is too heavy)", "LoLError()"),
        ("'LoOError()'", "LoOError()"),
    ],
)
def test_parse_both_syntaxes_and_signals(text, expected):
    assert canonical(text) == expected


@pytest.mark.parametrize(
    "text",
    ["", "   ", "pick obj_cup", "ro_arm.pick(obj_cup", "arm.pick(obj)", "pick(obj_cup)",
     "ro_arm.pick(obj_cup,,position#1)", "ro_arm.pick(obj cup)", "x" * 600, "moveto()", 42, None],
)
def test_malformed_actions_raise_parse_error(text):
    with pytest.raises(ParseError):
        parse_action(text)


def test_signal_properties():
    assert parse_action("LoSError()").is_impractical
    assert parse_action("endPlanning()").is_end
    assert not parse_action("ro_a.pick(obj_a)").is_signal


_name = st.from_regex(r"[a-z][a-z0-9_]{0,8}", fullmatch=True)
_arg = st.one_of(
    st.just("none"),
    _name.map(lambda s: "obj_" + s),
    st.integers(0, 99).map(lambda i: f"position#{i}"),
)
_actions = st.one_of(
    st.builds(lambda r, s, a: Action("ro_" + r, s, tuple(a)), _name, _name,
              st.lists(_arg, max_size=4)),
    st.sampled_from(SIGNALS).map(lambda s: Action(None, s, ())),
)


@given(_actions)
def test_format_parse_round_trip(a):
    assert parse_action(str(a)) == a
    assert parse_action(a.canonical()) == a


@given(_actions, st.sampled_from([" ", "  ", "\t"]), st.sampled_from(["", "'", '"']))
def test_spacing_and_quotes_do_not_matter(a, space, quote):
    if a.robot is None:
        return
    text = f"{a.skill}({space}{quote}{a.robot}{quote}" + "".join(
        f",{space}{quote}{x}{quote}{space}" for x in a.args) + ")"
    assert parse_action(text) == a


@given(st.text(max_size=200))
def test_parse_never_raises_anything_but_parse_error(text):
    with contextlib.suppress(ParseError):
        parse_action(text)
