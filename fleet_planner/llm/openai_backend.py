"""The `openai` backend: any OpenAI-compatible chat-completions server proposes the next action.

Each propose() rebuilds the tools from the robots alive now (enums of registered names, strict
schemas and tool_choice where the server takes them; a server that answers 400 to those is asked
again without them, once, and remembered). The reply is resolved from a tool call or plain text;
an answer that resolves to no action is sent back to the model with the reason, at most
`resolve_retries` times, before the loop's own validation feedback takes over. Token counts,
latency and the raw answer of every call go into Proposal.meta.

mode="text" offers no tools (servers or models without tool calling): the answer is read from
the text, in either action syntax.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from ..loop import Environment, Mission, PlanningContext, Proposal
from ..prompting import chat_messages, describe_context, system_prompt
from .client import ChatClient, ChatResult, ClientConfig, LLMHTTPError
from .live import LiveNames
from .resolve import Resolution, resolve_message
from .tools import ToolSet, build_tools

MODES = ("tools", "text")


@dataclass
class CallStats:
    calls: int = 0
    prompt_tokens: int = 0
    completion_tokens: int = 0
    latency_ms: float = 0.0
    per_call: list[dict[str, Any]] = field(default_factory=list)

    def add(self, result: ChatResult) -> None:
        self.calls += 1
        self.prompt_tokens += result.usage.prompt_tokens or 0
        self.completion_tokens += result.usage.completion_tokens or 0
        self.latency_ms += result.latency_ms
        self.per_call.append({"latency_ms": round(result.latency_ms, 2), "tries": result.tries,
                              "prompt_tokens": result.usage.prompt_tokens,
                              "completion_tokens": result.usage.completion_tokens,
                              "finish_reason": result.finish_reason, "waited_s": result.waited_s})


class OpenAIBackend:
    name = "openai"

    def __init__(self, base_url: str | None = None, model: str | None = None,
                 api_key_env: str = "OPENAI_API_KEY", *, mode: str = "tools", strict: bool = True,
                 tool_choice: str | None = "required", temperature: float | None = 0.0,
                 max_tokens: int | None = 512, timeout_s: float = 60.0, max_retries: int = 4,
                 backoff_s: float = 0.5, resolve_retries: int = 1, system: str | None = None,
                 extra_body: dict[str, Any] | None = None, client: ChatClient | None = None) -> None:
        if mode not in MODES:
            raise ValueError(f"mode must be one of {', '.join(MODES)}, got {mode!r}")
        self.client = client or ChatClient(ClientConfig(base_url, model, api_key_env, timeout_s,
                                                        max_retries, backoff_s))
        self.mode = mode
        self.strict = strict
        self.tool_choice = tool_choice or None  # "" (tool_choice= in a spec): leave it out
        # A negative temperature or a max_tokens of 0 leaves the field out (models that refuse it).
        self.params = {"temperature": temperature if temperature is None or temperature >= 0 else None,
                       "max_tokens": max_tokens or None, **(extra_body or {})}
        self.resolve_retries = max(0, resolve_retries)
        self.system = system if system is not None else system_prompt()
        self.degraded = False  # the server refused strict/tool_choice once: stop sending them

    def close(self) -> None:
        self.client.close()

    def start(self, mission: Mission, env: Environment) -> None:
        """Nothing to ground: the model reads the mission in each description."""

    def propose(self, ctx: PlanningContext) -> Proposal:
        tools = build_tools(LiveNames.from_env(ctx.env), strict=self.strict and not self.degraded)
        messages = chat_messages(describe_context(ctx), self.system)
        stats = CallStats()
        resolution = self._ask(messages, tools, stats)
        errors = []
        for _ in range(self.resolve_retries):
            if resolution.action is not None:
                break
            errors.append(resolution.error)
            messages += [{"role": "assistant", "content": resolution.raw or "(empty)"},
                         {"role": "user", "content": f"That answer could not be read: "
                          f"{resolution.error}. Answer again with exactly one action or signal."}]
            resolution = self._ask(messages, tools, stats)
        return Proposal(resolution.raw, resolution.action, self._meta(resolution, stats, errors))

    def _ask(self, messages: list[dict[str, Any]], tools: ToolSet, stats: CallStats) -> Resolution:
        result = self._chat(messages, tools)
        stats.add(result)
        return resolve_message(result.message.text(), result.message.calls(), tools)

    def _chat(self, messages: list[dict[str, Any]], tools: ToolSet) -> ChatResult:
        if self.mode == "text":
            return self.client.chat(messages, **self.params)
        picky = self.strict or self.tool_choice is not None
        try:
            return self.client.chat(messages, tools=tools.tools, **self._tool_params(), **self.params)
        except LLMHTTPError as exc:
            if exc.status not in (400, 422) or not picky or self.degraded:
                raise
            self.degraded = True  # e.g. llama.cpp without strict, old vLLM without "required"
            plain = build_tools_plain(tools)
            return self.client.chat(messages, tools=plain, **self.params)

    def _tool_params(self) -> dict[str, Any]:
        if self.degraded:
            return {}
        return {"tool_choice": self.tool_choice}

    def _meta(self, resolution: Resolution, stats: CallStats, errors: list[str | None]) -> dict[str, Any]:
        meta: dict[str, Any] = {
            "backend": self.name, "model": self.client.model, "via": resolution.via,
            "raw": resolution.raw[:4096], "calls": stats.calls,
            "tokens": {"prompt": stats.prompt_tokens, "completion": stats.completion_tokens,
                       "total": stats.prompt_tokens + stats.completion_tokens},
            "latency_ms": round(stats.latency_ms, 2), "per_call": stats.per_call,
            "degraded": self.degraded,
        }
        if resolution.error:
            meta["resolve_error"] = resolution.error
        if errors:
            meta["earlier_resolve_errors"] = errors
        return meta


def build_tools_plain(tools: ToolSet) -> list[dict[str, Any]]:
    """The same tools without `strict` (the enums stay: every server reads those)."""
    out = []
    for tool in tools.tools:
        function = {k: v for k, v in tool["function"].items() if k != "strict"}
        out.append({"type": "function", "function": function})
    return out
