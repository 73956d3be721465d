"""Grounding task text to goals. Most cases use the lexical similarity (no model load); one uses
the packaged MiniLM for a paraphrase that shares no word with the object's name."""

import pytest

from fleet_planner.symbolic.embeddings import LexicalEmbedder, MiniLMEmbedder, minilm_installed
from fleet_planner.symbolic.grounding import ground
from fleet_planner.symbolic.lexicon import tokens
from fleet_planner.symbolic.parse import parse
from fleet_planner.world import WorldState
from protocol.site import RobotCard, Site

SITE = Site.model_validate({
    "workspaces": [{"name": "ws_ground", "positions": ["position#1", "position#2"]},
                   {"name": "ws_couch", "positions": ["position#3", "position#4"]},
                   {"name": "ws_unit_1", "positions": ["position#5"]},
                   {"name": "ws_unit_2", "positions": ["position#6"]},
                   {"name": "ws_bin", "positions": ["position#7"]},
                   {"name": "ws_shredder", "positions": ["position#8"]}],
    "objects": [{"name": "obj_remote_control", "position": "position#4", "weight": 50},
                {"name": "obj_seat_1", "position": "position#3", "weight": 900},
                {"name": "obj_seat_2", "position": "position#4", "weight": 900},
                {"name": "obj_document", "position": "position#5", "weight": 20},
                {"name": "obj_drawer_lock", "position": "position#5", "weight": 10},
                {"name": "obj_coke_can", "position": "position#1", "weight": 300},
                {"name": "obj_bedsheet", "position": "position#4", "weight": 400}],
    "users": [{"name": "user#1", "position": "position#2"}],
})
ARM = RobotCard(name="ro_arm", kind="arm", skills=["pick(name)", "place(position#x)"], workload=1000,
                position="position#3")
STATE = WorldState.build(SITE, [ARM])
LEX = LexicalEmbedder()


def goals(task, **kw):
    g = ground(task, STATE, embedder=LEX, **kw)
    return g.goals.describe(), g


def test_hand_me_goes_to_the_user_and_keeps_scores():
    described, g = goals("hand me the remote control from behind the couch")
    assert described == ["obj_remote_control@user#1"]
    (mention,) = g.mentions
    assert mention.chosen == ["obj_remote_control"] and mention.score == 1.0
    assert g.to_dict()["mentions"][0]["alternatives"]  # runner-ups are kept


def test_workspaces_ordinals_and_purpose():
    assert goals("transfer the document to the second unit")[0] == ["obj_document@ws_unit_2"]
    assert goals("Put the remote control in the bin")[0] == ["obj_remote_control@ws_bin"]
    assert goals("move the remote control to position 1")[0] == ["obj_remote_control@position#1"]


def test_a_locked_drawer_is_unlocked_before_the_pick():
    described, _ = goals("retrieve the document from the locked drawer for shredding")
    assert described == ["obj_document@ws_shredder",
                         "unlock:obj_drawer_lock (before moving obj_document)"]
    described, _ = goals("Retrieve the document from behind the drawer lock and bring it to me.")
    assert described == ["obj_document@user#1", "unlock:obj_drawer_lock (before moving obj_document)"]


def test_plurals_take_every_match_and_singulars_record_alternatives():
    assert goals("wipe each seat")[0] == ["wipe:obj_seat_1", "wipe:obj_seat_2"]
    described, g = goals("wipe the seat")
    assert described == ["wipe:obj_seat_1"]
    assert g.mentions[0].alternatives[0].name == "obj_seat_2"  # the runner-up, same score


def test_order_of_skill_and_delivery():
    after = goals("Bring the bedsheet to user#1 and fold it there.")[0]
    assert after == ["obj_bedsheet@user#1", "foldsheet:obj_bedsheet (at its destination)"]
    before = goals("Take the bedsheet to user#1 once it has been folded.")[0]
    assert before == ["obj_bedsheet@user#1", "foldsheet:obj_bedsheet"]
    assert goals("The document needs to be wiped.")[0] == ["wipe:obj_document"]
    assert goals("user#1 needs the document: take it to them.")[0] == ["obj_document@user#1"]


def test_absent_objects_and_empty_tasks_are_missing_never_invented():
    described, g = goals("bring me the vase")
    assert described == [] and g.goals.missing == ("vase",)
    assert goals("put the remote control in the fridge")[1].goals.missing == ("fridge",)
    assert goals("dance")[1].goals.missing  # nothing to ground: the planner answers LoO


def test_parse_clauses():
    clauses = parse(tokens("Collect the bottle and put it in the bin"))
    assert [c.verb for c in clauses] == ["collect", "put"]
    assert clauses[1].destination().words == ["bin"]


@pytest.mark.skipif(not minilm_installed(), reason="the [planning] extra is not installed")
def test_minilm_grounds_a_paraphrase():
    minilm = MiniLMEmbedder()
    g = ground("hand me the soda", STATE, embedder=minilm)
    assert g.goals.describe() == ["obj_coke_can@user#1"]
    assert g.embedder == "all-MiniLM-L6-v2" and 0.6 <= g.mentions[0].score < 1.0
    assert ground("hand me the soda", STATE, embedder=LEX).goals.missing == ("soda",)
    both = ground("put the soda on the sofa", STATE, embedder=minilm)
    assert both.goals.describe() == ["obj_coke_can@ws_couch"]
