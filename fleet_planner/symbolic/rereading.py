"""What goal inference (infer.py) reads again once every clause was read: readings for a task
whose clauses gave no goal, or only goals that hold already.

- A complaint and no request asks for the skill that puts it right, or for the thing said to
  stand elsewhere where the trouble is (complaints.py); a complaint of the speaker's own wants
  that thing brought to them.
- A need for an action no robot here has, on things the task sends somewhere, is the move.
- A thing no name here matches, said to stand at a place, is the object there it resembles
  (located.py).
- Goals that hold already: the thing goes to the one other place the task names; else a place
  it was sent to that is none here is the missing one. Never a success with nothing done.

The guesses among these ask the operator (their confidence is low), the literal reading offered.
"""

from __future__ import annotations

from protocol import names as N

from . import complaints
from . import lexicon as L
from .clauses import PLACE_MATCH
from .destinations import Destinations, names_no_place
from .goals import MISSING, PlaceGoal, SkillGoal
from .located import absent_phrase
from .located import find as find_located
from .readings import GUESSED_CONFIDENCE, GoalChoice
from .spans import ClauseView
from .words import CATEGORIES, name_words

_COUNTED = L._w("last middle rest everything all others other another both each every")


class Rereading(Destinations):
    """The second reading of the Chooser (infer.py), which holds this state."""

    places: list[PlaceGoal]
    skills: list[SkillGoal]
    actions: list[str]
    described: list[tuple[ClauseView, list[str]]]
    sent: set[str]
    unskilled: set[int]
    skills_here: set[str]

    def implied(self) -> None:
        """A complaint and no request: the skill that puts the thing it is about right, on that
        thing (complaints.py). Only where nothing else was asked."""
        for view, objs in self.described:
            # "water spots all over that wine glass": the thing named surely, whatever the preposition
            objs = objs or [s.objects[0].name for s in view.spans if s.obj_score >= 0.9 and not s.person]
            dirty = [o for o in objs if set(name_words(o)) & L.DIRT_WORDS and self.is_dish(o)]
            # "table one is still covered in dirty plates": they are cleared away, not wiped
            if dirty and (sink := self.washing_place()) is not None and self._implied_move(
                    dirty, sink, f"{' '.join(view.tokens)} -> cleared",
                    f"nothing is asked for: clearing them to {sink} puts it right"):
                return
            found = complaints.remedy(view, objs, self.state, self.skills_here)
            if found is None:
                continue
            skill, targets = found
            for o in targets:
                goal = SkillGoal(o, skill)
                self.out.chosen.append(GoalChoice(goal, 0.6, 0.5, f"{' '.join(view.tokens)} -> {skill}"))
                self.skills.append(goal)
            self.out.notes.append(f"nothing is asked for: {skill} is what puts it right")
            self.out.missing.clear()  # the phrase that named nothing was the complaint's
            return

    def headers_dropped(self) -> None:
        """"hand out the notes: the second set on seat 1 and the third on seat 3": a phrase
        without a number that took one of a numbered kind is the list's header when other
        goals name members of that kind by number."""
        def kind(obj: str) -> str | None:
            return obj.rsplit("_", 1)[0] if obj.rsplit("_", 1)[-1].isdigit() else None

        def counted(phrase: str) -> bool:  # (or all of them: "the rest", "everything")
            return any(w.isdigit() or w in L.ORDINALS or w in L.CARDINALS or w in _COUNTED
                       for w in phrase.split(" -> ")[0].split())

        def names_kind(phrase: str, obj: str) -> bool:  # "the notes", "its own handout" (not "it")
            words = set(phrase.split(" -> ")[0].split())
            return bool(words & (set(name_words(obj)) | {w for w in words if w in CATEGORIES}))

        place_choices = [c for c in self.out.chosen if isinstance(c.goal, PlaceGoal)]
        numbered = {kind(c.goal.object) for c in place_choices if kind(c.goal.object) and counted(c.phrase)}
        drop = [c for c in place_choices if kind(c.goal.object) in numbered and not counted(c.phrase)
                and names_kind(c.phrase, c.goal.object)]
        for c in drop:
            self.places = [g for g in self.places if g is not c.goal]
            self.out.chosen.remove(c)
            self.out.notes.append(f"{c.phrase.split(' -> ')[0]!r} heads the list that names them by number")

    def taken_instead(self) -> None:
        """A need for an action no robot here has, on things the task also sends somewhere ("both
        beakers need washing - bring them to the sink"): the move is what is asked of robots."""
        drop = {id(g) for g in self.skills if id(g) in self.unskilled and g.object in self.sent}
        if drop:
            self.skills = [g for g in self.skills if id(g) not in drop]
            self.out.chosen = [c for c in self.out.chosen if id(c.goal) not in drop]

    def wanted_where(self, views: list[ClauseView]) -> None:
        """A thing said to stand elsewhere, wanted where the trouble is (complaints.py)."""
        found = complaints.wanted_where(views, self.state, self.speaker_at or self.requester)
        if found is not None:
            self._implied_move([found[0]], found[1], f"{found[0]} -> where the trouble is",
                               f"nothing is asked for: {found[0]} is wanted at {found[1]}")

    def at_a_place(self, views: list[ClauseView], task: str, tokens: list[str]) -> None:
        """A thing no name here matches, said to stand at a place: the object there it resembles
        (located.py), sent where the clause that asks sends it; a guess, so a mission asks."""
        said = {w for t in tokens for w in (t, t.removesuffix("s"))}
        # (not where a phrase named a thing absent here: "the scissors from the cupboard" is
        # no stapler, and the sentence model cannot tell that from "the scope in storage")
        if self.out.missing or (found := find_located(views, self.state, said)) is None:
            return
        view = ([v for v in views if not v.statement and (v.need or v.verb in L.TRANSPORT_VERBS)]
                or views)[-1]
        name, score, ranked, why = self.destination(view, [found.obj], [], view.spans)
        if name is None or name == found.source or (target := self.place_for(name)) is None or \
                self._holds(goal := PlaceGoal(found.obj, target.targets, target.label)):
            return
        # the phrase a reason would call missing ("the handset"), else the one nearest it
        absent = absent_phrase(views, tokens)
        phrase = " ".join(absent.words) if absent else found.phrase or "it"
        self.out.chosen.append(GoalChoice(goal, found.score, GUESSED_CONFIDENCE,
                                          f"{phrase} (said to be at {found.source}) -> {why}",
                                          found.others, ranked, found.score))
        self.places.append(goal)
        self.out.guesses = [[MISSING + (phrase if phrase != "it" else task.strip()[:80])]]
        self.out.notes.append(f"{phrase!r} names nothing here; of what stands at {found.source}, "
                              f"{found.obj} is nearest it")

    def reexamine(self, views: list[ClauseView]) -> None:
        """Every goal read holds already: the phrase said where the thing is, not where it goes
        ("why does the printer say tray empty when the paper is in the cupboard"). Where the
        task names one other workspace, the thing goes there; a guess, so a mission asks."""
        for held in self.held:
            now = self.state.workspace_of(self.state.where(held.object))
            others = {s.places[0].name for v in views for s in v.spans if s.place_score >= PLACE_MATCH
                      and not s.person and N.is_workspace(s.places[0].name)} - {now}
            if len(others) != 1 or (target := self.place_for(place := others.pop())) is None:
                self._unread_destination(views, held)
                continue
            goal = PlaceGoal(held.object, target.targets, target.label)
            self.out.chosen.append(GoalChoice(goal, 0.5, GUESSED_CONFIDENCE,
                                              f"{held.object} -> the other place named"))
            self.places.append(goal)
            self.out.guesses.append([str(held)])
            self.out.notes.append(f"{held.object} is already at {now}: the one other place named, "
                                  f"{place}, is taken for where it goes")

    def _unread_destination(self, views: list[ClauseView], held: PlaceGoal) -> None:
        """"pop it back on the worktop", and no worktop here: the place it was sent to is the
        missing one (LoOError), not a success with nothing done; the literal reading is offered."""
        unknown = [s for v in views if not v.statement for s in v.spans if names_no_place(s)]
        if unknown and not self.out.missing:
            self.out.missing.append(" ".join(unknown[-1].words))
            self.out.guesses.append([str(held)])

    def _implied_move(self, objs: list[str], place: str, phrase: str, note: str) -> bool:
        """Goals that a complaint implies (objs to place), in place of any missing phrase."""
        if (target := self.place_for(place)) is None:
            return False
        for o in objs:
            goal = PlaceGoal(o, target.targets, target.label)
            self.out.chosen.append(GoalChoice(goal, 0.6, 0.5, phrase))
            self.places.append(goal)
        self.out.notes.append(note)
        self.out.missing.clear()
        return True

    def _holds(self, goal: PlaceGoal) -> bool:
        info = self.state.objects.get(goal.object)
        return info is not None and info.held_by is None and self.state.where(goal.object) in goal.targets
