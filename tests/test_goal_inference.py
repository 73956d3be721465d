"""Goal inference on requests worded as people write them (symbolic/infer.py), with the lexical
similarity (no model load) but for one case with the packaged MiniLM: roles, sources, needs, several
goals, unknown verbs, ties, spoken wording."""

import pytest

from fleet_planner.loop import InProcessExecutor, Mission, PlanningLoop
from fleet_planner.symbolic import lexicon as L
from fleet_planner.symbolic.backend import SymbolicBackend
from fleet_planner.symbolic.embeddings import LexicalEmbedder, MiniLMEmbedder, minilm_installed
from fleet_planner.symbolic.feasibility import assess
from fleet_planner.symbolic.infer import infer
from fleet_planner.symbolic.spans import clause_view
from fleet_planner.symbolic.words import correct
from fleet_planner.world import WorldState
from protocol.site import RobotCard, Site

SITE = Site.model_validate({
    "workspaces": [{"name": "ws_ground", "positions": ["position#1", "position#2"]},
                   {"name": "ws_lectern", "positions": ["position#3"]},
                   {"name": "ws_seat_1", "positions": ["position#4"]},
                   {"name": "ws_seat_2", "positions": ["position#5"]},
                   {"name": "ws_shelf", "positions": ["position#6", "position#7"]},
                   {"name": "ws_operating_room", "positions": ["position#8"]}],
    "objects": [{"name": "obj_usb_drive", "position": "position#3", "weight": 20},
                {"name": "obj_notes_1", "position": "position#6", "weight": 100},
                {"name": "obj_notes_2", "position": "position#7", "weight": 100},
                {"name": "obj_cup_1", "position": "position#6", "weight": 100},
                {"name": "obj_cup_2", "position": "position#7", "weight": 100},
                {"name": "obj_coffee_spill", "position": "position#4", "weight": 0}],
    "users": [{"name": "user#1", "position": "position#3"}, {"name": "user#2", "position": "position#5"}],
})
HUMAN = RobotCard(name="ro_human", kind="human", workload=5000, position="position#1",
                  skills=["moveto(name, position#x)", "pick(name)", "wipe(name)", "place(position#x)"])
STATE = WorldState.build(SITE, [HUMAN])
LEX = LexicalEmbedder()


def goals(task):
    found = infer(task, STATE, LEX)
    return sorted(found.goals.describe()), found


def goals_on(state):
    """The sorted goals inferred on `state`, as a function of the task."""
    return lambda task: sorted(infer(task, state, LEX).goals.describe())


def test_a_person_word_resolves_to_the_user_standing_where_the_text_says():
    assert goals("bring the USB drive on the lectern to the person in seat 2")[0] == [
        "obj_usb_drive@user#2"]  # "on the lectern" is where it is, not where it goes
    assert goals("the student at seat 2 needs notes 1")[0] == ["obj_notes_1@user#2"]


def test_needs_and_questions_go_to_the_requester():
    assert goals("I need notes 2")[0] == ["obj_notes_2@user#1"]
    assert goals("where is notes 1? could I have it")[0] == ["obj_notes_1@user#1"]


def test_several_goals_pair_each_object_with_its_own_place():
    assert goals("put notes 1 on seat 1 and notes 2 on seat 2")[0] == [
        "obj_notes_1@ws_seat_1", "obj_notes_2@ws_seat_2"]
    assert goals("notes 1 to seat 2, notes 2 to the OR")[0] == [
        "obj_notes_1@ws_seat_2", "obj_notes_2@ws_operating_room"]  # initials name a workspace


def test_cleaning_a_spill_wipes_it_and_unknown_actions_are_skills_nobody_has():
    assert goals("clean up the spilled coffee please")[0] == ["wipe:obj_coffee_spill"]
    described, found = goals("sterilize the usb drive")
    assert described == ["sterilize:obj_usb_drive"]
    assert assess(STATE, found.goals).signal == "LoSError"  # never a silent success


def test_only_what_must_be_acted_on_can_be_missing():
    described, found = goals("bring the stapler to the person at seat 2")
    assert described == [] and found.goals.missing == ("stapler",)
    # a place word that names nothing here is a hint, not a requirement
    assert goals("bring notes 2 to the surgeon to optimize the smoke flow")[0] == ["obj_notes_2@user#1"]


def test_a_near_tie_asks_with_alternatives_and_typos_are_read():
    described, found = goals("bring me a cup")
    assert described in (["obj_cup_1@user#1"], ["obj_cup_2@user#1"])
    assert found.ask and len(found.choices) >= 2
    assert {c[0].split("@")[0] for c in found.choices} == {"obj_cup_1", "obj_cup_2"}
    assert correct(["bring", "the", "notse", "to", "the", "lecturn"], {"the", "to"},
                   {"bring", "notes", "lectern"}) == ["bring", "the", "notes", "to", "the", "lectern"]


def test_goals_already_holding_are_said_never_silently_succeeded():
    loop = PlanningLoop(SymbolicBackend(embedder=LEX), InProcessExecutor(), SITE, lambda: [HUMAN])
    record = loop.run(Mission("leave the usb drive on the lectern", max_steps=5))
    assert record.signal in ("endPlanning", "LoOError")
    assert record.steps and "already" in record.steps[-1].attempts[-1].raw


def test_the_operator_answer_re_targets_the_goals():
    backend = SymbolicBackend(embedder="lexical")
    loop = PlanningLoop(backend, InProcessExecutor(), SITE, lambda: [HUMAN])
    backend.start(Mission("bring me a cup"), loop._env(STATE))
    assert backend.grounding.ask
    wanted = backend.grounding.choices[1]
    assert backend.answer(9).startswith("no choice")
    assert backend.answer(2).startswith("goals set to")
    record = loop.run(Mission("bring me a cup", max_steps=20))  # start() again: the answer is kept
    assert record.signal == "endPlanning"
    assert any(e.type == "question" for e in record.events)
    assert wanted and backend.goals is not None


def test_how_people_write_modal_questions_speakers_addressees_and_shorthand():
    assert goals("could I get notes 2")[0] == ["obj_notes_2@user#1"]  # a request, not "I get"
    assert goals("Notes 1, please. I am at the shelf.")[0] == ["obj_notes_1@user#1"]
    assert goals("the kid on seat 2 gets notes 1")[0] == ["obj_notes_1@user#2"]
    assert goals("Seat 2 student: notes 1, quick!")[0] == ["obj_notes_1@user#2"]
    assert goals("notes 1 -> seat 1 & notes 2 -> seat 2")[0] == [
        "obj_notes_1@ws_seat_1", "obj_notes_2@ws_seat_2"]
    assert goals("seat 1 is short on paper, we need notes 2 there")[0] == ["obj_notes_2@ws_seat_1"]
    assert goals("I was told that notes 1 should be on the lectern")[0] == ["obj_notes_1@ws_lectern"]


def test_verbs_no_list_knows_and_vague_verbs_on_a_spill():
    described, found = goals("shred the notes 1, nobody needs them")
    assert described == ["shred:obj_notes_1"] and assess(STATE, found.goals).signal == "LoSError"
    assert goals("coffee all over seat 1, ugh. sort it out")[0] == ["wipe:obj_coffee_spill"]
    assert goals("notes 2 has ugly water stains, put it on seat 1")[0] == ["obj_notes_2@ws_seat_1"]


def test_an_action_nobody_has_on_no_object_is_lacking_a_skill_not_an_object():
    described, found = goals("vacuum under the lectern")
    assert described == [] and not found.goals.missing and found.goals.actions == ("vacuum",)
    assert assess(STATE, found.goals).signal == "LoSError"
    loop = PlanningLoop(SymbolicBackend(embedder=LEX), InProcessExecutor(), SITE, lambda: [HUMAN])
    assert loop.run(Mission("vacuum under the lectern", max_steps=5)).signal == "LoSError"


def test_numbers_written_with_a_sign_and_parts_named_after_a_determiner():
    from fleet_planner.symbolic import lexicon as L
    assert L.tokens("beaker #2, table no. 1 to position#3") == [
        "beaker", "2", ",", "table", "1", "to", "position#3"]
    assert goals("notes #2 to seat 1")[0] == ["obj_notes_2@ws_seat_1"]


def test_the_other_one_is_the_object_of_that_kind_the_task_does_not_name():
    assert goals("take notes 1 to seat 2 and the other one to seat 1")[0] == [
        "obj_notes_1@ws_seat_2", "obj_notes_2@ws_seat_1"]
    assert goals("give user 2 the other notes, not notes 1")[0] == ["obj_notes_2@user#2"]
    assert goals("put cup 2 on seat 1 and the other cup on seat 2")[0] == [
        "obj_cup_1@ws_seat_2", "obj_cup_2@ws_seat_1"]


def test_what_is_not_to_be_done_is_not_done_and_a_verb_before_a_name_starts_a_clause():
    assert goals("Don't bring notes 1, bring notes 2 to seat 1")[0] == ["obj_notes_2@ws_seat_1"]
    assert goals("put notes 1 on seat 1 but leave notes 2 where it is")[0] == ["obj_notes_1@ws_seat_1"]
    assert goals("put notes 1 on seat 1, bring notes 2 to seat 2")[0] == [
        "obj_notes_1@ws_seat_1", "obj_notes_2@ws_seat_2"]
    assert goals("the coffee on seat 1 needs mopping")[0] == ["wipe:obj_coffee_spill"]  # never carried


def test_infinitives_after_a_need_and_telegraphic_destinations():
    assert goals("is it possible to have the usb drive delivered at seat 1?")[0] == [
        "obj_usb_drive@ws_seat_1"]
    assert goals("we want to see notes 1 on the lectern")[0] == ["obj_notes_1@ws_lectern"]
    assert goals("notes 1 seat 2")[0] == ["obj_notes_1@ws_seat_2"]


def test_an_action_nobody_has_is_los_even_on_a_verb_before_a_name_or_on_nothing_present():
    for task in ("please laminate notes 2", "translate notes 1 into French", "water the plants",
                 "vacuum the floor by seat 1"):
        assert assess(STATE, goals(task)[1].goals).signal == "LoSError", task
    assert goals("red cup to seat 2")[0] == ["obj_cup_1@ws_seat_2"]  # "red" is no verb
    assert goals("cup drive to seat 2")[0] == ["obj_cup_1@ws_seat_2"]  # a noun on its way, no verb
    rolled = goals("could you roll the usb drive up properly, it is all tangled")[1]
    assert assess(STATE, rolled.goals).signal == "LoSError"  # shaping it; the drive is here


