"""ACT with lerobot end to end, small: record scripted demonstrations in a world in this process
as a LeRobotDataset, train lerobot's ACT a few steps, load the saved policy back and run it
closed loop against the physics; and the refusals of bad input on that path."""

from __future__ import annotations

import math

import pytest

pytest.importorskip("lerobot")
pytest.importorskip("mujoco")

import sim_world  # noqa: E402,F401  (the GL backend before MuJoCo loads)
from fleet_cli.episodes import EpisodeFactory, record_dataset  # noqa: E402
from protocol.site import Site  # noqa: E402
from robot_agent.policies.features import ACTION, ENV, STATE  # noqa: E402
from robot_agent.policies.lerobot_env import PolicyError  # noqa: E402

SITE = Site.model_validate({
    "name": "acttest",
    "workspaces": [
        {"name": "ws_ground", "positions": ["position#1", "position#2"]},
        {"name": "ws_table", "furniture": "table",
         "positions": [f"position#{i}" for i in range(10, 15)]},
    ],
    "objects": [{"name": "obj_box", "position": "position#10", "weight": 200},
                {"name": "obj_cube", "position": "position#12", "weight": 150}],
})


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    from robot_agent.policies.act_train import ActTrainConfig, train_act

    tmp = tmp_path_factory.mktemp("act")
    factory = EpisodeFactory(SITE, "pick")
    rec = record_dataset(factory, tmp / "demos", 3, seed=0, fps=50)
    cfg = ActTrainConfig(dataset=tmp / "demos", out=tmp / "policy", steps=4, batch_size=8,
                         chunk_size=10, dim_model=32, n_heads=2,
                         dim_feedforward=64, n_encoder_layers=1, eval_fraction=0.3,
                         save_every=2)
    result = train_act(cfg)
    return factory, rec, result, cfg


@pytest.mark.slow
def test_recorded_demonstrations_are_a_lerobot_dataset(trained):
    from robot_agent.policies.act_train import load_dataset

    _, rec, _, cfg = trained
    assert rec.kept == 3 and not rec.failed
    ds = load_dataset(cfg.dataset)
    assert ds.meta.total_episodes == 3 and ds.meta.fps == 50 and len(ds) == rec.frames
    item = ds[0]
    assert item[STATE].shape == (7,) and item[ENV].shape == (27,) and item[ACTION].shape == (7,)
    # the demonstration starts from the arm's randomized start, not from its rest pose
    assert item["task"].startswith("pick up the obj_")


@pytest.mark.slow
def test_act_trains_resumes_and_runs_closed_loop_in_the_world(trained, tmp_path):
    from robot_agent.policies.act_train import train_act
    from robot_agent.policies.lerobot_runner import LerobotPolicy

    factory, _, result, cfg = trained
    assert result.steps == 4 and result.eval_episodes == 1 and result.train_episodes == 2
    assert math.isfinite(result.eval_loss_after) and math.isfinite(result.train_loss)
    assert (cfg.out / "config.json").is_file() and (cfg.out / "model.safetensors").is_file()
    # resumable: a longer run continues from the checkpoint's step
    cfg.steps = 6
    again = train_act(cfg)
    assert again.resumed_from == 4 and again.steps == 6

    policy = LerobotPolicy(cfg.out)
    assert policy.type == "act" and policy.action_dim == 7
    policy.max_steps = 15  # a few closed-loop ticks: the untrained policy cannot succeed
    ep = factory.build(7)
    q0 = list(ep.world.observe("ro_arm1").q)
    tick0 = ep.world.tick
    out = ep.run_policy(policy)
    assert not out.ok and out.code.value == "grasp_failed", out.message
    assert "policy" in out.message
    assert ep.world.tick - tick0 >= 15  # it stepped the physics once per action
    moved = max(abs(a - b) for a, b in zip(q0, ep.world.observe("ro_arm1").q, strict=True))
    assert moved > 1e-4
    assert 0 < policy.last_latency_s < 1.0


