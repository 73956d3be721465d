"""`fleet data sft`: next-action samples in chat format, ready for fine-tuning.

Each line is sft_example (system prompt from prompts/system.md, the user turn of
mission + environment + planning memory + state, the assistant turn with the target action as
text, which `fleet train sft` reads) with the assistant's ONE tool call added, plus the tools of
that step (one per robot skill and signal, as the openai backend offers them), so a chat
template that renders tool calls can train on them. A target that no tool expresses (a broken
reference step: an unknown robot or skill, wrong arity, text that is not an action) stays text
only and is counted.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from typing import Any

from fleet_planner.llm.live import LiveNames
from fleet_planner.llm.tools import ToolSet, build_tools
from fleet_planner.prompting import chat_messages, describe, replay, target_text
from protocol.actions import ParseError, parse_action

from ..multiplan import Record, Sample, next_action_samples


@dataclass(slots=True)
class SftStats:
    records: int = 0
    samples: int = 0
    text_only: int = 0


def describe_sample(record: Record, sample: Sample) -> str:
    """describe() of a next-action training sample, with the memory and 'State now' that live
    planning (and teacher-forced evaluation) would show after the same prefix."""
    state, lines = replay(record.site, record.robots, sample.prefix)
    return describe(record.task, record.site, record.robots, lines, state=state)


def sft_example(record: Record, sample: Sample) -> dict[str, Any]:
    """One line of `fleet data sft`: chat messages whose last turn is the target action."""
    messages = chat_messages(describe_sample(record, sample))
    messages.append({"role": "assistant", "content": target_text(sample.target)})
    return {"id": f"{sample.record_id}:{sample.step}", "record_id": sample.record_id,
            "step": sample.step, "messages": messages}


def tool_call(tools: ToolSet, target: str, call_id: str) -> dict[str, Any] | None:
    """The OpenAI-style tool call for an action, or None when no tool expresses it."""
    try:
        action = parse_action(target)
    except ParseError:
        return None
    name = tools.name_of(action.robot, action.skill)
    if name is None:
        return None
    params = tools.entries[name].params
    if len(params) != len(action.args):
        return None
    return {"id": call_id, "type": "function",
            "function": {"name": name, "arguments": json.dumps(dict(zip(params, action.args, strict=True)))}}


def sft_lines(records: Iterable[Record], stats: SftStats, *,
              with_tools: bool = True) -> Iterator[dict[str, Any]]:
    for record in records:
        stats.records += 1
        names = LiveNames(tuple(record.robots), tuple(o.name for o in record.site.objects),
                          tuple(record.site.position_names()))
        tools = build_tools(names) if with_tools else None
        for sample in next_action_samples(record):
            line = sft_example(record, sample)
            stats.samples += 1
            if tools is not None:
                call = tool_call(tools, sample.target, f"call_{sample.step}")
                if call is None:
                    stats.text_only += 1
                else:
                    line["messages"][-1]["tool_calls"] = [call]
                line["tools"] = tools.tools
            yield line