def test_a_passive_need_names_its_action():
    assert goals("notes 1 needs to be laminated")[0] == ["laminate:obj_notes_1"]
    assert goals("cup 1 should be washed")[0] == ["wash:obj_cup_1"]  # the list's action, not wipe
    assert goals("notes 2 needs to be delivered to seat 1")[0] == ["obj_notes_2@ws_seat_1"]


def test_everything_from_a_place_is_every_object_standing_there():
    assert goals("put everything from the shelf on seat 1")[0] == [
        "obj_cup_1@ws_seat_1", "obj_cup_2@ws_seat_1", "obj_notes_1@ws_seat_1", "obj_notes_2@ws_seat_1"]


OFFICE = WorldState.build(Site.model_validate({
    "workspaces": [{"name": "ws_ground", "positions": ["position#1", "position#2"]},
                   {"name": "ws_desk", "positions": ["position#3", "position#4"]},
                   {"name": "ws_cupboard", "positions": ["position#5"]}],
    "objects": [{"name": "obj_stapler", "position": "position#5", "weight": 300},
                {"name": "obj_cup", "position": "position#3", "weight": 250},
                {"name": "obj_laptop", "position": "position#4", "weight": 1500},
                {"name": "obj_coffee_spill", "position": "position#4", "weight": 0}],
    "users": [{"name": "user#1", "position": "position#2"}]}), [HUMAN])


def test_an_object_described_instead_of_named_is_the_one_its_definition_fits():
    def office(task):
        return infer(task, OFFICE, LEX).goals
    assert office("hand me the thing you staple with").describe() == ["obj_stapler@user#1"]
    # "coffee" is part of the description, and a spill is no thing one drinks out of
    assert office("could someone bring me the thing I drink my coffee out of").describe() == [
        "obj_cup@user#1"]
    assert office("put the thing I drink out of in the cupboard").describe() == ["obj_cup@ws_cupboard"]
    missing = office("bring me the thing you hammer nails with")
    assert missing.describe() == [] and assess(OFFICE, missing).signal == "LoOError"


def test_a_clause_with_its_own_subject_is_a_goal_of_its_own():
    assert goals("bring me notes 1, and the usb drive can go to seat 2")[0] == [
        "obj_notes_1@user#1", "obj_usb_drive@ws_seat_2"]
    assert goals("both notes 1 and notes 2 should go to seat 1")[0] == [  # one subject
        "obj_notes_1@ws_seat_1", "obj_notes_2@ws_seat_1"]
    assert goals("Someone bring me notes 2")[0] == ["obj_notes_2@user#1"]  # no object


def test_numbers_in_words_time_phrases_and_the_spill_a_wipe_means():
    assert goals("lay out notes one on seat one")[0] == ["obj_notes_1@ws_seat_1"]
    assert goals("after lunch notes 1 goes back to the shelf")[0] == []  # it is there already
    assert goals("after lunch notes 1 goes to seat 2")[0] == ["obj_notes_1@ws_seat_2"]
    assert goals("ugh, could one of you mop that up before it gets to notes 1")[0] == [
        "wipe:obj_coffee_spill"]  # the one spill; the thing "it" does is no task
    assert goals("bring notes 2 to seat 1 before the lecture")[0] == ["obj_notes_2@ws_seat_1"]


def test_object_first_wording_numbered_steps_and_possessed_places():
    assert goals("notes 1 from the shelf, put on seat 2")[0] == ["obj_notes_1@ws_seat_2"]
    assert goals("1) notes 1 to seat 1 2) notes 2 to seat 2")[0] == [
        "obj_notes_1@ws_seat_1", "obj_notes_2@ws_seat_2"]
    assert goals("to seat 1 bring notes 1, plus notes 2")[0] == [
        "obj_notes_1@ws_seat_1", "obj_notes_2@ws_seat_1"]
    assert goals("there's no usb drive on seat 1")[0] == ["obj_usb_drive@ws_seat_1"]
    assert goals("the lady at seat 2 wants notes 1, and put notes 2 on her seat")[0] == [
        "obj_notes_1@user#2", "obj_notes_2@ws_seat_2"]


def test_first_before_a_verb_orders_steps_and_after_before_a_verb_is_then():
    assert goals("first bring notes 2 to seat 1")[0] == ["obj_notes_2@ws_seat_1"]
    assert goals("bring me the first cup")[0] == ["obj_cup_1@user#1"]
    assert goals("notes 1: first take it to seat 1, after bring notes 2 to seat 2")[0] == [
        "obj_notes_1@ws_seat_1", "obj_notes_2@ws_seat_2"]


def test_a_phrase_is_read_against_the_definitions_only_when_one_stands_clear():
    from fleet_planner.symbolic.clauses import DEFINED_SCORE, Scorer
    from fleet_planner.symbolic.spans import Scored
    scorer = Scorer(OFFICE, LEX)
    low = [Scored(o, 0.1) for o in OFFICE.objects]
    found = scorer._by_definition(["small", "open", "container", "used", "for", "drinking"], low)
    assert found[0] == Scored("obj_cup", DEFINED_SCORE)  # "cup: a small open container ..."
    assert scorer._by_definition(["hammer"], low) == low  # no definition stands out


def test_there_is_where_the_speaker_said_and_reading_aloud_is_an_action_nobody_has():
    assert goals("I'm moving to seat 1: bring notes 2 there")[0] == ["obj_notes_2@ws_seat_1"]
    read = goals("read notes 1 aloud to me")[1]
    assert assess(STATE, read.goals).signal == "LoSError"


def test_a_verb_with_only_a_destination_acts_on_what_was_said_before():
    assert goals("notes 1 take from the shelf and put on seat 2")[0] == ["obj_notes_1@ws_seat_2"]
    assert goals("1) notes 1 take off the shelf and store on seat 1 2) notes 2 to seat 2")[0] == [
        "obj_notes_1@ws_seat_1", "obj_notes_2@ws_seat_2"]


def test_a_category_word_with_a_description_takes_the_object_the_words_fit():
    workshop = WorldState.build(Site.model_validate({
        "workspaces": [{"name": "ws_ground", "positions": ["position#1"]},
                       {"name": "ws_tool_wall", "positions": ["position#2", "position#3"]},
                       {"name": "ws_workbench", "positions": ["position#4"]}],
        "objects": [{"name": "obj_wrench", "position": "position#2", "weight": 500},
                    {"name": "obj_screwdriver", "position": "position#3", "weight": 200}],
        "users": [{"name": "user#1", "position": "position#1"}]}), [HUMAN])
    found = infer("the tool for driving screws, from the wall to the workbench", workshop, LEX)
    assert found.goals.describe() == ["obj_screwdriver@ws_workbench"]


def test_spoken_wording_fillers_corrections_and_asides():
    # fillers and interjections are no object phrases
    assert goals("um so basically i need notes 2 lol")[0] == ["obj_notes_2@user#1"]
    # a correction replaces what it corrects, before or after it
    assert goals("put notes 1 on seat 1 no wait on seat 2")[0] == ["obj_notes_1@ws_seat_2"]
    assert goals("bring me cup 1, cup 2 i mean, thanks")[0] == ["obj_cup_2@user#1"]
    # an aside after a comma says how things are, it asks for nothing
    assert goals("put notes 1 on seat 2, it is fragile")[0] == ["obj_notes_1@ws_seat_2"]
    # no apostrophes: where the speaker is, is no destination
    # "im at seat 2": the one asking stands where user#2 is, so that is where "me" is
    assert goals("could you bring notes 1 to me im at seat 2")[0] == ["obj_notes_1@user#2"]
    assert goals("cup 2, give me under the lectern")[0] == ["obj_cup_2@user#1"]
    # a verbless step goes where the step before said; a number ends a name
    assert goals("1) notes 1 to seat 1 2) also cup 1 there")[0] == [
        "obj_cup_1@ws_seat_1", "obj_notes_1@ws_seat_1"]
    assert goals("hand out notes 1 on seat 1 notes 2 on seat 2")[0] == [
        "obj_notes_1@ws_seat_1", "obj_notes_2@ws_seat_2"]
    # "X please" asks for X
    assert goals("notes 2 from the shelf please")[0] == ["obj_notes_2@user#1"]


@pytest.mark.skipif(not minilm_installed(), reason="the [planning] extra is not installed")
def test_a_word_no_dictionary_has_names_the_closest_object_and_a_dictionary_word_stays_absent():
    classroom = Site.model_validate({
        "workspaces": [{"name": "ws_lectern", "positions": ["position#1"]},
                       {"name": "ws_shelf", "positions": ["position#2"]}],
        "objects": [{"name": "obj_remote", "position": "position#2", "weight": 100},
                    {"name": "obj_marker", "position": "position#2", "weight": 20},
                    {"name": "obj_usb_drive", "position": "position#2", "weight": 20}],
        "users": [{"name": "user#1", "position": "position#1"}]})
    state = WorldState.build(classroom, [HUMAN.model_copy(update={"position": "position#1"})])
    minilm = MiniLMEmbedder()
    found = infer("toss me the clicker", state, minilm)  # slang, in no dictionary
    assert sorted(found.goals.describe()) == ["obj_remote@user#1"]
    for absent in ("bring me the scissors", "bring me the scisors", "hand me the kettle"):
        found = infer(absent, state, minilm)  # dictionary words (a slip away) for absent things
        assert not found.goals.places and found.goals.missing, absent
    stage = Site.model_validate({
        "workspaces": [{"name": "ws_stage", "positions": ["position#1"]},
                       {"name": "ws_instrument_room", "positions": ["position#2"]}],
        "objects": [{"name": "obj_violin", "position": "position#2", "weight": 500},
                    {"name": "obj_music_stand", "position": "position#2", "weight": 900}],
        "users": [{"name": "user#1", "position": "position#1"}]})
    state = WorldState.build(stage, [HUMAN.model_copy(update={"position": "position#1"})])
    found = infer("fetch the cello from the instrument room", state, minilm)  # another kind
    assert not found.goals.places and found.goals.missing == ("cello",)
    found = infer("fetch the fiddle from the instrument room", state, minilm)  # another name
    assert sorted(found.goals.describe()) == ["obj_violin@user#1"]