@pytest.mark.slow
def test_training_keeps_the_checkpoint_that_validates_best(trained, tmp_path):
    """The selection: each candidate saved and scored; the best one's weights become the
    saved policy, the curve and chart are written and a resumed run goes on with them."""
    import json

    import torch

    from robot_agent.policies.act_train import ActTrainConfig, train_act

    _, _, _, base = trained
    rates, weights = iter([0.2, 0.6, 0.4, 0.1]), []

    def score(folder):  # records what it was given: the candidate must be complete
        assert (folder / "config.json").is_file() and (folder / "fleet_policy.json").is_file()
        weights.append((folder / "model.safetensors").read_bytes())
        return next(rates)

    cfg = ActTrainConfig(dataset=base.dataset, out=tmp_path / "sel", steps=6, batch_size=8,
                         chunk_size=10, dim_model=32, n_heads=2, dim_feedforward=64,
                         n_encoder_layers=1, eval_fraction=0.3, validate_every=2, ema=0.9)
    got = train_act(cfg, validate=score)
    assert got.validation == [(2, 0.2), (4, 0.6), (6, 0.4)] and got.selected_step == 4
    assert len({*weights}) == 3  # the policy trained on between validations
    assert (cfg.out / "model.safetensors").read_bytes() == weights[1]
    assert (cfg.out / "validation.png").stat().st_size > 1000
    assert json.loads((cfg.out / "validation.json").read_text())["best_step"] == 4
    # the averaged weights are what is validated and saved; the raw ones resume the training
    state = torch.load(cfg.out / "checkpoint" / "training_state.pt", weights_only=False)
    assert state["ema"]["updates"] == 6
    assert (cfg.out / "checkpoint" / "model.safetensors").read_bytes() not in weights
    cfg.steps = 8
    again = train_act(cfg, validate=score)
    assert again.resumed_from == 6 and again.validation[-1] == (8, 0.1)
    assert again.selected_step == 4 and (cfg.out / "model.safetensors").read_bytes() == weights[1]


@pytest.mark.slow
def test_fleet_train_act_validates_closed_loop_on_unrecorded_seeds(trained, tmp_path, capsys):
    from fleet_cli.main import main as fleet

    _, _, _, base = trained
    args = ["train", "act", "--dataset", str(base.dataset), "--steps", "2", "--batch-size", "8",
            "--dim-model", "32", "--layers", "1", "--chunk-size", "10", "--validate-every", "2"]
    with pytest.raises(SystemExit) as exit_:  # the recorded seeds are not validation seeds
        fleet([*args, "--out", str(tmp_path / "a"), "--validate-seeds", "1-3"])
    assert exit_.value.code == 2 and "overlap" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_:
        fleet([*args, "--out", str(tmp_path / "a"), "--validate-seeds", "five"])
    assert exit_.value.code == 2 and "FIRST-LAST" in capsys.readouterr().err
    # the site and skill come from the recording's recipe; one seed, run closed loop
    with pytest.raises(SystemExit) as exit_:
        fleet([*args, "--out", str(tmp_path / "b"), "--validate-seeds", "7-7"])
    out = capsys.readouterr().out
    assert exit_.value.code == 0, out
    assert "validation at step 2: 0% success" in out and "kept the checkpoint of step 2" in out
    assert (tmp_path / "b" / "validation.png").is_file()


