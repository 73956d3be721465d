"""The MultiPlan+ generator: exact format, determinism, coverage, references checked independently
of the generator (world model + metrics), the impractical subset's reasons, SFT samples."""

import json
from collections import Counter

import pytest

from fleet_lab.datagen.catalogue import catalogue
from fleet_lab.datagen.generate import Config, GenerationError, generate
from fleet_lab.datagen.phrasings import DELIVER, TEMPLATES, spoken
from fleet_lab.datagen.sft import SftStats, sft_lines
from fleet_lab.evaluation.judge import RubricJudge
from fleet_lab.evaluation.scoring import prepare, score
from fleet_lab.multiplan import load, next_action_samples
from fleet_lab.validate import validate_file
from fleet_planner.llm.live import LiveNames
from fleet_planner.llm.resolve import resolve_tool_call
from fleet_planner.llm.tools import build_tools
from fleet_planner.loop import Environment
from fleet_planner.world import WorldState
from protocol.actions import parse_action


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    path = tmp_path_factory.mktemp("gen") / "gen.jsonl"
    rows = list(generate(Config(tasks=200, seed=5)))
    path.write_text("".join(json.dumps(r) + "\n" for r in rows))
    return path, rows


def test_same_seed_same_file_other_seed_other_file():
    a = list(generate(Config(tasks=30, seed=3)))
    assert a == list(generate(Config(tasks=30, seed=3)))
    assert a != list(generate(Config(tasks=30, seed=4)))


def test_exact_multiplan_format_and_zero_violations(written):
    path, rows = written
    for row in rows:
        assert list(row) == ["Mission", "Environment", "Planning", "id"]
        assert list(row["Mission"]) == ["Scenario", "Task"]
        assert list(row["Environment"]) == ["Workspace", "Robot", "Object", "User"]
        assert all(set(r) == {"name", "position", "workload", "skill"} for r in row["Environment"]["Robot"])
        assert all(set(w) == {"name", "position_on_it"} for w in row["Environment"]["Workspace"])
    report = validate_file(path)
    assert (report.records, len(report.skipped), len(report.violations)) == (200, 0, 0)


def test_coverage_of_scenarios_kinds_phrasings_and_signals(written):
    _, rows = written
    assert len(catalogue()) >= 100
    scenarios = {r["Mission"]["Scenario"] for r in rows}
    families = {s.family for s in catalogue() if s.name in scenarios}
    assert len(scenarios) == 100
    assert {"office", "domestic", "street", "exploration", "warehouse", "lab"} <= families
    kinds = Counter(r["name"].removeprefix("ro_").rstrip("0123456789") for row in rows
                    for r in row["Environment"]["Robot"])
    assert len(kinds) >= 6
    workloads = {r["workload"] for row in rows for r in row["Environment"]["Robot"]}
    assert len(workloads) > 50
    assert all(len(t) >= 4 for t in [*DELIVER.values(), *TEMPLATES.values()])
    assert len({r["Mission"]["Task"] for r in rows}) > 150
    endings = Counter(r["Planning"][-1] for r in rows if r["Planning"][-1].endswith("Error()"))
    assert set(endings) == {"LoAError()", "LoSError()", "LoLError()", "LoOError()"}
    assert sum(endings.values()) == 40  # every 5th record
    assert any(len(r["Planning"]) > 1 for r in rows if r["Planning"][-1].endswith("Error()"))


def test_impractical_reasons_hold(written):
    path, _ = written
    for rec in load(path).records:
        last = rec.plan[-1]
        robots, objects = rec.robots, {o.name: o for o in rec.site.objects}
        if last == "LoAError()":
            assert all("moveto" not in r.skill_names for r in robots)
        elif last == "LoLError()":
            heavy = max(objects.values(), key=lambda o: o.weight)
            assert all(heavy.weight > r.workload for r in robots)
        elif last == "LoSError()":
            needed = {parse_action(a).skill for a in rec.plan[:-1]}
            assert any(s in rec.task.lower() for s in ("wipe", "press", "unlock", "polish", "unscrew",
                                                        "unwrap", "fold", "open"))
            assert needed <= {"moveto", "pick", "place"}
        elif last == "LoOError()":
            scenario = next(s for s in catalogue() if s.name == rec.scenario)
            things = [*scenario.objects, *scenario.skills.values(), *scenario.heavy]
            named = [t for t in things if spoken(t) in rec.task.lower()]
            assert any(f"obj_{t}" not in objects for t in named), rec.task


def test_references_score_full_marks_and_change_the_world(written):
    path, _ = written
    for rec in load(path).records:
        ref = prepare(rec)
        if ref.goal.signal is None:
            assert ref.goal.changed, rec.id
        s, _ = score(ref, rec.plan, None, RubricJudge())
        assert (s.asr, s.gcs, s.types, s.expert) == (1.0, True, (), 100.0), rec.id


def test_bad_configs_are_refused():
    for kw in ({"tasks": 0}, {"tasks": 1, "scenarios": 0}, {"tasks": 1, "scenarios": 999},
               {"tasks": 1, "impractical_share": 0.9}):
        with pytest.raises(GenerationError):
            Config(**kw)


def test_sft_samples_carry_one_tool_call_that_resolves_back(written):
    path, _ = written
    records = load(path).records[:12]
    stats = SftStats()
    lines = list(sft_lines(records, stats))
    assert stats.samples == len(lines) == sum(len(next_action_samples(r)) for r in records)
    assert stats.text_only == 0
    by_id = {r.id: r for r in records}
    for line in lines:
        rec = by_id[line["record_id"]]
        roles = [m["role"] for m in line["messages"]]
        assert roles == ["system", "user", "assistant"]
        answer = line["messages"][-1]
        (call,) = answer["tool_calls"]
        # the openai backend's own path: tools from the live names, then its resolver
        tools = build_tools(LiveNames.from_env(Environment(rec.site, rec.robots, WorldState.build(
            rec.site, rec.robots))))
        assert [t["function"]["name"] for t in line["tools"]] == [t["function"]["name"] for t in tools.tools]
        resolved = resolve_tool_call(call["function"]["name"], call["function"]["arguments"], tools)
        assert resolved.action == parse_action(answer["content"]), (resolved, answer)


def test_no_reference_moves_a_loaded_carrier_as_if_empty(written):
    path, _ = written
    for rec in load(path).records:
        state = WorldState.build(rec.site, rec.robots)
        for text in rec.plan:
            action = parse_action(text)
            if action.skill == "moveto" and action.args[0] == "none":
                assert not any(o.on == action.robot for o in state.objects.values()), (rec.id, text)
            state = state.step(action)[1]
