"""Language-model planners: an OpenAI-compatible HTTP backend and a local transformers backend,
both constrained to the names registered now, plus the LLM judge and LoRA fine-tuning.

Heavy libraries (httpx, torch, transformers, xgrammar, peft) load only in the modules that use
them, never from this package's import.
"""
