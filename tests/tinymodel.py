"""A tiny Llama-architecture model and its tokenizer, built locally into a directory (no downloads).

The tokenizer is a byte-level BPE trained on generated planner text (the system prompt,
descriptions of random fleets, actions), wrapped as a PreTrainedTokenizerFast with a chat
template; the model has random weights. Both are saved with save_pretrained, so they load back
through the real from_pretrained path.
"""

from __future__ import annotations

import random
from contextlib import contextmanager
from pathlib import Path

from protocol.site import RobotCard, Site

SPECIALS = ["<pad>", "<s>", "<|end|>", "<|system|>", "<|user|>", "<|assistant|>"]
CHAT_TEMPLATE = (
    "{{ bos_token }}{% for m in messages %}<|{{ m['role'] }}|>\n{{ m['content'] }}<|end|>\n"
    "{% endfor %}{% if add_generation_prompt %}<|assistant|>\n{% endif %}"
)
KINDS = {"arm": ["pick(name)", "place(position#x)", "wipe(name)"],
         "drone": ["moveto(name, position#x)"], "dog": ["moveto(name, position#x)"],
         "carwitharm": ["moveto(name, position#x)", "pick(name)", "place(position#x)", "unlock(name)"]}
OBJECTS = ["obj_cup", "obj_box", "obj_key", "obj_apple", "obj_remote_control", "obj_towel", "obj_bolt"]


def random_world(rng: random.Random) -> tuple[Site, list[RobotCard]]:
    """A site with 2-3 workspaces and a fleet of 1-4 robots, names varying between calls."""
    n_ws = rng.randint(2, 3)
    counter = 1
    workspaces = []
    for w in range(n_ws):
        k = rng.randint(1, 4)
        workspaces.append({"name": ["ws_ground", "ws_table", "ws_shelf"][w],
                           "positions": [f"position#{counter + i}" for i in range(k)]})
        counter += k
    positions = [p for ws in workspaces for p in ws["positions"]]
    objects = [{"name": n, "position": rng.choice(positions), "weight": rng.choice([20, 80, 400])}
               for n in rng.sample(OBJECTS, rng.randint(0, 3))]
    site = Site.model_validate({"workspaces": workspaces, "objects": objects})
    robots = []
    for kind in rng.sample(sorted(KINDS), rng.randint(1, 4)):
        name = f"ro_{kind}{rng.choice(['', '1', '2'])}"
        robots.append(RobotCard(name=name, kind=kind, skills=KINDS[kind], workload=rng.choice([100, 500]),
                                position=rng.choice(positions)))
    return site, robots


def corpus(n: int = 60, seed: int = 0) -> list[str]:
    from fleet_planner.prompting import describe, system_prompt

    rng = random.Random(seed)
    texts = [system_prompt()]
    for _ in range(n):
        site, robots = random_world(rng)
        texts.append(describe("bring the cup to the table", site, robots))
        for r in robots:
            for s in r.skills:
                texts.append(f"{r.name}.{s.name}({', '.join(OBJECTS)}, position#{rng.randint(1, 9)})")
    return texts


def build_tokenizer(vocab_size: int = 1000):
    from tokenizers import Tokenizer, decoders, models, pre_tokenizers, trainers
    from transformers import PreTrainedTokenizerFast

    tok = Tokenizer(models.BPE())
    tok.pre_tokenizer = pre_tokenizers.ByteLevel(add_prefix_space=False)
    tok.decoder = decoders.ByteLevel()
    trainer = trainers.BpeTrainer(vocab_size=vocab_size, special_tokens=SPECIALS, show_progress=False,
                                  initial_alphabet=pre_tokenizers.ByteLevel.alphabet())
    tok.train_from_iterator(corpus(), trainer=trainer)
    fast = PreTrainedTokenizerFast(tokenizer_object=tok, pad_token="<pad>", bos_token="<s>",
                                   eos_token="<|end|>",
                                   additional_special_tokens=["<|system|>", "<|user|>", "<|assistant|>"])
    fast.chat_template = CHAT_TEMPLATE
    return fast


def build_tiny_model(path: str | Path, *, seed: int = 0, hidden: int = 32, layers: int = 2) -> Path:
    """Save a random tiny LlamaForCausalLM + tokenizer into `path`; returns the path."""
    import torch
    from transformers import LlamaConfig, LlamaForCausalLM

    path = Path(path)
    tokenizer = build_tokenizer()
    config = LlamaConfig(vocab_size=len(tokenizer), hidden_size=hidden, intermediate_size=hidden * 2,
                         num_hidden_layers=layers, num_attention_heads=2, num_key_value_heads=1,
                         max_position_embeddings=4096, bos_token_id=tokenizer.bos_token_id,
                         eos_token_id=tokenizer.eos_token_id, pad_token_id=tokenizer.pad_token_id,
                         tie_word_embeddings=True)
    torch.manual_seed(seed)
    model = LlamaForCausalLM(config)
    model.generation_config.eos_token_id = tokenizer.eos_token_id
    model.generation_config.pad_token_id = tokenizer.pad_token_id
    model.save_pretrained(path)
    tokenizer.save_pretrained(path)
    return path


def tiny_model_dir(tmp_path_factory) -> Path:
    """One tiny model per test session, shared by the test modules that need it."""
    path = tmp_path_factory.getbasetemp() / "tiny-llama"
    if not (path / "config.json").is_file():
        build_tiny_model(path)
    return path


@contextmanager
def one_thread():
    """Tiny tensors run far faster on one thread than on two contended ones (busy CI cores)."""
    import torch

    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(before)
