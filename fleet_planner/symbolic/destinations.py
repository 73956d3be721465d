"""Where the things a clause names go, for goal inference (infer.py): the destinations a site
has (every workspace, every user, the requester) scored by the spans that name them, person words
resolved to users, and the defaults when nothing is named.

- A destination preposition counts; a source preposition, or a phrase naming where the object
  already is, does not ("the USB drive on the lectern for the user": not the lectern).
- "There" and "next to it" are the place named last that is not where the thing already is;
  "next to the orchid" is where the orchid stands; "where it was" where the thing before stood;
  "back where it belongs" the workspace whose name stands clearly nearest the thing's; "return
  it" goes to the workspace named for returns; "... And napkins" where the thing before went.
- A person word is the user standing where a nearby span says ("the crew at the engine"), else
  the only user, else the one named before ("she needs it"), else the requester with a low
  confidence; "someone" in "could someone clear our plates" is the one asked, no recipient.
- Without a named place: the requester for a need or a fetch ("me" may be where they said they
  are: "im in seat 3", or the place a condition is said of: "it is stifling in the bay"), a
  bin-like place for a throw-away verb or a waste word ("chuck them in the rubbish"; dishes go
  to the sink), the place a header clause named.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from protocol import names as N

from . import lexicon as L
from .clauses import OBJ_MATCH, PLACE_MATCH, Scorer
from .goals import PlaceGoal
from .spans import ClauseView, Scored, Span
from .words import AT_PREPS, CATEGORIES, DEST_PREPS, SOURCE_PREPS, is_spill, name_words

if TYPE_CHECKING:
    from ..world import WorldState
    from .infer import Inference


class Destinations:
    """The destination reading of the Chooser (infer.py), which holds this state."""

    state: WorldState
    scorer: Scorer
    out: Inference
    users: list[str]
    requester: str | None
    named_places: list[str]
    speaker_at: str | None
    last_person: str | None
    here: str | None
    header: str | None
    last_dest: str | None
    previous: list[str]
    clause_objects: list[str]
    held: list[PlaceGoal]
    places: list[PlaceGoal]

    def to_who_stands_there(self, said: list[str], people: bool, asking: bool = False) -> None:
        """A workspace goal where the one asking stands ("here at the easel", "to my table"):
        their own position, which is in that workspace too, so both readings hold. Only where
        the task speaks as someone ("me", "my", "I", "here"), or, for another user standing there
        alone, where it names a person ("the truckie waiting at the dock needs tape") or the place
        itself asks ("table two wants the check": those sitting there)."""
        mine = self.state.user_position(self.requester) if self.requester and N.is_user(self.requester) \
            else None
        for k, goal in enumerate(self.places):
            if not N.is_workspace(goal.label) or len(goal.targets) < 2:
                continue
            there = [u for u in self.users if self.state.user_position(u) in goal.targets]
            user = self.requester if mine in goal.targets and (asking or _SPEAKING & set(said)) else \
                there[0] if len(there) == 1 and there[0] != self.requester and (people or asking) else None
            if user is None:
                continue
            self.places[k] = PlaceGoal(goal.object, self.user_targets(user), user)
            for c in self.out.chosen:
                c.goal = self.places[k] if c.goal is goal else c.goal
            self.out.notes.append(f"{goal} is where {user} stands: to {user}")

    @property
    def last_place(self) -> str | None:
        """The workspace named last: what "there" means."""
        return self.named_places[-1] if self.named_places else None

    # destinations
    def user_targets(self, user: str) -> frozenset[str]:
        return frozenset({self.state.user_position(user) or ""})

    def ws_targets(self, ws: str) -> frozenset[str]:
        spec = next(w for w in self.state.site.workspaces if w.name == ws)
        return frozenset(spec.position_names)

    def place_for(self, name: str) -> PlaceGoal | None:
        if N.is_user(name):
            return PlaceGoal("", self.user_targets(name), name) if name in self.users else None
        if N.is_position(name):
            return PlaceGoal("", frozenset({name}), name) if self.state.workspace_of(name) else None
        return PlaceGoal("", self.ws_targets(name), name)

    def users_at(self, ws: str) -> list[str]:
        return [u for u in self.users if self.state.workspace_of(self.state.user_position(u)) == ws]

    def person_at(self, view: ClauseView, person: Span) -> str | None:
        """"the kid in seat three" where no user stands: the workspace stands for them (so
        "..., pass them the clicker" takes it there)."""
        after = view.spans[person.index + 1:person.index + 2]
        if after and after[0].prep in AT_PREPS and after[0].place_score >= 0.9 and \
                N.is_workspace(ws := after[0].places[0].name) and not self.users_at(ws):
            return ws
        return None

    def person_user(self, view: ClauseView, span: Span | None) -> tuple[str | None, float]:
        """A person word resolves to a user: the one standing where a nearby span says, else
        the only user, else the requester (low confidence: several users could be meant)."""
        if not self.users:
            return None, 0.0
        if span is not None and set(span.words) <= PERSON_PRONOUNS | _SUBJECTS and self.last_person:
            return self.last_person, 0.8  # "the student in seat two ... she needs it now"
        own = [w for w in span.words if not self.scorer.is_person(w)] if span is not None else []
        if own:  # "engine bay crew": the words before the person word say where they are
            ranked = self.scorer.rank(own, self.scorer.spaces)
            here = self.users_at(ranked[0].name) if ranked and ranked[0].score >= PLACE_MATCH else []
            if here:
                return here[0], 0.9
        if span is not None:
            for s in view.spans[span.index + 1:span.index + 3]:
                if s.prep in AT_PREPS and s.place_score >= PLACE_MATCH:
                    here = self.users_at(s.places[0].name)
                    if here:
                        return here[0], 0.9
        if len(self.users) == 1:
            return self.users[0], 0.9
        others = [u for u in self.users if u != self.requester]
        if len(others) == 1 and span is not None and _possessed(view, span):
            return others[0], 0.6  # "pass the knife to my colleague": not the one asking
        after = view.spans[span.index + 1:span.index + 2] if span is not None else []
        if len(others) == 1 and self.requester and any(
                s.prep in AT_PREPS and s.place_score < PLACE_MATCH for s in after):
            return others[0], 0.5  # "the person standing over by the door": someone the speaker sees
        return self.requester, 0.45

    def _ranked_places(self, view: ClauseView, objs: list[str], spans: list[Span]) -> list[Scored]:
        # where they are now (all of them: "the papers ... into the cupboard" may be the ream
        # standing there and the documents, which are not)
        here = set.intersection(*({self.state.workspace_of(self.state.where(o))} for o in objs)) \
            if objs else set()
        # "the gown and the pillow on the bed both away in the wardrobe": where one of the
        # clause's objects stands, when another place is named, says where it is for all
        beside = {self.state.workspace_of(self.state.where(o)) for o in self.clause_objects} - here
        elsewhere = any(c.score >= PLACE_MATCH and c.name not in here | beside
                        for s in spans if s.prep in DEST_PREPS for c in s.places[:1])
        ranked: dict[str, float] = {}
        for s in spans:
            if s.prep in SOURCE_PREPS or s.prep == "not" or s.person or s.speaker:
                continue
            weight = 1.0 if s.prep in DEST_PREPS or kept_with(view, s) else 0.85
            for c in s.places:
                if (c.name in here or (elsewhere and s.prep in AT_PREPS and c.name in beside)) \
                        and not N.is_position(c.name):
                    continue  # where it is now: a source phrase, not where it goes
                ranked[c.name] = max(ranked.get(c.name, 0.0), c.score * weight)
            if s.prep in _BY_A_THING and s.place_score < PLACE_MATCH and s.obj_score >= 0.8 and \
                    s.objects[0].name not in objs:
                # "could the can be next to the orchid": where that thing stands
                ws = self.state.workspace_of(self.state.where(s.objects[0].name))
                if ws is not None and ws not in here:
                    ranked[ws] = max(ranked.get(ws, 0.0), 0.9 * s.obj_score)
        return sorted((Scored(n, v) for n, v in ranked.items()), key=lambda c: -c.score)

    def destination(self, view: ClauseView, objs: list[str], own: list[Span], others: list[Span]
                    ) -> tuple[str | None, float, list[Scored], str]:
        """(place name, score, runner-ups, why) for objects, from the spans that may name it:
        those after the object phrase first, then the others of the clause."""
        best = self._ranked_places(view, objs, own)
        if not best or best[0].score < PLACE_MATCH:
            best = self._ranked_places(view, objs, others) or best
        if (not best or best[0].score < PLACE_MATCH) and view.there and self.last_place:
            # "out of paper at the printer; a pack is in the cupboard; get it over there": the
            # place named last that is not where the thing already is
            now = {self.state.workspace_of(self.state.where(o)) for o in objs}
            there = next((p for p in reversed(self.named_places) if p not in now), self.last_place)
            return there, 0.8, best, "named place (there)"
        if (not best or best[0].score < PLACE_MATCH) and view.where_was and (was := self._was(objs)):
            return was, 0.7, best, "where the thing before stood"
        if (not best or best[0].score < PLACE_MATCH) and view.home and (home := self._home(objs)):
            return home, 0.6, best, "where its kind is kept"
        # "could someone clear our plates": the one asked to do it, no recipient; "Miss says
        # the cup goes back on seat 2": the one who said it
        person = next((s for s in view.spans if s.person and not (
            s.prep is None and set(s.words) <= _AGENTS) and not _reporter(view, s)), None)
        beneficiary = person is not None and person.prep == "for" and not any(
            s.index == person.index + 1 and s.prep in AT_PREPS for s in view.spans)
        if best and best[0].score >= PLACE_MATCH and person is not None and not beneficiary:
            user, conf = self.person_user(view, person)
            if user is not None and self.state.workspace_of(self.state.user_position(user)) == best[0].name:
                return user, conf, best, f"person {' '.join(person.words)!r} at {best[0].name}"
        if best and best[0].score >= PLACE_MATCH:
            name = best[0].name
            if N.is_user(name):
                return name, best[0].score, best[1:], "named user"
            return name, best[0].score, best[1:], "named place"
        if self.last_person and _recipient_pronoun(view) and (
                person is None or set(person.words) <= PERSON_PRONOUNS):
            # "the kid in seat 2 wants the slideshow, give her the clicker"
            return self.last_person, 0.8, best, "the person named before"
        if person is not None:
            user, conf = self.person_user(view, person)
            others = [u for u in self.users if u != user]
            if user == self.requester and len(others) == 1 and all(
                    self.state.where(o) == self.state.user_position(user) for o in objs):
                user, conf = others[0], 0.45  # "she needs it", and the one asking has it already
            if user is not None:
                return user, conf, best, f"person {' '.join(person.words)!r}"
        t = view.tokens
        if view.verb in _NAMING_VERBS and not any(t[i:i + 2] in (["to", "me"], ["to", "us"]) for i in
                                                  range(len(t))) and len(named := [
                w.name for w in self.state.site.workspaces
                if any(word.startswith(view.verb.removesuffix("e")) for word in name_words(w.name))]) == 1:
            # "return it for me": the returns desk; "to be stored away": the storage
            return named[0], 0.7, best, "the place the verb names"
        if view.verb is None and view.tokens[:1] == ["and"] and self.last_dest and not view.requester:
            return self.last_dest, 0.7, best, "where the thing before goes"  # "... And napkins"
        if view.requester and self.here and not set(view.tokens) & _ME:
            return self.here, 0.8, best, "where the speakers said they are"
        if view.requester and self.requester:
            return self._mine(objs), 0.9, best, "the requester"
        if view.dispose or view.verb == "clear":
            # "the paper cups in the bin": a waste word said sends even dishes to the bin
            dishes = any(self.is_dish(o) for o in objs) and not set(view.tokens) & set(L.BIN_WORDS)
            if dishes and (sink := self.washing_place()):
                return sink, 0.8, best, "thrown away"
            # each waste word on its own: "bin trash" as one phrase half-matches "ws_bin"
            bins = max((self.scorer.rank([w], self.scorer.spaces) for w in L.BIN_WORDS[:2]),
                       key=lambda r: r[0].score if r else 0.0)
            if not dishes and bins and bins[0].score >= PLACE_MATCH:
                return bins[0].name, 0.8, bins[1:], "thrown away"
        fetch = view.need or view.verb in L.TO_REQUESTER_VERBS or view.verb in ("find", None, "rush")
        if view.verb is None and not view.need and all(is_spill(o) for o in objs):
            fetch = False  # "sticky juice all over the table": nobody fetches a spill
        if self.header and view.verb is None and not view.requester:
            return self.header, 0.7, best, "named place (the clause before)"
        if fetch and self.requester:
            return self._mine(objs), 0.7, best, "fetched for the requester"
        return None, 0.0, best, ""

    @staticmethod
    def is_dish(obj: str) -> bool:
        return any(w in CATEGORIES["dishes"] for w in name_words(obj))

    def washing_place(self) -> str | None:
        """Where used dishes go: the workspace named for dishes or a sink, if one is."""
        ranked = self.scorer.rank(["dish", "sink"], self.scorer.spaces)
        return ranked[0].name if ranked and ranked[0].score >= PLACE_MATCH else None

    def _was(self, objs: list[str]) -> str | None:
        """Where the objects the clause before named stood at the start, if not these."""
        now = {self.state.workspace_of(self.state.where(o)) for o in objs}
        was = {self.state.workspace_of(self.state.where(o)) for o in self.previous if o not in objs}
        return was.pop() if len(was) == 1 and not was & now else None

    def _home(self, objs: list[str]) -> str | None:
        """The workspace whose name stands clearly nearest to the things' names ("the chemistry
        book" and the science shelf), other than where they are now."""
        now = {self.state.workspace_of(self.state.where(o)) for o in objs}
        words = [w for o in objs for w in name_words(o) if not w.isdigit()]
        ranked = [c for c in self.scorer.rank(words, self.scorer.spaces) if c.name not in now]
        if ranked and ranked[0].score >= HOME_MIN and (
                len(ranked) == 1 or ranked[0].score - ranked[1].score >= HOME_MARGIN):
            return ranked[0].name
        return None

    def _mine(self, objs: list[str]) -> str:
        """Where "me" is: the requester, or the workspace they said they are at (unless what
        they want already stands there: "notes 1, please. I am at the shelf")."""
        at = self.speaker_at
        if at and not any(self.state.workspace_of(self.state.where(o)) == at for o in objs):
            return at
        return self.requester  # type: ignore[return-value]

    def _joint(self, view, span, objs, own, others, first):
        """Object and destination chosen together: a near-tied object that the text sends
        somewhere (it is not there yet) beats one with nowhere to go ("the confidential papers
        ... in the cupboard": the documents, not the ream already in the cupboard)."""
        best = (objs, *first)
        for alt in span.objects[1:3]:
            if alt.score < max(OBJ_MATCH, span.obj_score - 0.05):
                break
            found = self.destination(view, [alt.name], own, others)
            if found[0] is not None and found[3].startswith("named"):
                return ([alt.name], *found)
        return best

    def _already_there(self, objs: list[str], spans: list[Span]) -> bool:
        """"leave the drive on the lectern" when it is on the lectern: nothing to do, said so."""
        here = {self.state.workspace_of(self.state.where(o)) for o in objs}
        named = [s.places[0].name for s in spans if s.prep in DEST_PREPS
                 and s.place_score >= PLACE_MATCH and s.places[0].name in here]
        for o in objs if named else []:
            self.out.notes.append(f"{o} is already at {named[0]}")
            self.held.append(PlaceGoal(o, self.ws_targets(named[0]), named[0]))
        return bool(named)


