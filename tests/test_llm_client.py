"""The openai backend and its client against a real local HTTP server replaying chat replies."""

import json

import pytest
from chatserver import ChatServer, Reply, completion, error, recorded
from small_world import ARM, DOG, SITE

from fleet_planner.backends import create_backend
from fleet_planner.llm.client import (
    ChatClient,
    ClientConfig,
    LLMConfigError,
    LLMConnectionError,
    LLMHTTPError,
    LLMProtocolError,
    LLMTimeout,
)
from fleet_planner.llm.openai_backend import OpenAIBackend
from fleet_planner.loop import Environment, InProcessExecutor, Mission, PlanningContext, PlanningLoop
from fleet_planner.world import WorldState
from protocol import messages as M


class Sleeps(list):
    """Stands in for time.sleep: records the backoff asked for, without waiting."""

    def __call__(self, seconds):
        self.append(seconds)


def ctx(fleet=(DOG, ARM)):
    fleet = list(fleet)
    return PlanningContext(Mission("bring the cup to position 2"),
                           Environment(SITE, fleet, WorldState.build(SITE, fleet)), [], [])


def backend(server, sleeps=None, **kw):
    client = ChatClient(ClientConfig(server.url, "test-model", timeout_s=kw.pop("timeout_s", 5.0),
                                     max_retries=kw.pop("max_retries", 3), backoff_s=0.1),
                        sleep=sleeps if sleeps is not None else Sleeps())
    return OpenAIBackend(client=client, **kw)


def tool(request, name):
    return next((t["function"] for t in request["tools"] if t["function"]["name"] == name), None)


def test_tool_call_with_live_enums_tokens_and_key(monkeypatch):
    monkeypatch.setenv("OPENAI_API_KEY", "sk-test")
    with ChatServer([recorded("vllm_tool_call")]) as server:
        p = backend(server).propose(ctx())
    assert str(p.action) == "ro_arm.pick(obj_cup)" and p.meta["via"] == "tool_call"
    assert p.meta["tokens"] == {"prompt": 1412, "completion": 19, "total": 1431}
    assert p.meta["latency_ms"] > 0 and p.meta["calls"] == 1
    req = server.requests[0]
    assert server.headers[0]["Authorization"] == "Bearer sk-test"
    assert req["model"] == "test-model" and req["tool_choice"] == "required"
    pick, move = tool(req, "ro_arm__pick"), tool(req, "ro_dog__moveto")
    assert pick["strict"] and pick["parameters"]["properties"]["name"]["enum"] == ["obj_cup"]
    assert move["parameters"]["properties"]["name"]["enum"] == ["obj_cup", "none"]
    assert move["parameters"]["properties"]["position"]["enum"] == ["position#1", "position#2", "position#3"]
    assert move["parameters"]["additionalProperties"] is False
    assert {"endPlanning", "LoAError", "LoSError", "LoLError", "LoOError"} <= {
        t["function"]["name"] for t in req["tools"]}
    assert "obj_cup" in req["messages"][1]["content"] and req["messages"][0]["role"] == "system"


def test_tools_follow_the_fleet_between_steps():
    with ChatServer([recorded("ollama_tool_call"), recorded("signal_tool_call")]) as server:
        b = backend(server)
        first = b.propose(ctx((DOG, ARM)))
        second = b.propose(ctx((ARM,)))  # the dog left
    assert str(first.action) == "ro_dog.moveto(none, position#3)"
    assert second.action.is_end
    names = [{t["function"]["name"] for t in r["tools"]} for r in server.requests]
    assert "ro_dog__moveto" in names[0] and "ro_dog__moveto" not in names[1]
    assert "ro_dog" not in server.requests[1]["messages"][1]["content"]


@pytest.mark.parametrize("reply, expected, via", [
    ("llamacpp_plain_text", "ro_dog.moveto(none, position#3)", "text"),
    ("reasoning_text", "ro_arm.pick(obj_cup)", "text"),
    ("qwen_tool_tag_in_content", "ro_arm.place(position#3)", "text_tool_call"),
])
def test_plain_text_answers_in_either_syntax(reply, expected, via):
    with ChatServer([recorded(reply)]) as server:
        p = backend(server).propose(ctx())
    assert str(p.action) == expected and p.meta["via"] == via


def test_text_mode_offers_no_tools():
    with ChatServer([completion("ro_arm.pick(obj_cup)")]) as server:
        p = backend(server, mode="text").propose(ctx())
    assert str(p.action) == "ro_arm.pick(obj_cup)" and "tools" not in server.requests[0]


def test_malformed_arguments_go_back_with_the_reason():
    with ChatServer([recorded("malformed_arguments"), recorded("vllm_tool_call")]) as server:
        p = backend(server).propose(ctx())
    assert str(p.action) == "ro_arm.pick(obj_cup)" and p.meta["calls"] == 2
    assert "not valid JSON" in p.meta["earlier_resolve_errors"][0]
    retry = server.requests[1]["messages"]
    assert retry[-2]["role"] == "assistant" and "could not be read" in retry[-1]["content"]
    assert p.meta["tokens"]["prompt"] == 1400 + 1412


