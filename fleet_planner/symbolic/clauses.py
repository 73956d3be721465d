"""Task text to clause views with scored spans, for goal inference (infer.py): the tokens
(typo-corrected against this site's words), their clauses (what was said after "told that" is
a clause of its own), each clause's view (spans.clause_view), and the Scorer that ranks each
span's objects and workspaces (lexical evidence, else the sentence model, whichever is higher).
"""

from __future__ import annotations

import re

from protocol import names as N

from ..world import WorldState
from . import glosses, rewrites, soundalike, wordnet
from . import lexicon as L
from .embeddings import Embedder
from .parse import SEQUENCE, SUBORDINATORS, split_clauses
from .spans import ClauseView, Scored, Span, clause_view
from .words import (
    ACTION_VERBS,
    CATEGORIES,
    NEED_WORDS,
    PERSON_WORDS,
    STOP,
    correct,
    lexical,
    name_words,
)

OBJ_MATCH = 0.6  # an object span names an object at or above this score
PLACE_MATCH = 0.55  # a place span names a workspace at or above this score
# A definition "stands clear" at this similarity and margin over the next one (calibrated on the
# development batches: no absent object's phrase reached both there); it then names the object.
DEFINED_MIN, DEFINED_MARGIN, DEFINED_SCORE = 0.38, 0.12, 0.62
# A phrase no dictionary has names the closest name at this similarity and margin (calibrated on
# the development batches: no absent object's phrase there reached both); scored just above
# OBJ_MATCH, so it is taken with a low confidence.
RESEMBLED_MIN, RESEMBLED_MARGIN, RESEMBLED_SCORE = 0.35, 0.10, 0.61
# An open compound ("memory stick": its head is a dictionary noun) needs more (calibrated on the
# development batches: "piece of chalk" for the marker, an absent thing, stays below), and a head
# that does not already point at that name (generated data: "gift bag" for the book pack).
COMPOUND_MIN, COMPOUND_MARGIN = 0.44, 0.12
# A gloss's meaning must name the object outright (the name itself or a WordNet relation),
# not merely resemble it: "scissors" read as shears is no stapler.
GLOSSED_MATCH = 0.75
OTHER_KIND_SCORE = 0.5  # another kind of the thing the phrase says: below every match