def test_counts_and_where_things_belong():
    assert goals("both lots of notes onto the lectern")[0] == [
        "obj_notes_1@ws_lectern", "obj_notes_2@ws_lectern"]
    assert goals("two lots of notes onto the lectern")[0] == [  # a count, not notes 2
        "obj_notes_1@ws_lectern", "obj_notes_2@ws_lectern"]
    assert goals("the usb drive belongs with the other notes on seat 1, put it back")[0] == [
        "obj_usb_drive@ws_seat_1"]
    assert goals("there is another one up on the shelf, chuck notes 2 to me")[0] == [
        "obj_notes_2@user#1"]  # "another" is no verb


def test_a_place_said_of_one_object_and_a_verb_in_a_relative_clause_ask_for_nothing():
    # the usb drive stands on the lectern: that phrase says where it is, seat 2 is for both
    assert goals("put notes 1 and the usb drive on the lectern both away on seat 2")[0] == [
        "obj_notes_1@ws_seat_2", "obj_usb_drive@ws_seat_2"]
    assert goals("cup 1 has a lid that nobody can shift")[0] == []  # what the lid is: no fetching


def test_insider_wording_robots_asked_piles_and_things_brought_along():
    # a robot asked by kind takes the next word as its verb: an action nobody here has
    ironed = goals("could the housekeeping bot iron notes 1")[1]
    assert assess(STATE, ironed.goals).signal == "LoSError"
    # "it's ..." after a request is an aside, not a second request for the same thing
    assert goals("put notes 1 on seat 2. It's all confidential.")[0] == ["obj_notes_1@ws_seat_2"]
    assert goals("hand cup 2 to the person at seat 2, it's getting cold!")[0] == ["obj_cup_2@user#2"]
    assert goals("hand out the notes: first pile to seat 1, second pile to seat 2")[0] == [
        "obj_notes_1@ws_seat_1", "obj_notes_2@ws_seat_2"]
    assert goals("notes 1 is on the shelf. Could you bring it with cup 2?")[0] == [
        "obj_cup_2@user#1", "obj_notes_1@user#1"]
    assert goals("take notes 1 to seat 1, and while you're at it cup 2 can go on seat 2")[0] == [
        "obj_cup_2@ws_seat_2", "obj_notes_1@ws_seat_1"]


def test_shortages_complaints_colleagues_and_reasons_that_name_no_thing():
    # a shortage said of a place sends the thing there, also when the speaker says "we're"
    assert goals("seat 1 has no usb drive, seriously?")[0] == ["obj_usb_drive@ws_seat_1"]
    assert goals("we're out of usb drives over at seat 1, send the drive from the lectern")[0] == [
        "obj_usb_drive@ws_seat_1"]
    # a person word is someone other than the one asking
    assert goals("pass notes 1 to my colleague, not to me")[0] == ["obj_notes_1@user#2"]
    # a thing that has something is no need: only the wipe is asked for
    assert goals("why does cup 1 always have those ugly stains? give it a wipe, would you")[0] == [
        "wipe:obj_cup_1"]
    # an object left without a place by its clause goes where the next one sends them both
    assert goals("tidy the shelf a bit, cup 1 and notes 2 can both go on seat 1")[0] == [
        "obj_cup_1@ws_seat_1", "obj_notes_2@ws_seat_1"]
    # the carried object is no phrase of its own clause ("bring it with ..." once crashed here)
    assert "obj_notes_2@user#1" in goals("tidy the shelf a bit, cup 1. then bring it with notes 2")[0]
    # a noun after "any" is no verb, and an abstraction ("chance") is no missing thing
    found = goals("is there any chance one of you could find the stapler")[1]
    assert found.goals.missing == ("stapler",)


def test_an_object_no_robot_can_lift_is_lol_wherever_the_task_sends_it():
    heavy = Site.model_validate({**SITE.model_dump(), "objects": [
        *SITE.model_dump()["objects"],
        {"name": "obj_suitcase", "position": "position#6", "weight": 9000}]})
    state = WorldState.build(heavy, [HUMAN])
    found = infer("lift my suitcase off the shelf and put it by the door", state, LEX)
    assert not found.goals.missing  # "the door" is no place here, but that is not what stops it
    assert assess(state, found.goals).signal == "LoLError"


def test_voice_typed_numbers_and_asides_are_no_topic():
    assert goals("put notes to on seat 1")[0] == ["obj_notes_2@ws_seat_1"]  # "two", voice-typed
    # "it" is the thing talked about, not what the speaker's hands are full with
    described = goals("cup 1 has a stain nobody can shift, my hands are full with notes 2. "
                      "can you wipe it for me?")[0]
    assert [d.split()[0] for d in described if d.startswith("wipe:")] == ["wipe:obj_cup_1"]
    assert goals("I'm done with notes 1, take it to seat 2")[0] == ["obj_notes_1@ws_seat_2"]


def test_a_name_word_after_a_colour_and_a_direction_word_after_a_name():
    shed = Site.model_validate({
        "workspaces": [{"name": "ws_shed", "positions": ["position#1"]},
                       {"name": "ws_bench", "positions": ["position#2"]},
                       {"name": "ws_wings", "positions": ["position#3"]}],
        "objects": [{"name": "obj_watering_can", "position": "position#1", "weight": 500},
                    {"name": "obj_grand_piano", "position": "position#2", "weight": 9000}],
        "users": [{"name": "user#1", "position": "position#2"}]})
    state = WorldState.build(shed, [HUMAN.model_copy(update={"position": "position#2"})])
    # "can" closing a phrase is the watering can, not the modal; "green" says nothing against it
    found = infer("the green can with the long spout in the shed, could it come to the bench?",
                  state, LEX)
    assert found.goals.describe() == ["obj_watering_can@ws_bench"]
    found = infer("shove the grand offstage into the wings", state, LEX)  # too heavy: LoL, not LoO
    assert found.goals.describe() == ["obj_grand_piano@ws_wings"]
    assert assess(state, found.goals).signal == "LoLError"


def test_obligations_due_things_and_gerunds_after_a_need_are_requests():
    assert goals("cup 1 has to come off the shelf onto seat 2")[0] == ["obj_cup_1@ws_seat_2"]
    assert goals("notes 1 and cup 2, each is to be stowed on the lectern")[0] == [
        "obj_cup_2@ws_lectern", "obj_notes_1@ws_lectern"]
    assert goals("notes 2 is due back on seat 1")[0] == ["obj_notes_2@ws_seat_1"]
    # an action asked for in a gerund: a skill here, or one nobody has (LoS, never a fetch)
    found = goals("the usb drive on the lectern needs sterilising. Could that be done?")[1]
    assert found.goals.describe() == ["sterilise:obj_usb_drive"]
    assert assess(STATE, found.goals).signal == "LoSError"
    found = goals("cup 1 hasn't been varnished yet. That needs doing today.")[1]
    assert assess(STATE, found.goals).signal == "LoSError"  # "that" is cup 1, "doing" the action
    # a lack said with a contraction is a want; "that one" is the thing said just before
    assert goals("the student in seat two hasn't got notes 2 yet. could it be given to her?")[0] == [
        "obj_notes_2@user#2"]
    assert goals("cup 1 is due on seat 1, and notes 2, that one has to go to seat 2")[0] == [
        "obj_cup_1@ws_seat_1", "obj_notes_2@ws_seat_2"]


def test_a_complaint_with_no_request_asks_for_the_skill_that_puts_it_right():
    polisher = RobotCard(name="ro_polisher", kind="human", workload=5000, position="position#6",
                         skills=["moveto(name, position#x)", "pick(name)", "place(position#x)",
                                 "wipe(name)", "polish(name)"])
    state = WorldState.build(SITE, [polisher])

    def said(task):
        return infer(task, state, LEX).goals.describe()

    assert said("cup 1 on the shelf has water marks all over it. Not fit to serve in.") == [
        "polish:obj_cup_1"]
    assert said("cup 2 is covered in dried crust, yuck") == ["wipe:obj_cup_2"]
    assert said("there's a sticky puddle on seat 1 where the kid sat") == ["wipe:obj_coffee_spill"]
    # the thing a statement is about, not one in its prepositional phrase, is "it"
    assert said("cup 1 next to the notes is sticky. give it a wipe") == ["wipe:obj_cup_1"]


def test_what_a_statement_names_is_what_it_and_them_refer_to_later():
    # the thing a statement is done with is what "it" means next
    assert goals("I'm done with the usb drive. It belongs on the shelf, not on seat 1")[0] == [
        "obj_usb_drive@ws_shelf"]
    # "both of them": every thing the statement named, not the last one
    assert goals("cup 1 and notes 2 are both on the shelf, I'd like both of them here with me")[0] == [
        "obj_cup_1@user#1", "obj_notes_2@user#1"]
    # "go to him": the person named before
    assert goals("hand cup 1 to the student at seat 2, and notes 1 goes to him as well")[0] == [
        "obj_cup_1@user#2", "obj_notes_1@user#2"]
    # "given a good shake": the noun is the action, one nobody here has
    found = goals("could cup 2 be given a good shake to mix it?")[1]
    assert assess(STATE, found.goals).signal == "LoSError"


def test_a_place_that_introduces_the_speakers_and_a_skill_word_describing_a_noun():
    # "seat 1 here": the speakers are there, so what "we" lack goes there, not to user#1
    assert goals("seat 1 here, we have run out of usb drives. There's one on the lectern")[0] == [
        "obj_usb_drive@ws_seat_1"]
    # "the open day": a skill word that is also an adjective describes the noun, no opening
    assert goals("for the open day demo: notes 1 from the shelf onto seat 2")[0] == [
        "obj_notes_1@ws_seat_2"]


def test_the_middle_and_the_last_of_numbered_places():
    assert goals("the student in the last seat needs cup 1")[0] == ["obj_cup_1@user#2"]
    rows = Site.model_validate({**SITE.model_dump(), "workspaces": [
        *SITE.model_dump()["workspaces"], {"name": "ws_seat_3", "positions": ["position#9"]}]})
    found = infer("put cup 2 on the middle seat", WorldState.build(rows, [HUMAN]), LEX)
    assert found.goals.describe() == ["obj_cup_2@ws_seat_2"]


def _variant(moves: dict[str, str] | None = None, extra: tuple[dict, ...] = (),
             spaces: tuple[dict, ...] = ()) -> WorldState:
    """The test site with objects moved or added (and workspaces), and a robot that also
    unlocks, opens, pours and folds."""
    spec = SITE.model_dump()
    spec["workspaces"] += list(spaces)
    spec["objects"] = [{**o, "position": (moves or {}).get(o["name"], o["position"])}
                       for o in spec["objects"]]
    spec["objects"] += list(extra)
    skilled = RobotCard(name="ro_skilled", kind="human", workload=5000, position="position#1",
                        skills=["moveto(name, position#x)", "pick(name)", "place(position#x)",
                                "wipe(name)", "unlock(name)", "open(name)", "pour(name)",
                                "foldsheet(name)", "unscrew(name)", "unwrap(name)", "polish(name)"])
    return WorldState.build(Site.model_validate(spec), [skilled])


