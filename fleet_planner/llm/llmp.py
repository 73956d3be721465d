"""The `llm+p` backend: a language model picks the goals among the enumerated candidates, the
classical planner (Fast Downward, as in `symbolic`) plans them.

Goal inference (symbolic/infer.py) enumerates the readings the site allows, best first; the
model gets the task, the site in short and one tool, `choose_goals`, whose only argument is an
enum of those readings (plus "none of these"), so it cannot name anything else. Its pick becomes
the mission's goals; "none of these" keeps the symbolic reading and its feasibility verdict. A
reply that is not such a call, or a server that fails, leaves the symbolic reading in place and
says so in the grounding notes (the mission is never lost to the model).

    fleet eval DATA -b "llm+p,base_url=http://127.0.0.1:8000/v1,model=qwen"
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any

from ..loop import Mission
from ..symbolic.backend import SymbolicBackend
from ..symbolic.grounding import Grounding
from ..world import WorldState
from .client import ChatClient, ClientConfig, LLMError

TOOL = "choose_goals"
NONE = "none of these"
SYSTEM = ("You control a robot fleet. Choose the goals the operator's task asks for, from the "
          "listed options only, by calling choose_goals. A goal obj@place means the object must "
          "end there; skill:obj means the skill must be applied to the object; 'missing: X' "
          "means what the task names (X) is none of the objects here.")


def tool_schema(options: list[str]) -> dict[str, Any]:
    return {"type": "function", "function": {
        "name": TOOL, "description": "the goals the task asks for",
        "parameters": {"type": "object", "additionalProperties": False, "required": ["goals"],
                       "properties": {"goals": {"type": "string", "enum": options}}}}}


def site_summary(state: WorldState) -> str:
    objs = ", ".join(f"{n} at {state.workspace_of(state.where(n))}" for n in state.objects)
    users = ", ".join(f"{u.name} at {state.workspace_of(u.position)}" for u in state.site.users)
    return f"objects: {objs or 'none'}; users: {users or 'none'}"


@dataclass
class LLMPBackend(SymbolicBackend):
    base_url: str | None = None
    model: str | None = None
    api_key_env: str = "OPENAI_API_KEY"
    timeout_s: float = 60.0
    max_retries: int = 2
    name: str = "llm+p"
    client: ChatClient | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.client is None:
            self.client = ChatClient(ClientConfig(self.base_url, self.model, self.api_key_env,
                                                  self.timeout_s, self.max_retries))

    def _ground(self, mission: Mission, state: WorldState) -> Grounding:
        g = super()._ground(mission, state)
        if mission.goals:
            return g
        options = [", ".join(c) for c in g.choices] or ([", ".join(g.goals.describe())]
                                                       if g.goals else [])
        if not options:
            return g  # nothing to choose among: the symbolic verdict (LoO...) stands
        picked = self._pick(mission.task, state, [*options, NONE], g)
        if picked is not None and picked != NONE:
            g.choices = g.choices or [g.goals.describe()]
            g.take(options.index(picked), state, mission.requester, "the language model")
        return g

    def _pick(self, task: str, state: WorldState, options: list[str], g: Grounding) -> str | None:
        messages = [{"role": "system", "content": SYSTEM},
                    {"role": "user", "content": f"Task: {task}\nSite: {site_summary(state)}\n"
                                                f"Options: {json.dumps(options)}"}]
        try:
            result = self.client.chat(messages, tools=[tool_schema(options)],  # type: ignore[union-attr]
                                      tool_choice="required", temperature=0.0)
        except LLMError as exc:
            g.notes.append(f"language model unavailable ({exc}): symbolic reading kept")
            return None
        for name, args in result.message.calls():
            try:
                value = (json.loads(args) if isinstance(args, str) else args).get("goals")
            except (ValueError, AttributeError):
                value = None
            if name == TOOL and value in options:
                return value
        g.notes.append("the language model named no listed option: symbolic reading kept")
        return None
