"""A shallow parse of task text into clauses: verb, object phrases, prepositional phrases.

Good enough for imperative robot tasks, on purpose without a tagger:
- clauses break at `.;:()!?`, at `and`/`,`/`then` before a verb, and at subordinators
  (`once`, `when`, `after`, `before`); "X once it has been unwrapped" puts the subordinate event
  first (`order`), so grounding knows what happens before what;
- an active clause starts with its verb ("bring the cup to me"); a subject clause names the thing
  first ("the lock needs to be unlocked", "both the cup and the plate should go to me", "user#1
  needs the stapler");
- the object phrases run up to the first preposition and split at `and`; each preposition opens
  a phrase; participles like "locked" are kept as states of the clause.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from protocol import names as N

from . import lexicon as L
from . import wordnet

HARD_BREAKS = frozenset(".;:()!?")
SUBORDINATORS = frozenset({"once", "when", "after", "before", "until"})
SEQUENCE = frozenset({"first", "then", "next", "finally", "afterwards", "also", "lastly", "and"})
AUX = L._w("needs need is are was were be been being should must has have had will would can "
           "could to want wants")
AUX_STRIP = L._w("needs need is are was were be been being should must has have had to")  # never nouns
_DISPOSING = frozenset({("up", "clean"), ("up", "tidy"), ("up", "clear"), ("away", "throw"),
                        ("away", "put"), ("away", "clear")})
SUBJECT_VERBS = L._w("go goes belong belongs end ends stay stays")  # "the cup should go to the shelf"
MODALS = L._w("should must will would can could")


@dataclass(slots=True)
class Phrase:
    prep: str | None
    words: list[str]

    @property
    def text(self) -> str:
        return " ".join(self.words)


@dataclass(slots=True)
class Clause:
    verb: str | None = None
    order: float = 0.0  # when it happens relative to the other clauses
    to_requester: bool = False
    to_user: str | None = None  # "user#1 needs the stapler"
    dispose: bool = False
    there: bool = False  # "... it there": at the place named before
    objects: list[Phrase] = field(default_factory=list)
    segments: list[Phrase] = field(default_factory=list)
    states: list[str] = field(default_factory=list)  # locked, wrapped...

    @property
    def skill(self) -> str | None:
        return None if self.dispose else L.SKILL_WORDS.get(self.verb or "")

    def destination(self) -> Phrase | None:
        """The last destination phrase; one naming a position or user outranks a place ("at
        position#4 on the loading dock"), and "for shredding" counts only when nothing else."""
        dests = [s for s in self.segments if s.prep in L.DEST_PREPS]
        exact = [s for s in dests if any(N.is_position(w) or N.is_user(w) for w in s.words)]
        firm = [s for s in dests if s.prep != "for"]
        return (exact or firm or dests or [None])[-1]

    def sources(self) -> list[Phrase]:
        dest = self.destination()
        return [s for s in self.segments if s is not dest]


def is_verb(word: str) -> bool:
    """A transport or skill word, or a plain verb WordNet has no noun for ("and decant it",
    "undo it"; not "please" or "up", nor an inflected "washed")."""
    stem = L.verb_stem(word)
    if stem in L.TRANSPORT_VERBS or stem in L.SKILL_WORDS:
        return True
    db = wordnet.default("verb")
    return len(word) >= 4 and word.isalpha() and word not in L.POLITE | L.FILLER | L.PREPS and \
        db is not None and db.lemmas(word) == [word] and not wordnet.knows(word)


_OBJECT_START = L.DETERMINERS | L.PRONOUNS | L.FILLER | L.REQUESTER_WORDS | L.PLURAL_QUANTIFIERS | L.PREPS


_PREDICATE = L._w("can could should must needs need goes go has have will wants want belongs "
                  "belong")
_RELATIVE = L._w("that which who whose where")


def subject_at(toks: list[str], i: int, nouns: frozenset[str] = frozenset()) -> bool:
    """A clause with its own subject: "..., and the mug can go away in the cupboard", "and
    those printouts next to it can go to the printer", "and seat 1 wants cup 2" (a noun
    phrase, then a modal or a need within a few words; not "the plate that is on the desk")."""
    if i >= len(toks) or not (toks[i] in L.DETERMINERS or toks[i] in nouns):
        return False
    for k in range(i + 1, min(i + 9, len(toks))):
        if toks[k] in _RELATIVE or toks[k] in HARD_BREAKS or toks[k] in (",", "and") or \
                toks[k] in SUBORDINATORS or (toks[k] in _SUBJECTS and toks[k - 1] not in L.PREPS):
            return False  # "... and the rosin before she goes on": not its subject
        if toks[k] in _PREDICATE:
            return k > i + (1 if toks[i] in L.DETERMINERS else 0)
    return False


_COPULAS = L._w("is are was were s")


def aside_at(toks: list[str], i: int, nouns: frozenset[str] = frozenset()) -> bool:
    """After a comma, a clause of its own that says how something is: "..., sun is nice",
    ", coffee is too near of it", ", it is fragile" (a noun or "it", then a copula)."""
    k = i + 1 if i < len(toks) and toks[i] in L.DETERMINERS else i  # "the", "my"...
    if k + 1 >= len(toks) or toks[k + 1] not in _COPULAS:
        return False
    word = toks[k]
    if any(t in L.STATE_SKILLS or t in ("screwed", "padlocked") for t in toks[k + 2:k + 6]):
        return False  # "open the bottle, the cap is screwed on tight": it says what to do
    return word in ("it", "this", "that", "they") or word in nouns or (
        word.isalpha() and wordnet.knows(word) and (k > i or not is_verb(word)))


def _time_noun(toks: list[str], names: frozenset[str]) -> bool:
    """"after rehearsal", "after lunch notes 1 goes...": a bare noun (not "once unwrapped",
    "after you", "before leaving"); one that is also a verb only before a noun phrase."""
    if not toks:
        return False
    word, nxt = toks[0], (toks[1:2] or [""])[0]
    if not word.isalpha() or word in L.DETERMINERS | L.PRONOUNS | _SUBJECTS or \
            word.endswith(("ed", "ing", "en")) or not wordnet.knows(word):
        return False
    return not wordnet.knows(word, "verb") or nxt in L.DETERMINERS or nxt in names or nxt in ("", ",")


_SUBJECTS = L._w("i you we he she they it everyone someone")


def _predicated(toks: list[str], nouns: frozenset[str]) -> bool:
    """The clause so far says something (not "stapler and documents both need to go", nor
    "both the chess set and ...": a verb-looking word inside a name)."""
    return any(t in _PREDICATE or (is_verb(t) and not (k and (toks[k - 1] in L.DETERMINERS
                                                              or toks[k - 1] in nouns)))
               or (t == "like" and toks[k - 1:k] in (["d"], ["would"]))  # "I'd like the bill"
               for k, t in enumerate(toks))


def verb_at(toks: list[str], i: int, nouns: frozenset[str] = frozenset()) -> bool:
    """A verb where a clause may start: what follows it opens an object ("and put it", "and
    wipe the table", ", bring notes 2" with the site's name words); "the boarding pass and the
    place mat" has nouns that look like verbs."""
    if i >= len(toks) or not is_verb(toks[i]):
        return False
    nxt = toks[i + 1] if i + 1 < len(toks) else ""
    return (not nxt or nxt in _OBJECT_START or nxt in HARD_BREAKS or nxt == "," or N.is_object(nxt)
            or (nxt in nouns and toks[i] not in nouns))


def split_clauses(toks: list[str], nouns: frozenset[str] = frozenset()
                  ) -> list[tuple[str | None, list[str]]]:
    """(subordinator or None, tokens) per clause, in text order."""
    out: list[tuple[str | None, list[str]]] = [(None, [])]
    skip = -1
    for i, tok in enumerate(toks):
        if i == skip:
            continue
        j = next((k for k in range(i + 1, len(toks)) if toks[k] not in SEQUENCE and toks[k] != ","),
                 len(toks))
        after_that = tok == "after" and toks[i + 1:i + 2] in (["that"], ["this"])
        if tok in HARD_BREAKS or (tok in (",", "and", "then", "but") and (
                verb_at(toks, j, nouns) or (subject_at(toks, j, nouns) and _predicated(out[-1][1], nouns))
                or toks[j:j + 2] == ["the", "rest"]  # "leave the orchid, but the rest goes in the shed"
                or ("then" in toks[i:j] and j < len(toks) and toks[j] not in L.DETERMINERS
                    and wordnet.knows(toks[j], "verb")))):  # "and then pour it"
            out.append((None, []))
        elif tok == "after" and toks[i + 1:i + 2] and is_verb(toks[i + 1]):
            out.append((None, []))  # "first open the cap, after pour it": then
        elif tok == "if" and toks[i + 1:i + 2] in (["so"], ["yes"]):
            out.append((None, []))  # "is the thermometer still there if so send it to the OR"
            skip = i + 1
        elif tok == "," and aside_at(toks, i + 1, nouns):
            out.append((None, []))  # "the orchid and the pot out to the patio, sun is nice"
        elif tok == "," and toks[i + 1:i + 2] == ["also"]:
            out.append((None, []))  # "give me the stapler, also the papers ... put near printer"
        elif tok == "after" and toks[i - 1:i] in _BE and toks[i - 2:i - 1] in _PERSONAL and \
                toks[i + 1:i + 2] and not is_verb(toks[i + 1]):
            out[-1][1].append("want")  # "I was after the chemistry book": wanting it
        elif tok in SUBORDINATORS and _time_noun(toks[i + 1:i + 3], nouns):
            skip = i + 1  # "after rehearsal the sheet music goes back": a time, no clause
        elif tok in SUBORDINATORS and not after_that:
            out.append((tok, []))
        elif not (after_that or (tok in ("that", "this") and toks[i - 1:i] == ["after"])):
            out[-1][1].append(tok)
    return [(sub, [t for t in c if t != ","] if not _listing(c) else c) for sub, c in out if c]


_BE = (["m"], ["am"], ["was"], ["were"], ["re"], ["are"], ["s"], ["is"])
_PERSONAL = (["i"], ["we"], ["he"], ["she"], ["they"], ["you"])


def _listing(toks: list[str]) -> bool:
    return "," in toks  # keep commas of "the cup, the plate and the fork" for the object split


def parse(task_tokens: list[str]) -> list[Clause]:
    clauses = []
    for index, (sub, toks) in enumerate(split_clauses(task_tokens)):
        clause = parse_clause(toks)
        clause.order = float(index)
        if sub in ("once", "when", "after", "until") and clauses:
            clause.order = clauses[-1].order - 0.5  # it happens before the clause it qualifies
        clauses.append(clause)
    return clauses


def _skip(toks: list[str], i: int, words: frozenset[str]) -> int:
    while i < len(toks) and toks[i] in words and not is_verb(toks[i]):
        i += 1
    return i


def parse_clause(toks: list[str]) -> Clause:
    clause = Clause()
    i = _skip(toks, 0, L.POLITE | SEQUENCE | {"someone", "somebody", "anyone"})
    if i < len(toks) and is_verb(toks[i]):
        clause.verb = L.verb_stem(toks[i])
        i = _after_verb(clause, toks, i + 1)
        _segments(clause, toks[i:])
        return clause
    return _subject_clause(clause, toks[i:])


def _after_verb(clause: Clause, toks: list[str], i: int) -> int:
    """Particles and indirect objects: "throw away", "clean up", "hand me"."""
    while i < len(toks) and (toks[i] in L.FILLER or toks[i] in L.REQUESTER_WORDS):
        tok = toks[i]
        if tok in L.REQUESTER_WORDS:
            clause.to_requester = True
        elif (tok, clause.verb) in _DISPOSING:
            clause.dispose = True
        i += 1
    clause.dispose = clause.dispose or clause.verb in L.DISPOSE_VERBS
    return i


def _subject_clause(clause: Clause, toks: list[str]) -> Clause:
    j = _subject_end(toks)
    subject, rest = toks[:j], toks[j:]
    k = 0
    while k < len(rest) and rest[k] in AUX:
        k += 1
    users = [w for w in subject if N.is_user(w) or w in L.REQUESTER_WORDS or w in L.USER_WORDS]
    if users and j < len(toks) and toks[j] in ("needs", "need", "wants", "want"):
        clause.verb = "bring"  # "user#1 needs the stapler"
        clause.to_user = users[0] if N.is_user(users[0]) else None
        clause.to_requester = clause.to_user is None
        _segments(clause, rest[k:])
        return clause
    if k < len(rest) and (is_verb(rest[k]) or rest[k] in SUBJECT_VERBS):
        verb = L.verb_stem(rest[k])
        clause.verb = "move" if verb in SUBJECT_VERBS else verb
        k += 1
    _segments(clause, subject)
    _segments(clause, rest[k:], objects=False)
    return clause


def _subject_end(toks: list[str]) -> int:
    """Where the subject stops: at an auxiliary ("should go", "needs to be"), else at a past
    participle ("the cup and the plate moved to me"), else at a verb that opens an object."""
    for test in (lambda k: _aux_at(toks, k) or toks[k] in SUBJECT_VERBS,
                 lambda k: toks[k].endswith("ed") and is_verb(toks[k]),
                 lambda k: verb_at(toks, k)):
        found = next((k for k in range(len(toks)) if test(k)), None)
        if found is not None:
            return found
    return len(toks)


def _aux_at(toks: list[str], k: int) -> bool:
    """An auxiliary that ends a subject: followed by a verb-like word ("should go", "needs to be
    unlocked", "is locked"), or a need followed by its object ("user#1 needs the stapler"); not
    the "can" of "the watering can"."""
    if toks[k] not in AUX or toks[k] == "to" or toks[k + 1:k + 2] and toks[k + 1] in MODALS:
        return False  # "the watering can should go": two modals in a row do not happen
    nxt = toks[k + 1] if k + 1 < len(toks) else ""
    if toks[k] in ("needs", "need", "wants", "want") and nxt in L.DETERMINERS:
        return True
    return (nxt in AUX or nxt in SUBJECT_VERBS or nxt in L.STATE_SKILLS or nxt == "there"
            or is_verb(nxt) or nxt.endswith("ed"))


def _segments(clause: Clause, toks: list[str], *, objects: bool = True) -> None:
    """Object phrases up to the first preposition (when `objects`), then prepositional phrases."""
    current: Phrase | None = None if objects else Phrase(None, [])
    words: list[str] = []
    for tok in toks:
        if tok in L.STATE_SKILLS:
            clause.states.append(tok)
        elif tok == "there":
            clause.there = True
        elif tok in L.PREPS:
            _close(clause, current, words)
            current, words = Phrase(tok, []), []
        elif tok != "of":  # "out of the box", "in front of the couch"
            words.append(tok)
    _close(clause, current, words)


def _close(clause: Clause, current: Phrase | None, words: list[str]) -> None:
    words = [w for w in words if w not in AUX_STRIP and not (current is not None and w in ("the", "a", "an"))]
    if current is not None:
        if current.prep is not None and words:
            clause.segments.append(Phrase(current.prep, words))
        return
    for part in " ".join(words).replace(",", " and ").split(" and "):
        if part.split():
            clause.objects.append(Phrase(None, part.split()))