def test_a_noun_after_a_name_word_and_wanting_said_as_being_after_it():
    # "my memory stick": the head of a compound after a determiner is no verb
    assert clause_view(L.tokens("the student needs my memory stick , it is here"), set()).verb is None
    assert goals("the student in seat 2 needs my usb drive, it is on the lectern")[0] == [
        "obj_usb_drive@user#2"]
    assert goals("I was after notes 2. Somebody said it is on the shelf")[0] == ["obj_notes_2@user#1"]
    # "put it in my hands when you've found it": to the requester, "found" is finding
    assert goals("notes 1 is on the shelf, could you put it in my hands when you've found it?")[0] == [
        "obj_notes_1@user#1"]


def test_the_one_asking_is_the_user_standing_where_they_say_they_are():
    assert goals("teacher said i can have notes 2, can the robot give it to me? im in seat 2")[0] == [
        "obj_notes_2@user#2"]
    # "she needs it": the person said before, not the one asking (who has it already)
    assert goals("the student at seat 2 has a question. she needs notes 1 now")[0] == [
        "obj_notes_1@user#2"]
    assert goals("the usb drive has her slides on it. she needs it now")[0] == ["obj_usb_drive@user#2"]


def test_a_place_or_a_person_asking_for_things_listed_next_and_there():
    assert goals("seat 1 is asking for two things from the shelf: notes 1 and cup 2. "
                 "Both should end up there.")[0] == ["obj_cup_2@ws_seat_1", "obj_notes_1@ws_seat_1"]
    assert goals("the student at seat 2 wants both of them: notes 1 and cup 2")[0] == [
        "obj_cup_2@user#2", "obj_notes_1@user#2"]
    # "there": the place named last that is not where the thing already is
    assert goals("seat 1 has been waiting all morning. There is cup 1 on the shelf. "
                 "Get it over there")[0] == ["obj_cup_1@ws_seat_1"]


def test_passive_needs_places_by_a_thing_and_they():
    assert goals("cup 1 on the shelf is required in the OR")[0] == ["obj_cup_1@ws_operating_room"]
    assert goals("could cup 2 be next to the usb drive?")[0] == ["obj_cup_2@ws_lectern"]
    assert goals("both cups on the shelf are dirty. they go to seat 1")[0] == [
        "obj_cup_1@ws_seat_1", "obj_cup_2@ws_seat_1"]
    # a place after the thing fetched says where it is: never a missing destination
    assert goals("fetch me notes 1 on the windowsill")[0] == ["obj_notes_1@user#1"]


def test_a_plural_sent_where_one_of_them_already_is_moves_the_other():
    state = _variant({"obj_cup_2": "position#4"})
    assert infer("the cups go onto seat 1", state, LEX).goals.describe() == ["obj_cup_1@ws_seat_1"]


def test_pleas_locks_opened_emptying_and_a_contracted_is():
    state = _variant(extra=({"name": "obj_padlock", "position": "position#6", "weight": 200},
                            {"name": "obj_sheet", "position": "position#7", "weight": 300}))

    def said(task):
        return infer(task, state, LEX).goals.describe()

    assert said("I cannot get cup 1 open. Help?") == ["open:obj_cup_1"]
    assert said("the padlock on the shelf, pop it open") == ["unlock:obj_padlock"]
    assert said("cup 1 still has yesterday's coffee in it. It's to be emptied out.") == ["pour:obj_cup_1"]
    assert L.tokens("Bedsheet's all crumpled") == ["bedsheet", "is", "all", "crumpled"]
    assert said("Sheet's all crumpled. Fold it up neat.") == ["foldsheet:obj_sheet"]


def test_what_the_speaker_will_do_is_no_goal_beside_what_they_ask_for():
    described, found = goals("could you bring me notes 1, I need to sterilise it")
    assert described == ["obj_notes_1@user#1"] and any("own action" in n for n in found.notes)
    assert goals("I have to wipe cup 1, put it on seat 1 please")[0] == ["obj_cup_1@ws_seat_1"]
    # alone, it is what is asked; and "I need you to" asks the robot
    assert assess(STATE, goals("I need to sterilise notes 1")[1].goals).signal == "LoSError"
    assert goals("I need you to wipe cup 1")[0] == ["wipe:obj_cup_1"]


def test_topics_reported_needs_and_a_speaker_where_no_user_stands():
    state = _variant(extra=({"name": "obj_bandage", "position": "position#7", "weight": 50},))

    def said(task):
        return infer(task, state, LEX).goals.describe()

    # the part after a topic ("cup 1 on the shelf: the cap is ...") says which skill "get it off" is
    assert said("cup 1 on the shelf: the cap is on far too tight. Get it off.") == ["unscrew:obj_cup_1"]
    # "dusty" is no misspelt "dust", and "I keep sneezing" keeps nothing anywhere
    assert said("cup 2 on the shelf is so dusty I keep sneezing") == ["wipe:obj_cup_2"]
    # a kind of a rarer sense ("dressing": the medical one); "before it can be used": when, not what
    assert said("the dressing on the shelf is still in its packaging. It has to be unwrapped "
                "before it can be used on the patient") == ["unwrap:obj_bandage"]
    # a reporting verb ends the phrase of the one who speaks
    view = clause_view(L.tokens("the guest at table two says he still has no glass"), set())
    assert [s.words for s in view.spans][:2] == [["guest"], ["table", "two"]]
    assert goals("cup 1 currently held on the shelf is to be transferred to seat 1")[0] == [
        "obj_cup_1@ws_seat_1"]
    assert goals("the student at seat 2 says she still has no usb drive. Please hand her one.")[0] == [
        "obj_usb_drive@user#2"]
    # "im at seat 1", where no user stands: "me" is there
    assert goals("could I have cup 1? im at seat 1")[0] == ["obj_cup_1@ws_seat_1"]


def test_spills_said_of_a_place_topics_and_things_sent_first():
    state = _variant(spaces=({"name": "ws_returns_desk", "positions": ["position#9"]},))

    def said(task):
        return infer(task, state, LEX).goals.describe()

    # "now everything is sticky": the spill on the place said, not some thing there
    assert said("somebody knocked a drink over on seat 1 and now everything is sticky, ugh") == [
        "wipe:obj_coffee_spill"]
    # "return it": to the workspace named for returns, when no one says to whom
    assert said("I'm done with notes 2, return it for me please") == ["obj_notes_2@ws_returns_desk"]
    # "Swapping the notes:": a topic, no action; "set it down there, and cup 2 with it"
    assert goals("Swapping the notes: take notes 1 off the shelf and put it on seat 1")[0] == [
        "obj_notes_1@ws_seat_1"]
    assert goals("Cup 1 for seat 2 is up on the shelf. Set it down on seat 2, and notes 1 with it.")[0] == [
        "obj_cup_1@ws_seat_2", "obj_notes_1@ws_seat_2"]
    # what the speaker will do with a thing that is not here: the thing is what is missing
    found = goals("is there any way to get me a pair of scissors? I need to cut this diagram out")[1]
    assert assess(STATE, found.goals).signal == "LoOError"


def test_notices_pleas_that_are_no_action_and_those_said_before():
    state = _variant()

    def said(task):
        return infer(task, state, LEX).goals.describe()

    assert goals("please be advised that cup 1 on the shelf is to be taken to seat 1")[0] == [
        "obj_cup_1@ws_seat_1"]
    # "can't serve it like that" asks nothing: the complaint about the thing said does
    assert said("there are water spots all over cup 1 on the shelf, can't serve in it like that") == [
        "polish:obj_cup_1"]
    assert goals("cup 1 is on the shelf and notes 2 is on the lectern. Both of those should be "
                 "on seat 1, thanks")[0] == ["obj_cup_1@ws_seat_1", "obj_notes_2@ws_seat_1"]
    assert goals("we could do with cup 2 over here")[0] == ["obj_cup_2@user#1"]
    # a noun after its describing words, or before "that", is no verb
    assert clause_view(L.tokens("there is a ream, the big heavy pack"), set()).verb is None
    assert clause_view(L.tokens("she needs the memory stick that is up there"), set()).verb is None


def test_waste_words_as_a_destination_a_condition_at_a_place_and_a_kind_said_once():
    state = _variant(spaces=({"name": "ws_bin", "positions": ["position#9"]},))

    def said(task):
        return infer(task, state, LEX).goals.describe()

    # "chuck them in the rubbish": where waste goes, not where they stand ("on the shelf")
    assert said("cup 1 and cup 2 on the shelf, chuck them both in the rubbish would ya") == [
        "obj_cup_1@ws_bin", "obj_cup_2@ws_bin"]
    # "it is stifling in the OR, we could do with ...": the place the need is at
    assert goals("it is stifling in the operating room, we could do with cup 2")[0] == [
        "obj_cup_2@ws_operating_room"]
    station = _variant(spaces=({"name": "ws_nurse_station", "positions": ["position#9"]},))
    assert infer("cup 2, stat", station, LEX).goals.describe() == ["obj_cup_2@user#1"]  # "at once"
    # "notes number one on seat one, number two on seat two": notes 2, the kind said once
    assert goals("notes number one on seat one, number two on seat two")[0] == [
        "obj_notes_1@ws_seat_1", "obj_notes_2@ws_seat_2"]
    # "next to it": where the thing before was put
    assert goals("take notes 1 off the shelf and lay it on seat 1, then put cup 1 next to it")[0] == [
        "obj_cup_1@ws_seat_1", "obj_notes_1@ws_seat_1"]