class Scorer:
    def __init__(self, state: WorldState, embedder: Embedder) -> None:
        self.state = state
        self.embedder = embedder
        self.objects = list(state.objects)
        self.spaces = [w.name for w in state.site.workspaces]
        self.wordnet = wordnet.default()
        self.nouns = site_nouns(state)
        self._definitions: dict[str, str] = {}

    def definition(self, name: str) -> str:
        """The object's WordNet definition after its name (remembered: ranking asks often)."""
        if name not in self._definitions:
            self._definitions[name] = wordnet.definition(self.wordnet, name_words(name))
        return self._definitions[name]

    def rank(self, words: list[str], names: list[str]) -> list[Scored]:
        """The names by how well the phrase fits them, best first; a phrase that fits none is
        read again through the words people use for things (a brand, slang, a false friend:
        glosses.py)."""
        ranked = self._rank(words, names)
        if ranked and ranked[0].score >= GLOSSED_MATCH:
            return ranked  # named outright: no gloss could do better (the common case, asked often)
        least = OBJ_MATCH if all(N.is_object(n) for n in names) else PLACE_MATCH
        readings = glosses.glossed(words)
        # a glossed phrase of several words ("fever measurer") or a word no English dictionary
        # has ("tasse") means its gloss more surely than anything it merely resembles
        sure = any(len(key) > 1 or not wordnet.knows(key[0]) for _, key in readings)
        if ranked and ranked[0].score >= (GLOSSED_MATCH if sure else least):
            return ranked
        for reading, _ in readings:
            other = self._rank(reading, names)
            if other and other[0].score >= GLOSSED_MATCH:
                return other
        return ranked

    def _rank(self, words: list[str], names: list[str]) -> list[Scored]:
        # "notes three" names notes 3; "all three lots of notes" counts them
        words = [L.ORDINALS.get(w, w) for k, w in enumerate(words)
                 if not (w in L.CARDINALS and k + 1 < len(words))]
        words = _counted_from_ends(words, names)
        words, grams = _weight_said(words)
        if any(w.isdigit() for w in words):  # "the second pile": the one numbered 2
            words = [w for w in words if w not in L.PARTITIVES] or words
        if not words or not names:
            return []
        lex = [lexical(words, n) for n in names]
        emb = lex if max(lex) >= 1.0 else self.embedder.similarity(
            [" ".join(words)], [" ".join(name_words(n)) for n in names])[0]
        # a name that has the phrase's own noun ("the can": the watering can) beats relations
        named = max(lex) >= 0.75
        out = []
        for name, x, e in zip(names, lex, emb, strict=True):
            digits = {w for w in words if w.isdigit()}
            own = {w for w in name_words(name) if w.isdigit()}
            clash = digits and own and not digits & own
            kin = 0.0 if clash or named else self.kin(words, name)
            out.append(Scored(name, x if clash else max(x, e, kin)))
        out.sort(key=lambda c: -c.score)
        if out[0].score < DEFINED_SCORE and all(N.is_object(n) for n in names) and len(names) > 1:
            out = self._by_definition(words, out)
        if out[0].score < RESEMBLED_SCORE and len(names) > 1 and max(lex) < 1.0:
            out = self._by_resemblance(words, names, emb, out)
        out = self._other_kinds(words, out) if not named else out
        return self._by_weight(out, grams) if grams else out

    def _other_kinds(self, words: list[str], ranked: list[Scored]) -> list[Scored]:
        """"the cello" where a violin is: another kind of the same thing (wordnet.other_kind)
        names no object here, however close the words (so LoO, not the violin)."""
        other = {c.name for c in ranked[:3] if c.score >= OBJ_MATCH and N.is_object(c.name)
                 and wordnet.other_kind(self.wordnet, words, name_words(c.name))}
        if not other:
            return ranked
        out = [Scored(c.name, min(c.score, OTHER_KIND_SCORE)) if c.name in other else c for c in ranked]
        return sorted(out, key=lambda c: -c.score)

    def _by_weight(self, ranked: list[Scored], grams: float) -> list[Scored]:
        """"the 3 kg carton": of the objects that fit the words about equally, the one that
        weighs what was said (within a third) comes first."""
        near = [c for c in ranked if c.score >= ranked[0].score - 0.1 and c.name in self.state.objects]
        best = min(near, key=lambda c: abs(self.state.objects[c.name].weight - grams), default=None)
        if best is None or abs(self.state.objects[best.name].weight - grams) > grams / 3:
            return ranked
        lifted = Scored(best.name, min(1.0, ranked[0].score + 0.1))
        return [lifted, *(c for c in ranked if c.name != best.name)]

    def _by_resemblance(self, words: list[str], names: list[str], sims: list[float],
                        ranked: list[Scored]) -> list[Scored]:
        """A phrase that is no dictionary entry ("the clicker", "the barcode gun", "the spinning
        world"): someone's own words for a thing, so the name the sentence model finds closest
        names it when it stands clear of the rest. A dictionary noun unrelated to every name
        ("the kettle", "scisors") stays an absent thing."""
        compound = wordnet.open_compound(words)
        if (wordnet.names_a_thing(words) or len(words[-1]) < 4) and not compound or \
                words[-1] in _NO_THING:
            return ranked  # a pronoun ("she's in the engine bay") resembles nothing
        least, margin = (COMPOUND_MIN, COMPOUND_MARGIN) if compound else (RESEMBLED_MIN, RESEMBLED_MARGIN)
        # the whole phrase, else its own word alone ("the projector clicker": the clicker)
        own = [w for w in words if len(words) > 1 and not wordnet.names_a_thing([w])]
        for k, phrase in enumerate([words, *([w] for w in own[-1:])]):
            if k:
                sims = self.embedder.similarity([" ".join(phrase)], [" ".join(name_words(n))
                                                                     for n in names])[0]
            order = sorted(range(len(names)), key=lambda i: -sims[i])
            top, nxt = sims[order[0]], sims[order[1]]
            if top >= least and top - nxt >= margin and not (compound and self._head_resembles(
                    words, names, names[order[0]])):
                best = names[order[0]]
                out = [Scored(best, RESEMBLED_SCORE), *(c for c in ranked if c.name != best)]
                return sorted(out, key=lambda c: -c.score)
        return ranked

    def _head_resembles(self, words: list[str], names: list[str], best: str) -> bool:
        """The compound's head alone points at the same name ("gift bag", "bag": the book pack):
        a kind of that head, maybe absent; "memory stick" is no kind of stick."""
        sims = self.embedder.similarity([words[-1]], [" ".join(name_words(n)) for n in names])[0]
        top = max(range(len(names)), key=lambda i: sims[i])
        return names[top] == best and sims[top] >= RESEMBLED_MIN

    def _by_definition(self, words: list[str], ranked: list[Scored]) -> list[Scored]:
        """A word for an object that neither its name nor WordNet's relations give ("a
        needle" for the syringe, "the blade" for the scalpel), read against each object's
        definition; taken only when one definition stands clear of the rest."""
        defs = [self.definition(c.name) for c in ranked]
        sims = self.embedder.similarity([" ".join(words)], defs)[0]
        order = sorted(range(len(ranked)), key=lambda i: -sims[i])
        top, nxt = sims[order[0]], sims[order[1]]
        if top < DEFINED_MIN or top - nxt < DEFINED_MARGIN:
            return ranked
        best = ranked[order[0]]
        out = [Scored(best.name, DEFINED_SCORE), *(c for c in ranked if c is not best)]
        return sorted(out, key=lambda c: -c.score)

    def is_person(self, word: str) -> bool:
        """A role or relation ("the surgeon", "my son", "the dock worker"): the listed words,
        or a noun whose commonest sense is a kind of person, unless this site names a thing so."""
        if word in PERSON_WORDS or word.endswith(("ist", "ian")):
            return True
        if word in L.DESCRIBING:
            return False  # "the big heavy pack": no heavy (a villain, says the dictionary)
        return word not in self.nouns and wordnet.is_person(self.wordnet, word)

    def kin(self, words: list[str], name: str) -> float:
        """WordNet's evidence: any relation for an object, only a shared sense for a place
        (a kind or a definition match makes "the area" any room)."""
        if N.is_object(name):
            return wordnet.related(self.wordnet, words, name_words(name))[0]
        return wordnet.SYNONYM if wordnet.synonym(self.wordnet, words, name_words(name)) else 0.0

    def score_span(self, span: Span) -> None:
        explicit = [w for w in span.words if N.is_object(w) or N.is_workspace(w) or N.is_position(w)
                    or N.is_user(w)]
        head = span.words[-1] if span.words else ""
        # "Nurse Kim", "Dr Patel": a role or title, then a name that is no word
        span.person = (self.is_person(head) and not (span.theme and head not in PERSON_WORDS)) or (
            head == "lead" and len(span.words) > 1) or (  # "the dock lead", "the shift lead"
            len(span.words) == 2 and self.is_person(span.words[0]) and head.isalpha()
            and head not in self.nouns and not wordnet.is_word(head)) or span.named
        span.category = next((w for w in span.words if w in CATEGORIES or w in L.COLLECTIVE), None)
        # "engine bay crew": the place words of a person phrase; "toddler spilled": the spill
        content = [w for w in span.words if not self.is_person(w)]
        if explicit:
            span.objects = [Scored(w, 1.0) for w in explicit if w in self.state.objects]
            span.places = [Scored(w, 1.0) for w in explicit if not N.is_object(w)]
            return
        if span.person and not set(span.words) & PERSON_WORDS and \
                (named := self.rank(span.words, self.objects)) and named[0].score >= 0.7:
            span.person, content = False, span.words  # "the Erlenmeyer": a flask here, no chemist
        span.objects = self.rank(content, self.objects)
        span.places = self.rank(content, self.spaces)
        if content != span.words and not span.person:  # a "temp gauge" is no person's gauge,
            span.objects = _best_of(span.objects, self.rank(span.words, self.objects))
            span.places = _best_of(span.places, self.rank(span.words, self.spaces))  # "nurses desk"


