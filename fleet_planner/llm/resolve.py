"""Output resolution: what a language model answered -> one Action, or the reason it is not one.

Accepted: an OpenAI tool call (arguments as a JSON string or an object), a tool call written as
JSON in the text (`<tool_call>{...}</tool_call>`, or a bare `{"name": ..., "arguments": ...}`),
and plain text in either action syntax (`ro_x.skill(a, b)`, `skill(ro_x, a, b)`) or a signal,
possibly wrapped in reasoning, code fences or prose. After any `<think>` block, the first action
following the last "action:" or "answer:" wins, else the first action (a model that lists the
rest of the plan puts the next step first). Names are not checked against the registry here:
that is the validator's job (so its MRED codes classify what the model said).
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from typing import Any

from protocol.actions import SIGNALS, Action, ParseError, parse_action, signal

from .tools import ToolSet

_THINK = re.compile(r"<think>.*?</think>", re.S | re.I)
_TOOL_TAG = re.compile(r"<tool_call>\s*(\{.*?\})\s*</tool_call>", re.S)
_SIG = "|".join(SIGNALS)
_CANDIDATE = re.compile(
    r"ro_[A-Za-z0-9_\-]+\s*\.\s*[A-Za-z_]\w*\s*\([^()\n]*\)"  # ro_x.skill(a, b)
    r"|[A-Za-z_]\w*\s*\(\s*['\"]?ro_[^()\n]*\)"  # skill(ro_x, a, b)
    rf"|\b(?:{_SIG})\s*\([^()\n]*\)",  # a signal, maybe with a reason inside
    re.I,
)
_MARKER = re.compile(r"(?:next\s+action|action|answer)\s*[:=]", re.I)
MAX_TEXT = 20_000


@dataclass(frozen=True, slots=True)
class Resolution:
    action: Action | None
    raw: str  # the answer as text (a tool call is rendered as `name({...})`)
    via: str  # "tool_call", "text_tool_call", "text" or "none"
    error: str | None = None


def _fail(raw: str, via: str, error: str) -> Resolution:
    return Resolution(None, raw, via, error)


def _arguments(raw_args: Any) -> dict[str, Any]:
    if raw_args is None or raw_args == "":
        return {}
    if isinstance(raw_args, str):
        try:
            raw_args = json.loads(raw_args)
        except json.JSONDecodeError as exc:
            raise ValueError(f"the tool call's arguments are not valid JSON ({exc.msg} at "
                             f"column {exc.colno})") from None
    if not isinstance(raw_args, dict):
        raise ValueError(f"the tool call's arguments must be a JSON object, got "
                         f"{type(raw_args).__name__}")
    return raw_args


def resolve_tool_call(name: Any, raw_args: Any, tools: ToolSet, via: str = "tool_call") -> Resolution:
    raw = f"{name}({raw_args if isinstance(raw_args, str) else json.dumps(raw_args)})"
    entry = tools.entries.get(name) if isinstance(name, str) else None
    if entry is None:
        known = ", ".join(list(tools.entries)[:40])
        return _fail(raw, via, f"there is no tool named {name!r}; the tools are: {known}")
    try:
        args = _arguments(raw_args)
    except ValueError as exc:
        return _fail(raw, via, str(exc))
    if entry.robot is None:  # a signal: any reason it gives is kept in raw only
        return Resolution(Action(None, entry.skill), raw, via)
    missing = [p for p in entry.params if p not in args]
    extra = [k for k in args if k not in entry.params]
    if missing or extra:
        what = "; ".join(filter(None, [missing and f"missing argument(s) {', '.join(missing)}",
                                       extra and f"unexpected argument(s) {', '.join(extra)}"]))
        return _fail(raw, via, f"{name}: {what} (it takes {', '.join(entry.params) or 'none'})")
    bad = [p for p in entry.params if not isinstance(args[p], str)]
    if bad:
        return _fail(raw, via, f"{name}: argument(s) {', '.join(bad)} must be strings")
    try:
        action = parse_action(f"{entry.robot}.{entry.skill}({', '.join(args[p] for p in entry.params)})")
    except ParseError as exc:
        return _fail(raw, via, str(exc))
    return Resolution(action, raw, via)


def _json_tool_call(text: str) -> tuple[Any, Any] | None:
    """A tool call some servers leave in the content (Hermes/Qwen tags, or bare JSON)."""
    for blob in [m.group(1) for m in _TOOL_TAG.finditer(text)] or [text.strip()]:
        if not blob.startswith("{"):
            continue
        try:
            data = json.loads(blob)
        except json.JSONDecodeError:
            continue
        if isinstance(data, dict) and isinstance(data.get("name"), str):
            return data["name"], data.get("arguments", data.get("parameters"))
    return None


def answer_text(text: str) -> str:
    """The part of a reply that is the answer: after reasoning, without fences."""
    text = _THINK.sub(" ", text)
    if "</think>" in text:  # an opening tag the server already stripped
        text = text.rsplit("</think>", 1)[1]
    return text.replace("```", " ")


def resolve_text(text: str, tools: ToolSet | None = None) -> Resolution:
    raw = text if isinstance(text, str) else ""
    body = answer_text(raw[:MAX_TEXT])
    if tools is not None and (call := _json_tool_call(body)) is not None:
        return resolve_tool_call(call[0], call[1], tools, via="text_tool_call")
    bare = body.strip().strip("`'\".;: ")
    if bare.lower() in {s.lower() for s in SIGNALS}:
        return Resolution(signal(bare), raw, "text")
    markers = list(_MARKER.finditer(body))
    tail = body[markers[-1].end():] if markers else ""
    first_error = None
    for scope in (tail, body) if tail else (body,):
        for match in _CANDIDATE.finditer(scope):
            try:
                return Resolution(parse_action(match.group(0)), raw, "text")
            except ParseError as exc:
                first_error = first_error or str(exc)
    if first_error:
        return _fail(raw, "text", first_error)
    shown = body.strip()[:80] or "(empty)"
    return _fail(raw, "none", f"no action found in the answer {shown!r}: write one action like "
                              "ro_x.skill(a, b) or a signal like endPlanning()")


def resolve_message(content: str | None, tool_calls: list[tuple[Any, Any]], tools: ToolSet) -> Resolution:
    """A chat message: its first tool call if it has any, else its text."""
    if tool_calls:
        name, args = tool_calls[0]
        return resolve_tool_call(name, args, tools)
    return resolve_text(content or "", tools)
