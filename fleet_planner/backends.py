"""Planner backends and judges by name, imported only when asked for.

A spec is `NAME` or `NAME,key=value,key=value`: NAME is a registered name or `package.module:attr`
(any factory returning a loop.Backend, or a Judge); the options become keyword arguments
(`true`/`false`, integers and decimals are converted, anything else stays text). The option
`label=...` names the planner's row in tables instead of the spec.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from typing import Any

from protocol.errors import FleetError

BACKENDS: dict[str, str] = {
    "symbolic": "fleet_planner.symbolic.backend:SymbolicBackend",
    "openai": "fleet_planner.llm.openai_backend:OpenAIBackend",
    "hf": "fleet_planner.llm.hf_backend:HFBackend",
}
JUDGES: dict[str, str] = {
    "rubric": "fleet_planner.evaluation.judge:RubricJudge",
    "llm": "fleet_planner.llm.judge:LLMJudge",
}


class SpecError(FleetError):
    """A backend or judge spec that names nothing usable."""


@dataclass(frozen=True, slots=True)
class Spec:
    name: str
    options: dict[str, Any] = field(default_factory=dict)
    label: str = ""


def _value(text: str) -> Any:
    low = text.lower()
    if low in ("true", "false"):
        return low == "true"
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def parse_spec(text: str) -> Spec:
    name, *pairs = [p.strip() for p in str(text).split(",")]
    if not name:
        raise SpecError(f"{text!r}: a spec starts with a name, e.g. symbolic or openai,model=m")
    options: dict[str, Any] = {}
    for pair in pairs:
        key, eq, value = pair.partition("=")
        if not eq or not key.strip().isidentifier():
            raise SpecError(f"{text!r}: option {pair!r} is not key=value")
        options[key.strip()] = _value(value.strip())
    label = str(options.pop("label", "")) or str(text)
    return Spec(name, options, label)


def _factory(name: str, table: dict[str, str], what: str) -> Any:
    target = table.get(name, name if ":" in name else "")
    if not target:
        raise SpecError(f"unknown {what} {name!r}; known: {', '.join(table)} (or package.module:attr)")
    module_name, _, attr = target.partition(":")
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise SpecError(f"{what} {name!r} is not available: {exc}") from exc
    try:
        return getattr(module, attr)
    except AttributeError:
        raise SpecError(f"{what} {name!r}: {module_name} has no {attr}") from None


def build(spec: Spec, table: dict[str, str], what: str) -> Any:
    factory = _factory(spec.name, table, what)
    try:
        return factory(**spec.options)
    except FleetError:
        raise
    except (TypeError, ValueError) as exc:
        raise SpecError(f"{what} {spec.label!r}: {exc}") from exc


def create_backend(text: str) -> tuple[str, Any]:
    """(label, backend) for a spec such as `symbolic` or `openai,model=qwen,label=qwen`."""
    spec = parse_spec(text)
    return spec.label, build(spec, BACKENDS, "backend")


def create_judge(text: str) -> Any:
    return build(parse_spec(text), JUDGES, "judge")
