"""Objects described instead of named: "the thing I drink my coffee out of", "the gadget that
clips pages together", "something to cut the bread with", "the conical glass thing".

A phrase whose head is a word for any thing ("thing", "gadget", "something") says what the
object is in the words around it: its own describing words and the clause's words after it, up
to a phrase that names a place ("... goes back in the cupboard"), and those of a "the one with ..."
after that ("the round glass thing on the shelf, the one with the narrow neck"). Those words are compared with
each object's definition (WordNet's, after its name: "stapler: a machine that inserts staples
into sheets of paper in order to fasten them together") by the sentence model, and by the
description's own words found in the definition ("drink" / "used for drinking"). The best
object is taken only when it stands clear of the next one, among the physical things (artifacts
for "... to write with": the documents are no pen); else the phrase stays unnamed (LoO:
"the thing to hammer nails with" when no hammer is here). The phrases inside the description
("coffee", "pages") are then no objects of their own. A spill is never a described thing.
"""

from __future__ import annotations

from . import lexicon as L
from . import wordnet
from .clauses import OBJ_MATCH, PLACE_MATCH, Scorer
from .spans import ClauseView, Scored, Span
from .words import GENERIC, is_spill, name_words

# Category words whose several fitting objects the words around them tell apart.
CATEGORY_HEADS = L._w("tool tools device instrument container machine appliance implement utensil "
                      "equipment vessel")
MIN_SIMILARITY = 0.3  # the description resembles the best object's definition this much, or
MIN_MARGIN = 0.05  # shares a word with it; and it beats the next object by this much
WORD_BONUS = 0.1  # per description word that the definition has (two at most)
_STOP = L._w("the a an my your our his her their this that which who i you we it to of for with "
             "out in on at from up off some one any can could would will me thing things")


def resolve(view: ClauseView, scorer: Scorer) -> None:
    """Give a described object phrase of this clause its objects (the chosen one named, at
    OBJ_MATCH or more) and empty the phrases that are part of its description (which ends at
    a span naming a place)."""
    for span in view.spans:
        head = span.words[-1] if span.words else ""
        kinds = [c.name for c in span.objects if c.score >= OBJ_MATCH]
        generic = head in GENERIC and span.obj_score < OBJ_MATCH
        # "the turning tool for screws": which of the tools here the words after it say
        category = head in CATEGORY_HEADS and bool(kinds) and _described_after(view, span)
        if (generic or category) and not span.person:
            words, inside = _description(view, span)
            found, hits = _rank(words, scorer, physical=not category)
            if len(found) > 1 and found[0].score - found[1].score >= MIN_MARGIN and (
                    found[0].score >= MIN_SIMILARITY or hits.get(found[0].name)):
                margin = found[0].score - found[1].score
                span.objects = [Scored(found[0].name, min(0.9, OBJ_MATCH + margin)), *found[1:]]
                for t in inside:
                    t.objects, t.places = [], []
            return


def _described_after(view: ClauseView, span: Span) -> bool:
    toks = view.tokens
    at = next((i for i, t in enumerate(toks) if t == span.words[-1]), len(toks))
    return toks[at + 1:at + 2] in (["for"], ["that"], ["which"], ["to"], ["with"]) or len(span.words) > 1


def _description(view: ClauseView, span: Span) -> tuple[list[str], list[Span]]:
    """The span's words and the clause's tokens after its head, up to a place phrase; and
    the spans that those tokens make."""
    toks = view.tokens
    start = next((i for i, t in enumerate(toks) if t == span.words[-1]), len(toks))
    inside: list[Span] = []
    # a list goes on: "the thing I mix my colours on, and a tube of paint" names two things (not
    # "that round thing that spins, a map of the world,": described again)
    stop = cut = next((i for i in range(start + 1, len(toks)) if toks[i] in ";:" or (
        toks[i] == "," and toks[i + 1:i + 2] in (["and"], ["plus"]))), len(toks))
    for t in view.spans[span.index + 1:]:
        if t.prep is not None and (t.place_score >= PLACE_MATCH or t.person):
            stop = min(cut, _position(toks, t, start))
            break
        if next((i for i in range(start + 1, len(toks)) if t.words and toks[i] == t.words[0]), cut) >= cut:
            break
        inside.append(t)
    # "the round glass thing on the shelf, the one with the narrow neck": described again
    again = next((i + 2 for i in range(stop, len(toks) - 2) if toks[i] == "one"
                  and toks[i + 1] in ("with", "that", "which")), None)
    end = next((k for k in range(again, len(toks)) if toks[k] in ",.;"), len(toks)) if again else 0
    more = toks[again:end] if again else []
    inside += [t for t in view.spans
               if more and t.words and t.words[0] in more and t.place_score < PLACE_MATCH]
    return span.words + toks[start + 1:stop] + more, inside


def _position(toks: list[str], span: Span, after: int) -> int:
    for i in range(after + 1, len(toks)):
        if toks[i] == span.prep and span.words and span.words[0] in toks[i + 1:i + 4]:
            return i
    return len(toks)


def _rank(words: list[str], scorer: Scorer, physical: bool = True
          ) -> tuple[list[Scored], dict[str, int]]:
    """Objects by how well their definitions fit, and how many description words each has;
    only things (artifacts for "... with") unless a category word said what they are."""
    # "something to write with": an instrument, not what is written ("the thing with the holes" has them)
    tool = any(w == "with" and words[i + 1:i + 2] in ([], [","], ["."], [";"]) for i, w in enumerate(words))
    # an object here is a thing in one of its two commonest senses: a palette is first "the range
    # of colour" of a painter, then the board they mix paints on (a tool, in its commonest)
    names = [o for o in scorer.objects if not is_spill(o) and (not physical or wordnet.is_thing(
        scorer.wordnet, name_words(o), made=tool, senses_read=1 if tool else 2))]
    if not names:
        return [], {}
    defs = [scorer.definition(o) for o in names]
    sims = scorer.embedder.similarity([" ".join(words)], defs)[0]
    content = [w for w in words if w not in _STOP and w not in GENERIC and len(w) >= 4]
    out, hits = [], {}
    for name, text, sim in zip(names, defs, sims, strict=True):
        tokens = {t.strip("()\",.;:'`")[:4] for t in text.lower().split()}
        hits[name] = sum(1 for w in content if w[:4] in tokens)
        # a word of the description that is another name of it: "that little block of resin stuff"
        hits[name] += 2 * any(scorer.kin([w], name) >= wordnet.SYNONYM for w in content)
        out.append(Scored(name, float(sim) + WORD_BONUS * min(2, hits[name])))
    return sorted(out, key=lambda c: -c.score), hits
