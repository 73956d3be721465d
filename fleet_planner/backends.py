"""Planner backends by name, imported only when asked for.

A spec is `NAME` or `NAME,key=value,key=value`: NAME is a registered name or, on a local command
line only, `package.module:attr` (any factory returning a loop.Backend; fleet_lab's judges take
the same specs); the options become keyword arguments (`true`/`false`, integers and decimals are
converted, anything else stays text). The option `label=...` names the planner's row in tables
instead of the spec.

Specs are written by the person who starts a command, never taken from the bus: the planner
service builds only the specs its operator allowed at start, and a mission picks one by label.

Each registered backend has a typed config (a pydantic model registered by name with
`BackendConfig.register_subclass(name, "module:Factory")`): its options are validated when the
spec is read (a planner refuses a bad one at start, in one line naming the option), and
`backend_schema(name)` is the JSON schema of its options.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, ClassVar, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from protocol.errors import FleetError

BACKENDS: dict[str, str] = {}  # name -> "module:Factory", filled by register_subclass


class BackendConfig(BaseModel):
    """The options of one registered backend (the `key=value` part of its spec)."""

    model_config = ConfigDict(extra="forbid", frozen=True, coerce_numbers_to_str=True)
    registry: ClassVar[dict[str, type[BackendConfig]]] = {}

    @classmethod
    def register_subclass(cls, name: str, factory: str
                          ) -> Callable[[type[BackendConfig]], type[BackendConfig]]:
        def register(sub: type[BackendConfig]) -> type[BackendConfig]:
            cls.registry[name] = sub
            BACKENDS[name] = factory
            return sub
        return register


@BackendConfig.register_subclass("symbolic", "fleet_planner.symbolic.backend:SymbolicBackend")
class SymbolicOptions(BackendConfig):
    engine: str = Field(default="fast-downward-opt", description="planner engine")
    timeout_s: float = Field(default=5.0, gt=0, le=3600, description="per planner call")
    embedder: Literal["lexical"] | None = Field(default=None, description="lexical: no MiniLM")


@BackendConfig.register_subclass("llm+p", "fleet_planner.llm.llmp:LLMPBackend")
class LLMPOptions(SymbolicOptions):
    base_url: str | None = None
    model: str | None = None
    api_key_env: str = "OPENAI_API_KEY"
    max_retries: int = Field(default=2, ge=0, le=100)


@BackendConfig.register_subclass("openai", "fleet_planner.llm.openai_backend:OpenAIBackend")
class OpenAIOptions(BackendConfig):
    base_url: str | None = None
    model: str | None = None
    api_key_env: str = "OPENAI_API_KEY"
    mode: Literal["tools", "text"] = "tools"
    strict: bool = True
    tool_choice: str | None = "required"
    temperature: float | None = Field(default=0.0, ge=0, le=2)
    max_tokens: int | None = Field(default=512, ge=1, le=1_000_000)
    timeout_s: float = Field(default=60.0, gt=0, le=3600)
    max_retries: int = Field(default=4, ge=0, le=100)
    backoff_s: float = Field(default=0.5, ge=0, le=600)
    resolve_retries: int = Field(default=1, ge=0, le=20)
    system: str | None = None


@BackendConfig.register_subclass("hf", "fleet_planner.llm.hf_backend:HFBackend")
class HFOptions(BackendConfig):
    model_dir: str | None = Field(default=None, description="a local model directory")
    device: str = "cpu"
    dtype: str = "auto"
    base_model: str | None = None
    constrained: bool = True
    max_new_tokens: int = Field(default=48, ge=1, le=100_000)
    temperature: float = Field(default=0.0, ge=0, le=5)
    system: str | None = None


def backend_schema(name: str) -> dict[str, Any]:
    return BackendConfig.registry[name].model_json_schema()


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


def checked_options(spec: Spec, table: dict[str, str], what: str) -> dict[str, Any]:
    """The spec's options, validated by its backend's registered config when it has one."""
    config = BackendConfig.registry.get(spec.name) if table is BACKENDS else None
    if config is None:
        return spec.options
    try:
        valid = config.model_validate(spec.options)
    except ValidationError as exc:
        err = exc.errors()[0]
        where = ".".join(str(p) for p in err["loc"])
        raise SpecError(f"{what} {spec.label!r}: {where}: {err['msg']}") from None
    return {k: getattr(valid, k) for k in sorted(valid.model_fields_set)}


def build(spec: Spec, table: dict[str, str], what: str, allow_import: bool = False) -> Any:
    options = checked_options(spec, table, what)
    factory = _factory(spec.name, table, what, allow_import)
    try:
        return factory(**options)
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
        checked_options(spec, BACKENDS, "backend")  # a bad option stops the planner's start
        name = spec.label if spec.label != str(text) else spec.name
        table.setdefault(name, spec)
    return table

