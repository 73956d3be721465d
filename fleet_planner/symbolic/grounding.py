"""Grounding: from a task text and the environment to goals.

Which objects (lexical matching of name words, plus MiniLM sentence similarity for paraphrases;
every mention keeps its score and the runner-up candidates), where they must end (a position, a
workspace, an object's place, a user; "me" is the requester, or the only user, or the ground),
which object skills are needed (unlock before the pick, fold or wipe at the destination when the
task says so afterwards), and several objects for plurals ("the cups", "each seat", "the trash").

The parser is deliberately shallow: a task is split into clauses at verbs ("collect the bottle and
put it in the bin"), a clause into its verb, its object phrases (up to the first preposition,
split at "and"), and prepositional phrases; the last destination phrase ("to", "into", "on"...) is
where things go, "from"/"off" phrases say where they are. A phrase that matches no object present
is reported in `GoalSet.missing` (the planner answers LoOError) -- a name is never invented.
"""

from __future__ import annotations

import re
import time
from dataclasses import dataclass, field
from typing import Any

from protocol import names as N

from ..world import WorldState
from . import lexicon as L
from .embeddings import Embedder, default_embedder
from .goals import GATING_SKILLS, GoalSet, PlaceGoal, SkillGoal, build

MATCH = 0.55  # the lowest score that counts as naming a thing
PLURAL_MARGIN = 0.1  # plurals take every candidate this close to the best
SOURCE_BONUS = 0.05  # "the cup from the shelf": prefer the cup standing there


@dataclass(frozen=True, slots=True)
class Candidate:
    name: str
    score: float

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "score": round(self.score, 3)}


@dataclass(slots=True)
class Mention:
    """One phrase of the task and what it was grounded to."""

    phrase: str
    role: str  # object | place | skill_object
    chosen: list[str]
    score: float
    alternatives: list[Candidate] = field(default_factory=list)  # runner-ups, best first

    def to_dict(self) -> dict[str, Any]:
        return {"phrase": self.phrase, "role": self.role, "chosen": self.chosen,
                "score": round(self.score, 3), "alternatives": [c.to_dict() for c in self.alternatives]}


@dataclass(slots=True)
class Grounding:
    task: str
    goals: GoalSet
    mentions: list[Mention] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    embedder: str = ""
    ms: float = 0.0

    @property
    def confidence(self) -> float:
        return min((m.score for m in self.mentions if m.chosen), default=1.0)

    def to_dict(self) -> dict[str, Any]:
        return {"task": self.task, "goals": self.goals.describe(), "missing": list(self.goals.missing),
                "confidence": round(self.confidence, 3), "mentions": [m.to_dict() for m in self.mentions],
                "notes": self.notes, "embedder": self.embedder, "ms": round(self.ms, 1)}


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
    to_requester: bool = False
    dispose: bool = False
    objects: list[Phrase] = field(default_factory=list)
    segments: list[Phrase] = field(default_factory=list)

    @property
    def skill(self) -> str | None:
        return L.SKILL_WORDS.get(self.verb or "") if not self.dispose else None

    def destination(self) -> Phrase | None:
        dests = [s for s in self.segments if s.prep in L.DEST_PREPS]
        firm = [s for s in dests if s.prep != "for"]
        return (firm or dests or [None])[-1]

    def sources(self) -> list[Phrase]:
        dest = self.destination()
        return [s for s in self.segments if s is not dest]


# --- parsing ---------------------------------------------------------------------------------
def _is_verb(word: str) -> bool:
    stem = L.verb_stem(word)
    return stem in L.TRANSPORT_VERBS or stem in L.SKILL_WORDS


def split_clauses(toks: list[str]) -> list[list[str]]:
    clauses: list[list[str]] = [[]]
    for i, tok in enumerate(toks):
        nxt = next((t for t in toks[i + 1:] if t not in L.CLAUSE_BREAKS and t != "and"), "")
        breaks = tok in (".", ";") or (tok in (",", "and", *L.CLAUSE_BREAKS) and _is_verb(nxt))
        if breaks:
            clauses.append([])
        elif tok not in L.CLAUSE_BREAKS or clauses[-1]:
            clauses[-1].append(tok)
    return [c for c in clauses if c]