def test_where_a_thing_belongs_dirty_dishes_cleared_and_the_place_said_right_after_a_thing():
    state = _variant(moves={"obj_cup_1": "position#4", "obj_cup_2": "position#3"},
                     extra=({"name": "obj_dirty_plates", "position": "position#5", "weight": 300},),
                     spaces=({"name": "ws_notes_rack", "positions": ["position#9"]},
                             {"name": "ws_sink", "positions": ["position#10"]}))

    def said(task):
        return infer(task, state, LEX).goals.describe()

    # "back where it belongs": the workspace whose name stands clearly nearest the thing's
    assert said("notes 2 should go back where it belongs") == ["obj_notes_2@ws_notes_rack"]
    # dishes dirty by name on a place: cleared to the sink, not wiped
    assert said("seat 2 is still covered in dirty plates and the guests are complaining") == [
        "obj_dirty_plates@ws_sink"]
    assert said("chuck the dirty plates") == ["obj_dirty_plates@ws_sink"]
    # "cup on the lectern, put on seat 1": of the cups, the one the place right after it holds
    assert said("cup on the lectern, put on seat 1") == ["obj_cup_2@ws_seat_1"]
    # an action nobody here has, said as a need, with the place to take it: taken there
    assert said("both cup 1 and cup 2 need washing, at the sink") == [
        "obj_cup_1@ws_sink", "obj_cup_2@ws_sink"]
    assert said("cup 1 needs washing - take it to the sink") == ["obj_cup_1@ws_sink"]
    assert assess(state, infer("cup 1 needs washing", state, LEX).goals).signal == "LoSError"


def test_a_phrase_naming_nothing_here_offers_the_nearest_objects_and_the_answer_decides():
    task = "bring me the notebook"
    found = infer(task, STATE, LEX)
    assert found.missing == ["notebook"] and found.ask  # a question, the absent reading first
    assert found.choices[0] == ["missing: notebook"] and ["obj_notes_1@user#1"] in found.choices
    assert assess(STATE, found.goals).signal == "LoOError"

    def answered(choice):
        backend = SymbolicBackend(embedder="lexical")
        loop = PlanningLoop(backend, InProcessExecutor(), SITE, lambda: [HUMAN])
        backend.start(Mission(task), loop._env(STATE))
        n = 1 if choice is None else backend.grounding.choices.index([choice]) + 1
        assert backend.answer(n).startswith("goals set to")
        return loop.run(Mission(task, max_steps=20))

    record = answered("obj_notes_1@user#1")  # the operator: the notes were meant
    assert record.signal == "endPlanning"
    assert record.final.where("obj_notes_1") == STATE.user_position("user#1")
    assert answered(None).signal == "LoOError"  # the operator: it is not here


def test_tickets_dashes_both_and_the_rest_of_a_list_where_the_thing_before_stood_or_went():
    state = _variant(extra=({"name": "obj_oil_can", "position": "position#7", "weight": 300},),
                     spaces=({"name": "ws_bin", "positions": ["position#9"]},))

    def said(task):
        return infer(task, state, LEX).goals.describe()

    # a ticket's label names nothing; "a spillage has been reported": the spill is wiped
    assert said("Ticket 4471: a spillage has been reported on seat 1. Cleaning is requested.") == [
        "wipe:obj_coffee_spill"]
    # a spaced dash sets "rubbish" apart: into the rubbish
    assert said("notes 1 and notes 2 on the shelf - rubbish, both of them") == [
        "obj_notes_1@ws_bin", "obj_notes_2@ws_bin"]
    # "Both are to be ...": the things said before; "shelve" moves
    assert said("cup 1 and notes 1 were left on the shelf. Both are to be stored on seat 2.") == [
        "obj_cup_1@ws_seat_2", "obj_notes_1@ws_seat_2"]
    assert said("cup 2 on the shelf is done, shelve it on seat 1") == ["obj_cup_2@ws_seat_1"]
    # "... And notes 2": where the thing before was sent
    assert said("seat 2 is still waiting on cup 1. And notes 2, they asked twice already.") == [
        "obj_cup_1@ws_seat_2", "obj_notes_2@ws_seat_2"]
    # "take cup 1 off the shelf ..., then put the usb drive where it was": on the shelf
    assert said("take cup 1 off the shelf and leave it on seat 1, then put the usb drive where it was") == [
        "obj_cup_1@ws_seat_1", "obj_usb_drive@ws_shelf"]
    # nothing asked: a thing said to stand elsewhere is wanted where the trouble is
    assert said("Seat 1 squeaks every time somebody sits down. The oil can is on the shelf.") == [
        "obj_oil_can@ws_seat_1"]
    # contractions typed without the apostrophe, and "am" is no thing
    assert goals("i am in seat 2 and i cant reach the shelf, can i have notes 1 please")[0] == [
        "obj_notes_1@user#2"]
    assert goals("i dont need notes 1, bring cup 1")[0] == ["obj_cup_1@user#1"]
    # "except for cup 1: the rest goes to seat 2": the others on the place named
    assert goals("clear the shelf except for cup 1: the rest goes to seat 2")[0] == [
        "obj_cup_2@ws_seat_2", "obj_notes_1@ws_seat_2", "obj_notes_2@ws_seat_2"]
    assert goals("leave cup 1 where it is, but the rest of what is on the shelf belongs on seat 2")[0] == [
        "obj_cup_2@ws_seat_2", "obj_notes_1@ws_seat_2", "obj_notes_2@ws_seat_2"]


def test_a_person_seen_elsewhere_the_first_set_a_thing_described_again_and_a_lid_opened():
    # "the person standing over by the door": no place here, so not the one asking
    assert goals("the person standing over by the door needs cup 1")[0] == ["obj_cup_1@user#2"]
    # "the first set to seat 1": a noun after an ordinal, no verb
    assert goals("hand-outs: the first set to seat 1, the second to seat 2")[0] == [
        "obj_notes_1@ws_seat_1", "obj_notes_2@ws_seat_2"]
    flask = _variant(extra=({"name": "obj_flask", "position": "position#6", "weight": 200},))
    # "..., the one with the narrow neck": the description goes on after the place
    assert infer("the round glass thing on the shelf, the one with the narrow neck, I want it on seat 1",
                 flask, LEX).goals.describe() == ["obj_flask@ws_seat_1"]
    # a lid screwed on tight, where robots open but none unscrews: opened
    opener = RobotCard(name="ro_opener", kind="human", workload=5000, position="position#1",
                       skills=["moveto(name, position#x)", "pick(name)", "place(position#x)", "open(name)"])
    spec = SITE.model_dump()
    spec["objects"].append({"name": "obj_jar", "position": "position#6", "weight": 200})
    jar = WorldState.build(Site.model_validate(spec), [opener])
    assert infer("someone screwed the lid on the jar so tight, would you be so kind?", jar,
                 LEX).goals.describe() == ["open:obj_jar"]
    assert assess(jar, infer("unscrew the lid of the jar", jar, LEX).goals).signal == "LoSError"  # asked


def test_a_thing_named_by_nothing_here_but_said_to_stand_at_a_place_is_what_stands_there():
    found = infer("The usbstick is on the lectern. The person in seat 2 needs it.", STATE, LEX)
    assert found.goals.describe() == ["obj_usb_drive@user#2"]
    # a guess: the mission asks, the absent reading offered next
    assert found.ask and found.choices[:2] == [["obj_usb_drive@user#2"], ["missing: usbstick"]]
    # no place said: nothing to take it from, so it is missing
    assert goals("The person in seat 2 needs the usbstick.")[0] == []
    # a phrase that names a thing absent here stays the missing thing, whatever stands there
    assert goals("bring me the scissors from the lectern")[1].missing == ["scissors"]
    # where nothing names an object here, the reason names the phrase after an article
    assert goals("pass me the jack")[1].missing == ["jack"]


def test_modal_shall_an_idiom_for_throwing_away_a_new_subject_after_and_the_weathers_it():
    state = _variant(extra=({"name": "obj_plastic_bottle", "position": "position#3", "weight": 30},),
                     spaces=({"name": "ws_bin", "positions": ["position#9"]},
                             {"name": "ws_hall", "positions": ["position#10"]}))
    said = goals_on(state)

    # "shall" is no misspelt "hall"
    assert said("Notes 1 shall be relocated from the shelf to seat 2.") == ["obj_notes_1@ws_seat_2"]
    assert said("The bottle on the lectern is rubbish, get rid of it.") == ["obj_plastic_bottle@ws_bin"]
    # "I'd like X, and my friend over in seat 2 wants Y": each their own
    assert said("I'd like notes 1 please, and my friend over there in seat 2 wants notes 2.") == [
        "obj_notes_1@user#1", "obj_notes_2@user#2"]
    # "it is too dark": nobody wants the cup moved to the person there
    assert said("Could cup 1 be moved to seat 2? The lady there says it is too dark to read.") == [
        "obj_cup_1@ws_seat_2"]


def test_a_goal_that_holds_already_is_read_again_towards_the_one_other_place_named():
    found = infer("cup 1 on the shelf, seat 2 is complaining, put it on the shelf", STATE, LEX)
    assert found.goals.describe() == ["obj_cup_1@ws_seat_2"]  # not "nothing to do"
    assert found.ask and ["obj_cup_1@ws_shelf"] in found.choices  # the literal reading offered
    # sent to a place that is none here, where it already stands elsewhere: that place is missing
    found = infer("cup 1 is drying on the shelf, pop it back on the worktop would you", STATE, LEX)
    assert found.missing == ["worktop"] and found.ask and ["obj_cup_1@ws_shelf"] in found.choices
    # a place said where the thing already is, and no other place: it holds, and it says so
    found = infer("put cup 1 on the shelf", STATE, LEX)
    assert found.goals.describe() == [] and "every goal the task names holds already" in found.notes


def test_a_complaint_of_the_speakers_own_wants_the_thing_said_to_stand_elsewhere_brought_to_them():
    assert goals("My chips have no taste at all. Cup 2 is over on the shelf.")[0] == ["obj_cup_2@user#1"]
    assert goals("I have nothing to read. Notes 2 is on the shelf.")[0] == ["obj_notes_2@user#1"]
    # a place of trouble named: there, as before
    assert goals("Seat 1 has nothing to read. Notes 2 is on the shelf.")[0] == ["obj_notes_2@ws_seat_1"]


def test_a_thing_that_sits_somewhere_is_said_and_what_was_supposed_to_be_elsewhere_goes_there():
    # "the tape sits on the packing table": where it is, said; nothing asked of it there
    said = L.tokens("the tape for resealing them sits on the packing table")
    assert clause_view(said, set()).statement
    assert goals("Is cup 1 still on the shelf? It was meant to be on seat 2.")[0] == ["obj_cup_1@ws_seat_2"]


def test_who_says_where_a_thing_goes_is_no_recipient_and_a_rare_sense_of_an_object_is_no_kind():
    # "Miss" is a person, not an action; the one who says it is not the one it goes to
    assert goals("Miss says the cup goes back on seat 2.")[0] == ["obj_cup_1@ws_seat_2"]
    assert goals("Teacher says the cup goes back on seat 2.")[0] == ["obj_cup_1@ws_seat_2"]
    # a cup is also "a punch served in a pitcher": the hole punch is absent, no cup
    assert goals("bring the hole punch to seat 1")[1].missing == ["hole punch"]


