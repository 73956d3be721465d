"""The words of a task that may name the part a gating skill removes ("the cap", "the screw cap",
"Lid's seized"): infer.py reads the skill from them ("twist the cap off": unscrew), where the
part itself is no object of this site.
"""

from __future__ import annotations

from . import lexicon as L
from . import wordnet
from .spans import ClauseView
from .words import PARTICLES, STOP

_ALL_PARTS = frozenset(w for parts in L.PART_WORDS.values() for w in parts)


def named(views: list[ClauseView], said: list[str]) -> set[str]:
    """A noun phrase's first two words: "the cap", "the screw cap" (not the verb "shrink wrap"),
    and not a word that describes the noun after it ("the top box off rack A" is no lid); or a
    sentence's first word before a copula ("Lid's seized": the lid; not "wrap it up")."""
    out = {t for v in views for i, t in enumerate(v.tokens)
           if i and (v.tokens[i - 1] in L.DETERMINERS or (i > 1 and v.tokens[i - 2] in L.DETERMINERS))
           and not _describes_next(v.tokens, i)}
    # (and in a part the discourse reading folded into a topic, so the task's own tokens `said`:
    # "the bottle: the cap is tight")
    # ("Lid on the bolt jar is seized": a sentence's first word before a preposition, too)
    out |= {t for i, t in enumerate(said) if (said[i + 1:i + 2] in (["is"], ["are"]) and (
        not i or said[i - 1] in ".?!,;:" or said[i - 1] in L.DETERMINERS)) or (
        (not i or said[i - 1] in ".?!;:") and said[i + 1:i + 2] and said[i + 1] in ("on", "of", "in"))}
    return out


def _describes_next(toks: list[str], i: int) -> bool:
    nxt = toks[i + 1] if i + 1 < len(toks) else ""
    if not nxt.isalpha() or nxt in _ALL_PARTS or nxt in STOP or nxt in L.PREPS or nxt in PARTICLES or \
            nxt in L.TRANSPORT_VERBS or nxt in L.SKILL_WORDS:  # "its shrink wrap taken off"
        return False
    db = wordnet.default()  # a noun as written ("box"; not "taken" or "prior", a verb and an adjective)
    return db is not None and nxt in db.lemmas(nxt) and not wordnet.knows(nxt, "adj")