def _best_of(a: list[Scored], b: list[Scored]) -> list[Scored]:
    best = {c.name: c.score for c in a}
    for c in b:
        best[c.name] = max(best.get(c.name, 0.0), c.score)
    return sorted((Scored(n, v) for n, v in best.items()), key=lambda c: -c.score)


def _verb_word(tok: str) -> bool:
    return tok in L.TRANSPORT_VERBS or tok in L.SKILL_WORDS or (
        wordnet.knows(tok, "verb") and not wordnet.knows(tok))


def _said_need(toks: list[str]) -> bool:
    since = len(toks) - toks[::-1].index(".") if "." in toks else 0
    return any(t in NEED_WORDS for t in toks[since:])


_OWN = L._w("my our")
_CONDITION_SUBJECTS = L._w("it they this these those there")
_THEIRS = L._w("her his their")


def _possessed_places(toks: list[str], state: WorldState, requester: str | None) -> list[str]:
    """"our table": the requester's own workspace when its name has that word; "her table"
    after "the lady at table two": the one named before with that word."""
    mine = requester if requester and N.is_workspace(requester) else \
        state.workspace_of(state.user_position(requester) or "") if requester else None
    out = list(toks)
    for i, t in enumerate(toks[:-1]):
        noun = toks[i + 1]
        if t in _OWN and mine and noun in name_words(mine):
            out[i] = mine
            out[i + 1] = ""
        elif t in _THEIRS:
            named = [toks[k + 1] for k in range(i) if toks[k] == noun and k + 1 < i]
            if named and (named[-1].isdigit() or named[-1] in L.ORDINALS or named[-1] in _NUMBERS):
                out[i] = ""
                out[i + 1] = f"{noun} {named[-1]}"
    return [w for t in out for w in t.split()]