def test_idioms_for_an_action_no_robot_here_has():
    # "top up" refills, "stick it on charge" charges: actions no robot here has (LoSError)
    found = infer("Can one of you top up cup 1 on the shelf?", STATE, LEX)
    assert found.goals.describe() == ["refill:obj_cup_1"]
    assert assess(STATE, found.goals).signal == "LoSError"
    found = infer("Can somebody stick cup 2 on charge? Battery's dead.", STATE, LEX)
    assert "charge:obj_cup_2" in found.goals.describe()
    assert assess(STATE, found.goals).signal == "LoSError"


def test_in_the_middle_of_a_place_is_on_that_place():
    view = clause_view(L.tokens("the big black instrument in the middle of the stage has to be moved"), set())
    assert [(s.prep, s.words) for s in view.spans][1] == ("in", ["stage"])
    # the one of two cups standing where the phrase says (cup 2 on the lectern)
    state = _variant(moves={"obj_cup_2": "position#3"})
    assert infer("the cup in the middle of the lectern has to go to seat 1", state, LEX).goals.describe() == [
        "obj_cup_2@ws_seat_1"]


def test_wants_throwing_away_stored_away_the_rest_of_a_kind_and_a_lid_said_first():
    state = _variant(spaces=({"name": "ws_bin", "positions": ["position#9"]},
                             {"name": "ws_storage", "positions": ["position#10"]}))
    said = goals_on(state)

    assert said("Both notes on the shelf want throwing away.") == ["obj_notes_1@ws_bin", "obj_notes_2@ws_bin"]
    assert said("Once the lecture is finished, the usb drive is to be stored away.") == [
        "obj_usb_drive@ws_storage"]  # the place the verb names
    # "the rest of the notes on the shelf": those notes, from there (not what is on the lectern)
    assert said("Notes 1 to me at the lectern, the rest of the notes on the shelf go to seat 1.") == [
        "obj_notes_1@user#1", "obj_notes_2@ws_seat_1"]
    # a lid said first in its sentence is the part: opened by unscrewing where no robot opens
    turner = RobotCard(name="ro_turner", kind="human", workload=5000, position="position#1",
                       skills=["moveto(name, position#x)", "pick(name)", "place(position#x)",
                               "unscrew(name)"])
    spec = SITE.model_dump()
    spec["objects"].append({"name": "obj_bolt_jar", "position": "position#6", "weight": 200})
    jars = WorldState.build(Site.model_validate(spec), [turner])
    assert infer("Lid on the bolt jar is seized. Crack it open.", jars, LEX).goals.describe() == [
        "unscrew:obj_bolt_jar"]


def test_a_thing_reserved_or_ordered_is_wanted():
    assert goals("Hi, I reserved notes 2. I'm at the lectern.")[0] == ["obj_notes_2@user#1"]


def test_of_two_things_a_phrase_names_alike_the_one_another_phrase_of_the_list_took_is_not_it():
    state = _variant(extra=({"name": "obj_music_stand", "position": "position#6", "weight": 900},
                            {"name": "obj_sheet_music", "position": "position#7", "weight": 50}))
    found = infer("The stand and the music from the shelf, both onto seat 1.", state, LEX)
    assert found.goals.describe() == ["obj_music_stand@ws_seat_1", "obj_sheet_music@ws_seat_1"]


def test_a_lid_got_off_a_packet_a_thing_lying_next_to_another_and_a_thing_you_do_something_with():
    opener = RobotCard(name="ro_opener", kind="human", workload=5000, position="position#1",
                       skills=["moveto(name, position#x)", "pick(name)", "place(position#x)", "open(name)"])
    spec = SITE.model_dump()
    spec["objects"].append({"name": "obj_jar", "position": "position#6", "weight": 200})
    jar = WorldState.build(Site.model_validate(spec), [opener])
    # "get the lid off", where robots open but none unscrews: opened
    found = infer("My hands are weak. Could you get the lid off the jar for me?", jar, LEX)
    assert found.goals.describe() == ["open:obj_jar"]
    state = _variant(spaces=({"name": "ws_bin", "positions": ["position#9"]},))
    said = goals_on(state)

    assert said("Take notes 1 out of its packet.") == ["unwrap:obj_notes_1"]
    # "lying next to it" says where it is; "while you are there" is no place
    assert said("Someone spilled coffee on seat 1. Clean that up, and notes 2 lying next to it can be "
                "thrown out while you're there.") == ["obj_notes_2@ws_bin", "wipe:obj_coffee_spill"]
    # nothing asked: the thing said to stand elsewhere goes where the other thing it is about stands
    assert said("The usb drive looks lonely and cup 1 is still on the shelf.") == ["obj_cup_1@ws_lectern"]
    # "the red thing you spray on fires": what the thing is for, no action asked
    view = clause_view(L.tokens("i need the red thing you spray on fires"), {"spray"})
    assert view.skill is None and view.action is None


def test_a_thing_listed_beside_one_named_that_names_nothing_here_is_missing_not_dropped():
    # the notebook is most like notes 1, named beside it: another thing, not here
    found = infer("bring me notes 1 and the notebook", STATE, LEX)
    assert found.goals.describe() == ["obj_notes_1@user#1"] and found.missing == ["notebook"]
    assert assess(STATE, found.goals).signal == "LoOError"
    assert goals("bring me notes 1 and cup 2")[0] == ["obj_cup_2@user#1", "obj_notes_1@user#1"]


def test_what_the_speaker_has_or_knows_is_not_asked_for():
    # "I have a stack of cups to wash": the speaker's, not wanted ("can I have" still asks)
    assert goals("I have a stack of cups to wash, bring me notes 1")[0] == ["obj_notes_1@user#1"]
    assert goals("can I have a cup 2")[0] == ["obj_cup_2@user#1"]
    # "you know the USB drive on the lectern?": a way of pointing at it, not a skill to use
    assert goals("you know the USB drive on the lectern? bring it to seat 2")[0] == [
        "obj_usb_drive@ws_seat_2"]


def test_what_the_speaker_cannot_do_without_is_wanted():
    assert goals("I can't start without cup 2")[0] == ["obj_cup_2@user#1"]
    assert goals("we cannot begin the class without notes 1")[0] == ["obj_notes_1@user#1"]


def test_a_machine_run_dry_wants_its_supply_and_a_thing_said_to_be_done_is_no_task():
    state = _variant(extra=({"name": "obj_paper_ream", "position": "position#6", "weight": 2500},),
                     spaces=({"name": "ws_printer", "positions": ["position#9"]},))
    found = infer("The printer's run dry and the new ream of paper is just sitting on the shelf.", state, LEX)
    assert found.goals.describe() == ["obj_paper_ream@ws_printer"]  # as "run out", not "dry" it
    # "cup 2 is scrubbed already": how it is ("isn't cleaned" still asks)
    assert goals("Bring me cup 1, would you? Cup 2 is scrubbed already.")[0] == ["obj_cup_1@user#1"]
    assert goals("the spill on seat 1 is not cleaned")[0] == ["wipe:obj_coffee_spill"]


def test_a_verb_of_throwing_or_lifting_carries_and_what_the_speaker_is_out_of_is_wanted():
    # "heave" is a kind of throwing: a transport, not a skill nobody has
    assert goals("Heave notes 1 onto seat 1.")[0] == ["obj_notes_1@ws_seat_1"]
    assert goals("I'm out of coffee cups over here")[0] == ["obj_cup_1@user#1", "obj_cup_2@user#1"]


def test_a_describing_word_before_a_noun_a_relative_clause_without_that_and_a_later_plan():
    state = _variant(extra=({"name": "obj_tape_roll", "position": "position#6", "weight": 200},
                            {"name": "obj_palette", "position": "position#7", "weight": 300}))
    said = goals_on(state)

    # "the sticky roll": an adjective WordNet knows, so "roll" is the noun, no rolling
    assert said("the sticky roll for sealing boxes, put it on seat 1") == ["obj_tape_roll@ws_seat_1"]
    # "the board I mix my colours on": what the board is, no mixing asked
    assert said("where's my palette gone, the board I mix my colours on? I need it here") == [
        "obj_palette@user#1"]
    # ", tomorrow I go for holiday": the speaker's plans, a clause of their own
    assert said("Please to put notes 1 on seat 1, tomorrow I go for holiday") == ["obj_notes_1@ws_seat_1"]


def test_a_second_plain_verb_a_pronoun_before_a_listed_thing_and_a_request_after_plans():
    state = _variant(extra=({"name": "obj_bottle", "position": "position#6", "weight": 500},))
    # "decant": a verb WordNet has no noun for opens a clause of its own (a kind of pouring)
    assert sorted(infer("Unscrew the cap of the bottle and decant it.", state, LEX).goals.describe()) == [
        "pour:obj_bottle", "unscrew:obj_bottle"]
    # "bring it here, and notes 1 too": "it" is brought as well
    assert goals("My cup 2 is on the shelf going cold! Bring it here, and notes 1 too.")[0] == [
        "obj_cup_2@user#1", "obj_notes_1@user#1"]
    # "i go home now, please you put ...": the request after the speaker's plans
    assert goals("i go home now, please you put notes 1 on seat 1 for the night")[0] == [
        "obj_notes_1@ws_seat_1"]


def test_a_kind_of_the_phrase_named_like_the_object_a_clipped_name_and_a_joined_compound():
    state = _variant(extra=({"name": "obj_marker", "position": "position#6", "weight": 20},
                            {"name": "obj_microscope", "position": "position#7", "weight": 3000},
                            {"name": "obj_key_card", "position": "position#2", "weight": 10}))
    said = goals_on(state)

    # a felt-tip pen is also a "magic marker": the whiteboard pen is the marker
    assert said("can i have the whiteboard pen, the one on the shelf") == ["obj_marker@user#1"]
    assert said("Could you pass me a felt tip from the shelf?") == ["obj_marker@user#1"]
    assert said("I can't count cells without the scope.") == ["obj_microscope@user#1"]
    # "left my keycard ...": what the speaker did, then the request ("u" is "you")
    assert said("left my keycard on the floor, can u bring it to me") == ["obj_key_card@user#1"]


