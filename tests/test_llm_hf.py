"""The hf backend on a tiny random Llama built locally: constrained decoding names only what is
registered now, in well-formed calls, whatever the weights."""

import random

import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("transformers")
pytest.importorskip("xgrammar")

from tinymodel import random_world  # noqa: E402

from fleet_planner.backends import create_backend  # noqa: E402
from fleet_planner.llm.hf_backend import HFBackend  # noqa: E402
from fleet_planner.loop import (  # noqa: E402
    Environment,
    InProcessExecutor,
    Mission,
    PlanningContext,
    PlanningLoop,
)
from fleet_planner.world import Code, WorldState  # noqa: E402

NAMING = {Code.UE_ROBOT, Code.UE_SKILL, Code.UE_OBJ, Code.UE_POS, Code.SE}


pytestmark = pytest.mark.usefixtures("torch_one_thread")


@pytest.fixture(scope="module")
def model_dir(tiny_model):
    return tiny_model


@pytest.fixture(scope="module")
def backend(model_dir):
    return HFBackend(model_dir, device="cpu", temperature=1.0, max_new_tokens=40)


def contexts(n, seed):
    rng = random.Random(seed)
    out = []
    for _ in range(n):
        site, robots = random_world(rng)
        state = WorldState.build(site, robots)
        out.append(PlanningContext(Mission("bring every object to the ground"),
                                   Environment(site, robots, state), [], []))
    return out


def test_loads_through_from_pretrained(backend, model_dir):
    assert type(backend.model).__name__ == "LlamaForCausalLM"
    assert backend.tokenizer.chat_template and (model_dir / "model.safetensors").is_file()
    label, built = create_backend(f"hf,model_dir={model_dir},max_new_tokens=8")
    assert label.startswith("hf,") and built.max_new_tokens == 8


def test_100_constrained_generations_name_only_registered_things(backend):
    torch.manual_seed(0)
    ctxs = contexts(100, seed=1)
    proposals = [p for i in range(0, 100, 25) for p in backend.propose_batch(ctxs[i:i + 25])]
    malformed = [p.raw for p in proposals if p.action is None]
    unregistered = [(p.raw, v.code) for c, p in zip(ctxs, proposals, strict=True) if p.action
                    and (v := c.env.state.check(p.action)).code in NAMING]
    assert malformed == [] and unregistered == []
    actions = [p.action for p in proposals if not p.action.is_signal]
    assert len(actions) >= 10  # the grammar leaves the model real choices, not only signals
    assert len({a.robot for a in actions}) >= 5
    meta = proposals[0].meta
    assert meta["constrained"] and meta["batch_size"] == 25 and meta["tokens"]["completion"] > 0


def test_a_small_token_budget_cannot_cut_a_call_short(model_dir):
    short = HFBackend(model_dir, temperature=1.0, max_new_tokens=1)
    torch.manual_seed(1)
    ctxs = contexts(10, seed=3)
    proposals = short.propose_batch(ctxs)
    assert all(p.action is not None for p in proposals)
    assert all(c.env.state.check(p.action).code not in NAMING for c, p in zip(ctxs, proposals, strict=True))


def test_without_the_grammar_the_same_model_writes_garbage(model_dir):
    free = HFBackend(model_dir, constrained=False, temperature=1.0, max_new_tokens=24)
    torch.manual_seed(0)
    ctxs = contexts(10, seed=2)
    proposals = free.propose_batch(ctxs)
    bad = [p for c, p in zip(ctxs, proposals, strict=True)
           if p.action is None or c.env.state.check(p.action).code in NAMING]
    assert len(bad) >= 5  # what the constrained test rules out does happen


class Recording:
    """Delegates to the real backend; keeps who was alive at each proposal and what came back."""

    def __init__(self, inner):
        self.inner, self.name, self.seen = inner, inner.name, []

    def start(self, mission, env):
        self.inner.start(mission, env)

    def propose(self, ctx):
        proposal = self.inner.propose(ctx)
        self.seen.append(({c.name for c in ctx.env.robots}, proposal))
        return proposal


def test_the_loop_runs_on_the_hf_backend_as_the_fleet_changes(backend):
    rng = random.Random(7)
    site, fleet = random_world(rng)
    while len(fleet) < 2:
        site, fleet = random_world(rng)
    calls = []

    def alive():  # the last robot leaves after a few calls, in the middle of a mission
        calls.append(1)
        return fleet if len(calls) <= 4 else fleet[:-1]

    recording = Recording(backend)
    loop = PlanningLoop(recording, InProcessExecutor(), site, alive, max_retries=3)
    torch.manual_seed(3)
    records = []

    def after_departure():
        return [r for names, p in recording.seen if not p.action.is_signal
                and (r := p.action.robot) and fleet[-1].name not in names]

    while len(records) < 40 and len(after_departure()) < 2:  # random weights: many signals
        records.append(loop.run(Mission("bring every object to the ground", max_steps=4)))
    codes = [a.code for r in records for s in r.steps for a in s.attempts]
    assert codes and not {"parse", *NAMING} & set(codes)
    robots = [(names, p.action.robot) for names, p in recording.seen if not p.action.is_signal]
    assert robots and all(robot in names for names, robot in robots)
    assert len(after_departure()) >= 2  # the grammar followed the fleet as it changed
