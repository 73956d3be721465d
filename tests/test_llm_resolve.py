"""Output resolution, tool schemas and the decoding grammar, from the live names (no model)."""

import pytest
import xgrammar as xgr

from fleet_planner.llm.grammar import action_ebnf, longest_action
from fleet_planner.llm.live import LiveNames
from fleet_planner.llm.resolve import resolve_message, resolve_text, resolve_tool_call
from fleet_planner.llm.tools import build_tools
from fleet_planner.loop import Environment
from fleet_planner.world import WorldState
from protocol.site import RobotCard, Site

SITE = Site.model_validate({
    "workspaces": [{"name": "ws_ground", "positions": ["position#1", "position#2"]},
                   {"name": "ws_shelf", "positions": ["position#3", "position#12"]}],
    "objects": [{"name": "obj_cup", "position": "position#3", "weight": 50}],
})
LONG = "ro_" + "x" * 70
FLEET = [RobotCard(name="ro_dog", kind="dog", skills=["moveto(name, position#x)"], workload=500,
                   position="position#1"),
         RobotCard(name="ro_arm", kind="arm", skills=["pick(name)", "place(position#x)", "say(words)"],
                   workload=100, position="position#3"),
         RobotCard(name=LONG, kind="arm", skills=["wipe(name)"], workload=100, position="position#3")]


def names(fleet=FLEET, site=SITE):
    return LiveNames.from_env(Environment(site, list(fleet), WorldState.build(site, fleet)))


TOOLS = build_tools(names())


@pytest.mark.parametrize("text, expected", [
    ("ro_arm.pick(obj_cup)", "ro_arm.pick(obj_cup)"),
    ("Next: pick(ro_arm, 'obj_cup');", "ro_arm.pick(obj_cup)"),
    ("first ro_dog.moveto(none, position#3) then ro_arm.pick(obj_cup)", "ro_dog.moveto(none, position#3)"),
    ("ro_arm.pick(obj_cup) cannot work yet.\nNext action: ro_dog.moveto(none, position#3)",
     "ro_dog.moveto(none, position#3)"),
    ("Answer = `endPlanning()` since ro_arm.pick(obj_cup) is done", "endPlanning()"),
    ("<think>ro_arm.pick(obj_cup)</think> ```ro_dog.moveto(obj_cup,position#2)```",
     "ro_dog.moveto(obj_cup, position#2)"),
    ("reasoning without the opening tag ro_x.a(b)</think>LoLError(too heavy)", "LoLError()"),
    ("endplanning", "endPlanning()"),
    ("`LoOError`.", "LoOError()"),
    ("RO_ARM.PICK(OBJ_CUP)", "ro_arm.pick(obj_cup)"),
])
def test_text_in_either_syntax(text, expected):
    res = resolve_text(text)
    assert str(res.action) == expected and res.error is None


@pytest.mark.parametrize("text, problem", [
    ("", "no action found"),
    ("I cannot decide.", "no action found"),
    ("ro_arm.pick(obj cup!)", "characters a name cannot have"),
])
def test_text_without_an_action_says_why(text, problem):
    res = resolve_text(text)
    assert res.action is None and problem in res.error


@pytest.mark.parametrize("name, args, problem", [
    ("ro_arm__pick", '{"name": "obj_cup"', "not valid JSON"),
    ("ro_arm__pick", "[1]", "must be a JSON object"),
    ("ro_arm__pick", {}, "missing argument(s) name"),
    ("ro_arm__pick", {"name": "obj_cup", "force": "high"}, "unexpected argument(s) force"),
    ("ro_arm__pick", {"name": 3}, "must be strings"),
    ("ro_cat__pick", {"name": "obj_cup"}, "no tool named 'ro_cat__pick'"),
    (None, {}, "no tool named None"),
])
def test_bad_tool_calls_say_why(name, args, problem):
    res = resolve_tool_call(name, args, TOOLS)
    assert res.action is None and problem in res.error


def test_tool_calls_map_back_to_actions():
    assert str(resolve_tool_call("ro_dog__moveto", '{"position": "position#2", "name": "none"}',
                                 TOOLS).action) == "ro_dog.moveto(none, position#2)"
    assert resolve_tool_call("LoAError", '{"reason": "no drone"}', TOOLS).action.is_impractical
    long_tool = TOOLS.name_of(LONG, "wipe")
    assert len(long_tool) <= 64 and long_tool != f"{LONG}__wipe"
    assert str(resolve_tool_call(long_tool, {"name": "obj_cup"}, TOOLS).action) == f"{LONG}.wipe(obj_cup)"
    # The first tool call wins; text is only read when there is none.
    res = resolve_message("ro_arm.pick(obj_cup)", [("endPlanning", "{}"), ("LoAError", "{}")], TOOLS)
    assert res.action.is_end and res.via == "tool_call"


def test_tool_schemas_carry_enums_and_patterns():
    fn = {t["function"]["name"]: t["function"] for t in TOOLS.tools}
    assert fn["ro_arm__say"]["parameters"]["properties"]["words"]["pattern"]
    assert fn["ro_arm__place"]["parameters"]["properties"]["position"]["enum"] == [
        "position#1", "position#2", "position#3", "position#12"]
    no_objects = SITE.model_copy(update={"objects": []})
    tools = build_tools(names(site=no_objects))
    assert tools.name_of("ro_arm", "pick") is None and tools.name_of("ro_arm", "place")


def matcher(ebnf):
    compiler = xgr.GrammarCompiler(xgr.TokenizerInfo([chr(i) for i in range(32, 127)]))
    return xgr.GrammarMatcher(compiler.compile_grammar(xgr.Grammar.from_ebnf(ebnf)))


def accepts(ebnf, text):
    m = matcher(ebnf)
    return m.accept_string(text) and m.is_completed()


@pytest.mark.parametrize("text", [
    "ro_arm.pick(obj_cup)", "ro_arm.place(position#12)", "ro_arm.place(position#1)",
    "ro_dog.moveto(none, position#2)", "ro_dog.moveto(obj_cup,position#3)", "ro_arm.say(hello)",
    "endPlanning()", "LoSError()", f"{LONG}.wipe(obj_cup)",
])
def test_the_grammar_takes_every_registered_call(text):
    assert accepts(action_ebnf(names()), text) and len(text) <= longest_action(names())


@pytest.mark.parametrize("text", [
    "ro_cat.pick(obj_cup)",  # unregistered robot
    "ro_dog.pick(obj_cup)",  # a skill the dog lacks
    "ro_arm.pick(obj_box)",  # unregistered object
    "ro_arm.place(position#7)",  # unregistered position
    "ro_arm.pick(obj_cup, position#3)",  # wrong arity
    "ro_dog.moveto(position#3)",  # wrong arity
    "ro_dog.moveto(position#3, none)",  # wrong argument kinds
    "pick(ro_arm, obj_cup)",  # the other syntax: one form is enough for decoding
    "ro_arm.pick(obj_cup) ",  # nothing after the call
    "endPlanning(done)",
])
def test_the_grammar_refuses_anything_else(text):
    assert not accepts(action_ebnf(names()), text)


def test_the_grammar_follows_the_fleet():
    without_dog = action_ebnf(names(FLEET[1:]))
    assert not accepts(without_dog, "ro_dog.moveto(none, position#2)")
    assert accepts(without_dog, "ro_arm.pick(obj_cup)")
    assert accepts(action_ebnf(names([])), "LoAError()")
