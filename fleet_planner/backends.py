"""Planner backends by name, imported only when asked for.

A spec is `NAME` or `NAME,key=value,key=value`: NAME is a registered name or, on a local command
line only, `package.module:attr` (any factory returning a loop.Backend; fleet_lab's judges take
the same specs); the options become keyword arguments (`true`/`false`, integers and decimals are
converted, anything else stays text). The option `label=...` names the planner's row in tables
instead of the spec.

Specs are written by the person who starts a command, never taken from the bus: the planner
service builds only the specs its operator allowed at start, and a mission picks one by label.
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


def _factory(name: str, table: dict[str, str], what: str, allow_import: bool) -> Any:
    target = table.get(name, name if allow_import and ":" in name else "")
    if not target:
        raise SpecError(f"unknown {what} {name!r}; known: {', '.join(table)}")
    module_name, _, attr = target.partition(":")
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise SpecError(f"{what} {name!r} is not available: {exc}") from exc
    try:
        return getattr(module, attr)
    except AttributeError:
        raise SpecError(f"{what} {name!r}: {module_name} has no {attr}") from None


def build(spec: Spec, table: dict[str, str], what: str, allow_import: bool = False) -> Any:
    factory = _factory(spec.name, table, what, allow_import)
    try:
        return factory(**spec.options)
    except FleetError:
        raise
    except (TypeError, ValueError) as exc:
        raise SpecError(f"{what} {spec.label!r}: {exc}") from exc


def create_backend(text: str, *, allow_import: bool = False) -> tuple[str, Any]:
    """(label, backend) for a spec such as `symbolic` or `openai,model=qwen,label=qwen`.
    `allow_import` (a local command line's own spec only) also takes `package.module:attr`."""
    spec = parse_spec(text)
    return spec.label, build(spec, BACKENDS, "backend", allow_import)


def create_backend_from(spec: Spec) -> Any:
    """A backend from a spec the operator allowed (see allowed_specs); registered names only."""
    return build(spec, BACKENDS, "backend")


def allowed_specs(texts: list[str]) -> dict[str, Spec]:
    """The operator's backend specs by the name a mission may ask for: the label when one was
    given, else the backend's name (`openai`), first one wins; only registered backends."""
    table: dict[str, Spec] = {}
    for text in texts:
        spec = parse_spec(text)
        if spec.name not in BACKENDS:
            raise SpecError(f"unknown backend {spec.name!r}; known: {', '.join(BACKENDS)}")
        name = spec.label if spec.label != str(text) else spec.name
        table.setdefault(name, spec)
    return table