PERSON_PRONOUNS = frozenset({"her", "him", "them"})
_SUBJECTS = frozenset({"she", "he", "they"})
_AGENTS = frozenset({"someone", "somebody", "anyone", "anybody", "you"})
_ME = L._w("me i my mine myself")
_SPEAKING = _ME | L._w("here we us our ours")  # the one asking speaks of themselves


def _possessed(view: ClauseView, span: Span) -> bool:
    """"my colleague", "our boss": a person of the speaker's, so someone else."""
    t = view.tokens
    return any(t[i] in ("my", "our") and t[i + 1] in span.words for i in range(len(t) - 1))


_KEEPING = L._w("put place set leave keep store file shelve stack")
_NAMING_VERBS = L._w("return recycle wash charge store")  # a workspace may be named for them
_BY_A_THING = L._w("to beside near by next onto")
HOME_MIN, HOME_MARGIN = 0.3, 0.1  # "where it belongs": one workspace clearly nearest its name


def names_no_place(span: Span) -> bool:
    """A phrase that sends a thing to a place that is none here ("in the fridge", no fridge)."""
    return span.prep in DEST_PREPS - {"for"} and not span.person and span.place_score < PLACE_MATCH \
        and span.obj_score < OBJ_MATCH


def _reporter(view: ClauseView, span: Span) -> bool:
    """The person span is the subject of a reporting verb: "Miss says ...", "the nurse said"."""
    toks = view.tokens
    at = next((i for i in range(len(toks) - 1) if toks[i] == span.words[-1]), None)
    return span.prep is None and at is not None and toks[at + 1] in L.REPORTING


def kept_with(view: ClauseView, span: Span) -> bool:
    """"put it with the history books": where those stand, once the object is said ("it")."""
    return span.prep == "with" and view.pronoun and view.verb in _KEEPING and \
        span.place_score >= PLACE_MATCH


def _recipient_pronoun(view: ClauseView) -> bool:
    """"give her the clicker", "hand him one", "could it be given to her": the recipient is a
    person named before."""
    t = view.tokens
    return any(w in PERSON_PRONOUNS and i and (L.verb_stem(t[i - 1]) in L.TO_REQUESTER_VERBS or (
        t[i - 1] == "to" and w != "them")) for i, w in enumerate(t))
