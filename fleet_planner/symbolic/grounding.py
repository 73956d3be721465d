"""Grounding: from a task text and the environment to goals.

- Which objects: each object phrase is scored against every object present by shared name words
  (plural- and stem-tolerant) and by MiniLM sentence similarity, whichever is higher (digits are
  decisive: "the second unit" is not ws_unit_1). The best candidate at or above MATCH wins; the
  score and the runner-ups stay in the record. Plurals ("the cups", "each seat", "the trash")
  take every candidate within PLURAL_MARGIN of the best.
- Where they end: the clause's last destination phrase, resolved to a position, a workspace, an
  object's place or a user; "me" is the requester, else the only (first) user, else ws_ground;
  "them"/"him"/"her" is the user named last. Without a destination: fetch-like verbs mean the
  requester, throw-away verbs a bin-like workspace.
- Which object skills: skill verbs ("wipe", "unscrew", "fold"...), participles ("needs to be
  unlocked"), states ("from the locked drawer", "from behind the lock": unlock what guards the
  thing before picking it). A skill named after the delivery in time ("bring it and wipe it
  there", "polish it after carrying it to me") is done at the destination.
- A phrase that matches nothing present goes to `GoalSet.missing`, and the planner answers
  LoOError() naming it: a name is never invented.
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
from .goals import GATING_SKILLS, MISSING, GoalSet, PlaceGoal, SkillGoal, build, from_specs
from .parse import SEQUENCE, Clause, Phrase, parse

MATCH = 0.6  # the lowest score that counts as naming a thing
PLURAL_MARGIN = 0.1  # plurals take every candidate this close to the best
SOURCE_BONUS = 0.05  # "the cup from the shelf": prefer the cup standing there
NAME_PREPS = frozenset({"to", "for", "with"})  # may sit inside a name: phone_to_repair
GUARD_PREPS = frozenset({"behind", "with", "in", "inside"})  # "from behind the lock"
LOCK_WORDS = frozenset({"lock", "padlock", "latch", "locked", "safe", "locker"})
_NAME_STOP = frozenset({"to", "of", "the", "and", "for", "with", "a", "an", "in", "on"})
Place = tuple[frozenset[str], str]  # target positions, and the name asked for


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
    choices: list[list[str]] = field(default_factory=list)  # alternative goal sets, best first
    sure: float | None = None  # the inference's confidence (None: from the mentions)
    ask: bool = False  # unsure or a near tie: the operator should choose among `choices`

    @property
    def confidence(self) -> float:
        if self.sure is not None:
            return self.sure
        return min((m.score for m in self.mentions if m.chosen), default=1.0)

    def take(self, index: int, state: WorldState, requester: str | None, who: str) -> None:
        """Adopt reading `index` (0-based) of `choices`, chosen by `who`; the reading that the
        phrase names nothing here keeps the absent verdict."""
        from protocol.messages import GoalSpec

        texts = self.choices[index]
        if not (len(texts) == 1 and texts[0].startswith(MISSING)):
            self.goals = from_specs([GoalSpec.parse(t.split(" (")[0]) for t in texts], state, requester)
        self.notes.append(f"{who} chose {index + 1}: {', '.join(texts)}")
        self.ask = False

    def to_dict(self) -> dict[str, Any]:
        return {"task": self.task, "goals": self.goals.describe(), "missing": list(self.goals.missing),
                "confidence": round(self.confidence, 3), "mentions": [m.to_dict() for m in self.mentions],
                "notes": self.notes, "embedder": self.embedder, "ms": round(self.ms, 1),
                "choices": self.choices, "ask": self.ask}


# --- scoring ---------------------------------------------------------------------------------
def name_words(name: str) -> list[str]:
    """`obj_remote_control` -> remote, control; `ws_unit_2` -> unit, 2; `obj_beaker1` -> beaker, 1."""
    stem = re.sub(r"^(obj|ws|ro)_", "", name)
    out = []
    for part in re.split(r"[_\-.#\s]+", stem):
        out += [w for w in re.split(r"(\d+)", part) if w and w not in _NAME_STOP]
    return out


def display(name: str) -> str:
    return " ".join(name_words(name))


def content(words: list[str]) -> list[str]:
    skip = L.DETERMINERS | L.PLURAL_QUANTIFIERS | L.FILLER | L.OTHER_WORDS | SEQUENCE | _NAME_STOP | {","}
    return [L.ORDINALS.get(w, w) for w in words if w not in skip]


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


def _merge(*lists: list[Candidate]) -> list[Candidate]:
    best: dict[str, Candidate] = {}
    for c in (c for lst in lists for c in lst):
        if c.name not in best or c.score > best[c.name].score:
            best[c.name] = c
    return sorted(best.values(), key=lambda c: -c.score)


class Grounder:
    def __init__(self, state: WorldState, embedder: Embedder, requester: str | None = None) -> None:
        self.state = state
        self.embedder = embedder
        self.requester = requester
        self.mentions: list[Mention] = []
        self.notes: list[str] = []
        self.missing: list[str] = []
        self.last_user: str | None = None

    def rank(self, phrase: list[str], names: list[str], *, bonus: dict[str, float] | None = None
             ) -> list[Candidate]:
        words = content(phrase)
        if not words or not names:
            return []
        lex = [lexical(words, name_words(n)) for n in names]
        # an exact name needs no model (and the model cannot rank it higher): skip the encode
        emb = lex if max(lex) >= 1.0 else \
            self.embedder.similarity([" ".join(words)], [display(n) for n in names])[0]
        out = []
        for name, x, e in zip(names, lex, emb, strict=True):
            score = x if _digits_clash(words, name_words(name)) else max(x, e)
            if score >= MATCH:  # a tie-breaker among matches, never what makes a match
                score = min(1.0, score + (bonus or {}).get(name, 0.0))
            out.append(Candidate(name, score))
        return sorted(out, key=lambda c: -c.score)

    # --- objects -----------------------------------------------------------------------------
    def objects_for(self, phrase: Phrase, previous: list[str], clause: Clause) -> list[str]:
        words = [w for w in phrase.words if w not in L.PRONOUNS]
        if not content(words):
            return list(previous) if any(w in L.PRONOUNS for w in phrase.words) else []
        explicit = [w for w in words if N.is_object(w)]
        if explicit:
            found = [w for w in explicit if w in self.state.objects]
            self.missing += [w for w in explicit if w not in self.state.objects]
            self.mentions.append(Mention(phrase.text, "object", found, 1.0 if found else 0.0))
            return found
        names = list(self.state.objects)
        bonus = self._source_bonus(clause.sources())
        ranked = self.rank(words, names, bonus=bonus)
        longer = self._extended(words, clause, names, bonus)
        if longer is not None and (not ranked or longer[1][0].score > ranked[0].score):
            clause.segments.remove(longer[0])  # "the phone to repair" is one name
            words, ranked = words + [longer[0].prep or "", *longer[0].words], longer[1]
        return self._choose(Phrase(None, words), ranked, plural=self._plural(phrase.words))

    def _extended(self, words, clause: Clause, names, bonus):
        """"the phone to repair", "the jar with a lid": a name that runs on past a preposition.
        Only when the longer phrase shares more words with a name, never by similarity alone."""
        nxt = clause.segments[0] if clause.segments else None
        if nxt is None or nxt.prep not in NAME_PREPS or (nxt is clause.destination()
                                                         and len(clause.segments) == 1):
            return None
        longer = [*words, *nxt.words]
        best = max((lexical(content(longer), name_words(n)) for n in names), default=0.0)
        if best <= max((lexical(content(words), name_words(n)) for n in names), default=0.0):
            return None
        ranked = self.rank(longer, names, bonus=bonus)
        return (nxt, ranked) if ranked else None

    @staticmethod
    def _plural(words: list[str]) -> bool:
        nouns = content([w for w in words if w not in L.PRONOUNS])
        return any(w in L.PLURAL_QUANTIFIERS for w in words) or (bool(nouns) and L.is_plural_word(nouns[-1]))

    def _choose(self, phrase: Phrase, ranked: list[Candidate], *, plural: bool) -> list[str]:
        best = ranked[0].score if ranked else 0.0
        if best < MATCH:
            self.missing.append(" ".join(content(phrase.words)) or phrase.text)
            self.mentions.append(Mention(phrase.text, "object", [], best, ranked[:3]))
            return []
        cut = max(MATCH, best - PLURAL_MARGIN) if plural else best
        chosen = [c.name for c in ranked if c.score >= cut] if plural else [ranked[0].name]
        rest = [c for c in ranked if c.name not in chosen][:3]
        self.mentions.append(Mention(phrase.text, "object", chosen, best, rest))
        return chosen

    def _source_bonus(self, sources: list[Phrase]) -> dict[str, float]:
        spots: set[str] = set()
        for s in sources:
            if s.prep in ("from", "off", "out", "on", "in", "at"):
                found = self.place(s, record=False)
                spots |= set(found[0]) if found else set()
        return {n: SOURCE_BONUS for n in self.state.objects if self.state.where(n) in spots}

    # --- places ------------------------------------------------------------------------------
    def requester_place(self) -> Place | None:
        users = [u.name for u in self.state.site.users]
        who = self.requester if self.requester in users else (users[0] if users else None)
        if who is not None:
            return frozenset({self.state.user_position(who)}), who  # type: ignore[arg-type]
        ground = next((w for w in self.state.site.workspaces if w.name == "ws_ground"), None)
        if ground is not None:
            self.notes.append("'me' is taken to be on ws_ground (no requester or user given)")
            return frozenset(ground.position_names), ground.name
        return None

    def user_place(self, user: str) -> Place | None:
        pos = self.state.user_position(user)
        if pos is None:
            return None
        self.last_user = user
        return frozenset({pos}), user

    def place(self, phrase: Phrase, *, record: bool = True, moving: list[str] = ()) -> Place | None:
        words = phrase.words
        if any(w in L.REQUESTER_WORDS for w in words):
            return self.requester_place()
        if set(words) <= {"them", "him", "her"} and self.last_user is not None:
            return self.user_place(self.last_user)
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
        if N.is_user(best.name):
            return self.user_place(best.name)
        return self._targets_of(best.name), best.name

    def _explicit_place(self, name: str, phrase: Phrase, record: bool) -> Place | None:
        if N.is_user(name):
            found = self.user_place(name)
        elif N.is_position(name):
            found = (frozenset({name}), name) if self.state.workspace_of(name) else None
        else:
            ws = next((w for w in self.state.site.workspaces if w.name == name), None)
            found = (frozenset(ws.position_names), name) if ws else None
        if record:
            self.mentions.append(Mention(phrase.text, "place", [name] if found else [],
                                         1.0 if found else 0.0))
            if found is None:
                self.missing.append(name)
        return found

    def _rank_places(self, words: list[str], moving: list[str]) -> list[Candidate]:
        users = [u.name for u in self.state.site.users]
        # "the user", "the customer": a user, unless a place is named so ("customer service")
        named = [Candidate(u, 0.9 - 0.01 * i) for i, u in enumerate(users)] \
            if any(w in L.USER_WORDS for w in words) else []
        here = {self.state.workspace_of(self.state.where(o)) for o in moving}
        other = any(w in L.OTHER_WORDS for w in words)
        spaces = [w.name for w in self.state.site.workspaces if not (other and w.name in here)]
        things = [o for o in self.state.objects if o not in moving]
        return _merge(named, self.rank(words, spaces), self.rank(words, things))

    def _targets_of(self, name: str) -> frozenset[str]:
        if N.is_workspace(name):
            ws = next(w for w in self.state.site.workspaces if w.name == name)
            return frozenset(ws.position_names)
        return frozenset({self.state.where(name)})  # type: ignore[arg-type]

    def bin_place(self) -> Place | None:
        ranked = self.rank(list(L.BIN_WORDS[:2]), [w.name for w in self.state.site.workspaces])
        if ranked and ranked[0].score >= MATCH:
            return self._targets_of(ranked[0].name), ranked[0].name
        return None


# --- putting it together ---------------------------------------------------------------------
@dataclass(slots=True)
class _Acc:
    places: list[tuple[float, PlaceGoal]] = field(default_factory=list)
    skills: list[tuple[float, SkillGoal]] = field(default_factory=list)
    previous: list[str] = field(default_factory=list)
    last_place: Place | None = None
    locked: bool = False  # the task says something is locked: "open" means unlock


def _clause_goals(g: Grounder, clause: Clause, acc: _Acc) -> None:
    objs: list[str] = []
    for phrase in list(clause.objects):
        objs += g.objects_for(phrase, acc.previous, clause)
    if not clause.objects and acc.previous and (clause.skill or clause.destination()):
        objs = list(acc.previous)
    objs = list(dict.fromkeys(objs))
    _guards(g, clause, objs, acc)
    skill = clause.skill
    if skill == "open" and (acc.locked or any(w in LOCK_WORDS for o in objs for w in name_words(o))):
        skill = "unlock"
    if skill and objs:
        _skill_goals(clause, skill, objs, acc)
    elif objs and (target := _destination(g, clause, objs, acc)) is not None:
        acc.places += [(clause.order, PlaceGoal(o, target[0], target[1])) for o in objs]
        acc.last_place = target
    elif objs and clause.verb not in (None, "collect", "pick", "gather", "grab", "lift"):
        g.notes.append(f"no destination for {', '.join(objs)} (verb {clause.verb!r})")
    if objs:
        acc.previous = objs


def _skill_goals(clause: Clause, skill: str, objs: list[str], acc: _Acc) -> None:
    by_pronoun = all(not content([w for w in p.words if w not in L.PRONOUNS]) for p in clause.objects)
    if skill in GATING_SKILLS and by_pronoun and any(s.skill == skill for _, s in acc.skills):
        return  # "... locked in with the lock: unlock it": already asked for
    for o in objs:
        acc.skills.append((clause.order, SkillGoal(o, skill, at_goal=clause.there)))


def _destination(g: Grounder, clause: Clause, objs: list[str], acc: _Acc) -> Place | None:
    dest = clause.destination()
    if dest is not None:
        found = g.place(dest, moving=objs)
        if found is not None or dest.prep != "for":
            return found
    if clause.to_user is not None:
        return g.user_place(clause.to_user)
    if clause.there and acc.last_place is not None:
        return acc.last_place
    if clause.dispose:
        return g.bin_place()
    if clause.to_requester or clause.verb in L.TO_REQUESTER_VERBS:
        return g.requester_place()
    return None


def _guards(g: Grounder, clause: Clause, objs: list[str], acc: _Acc) -> None:
    """"from the locked drawer", "from behind the lock", "is locked in with the key box":
    unlock what guards the objects before they are picked."""
    acc.locked = acc.locked or bool(clause.states)
    skill = next((L.STATE_SKILLS[s] for s in clause.states), "unlock")
    segs = [s for s in clause.sources() if s.prep in GUARD_PREPS or clause.states]
    for seg in segs:
        others = [n for n in g.state.objects if n not in objs]
        ranked = g.rank(seg.words, others)
        if not ranked or ranked[0].score < MATCH:
            continue
        target = ranked[0].name
        if not clause.states and seg.prep != "behind" and not LOCK_WORDS & set(name_words(target)):
            continue  # "with the tongs", "in the box": not a guard
        g.mentions.append(Mention(seg.text, "skill_object", [target], ranked[0].score, ranked[1:4]))
        acc.skills.append((clause.order - 0.25, SkillGoal(target, skill, gates=tuple(objs) or (target,))))
        return
    if clause.states:
        _guard_by_name(g, skill, objs, acc, clause.order)


def _guard_by_name(g: Grounder, skill: str, objs: list[str], acc: _Acc, order: float) -> None:
    words = list(L.SKILL_OBJECT_WORDS.get(skill, ()))
    others = [n for n in g.state.objects if n not in objs]
    ranked = g.rank(words, others) if words else []
    if ranked and ranked[0].score >= MATCH:
        target = ranked[0].name
        g.mentions.append(Mention(f"({skill} target)", "skill_object", [target], ranked[0].score,
                                  ranked[1:4]))
        acc.skills.append((order - 0.25, SkillGoal(target, skill, gates=tuple(objs) or (target,))))
    elif objs:
        acc.skills.append((order - 0.25, SkillGoal(objs[0], skill, gates=(objs[0],))))


def _ordered(acc: _Acc) -> tuple[list[PlaceGoal], list[SkillGoal]]:
    """A skill that comes after its object's delivery is done at the destination (and then it
    gates nothing: "move the carton to the dock; once it is there, open it")."""
    placed = {}
    for order, p in acc.places:
        placed.setdefault(p.object, order)
    skills = []
    for order, s in acc.skills:
        after = s.object in placed and placed[s.object] < order
        skills.append(SkillGoal(s.object, s.skill, () if after else s.gates, s.at_goal or after))
    return [p for _, p in acc.places], skills


def ground(task: str, state: WorldState, *, requester: str | None = None,
           embedder: Embedder | None = None) -> Grounding:
    """Goals for `task` in `state`, chosen among the goals the site allows (infer.py); what must
    be acted on and is not present goes to `goals.missing`."""
    from .infer import infer

    t0 = time.perf_counter()
    emb = embedder or default_embedder()
    found = infer(task, state, emb, requester)
    mentions = [Mention(c.phrase, "skill_object" if isinstance(c.goal, SkillGoal) else "object",
                        [c.goal.object], min(c.object_score, c.score) if isinstance(c.goal, SkillGoal)
                        else c.object_score,
                        [Candidate(a.name, a.score) for a in c.object_alternatives[:3]]
                        + [Candidate(a.name, a.score) for a in c.place_alternatives[:3]])
                for c in found.chosen]
    return Grounding(task, found.goals, mentions, found.notes, emb.name,
                     (time.perf_counter() - t0) * 1e3, found.choices, found.confidence, found.ask)


def ground_by_parse(task: str, state: WorldState, *, requester: str | None = None,
                    embedder: Embedder | None = None) -> Grounding:
    """The earlier reading: one parse of the task, phrase by phrase (kept for comparison)."""
    t0 = time.perf_counter()
    g = Grounder(state, embedder or default_embedder(), requester)
    acc = _Acc(locked=bool(re.search(r"\b(locked|unlock)", task.lower())))
    for clause in parse(L.tokens(task)):
        _clause_goals(g, clause, acc)
    places, skills = _ordered(acc)
    if not places and not skills and not g.missing:
        g.missing.append(task.strip()[:80])
        g.notes.append("the task names no object present here")
    goals = build(places, skills, state, g.missing)
    return Grounding(task, goals, g.mentions, g.notes, g.embedder.name,
                     (time.perf_counter() - t0) * 1e3)