def parse_clause(toks: list[str]) -> Clause:
    clause = Clause()
    i = 0
    while i < len(toks) and toks[i] in L.POLITE and not _is_verb(toks[i]):
        i += 1
    if i < len(toks) and _is_verb(toks[i]):
        clause.verb = L.verb_stem(toks[i])
        i += 1
    while i < len(toks) and (toks[i] in L.FILLER or toks[i] in L.REQUESTER_WORDS):
        if toks[i] in L.REQUESTER_WORDS:
            clause.to_requester = True
        elif toks[i] == "up" and clause.verb in ("clean", "tidy", "clear", "pick"):
            clause.dispose = clause.verb != "pick"
        elif toks[i] == "away" and clause.verb in ("throw", "put", "clear"):
            clause.dispose = True
        i += 1
    clause.dispose = clause.dispose or clause.verb in L.DISPOSE_VERBS
    current: Phrase | None = None
    words: list[str] = []
    for tok in toks[i:]:
        if tok in L.PREPS:
            _close(clause, current, words)
            current, words = Phrase(tok, []), []
        elif tok != "of":  # "out of the box", "in front of the couch"
            words.append(tok)
    _close(clause, current, words)
    return clause


def _close(clause: Clause, current: Phrase | None, words: list[str]) -> None:
    if current is not None:
        current.words = [w for w in words if w not in (",", "the", "a", "an")]
        if current.words:
            clause.segments.append(current)
        return
    for part in " ".join(words).replace(",", " and ").split(" and "):
        if part.split():
            clause.objects.append(Phrase(None, part.split()))


# --- scoring ---------------------------------------------------------------------------------
def name_words(name: str) -> list[str]:
    """`obj_remote_control` -> remote, control; `ws_unit_2` -> unit, 2; `obj_beaker1` -> beaker, 1."""
    stem = re.sub(r"^(obj|ws|ro)_", "", name)
    out = []
    for part in re.split(r"[_\-.#\s]+", stem):
        out += [w for w in re.split(r"(\d+)", part) if w]
    return out


def display(name: str) -> str:
    return " ".join(name_words(name))


def content(words: list[str]) -> list[str]:
    return [L.ORDINALS.get(w, w) for w in words
            if w not in L.DETERMINERS and w not in L.PLURAL_QUANTIFIERS and w not in L.FILLER
            and w not in L.OTHER_WORDS and w not in (",", "and")]


def lexical(phrase: list[str], name: list[str]) -> float:
    """Shared-word score; digits count only when the phrase has some (each seat ~ obj_seat_2)."""
    if not any(w.isdigit() for w in phrase):
        name = [w for w in name if not w.isdigit()] or name
    if not phrase or not name:
        return 0.0
    hit_name = sum(any(L.words_match(p, n) for p in phrase) for n in name)
    hit_phrase = sum(any(L.words_match(p, n) for n in name) for p in phrase)
    return 0.5 * hit_name / len(name) + 0.5 * hit_phrase / len(phrase)


def _digits_clash(phrase: list[str], name: list[str]) -> bool:
    want = {w for w in phrase if w.isdigit()}
    have = {w for w in name if w.isdigit()}
    return bool(want and have and not want & have)


