"""The LLM judge of `fleet eval`'s expert grade, on the same OpenAI-compatible client.

The rubric is prompts/judge.md: logical consistency, feasibility, efficiency and robustness,
each 0-10, weighted to 0-100. The judge sees the mission, the environment, the reference plan,
the predicted plan with the world model's verdict on every step, and how the plan ended. A reply
that is not the JSON object asked for goes back with the reason, at most `retries` times; then
the judge raises JudgeError (the evaluation stops there and can be resumed).
"""

from __future__ import annotations

import json
import re
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from fleet_planner.llm.client import ChatClient, ClientConfig
from fleet_planner.llm.resolve import answer_text
from fleet_planner.prompting import environment_json, prompt_file

from .judge import Grade, JudgeError, JudgeSample

WEIGHTS = {"logical_consistency": 0.3, "feasibility": 0.3, "efficiency": 0.2, "robustness": 0.2}
_OBJECT = re.compile(r"\{.*\}", re.S)


class Scores(BaseModel):
    model_config = ConfigDict(extra="ignore")

    logical_consistency: float = Field(ge=0, le=10)
    feasibility: float = Field(ge=0, le=10)
    efficiency: float = Field(ge=0, le=10)
    robustness: float = Field(ge=0, le=10)
    reason: str = ""


def parse_scores(text: str) -> Scores:
    """The scores in a judge's reply; raises ValueError naming what is wrong."""
    m = _OBJECT.search(answer_text(text or ""))
    if not m:
        raise ValueError("the answer holds no JSON object")
    try:
        data = json.loads(m.group(0))
    except json.JSONDecodeError as exc:
        raise ValueError(f"the JSON object does not parse ({exc.msg})") from None
    try:
        return Scores.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        raise ValueError(f"{'.'.join(map(str, err['loc'])) or 'object'}: {err['msg']}") from None


def judge_request(sample: JudgeSample) -> str:
    rec, diag = sample.record, sample.diagnosis
    steps = []
    for i, v in enumerate(diag.steps, 1):
        verdict = "accepted" if v.code is None else f"REJECTED {v.code}: {v.message}"
        steps.append(f"{i}. {v.text}  [{verdict}]")
    ending = diag.ending or "correct"
    return "\n".join([
        "# Mission", f"Task: {rec.task}", "", "# Environment",
        json.dumps(environment_json(rec.site, rec.robots)), "",
        "# Reference plan", *[f"{i}. {a}" for i, a in enumerate(rec.plan, 1)], "",
        "# Plan to grade (with the simulator's check of each step)", *(steps or ["(empty plan)"]), "",
        f"Ending: {ending}; goal reached: {'yes' if diag.goal_reached else 'no'} "
        f"({100 * diag.goal_fraction:.0f}% of the objects the reference changes)",
    ])


class LLMJudge:
    def __init__(self, base_url: str | None = None, model: str | None = None,
                 api_key_env: str = "OPENAI_API_KEY", *, timeout_s: float = 120.0,
                 max_retries: int = 4, backoff_s: float = 0.5, retries: int = 2,
                 temperature: float | None = 0.0, max_tokens: int | None = 400,
                 json_mode: bool = False, client: ChatClient | None = None) -> None:
        self.client = client or ChatClient(ClientConfig(base_url, model, api_key_env, timeout_s,
                                                        max_retries, backoff_s))
        self.label = f"llm:{self.client.model}"
        self.retries = max(0, retries)
        self.params: dict[str, Any] = {"temperature": temperature, "max_tokens": max_tokens}
        if json_mode:
            self.params["response_format"] = {"type": "json_object"}

    def close(self) -> None:
        self.client.close()

    def grade(self, sample: JudgeSample) -> Grade:
        messages: list[dict[str, Any]] = [{"role": "system", "content": prompt_file("judge.md")},
                                          {"role": "user", "content": judge_request(sample)}]
        error = ""
        for _ in range(self.retries + 1):
            text = self.client.chat(messages, **self.params).message.text()
            try:
                return self._grade(parse_scores(text))
            except ValueError as exc:
                error = str(exc)
                messages += [{"role": "assistant", "content": text or "(empty)"},
                             {"role": "user", "content": f"That is not the answer asked for: {error}. "
                              "Answer with the JSON object only."}]
        raise JudgeError(f"{self.label} gave no usable grade for {sample.record.id} after "
                         f"{self.retries + 1} tries: {error}")

    def _grade(self, scores: Scores) -> Grade:
        parts = {k: 10.0 * getattr(scores, k) for k in WEIGHTS}
        score = sum(WEIGHTS[k] * v for k, v in parts.items())
        return Grade(round(score, 4), parts, self.label, scores.reason[:500])
