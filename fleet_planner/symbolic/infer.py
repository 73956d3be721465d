"""Goal inference as a choice among the goals this site allows, for tasks worded as people write.

The task text is cut into clauses (parse.split_clauses) and each clause into spans: runs of
content words, each opened by the preposition before it (or by none: the verb's object, a
subject). Every span is scored against every object and every workspace (shared name words,
plural- and stem-tolerant, initials "the OR", category words "the trash"; and MiniLM sentence
similarity, or a WordNet relation: wordnet.py, "spanner" for the wrench, whichever is higher),
and the clause keeps its markers: the verb, a need ("needs",
"I'd like", "could I have", "where is"), the requester ("me", "I need"), person words (roles:
"the surgeon", "the crew at the engine"), a pronoun, a throw-away verb. discourse.py reads
the clauses against each other first (topics, lists, "the other one", described objects).

Candidate goals are then enumerated per object span: the best objects (all within a margin for
plurals and categories) times the destinations this site has (every workspace, every user,
the requester), each destination scored by the spans that name it (a destination preposition
counts, a source preposition or a phrase naming where the object already is does not: that is
where it is now; destinations.py). A clause with a skill verb gives skill goals instead (the robots' own skill
names count as verbs; a verb for an action no robot here has gives a skill goal that
feasibility answers with LoSError). Goals already holding at the start are never chosen: the
next destination is, and a note says so.

Each goal keeps its runner-ups and a confidence from the margin between the best and the next
candidate; `Inference.choices` lists alternative goal sets, best first, for a question to the
operator when the confidence is low (readings.py) or two readings nearly tie. Where a trained
ranker is cached and opted in (ranker.py), it may replace a goal by a runner-up; where a trained
calibrator is (calibration.py), the confidence is its probability that the goal set is right.

An action no robot has, asked on nothing present ("vacuum under the bed"), is kept in
`GoalSet.actions` (LoSError from feasibility), not taken for a missing object. An abstraction
("we need the space") is never a missing object, and an object no robot can lift is LoL even
when the place it should go is no place here.

Requests that ask without a verb of moving: a shortage said of a place ("table two has no salt",
"we're out of tape at rack A") sends the thing there; an obligation ("the piano has to come off
the stage", "each is to be stowed in the bay", "is due back in pharmacy") is a request; a
complaint that asks for nothing ("the wine glass has water marks all over it", "there's a sticky
puddle on the table", "the cap is far too tight") asks for the skill that puts it right (dirty
dishes on a table are cleared to the sink), and one that says where a thing stands ("the car on
the lift squeaks. The oil can is on the bench") wants it where the trouble is, where nothing else
was asked. An object sent somewhere twice ends where it was sent last.

What is read once every clause was (rereading.py): where no clause gave a goal, a complaint's
remedy, a thing said to stand at a place ("the handset, it's in the hall"); where every goal read
holds already, the one other place named, else the unknown place it was sent to is missing.

A phrase that names nothing here ("the whiteboard pen") is the missing one (LoOError), but the
objects nearest it (`GUESS_MIN`) become further readings after "missing: ..." in `choices`: a
mission asks the operator, and the llm+p backend lets its model choose among them.

Who asks and what they will do themselves: "im in seat 2" makes the user standing there the one
asking (or, where no user stands, that place what "me" means); "I need to sign them", "I'd like
to read it" is the speaker's own action, no goal beside what they ask for (a thing asked for
that is absent is then the missing one); "she needs it" is the person named before.
"""

from __future__ import annotations

from dataclasses import replace

from protocol import names as N

from ..world import WorldState
from . import calibration, discourse, part_words, ranker, wordnet
from . import lexicon as L
from .clauses import OBJ_MATCH, PLACE_MATCH, Scorer
from .destinations import PERSON_PRONOUNS, kept_with, names_no_place
from .embeddings import Embedder
from .feasibility import too_heavy_to_move
from .goals import GoalSet, PlaceGoal, SkillGoal, build
from .located import absent_phrase, after_article, listed_absent
from .readings import (
    GUESS_MIN,
    MAX_GUESSES,
    GoalChoice,
    Inference,
    margin_confidence,
    readings,
)
from .rereading import Rereading
from .spans import ClauseView, Scored, Span
from .words import (
    ACTION_VERBS,
    AT_PREPS,
    DEST_PREPS,
    LOCK_WORDS,
    MORE_TRANSPORT,
    OBJECT_PREPS,
    SOURCE_PREPS,
    STOP,
    is_spill,
    name_words,
)

