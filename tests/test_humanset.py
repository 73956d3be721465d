"""The hand-written set's sources hold together (fleet_lab/data/humanset.py): both task files
parse, name known sites, goals and signals, and the committed dev records are the tasks left
after every fourth is held out (the held-out files are not read here; the build itself plans
every task: run `python -m fleet_lab.data.humanset`)."""

import json

import pytest
import yaml

from fleet_lab.data.humanset import (
    BATCHES,
    DEV_ONLY,
    HELD_OUT_EVERY,
    HELD_OUT_ONLY,
    HERE,
    SIGNALS,
    HumanSetError,
    read_tasks,
)
from protocol.messages import GoalSpec


@pytest.mark.parametrize("suffix", list(BATCHES))
def test_each_batch_parses_and_its_split_is_every_fourth_task(suffix):
    tasks_file, prefix = BATCHES[suffix]
    sites = yaml.safe_load((HERE / "sites.yaml").read_text(encoding="utf-8"))
    tasks = read_tasks(HERE / tasks_file)
    assert len(tasks) >= (80 if suffix in HELD_OUT_ONLY else 100) and {t.site for t in tasks} <= set(sites)
    for t in tasks:
        if not t.goals[0].endswith("Error"):
            assert all(GoalSpec.parse(g) for g in t.goals), t
        else:
            assert t.goals[0] in SIGNALS.values()
    if suffix in HELD_OUT_ONLY:  # held out whole: no dev part to compare
        assert not (HERE / f"dev{suffix}.jsonl").exists()
        return
    lines = (HERE / f"dev{suffix}.jsonl").read_text(encoding="utf-8").splitlines()
    dev = [json.loads(line)["id"] for line in lines]
    kept = [k for k in range(len(tasks))
            if suffix in DEV_ONLY or k % HELD_OUT_EVERY != HELD_OUT_EVERY - 1]
    assert dev == [f"{prefix}-{k + 1:03d}-{tasks[k].site}" for k in kept]  # the rest is held out


def test_a_bad_line_names_its_file_and_line(tmp_path):
    path = tmp_path / "tasks_x.txt"
    path.write_text("# comment\noffice | obj_cup@user#1\n", encoding="utf-8")
    with pytest.raises(HumanSetError, match=r"tasks_x.txt line 2: write 'site \| goals \| task'"):
        read_tasks(path)


def test_an_impractical_line_with_the_goals_meant_is_checked_against_the_rules(tmp_path):
    from fleet_lab.data.humanset import reference_plan, site_from

    raw = yaml.safe_load((HERE / "sites.yaml").read_text(encoding="utf-8"))["hospital"]
    site, robots = site_from("hospital", raw)
    path = tmp_path / "tasks_x.txt"
    # no arm on the ward lifts the oxygen tank; the thermometer rides a carrier to the ward
    path.write_text("hospital | LoA: obj_oxygen_tank@ws_pharmacy | move the oxygen tank to the pharmacy\n"
                    "hospital | LoA: obj_thermometer@ws_ward | the thermometer to the ward\n"
                    "hospital | LoS | polish the scalpel\n", encoding="utf-8")
    stuck, carried, plain = read_tasks(path)
    assert stuck.goals == ["LoAError"] and stuck.meant == ["obj_oxygen_tank@ws_pharmacy"]
    assert reference_plan(site, robots, stuck) == ["LoAError()"]
    assert plain.meant == [] and reference_plan(site, robots, plain) == ["LoSError()"]
    with pytest.raises(HumanSetError, match=r"line 2: LoAError annotated, but \['obj_thermometer@ws_ward'\] "
                                            r"give a practical task"):
        reference_plan(site, robots, carried)
