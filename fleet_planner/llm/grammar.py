"""An EBNF grammar (xgrammar's dialect, GBNF-like) of the actions callable now.

`ro_arm.pick(obj_cup)`: each live robot with exactly its skills, each skill with exactly its
arity, each argument from the registered names of its kind; or a signal. Decoding under it
cannot produce an unregistered robot, skill, object or position, or a malformed call; whether
the action is feasible is still the world model's judgement.
"""

from __future__ import annotations

import hashlib

from protocol.actions import END, IMPRACTICAL

from .live import LiveNames

_RULE_OF_KIND = {"position": "pos", "object": "obj", "object_or_none": "objnone", "text": "text"}
SEP_RULE = 'sep ::= "," " "?'
TEXT_RULE = r"text ::= [A-Za-z0-9_#.\-]{1,32}"


def _literal(text: str) -> str:
    # Registered names are [a-z0-9_#.-] only (protocol.names), but escape anyway.
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _alternatives(values: tuple[str, ...]) -> str:
    return " | ".join(_literal(v) for v in values)


def _call(skill: str, kinds: list[str]) -> str:
    args = ' sep '.join(_RULE_OF_KIND.get(k, "text") for k in kinds)
    return f'{_literal(skill + "(")} {args} ")"' if args else _literal(skill + "()")


def action_ebnf(names: LiveNames) -> str:
    """The grammar text; `root` is one action or signal, nothing before or after it."""
    rules = ["signal ::= " + _alternatives(tuple(f"{s}()" for s in (END, *IMPRACTICAL)))]
    roots = ["signal"]
    for i, card in enumerate(names.robots):
        calls = []
        for skill in card.skills:
            params = names.params(skill)
            if params is not None:
                calls.append(_call(skill.name, [k for _, k in params]))
        if calls:
            rules.append(f"robot{i} ::= {_literal(card.name + '.')} ({' | '.join(calls)})")
            roots.append(f"robot{i}")
    if names.positions:
        rules.append("pos ::= " + _alternatives(names.positions))
    if names.objects:
        rules.append("obj ::= " + _alternatives(names.objects))
        rules.append('objnone ::= obj | "none"')
    else:
        rules.append('objnone ::= "none"')
    rules += [SEP_RULE, TEXT_RULE]
    return "\n".join([f"root ::= {' | '.join(roots)}", *rules]) + "\n"


def longest_action(names: LiveNames) -> int:
    """Characters of the longest string the grammar takes: a token budget at least this large
    (every token but the stop token is one character or more) always lets a call complete."""
    longest = max(len(f"{s}()") for s in (END, *IMPRACTICAL))
    for card in names.robots:
        for skill in card.skills:
            params = names.params(skill)
            if params is None:
                continue
            widths = [max(map(len, names.values(k) or ("x" * 32,))) for _, k in params]
            longest = max(longest, len(card.name) + len(skill.name) + 3 + sum(widths) + 2 * len(widths))
    return longest


def grammar_key(ebnf: str) -> str:
    return hashlib.sha256(ebnf.encode()).hexdigest()[:16]