PLURAL_MARGIN = 0.12  # plurals and category words take every object this close to the best


class Chooser(Rereading):
    def __init__(self, state: WorldState, scorer: Scorer, requester: str | None) -> None:
        self.state = state
        self.scorer = scorer
        self.out = Inference(GoalSet())
        self.users = [u.name for u in state.site.users]
        self.requester = requester if requester in self.users else (self.users[0] if self.users else None)
        if self.requester is None and any(w.name == "ws_ground" for w in state.site.workspaces):
            self.requester = "ws_ground"  # no user: 'me' is taken to be on the ground
            self.out.notes.append("'me' is taken to be on ws_ground (no requester or user given)")
        self.places: list[PlaceGoal] = []
        self.skills: list[SkillGoal] = []
        self.own: list[SkillGoal | str] = []  # the speaker's own actions ("I need to scan them")
        self.asked = False  # some clause asks for a thing ("get me scissors, I need to cut...")
        self.actions: list[str] = []
        self.previous: list[str] = []
        self.clause_objects: list[str] = []  # every object the clause being read names
        self.locked = False  # the task says something is locked: "open it" means unlock
        self.placed: set[str] = set()  # objects given a destination so far
        self.held: list[PlaceGoal] = []  # goals read from the text that hold already
        self.named_places: list[str] = []  # every workspace named so far, in order
        self.last_dest: str | None = None  # where the text last sent something, by name
        self.unskilled: set[int] = set()  # skill goals a need asked that no robot here has
        self.sent: set[str] = set()  # objects the text itself sends somewhere (not a default)
        self.speaker_at: str | None = None  # "im in seat 3", where no user stands
        self.last_person: str | None = None  # the user a located person word named last
        self.task_parts: set[str] = set()  # words after a determiner: "the cap", not "shrink wrap"
        self.dangling: list[str] = []  # objects the clause before left with nowhere to go
        self.mentioned: list[str] = []  # every object the last clause naming some named
        self.here: str | None = None  # "nurse station here, we have run out of needles"
        self.header: str | None = None  # "for the display in the hall: the helmet and the axe"
        self.described: list[tuple[ClauseView, list[str]]] = []  # clauses that ask for nothing
        self.skills_here = {s for r in state.robots.values() for s in r.skills}
        self.listed_absent: list[str] = []  # "the stapler and the scissors": LoO beside goals

    # objects
    def objects_of(self, span: Span, view: ClauseView) -> list[Scored]:
        if not span.objects or span.obj_score < OBJ_MATCH:
            return []
        named = name_words(span.objects[0].name)
        plural = span.plural or span.category is not None or any(
            L.is_plural_word(w) and w not in named for w in span.words[-1:])
        if not plural:
            return self._where_said(span, view)
        cut = max(OBJ_MATCH, span.obj_score - PLURAL_MARGIN)
        chosen = [c for c in span.objects if c.score >= cut]
        # "the trash from the dining table": the ones standing where the source phrase says
        sources = {s.places[0].name for s in view.spans if s.prep in SOURCE_PREPS | AT_PREPS
                   and s is not span and s.place_score >= PLACE_MATCH}
        there = [c for c in chosen if self.state.workspace_of(self.state.where(c.name)) in sources]
        return there or chosen

    def _where_said(self, span: Span, view: ClauseView) -> list[Scored]:
        """Of near-tied objects, the one standing where a source phrase says ("the device
        from my desk": the laptop there, not the stapler in the cupboard)."""
        near = [c for c in span.objects if c.score >= span.obj_score - 0.05 and c.score >= OBJ_MATCH]
        # "the stand and the music": not the one another phrase of the clause names surely
        sure = {s.objects[0].name for s in view.spans if s is not span and s.prep is None
                and s.obj_score >= OBJ_MATCH
                and (len(s.objects) < 2 or s.objects[1].score < s.obj_score - 0.1)}
        if len(near) > 1 and (rest := [c for c in near if c.name not in sure]):
            near = rest
            if len(near) == 1:
                return near
        sources = {s.places[0].name for s in view.spans if s.prep in SOURCE_PREPS | AT_PREPS
                   and s is not span and s.place_score >= PLACE_MATCH}
        there = [c for c in near if self.state.workspace_of(self.state.where(c.name)) in sources]
        if len(there) > 1:  # "cloth by the sink, put on shelf": the place said right after it
            after = {s.places[0].name for s in view.spans if s.index == span.index + 1}
            there = [c for c in there if self.state.workspace_of(self.state.where(c.name)) in after]
        return there[:1] if len(near) > 1 and len(there) == 1 else span.objects[:1]

    def object_spans(self, view: ClauseView) -> list[Span]:
        """Spans that name what is acted on: no preposition (or "for"/"of"/"with", or a source
        preposition naming an object: "pour from one beaker"), an object better than a place."""
        out = []
        for s in view.spans:
            if s.person and s.obj_score < 0.8:
                continue
            if discourse.part_only(s):
                continue  # "take the screws out of it": the hinge is unscrewed, not the screws
            if kept_with(view, s):
                continue
            # "that ink cartridge sitting at the printer": a thing, however near the model puts
            # it to a place that shares none of its words
            better = s.obj_score >= OBJ_MATCH and (s.obj_score >= s.place_score - 0.05 or (
                s.prep is None and s.index == 0 and not set(s.words) & set(name_words(s.places[0].name))))
            if better and (s.prep is None or (s.prep in OBJECT_PREPS and s.obj_score >= 0.7)):
                out.append(s)
        if not out:  # "pour from one beaker to the other"
            out = [s for s in view.spans if s.prep in SOURCE_PREPS | {"on", "in", "at"}
                   and not s.person and not s.category and s.place_score < 0.95
                   and s.obj_score >= 0.7 and s.obj_score >= s.place_score - 0.05]
        return out

    def clause(self, view: ClauseView) -> None:
        self.asked = self.asked or (not view.own and (view.need or view.verb in L.TRANSPORT_VERBS))
        if view.negated:
            self.out.notes.append(f"not to be done: {' '.join(view.tokens)!r}")
            return
        for s in view.spans:
            if s.person and not set(s.words) <= PERSON_PRONOUNS:
                user, conf = self.person_user(view, s)
                self.last_person = user if conf >= 0.9 else self.person_at(view, s) or self.last_person
        if view.tokens[-1:] == ["here"] and len(view.spans) == 1 and view.verb is None and \
                view.spans[0].place_score >= 0.9 and not N.is_user(view.spans[0].places[0].name):
            self.here = view.spans[0].places[0].name  # "nurse station here": who is speaking
            return
        if view.statement and view.tokens[:1] == ["it"] and view.tokens[1:2] in (["is"], ["s"]) and \
                view.tokens[2:3] and view.tokens[2] not in L.PREPS | STOP and len(at := {
                    s.places[0].name for s in view.spans if s.prep in ("in", "at")
                    and s.place_score >= 0.9 and N.is_workspace(s.places[0].name)}) == 1:
            self.here = at.pop()  # "it is stifling in the engine bay, we could do with the fan"
            return
        spans = self.object_spans(view)
        groups = [(s, [c.name for c in self.objects_of(s, view)]) for s in spans]
        groups = [(s, objs) for s, objs in groups if objs]
        if groups and (view.verb in L.TRANSPORT_VERBS or view.need) and not view.statement and \
                (absent := listed_absent(view, [s for s, _ in groups])) is not None:
            self.out.missing.append(" ".join(absent.words))
            self.listed_absent.append(self.out.missing[-1])
        dangling, self.dangling = self.dangling, []
        dangling = [o for o in dangling if all(o not in objs for _, objs in groups)]
        if groups and dangling and not view.statement and not view.skill:
            # "tidy the bench, the flower pot and the bag of seeds can both go in the shed"
            groups.insert(0, (None, dangling))
        self.clause_objects = [o for _, objs in groups for o in objs]
        if not groups and (view.pronoun or discourse.elliptic(view)) and self.previous:
            # "the towel and the bathrobe are in the bathroom, I'd like both of them"
            plural = set(view.tokens) & _PLURAL_PRONOUNS and len(self.mentioned) > 1
            groups = [(None, list(self.mentioned if plural else self.previous))]
        elif groups and view.pronoun and self.previous and all(
                s is not None and s.prep == "with" for s, _ in groups):
            groups = [(None, list(self.previous)), *groups]  # "bring it with some napkins"
        elif groups and view.pronoun and self.previous and groups[0][0] is not None and (any(
                s.prep in DEST_PREPS and s.place_score >= PLACE_MATCH for s in view.spans
                if s.index < groups[0][0].index) or _verb_then_pronoun(view, groups[0][0])) \
                and not set(self.previous) & set(groups[0][1]):
            # "set it down on their table, and the salt with it", "bring it here, and the salt
            # too": "it" is sent first
            groups = [(None, list(self.previous)), *groups]
        if not groups and view.skill == "wipe" and (spills := self._spills(view)):
            groups = [(None, spills)]  # "could one of you mop that up": the spill here
        if view.verb is None and not view.skill:
            self.described.append((view, [o for _, objs in groups for o in objs]))
        header, self.header = self.header, None
        if not groups and view.need and view.verb is None and view.spans and view.spans[0].prep is None \
                and view.spans[0].place_score >= 0.9 and not view.spans[0].person and \
                N.is_workspace(view.spans[0].places[0].name):
            self.header = view.spans[0].places[0].name  # "the ward is asking for two things: ..."
            self.named_places.append(self.header)
            return
        if not groups and view.need and view.verb is None and view.pronoun and (
                person := next((s for s in view.spans if s.person), None)) is not None:
            user, conf = self.person_user(view, person)
            if user is not None and conf >= 0.9:
                self.header = user  # "the librarian at the returns desk wants both of them: ..."
                return
        if not groups and view.verb is None and not view.need and not view.statement and (
                at := [s.places[0].name for s in view.spans if s.prep in AT_PREPS | DEST_PREPS
                       and s.place_score >= 0.9 and not N.is_user(s.places[0].name)]):
            self.header = at[-1]  # "for the open day display in the hall:" and then the list
            return
        if header and groups:
            self.header = header  # for this clause's destination only
        if not groups and view.statement and (said := [s for s in view.spans if not s.person
                                                       and s.obj_score >= OBJ_MATCH]):
            self.previous = self.mentioned = [said[0].objects[0].name]  # "done with the clicker"
            return
        if not groups:
            self._nothing(view)
            return
        for k, (span, objs) in enumerate(groups):
            nxt = groups[k + 1][0].index if k + 1 < len(groups) and groups[k + 1][0] else 99
            start = span.index + 1 if span is not None else 0
            own = [s for s in view.spans if start <= s.index < nxt and s not in spans]
            others = [s for s in view.spans if s not in spans and s not in own]
            # "... before it can be used on the patient": when, not what, is said there
            if not view.statement and not (view.subordinate and view.verb is None and not view.need):
                self._goals(view, span, objs, own, others)
            if not _about_the_speaker(view, self.scorer.nouns):
                self.previous = objs
        if groups:
            self.mentioned = [o for _, objs in groups for o in objs]
        # the statement's own subject: "the sample tray under the hood is...", "cup 1 is..."
        # (not "cutting the bread I left the blade")
        # (over a later phrase only when that one names its object less surely: "the bundle is
        # locked in with the security tag: unlock it" means the tag)
        subjects = [(s, objs) for s, objs in groups if s is not None and s.prep is None
                    and s.index == 0 and (view.tokens[0] in L.DETERMINERS or s.obj_score >= 0.9)]
        later = [s.obj_score for s, _ in groups[1:] if s is not None]
        if view.statement and subjects and later and subjects[0][0].obj_score >= max(later) + 0.1 \
                and not _about_the_speaker(view, self.scorer.nouns):
            self.previous = subjects[0][1]  # "the sample tray under the hood is crusted. Give it a clean"

    def _nothing(self, view: ClauseView) -> None:
        """A clause that acts but names no object present: LoO for its best object phrase,
        unless its action is one no robot here has: "vacuum the floor", "water the plants" are
        LoS (nothing could do them even if the thing were here)."""
        acting = view.verb is not None or view.need
        phrases = [s for s in view.spans if s.prep in (None, "for", "of") and not s.person
                   and s.place_score < PLACE_MATCH]
        # "any chance you could find the scissors": the scissors, not the chance
        things = [s for s in phrases if wordnet.is_thing(wordnet.default(), s.words[-1:])]
        # one after an article first: "whoever borrowed the hole punch" misses the punch
        led = after_article(view.tokens)
        things.sort(key=lambda s: s.words[0] not in led)
        if view.action and view.action not in self.skills_here and not view.statement:
            (self.own if view.own else self.actions).append(view.action)
        elif acting and things:
            self.out.missing.append(" ".join(things[0].words))
            self._guess(view, things[0])
        elif acting and phrases:  # "we need the space for the dancers": no thing to act on
            self.out.notes.append(f"{' '.join(phrases[0].words)!r} names no thing")

    def _guess(self, view: ClauseView, span: Span) -> None:
        """The objects nearest a phrase that names none, each sent where the clause says."""
        for c in [c for c in span.objects if c.score >= GUESS_MIN and not is_spill(c.name)][:MAX_GUESSES]:
            name = self.destination(view, [c.name], [], view.spans)[0]
            if name is not None and (target := self.place_for(name)) is not None and \
                    not self._holds(goal := PlaceGoal(c.name, target.targets, target.label)):
                self.out.guesses.append([str(goal)])

    def _goals(self, view: ClauseView, span: Span | None, objs: list[str], own: list[Span],
               others: list[Span]) -> None:
        dest_spans = own + others
        phrase = " ".join(span.words) if span is not None else "it"
        alts = [c for c in (span.objects if span else []) if c.name not in objs]
        obj_conf = min(1.0, margin_confidence(span.objects, span.obj_score)) if span else 0.8
        skill = self._skill(view, objs)
        self._guards(view, objs)
        if skill is not None:
            for o in objs:
                goal = self._skill_goal(o, skill, objs)
                if (view.there or o in self.placed) and not view.before and not goal.gates:
                    goal = SkillGoal(goal.object, goal.skill, at_goal=True)
                self.out.chosen.append(GoalChoice(goal, span.obj_score if span else 0.8, obj_conf,
                                                  phrase, alts))
                (self.own if view.own else self.skills).append(goal)
                if view.need and skill not in self.skills_here:
                    self.unskilled.add(id(goal))  # "it needs washing, take it to the sink"
            here = {self.state.workspace_of(self.state.where(o)) for o in objs}
            if skill == "pour" or not any(
                    s.prep in DEST_PREPS and s.place_score >= 0.7 and s.places[0].name not in here
                    for s in dest_spans):  # "the lock on the packing table, unlock it"
                return  # (poured "into the sink" is where it is poured, not carried)
        objs = [o for o in objs if not is_spill(o)]  # a spill is wiped, never carried
        if not objs:
            return
        name, score, ranked, why = self.destination(view, objs, own, others)
        if span is not None and len(objs) == 1 and (name is None or not why.startswith("named")):
            objs, name, score, ranked, why = self._joint(view, span, objs, own, others,
                                                         (name, score, ranked, why))
        if name is None and self._already_there(objs, dest_spans):
            return
        if name is None:
            fetching = view.need or view.verb in L.TO_REQUESTER_VERBS
            unknown = [s for s in dest_spans if names_no_place(s)
                       # "fetch me the cup on the windowsill": where it is, no destination
                       and not (fetching and span is not None and s.index == span.index + 1
                                and s.prep in AT_PREPS)]
            if skill is None and unknown and all(too_heavy_to_move(self.state, o) for o in objs):
                self._too_heavy(objs, phrase, " ".join(unknown[-1].words))
            elif skill is None and unknown:  # "put the remote in the fridge", and no fridge here
                self.out.missing.append(" ".join(unknown[-1].words))
            elif skill is None and "up" in view.tokens and view.verb in MORE_TRANSPORT and \
                    view.verb not in L.TRANSPORT_VERBS:
                self.actions.append(f"{view.verb} up")  # "roll the hose up": shaping, no move
            elif skill is None and view.verb == "leave":
                self.out.notes.append(f"{', '.join(objs)} left where it is")  # "leave the fan, but ..."
            elif skill is None:
                self.out.notes.append(f"no destination for {', '.join(objs)}")
                self.dangling = [o for o in objs if o not in self.placed]
            return
        target = self.place_for(name)
        if target is None:
            return
        self.last_dest = name if why.startswith("named") else self.last_dest
        if why.startswith(_SAID):
            self.sent.update(objs)
        dest_conf = margin_confidence([Scored(name, score), *ranked], score) if why.startswith("named") \
            else score
        for o in objs:
            goal = PlaceGoal(o, target.targets, target.label)
            said = why.startswith(_SAID) or (why == "the requester" and {"me", "us"} & set(view.tokens))
            if any(g.object == o for g in self.places) and not said:
                continue  # "... could it be given to her": no default over a place said before
            self._forget_place(o)  # said again later: the later place stands
            if self._holds(goal):
                self.out.notes.append(f"{o} is already at {name}: that phrase says where it is")
                self.held.append(goal)
                continue
            self.out.chosen.append(GoalChoice(goal, score, min(obj_conf, dest_conf),
                                              f"{phrase} -> {why}", alts, ranked,
                                              span.obj_score if span else 1.0))
            self.places.append(goal)
            self.placed.add(o)

    def own_actions(self) -> None:
        """What the speaker says they will do is no goal beside what they ask for ("bring the
        documents over, I have to sign them"); alone ("I need to label notes 1"), it is asked."""
        if not self.own:
            return
        if self.places or self.skills or self.actions or self.held or self.out.missing or self.asked:
            done = {id(g) for g in self.own}
            self.out.chosen = [c for c in self.out.chosen if id(c.goal) not in done]
            said = [g if isinstance(g, str) else f"{g.skill} {g.object}" for g in self.own]
            self.out.notes.append(f"the speaker's own action, not asked: {', '.join(said)}")
            return
        self.skills += [g for g in self.own if not isinstance(g, str)]
        self.actions += [g for g in self.own if isinstance(g, str)]

    def _forget_place(self, obj: str) -> None:
        """"the thermometer is due in pharmacy, and the blood sample, that one has to go to the
        OR": an object given a place twice ends where it was sent last."""
        self.places = [g for g in self.places if g.object != obj]
        self.out.chosen = [c for c in self.out.chosen
                           if not (isinstance(c.goal, PlaceGoal) and c.goal.object == obj)]

    def _too_heavy(self, objs: list[str], phrase: str, where: str) -> None:
        """"lift my suitcase out and put it by the door", no door here: no robot can move the
        suitcase anywhere, so that (LoL), not the place, is what makes the task impractical."""
        self.out.notes.append(f"{where!r} names no place here, and no robot can move "
                              f"{', '.join(objs)} anywhere")
        for o in objs:
            elsewhere = frozenset(p for w in self.state.site.workspaces for p in w.position_names
                                  if p != self.state.where(o))
            goal = PlaceGoal(o, elsewhere, "anywhere")
            self.out.chosen.append(GoalChoice(goal, 0.0, 0.3, f"{phrase} -> anywhere ({where!r} "
                                              "is no place here)"))
            self.places.append(goal)

    def _guards(self, view: ClauseView, objs: list[str]) -> None:
        """"from behind the locker lock": unlock the lock before the objects are picked."""
        for s in view.spans:
            lock = s.objects[0].name if s.objects else ""
            if s.prep == "behind" and s.obj_score >= 0.8 and set(name_words(lock)) & LOCK_WORDS:
                goal = SkillGoal(lock, "unlock", gates=tuple(objs))
                self.out.chosen.append(GoalChoice(goal, s.obj_score, 0.9, s.text))
                self.skills.append(goal)

    def _skill_goal(self, obj: str, skill: str, objs: list[str]) -> SkillGoal:
        """Unlocking a padlocked crate unlocks the lock standing with it, before the crate moves."""
        if skill == "unlock" and not set(name_words(obj)) & LOCK_WORDS:
            here = self.state.where(obj)
            lock = next((o for o in self.state.objects if o != obj and self.state.where(o) == here
                         and set(name_words(o)) & LOCK_WORDS), None)
            if lock is not None:
                return SkillGoal(lock, skill, gates=tuple(objs))
        return SkillGoal(obj, skill)

    def _skill(self, view: ClauseView, objs: list[str]) -> str | None:
        skill = view.skill
        if skill is None and view.verb == "empty" and "pour" in self.skills_here and objs and \
                not any(map(is_spill, objs)):
            skill = "pour"  # "beaker one is to be emptied out": poured, where a robot pours
        if view.states:
            state_skill = {"padlocked": "unlock", "screwed": "unscrew"}.get(view.states[0]) or \
                L.STATE_SKILLS.get(view.states[0])
            if skill in (None, "open") and state_skill:
                skill = state_skill
        skill = self._lid_opened(skill, view)  # "screwed the lid on this jar so tight": opened
        if skill == "open" and (self.locked or (objs and all(
                set(name_words(o)) & LOCK_WORDS for o in objs) and "unlock" in self.skills_here)):
            skill = "unlock"  # "pop the padlock open": opening a lock is unlocking it
        if view.dispose and any(map(is_spill, objs)):
            return "wipe"  # "clean up the spilled coffee"
        if skill is not None and skill not in self.skills_here and objs and all(map(is_spill, objs)):
            return "wipe"  # "sort it out", "deal with it": what is done to a spill is wiping
        if (skill is None and {"off", "out", "remove"} & set(view.tokens)) or (
                skill is not None and skill not in self.skills_here):
            # "take the wrapping off", "twist the cap off", "take the screws out of the hinge",
            # "to be removed from its packaging": the part named says which skill
            for sk, parts in L.PART_WORDS.items():
                if self.task_parts & set(parts) and not any(set(parts) & set(name_words(o)) for o in objs):
                    return self._lid_opened(sk, view)  # "get the lid off it": opened, as above
        if skill is None and view.verb in ("clean", "clear") and any(map(is_spill, objs)):
            return "wipe"
        return skill

    def _lid_opened(self, skill: str | None, view: ClauseView) -> str | None:
        """A lid or cap taken off where robots open but none unscrews: opened (not an asked
        "unscrew the lid": no robot here does that)."""
        if skill == "unscrew" and view.verb != "unscrew" and "unscrew" not in self.skills_here and \
                "open" in self.skills_here and self.task_parts & {"lid", "cap", "top"}:
            return "open"
        return skill

    def _spills(self, view: ClauseView) -> list[str]:
        """The one spill on this site, or the one where the task names a place."""
        spills = [o for o in self.state.objects if is_spill(o)]
        named = {s.places[0].name for s in view.spans if s.place_score >= PLACE_MATCH} | (
            {self.last_place} if self.last_place else set())
        there = [o for o in spills if self.state.workspace_of(self.state.where(o)) in named]
        return there[:1] if len(there) == 1 else spills if len(spills) == 1 else []


