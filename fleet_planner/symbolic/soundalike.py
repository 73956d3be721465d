"""Names a speech recogniser split into words that sound like them: "down to the farm a sea" is
the pharmacy, "the fume hut" stays itself (one word of it is a name here already).

A sound key keeps a word's consonants as they are said (ph is f, c before e/i/y is s, a final y
is a vowel) and drops its vowels; two to three words that run together into the key of a
site's name, none of them a word of a name here, are that name. Keys of fewer than four sounds
match too much to be trusted.
"""

from __future__ import annotations

import re

_SPELLING = ((r"ph", "f"), (r"ck", "k"), (r"c(?=[eiy])", "s"), (r"[cq]", "k"), (r"x", "ks"),
             (r"z", "s"), (r"ti(?=[oa]n)", "sh"), (r"wh", "w"), (r"gh", ""), (r"^kn", "n"),
             (r"^wr", "r"), (r"dge", "j"),
             (r"y$", ""), (r"(?<!^)[aeiouy]", ""), (r"^[aeiou]", "a"), (r"(.)\1+", r"\1"))
_JOINERS = frozenset({"a", "an", "the", "of"})  # inside a run only: "farm a sea"
_PRONOUNS = frozenset({"her", "him", "me", "it", "them", "us", "you", "i"})  # "print her the list"
_MIN_SOUNDS = 4


def sound_key(word: str) -> str:
    key = re.sub(r"[^a-z]", "", word.lower())
    for pattern, repl in _SPELLING:
        key = re.sub(pattern, repl, key)
    return key


def heard(toks: list[str], names: dict[str, list[str]], keep: frozenset[str]) -> list[str]:
    """`toks` with each run of two or three words that sounds like one of `names` (its key to
    the name's words) replaced by the name's words; runs holding a word of `keep` (a word of a
    name here, a function word, a verb the planner knows: "this bag can tear" is no counter)
    are kept, but for an article or "of" inside the run."""
    keys = {k: words for k, words in names.items() if len(k) >= _MIN_SOUNDS}
    out, i = [], 0
    while i < len(toks):
        for n in (3, 2):
            run = toks[i:i + n]
            if len(run) < n or run[0] in _JOINERS or run[-1] in _JOINERS or any(
                    not w.isalpha() or w in _PRONOUNS or (w in keep and w not in _JOINERS) for w in run):
                continue
            words = keys.get(sound_key("".join(run)))
            if words:
                out += words
                i += n
                break
        else:
            out.append(toks[i])
            i += 1
    return out
