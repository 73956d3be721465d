"""LoRA fine-tuning of the tiny local model on generated next-action samples."""

import json

import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("peft")


from fleet_cli.main import main as fleet  # noqa: E402
from fleet_lab.datagen.sft import sft_example  # noqa: E402
from fleet_lab.multiplan import Record, next_action_samples  # noqa: E402
from fleet_lab.training import (  # noqa: E402
    TrainConfig,
    TrainError,
    encode,
    evaluate,
    load_sft,
    split,
    train_sft,
)
from fleet_planner.llm.hf_backend import HFBackend  # noqa: E402
from fleet_planner.loop import Environment, Mission, PlanningContext  # noqa: E402
from fleet_planner.world import WorldState  # noqa: E402
from protocol.site import RobotCard, Site  # noqa: E402


def handoff(i):
    """A drone/arm hand-off; object, destination and start vary with i."""
    obj = ["obj_cup", "obj_box", "obj_key"][i % 3]
    site = Site.model_validate({
        "workspaces": [{"name": "ws_ground", "positions": ["position#1", "position#2"]},
                       {"name": "ws_table", "positions": ["position#3", "position#4"]}],
        "objects": [{"name": obj, "position": "position#4", "weight": 50}]})
    robots = [RobotCard(name="ro_drone", kind="drone", skills=["moveto(name, position#x)"],
                        workload=200, position=f"position#{1 + i % 2}"),
              RobotCard(name="ro_arm", kind="arm", skills=["pick(name)", "place(position#x)"],
                        workload=200, position="position#4")]
    dest = f"position#{2 - i % 2}"
    plan = ["ro_drone.moveto(none,position#3)", f"ro_arm.pick({obj})", "ro_arm.place(position#3)",
            f"ro_drone.moveto({obj}, {dest})"]
    return Record(f"handoff-{i}", "home", f"bring the {obj[4:]} to {dest}", site, robots, plan)


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    path = tmp_path_factory.mktemp("sft") / "sft.jsonl"
    with path.open("w") as fh:
        for i in range(12):
            record = handoff(i)
            for sample in next_action_samples(record):
                fh.write(json.dumps(sft_example(record, sample)) + "\n")
    return path


pytestmark = pytest.mark.usefixtures("torch_one_thread")


@pytest.fixture(scope="module")
def model_dir(tiny_model):
    return tiny_model


def config(data, model_dir, out, **kw):
    base = {"max_steps": 8, "batch_size": 4, "lr": 2e-2, "warmup_steps": 0, "lora_r": 8,
            "eval_fraction": 0.25, "save_every": 2, "progress": False}
    return TrainConfig(data=data, model=model_dir, out=out, **{**base, **kw})


def test_samples_are_chat_turns_split_by_record(data):
    examples = load_sft(data)
    assert len(examples) == 12 * 5 and examples[0].target == "ro_drone.moveto(none, position#3)"
    assert examples[4].target == "endPlanning()"
    assert "# State now" in examples[1].messages[1]["content"]
    train, held = split(examples, 0.25, seed=0)
    assert held and train and not {e.group for e in train} & {e.group for e in held}


def test_a_few_steps_lower_the_loss_and_the_adapter_loads_back(data, model_dir, tmp_path):
    result = train_sft(config(data, model_dir, tmp_path / "run"))
    assert result.steps == 8 and result.eval_samples > 0
    assert result.eval_after.loss < result.eval_before.loss
    assert sum(result.losses[-2:]) < sum(result.losses[:2])
    loaded = HFBackend(tmp_path / "run" / "adapter")  # a peft adapter over its local base
    assert type(loaded.model).__name__ == "PeftModelForCausalLM"
    _, held = split(load_sft(data), 0.25, seed=0)
    rows = [encode(loaded.tokenizer, e, 2048) for e in held]
    again = evaluate(loaded.model, rows, loaded.tokenizer.pad_token_id, 4)
    assert again.loss == pytest.approx(result.eval_after.loss, rel=1e-4)
    record = handoff(0)
    state = WorldState.build(record.site, record.robots)
    proposal = loaded.propose(PlanningContext(Mission(record.task),
                                              Environment(record.site, record.robots, state), [], []))
    assert proposal.action is not None and state.check(proposal.action).code not in (
        "UE_robot", "UE_skill", "UE_obj", "UE_pos", "SE")


def test_an_interrupted_run_resumes_where_it_stopped(data, model_dir, tmp_path, capsys):
    straight = train_sft(config(data, model_dir, tmp_path / "straight", max_steps=4))
    first = train_sft(config(data, model_dir, tmp_path / "resumed", max_steps=4, stop_at=2))
    assert first.steps == 2 and first.total == 4
    assert (tmp_path / "resumed" / "checkpoint" / "state.json").is_file()
    with pytest.raises(SystemExit) as exit_:
        fleet(["train", "sft", "--data", str(data), "--model", str(model_dir), "--out",
               str(tmp_path / "resumed"), "--max-steps", "4", "--batch-size", "4", "--lr", "2e-2",
               "--warmup", "0", "--lora-r", "8", "--eval-fraction", "0.25", "--save-every", "2"])
    assert exit_.value.code in (0, None)
    assert "resumed from step 2" in capsys.readouterr().out
    metrics = json.loads((tmp_path / "resumed" / "metrics.json").read_text())
    assert metrics["resumed_from"] == 2 and len(metrics["losses"]) == 2
    assert metrics["losses_all"] == pytest.approx(straight.losses, rel=1e-4)


def test_bad_input_is_named(data, model_dir, tmp_path, capsys):
    bad = tmp_path / "bad.jsonl"
    bad.write_text(data.read_text().splitlines()[0] + "\n" + '{"messages": [{"role": "user"}]}\n')
    with pytest.raises(TrainError, match="line 2: messages must be"):
        train_sft(config(bad, model_dir, tmp_path / "x"))
    with pytest.raises(SystemExit) as exit_:
        fleet(["train", "sft", "--data", str(tmp_path / "none.jsonl"), "--model", str(model_dir),
               "--out", str(tmp_path / "y")])
    assert exit_.value.code == 2 and "TrainError: no data file" in capsys.readouterr().err
    other = tmp_path / "other.jsonl"
    other.write_text(data.read_text())
    train_sft(config(data, model_dir, tmp_path / "z", max_steps=2))
    with pytest.raises(TrainError, match="belongs to another run"):
        train_sft(config(other, model_dir, tmp_path / "z", max_steps=2))
