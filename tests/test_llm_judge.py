"""The LLM judge against a real local HTTP server replaying chat replies."""

import pytest
from chatserver import ChatServer, completion, error, recorded

from fleet_lab.evaluation.diagnose import diagnose, reference_goal
from fleet_lab.evaluation.judge import JudgeError, JudgeSample
from fleet_lab.evaluation.judges import create_judge
from fleet_lab.evaluation.llm_judge import LLMJudge, parse_scores
from fleet_lab.multiplan import Record
from fleet_planner.llm.client import ChatClient, ClientConfig, LLMHTTPError
from fleet_planner.world import WorldState
from protocol.site import RobotCard, Site

SITE = Site.model_validate({
    "workspaces": [{"name": "ws_ground", "positions": ["position#1", "position#2"]},
                   {"name": "ws_shelf", "positions": ["position#3"]}],
    "objects": [{"name": "obj_cup", "position": "position#3", "weight": 50}],
})
ROBOTS = [RobotCard(name="ro_dog", kind="dog", skills=["moveto(name, position#x)"], workload=500,
                    position="position#1"),
          RobotCard(name="ro_arm", kind="arm", skills=["pick(name)", "place(position#x)"],
                    workload=100, position="position#3")]
PLAN = ["ro_dog.moveto(none, position#3)", "ro_arm.pick(obj_cup)", "ro_arm.place(position#3)",
        "ro_dog.moveto(obj_cup, position#2)", "endPlanning()"]


def sample(prediction):
    record = Record("r1", "home", "bring the cup to position 2", SITE, ROBOTS, PLAN)
    state = WorldState.build(SITE, ROBOTS)
    goal = reference_goal(state, PLAN)
    return JudgeSample(record, tuple(prediction), diagnose(state, prediction, goal), goal)


def judge(server, **kw):
    return LLMJudge(client=ChatClient(ClientConfig(server.url, "judge-model", max_retries=1,
                                                   backoff_s=0.01)), **kw)


def test_scores_are_weighted_to_0_100_and_the_request_shows_the_verdicts():
    with ChatServer([recorded("judge_scores")]) as server:
        grade = judge(server).grade(sample(["ro_arm.pick(obj_cup)", "ro_dog.moveto(obj_cup, position#2)"]))
    assert grade.score == pytest.approx(0.3 * 80 + 0.3 * 100 + 0.2 * 60 + 0.2 * 50)
    assert grade.parts["feasibility"] == 100 and grade.label == "llm:judge-model"
    assert grade.reason.startswith("Sound hand-off")
    system, user = server.requests[0]["messages"]
    assert "logical_consistency" in system["content"]
    assert "REJECTED" in user["content"] and "# Reference plan" in user["content"]


def test_a_bad_reply_goes_back_then_fails_with_judge_error():
    bad = completion('{"logical_consistency": 12, "feasibility": 3}')
    with ChatServer([bad, recorded("judge_scores")]) as server:
        grade = judge(server).grade(sample(PLAN))
    assert grade.score > 0 and "not the answer asked for" in server.requests[1]["messages"][-1]["content"]
    replies = [completion("I would rate it highly.")] * 3
    with ChatServer(replies) as server, pytest.raises(JudgeError, match="no usable grade"):
        judge(server, retries=2).grade(sample(PLAN))
    assert len(server.requests) == 3


def test_server_errors_surface_as_llm_errors():
    with ChatServer([error(500)] * 2) as server, pytest.raises(LLMHTTPError):
        judge(server).grade(sample(PLAN))


def test_json_mode_and_the_registry():
    with ChatServer([recorded("judge_scores")]) as server:
        j = create_judge(f"llm,base_url={server.url},model=jm,json_mode=true")
        j.grade(sample(PLAN))
    assert server.requests[0]["response_format"] == {"type": "json_object"} and j.label == "llm:jm"


@pytest.mark.parametrize("text, problem", [
    ("", "no JSON object"),
    ('{"logical_consistency": 5,}', "does not parse"),
    ('{"logical_consistency": 5, "feasibility": 5, "efficiency": 5}', "robustness"),
    ('{"logical_consistency": -1, "feasibility": 5, "efficiency": 5, "robustness": 5}', "greater than"),
])
def test_parse_scores_names_the_problem(text, problem):
    with pytest.raises(ValueError, match=problem):
        parse_scores(text)
