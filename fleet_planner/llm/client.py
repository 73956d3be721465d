"""A small client of the OpenAI chat-completions protocol (vLLM, Ollama, llama.cpp, hosted APIs).

POST {base_url}/chat/completions with httpx. Retries with exponential backoff (and the server's
Retry-After, when it gives one) on 429, 5xx, timeouts and refused connections; other HTTP errors
fail at once. Every reply is validated into `ChatResult` at this boundary: a reply that is not a
chat completion raises LLMProtocolError naming what was wrong.

Errors, all FleetError subclasses:
  LLMError            the root
  ├─ LLMConfigError   no base URL or model
  ├─ LLMHTTPError     an HTTP error status (after retries, for the retryable ones)
  ├─ LLMTimeout       no answer within the timeout, on every try
  ├─ LLMConnectionError  the server could not be reached, on every try
  └─ LLMProtocolError the body is not a chat completion
"""

from __future__ import annotations

import json
import os
import random
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import httpx
from pydantic import BaseModel, ConfigDict, ValidationError

from protocol.errors import FleetError

BASE_URL_ENV = ("FLEET_LLM_BASE_URL", "OPENAI_BASE_URL")
MODEL_ENV = ("FLEET_LLM_MODEL", "OPENAI_MODEL")


class LLMError(FleetError):
    """A language-model server did not give a usable answer."""


class LLMConfigError(LLMError):
    pass


class LLMHTTPError(LLMError):
    def __init__(self, status: int, message: str, body: str = "") -> None:
        self.status = status
        self.body = body
        super().__init__(message)


class LLMTimeout(LLMError):
    pass


class LLMConnectionError(LLMError):
    pass


class LLMProtocolError(LLMError):
    pass


# --- the reply, validated -------------------------------------------------------------------
class _Lenient(BaseModel):
    model_config = ConfigDict(extra="allow")


class FunctionCall(_Lenient):
    name: str
    arguments: str | dict[str, Any] | None = None


class ToolCallItem(_Lenient):
    id: str | None = None
    type: str | None = "function"
    function: FunctionCall


class Message(_Lenient):
    role: str = "assistant"
    content: str | list[dict[str, Any]] | None = None
    tool_calls: list[ToolCallItem] | None = None
    reasoning_content: str | None = None

    def text(self) -> str:
        if isinstance(self.content, list):  # content parts: keep the text ones
            return "".join(str(p.get("text", "")) for p in self.content if isinstance(p, dict))
        return self.content or ""

    def calls(self) -> list[tuple[str, Any]]:
        return [(c.function.name, c.function.arguments) for c in self.tool_calls or []]


class Choice(_Lenient):
    message: Message
    finish_reason: str | None = None


class Usage(_Lenient):
    prompt_tokens: int | None = None
    completion_tokens: int | None = None
    total_tokens: int | None = None


class ChatCompletion(_Lenient):
    model: str | None = None
    choices: list[Choice]
    usage: Usage | None = None


@dataclass(slots=True)
class ChatResult:
    message: Message
    finish_reason: str | None
    usage: Usage
    latency_ms: float  # of the try that answered
    tries: int
    model: str | None
    waited_s: float = 0.0  # backoff slept before the answer


# --- the client -----------------------------------------------------------------------------
@dataclass
class ClientConfig:
    base_url: str | None = None
    model: str | None = None
    api_key_env: str = "OPENAI_API_KEY"
    timeout_s: float = 60.0
    max_retries: int = 4
    backoff_s: float = 0.5
    max_backoff_s: float = 30.0
    headers: dict[str, str] = field(default_factory=dict)

    def resolved(self) -> ClientConfig:
        """Fill base URL and model from the environment; raise LLMConfigError if still missing."""
        base = self.base_url or _first_env(BASE_URL_ENV)
        model = self.model or _first_env(MODEL_ENV)
        if not base:
            raise LLMConfigError(f"no server URL: pass base_url or set {BASE_URL_ENV[0]} "
                                 "(e.g. http://127.0.0.1:8000/v1)")
        if not base.startswith(("http://", "https://")):
            raise LLMConfigError(f"base URL {base!r} must start with http:// or https://")
        if not model:
            raise LLMConfigError(f"no model name: pass model or set {MODEL_ENV[0]}")
        if self.max_retries < 0 or self.timeout_s <= 0:
            raise LLMConfigError("max_retries must be >= 0 and timeout_s > 0")
        return ClientConfig(base.rstrip("/"), model, self.api_key_env, self.timeout_s,
                            self.max_retries, self.backoff_s, self.max_backoff_s, dict(self.headers))


