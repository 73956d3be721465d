import json
from pathlib import Path

import pytest

from fleet_lab import multiplan as mp
from fleet_lab.validate import validate_file

QUIRKS = Path(__file__).parent / "data" / "quirks.jsonl"


def test_quirky_file_loads_with_line_numbers_for_bad_records():
    result = mp.load(QUIRKS)
    assert len(result.records) == 7
    assert [e.line for e in result.errors] == [8, 9, 10, 11]
    reasons = " | ".join(str(e) for e in result.errors)
    for needle in ["no-task", "not JSON", "position#7", "User is a string"]:
        assert needle in reasons


def test_quirks_are_normalised():
    records = {r.id: r for r in mp.load(QUIRKS).records}
    beach = records["lowercase-mobile-ok"]
    assert beach.robots[0].workload == 100  # 'constrains'
    assert beach.robots[0].kind == "carwitharm"
    lib = records["python-literal-lists-ok"]
    assert lib.site.users[0].name == "user#1" and lib.robots[1].skill_names == ["pick", "place"]
    assert records["handoff-ok"].site.users == []  # "[]"
    # broken reference actions are kept as written, not dropped or repaired
    assert records["broken-moveto-without-none"].plan[-1] == "ro_drone.moveto(position#4)"


def test_strict_makes_bad_lines_fatal():
    with pytest.raises(mp.RecordError, match="line 8"):
        mp.load(QUIRKS, strict=True)


def test_record_round_trip(tmp_path):
    records = mp.load(QUIRKS).records
    out = tmp_path / "out.jsonl"
    assert mp.write(out, records) == len(records)
    again = mp.load(out)
    assert not again.errors
    for a, b in zip(records, again.records, strict=True):
        assert (a.id, a.task, a.site, a.plan) == (b.id, b.task, b.site, b.plan)
        assert [r.model_dump() for r in a.robots] == [r.model_dump() for r in b.robots]
    first = json.loads(out.read_text().splitlines()[0])
    assert set(first) == {"Mission", "Environment", "Planning", "id"}
    assert first["Environment"]["Workspace"][0] == {
        "name": "ws_ground", "position_on_it": ["position#1", "position#2"]}
    assert first["Environment"]["Robot"][0]["skill"] == ["moveto(name, position#x)"]


def test_next_action_samples():
    records = {r.id: r for r in mp.load(QUIRKS).records}
    samples = mp.next_action_samples(records["handoff-ok"])
    assert len(samples) == 5 and samples[-1].target == "endPlanning()"
    assert samples[2].prefix == tuple(records["handoff-ok"].plan[:2])
    impractical = mp.next_action_samples(records["impractical-signal"])
    assert [s.target for s in impractical] == ["ro_arm.pick(obj_beaker1)", "LoAError()"]


def test_load_record_spec(tmp_path):
    assert mp.load_record(f"{QUIRKS}:2").id == "lowercase-mobile-ok"
    for bad in [f"{QUIRKS}", f"{QUIRKS}:0", f"{QUIRKS}:99", f"{tmp_path}/none.jsonl:1"]:
        with pytest.raises(mp.RecordError):
            mp.load_record(bad)


def test_validate_reports_the_deliberately_broken_actions():
    report = validate_file(QUIRKS)
    assert report.records == 7 and len(report.skipped) == 4 and report.valid_plans == 4
    codes = {(v.record_id, v.step): v.code for v in report.violations}
    assert codes[("broken-moveto-without-none", 3)] == "SE"
    assert codes[("broken-pick-extra-arg", 3)] == "SE"
    every = [codes[("every-violation", i)] for i in range(1, 10)]
    assert every == ["UE_robot", "UE_skill", "UE_obj", "UE_pos", "PoE", "PlE", "PlE", "SE",
                     "parse"]
