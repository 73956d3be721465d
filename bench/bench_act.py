"""ACT benchmark: a lerobot ACT policy trained here against the scripted controller it learned
from, on the same randomized seeds (object pose and mass, arm start).

Per skill (pick, place): record demonstrations from the scripted controller (training seeds
1000+, never evaluated on), train ACT (state-only, the `fleet train act` defaults) on CPU, then
run the policy and the scripted controller on evaluation seeds 0..N-1, each in a fresh world in
this process; report both success rates and their ratio (target: >= 0.9), the policy's step
latency on CPU (median and p95 of select_action with its pre/post-processing), and the recording
and training times. `--steps 1000,2000` trains on (resuming) and evaluates at each budget: the
training time to a success rate. `--work DIR` keeps the dataset and policies (a rerun reuses the
recorded dataset and resumes the training). `--validate-every N` keeps, of each training run,
the checkpoint with the best closed-loop success on validation seeds 500-529 (never the
evaluation seeds): the evaluation seeds' rate is then that checkpoint's.

    nice -n 10 .venv/bin/python bench/bench_act.py [--skills pick,place] [--seeds 50]
        [--episodes 150] [--steps 1000,2000] [--work DIR] [--validate-every 250]
        [--actions absolute|delta|relative|object|goal] [--seed 0]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "bench")]

from bench_sim import SITE  # noqa: E402
from rich.progress import Progress  # noqa: E402

import sim_world  # noqa: E402,F401  (the GL backend before MuJoCo loads)
from fleet_cli.episodes import EpisodeFactory, record_dataset  # noqa: E402
from fleet_cli.policy_eval import VALIDATION_SEEDS, success_rate, validator  # noqa: E402
from protocol.site import Site  # noqa: E402


def record(factory: EpisodeFactory, folder: Path, episodes: int, noise: float) -> dict:
    """Record the demonstrations once; a rerun with the same work folder reuses them."""
    info = folder.parent / f"{folder.name}.json"
    if info.is_file():
        return json.loads(info.read_text())
    rec = record_dataset(factory, folder, episodes, seed=1000, fps=50, noise=noise)
    factory.noise = 0.0  # evaluation runs the clean scripted controller
    out = {"episodes": rec.kept, "frames": rec.frames, "seconds": rec.seconds,
           "failed": len(rec.failed)}
    info.write_text(json.dumps(out))
    return out


def evaluate(factory: EpisodeFactory, seeds: range, who: str, policy=None) -> dict:
    """Success over the given seeds for the policy or the scripted controller."""
    with Progress(console=None, transient=True) as bar:
        task = bar.add_task(f"{factory.skill}: {who}", total=len(seeds))
        got = success_rate(factory, seeds, policy, lambda: bar.advance(task))
    return {"rate": got.rate, "tick_ms": got.tick_ms, "failures": got.failures}


def bench_skill(skill: str, seeds: int, episodes: int, budgets: list[int], work: Path,
                noise: float, validate_every: int = 0, actions: str = "relative",
                seed: int = 0) -> None:
    from robot_agent.policies.act_train import ActTrainConfig, train_act
    from robot_agent.policies.lerobot_runner import LerobotPolicy

    factory = EpisodeFactory(Site.model_validate(SITE), skill)
    demos = work / f"{skill}_demos"
    rec = record(factory, demos, episodes, noise)
    print(f"{skill}: {rec['episodes']} demos ({rec['frames']} frames, {rec['failed']} failed "
          f"seeds skipped) recorded in {rec['seconds']:.0f} s with {noise} rad of injected "
          f"noise", flush=True)
    scripted = evaluate(factory, range(seeds), "scripted")
    check = validator(factory, VALIDATION_SEEDS, range(1000, 1000 + 2 * episodes + 1))
    train_s = 0.0
    for steps in budgets:
        cfg = ActTrainConfig(dataset=demos, out=work / f"{skill}_act", steps=steps, device="cpu",
                             validate_every=validate_every, actions=actions, seed=seed)
        trained = train_act(cfg, validate=check if validate_every else None)
        train_s += trained.seconds
        if trained.selected_step is not None:
            print(f"{skill}: validation success on seeds {VALIDATION_SEEDS.start}-"
                  f"{VALIDATION_SEEDS.stop - 1} by step: "
                  + ", ".join(f"{s}: {100 * r:.0f}%" for s, r in trained.validation)
                  + f"; kept step {trained.selected_step}", flush=True)
        policy = LerobotPolicy(cfg.out)
        got = evaluate(factory, range(seeds), "ACT", policy)
        step_ms = sorted(_latency_samples(policy, factory))
        ratio = got["rate"] / scripted["rate"] if scripted["rate"] else 0.0
        print(f"{skill}: ACT {100 * got['rate']:.0f}% vs scripted {100 * scripted['rate']:.0f}% "
              f"over {seeds} seeds (ratio {ratio:.2f}, target >= 0.90) after {trained.steps} "
              f"steps (batch {cfg.batch_size}, chunk {cfg.chunk_size}, ensembling "
              f"{cfg.temporal_ensemble_coeff}, {actions} actions, seed {seed}), {train_s:.0f} s of CPU "
              f"training in all; held-out "
              f"L1 {trained.eval_loss_before:.3f} -> {trained.eval_loss_after:.3f}; policy step "
              f"{statistics.median(step_ms):.2f} ms median, "
              f"{step_ms[int(0.95 * (len(step_ms) - 1))]:.2f} ms p95 (closed-loop tick incl. "
              f"physics {got['tick_ms']:.2f} ms)", flush=True)
        for f in got["failures"][:5]:
            print("   ", f)
    for f in scripted["failures"][:3]:
        print("    scripted", f)


def _latency_samples(policy, factory) -> list[float]:
    """select_action with pre/post-processing in ms, timed alone, on one episode's start."""
    from robot_agent.policies.features import env_vector, state_vector

    ep = factory.build(0)
    obs = ep.world.observe("ro_arm1")
    state = state_vector(obs)
    env = env_vector(obs, ep.skills.desc.arm, ep.target)
    policy.reset()
    out = []
    for _ in range(200):
        policy.act(state, env)
        out.append(policy.last_latency_s * 1000)
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--skills", default="pick,place")
    ap.add_argument("--seeds", type=int, default=50)
    ap.add_argument("--episodes", type=int, default=150)
    ap.add_argument("--steps", default="3000", help="training budgets, comma-separated")
    ap.add_argument("--work", type=Path, default=None, help="keep datasets and policies here")
    ap.add_argument("--noise", type=float, default=0.0,
                    help="radians of joint noise injected while recording (DART)")
    ap.add_argument("--validate-every", type=int, default=0,
                    help="keep the checkpoint that validates best (seeds 500-529), every N steps")
    ap.add_argument("--actions", default="relative",
                    choices=["absolute", "delta", "relative", "object", "goal"],
                    help="the policy's action frame (fleet train act --actions)")
    ap.add_argument("--seed", type=int, default=0, help="training seed (the variance between runs)")
    args = ap.parse_args()
    budgets = sorted(int(s) for s in args.steps.split(","))
    with tempfile.TemporaryDirectory() as tmp:
        work = args.work or Path(tmp)
        work.mkdir(parents=True, exist_ok=True)
        for skill in args.skills.split(","):
            bench_skill(skill, args.seeds, args.episodes, budgets, work, args.noise,
                        args.validate_every, args.actions, args.seed)


if __name__ == "__main__":
    main()
