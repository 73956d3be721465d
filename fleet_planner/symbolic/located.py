"""A thing that no name here matches, but that the task says stands at a place: one of the
objects there ("the scope out of storage", "the handset for talking to control, it's in the
hall", "the flathead is hanging on the tool wall").

Goal inference asks this (rereading.py) only when it found no goal at all and no phrase named a
thing absent here: "the scissors from the cupboard" stays missing, not the stapler there (on
the dev parts such absent things outnumber the nicknames, and the sentence model cannot tell
them apart). The place must be said as where the thing is now: after a source preposition
("from", "out of", "off"), or after "in", "on", "at" in a clause that moves nothing ("it's in the
hall", "that big terracotta thing on the potting bench would do"). Of the objects standing
there, not named by the task themselves, the one the unnamed phrases resemble most is taken when
it stands clear of the next one there (a place holding one such object gives it when the
resemblance reaches MIN_SCORE). Else the task names nothing here (LoOError). What is taken is a
guess: its confidence is low, so a mission asks the operator (the absent reading offered too).
A thing listed beside one named surely, and most like that one, is absent (`listed_absent`).
"""

from __future__ import annotations

from dataclasses import dataclass

from protocol import names as N

from ..world import WorldState
from . import lexicon as L
from . import wordnet
from .clauses import OBJ_MATCH, PLACE_MATCH
from .feasibility import too_heavy_to_move
from .spans import ClauseView, Scored, Span
from .words import AT_PREPS, GENERIC, SOURCE_PREPS, is_spill, name_words

SOURCE_SURE = 0.8  # the place phrase names the workspace at least this well
MIN_SCORE = 0.2  # the phrase resembles the object taken at least this much
MIN_MARGIN = 0.08  # and the next object at that place this much less


@dataclass(frozen=True, slots=True)
class Found:
    obj: str
    score: float
    source: str  # the workspace the task says it stands at
    phrase: str  # the words that named nothing ("" where no phrase was found)
    others: list[Scored]  # the other objects there, best first


def sources(views: list[ClauseView]) -> list[str]:
    """Workspaces the task names as where something is now, in order."""
    out: list[str] = []
    for v in views:
        moving = v.verb is not None and not v.statement
        for s in v.spans:
            if s.person or s.place_score < SOURCE_SURE or N.is_user(s.places[0].name):
                continue
            if s.prep in SOURCE_PREPS or (not moving and (s.prep in AT_PREPS or s.prep is None)):
                out.append(s.places[0].name)
    return list(dict.fromkeys(out))


def unnamed(views: list[ClauseView]) -> list[Span]:
    """Phrases that may name the thing but name nothing here."""
    return [s for v in views for s in v.spans if s.prep in (None, "for", "of") and not s.person
            and s.obj_score < OBJ_MATCH and s.place_score < PLACE_MATCH and s.objects]


_ARTICLES = L._w("the a an my your our his her their some")


def after_article(tokens: list[str]) -> set[str]:
    """The words right after an article or a possessive: where a noun phrase opens."""
    return {t for i, t in enumerate(tokens[1:]) if tokens[i] in _ARTICLES}


def absent_phrase(views: list[ClauseView], tokens: list[str]) -> Span | None:
    """The first phrase naming nothing here that opens after an article and ends in a noun:
    what a reason calls missing ("pass me the jack"; not "you know what I need")."""
    led = after_article(tokens)
    return next((s for s in unnamed(views) if s.words[0] in led and wordnet.knows(s.words[-1])), None)


def listed_absent(view: ClauseView, named: list[Span]) -> Span | None:
    """"bring me the stapler and the scissors": a thing listed right after an object named
    surely, that names nothing here: the object it resembles most is the one named beside it,
    so it is another thing (resembling an object not named, "the violin and the bough", it may
    be that one misnamed). Without it the mission would bring the stapler alone and say it did
    what was asked."""
    sure = {s.index: s.objects[0].name for s in named if s.prep is None and s.obj_score >= 0.9}
    for s in view.spans:
        if s in named or s.prep is not None or s.person or not s.objects or \
                sure.get(s.index - 1) != s.objects[0].name or \
                s.obj_score >= OBJ_MATCH or s.place_score >= PLACE_MATCH or s.words[-1] in GENERIC:
            continue
        at = next((k for k, t in enumerate(view.tokens) if t == s.words[0]), 0)
        while at > 0 and view.tokens[at - 1] in _ARTICLES:
            at -= 1
        if at and view.tokens[at - 1] == "and" and wordnet.knows(s.words[-1]) and \
                wordnet.is_thing(wordnet.default(), s.words[-1:]):
            return s
    return None


def find(views: list[ClauseView], state: WorldState, task_words: set[str]) -> Found | None:
    places = sources(views)
    phrases = unnamed(views)
    for ws in places:
        there = [o for o in state.objects if state.workspace_of(state.where(o)) == ws
                 and not is_spill(o) and not too_heavy_to_move(state, o)
                 and not set(name_words(o)) <= task_words]
        if not there:
            continue
        scored = sorted((Scored(o, max((c.score for p in phrases for c in p.objects if c.name == o),
                                       default=0.0)) for o in there), key=lambda c: -c.score)
        best, nxt = scored[0], scored[1].score if len(scored) > 1 else 0.0
        if best.score >= MIN_SCORE and best.score - nxt >= MIN_MARGIN:
            phrase = max(phrases, key=lambda p: next((c.score for c in p.objects if c.name == best.name), 0))
            return Found(best.name, best.score, ws, " ".join(phrase.words) if phrases else "", scored[1:])
    return None