def test_a_described_thing_whose_commonest_sense_is_no_thing_and_a_list_said_before_both():
    state = _variant(extra=({"name": "obj_palette", "position": "position#6", "weight": 300},
                            {"name": "obj_rag", "position": "position#7", "weight": 50}))
    said = goals_on(state)

    # a palette is first "the range of colour" of a painter, then the board paints are mixed on
    assert said("the flat board thing with the paint blobs on it, onto seat 1 please") == [
        "obj_palette@ws_seat_1"]
    assert said("The thing I mix my colours on, and notes 1: both to seat 1 please.") == [
        "obj_notes_1@ws_seat_1", "obj_palette@ws_seat_1"]


def test_shorthand_and_a_thing_that_comes_somewhere():
    state = _variant(extra=({"name": "obj_crate", "position": "position#2", "weight": 2000},
                            {"name": "obj_paper_ream", "position": "position#6", "weight": 2500}),
                     spaces=({"name": "ws_printer", "positions": ["position#9"]},))
    said = goals_on(state)

    assert said("notes 1 n notes 2 to seat 1 plz") == ["obj_notes_1@ws_seat_1", "obj_notes_2@ws_seat_1"]
    assert said("Notes 2 is still on the shelf. Could it come to seat 1?") == ["obj_notes_2@ws_seat_1"]
    assert said("crate on the floor still shrinkwrapped, strip it") == ["unwrap:obj_crate"]
    # "can you sort it": see to it, no sorting
    assert said("printer's out of paper again, there's a ream on the shelf, can u sort it") == [
        "obj_paper_ream@ws_printer"]


def test_a_question_why_a_thing_is_still_there_and_what_must_hold_before_the_speaker_can_start():
    state = _variant(extra=({"name": "obj_dirty_plates", "position": "position#4", "weight": 800},),
                     spaces=({"name": "ws_dish_station", "positions": ["position#9"]},))
    # a complaint that asks for nothing: the dirty plates are cleared to where dishes go
    assert infer("Why are the dirty plates still sitting on seat 1?", state, LEX).goals.describe() == [
        "obj_dirty_plates@ws_dish_station"]
    # "can't ... until X is on Y": as "... without X on Y"
    assert goals("I can't start until notes 1 is up on seat 1.")[0] == ["obj_notes_1@ws_seat_1"]


def test_a_name_said_to_be_somewhere_is_a_person_and_what_they_are_without_is_wanted():
    # "Priya" is in no dictionary: the person at seat 2; "she's got no ..." is a lack
    assert goals("Priya's at seat 2 and she's got no usb drive with her, it's on the lectern.")[0] == [
        "obj_usb_drive@user#2"]
    assert goals("Coach Daniels is at seat 2 without his notes 1, they are hanging on the shelf.")[0] == [
        "obj_notes_1@user#2"]


def test_removed_from_its_packaging_unwraps_and_texting_shorthand():
    state = _variant(extra=({"name": "obj_bandage", "position": "position#6", "weight": 50},))
    assert infer("The bandage roll is to be removed from its sterile packaging prior to the procedure.",
                 state, LEX).goals.describe() == ["unwrap:obj_bandage"]
    assert L.tokens("need em scanned b4 10, can u") == ["need", "them", "scanned", "before", "10", ",",
                                                      "can", "you"]


def test_a_workspace_where_the_one_asking_stands_is_their_own_position():
    spec = SITE.model_dump()
    extra = {"ws_lectern": "position#9", "ws_seat_2": "position#10"}
    spec["workspaces"] = [{**w, "positions": w["positions"] + [extra[w["name"]]]} if w["name"] in extra
                          else w for w in spec["workspaces"]]
    state = WorldState.build(Site.model_validate(spec), [HUMAN])
    # user#1 stands at position#3 of the lectern: "here at the lectern" is where they are
    found = infer("bring notes 1 here to the lectern", state, LEX)
    assert found.goals.describe() == ["obj_notes_1@user#1"]
    assert found.goals.places[0].targets == frozenset({"position#3"})
    # no one speaks as themselves: the lectern, any of its positions
    assert infer("Notes 1 goes on the lectern.", state, LEX).goals.describe() == ["obj_notes_1@ws_lectern"]
    # the place itself asks: those sitting there (user#2 at seat 2)
    assert infer("Seat 2 wants notes 2.", state, LEX).goals.describe() == ["obj_notes_2@user#2"]


def test_a_noun_and_is_contracted_before_a_participle_and_another_name_inside_a_description():
    assert L.tokens("My bow's squeaking, the chef's knife") == ["my", "bow", "is", "squeaking", ",", "the",
                                                               "chef", "knife"]
    state = _variant(extra=({"name": "obj_rosin", "position": "position#6", "weight": 30},
                            {"name": "obj_bow", "position": "position#7", "weight": 60}))
    # resin is another name of rosin (not the bow's "resilient wood")
    assert infer("my bow is squeaking, I need that little block of resin stuff", state, LEX
                 ).goals.describe() == ["obj_rosin@user#1"]


def test_what_is_excepted_kept_or_left_is_not_moved_with_the_rest():
    rest = ["obj_cup_2@ws_seat_1", "obj_notes_1@ws_seat_1", "obj_notes_2@ws_seat_1"]
    assert goals("Everything on the shelf except cup 1 goes on seat 1.")[0] == rest
    assert goals("Cup 1 stays where it is; the rest of the things on the shelf go to seat 1.")[0] == rest
    assert goals("Leave cup 1, but take the rest of what's on the shelf to seat 1.")[0] == rest


def test_a_weight_said_picks_among_like_objects_and_a_look_word_before_a_clipped_name():
    state = _variant(extra=({"name": "obj_crate_1", "position": "position#1", "weight": 2000},
                            {"name": "obj_crate_2", "position": "position#2", "weight": 5000},
                            {"name": "obj_microscope", "position": "position#7", "weight": 3000}))
    said = goals_on(state)

    # "5 kg" is a weight, not the number of a name
    assert said("The 5 kg crate goes to seat 1.") == ["obj_crate_2@ws_seat_1"]
    assert said("The 2.0 kg crate goes to seat 1.") == ["obj_crate_1@ws_seat_1"]
    assert said("The big scope on the shelf, put it on seat 1.") == ["obj_microscope@ws_seat_1"]


def test_a_word_said_for_the_one_compound_it_opens():
    state = _variant(extra=({"name": "obj_radio", "position": "position#6", "weight": 300},))
    # "walkie" is no word of its own; WordNet's only compound opening with it is walkie-talkie,
    # "a small portable radio link"
    assert infer("give the walkie to the person at seat 2", state, LEX).goals.describe() == [
        "obj_radio@user#2"]


def test_a_phrase_without_a_number_heads_the_list_that_names_its_kind_by_number():
    assert goals("hand out the notes pls: the second set on seat 1")[0] == ["obj_notes_2@ws_seat_1"]
    # "first set of notes": a noun after "first", no step order
    assert goals("hand out: first set of notes to seat one, the second set to seat two")[0] == [
        "obj_notes_1@ws_seat_1", "obj_notes_2@ws_seat_2"]


def test_reshelving_sends_a_thing_where_its_kind_is_kept():
    state = _variant(extra=({"name": "obj_science_book", "position": "position#4", "weight": 800},),
                     spaces=({"name": "ws_science_shelf", "positions": ["position#9"]},
                             {"name": "ws_history_shelf", "positions": ["position#10"]}))
    assert infer("Reshelve the science book.", state, LEX
                 ).goals.describe() == ["obj_science_book@ws_science_shelf"]


def test_a_place_word_before_a_need_opens_no_phrase():
    # "over there needs the knife": where the person is, not "over the knife"
    view = clause_view(L.tokens("my flatmate over there needs the knife from the counter"), set())
    assert [(s.prep, s.words) for s in view.spans][1:] == [(None, ["knife"]), ("from", ["counter"])]


def test_a_false_friend_is_read_with_its_home_meaning_only_where_the_word_names_nothing():
    state = _variant(extra=({"name": "obj_novel", "position": "position#6", "weight": 300},
                            {"name": "obj_bill", "position": "position#7", "weight": 5},
                            {"name": "obj_fan", "position": "position#2", "weight": 900}))
    on = goals_on(state)
    # French and German "roman" is a novel, French "l'addition" the bill, German "Ventilator" a fan
    assert on("The roman, please bring it to the lectern") == ["obj_novel@ws_lectern"]
    assert on("Please to bring the addition to the guest at seat 2") == ["obj_bill@user#2"]
    assert on("the big ventilator to seat 1 please") == ["obj_fan@ws_seat_1"]
    # a site that has the thing the English word names keeps it: no gloss
    pallet = {"name": "obj_pallet", "position": "position#2", "weight": 9000}
    assert goals_on(_variant(extra=(pallet,)))("the palette to seat 1") == ["obj_pallet@ws_seat_1"]
    painter = _variant(extra=(pallet, {"name": "obj_palette", "position": "position#6", "weight": 300}))
    assert goals_on(painter)("the palette to seat 1") == ["obj_palette@ws_seat_1"]


def _station() -> WorldState:
    """A fire station: two rooms, a truck bay, a mobile manipulator (no skills beyond moving)."""
    site = Site.model_validate({
        "workspaces": [{"name": "ws_gear_room", "positions": ["position#1", "position#2"]},
                       {"name": "ws_engine_bay", "positions": ["position#3", "position#4"]},
                       {"name": "ws_ground", "positions": ["position#5"]}],
        "objects": [{"name": "obj_hose", "position": "position#3", "weight": 4000},
                    {"name": "obj_fan", "position": "position#1", "weight": 3000},
                    {"name": "obj_extinguisher", "position": "position#2", "weight": 5000},
                    {"name": "obj_axe", "position": "position#4", "weight": 2000}],
        "users": [{"name": "user#1", "position": "position#5"}]})
    mover = RobotCard(name="ro_human", kind="human", workload=20000, position="position#5",
                      skills=["moveto(name, position#x)", "pick(name)", "place(position#x)"])
    return WorldState.build(site, [mover])


def test_a_condition_a_prohibition_and_a_sentence_of_things_with_as_well():
    on = goals_on(_station())
    # "if it's still on the truck" says where the hose is; it asks for nothing
    assert on("Hose back to the gear room for drying, if it's still on the truck.") == [
        "obj_hose@ws_gear_room"]
    # "..., don't move it" forbids on its own: the truck is no destination to lack
    assert on("Extinguisher to the engine bay. The axe stays on the truck, don't move it.") == [
        "obj_extinguisher@ws_engine_bay"]
    # a sentence of things alone, then "as well": what the sentence before asked
    assert on("Take the extinguisher to the engine bay. The big fan as well.") == [
        "obj_extinguisher@ws_engine_bay", "obj_fan@ws_engine_bay"]
    # list numbers "1." and "2." after a colon or a comma are no objects' numbers
    assert L.tokens("to the bay: 1. the fan, 2. the axe") == [
        "to", "the", "bay", ":", "the", "fan", ",", "the", "axe"]
    assert L.tokens("bring notes 2. then wipe")[:3] == ["bring", "notes", "2"]


