"""The `hf` backend: a causal LM from a local directory (transformers), decoding constrained by
xgrammar to the actions callable now.

`model_dir` is a saved model (config + weights + tokenizer, e.g. a MultiPlan+ fine-tune) or a
LoRA adapter saved by `fleet train sft` (adapter_config.json: its base model is loaded, then the
adapter). Nothing is downloaded: from_pretrained runs with local_files_only. The prompt goes
through the tokenizer's chat template. At each proposal the grammar is rebuilt from the robots
alive now (compiled grammars are cached by their text), so only registered robots, skills,
objects and positions, with valid signatures, can be generated. `propose_batch` decodes many
contexts at once (each with its own grammar) for evaluation.
"""

from __future__ import annotations

import time
from collections import OrderedDict
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..loop import Environment, Mission, PlanningContext, Proposal
from ..prompting import chat_messages, describe_context, system_prompt
from .client import LLMConfigError
from .grammar import action_ebnf, grammar_key, longest_action
from .live import LiveNames
from .resolve import resolve_text

GRAMMAR_CACHE = 64


def _device(device: str) -> str:
    import torch

    if device == "auto":
        return "cuda" if torch.cuda.is_available() else "cpu"
    return device


def load_model(model_dir: str | Path, *, device: str = "cpu", dtype: str = "auto",
               base_model: str | Path | None = None) -> tuple[Any, Any]:
    """(model, tokenizer) from a local model or LoRA-adapter directory."""
    import torch
    from transformers import AutoModelForCausalLM, AutoTokenizer

    path = Path(model_dir)
    if not path.is_dir():
        raise LLMConfigError(f"no model directory {path}")
    torch_dtype = dtype if dtype == "auto" else getattr(torch, dtype)
    adapter = (path / "adapter_config.json").is_file()
    base = Path(base_model) if base_model else (_adapter_base(path) if adapter else path)
    has_tokenizer = any((path / f).is_file() for f in ("tokenizer.json", "tokenizer_config.json"))
    tokenizer = AutoTokenizer.from_pretrained(path if has_tokenizer else base, local_files_only=True)
    model = AutoModelForCausalLM.from_pretrained(base, local_files_only=True, dtype=torch_dtype)
    if adapter:
        from peft import PeftModel

        model = PeftModel.from_pretrained(model, path, local_files_only=True)
    model.to(_device(device)).eval()
    return model, tokenizer


def _adapter_base(path: Path) -> Path:
    from peft import PeftConfig

    base = PeftConfig.from_pretrained(path).base_model_name_or_path
    if not base or not Path(base).is_dir():
        raise LLMConfigError(f"the adapter in {path} was trained on {base!r}, which is not a local "
                             "directory here: pass base_model")
    return Path(base)


def has_template(tokenizer: Any) -> bool:
    return bool(getattr(tokenizer, "chat_template", None))


def render_prompt(tokenizer: Any, messages: list[dict[str, str]]) -> str:
    """The prompt text through the chat template, ready for the answer (without a template: the
    turns in plain text; tokenize it with the tokenizer's special tokens then)."""
    from jinja2 import TemplateError

    if not has_template(tokenizer):
        return "\n\n".join(m["content"] for m in messages) + "\n\nNext action: "
    try:
        return tokenizer.apply_chat_template(messages, tokenize=False, add_generation_prompt=True)
    except TemplateError:  # a template that refuses a system turn: fold it into the user turn
        merged = [{"role": "user", "content": "\n\n".join(m["content"] for m in messages)}]
        return tokenizer.apply_chat_template(merged, tokenize=False, add_generation_prompt=True)