class Grounder:
    def __init__(self, state: WorldState, embedder: Embedder, requester: str | None = None) -> None:
        self.state = state
        self.embedder = embedder
        self.requester = requester
        self.mentions: list[Mention] = []
        self.notes: list[str] = []
        self.missing: list[str] = []

    def rank(self, phrase: list[str], names: list[str], *, bonus: dict[str, float] | None = None
             ) -> list[Candidate]:
        words = content(phrase)
        if not words or not names:
            return []
        emb = self.embedder.similarity([" ".join(words)], [display(n) for n in names])[0]
        out = []
        for name, e in zip(names, emb, strict=True):
            nw = name_words(name)
            lex = lexical(words, nw)
            score = lex if _digits_clash(words, nw) else max(lex, e)
            out.append(Candidate(name, min(1.0, score + (bonus or {}).get(name, 0.0))))
        return sorted(out, key=lambda c: -c.score)

    # --- objects -----------------------------------------------------------------------------
    def objects_for(self, phrase: Phrase, role: str, previous: list[str],
                    sources: list[Phrase], exclude: frozenset[str] = frozenset()) -> list[str]:
        words = [w for w in phrase.words if w not in L.PRONOUNS] if previous else phrase.words
        if not content(words):
            if any(w in L.PRONOUNS for w in phrase.words) and previous:
                return list(previous)
            return []
        explicit = [w for w in words if N.is_object(w)]
        if explicit:
            found = [w for w in explicit if w in self.state.objects]
            self.missing += [w for w in explicit if w not in self.state.objects]
            self.mentions.append(Mention(phrase.text, role, found, 1.0 if found else 0.0))
            return found
        names = [n for n in self.state.objects if n not in exclude]
        ranked = self.rank(words, names, bonus=self._source_bonus(sources))
        return self._choose(phrase, role, ranked, plural=self._plural(phrase.words))

    @staticmethod
    def _plural(words: list[str]) -> bool:
        nouns = content(words)
        return any(w in L.PLURAL_QUANTIFIERS for w in words) or bool(nouns) and L.is_plural_word(nouns[-1])

    def _choose(self, phrase: Phrase, role: str, ranked: list[Candidate], *, plural: bool) -> list[str]:
        best = ranked[0].score if ranked else 0.0
        if best < MATCH:
            self.missing.append(" ".join(content(phrase.words)))
            self.mentions.append(Mention(phrase.text, role, [], best, ranked[:3]))
            return []
        cut = max(MATCH, best - PLURAL_MARGIN) if plural else best
        chosen = [c.name for c in ranked if c.score >= cut] if plural else [ranked[0].name]
        rest = [c for c in ranked if c.name not in chosen][:3]
        self.mentions.append(Mention(phrase.text, role, chosen, best, rest))
        return chosen

    def _source_bonus(self, sources: list[Phrase]) -> dict[str, float]:
        spots: set[str] = set()
        for s in sources:
            if s.prep in ("from", "off", "out", "on", "in", "at", "behind"):
                spots |= self.place_targets(s, record=False) or set()
        return {n: SOURCE_BONUS for n in self.state.objects if self.state.where(n) in spots}

    # --- places ------------------------------------------------------------------------------
    def requester_place(self) -> tuple[frozenset[str], str] | None:
        users = [u.name for u in self.state.site.users]
        who = self.requester if self.requester in users else (users[0] if users else None)
        if who is not None:
            return frozenset({self.state.user_position(who)}), who  # type: ignore[arg-type]
        ground = next((w for w in self.state.site.workspaces if w.name == "ws_ground"), None)
        if ground is not None:
            self.notes.append("'me' is taken to be on ws_ground (no requester or user given)")
            return frozenset(ground.position_names), ground.name
        return None

    def place_targets(self, phrase: Phrase, *, record: bool = True, moving: list[str] = ()
                      ) -> set[str] | None:
        found = self.place(phrase, record=record, moving=moving)
        return set(found[0]) if found else None

    def place(self, phrase: Phrase, *, record: bool = True, moving: list[str] = ()
              ) -> tuple[frozenset[str], str] | None:
        words = phrase.words
        if any(w in L.REQUESTER_WORDS for w in words):
            return self.requester_place()
        if explicit := [w for w in words if N.is_position(w) or N.is_user(w) or N.is_workspace(w)]:
            return self._explicit_place(explicit[0], phrase, record)
        ranked = self._rank_places(words, moving)
        if not ranked or ranked[0].score < MATCH:
            if record and phrase.prep != "for":
                self.missing.append(" ".join(content(words)) or phrase.text)
                self.mentions.append(Mention(phrase.text, "place", [], ranked[0].score if ranked else 0.0,
                                             ranked[:3]))
            return None
        best = ranked[0]
        if record:
            self.mentions.append(Mention(phrase.text, "place", [best.name], best.score, ranked[1:4]))
        return self._targets_of(best.name), best.name

    def _explicit_place(self, name: str, phrase: Phrase, record: bool):
        if N.is_user(name):
            pos = self.state.user_position(name)
            targets = frozenset({pos}) if pos else None
        elif N.is_position(name):
            targets = frozenset({name}) if self.state.workspace_of(name) else None
        else:
            ws = next((w for w in self.state.site.workspaces if w.name == name), None)
            targets = frozenset(ws.position_names) if ws else None
        if record:
            self.mentions.append(Mention(phrase.text, "place", [name] if targets else [],
                                         1.0 if targets else 0.0))
            if targets is None:
                self.missing.append(name)
        return (targets, name) if targets else None

    def _rank_places(self, words: list[str], moving: list[str]) -> list[Candidate]:
        users = [u.name for u in self.state.site.users]
        if any(w in L.USER_WORDS for w in words) and users:
            return [Candidate(users[0], 1.0)] + [Candidate(u, 0.9) for u in users[1:]]
        here = {self.state.workspace_of(self.state.where(o)) for o in moving}
        other = any(w in L.OTHER_WORDS for w in words)
        spaces = [w.name for w in self.state.site.workspaces if not (other and w.name in here)]
        things = [o for o in self.state.objects if o not in moving]
        return sorted(self.rank(words, spaces) + self.rank(words, things), key=lambda c: -c.score)

    def _targets_of(self, name: str) -> frozenset[str]:
        if N.is_workspace(name):
            ws = next(w for w in self.state.site.workspaces if w.name == name)
            return frozenset(ws.position_names)
        if N.is_user(name):
            return frozenset({self.state.user_position(name)})  # type: ignore[arg-type]
        return frozenset({self.state.where(name)})  # type: ignore[arg-type]

    def bin_place(self) -> tuple[frozenset[str], str] | None:
        spaces = [w.name for w in self.state.site.workspaces]
        ranked = self.rank(["trash", "bin"], spaces)
        if ranked and ranked[0].score >= MATCH:
            return self._targets_of(ranked[0].name), ranked[0].name
        return None