def _first_env(names: tuple[str, ...]) -> str | None:
    return next((os.environ[n] for n in names if os.environ.get(n)), None)


class ChatClient:
    """Use as a context manager, or call close()."""

    def __init__(self, config: ClientConfig, *, transport: httpx.BaseTransport | None = None,
                 sleep: Callable[[float], None] = time.sleep) -> None:
        self.config = config.resolved()
        self._sleep = sleep
        headers = {"Content-Type": "application/json", **self.config.headers}
        key = os.environ.get(self.config.api_key_env) if self.config.api_key_env else None
        if key:
            headers["Authorization"] = f"Bearer {key}"
        self._http = httpx.Client(base_url=self.config.base_url, headers=headers,
                                  timeout=self.config.timeout_s, transport=transport)

    def __enter__(self) -> ChatClient:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        self._http.close()

    @property
    def model(self) -> str:
        return self.config.model  # type: ignore[return-value]

    def chat(self, messages: list[dict[str, Any]], **params: Any) -> ChatResult:
        """One chat completion; params go into the request body as given (tools, tool_choice,
        temperature, max_tokens, ...), None values left out."""
        body = {"model": self.model, "messages": messages,
                **{k: v for k, v in params.items() if v is not None}}
        waited = 0.0
        for attempt in range(self.config.max_retries + 1):
            t0 = time.perf_counter()
            try:
                response = self._http.post("/chat/completions", json=body)
            except httpx.TimeoutException as exc:
                error: LLMError = LLMTimeout(f"no answer from {self.config.base_url} within "
                                             f"{self.config.timeout_s:g} s ({type(exc).__name__})")
                retry_after = None
            except httpx.TransportError as exc:
                error = LLMConnectionError(f"cannot reach {self.config.base_url}: {exc}")
                retry_after = None
            else:
                latency_ms = (time.perf_counter() - t0) * 1e3
                if response.status_code < 400:
                    return self._result(response, latency_ms, attempt + 1, waited)
                error = self._http_error(response)
                if not retryable(response.status_code):
                    raise error
                retry_after = _retry_after(response)
            if attempt == self.config.max_retries:
                raise error
            delay = self._delay(attempt, retry_after)
            waited += delay
            self._sleep(delay)
        raise AssertionError("unreachable")

    def _delay(self, attempt: int, retry_after: float | None) -> float:
        if retry_after is not None:
            return min(retry_after, self.config.max_backoff_s)
        base = self.config.backoff_s * 2 ** attempt
        return min(base * random.uniform(0.5, 1.0), self.config.max_backoff_s)  # jitter

    def _http_error(self, response: httpx.Response) -> LLMHTTPError:
        text = response.text[:2000]
        detail = text
        try:
            err = response.json().get("error")
            detail = err.get("message", text) if isinstance(err, dict) else (err or text)
        except (ValueError, AttributeError):
            pass
        hint = f" (is ${self.config.api_key_env} set?)" if response.status_code in (401, 403) else ""
        return LLMHTTPError(response.status_code, f"{response.status_code} from "
                            f"{self.config.base_url}/chat/completions: {str(detail)[:500]}{hint}", text)

    def _result(self, response: httpx.Response, latency_ms: float, tries: int,
                waited: float) -> ChatResult:
        try:
            data = response.json()
        except (json.JSONDecodeError, UnicodeDecodeError):
            raise LLMProtocolError(f"the server's reply is not JSON: {response.text[:120]!r}") from None
        try:
            completion = ChatCompletion.model_validate(data)
        except ValidationError as exc:
            err = exc.errors()[0]
            where = ".".join(str(p) for p in err["loc"]) or "reply"
            raise LLMProtocolError(f"the reply is not a chat completion: {where}: {err['msg']}") from None
        if not completion.choices:
            raise LLMProtocolError("the reply has no choices")
        choice = completion.choices[0]
        return ChatResult(choice.message, choice.finish_reason, completion.usage or Usage(),
                          latency_ms, tries, completion.model, waited)


def retryable(status: int) -> bool:
    """Too many requests, a request timeout, or a server error other than 'not implemented'."""
    return status in (408, 429) or (status >= 500 and status != 501)


def _retry_after(response: httpx.Response) -> float | None:
    value = response.headers.get("retry-after")
    try:
        return max(0.0, float(value)) if value is not None else None
    except ValueError:
        return None  # an HTTP date: fall back to our own backoff
