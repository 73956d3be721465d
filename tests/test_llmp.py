"""The llm+p backend against the local OpenAI-compatible test server: the model picks among the
enumerated goal readings (an enum in the tool schema), Fast Downward plans them."""

from chatserver import ChatServer, completion, error
from test_goal_inference import HUMAN, LEX, SITE, STATE

from fleet_planner.backends import create_backend
from fleet_planner.llm.llmp import NONE, LLMPBackend
from fleet_planner.loop import InProcessExecutor, Mission, PlanningLoop
from fleet_planner.symbolic.infer import infer

TASK = "bring me a cup"


def _run(url: str) -> tuple[LLMPBackend, object]:
    backend = LLMPBackend(embedder=LEX, base_url=url, model="test-model", max_retries=0)
    loop = PlanningLoop(backend, InProcessExecutor(), SITE, lambda: [HUMAN])
    return backend, loop.run(Mission(TASK, max_steps=20))


def test_the_model_picks_a_listed_reading_and_the_planner_plans_it():
    options = [", ".join(c) for c in infer(TASK, STATE, LEX).choices]
    assert len(options) >= 2
    with ChatServer([completion(tool=("choose_goals", {"goals": options[1]}))]) as server:
        backend, record = _run(server.url)
    schema = server.requests[0]["tools"][0]["function"]["parameters"]["properties"]["goals"]
    assert schema["enum"] == [*options, NONE]  # it cannot name anything else
    assert backend.goals.describe() == [options[1]] and record.signal == "endPlanning"
    cup = options[1].split("@")[0]
    assert record.final.where(cup) == STATE.user_position("user#1")


def test_an_unlisted_pick_or_a_failing_server_keeps_the_symbolic_reading():
    best = ", ".join(infer(TASK, STATE, LEX).choices[0])
    with ChatServer([completion(tool=("choose_goals", {"goals": "obj_vase@user#1"}))]) as server:
        backend, record = _run(server.url)
    assert backend.goals.describe() == [best] and record.signal == "endPlanning"
    assert any("no listed option" in n for n in backend.grounding.notes)
    with ChatServer([error(500)]) as server:
        backend, _ = _run(server.url)
    assert any("unavailable" in n for n in backend.grounding.notes)


def test_registered_by_name_with_validated_options():
    label, backend = create_backend("llm+p,base_url=http://127.0.0.1:9/v1,model=m,embedder=lexical")
    assert label.startswith("llm+p") and backend.name == "llm+p"


def test_the_model_may_read_a_phrase_naming_nothing_here_as_a_nearby_object():
    task = "bring me the notebook"  # no notebook here: the notes are offered beside the absent reading
    options = [", ".join(c) for c in infer(task, STATE, LEX).choices]
    assert options[0] == "missing: notebook" and "obj_notes_2@user#1" in options
    for pick, signal in (("obj_notes_2@user#1", "endPlanning"), ("missing: notebook", "LoOError")):
        with ChatServer([completion(tool=("choose_goals", {"goals": pick}))]) as server:
            backend = LLMPBackend(embedder=LEX, base_url=server.url, model="test-model", max_retries=0)
            loop = PlanningLoop(backend, InProcessExecutor(), SITE, lambda: [HUMAN])
            record = loop.run(Mission(task, max_steps=20))
        assert record.signal == signal, pick