def test_unknown_tool_is_rejected_and_fed_back_by_the_loop():
    replies = [recorded("unknown_tool"), recorded("unknown_tool"), completion("ro_arm.pick(obj_cup)"),
               completion("endPlanning()")]
    events = []
    with ChatServer(replies) as server:
        loop = PlanningLoop(backend(server, resolve_retries=1), InProcessExecutor(), SITE,
                            lambda: [DOG, ARM], on_event=events.append, max_retries=1)
        record = loop.run(Mission("pick up the cup"))
    first = record.steps[0].attempts
    assert [a.code for a in first] == ["parse", None]
    assert "no tool named 'ro_cat__pick'" in first[0].meta["resolve_error"]
    third_prompt = server.requests[2]["messages"][1]["content"]
    assert "Rejected proposals" in third_prompt and "ro_cat__pick" in third_prompt
    assert record.state == M.MissionState.SUCCEEDED
    assert [e.type for e in events].count("rejected") == 1


def test_timeout_is_retried():
    sleeps = Sleeps()
    with ChatServer([Reply(recorded("vllm_tool_call").body, delay_s=1.0),
                     recorded("vllm_tool_call")]) as server:
        p = backend(server, sleeps, timeout_s=0.25).propose(ctx())
    assert str(p.action) == "ro_arm.pick(obj_cup)" and p.meta["per_call"][0]["tries"] == 2
    assert len(sleeps) == 1 and len(server.requests) == 2


def test_timeout_on_every_try_raises():
    with ChatServer([Reply({}, delay_s=1.0)] * 2) as server, pytest.raises(LLMTimeout):
        backend(server, timeout_s=0.2, max_retries=1).propose(ctx())


def test_429_honours_retry_after_and_500_backs_off():
    sleeps = Sleeps()
    replies = [error(429, "rate limited", **{"Retry-After": "0.25"}), error(500), error(503),
               recorded("vllm_tool_call")]
    with ChatServer(replies) as server:
        p = backend(server, sleeps, max_retries=3).propose(ctx())
    assert p.action is not None and p.meta["per_call"][0]["tries"] == 4
    assert sleeps[0] == 0.25
    assert 0.05 <= sleeps[1] <= 0.1 * 2 and 0.1 <= sleeps[2] <= 0.1 * 4  # exponential, with jitter
    assert p.meta["per_call"][0]["waited_s"] == pytest.approx(sum(sleeps))


def test_500_every_time_fails_after_the_retries():
    with ChatServer([error(500, "boom")] * 5) as server, pytest.raises(LLMHTTPError) as exc:
        backend(server, max_retries=2).propose(ctx())
    assert exc.value.status == 500 and "500 from" in str(exc.value) and len(server.requests) == 3


def test_400_is_not_retried_unless_strict_can_be_dropped():
    with ChatServer([error(400, "bad request")]) as server, pytest.raises(LLMHTTPError, match="bad"):
        backend(server, strict=False, tool_choice=None).propose(ctx())
    assert len(server.requests) == 1
    with ChatServer([error(400, "tool_choice required is not supported"),
                     recorded("vllm_tool_call")]) as server:
        p = backend(server).propose(ctx())
    assert p.action is not None and p.meta["degraded"]
    second = server.requests[1]
    assert "tool_choice" not in second and not any("strict" in t["function"] for t in second["tools"])


@pytest.mark.parametrize("reply, match", [
    (Reply("<html>bad gateway</html>"), "not JSON"),
    (recorded("no_choices"), "no choices"),
    (Reply({"choices": [{"message": {"tool_calls": [{"function": {}}]}}]}), "name"),
])
def test_replies_that_are_not_chat_completions(reply, match):
    with ChatServer([reply]) as server, pytest.raises(LLMProtocolError, match=match):
        backend(server).propose(ctx())


def test_unreachable_server():
    with ChatServer([]) as server:
        url = server.url
    sleeps = Sleeps()
    client = ChatClient(ClientConfig(url, "m", max_retries=2, timeout_s=2), sleep=sleeps)
    with pytest.raises(LLMConnectionError, match="cannot reach"):
        client.chat([{"role": "user", "content": "hi"}])
    assert len(sleeps) == 2


def test_configuration_from_the_registry_and_the_environment(monkeypatch):
    monkeypatch.delenv("FLEET_LLM_BASE_URL", raising=False)
    monkeypatch.delenv("OPENAI_BASE_URL", raising=False)
    with pytest.raises(LLMConfigError, match="no server URL"):
        OpenAIBackend(model="m")
    with ChatServer([completion(tool=("ro_arm__pick", {"name": "obj_cup"}))]) as server:
        monkeypatch.setenv("FLEET_LLM_MODEL", "from-env")
        label, b = create_backend(f"openai,base_url={server.url},strict=false,label=mine")
        p = b.propose(ctx())
    assert label == "mine" and str(p.action) == "ro_arm.pick(obj_cup)"
    assert server.requests[0]["model"] == "from-env"
    assert not any("strict" in t["function"] for t in server.requests[0]["tools"])
    assert json.loads(json.dumps(server.requests[0]))  # the body was plain JSON
