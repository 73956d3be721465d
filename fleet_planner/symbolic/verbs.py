"""Which words are verbs, and which action they ask for: the verb lists first (transport verbs,
skill words, the robots' own skill names), then WordNet for a verb no list knows."""

from __future__ import annotations

from . import lexicon as L
from . import wordnet
from .words import ACTION_VERBS, MORE_TRANSPORT


def verb_of(tok: str, skills: set[str]) -> tuple[str | None, str | None]:
    """(verb stem, skill) for a token that is a verb we know, else (None, None)."""
    stem = L.verb_stem(tok)
    for cand in (stem, tok, tok.removesuffix("ing"), tok.removesuffix("s"), tok.removesuffix("ed")):
        if cand in skills:
            return cand, cand
    if stem in L.SKILL_WORDS:
        return stem, L.SKILL_WORDS[stem]
    if stem in L.TRANSPORT_VERBS or stem in MORE_TRANSPORT or tok in MORE_TRANSPORT:
        return stem, None
    for cand in (tok, stem, tok.removesuffix("ing"), tok.removesuffix("e"), tok.removesuffix("s"),
                 tok.removesuffix("ing") + "e"):  # "needs tuning", "needs sterilising"
        if cand in ACTION_VERBS:
            return cand, cand
    return None, None


PLACING = L._w("put place set lay position bring carry transport take throw lift")


def dictionary_verb(tok: str, skills: set[str]) -> tuple[str, str | None]:
    """An imperative verb no list knows, read through WordNet: a kind of a skill ("sponge the
    spill": wipe), a kind of placing ("shelve the magazine": put, a transport), else an action
    of its own that no robot may have (LoSError later)."""
    db = wordnet.default("verb")
    stem = wordnet_base(db, tok)
    kin = wordnet.verb_kin(db, stem, skills | set(L.SKILL_WORDS))
    if kin is not None:
        return kin, kin if kin in skills else L.SKILL_WORDS[kin]
    if wordnet.verb_kin(db, stem, set(PLACING)) is not None:
        return "put", None
    return stem, stem


def wordnet_base(db: wordnet.WordNet | None, tok: str) -> str:
    forms = db.lemmas(tok) if db is not None else []
    return forms[0] if forms else tok


def narrated_past(tok: str) -> bool:
    """A past form that is no base form of its own: "left" (leave), "dropped"; not "put", "need"."""
    db = wordnet.default("verb")
    forms = db.lemmas(tok) if db is not None else []
    return bool(forms) and tok not in forms
