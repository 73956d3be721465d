"""Typed backend options: a bad option in a spec is one line naming it, at the planner's start."""

from __future__ import annotations

import pytest

from fleet_planner.backends import (
    BACKENDS,
    BackendConfig,
    SpecError,
    allowed_specs,
    backend_schema,
    checked_options,
    parse_spec,
)


@pytest.mark.parametrize(("spec", "message"), [
    ("openai,temperature=hot", "backend 'openai,temperature=hot': temperature: Input should be"),
    ("openai,mode=chat", "mode: Input should be 'tools' or 'text'"),
    ("symbolic,speed=3", "speed: Extra inputs are not permitted"),
    ("hf,max_new_tokens=0", "max_new_tokens: Input should be greater than or equal to 1"),
])
def test_a_bad_option_stops_the_planner_start_in_one_line(spec, message):
    with pytest.raises(SpecError) as err:
        allowed_specs(["symbolic", spec])
    assert message in str(err.value) and "\n" not in str(err.value)


def test_options_are_typed_and_every_registered_backend_has_a_schema():
    spec = parse_spec("openai,model=7,temperature=0.5,strict=false,label=small")
    assert checked_options(spec, BACKENDS, "backend") == {"model": "7", "strict": False,
                                                          "temperature": 0.5}
    assert set(BackendConfig.registry) == set(BACKENDS) == {"symbolic", "openai", "hf", "llm+p"}
    assert backend_schema("hf")["properties"]["max_new_tokens"]["minimum"] == 1