def _verb_then_pronoun(view: ClauseView, first: Span) -> bool:
    """"bring it here, and the salt too": the verb's own object is a pronoun, said before the
    first object phrase."""
    toks = view.tokens
    at = next((i for i, t in enumerate(toks) if t in ("it", "them")), None)
    return at is not None and at > 0 and L.verb_stem(toks[at - 1]) == view.verb and \
        first.words[0] in toks[at + 1:]


def _about_the_speaker(view: ClauseView, nouns: frozenset[str]) -> bool:
    """"my hands are useless with these gloves on": an aside on the speaker's own body or
    state; what it names is no topic for a later "it"."""
    first = view.spans[0] if view.spans else None
    return view.statement and view.tokens[:1] in (["my"], ["our"]) and first is not None and \
        first.prep is None and first.words[-1] not in nouns and \
        not wordnet.is_thing(wordnet.default(), first.words[-1:], made=True)


_SAID = ("named", "person", "the person", "where the speakers")  # places said, not defaults
# skills named as such: done to a thing or a part of one (a lid, a cap), or a kind of work ("water
# the plants") that the task is about, so its lack is the skill's
NAMED_SKILLS = frozenset(L.SKILL_WORDS.values()) | ACTION_VERBS
_PLURAL_PRONOUNS = L._w("them they both those these all")


