"""The action grammar: `ro_x.skill(a, b)`, `skill(ro_x, a, b)` and the planning signals.

Both spellings parse into one canonical `Action`. Canonical form (DESIGN.md, RPAS): robot, skill
and arguments lower-cased, spaces and quotes stripped, `none` kept. Parsing never raises anything
but `ParseError`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from .errors import FleetError

END = "endPlanning"
LOA = "LoAError"
LOS = "LoSError"
LOL = "LoLError"
LOO = "LoOError"
SIGNALS: tuple[str, ...] = (END, LOA, LOS, LOL, LOO)
IMPRACTICAL: tuple[str, ...] = (LOA, LOS, LOL, LOO)
_SIGNAL_BY_LOWER = {s.lower(): s for s in SIGNALS}

ROBOT_PREFIX = "ro_"
MAX_ACTION_CHARS = 512

_IDENT = r"[A-Za-z_][A-Za-z0-9_\-]*"
_DOTTED = re.compile(rf"^({_IDENT})\s*\.\s*({_IDENT})\s*\((.*)\)$", re.S)
_CALL = re.compile(rf"^({_IDENT})\s*\((.*)\)$", re.S)
_ARG = re.compile(r"^[A-Za-z0-9_#\-.]+$")
_QUOTES = "\"'`"


class ParseError(FleetError, ValueError):
    """Text that is not an action; the message says what is wrong."""


@dataclass(frozen=True, slots=True)
class Action:
    """One step of a plan, or a signal (then `robot` is None and `args` is empty)."""

    robot: str | None
    skill: str
    args: tuple[str, ...] = ()

    @property
    def is_signal(self) -> bool:
        return self.robot is None and self.skill in SIGNALS

    @property
    def is_impractical(self) -> bool:
        return self.robot is None and self.skill in IMPRACTICAL

    @property
    def is_end(self) -> bool:
        return self.robot is None and self.skill == END

    def canonical(self) -> str:
        """The comparison form: no spaces, lower case (signals keep their spelling)."""
        if self.robot is None:
            return f"{self.skill}()"
        return f"{self.robot}.{self.skill}({','.join(self.args)})"

    def __str__(self) -> str:
        if self.robot is None:
            return f"{self.skill}()"
        return f"{self.robot}.{self.skill}({', '.join(self.args)})"


def signal(name: str) -> Action:
    canon = _SIGNAL_BY_LOWER.get(name.lower().removesuffix("()"))
    if canon is None:
        raise ParseError(f"unknown signal {name!r}; expected one of {', '.join(SIGNALS)}")
    return Action(None, canon, ())


def action(robot: str, skill: str, *args: str) -> Action:
    """Build a canonical action from parts (validated like parsed text)."""
    return parse_action(f"{robot}.{skill}({', '.join(args)})")


def _strip_quotes(text: str) -> str:
    text = text.strip()
    while len(text) >= 2 and text[0] == text[-1] and text[0] in _QUOTES:
        text = text[1:-1].strip()
    return text


def _split_args(body: str, source: str) -> list[str]:
    body = body.strip()
    if not body:
        return []
    args = []
    for i, raw in enumerate(body.split(",")):
        arg = _strip_quotes(raw)
        if not arg:
            raise ParseError(f"argument {i + 1} is empty in {source!r}")
        if not _ARG.match(arg):
            raise ParseError(f"argument {i + 1} ({arg!r}) has characters a name cannot have")
        args.append(arg.lower())
    return args


def parse_action(text: object) -> Action:
    """Parse either action syntax or a signal. Raises ParseError naming the problem."""
    if not isinstance(text, str):
        raise ParseError(f"an action must be text, got {type(text).__name__}")
    if len(text) > MAX_ACTION_CHARS:
        raise ParseError(f"action is {len(text)} characters long (limit {MAX_ACTION_CHARS})")
    src = _strip_quotes(text).rstrip(";").strip()
    if not src:
        raise ParseError("empty action")
    if m := _DOTTED.match(src):
        robot, skill, body = m.group(1).lower(), m.group(2).lower(), m.group(3)
        if not robot.startswith(ROBOT_PREFIX):
            raise ParseError(f"{m.group(1)!r} is not a robot name (robot names start with 'ro_')")
        return Action(robot, skill, tuple(_split_args(body, src)))
    if m := _CALL.match(src):
        name, body = m.group(1), m.group(2)
        if name.lower() in _SIGNAL_BY_LOWER:
            # A signal may carry a reason in its parentheses (LLMs do this); it is not part of
            # the action, so it is dropped here and kept by the caller's raw text.
            return Action(None, _SIGNAL_BY_LOWER[name.lower()], ())
        args = _split_args(body, src)
        if not args or not args[0].startswith(ROBOT_PREFIX):
            raise ParseError(
                f"{src!r} names no robot: write ro_x.{name}(...) or {name}(ro_x, ...)"
            )
        return Action(args[0], name.lower(), tuple(args[1:]))
    raise ParseError(f"{src[:80]!r} is not of the form ro_x.skill(a, b), skill(ro_x, a, b) or a signal")


def format_action(a: Action) -> str:
    """The display form, `ro_x.skill(a, b)`; parse_action(format_action(a)) == a."""
    return str(a)


def canonical(text: str) -> str:
    """Canonical comparison string of an action text (raises ParseError)."""
    return parse_action(text).canonical()