_NUMBERS = L._w("one two three four five six seven eight nine")
_WHEN = L._w("tomorrow today tonight later then afterwards now yesterday soon")


_NO_THING = L.PRONOUNS | L._w("they their theirs hers his yours ours mine")
_NO_NOUN = "and|or|then|please|pls|to|into|onto|on|in|from|so|but|thanks|thank|too|also|now"


def _lettered(task: str, state: WorldState) -> str:
    """"rack A", "Bay B": a name whose last word is a capital letter (lower case it would be an
    article) is written as the name itself."""
    for name in (*state.objects, *(w.name for w in state.site.workspaces)):
        words = name_words(name)
        if len(words) > 1 and len(words[-1]) == 1 and words[-1].isalpha():
            head = r"\s+".join(map(re.escape, words[:-1]))
            task = re.sub(rf"(?i:\b{head})\s+{words[-1].upper()}\b", name, task)
            # lower case too where no noun follows it: "the one on rack a", "rack b and..."
            task = re.sub(rf"(?i:\b{head}\s+{words[-1]})(?=\s*$|\s*[,.;:!?)]|\s+(?:{_NO_NOUN})\b)",
                          name, task)
    return task


def _name_words(state: WorldState) -> list[list[str]]:
    """The words of each of this site's object and workspace names."""
    return [name_words(n) for n in (*state.objects, *(w.name for w in state.site.workspaces))]


def site_nouns(state: WorldState) -> frozenset[str]:
    """The words of this site's object and workspace names, and each name's word pairs
    ("paint tube": a name, so "paint" there is no verb)."""
    names = _name_words(state)
    return frozenset([w for ws in names for w in ws] +
                     [f"{a} {b}" for ws in names for a, b in zip(ws, ws[1:], strict=False)])


_MODALS = frozenset({"should", "could", "would", "please"})


