"""Fixtures shared by the test modules (plain helpers that benches use too live beside: fleetproc,
small_world, sim_site, tinymodel)."""

from __future__ import annotations

import pytest

import sim_world  # noqa: F401  (before any test module imports mujoco: it picks the GL backend)


@pytest.fixture(scope="session")
def tiny_model(tmp_path_factory):
    """The tiny Llama model and tokenizer folder (tests/tinymodel.py), built once a session."""
    from tinymodel import tiny_model_dir

    return tiny_model_dir(tmp_path_factory)


@pytest.fixture(scope="module")
def torch_one_thread():
    """Tiny tensors run far faster on one thread than on two contended ones (busy CI cores)."""
    from tinymodel import one_thread

    with one_thread():
        yield