def test_an_action_no_robot_has_done_to_a_thing_not_here_lacks_the_thing_first():
    state = _station()
    # no bread here: LoO (the rules check objects before skills), whatever "make warm" needs
    found = infer("Please to make warm the bread in the toaster, one slice only.", state, LEX)
    assert assess(state, found.goals).signal == "LoOError", found.goals
    # an object skill's phrase may be a part of a thing here: the skill is what lacks
    found = infer("Could one of you unscrew the bottom plate of the axe?", state, LEX)
    assert assess(state, found.goals).signal == "LoSError", found.goals


def test_a_skill_word_after_an_article_describes_the_thing():
    # "asked for a clean glass": what the glass should be, no wiping asked
    found = goals_on(_variant())("Seat 2 asked for a clean cup, polish cup 1 please")
    assert "polish:obj_cup_1" in " ".join(found) and not any(g.startswith("wipe:") for g in found), found


def test_brand_names_and_trade_slang_name_the_kind_where_the_word_names_nothing():
    state = _variant(extra=({"name": "obj_stapler", "position": "position#6", "weight": 300},
                            {"name": "obj_screwdriver", "position": "position#7", "weight": 150},
                            {"name": "obj_scanner", "position": "position#2", "weight": 400}))
    on = goals_on(state)
    assert on("can some1 grab me the swingline thx") == ["obj_stapler@user#1"]  # a brand
    assert on("the flathead is on the shelf, I want it on seat 2") == ["obj_screwdriver@ws_seat_2"]
    assert on("toss the barcode gun to seat 2") == ["obj_scanner@ws_seat_2"]  # a pair of words
    # (the pair's second word is then no verb: "stick it away")
    assert goals("Put the memory stick away on the shelf once the lesson is over")[0] == [
        "obj_usb_drive@ws_shelf"]


def test_what_the_speaker_is_busy_with_and_what_somebody_did_ask_for_nothing():
    state = _station()
    on = goals_on(state)
    # an opening gerund set off by a comma is the speaker's own work; the request follows
    assert on("mixing the foam, fan over to the engine bay") == ["obj_fan@ws_engine_bay"]
    assert on("painting's done, the hose back to the gear room") == ["obj_hose@ws_gear_room"]
    # (a noun phrase with its own verb is no such aside)
    assert on("Hose is done drying, move it to the gear room please") == ["obj_hose@ws_gear_room"]
    # "who left the axe lying about?": what somebody did, no skill to lack
    assert on("who left the axe lying about in the engine bay? it belongs in the gear room") == [
        "obj_axe@ws_gear_room"]
    # "if someone fetched me ...": a polite request all the same
    assert on("I'd be ever so grateful if someone fetched me the fan") == ["obj_fan@user#1"]
    # a pronoun opens a statement, never an imperative
    both = "The extinguisher and the fan are in the gear room; they both have to be in the engine bay."
    assert on(both) == ["obj_extinguisher@ws_engine_bay", "obj_fan@ws_engine_bay"]


def test_make_a_thing_a_state_is_the_action_that_brings_it_there():
    on = goals_on(_variant())
    assert on("before class, make cup 1 sparkle") == ["polish:obj_cup_1"]
    assert on("make notes 2 nice and shiny please") == ["polish:obj_notes_2"]


def test_an_object_or_a_place_implied_by_what_came_before():
    state = _station()
    on = goals_on(state)
    # a skill verb with no object after a clause that named one: done to that
    skilled = _variant(extra=({"name": "obj_wine_glass", "position": "position#6", "weight": 200},))
    assert goals_on(skilled)("The wine glass on the shelf has fingers on it, polish please.") == [
        "polish:obj_wine_glass"]
    # "the one by the engine needs ...": a person standing there
    there = Site.model_validate({**state.site.model_dump(), "users": [
        {"name": "user#1", "position": "position#5"}, {"name": "user#2", "position": "position#4"}]})
    mover = next(iter(state.robots.values()))
    card = RobotCard(name=mover.name, kind="human", workload=20000, position="position#5",
                     skills=["moveto(name, position#x)", "pick(name)", "place(position#x)"])
    assert goals_on(WorldState.build(there, [card]))("the one by the engine needs the fan") == [
        "obj_fan@user#2"]
    # "send it up here": to the one asking, whatever the transport verb
    assert on("I'm in the engine bay, send the fan up here") == ["obj_fan@ws_engine_bay"]
    # "bring to me the fan": the recipient before the thing, as many languages order them
    assert on("Please, you can bring to me the fan, I make a pause now.") == ["obj_fan@user#1"]


def test_a_gloss_of_several_words_beats_a_resemblance_and_reaches_a_phrase_without_of():
    site = Site.model_validate({
        "workspaces": [{"name": "ws_counter", "positions": ["position#1"]},
                       {"name": "ws_sink", "positions": ["position#2"]},
                       {"name": "ws_ground", "positions": ["position#3"]}],
        "objects": [{"name": "obj_cutting_board", "position": "position#2", "weight": 900},
                    {"name": "obj_thermometer", "position": "position#1", "weight": 40}],
        "users": [{"name": "user#1", "position": "position#3"}]})
    state = WorldState.build(site, [HUMAN.model_copy(update={"position": "position#3"})])
    on = goals_on(state)
    # "plan de travail": the worktop, said as "the plan of work"
    assert on("Take the board for cutting from the sink and put on the plan of work.") == [
        "obj_cutting_board@ws_counter"]
    # "Fiebermesser": a fever measurer is a thermometer ("measurer" alone is a person)
    assert on("Bring the fever measurer to the sink please") == ["obj_thermometer@ws_sink"]


def test_each_one_and_into_a_place_with_them_move_every_thing_named():
    state = _variant(extra=({"name": "obj_beaker_1", "position": "position#6", "weight": 200},
                            {"name": "obj_beaker_2", "position": "position#7", "weight": 200}),
                     spaces=({"name": "ws_sink", "positions": ["position#9"]},))
    on = goals_on(state)
    want = ["obj_beaker_1@ws_sink", "obj_beaker_2@ws_sink"]
    assert on("Both beakers on the shelf are dirty; each one should go to the sink for washing.") == want
    assert on("Both beakers on the shelf are dirty, into the sink with them.") == want


def test_dictated_wording_contractions_homophones_and_names_heard_as_words():
    # a speech recogniser drops apostrophes and writes numbers and names as words they sound like
    assert goals("whered i leave notes 1 oh its on the shelf bring it here")[0] == ["obj_notes_1@user#1"]
    assert goals("uh the usb stick on the lectern give it to the kid in seat too")[0] == [
        "obj_usb_drive@user#2"]
    assert goals("notes 1 to seat 1 and the usb drive too")[0] == [  # no numbered drive: also
        "obj_notes_1@ws_seat_1", "obj_usb_drive@ws_seat_1"]
    site = Site.model_validate({
        "workspaces": [{"name": "ws_nurse_station", "positions": ["position#1"]},
                       {"name": "ws_pharmacy", "positions": ["position#2"]},
                       {"name": "ws_printer", "positions": ["position#3"]}],
        "objects": [{"name": "obj_blood_sample", "position": "position#1", "weight": 50},
                    {"name": "obj_notes", "position": "position#1", "weight": 50}],
        "users": [{"name": "user#1", "position": "position#1"},
                  {"name": "user#2", "position": "position#3"}]})
    on = goals_on(WorldState.build(site, [HUMAN.model_copy(update={"position": "position#1"})]))
    assert on("take the blood sample at the nurse station down to the farm a sea") == [
        "obj_blood_sample@ws_pharmacy"]
    assert on("print her the notes") != ["obj_notes@ws_printer"]  # a pronoun is no part of a name
    from fleet_planner.symbolic import soundalike

    counter = {soundalike.sound_key("counter"): ["counter"]}  # a function word is no part of one
    assert soundalike.heard(["this", "bag", "can", "tear"], counter, frozenset({"can"})) == [
        "this", "bag", "can", "tear"]


def test_who_says_or_wants_something_is_no_verb_and_sorting_it_out_is_no_skill():
    assert goals("Facilities says notes 2 should live on seat 1, can someone sort that before the "
                 "lecture at 3?")[0] == ["obj_notes_2@ws_seat_1"]
    assert goals("Reception wants notes 1 on seat 2")[0] == ["obj_notes_1@ws_seat_2"]


def test_spoken_run_togethers_and_a_part_word_that_describes_the_next_noun():
    assert goals("under the seat, gimme notes 1")[0] == ["obj_notes_1@user#1"]
    workshop = Site.model_validate({
        "workspaces": [{"name": "ws_rack_a", "positions": ["position#1"]},
                       {"name": "ws_packing_table", "positions": ["position#2"]}],
        "objects": [{"name": "obj_carton_1", "position": "position#1", "weight": 500},
                    {"name": "obj_jar", "position": "position#1", "weight": 300}],
        "users": [{"name": "user#1", "position": "position#2"}]})
    unscrewing = RobotCard(name="ro_human", kind="human", workload=5000, position="position#2",
                           skills=["moveto(name, position#x)", "pick(name)", "place(position#x)",
                                   "unscrew(name)"])
    on = goals_on(WorldState.build(workshop, [unscrewing]))
    assert on("the top box off rack A, over to packing") == ["obj_carton_1@ws_packing_table"]
    assert on("get the top off the jar") == ["unscrew:obj_jar"]  # the lid itself


def test_a_person_named_where_no_user_stands_is_that_place_for_a_pronoun_after():
    assert goals("the kid in seat 1 is presenting, pass her notes 1")[0] == ["obj_notes_1@ws_seat_1"]
    assert goals("the student in seat 2 is presenting, pass her notes 1")[0] == [
        "obj_notes_1@user#2"]  # a user stands there: that user
    # an ordinal before a name is part of it; a number after one ends it ("notes 1 on seat 1 notes 2")
    from fleet_planner.symbolic.clauses import views

    [view] = views("sam in the second seat missed last week", STATE)
    assert ["second", "seat"] in [s.words[:2] for s in view.spans]
    [view] = views("notes 1 on seat 1 notes 2 on seat 2", STATE)
    assert [s.words for s in view.spans] == [["notes", "1"], ["seat", "1"], ["notes", "2"], ["seat", "2"]]
