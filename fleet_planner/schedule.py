"""A plan as a dependency graph: which steps may run at the same time.

Each step touches robots, objects and positions (`touches`, read in the state the plan expects
before that step). Step j waits for an earlier step i when both use a robot or an object, or when
one acts at a position (pick, place, an object skill there) that the other acts at, leaves or
arrives at, or when both arrive at one position (a carrier standing there would take the object
as its load). So in a hand-off the carrier's approach and the arm's pick overlap, the arm's
place waits for the carrier (same position), and the carrier's move with the load waits for the
place (same object). Robots leaving one position together do not wait for each other.

`Schedule` is the bookkeeping of one graph's run (what is ready, running, done, failed); the
loop owns the threads and checks each ready step against the world model and the live fleet
before it goes out. Pure functions of a WorldState and a list of actions; no bus.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

from protocol import names as N
from protocol.actions import Action

from .world import WorldState


@dataclass(frozen=True, slots=True)
class Touch:
    robots: frozenset[str]
    objects: frozenset[str]
    at: frozenset[str] = frozenset()  # positions where an object is picked, placed or worked
    moves: frozenset[str] = frozenset()  # a move's start and destination
    arrives: str | None = None

    def conflicts(self, other: Touch) -> bool:
        return bool(self.robots & other.robots or self.objects & other.objects
                    or self.at & (other.at | other.moves) or other.at & self.moves
                    or (self.arrives is not None and self.arrives == other.arrives))

    @property
    def resources(self) -> frozenset[str]:
        """What a mission must hold to run the step (robots and objects)."""
        return self.robots | self.objects


def touches(action: Action, state: WorldState) -> Touch:
    """What `action` uses, in `state` (the world as the plan expects it before this step)."""
    robot = state.robots.get(action.robot or "")
    if robot is None or action.is_signal:
        return Touch(frozenset({action.robot} - {None}), frozenset())  # type: ignore[arg-type]
    robots = frozenset({robot.name})
    named = {a for a in action.args if a in state.objects}
    if action.skill == "moveto":
        riding = {o.name for o in state.objects.values() if o.on == robot.name}
        held = {robot.holding} if robot.holding else set()
        dest = action.args[-1] if action.args else robot.position
        return Touch(robots, frozenset(named | riding | held), frozenset(),
                     frozenset({robot.position, dest}), dest)
    if action.skill == "place":
        held = {robot.holding} if robot.holding else set()
        return Touch(robots, frozenset(held), frozenset(a for a in action.args
                                                        if N.is_position(a)))
    at = {p for o in named if (p := state.where(o)) is not None}
    at |= {a for a in action.args if N.is_position(a)}
    return Touch(robots, frozenset(named), frozenset(at))


@dataclass(frozen=True, slots=True)
class Node:
    index: int
    action: Action
    touch: Touch
    after: frozenset[int]  # the earlier steps it waits for (direct and implied)


def dependency_graph(actions: Sequence[Action], state: WorldState) -> list[Node]:
    """One node per action, in plan order; each waits for every earlier conflicting step."""
    nodes: list[Node] = []
    for i, action in enumerate(actions):
        touch = touches(action, state)
        after: set[int] = set()
        for earlier in nodes:
            if earlier.touch.conflicts(touch):
                after |= {earlier.index} | earlier.after
        nodes.append(Node(i, action, touch, frozenset(after)))
        state = state.step(action)[1]
    return nodes


def resources(nodes: Iterable[Node]) -> frozenset[str]:
    """Every robot and object a graph uses: what its mission holds while it runs."""
    out: frozenset[str] = frozenset()
    for node in nodes:
        out |= node.touch.resources
    return out


def depth(nodes: Sequence[Node]) -> int:
    """The longest chain of steps (1 for a plan whose steps are all independent)."""
    level: dict[int, int] = {}
    for node in nodes:
        level[node.index] = 1 + max((level[i] for i in node.after), default=0)
    return max(level.values(), default=0)


@dataclass
class Schedule:
    """One run of a graph: a step is ready once every step it waits for has succeeded."""

    nodes: list[Node]
    done: set[int] = field(default_factory=set)
    running: set[int] = field(default_factory=set)
    failed: set[int] = field(default_factory=set)
    held_back: set[int] = field(default_factory=set)  # ready, but the world said no (for now)

    def ready(self) -> list[Node]:
        busy = self.done | self.running | self.failed
        return [n for n in self.nodes if n.index not in busy and n.after <= self.done]

    def start(self, node: Node) -> None:
        self.running.add(node.index)
        self.held_back.discard(node.index)

    def finish(self, node: Node, ok: bool) -> None:
        self.running.discard(node.index)
        (self.done if ok else self.failed).add(node.index)

    @property
    def complete(self) -> bool:
        return len(self.done) == len(self.nodes)

    @property
    def stuck(self) -> bool:
        """Nothing runs and nothing more can start: a failure, or ready steps the world rejects."""
        return not self.running and (bool(self.failed) or not self.complete and all(
            n.index in self.held_back for n in self.ready()))
