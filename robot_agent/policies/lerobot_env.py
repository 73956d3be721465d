"""The one place lerobot and torch are imported from (the [policy] extra), offline.

Nothing downloads at run time: the Hugging Face hub and datasets libraries are put in offline
mode before lerobot loads, and a missing extra becomes a PolicyError with the install hint.
"""

from __future__ import annotations

import os

from protocol.errors import FleetError

INSTALL_HINT = "install the policy extra: pip install 'fleet-controller[policy]'"


class PolicyError(FleetError, RuntimeError):
    """A policy or dataset that cannot be used (missing extra, bad folder, wrong features)."""


def offline() -> None:
    for var in ("HF_HUB_OFFLINE", "HF_DATASETS_OFFLINE", "TRANSFORMERS_OFFLINE"):
        os.environ.setdefault(var, "1")
    os.environ.setdefault("HF_HUB_DISABLE_TELEMETRY", "1")


def require() -> None:
    """Import-check torch and lerobot's dataset support, with the install hint."""
    offline()
    try:
        import lerobot.datasets  # noqa: F401
        import lerobot.policies  # noqa: F401
        import torch  # noqa: F401
    except ImportError as exc:
        raise PolicyError(f"lerobot is not available ({exc}); {INSTALL_HINT}") from None


def quiet() -> None:
    """No per-episode progress bars of the datasets library (ours show the progress); lerobot
    turns them back on after some operations, so this is called before each."""
    from datasets.utils.logging import disable_progress_bar

    disable_progress_bar()


def pick_device(device: str) -> str:
    import torch

    if device == "auto":
        return "cuda" if torch.cuda.is_available() else "cpu"
    if device.startswith("cuda") and not torch.cuda.is_available():
        raise PolicyError(f"device {device!r}: no CUDA device here")
    if device != "cpu" and not device.startswith("cuda"):
        raise PolicyError(f"device {device!r}: use auto, cpu or cuda[:N]")
    return device
