"""ACT benchmark: a lerobot ACT policy trained here against the scripted controller it learned
from, on the same randomized seeds (object pose and mass, arm start).

Per skill (pick, place): record demonstrations from the scripted controller (training seeds
1000+, never evaluated on), train ACT (state-only) on CPU, then run the policy and the scripted
controller on evaluation seeds 0..N-1, each in a fresh world in this process; report both
success rates and their ratio (target: >= 0.9), the policy's step latency on CPU (median and
p95 of select_action with its pre/post-processing), and the recording and training times.

    nice -n 10 .venv/bin/python bench/bench_act.py [--skills pick,place] [--seeds 50]
        [--episodes 40] [--steps 1500]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path[:0] = [str(ROOT), str(ROOT / "bench")]

from bench_sim import SITE  # noqa: E402
from rich.progress import track  # noqa: E402

import sim_world  # noqa: E402,F401  (the GL backend before MuJoCo loads)
from fleet_cli.episodes import EpisodeError, EpisodeFactory, record_dataset  # noqa: E402
from protocol.site import Site  # noqa: E402


def bench_skill(skill: str, seeds: int, episodes: int, steps: int, tmp: Path) -> dict:
    from robot_agent.policies.act_train import ActTrainConfig, train_act
    from robot_agent.policies.lerobot_runner import LerobotPolicy

    factory = EpisodeFactory(Site.model_validate(SITE), skill)
    rec = record_dataset(factory, tmp / f"{skill}_demos", episodes, seed=1000, fps=50)
    cfg = ActTrainConfig(dataset=tmp / f"{skill}_demos", out=tmp / f"{skill}_act", steps=steps,
                         batch_size=32, dim_model=128, n_heads=4, dim_feedforward=512,
                         n_encoder_layers=2, eval_fraction=0.1, device="cpu")
    trained = train_act(cfg)
    policy = LerobotPolicy(cfg.out)
    wins = {"policy": 0, "scripted": 0}
    latencies: list[float] = []
    failures: list[str] = []
    for seed in track(range(seeds), description=f"{skill}: policy and scripted"):
        for who in ("policy", "scripted"):
            try:
                ep = factory.build(seed)
            except EpisodeError as exc:  # the set-up (a pick before a place) failed: both lose
                failures.append(f"{seed} setup: {exc}")
                break
            t, tick0 = time.perf_counter(), ep.world.tick
            out = ep.run_policy(policy) if who == "policy" else ep.call()
            if who == "policy":
                latencies.append((time.perf_counter() - t) / max(1, ep.world.tick - tick0))
            wins[who] += out.ok
            if not out.ok and who == "policy":
                failures.append(f"{seed} policy: {out.message[:90]}")
    step_ms = sorted(_latency_samples(policy, factory) * 1000)
    return {"skill": skill, "policy": wins["policy"] / seeds, "scripted": wins["scripted"] / seeds,
            "record_s": rec.seconds, "episodes": rec.kept, "frames": rec.frames,
            "train_s": trained.seconds, "steps": trained.steps,
            "held_out": (trained.eval_loss_before, trained.eval_loss_after),
            "step_ms_median": statistics.median(step_ms),
            "step_ms_p95": step_ms[int(0.95 * (len(step_ms) - 1))],
            "loop_ms": 1000 * statistics.median(latencies) if latencies else 0.0,
            "failures": failures[:5]}


def _latency_samples(policy, factory) -> list[float]:
    """select_action with pre/post-processing, timed alone, over one episode's observations."""
    import numpy as np

    from robot_agent.policies.features import env_vector, state_vector

    ep = factory.build(0)
    obs = ep.world.observe("ro_arm1")
    state = state_vector(obs)
    env = env_vector(obs, ep.skills.desc.arm, ep.target)
    policy.reset()
    out = []
    for _ in range(200):
        policy.act(state, env)
        out.append(policy.last_latency_s)
    return np.asarray(out)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--skills", default="pick,place")
    ap.add_argument("--seeds", type=int, default=50)
    ap.add_argument("--episodes", type=int, default=40)
    ap.add_argument("--steps", type=int, default=1500)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        for skill in args.skills.split(","):
            r = bench_skill(skill, args.seeds, args.episodes, args.steps, Path(tmp))
            ratio = r["policy"] / r["scripted"] if r["scripted"] else 0.0
            print(f"{skill}: ACT {100 * r['policy']:.0f}% vs scripted {100 * r['scripted']:.0f}% "
                  f"over {args.seeds} seeds (ratio {ratio:.2f}, target >= 0.90); "
                  f"{r['episodes']} demos ({r['frames']} frames) recorded in {r['record_s']:.0f} s, "
                  f"{r['steps']} steps trained in {r['train_s']:.0f} s on CPU; held-out L1 "
                  f"{r['held_out'][0]:.3f} -> {r['held_out'][1]:.3f}; policy step "
                  f"{r['step_ms_median']:.2f} ms median, {r['step_ms_p95']:.2f} ms p95 "
                  f"(closed-loop tick incl. physics {r['loop_ms']:.2f} ms)", flush=True)
            for f in r["failures"]:
                print("   ", f)


if __name__ == "__main__":
    main()