# --- putting it together ---------------------------------------------------------------------
@dataclass(slots=True)
class _Acc:
    places: list[PlaceGoal] = field(default_factory=list)
    skills: list[SkillGoal] = field(default_factory=list)
    previous: list[str] = field(default_factory=list)


def _clause_goals(g: Grounder, clause: Clause, acc: _Acc) -> None:
    sources = clause.sources()
    objs: list[str] = []
    for phrase in clause.objects:
        objs += g.objects_for(phrase, "object", acc.previous, sources)
    if not clause.objects and acc.previous:
        objs = list(acc.previous)
    objs = list(dict.fromkeys(objs))
    _state_skills(g, clause, objs, acc)
    if clause.skill and objs:
        skill = clause.skill
        placed = {p.object for p in acc.places}
        acc.skills += [SkillGoal(o, skill, at_goal=o in placed and skill not in GATING_SKILLS)
                       for o in objs]
    elif objs and (target := _destination(g, clause, objs)) is not None:
        acc.places += [PlaceGoal(o, target[0], target[1]) for o in objs]
    elif objs and clause.verb not in (None, "collect", "pick", "gather", "grab", "lift"):
        g.notes.append(f"no destination for {', '.join(objs)} (verb {clause.verb!r})")
    if objs:
        acc.previous = objs


def _destination(g: Grounder, clause: Clause, objs: list[str]) -> tuple[frozenset[str], str] | None:
    dest = clause.destination()
    if dest is not None:
        found = g.place(dest, moving=objs)
        if found is not None or dest.prep != "for":
            return found
    if clause.dispose:
        return g.bin_place()
    if clause.to_requester or clause.verb in L.TO_REQUESTER_VERBS:
        return g.requester_place()
    return None


def _state_skills(g: Grounder, clause: Clause, objs: list[str], acc: _Acc) -> None:
    """"from the locked drawer": unlock what locks it (the drawer, or a lock) before the pick."""
    for seg in [*clause.segments, *clause.objects]:
        for word in seg.words:
            skill = L.STATE_SKILLS.get(word)
            if skill is None:
                continue
            rest = Phrase(seg.prep, [w for w in seg.words if w != word])
            names = [n for n in g.state.objects if n not in objs]
            ranked = g.rank(rest.words, names) if content(rest.words) else []
            ranked += g.rank(list(L.SKILL_OBJECT_WORDS.get(skill, ())), names)
            ranked.sort(key=lambda c: -c.score)
            if ranked and ranked[0].score >= MATCH:
                target = ranked[0].name
                g.mentions.append(Mention(f"{word} {rest.text}".strip(), "skill_object", [target],
                                          ranked[0].score, ranked[1:4]))
                acc.skills.append(SkillGoal(target, skill, gates=tuple(objs) or (target,)))
            else:
                g.notes.append(f"'{word} {rest.text}': nothing here to {skill}; ignored")


def ground(task: str, state: WorldState, *, requester: str | None = None,
           embedder: Embedder | None = None) -> Grounding:
    """Goals for `task` in `state`; phrases naming nothing present go to `goals.missing`."""
    t0 = time.perf_counter()
    g = Grounder(state, embedder or default_embedder(), requester)
    acc = _Acc()
    for toks in split_clauses(L.tokens(task)):
        _clause_goals(g, parse_clause(toks), acc)
    if not acc.places and not acc.skills and not g.missing:
        g.missing.append(task.strip()[:80])
        g.notes.append("the task names no object present here")
    goals = build(acc.places, acc.skills, state, g.missing)
    return Grounding(task, goals, g.mentions, g.notes, g.embedder.name,
                     (time.perf_counter() - t0) * 1e3)