def views(task: str, state: WorldState, requester: str | None = None) -> list[ClauseView]:
    skills = {s for r in state.robots.values() for s in r.skills} - {"moveto", "pick", "place"}
    nouns = site_nouns(state)
    targets = set(L.TRANSPORT_VERBS) | set(L.SKILL_WORDS) | skills | nouns
    known = targets | ACTION_VERBS | PERSON_WORDS | STOP | NEED_WORDS | L.PREPS | L.POLITE
    known |= L.FILLER | L.PRONOUNS | {L.CORRECTION}
    known |= L.REQUESTER_WORDS | set(L.ORDINALS) | SEQUENCE | SUBORDINATORS | set(CATEGORIES)
    known |= L.DIRT_WORDS | L.TIGHT_WORDS | L.DESCRIBING  # "dusty" is no misspelt "dust"
    known |= _MODALS | {"shall", "must", "might", "ought"}  # "shall" is no misspelt "hall"
    # typed for "should", "could", "would": one edit from a word that says what is asked
    targets = targets | _MODALS
    db = wordnet.default()
    toks = correct(L.tokens(_lettered(task, state)), known, targets, lambda t: bool(db and db.lemmas(t)))
    names = _name_words(state)
    toks = soundalike.heard(toks, {soundalike.sound_key("".join(ws)): ws for ws in names
                                   if not any(w.isdigit() for w in ws)}, nouns | STOP | targets)
    # "... so I can rinse it", "... if not, put it there": a new clause; "..., if it's still on
    # the truck": a condition that says where the thing is, asking for nothing; "the axe stays
    # on the truck, don't move it": a prohibition of its own
    toks = ["." if t in ("so", "if", ",") and toks[i + 1:i + 2] and (
        toks[i + 1] in ("i", "we", "that", "not") or (t == "if" and toks[i + 1] in _CONDITION_SUBJECTS)
        or (t == "," and (toks[i + 1:i + 3] == ["do", "not"] or toks[i + 1] in ("dont", "never"))))
        else t for i, t in enumerate(toks)]
    # "..., tomorrow I go for holiday": a time, then the speaker's own plans; "i go home now,
    # please you put my laptop...": the request after the speaker's plans
    toks = ["." if t == "," and toks[i + 1:i + 2] and ((toks[i + 1] in _WHEN and toks[i + 2:i + 3] in (
        ["i"], ["we"])) or (toks[i + 1] == "please" and toks[i + 2:i + 3] in (["you"], ["u"]))) else t
        for i, t in enumerate(toks)]
    # "I can't start until the canvas is up on the easel": as "... without the canvas on the easel"
    toks = ["without" if t == "until" and any(toks[j] == "cannot" or (
        toks[j] == "not" and toks[j - 1] in ("can", "could")) for j in range(max(1, i - 4), i)) else t
        for i, t in enumerate(toks)]
    toks = ["." if t == "so" and toks[i + 1:i + 2] and L.verb_stem(toks[i + 1]) in L.TRANSPORT_VERBS
            and not _said_need(toks[:i]) else t for i, t in enumerate(toks)]
    # "it's historical fiction so put it with...": a new clause; "it needs washing, so drop it
    # in the sink": the transport is what the need asks for
    toks = _possessed_places(toks, state, requester)
    toks = rewrites.restated(toks, skills)
    toks = rewrites.spoken_numbers(toks, {(ws[-2], ws[-1]) for ws in names
                                          if len(ws) > 1 and ws[-1].isdigit()})
    # "I was told that the paper should be...": what was said is a clause of its own
    toks = ["." if t == "that" and toks[i - 1:i] and toks[i - 1] in L.REPORTING else t
            for i, t in enumerate(toks)]
    numbered = any(n.split("_")[-1].isdigit() for n in state.objects)
    toks = ["1" if t == "one" and i and (toks[i - 1] in nouns or (
        numbered and _counted(toks[i - 1]) and toks[i + 1:i + 2] != ["of"])) else t  # "one of you"
        for i, t in enumerate(toks)]
    # "notes number one on seat one, number two on seat two": the kind is said once
    counted = [t == "number" and toks[i + 1:i + 2] and (toks[i + 1].isdigit() or toks[i + 1] in L.CARDINALS)
               for i, t in enumerate(toks)]
    kind = next((toks[i - 1] for i, c in enumerate(counted) if c and i and toks[i - 1] in nouns), None)
    if kind:
        toks = [kind if counted[i] and toks[i - 1:i] != [kind] else t for i, t in enumerate(toks)]
    # "first open the cap": the order of steps, not the first of a kind
    # (not "the first set to seat 1": a noun)
    toks = [t for i, t in enumerate(toks) if not (t == "first" and toks[i + 1:i + 2]
                                                  and _verb_word(toks[i + 1])
                                                  and toks[i - 1:i] not in (["the"], ["a"])
                                                  and toks[i + 2:i + 3] != ["of"])]  # "first set of notes"
    toks = [t for i, t in enumerate(toks) if not ((t == "i" and toks[i + 1:i + 2] == ["mean"])
                                                 or (t == "mean" and toks[i - 1:i] == ["i"]))]
    toks = rewrites.likewise(toks, nouns)
    views = []
    for sub, t in split_clauses(toks, nouns):
        views.append(clause_view(t, skills, nouns))
        views[-1].before = sub in ("once", "when", "after", "until")
        views[-1].subordinate = sub is not None
    return views


