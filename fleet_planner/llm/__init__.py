"""Language-model planners: an OpenAI-compatible HTTP backend and a local transformers backend,
both constrained to the names registered now (the LLM judge and LoRA fine-tuning that build on
them live in fleet_lab).

Modules: client (HTTP, retries, usage), live (the names of one step), tools (tool schemas with
enums), grammar (the xgrammar EBNF of the callable actions), resolve (answer -> Action),
openai_backend, hf_backend. Heavy libraries (httpx, torch, transformers,
xgrammar, peft) load only in the modules that use them, never from this package's import.

Against a served model (vLLM, Ollama, llama.cpp, a hosted API):

    export FLEET_LLM_BASE_URL=http://127.0.0.1:8000/v1 FLEET_LLM_MODEL=NAME  # OPENAI_API_KEY if needed
    fleet eval run DATA.jsonl --backend openai --judge llm --teacher-forced --retries 2

or name everything in the spec: `--backend openai,base_url=URL,model=NAME,strict=false`.
A local model or a `fleet train sft` adapter: `--backend hf,model_dir=DIR,device=cuda`.
"""