@pytest.mark.slow
def test_delta_and_relative_actions_train_and_run_as_joint_targets(trained, tmp_path):
    """A policy trained on actions relative to the joints is normalized by their own stats and
    turned back into joint targets by the runner (plus the tick's joints for delta actions,
    plus the joints each chunk was predicted from for relative ones)."""
    import json

    import numpy as np
    import torch

    from robot_agent.policies.act_train import ActTrainConfig, VectorChunks, load_dataset, train_act
    from robot_agent.policies.features import ABSOLUTE, DELTA, OBJECT, RELATIVE, env_vector, reference
    from robot_agent.policies.lerobot_runner import LerobotPolicy

    factory, _, _, base = trained
    ds = load_dataset(base.dataset)
    rows = ds.hf_dataset.with_format("numpy")[:]
    act, state, env6 = np.stack(rows[ACTION]), np.stack(rows[STATE]), np.stack(rows[ENV])
    d, r = VectorChunks(ds, 10, DELTA), VectorChunks(ds, 10, RELATIVE)
    o = VectorChunks(ds, 10, OBJECT)
    assert np.allclose(d.action[3, 2].numpy(), [*(act[5, :5] - state[5, :5]), *act[5, 5:]])
    assert np.allclose(r.action[3, 2].numpy(), [*(act[5, :5] - state[3, :5]), *act[5, 5:]])
    # the object frame: minus the IK solution above the object (q + its joint errors)
    assert np.allclose(o.action[3, 2].numpy()[:5], act[5, :5] - state[3, :5] - env6[3, 18:23],
                       atol=1e-5)
    assert abs(d.action_stats()["mean"][1]) < 0.05 and d.action_stats()["std"][1] < 0.1
    ep = factory.build(3)
    obs = ep.world.observe("ro_arm1")
    q, env = list(obs.q[:7]), env_vector(obs, ep.skills.desc.arm, ep.target)
    for frame in (DELTA, RELATIVE, OBJECT):
        cfg = ActTrainConfig(dataset=base.dataset, out=tmp_path / frame, steps=2, batch_size=8,
                             chunk_size=10, dim_model=32, n_heads=2, dim_feedforward=64,
                             n_encoder_layers=1, eval_fraction=0.3, actions=frame)
        train_act(cfg)
        assert json.loads((cfg.out / "fleet_policy.json").read_text())["actions"] == frame
        policy = LerobotPolicy(cfg.out)
        assert policy.actions == frame
        raw = policy.post(policy.policy.predict_action_chunk(policy.pre(
            {STATE: torch.tensor(q), ENV: torch.tensor(env)})))
        policy.reset()
        got = policy.act(q, env)
        ref = reference(np.asarray(q), np.asarray(env), frame)
        assert np.allclose(got[:5], raw[0, 0, :5].numpy() + ref, atol=1e-5)
        assert np.allclose(got[5:], raw[0, 0, 5:].numpy(), atol=1e-5)
    with pytest.raises(PolicyError, match="actions"):
        ActTrainConfig(dataset=tmp_path, out=tmp_path, actions="sideways")
    side = tmp_path / RELATIVE / "fleet_policy.json"
    side.write_text(json.dumps({"actions": "sideways"}))
    with pytest.raises(PolicyError, match="sideways"):
        LerobotPolicy(side.parent)
    side.write_text("{}")  # a policy saved before the action frames existed: joint targets
    assert LerobotPolicy(side.parent).actions == ABSOLUTE


def test_same_seed_same_episode():
    factory = EpisodeFactory(SITE, "pick")
    a, b = factory.build(5), factory.build(5)
    oa, ob = a.world.observe("ro_arm1"), b.world.observe("ro_arm1")
    assert oa.q == ob.q and oa.objects == ob.objects and a.target == b.target
    c = factory.build(6)
    assert c.world.observe("ro_arm1").q != oa.q


def test_injected_noise_moves_the_arm_off_the_path_but_records_the_clean_command():
    from robot_agent.policies.record import demonstrate

    runs = []
    for noise in (0.0, 0.05):
        ep = EpisodeFactory(SITE, "pick", noise=noise).build(5)
        out, frames = demonstrate(ep.tap, ep.call)
        assert out.ok, out.message
        runs.append(frames)
    clean, noisy = runs
    k = min(len(clean), len(noisy)) // 2
    assert clean[0].action == noisy[0].action  # the same plan from the same start
    assert max(abs(a - b) for a, b in zip(clean[k].obs.q[:5], noisy[k].obs.q[:5],
                                          strict=True)) > 0.005
    with pytest.raises(ValueError, match="noise"):
        record_dataset(EpisodeFactory(SITE, "pick"), "/nonexistent/x", 1, 0, 50, noise=1.0)


