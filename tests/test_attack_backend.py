"""The planner builds only the backends its operator allowed: a mission request that names code
(`os:system,...`) or a backend outside the allowed list is refused with the allowed names, and
nothing runs. Real router and planner processes, plain mode (loopback)."""

from __future__ import annotations

import msgpack
import pytest
from fleetproc import Fleet
from test_runtime_mission import ARM, CUP_TO_2, dog, run_mission, site_file

from fleet_bus.client import FleetClient, PlannerError
from fleet_planner.backends import SpecError, allowed_specs, create_backend
from protocol import messages as M
from protocol.codec import VERSION, DecodeError, decode
from protocol.keys import Keys


def test_a_spec_never_imports_without_the_local_flag():
    with pytest.raises(SpecError, match="unknown backend 'os:system'; known: symbolic"):
        create_backend("os:system,command=true")
    with pytest.raises(SpecError, match="unknown backend"):
        allowed_specs(["symbolic", "os:system,command=true"])
    table = allowed_specs(["symbolic", "openai,model=m,label=qwen", "openai,model=n"])
    assert list(table) == ["symbolic", "qwen", "openai"]


def test_a_backend_name_on_the_wire_is_a_name_not_a_spec():
    raw = msgpack.packb({"v": VERSION, "t": "MissionRequest",
                         "d": {"task": "x", "backend": "os:system,command=touch /tmp/pwned"}})
    with pytest.raises(DecodeError, match="backend"):
        decode(raw, M.MissionRequest)


@pytest.mark.integration
def test_code_in_a_backend_field_is_refused_by_a_running_planner(tmp_path):
    marker = tmp_path / "pwned"
    with Fleet(tmp_path) as fleet:
        fleet.router()
        planner = fleet.planner(site_file(fleet), "--allow-backend", "symbolic,label=careful")
        fleet.agents(dog("ro_dog1"), ARM)
        fleet.joined(planner, "ro_dog1", "ro_arm1")
        session = fleet.session()
        keys = Keys(fleet.namespace)
        raw = msgpack.packb({"v": VERSION, "t": "MissionRequest", "d": {
            "task": "x", "backend": f"os:system,command=touch {marker}"}})
        [reply] = list(session.get(keys.mission_submit(), payload=raw, timeout=10))
        assert reply.err is not None
        error = decode(reply.err.payload.to_bytes(), M.ErrorReply)
        assert error.code == M.ErrorCode.DECODE_ERROR and "backend" in error.message
        client = FleetClient(session, keys)
        with pytest.raises(PlannerError, match="not allowed on this planner; allowed: symbolic, careful"):
            client.submit(M.MissionRequest(goals=CUP_TO_2, backend="openai"))
        assert not marker.exists()
        # The allowed ones still work, by label.
        assert run_mission(client, backend="careful").state == M.MissionState.SUCCEEDED