def infer(task: str, state: WorldState, embedder: Embedder, requester: str | None = None,
          rank: bool = True) -> Inference:
    """The goals of `task`; `rank=False` keeps the rules' choice even where a ranker is cached."""
    scorer = Scorer(state, embedder)
    chooser = Chooser(state, scorer, requester)
    views = discourse.read(task, state, scorer, chooser.requester)
    if (speaker := _speaker(views, state, chooser)) != chooser.requester or chooser.speaker_at:
        chooser.requester = speaker  # "my seat" is now theirs: read again
        views = discourse.read(task, state, scorer, chooser.speaker_at or speaker)
    chooser.locked = any(st in ("locked", "padlocked") for v in views for st in v.states)
    said = L.tokens(task)
    chooser.task_parts = part_words.named(views, said)
    for v in views:
        chooser.clause(v)
        # where "there" is: the place named last, the speaker's own too ("I'm moving to the
        # hood: bring the dropper there")
        named = [s.places[0].name for s in v.spans if s.place_score >= PLACE_MATCH
                 and not s.person and not N.is_user(s.places[0].name) and s.prep not in SOURCE_PREPS]
        chooser.named_places += named
    out = chooser.out
    chooser.taken_instead()
    chooser.headers_dropped()
    chooser.own_actions()
    # (a phrase that said where a thing already is asks for nothing: the complaint may)
    if not chooser.places and not chooser.skills and not chooser.actions:
        chooser.implied()
    if not chooser.places and not chooser.skills and not chooser.actions:
        chooser.wanted_where(views)
    if not chooser.places and not chooser.skills and not chooser.actions and not chooser.held:
        chooser.at_a_place(views, task, said)
    if not chooser.places and not chooser.skills and chooser.held and not out.missing:
        chooser.reexamine(views)
    if not chooser.places and not chooser.skills and chooser.held and not out.missing:
        out.notes.append("every goal the task names holds already")
    elif not chooser.places and not chooser.skills and not out.missing:
        # the reason names the phrase that names nothing here, else the whole task; an action no
        # robot has, done to a thing that is not here ("make warm the bread"), lacks the thing
        # first (the feasibility rules check objects before skills); a named skill's phrase may
        # be a part of a thing here ("unscrew the bottom plate"), so that stays the skill's lack
        absent = absent_phrase(views, said)
        if chooser.actions and (chooser.actions[0] in NAMED_SKILLS or not (
                absent and wordnet.is_thing(wordnet.default(), absent.words[-1:]))):
            out.notes.append(f"the task asks to {chooser.actions[0]} and names no object to do it on")
        else:
            out.missing.append(" ".join(absent.words) if absent else task.strip()[:80])
            out.notes.append("the task names no object present here")
    chooser.to_who_stands_there(said, any(s.person for v in views for s in v.spans), any(
        v.need and v.spans and v.spans[0].prep is None and v.spans[0].place_score >= 0.9 for v in views))
    out.goals = build(chooser.places, chooser.skills, state,
                      out.missing if not (chooser.places or chooser.skills) else chooser.listed_absent)
    if chooser.actions and not out.goals and not out.goals.missing:
        out.goals = replace(out.goals, actions=tuple(dict.fromkeys(chooser.actions)))
    out.choices = readings(out)
    if rank and out.chosen and ranker.enabled() and (learned := ranker.load()) is not None:
        out = ranker.apply(learned, out, task, state, embedder, chooser.requester)
    if out.chosen and (calibrator := calibration.load()) is not None:
        out.calibrated = calibrator.probability(out)
    return out




def _speaker(views: list[ClauseView], state: WorldState, chooser: Chooser) -> str | None:
    """"im in seat 2": the one asking is the user standing where they say they are."""
    ws = discourse.speaker_place(views)
    there = [u for u in chooser.users if ws and state.workspace_of(state.user_position(u)) == ws]
    if len(there) == 1 and there[0] != chooser.requester:
        chooser.out.notes.append(f"the one asking says they are at {ws}: {there[0]}")
        return there[0]
    if ws and not there and (chooser.requester is None or N.is_user(chooser.requester)) \
            and ws != state.workspace_of(state.user_position(chooser.requester) or ""):
        chooser.speaker_at = ws  # "im in seat 3": what is for them goes there (destination())
    return chooser.requester