def test_bad_input_on_the_policy_path(tmp_path):
    from robot_agent.drivers.sim import SimDriver
    from robot_agent.policies.act_train import ActTrainConfig, train_act
    from robot_agent.policies.dataset import DemoWriter
    from robot_agent.policies.lerobot_runner import LerobotPolicy

    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "keep.txt").write_text("recorded before")
    with pytest.raises(PolicyError, match="not empty"):
        DemoWriter(tmp_path / "full", 50, "local/full")
    assert (tmp_path / "full" / "keep.txt").read_text() == "recorded before"
    with pytest.raises(PolicyError, match="not a LeRobotDataset"):
        train_act(ActTrainConfig(dataset=tmp_path / "full", out=tmp_path / "o", steps=1))
    with pytest.raises(PolicyError, match="n_action_steps"):
        ActTrainConfig(dataset=tmp_path, out=tmp_path, chunk_size=5, n_action_steps=10,
                       temporal_ensemble_coeff=None)
    with pytest.raises(PolicyError, match="ensembling"):
        ActTrainConfig(dataset=tmp_path, out=tmp_path, n_action_steps=5)
    with pytest.raises(PolicyError, match="no config.json"):
        LerobotPolicy(tmp_path / "full")
    with pytest.raises(ValueError, match="moveto"):
        SimDriver(policies={"moveto": str(tmp_path)})
    with pytest.raises(ValueError, match="mapping"):
        SimDriver(policies=["pick"])
    with pytest.raises(ValueError, match="skill"):
        EpisodeFactory(SITE, "juggle")


@pytest.mark.slow
def test_a_policy_can_leave_out_the_cameras_of_a_dataset(trained):
    """`use_images=False` builds the inputs from lerobot's own feature mapping (0.6's path)."""
    from robot_agent.policies.act_train import ActTrainConfig, _policy_config, load_dataset

    _, _, _, base = trained
    cfg = ActTrainConfig(dataset=base.dataset, out=base.out, use_images=False)
    act = _policy_config(cfg, "cpu", load_dataset(base.dataset).meta)
    assert sorted(act.input_features) == [ENV, STATE]


@pytest.mark.slow
def test_another_lerobot_policy_type_loads_and_runs_the_same_way(trained, tmp_path):
    """A Diffusion policy built and saved by lerobot's own API (not by fleet train act) runs
    closed loop through the same runner: the type comes from its folder."""
    pytest.importorskip("diffusers")
    from lerobot.policies.diffusion.configuration_diffusion import DiffusionConfig
    from lerobot.policies.factory import make_policy, make_pre_post_processors
    from lerobot.utils.feature_utils import dataset_to_policy_features

    from robot_agent.policies.act_train import load_dataset
    from robot_agent.policies.lerobot_runner import LerobotPolicy

    factory, _, _, base = trained
    meta = load_dataset(base.dataset).meta
    feats = dataset_to_policy_features(meta.features)
    cfg = DiffusionConfig(n_obs_steps=1, horizon=16, n_action_steps=8, down_dims=(32, 64),
                          num_inference_steps=2, device="cpu", push_to_hub=False)
    cfg.input_features = {k: f for k, f in feats.items() if k != ACTION}
    cfg.output_features = {ACTION: feats[ACTION]}
    pre, post = make_pre_post_processors(cfg, dataset_stats=meta.stats)
    for part in (make_policy(cfg, ds_meta=meta), pre, post):
        part.save_pretrained(tmp_path / "diffusion")
    policy = LerobotPolicy(tmp_path / "diffusion")
    assert policy.type == "diffusion" and policy.action_dim == 7
    policy.max_steps = 5
    ep = factory.build(7)
    tick0 = ep.world.tick
    out = ep.run_policy(policy)
    assert not out.ok and out.code.value == "grasp_failed"  # untrained: it moves, cannot grasp
    assert ep.world.tick - tick0 >= 5