class HFBackend:
    name = "hf"

    def __init__(self, model_dir: str | Path | None = None, device: str = "cpu", *,
                 dtype: str = "auto", base_model: str | Path | None = None, constrained: bool = True,
                 max_new_tokens: int = 48, temperature: float = 0.0, system: str | None = None,
                 model: Any = None, tokenizer: Any = None) -> None:
        if model is None or tokenizer is None:
            if model_dir is None:
                raise LLMConfigError("the hf backend needs model_dir (a local model directory)")
            model, tokenizer = load_model(model_dir, device=device, dtype=dtype, base_model=base_model)
        self.model, self.tokenizer = model, tokenizer
        self.tokenizer.padding_side = "left"  # generation continues on the right
        if self.tokenizer.pad_token_id is None:
            self.tokenizer.pad_token = self.tokenizer.eos_token
        self.constrained = constrained
        self.max_new_tokens = max_new_tokens
        self.temperature = temperature
        self.system = system if system is not None else system_prompt()
        self._stop_ids = self._stop_token_ids()
        self._compiler: Any = None
        self._grammars: OrderedDict[str, Any] = OrderedDict()

    # --- Backend ---------------------------------------------------------------------------
    def start(self, mission: Mission, env: Environment) -> None:
        """Nothing to ground: the model reads the mission in each description."""

    def propose(self, ctx: PlanningContext) -> Proposal:
        return self.propose_batch([ctx])[0]

    def propose_batch(self, contexts: Sequence[PlanningContext]) -> list[Proposal]:
        prompts = [chat_messages(describe_context(c), self.system) for c in contexts]
        names = [LiveNames.from_env(c.env) for c in contexts]
        grammars = [action_ebnf(n) if self.constrained else None for n in names]
        budget = self.max_new_tokens
        if self.constrained:  # never cut a constrained call short
            budget = max(budget, 1 + max(longest_action(n) for n in names))
        t0 = time.perf_counter()
        outputs = self.generate(prompts, grammars, max_new_tokens=budget)
        batch_ms = (time.perf_counter() - t0) * 1e3
        proposals = []
        for (text, prompt_n, completion_n), grammar in zip(outputs, grammars, strict=True):
            res = resolve_text(text)
            meta = {"backend": self.name, "raw": text[:4096], "via": res.via,
                    "tokens": {"prompt": prompt_n, "completion": completion_n,
                               "total": prompt_n + completion_n},
                    "latency_ms": round(batch_ms / len(contexts), 2), "batch_size": len(contexts),
                    "batch_ms": round(batch_ms, 2), "constrained": grammar is not None}
            if grammar is not None:
                meta["grammar"] = grammar_key(grammar)
            if res.error:
                meta["resolve_error"] = res.error
            proposals.append(Proposal(text, res.action, meta))
        return proposals

    # --- generation ------------------------------------------------------------------------
    def render(self, messages: list[dict[str, str]]) -> str:
        return render_prompt(self.tokenizer, messages)

    def generate(self, prompts: list[list[dict[str, str]]], grammars: Sequence[str | None], *,
                 max_new_tokens: int | None = None) -> list[tuple[str, int, int]]:
        """(text, prompt tokens, completion tokens) per prompt; a grammar of None is free."""
        import torch
        from transformers import LogitsProcessorList

        texts = [self.render(p) for p in prompts]
        special = not has_template(self.tokenizer)
        enc = self.tokenizer(texts, return_tensors="pt", padding=True, add_special_tokens=special)
        enc = {k: v.to(self.model.device) for k, v in enc.items()}
        processors = LogitsProcessorList()
        if any(g is not None for g in grammars):
            processors.append(self._processor(grammars))
        sampling = ({"do_sample": True, "temperature": self.temperature} if self.temperature > 0
                    else {"do_sample": False})
        with torch.no_grad():
            out = self.model.generate(**enc, max_new_tokens=max_new_tokens or self.max_new_tokens,
                                      logits_processor=processors, eos_token_id=self._stop_ids,
                                      pad_token_id=self.tokenizer.pad_token_id, **sampling)
        new = out[:, enc["input_ids"].shape[1]:]
        prompt_lens = enc["attention_mask"].sum(dim=1).tolist()
        return [self._decode(row, int(n)) for row, n in zip(new.tolist(), prompt_lens, strict=True)]

    def _decode(self, row: list[int], prompt_n: int) -> tuple[str, int, int]:
        stop = set(self._stop_ids) | {self.tokenizer.pad_token_id}
        n = next((i for i, t in enumerate(row) if t in stop), len(row))
        return self.tokenizer.decode(row[:n], skip_special_tokens=True), prompt_n, n

    def _stop_token_ids(self) -> list[int]:
        ids = self.model.generation_config.eos_token_id
        ids = list(ids) if isinstance(ids, list | tuple) else [ids] if ids is not None else []
        if self.tokenizer.eos_token_id is not None:
            ids.append(self.tokenizer.eos_token_id)
        return sorted(set(ids))

    def _processor(self, grammars: Sequence[str | None]) -> Any:
        import xgrammar as xgr
        from xgrammar.contrib.hf import LogitsProcessor

        if self._compiler is None:
            info = xgr.TokenizerInfo.from_huggingface(
                self.tokenizer, vocab_size=self.model.config.get_text_config().vocab_size,
                stop_token_ids=self._stop_ids)
            self._compiler = xgr.GrammarCompiler(info)
            self._free = self._compiler.compile_grammar(xgr.Grammar.from_regex(r"[^\n]{0,200}"))
        return LogitsProcessor([self._compiled(g) if g is not None else self._free for g in grammars])

    def _compiled(self, ebnf: str) -> Any:
        key = grammar_key(ebnf)
        if key in self._grammars:
            self._grammars.move_to_end(key)
            return self._grammars[key]
        import xgrammar as xgr

        compiled = self._compiler.compile_grammar(xgr.Grammar.from_ebnf(ebnf))
        self._grammars[key] = compiled
        if len(self._grammars) > GRAMMAR_CACHE:
            self._grammars.popitem(last=False)
        return compiled
