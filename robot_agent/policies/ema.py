"""An exponential moving average of a policy's weights (`fleet train act --ema 0.999`).

The closed-loop behaviour of a behaviour-cloned policy swings from one checkpoint to the next;
the running average of the weights over the last ~1/(1-decay) steps is the usual remedy
(diffusion policy trains with one). `applied` swaps the average in for a save or an evaluation
and the raw weights back for training; `state` / `load` carry it in the resumable checkpoint.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager, nullcontext


class Ema:
    def __init__(self, model, decay: float) -> None:
        self.model, self.decay = model, decay
        self.shadow = {k: v.detach().clone() for k, v in model.state_dict().items()}
        self.updates = 0

    def update(self) -> None:
        import torch

        self.updates += 1
        # a short warm-up: the first steps' weights are not averaged in for long
        d = min(self.decay, (1 + self.updates) / (10 + self.updates))
        with torch.no_grad():
            for k, v in self.model.state_dict().items():
                if v.dtype.is_floating_point:
                    self.shadow[k].mul_(d).add_(v.detach(), alpha=1 - d)
                else:
                    self.shadow[k].copy_(v)

    @contextmanager
    def applied(self) -> Iterator[None]:
        raw = {k: v.detach().clone() for k, v in self.model.state_dict().items()}
        self.model.load_state_dict(self.shadow)
        try:
            yield
        finally:
            self.model.load_state_dict(raw)

    def state(self) -> dict:
        return {"shadow": self.shadow, "updates": self.updates}

    def load(self, state: dict) -> None:
        self.shadow = {k: v.clone() for k, v in state["shadow"].items()}
        self.updates = int(state["updates"])


def averaged(ema: Ema | None):
    """A context with the averaged weights in place (nothing to do without an average)."""
    return ema.applied() if ema is not None else nullcontext()
