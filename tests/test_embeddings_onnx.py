"""The packaged MiniLM through ONNX Runtime: converted once on first use, the same vectors as the
torch embedder, and a cold `fleet plan` that never imports torch, transformers, scipy or
unified-planning's engines."""

from __future__ import annotations

import json
import logging
import os
import subprocess
import sys
from pathlib import Path
from unittest import mock

import numpy as np
import pytest
from fleetproc import Fleet, child_env

from fleet_planner.symbolic.embeddings import MiniLMEmbedder, default_embedder, minilm_installed
from fleet_planner.symbolic.minilm_onnx import OnnxMiniLMEmbedder, cache_path, onnx_installed

ROOT = Path(__file__).resolve().parent.parent
pytestmark = pytest.mark.skipif(not (onnx_installed() and minilm_installed()),
                                reason="the [planning] extra is not installed")

SENTENCES = [
    "bring the red cup to the artist",
    "The printer has run out of paper, there is a ream in the cupboard.",
    "ws_bed",
    "I need the empty jar",
    "could someone bring my cup over? it's on the corner of the desk " * 8,  # past 64 tokens
]


class _Lines(logging.Handler):
    def __init__(self) -> None:
        super().__init__(logging.WARNING)
        self.lines: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.lines.append(record.getMessage())


@pytest.fixture(scope="module")
def converted(tmp_path_factory):
    """A cache dir in which the first use converted the model (the real export, ~15 s)."""
    cache = tmp_path_factory.mktemp("fleet-cache")
    lines = _Lines()
    logger = logging.getLogger("fleet_planner.symbolic.minilm_onnx")
    logger.addHandler(lines)
    try:
        with mock.patch.dict(os.environ, {"FLEET_CACHE_DIR": str(cache)}):
            embedder = OnnxMiniLMEmbedder()
            vectors = embedder.encode(SENTENCES)
            path = cache_path()
    finally:
        logger.removeHandler(lines)
    return cache, path, embedder, vectors, lines.lines


@pytest.mark.slow
def test_first_use_converts_into_the_cache_and_says_so(converted):
    cache, path, _, _, lines = converted
    assert path.parent == cache / "minilm-onnx" and path.is_file()
    assert path.name.startswith("all-MiniLM-L6-v2-") and path.suffix == ".onnx"
    assert not list(path.parent.glob("*.part"))  # the export was renamed into place
    assert any("converting the packaged MiniLM to ONNX" in line and str(path) in line
               for line in lines)


@pytest.mark.slow
def test_onnx_vectors_match_the_torch_embedder(converted):
    _, path, embedder, vectors, _ = converted
    torch_minilm = MiniLMEmbedder()
    reference = np.array(torch_minilm.similarity(SENTENCES, SENTENCES))
    ours = np.array(embedder.similarity(SENTENCES, SENTENCES))
    assert np.abs(ours - reference).max() < 1e-3
    torch_vectors = np.stack([torch_minilm._cache[s].numpy() for s in SENTENCES])
    cosine = (vectors * torch_vectors).sum(1)  # both unit vectors
    assert cosine.min() > 0.999, cosine
    assert np.allclose(np.linalg.norm(vectors, axis=1), 1.0, atol=1e-5)
    # a second embedder loads the cached graph: no second conversion, same vectors
    again = OnnxMiniLMEmbedder(model_file=path).encode(SENTENCES[:2])
    assert np.allclose(again, vectors[:2], atol=1e-6)


def test_cache_location_follows_the_environment(tmp_path):
    with mock.patch.dict(os.environ, {"XDG_CACHE_HOME": str(tmp_path)}):
        os.environ.pop("FLEET_CACHE_DIR", None)
        assert cache_path().parent == tmp_path / "fleet" / "minilm-onnx"
    with mock.patch.dict(os.environ, {"FLEET_CACHE_DIR": str(tmp_path / "x")}):
        assert cache_path().parent == tmp_path / "x" / "minilm-onnx"


def test_the_planner_picks_the_onnx_embedder():
    assert isinstance(default_embedder(), OnnxMiniLMEmbedder)


@pytest.mark.slow
def test_cold_fleet_plan_imports_neither_torch_nor_transformers_nor_up_engines(converted):
    cache = converted[0]
    probe = ("import atexit, runpy, sys\n"
             "atexit.register(lambda: print('IMPORTED', sorted(m for m in ('torch', 'transformers',"
             " 'scipy', 'unified_planning.engines')"
             " if m in sys.modules), file=sys.stderr))\n"
             "sys.argv = ['fleet', 'plan', '--record', 'fleet_lab/data/human/dev.jsonl:2', '--json']\n"
             "runpy.run_module('fleet_cli', run_name='__main__')\n")
    env = {**os.environ, "FLEET_CACHE_DIR": str(cache)}
    done = subprocess.run([sys.executable, "-c", probe], cwd=ROOT, env=env, capture_output=True,
                          text=True, timeout=120, check=False)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "IMPORTED []" in done.stderr, done.stderr[-2000:]
    assert json.loads(done.stdout)["grounding"]["embedder"] == "all-MiniLM-L6-v2"


@pytest.mark.slow
def test_a_planner_service_converts_during_its_warm_up_before_it_says_ready(tmp_path):
    cache = tmp_path / "empty-cache"
    with Fleet(tmp_path) as fleet:
        fleet.router()
        proc = fleet.spawn("planner", "planner", "--site", "office", "--connect", fleet.endpoint,
                           "--namespace", fleet.namespace, env=child_env(FLEET_CACHE_DIR=str(cache)),
                           ready_check=lambda: bool(fleet.ready_now("planner")))
        proc.ready(timeout=120)
        converted = list((cache / "minilm-onnx").glob("all-MiniLM-L6-v2-*.onnx"))
        assert converted, proc.log()  # there before the readiness token, not after
        assert "converting the packaged MiniLM to ONNX" in proc.log()


@pytest.mark.slow
def test_a_damaged_cache_file_is_converted_again(tmp_path, converted, caplog):
    with mock.patch.dict(os.environ, {"FLEET_CACHE_DIR": str(tmp_path)}):
        path = cache_path()
        path.parent.mkdir(parents=True)
        path.write_bytes(b"not an onnx graph")  # e.g. a disk that filled up under another tool
        with caplog.at_level(logging.WARNING, logger="fleet_planner.symbolic.minilm_onnx"):
            vectors = OnnxMiniLMEmbedder().encode(SENTENCES[:2])
    assert any("does not load" in r.getMessage() for r in caplog.records)
    assert np.allclose(vectors, converted[3][:2], atol=1e-6) and path.stat().st_size > 1_000_000


def test_without_onnxruntime_the_torch_embedder_is_the_fallback(monkeypatch):
    import fleet_planner.symbolic.embeddings as embeddings

    monkeypatch.setattr(embeddings, "_default", None)
    with mock.patch.dict(sys.modules, {"onnxruntime": None}):  # as if it were not installed
        assert not onnx_installed()
        assert isinstance(default_embedder(), MiniLMEmbedder)
    monkeypatch.setattr(embeddings, "_default", None)
