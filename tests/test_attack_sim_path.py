"""A name from the wire is never a path: the world process writes a frame only into its own
record folder, under a bare file name. Real router and `fleet sim` (MuJoCo) processes."""

from __future__ import annotations

import pytest
from fleetproc import Fleet

from protocol.codec import decode, encode
from protocol.keys import Keys
from protocol.messages import Ack, ErrorCode, ErrorReply
from protocol.sim import SimControl

pytest.importorskip("mujoco")
pytestmark = [pytest.mark.integration, pytest.mark.slow]


def _ask(session, keys: Keys, path: str):
    [reply] = list(session.get(keys.sim("control"), payload=encode(SimControl(
        action="frame", path=path)), timeout=20))
    if reply.ok is not None:
        return decode(reply.ok.payload.to_bytes(), Ack)
    return decode(reply.err.payload.to_bytes(), ErrorReply)


def test_a_frame_path_from_the_wire_cannot_leave_the_record_folder(tmp_path):
    outside, record = tmp_path / "outside.png", tmp_path / "record"
    with Fleet(tmp_path) as fleet:
        fleet.router()
        world = fleet.spawn("sim", "sim", "--site", "office", "--fast", "--record", str(record),
                            "--connect", fleet.endpoint, "--namespace", fleet.namespace)
        assert world.wait_log("sim world ready", 90), world.log()
        session, keys = fleet.session(), Keys(fleet.namespace)
        for bad in (str(outside), "../outside.png", "frames/x.png", ".hidden.png", "x.sh"):
            answer = _ask(session, keys, bad)
            assert isinstance(answer, ErrorReply), (bad, answer)
            assert answer.code == ErrorCode.BAD_REQUEST and "bare file name" in answer.message
        assert not outside.exists() and not (tmp_path / "outside.png").exists()
        ok = _ask(session, keys, "step1.png")
        assert isinstance(ok, Ack) and ok.ok, ok
        assert (record / "step1.png").stat().st_size > 0
