import contextlib
import os

import msgpack
import pytest
from hypothesis import given
from hypothesis import strategies as st

from protocol import messages as M
from protocol.codec import VERSION, DecodeError, decode, encode, peek_type
from protocol.site import RobotCard, Site

CARD = RobotCard(name="ro_dog", kind="dog", skills=["moveto(name, position#x)"], workload=200,
                 position="position#1")


def test_round_trip_every_message():
    call = M.ToolCall(call_id="c1", robot="ro_dog", skill="moveto", args=["none", "position#2"])
    result = M.SkillResult(call_id="c1", ok=False, code="unreachable", message="no path")
    samples = [
        CARD,
        Site(workspaces=[{"name": "ws_ground", "positions": ["position#1"]}]),
        M.RobotState(name="ro_dog", position="position#1"),
        call, result, M.Cancel(), M.Ack(ok=True),
        M.MissionRequest(task="bring the cup", goals=[M.GoalSpec.parse("obj_cup@position#3")]),
        M.MissionAccepted(mission_id="m1"),
        M.MissionEvent(mission_id="m1", seq=0, event=M.Dispatched(step=0, call=call)),
        M.MissionEvent(mission_id="m1", seq=1, event=M.Result(step=0, result=result)),
        M.MissionEvent(mission_id="m1", seq=2, event=M.Ended(state="failed", reason="x")),
        M.MissionStatus(mission_id="m1", state="running"),
        M.ErrorReply(code="bad_request", message="nope", field="task"),
    ]
    for msg in samples:
        assert decode(encode(msg), type(msg)) == msg
        assert peek_type(encode(msg)) == type(msg).__name__


def _envelope(**kw):
    env = {"v": VERSION, "t": "RobotCard", "d": CARD.model_dump(mode="json")}
    env.update(kw)
    return msgpack.packb(env)


@pytest.mark.parametrize(
    "data, field",
    [
        (encode(CARD)[:-5], ""),
        (b"", ""),
        (b"\xc1\xc1\xc1", ""),
        (msgpack.packb([1, 2, 3]), ""),
        (msgpack.packb({"t": "RobotCard", "d": {}}), "v"),
        (_envelope(v=99), "v"),
        (_envelope(v="1"), "v"),
        (_envelope(t="Nope"), "t"),
        (_envelope(d=[1]), "d"),
        (_envelope(d={**CARD.model_dump(mode="json"), "workload": "heavy"}), "d.workload"),
        (_envelope(d={**CARD.model_dump(mode="json"), "name": "dog"}), "d.name"),
        (_envelope(d={**CARD.model_dump(mode="json"), "extra": 1}), "d.extra"),
    ],
)
def test_bad_payloads_raise_one_decode_error_naming_the_field(data, field):
    with pytest.raises(DecodeError) as info:
        decode(data, RobotCard)
    assert info.value.field == field
    assert str(info.value)


def test_size_limit():
    big = encode(M.ErrorReply(code="internal", message="x" * 4000))
    with pytest.raises(DecodeError, match="over the 100-byte limit"):
        decode(big, M.ErrorReply, max_bytes=100)


def test_non_bytes():
    with pytest.raises(DecodeError):
        decode("text", RobotCard)  # type: ignore[arg-type]


@given(st.binary(max_size=300))
def test_random_bytes_only_ever_raise_decode_error(data):
    with contextlib.suppress(DecodeError):
        decode(data, (RobotCard, M.ToolCall, M.MissionEvent))


def test_random_os_bytes():
    for n in range(200):
        with contextlib.suppress(DecodeError):
            decode(os.urandom(n * 7), M.MissionEvent)


def test_skill_result_code_consistency():
    with pytest.raises(ValueError):
        M.SkillResult(call_id="c", ok=False)
    with pytest.raises(ValueError):
        M.SkillResult(call_id="c", ok=True, code="busy")


def test_goal_spec_parse():
    assert str(M.GoalSpec.parse("obj_cup@position#3")) == "obj_cup@position#3"
    assert M.GoalSpec.parse("wipe:obj_spill").skill == "wipe"
    with pytest.raises(ValueError):
        M.GoalSpec.parse("obj_cup")
    with pytest.raises(ValueError):
        M.MissionRequest(task="   ")
