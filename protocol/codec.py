"""The one msgpack codec: a versioned envelope around a pydantic model.

Envelope: {"v": VERSION, "t": <message type name>, "d": <model fields>}. `decode` raises
DecodeError naming the field and the reason for anything wrong; nothing else escapes.
"""

from __future__ import annotations

from typing import TypeVar

import msgpack
from pydantic import BaseModel, ValidationError

from . import messages as M
from . import site as S
from .errors import FleetError

VERSION = 1
DEFAULT_MAX_BYTES = 1 << 20  # 1 MiB: larger than any honest message, small enough to refuse floods

_TYPES: dict[str, type[BaseModel]] = {
    cls.__name__: cls
    for cls in (
        S.Site, S.RobotCard, M.RobotState, M.ToolCall, M.SkillResult, M.Cancel, M.Ack,
        M.MissionRequest, M.MissionAccepted, M.MissionEvent, M.MissionStatus, M.StatusQuery,
        M.ErrorReply, M.PlannerInfo, M.BeliefSnapshot, M.Answer,
    )
}

T = TypeVar("T", bound=BaseModel)


class DecodeError(FleetError, ValueError):
    """Bytes that are not a valid message. `field` is where it went wrong ('' for the whole)."""

    def __init__(self, field: str, reason: str) -> None:
        self.field = field
        self.reason = reason
        super().__init__(f"{field or 'payload'}: {reason}")


def register(cls: type[BaseModel]) -> type[BaseModel]:
    """Make another wire model (a sim message, say) known to the codec."""
    _TYPES[cls.__name__] = cls
    return cls


def encode(model: BaseModel) -> bytes:
    name = type(model).__name__
    if _TYPES.get(name) is not type(model):
        raise TypeError(f"{name} is not a registered wire model")
    return msgpack.packb({"v": VERSION, "t": name, "d": model.model_dump(mode="json")})


def decode[T: BaseModel](data: bytes | bytearray | memoryview, expected: type[T] | tuple[type[T], ...],
           *, max_bytes: int = DEFAULT_MAX_BYTES) -> T:
    """Decode an envelope holding one of the expected types."""
    allowed = expected if isinstance(expected, tuple) else (expected,)
    envelope = _unpack(data, max_bytes)
    name = envelope["t"]
    cls = next((c for c in allowed if c.__name__ == name), None)
    if cls is None:
        names = ", ".join(c.__name__ for c in allowed)
        raise DecodeError("t", f"got message type {name!r}, expected {names}")
    try:
        return cls.model_validate(envelope["d"])
    except ValidationError as exc:
        err = exc.errors()[0]
        field = ".".join(str(p) for p in err["loc"])
        extra = f" (+{exc.error_count() - 1} more)" if exc.error_count() > 1 else ""
        raise DecodeError(f"d.{field}" if field else "d", err["msg"] + extra) from None


def peek_type(data: bytes, *, max_bytes: int = DEFAULT_MAX_BYTES) -> str:
    """The message type name of an envelope, checked like decode does."""
    return _unpack(data, max_bytes)["t"]


def _unpack(data: object, max_bytes: int) -> dict:
    if not isinstance(data, bytes | bytearray | memoryview):
        raise DecodeError("", f"expected bytes, got {type(data).__name__}")
    if len(data) > max_bytes:
        raise DecodeError("", f"payload of {len(data)} bytes is over the {max_bytes}-byte limit")
    if len(data) == 0:
        raise DecodeError("", "empty payload")
    try:
        envelope = msgpack.unpackb(bytes(data), raw=False, strict_map_key=True)
    except (msgpack.ExtraData, msgpack.FormatError, msgpack.StackError, ValueError,
            TypeError, UnicodeDecodeError) as exc:
        raise DecodeError("", f"not msgpack: {type(exc).__name__}: {exc}"[:200]) from None
    except Exception as exc:  # msgpack raises a few undocumented types on garbage
        raise DecodeError("", f"not msgpack: {type(exc).__name__}"[:200]) from None
    if not isinstance(envelope, dict):
        raise DecodeError("", f"envelope must be a map, got {type(envelope).__name__}")
    missing = [k for k in ("v", "t", "d") if k not in envelope]
    if missing:
        raise DecodeError(missing[0], "missing from the envelope")
    if type(envelope["v"]) is not int:
        raise DecodeError("v", "version must be an integer")
    if envelope["v"] != VERSION:
        raise DecodeError("v", f"unsupported version {envelope['v']} (this build speaks {VERSION})")
    if not isinstance(envelope["t"], str):
        raise DecodeError("t", "message type must be text")
    if not isinstance(envelope["d"], dict):
        raise DecodeError("d", f"message body must be a map, got {type(envelope['d']).__name__}")
    return envelope
