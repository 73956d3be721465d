"""A small learned legged policy by imitation of the trot gait controller (behaviour cloning).

`imitation_pairs` walks the gait controller through a stepping function the caller gives (a
MuJoCo world in tests and benches: robot_agent never imports the simulator), under random
velocity commands, and pairs each observation in the clocked legged_gym layout (locomotion.py,
47 floats) with the gait's action; the executed targets can carry noise so that the data covers
the states a slightly wrong policy drifts into. `train_mlp` fits an MLP (ELU, legged_gym's
actor shape, smaller), `export` writes it as TorchScript (`.pt`) or ONNX (`.onnx`), the files
`LearnedLegs` runs. Needs torch.
"""

from __future__ import annotations

import random
import warnings
from collections.abc import Callable
from pathlib import Path

from protocol.sim import LegSpec, Observation

from .gait import TrotGait
from .locomotion import ACTION_SCALE, CLOCK_OBS_SIZE, legged_observation

Step = Callable[[list[float]], Observation]  # joint targets of one tick -> the next observation


def imitation_pairs(step: Step, obs: Observation, spec: LegSpec, dt: float, ticks: int,
                    rng: random.Random, *, noise: float = 0.0, command_every: int = 75,
                    top_speed: float = 0.35, top_yaw: float = 0.6
                    ) -> tuple[list[list[float]], list[list[float]]]:
    """(observations, actions) of the gait controller walking `ticks` ticks."""
    gait = TrotGait(spec, dt)
    xs, ys, last = [], [], [0.0] * 12
    command = (0.0, 0.0, 0.0)
    for k in range(ticks):
        if k % command_every == 0:
            command = random_command(rng, top_speed, top_yaw)
        targets = gait.act(command, obs)
        xs.append(legged_observation(obs, command, spec, last, gait.phase))
        ys.append(_action(targets, spec))
        executed = [t + rng.gauss(0.0, noise) for t in targets] if noise else targets
        last = _action(executed, spec)
        obs = step(executed)
    return xs, ys


def random_command(rng: random.Random, top_speed: float, top_yaw: float
                   ) -> tuple[float, float, float]:
    """The commands a moveto gives a dog: walking and turning, turning on the spot (its
    arrivals and headings), standing still, a little backing up."""
    kind = rng.random()
    if kind < 0.15:
        return (0.0, 0.0, 0.0)
    if kind < 0.35:
        return (0.0, 0.0, rng.choice((-1, 1)) * rng.uniform(0.2, top_yaw))
    return (rng.uniform(-0.1, top_speed), 0.0, rng.uniform(-top_yaw, top_yaw))


def _action(targets: list[float], spec: LegSpec) -> list[float]:
    return [(t - d) / ACTION_SCALE for t, d in zip(targets, spec.stand, strict=True)]


def train_mlp(xs: list[list[float]], ys: list[list[float]], *, steps: int = 1000,
              hidden: tuple[int, ...] = (128, 128), batch: int = 512, lr: float = 3e-3,
              seed: int = 0):
    """An MLP fitted to the pairs (mean squared error, Adam); returns (module, final loss)."""
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(1)  # a net this small: threads only contend (10x slower on a busy CPU)
    try:
        return _fit(torch, xs, ys, steps, hidden, batch, lr, seed)
    finally:
        torch.set_num_threads(threads)


def _fit(torch, xs, ys, steps, hidden, batch, lr, seed):
    torch.manual_seed(seed)
    sizes = [len(xs[0]), *hidden]
    layers: list[torch.nn.Module] = []
    for a, b in zip(sizes, sizes[1:], strict=False):
        layers += [torch.nn.Linear(a, b), torch.nn.ELU()]
    net = torch.nn.Sequential(*layers, torch.nn.Linear(sizes[-1], len(ys[0])))
    opt = torch.optim.Adam(net.parameters(), lr)
    x, y = torch.tensor(xs), torch.tensor(ys)
    loss = torch.zeros(())
    for _ in range(steps):
        idx = torch.randint(0, len(x), (min(batch, len(x)),))
        loss = torch.nn.functional.mse_loss(net(x[idx]), y[idx])
        opt.zero_grad()
        loss.backward()
        opt.step()
    return net.eval(), float(loss.detach())


def export(net, path: str | Path) -> Path:
    """TorchScript for `.pt`, ONNX for `.onnx` (input `obs`, 47 floats; output 12 actions)."""
    import torch

    path = Path(path)
    example = torch.zeros(1, CLOCK_OBS_SIZE)
    with warnings.catch_warnings():  # torch deprecates jit tracing; exporters still use it
        warnings.simplefilter("ignore")
        if path.suffix == ".onnx":
            torch.onnx.export(net, (example,), str(path), input_names=["obs"],
                              output_names=["actions"], dynamo=False)
        else:
            torch.jit.trace(net, example).save(str(path))
    return path