_UNITS = {"kg": 1000.0, "kilo": 1000.0, "kilos": 1000.0, "kilograms": 1000.0, "kilogram": 1000.0,
          "g": 1.0, "grams": 1.0, "gram": 1.0, "lb": 453.6, "lbs": 453.6, "pounds": 453.6}


def _weight_said(words: list[str]) -> tuple[list[str], float]:
    """"3 kg carton" -> (["carton"], 3000.0): a weight is no name's number."""
    for i, w in enumerate(words[:-1]):
        if w.isdigit() and words[i + 1] in _UNITS:
            return words[:i] + words[i + 2:], float(w) * _UNITS[words[i + 1]]
    return words, 0.0


def _counted_from_ends(words: list[str], names: list[str]) -> list[str]:
    """"the middle seat" of seats 1 to 3 is seat 2, "the last seat" seat 3."""
    if not {"middle", "last"} & set(words):
        return words
    rest = {w for w in words if w not in ("middle", "last")}
    numbers = sorted(int(ws[-1]) for n in names if (ws := name_words(n))[-1].isdigit()
                     and rest & set(ws[:-1]))
    if not numbers:
        return words
    middle = str(numbers[len(numbers) // 2]) if len(numbers) % 2 else "middle"
    return [middle if w == "middle" else str(numbers[-1]) if w == "last" else w for w in words]


def _counted(word: str) -> bool:
    """"handout one", where names are numbered: a noun and its number (not "the red one",
    "the other one")."""
    return word.isalpha() and word not in L.DESCRIBING and word not in STOP and \
        word not in L.OTHER_WORDS and word not in L.ORDINALS and wordnet.knows(word)


def _names_place(words: list[str], k: int, scorer: Scorer) -> bool:
    tail = scorer.rank(words[-k:], scorer.spaces)
    head = scorer.rank(words[:-k], scorer.objects)
    return bool(tail and head and lexical(words[-k:], tail[0].name) >= 1.0 and head[0].score >= 0.8)


def split_trailing_place(view: ClauseView, scorer: Scorer) -> None:
    """"move the grand piano backstage", "notes 1 seat 2": an object phrase that ends in a
    workspace's name (one word, or a word and its number)."""
    out: list[Span] = []
    for s in view.spans:
        cut = next((k for k in (1, 2) if s.prep is None and len(s.words) > k
                    and (k == 1 or s.words[-1].isdigit()) and _names_place(s.words, k, scorer)), 0)
        if cut:
            out += [Span(None, s.words[:-cut], 0), Span("to", s.words[-cut:], 0)]
            continue
        out.append(s)
    for i, s in enumerate(out):
        s.index = i
    view.spans = out
