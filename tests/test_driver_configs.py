"""Typed driver configs registered by name: validation, one-line errors naming the field, the
robot file's schema (`fleet agent --schema`)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from robot_agent.config import AgentConfigError, parse_agent_config, robot_file_schema
from robot_agent.drivers import DriverConfig, DriverError, build_driver, driver_config
from robot_agent.drivers.configs import KinematicConfig, SimConfig

ROOT = Path(__file__).resolve().parent.parent
ROBOT = {"name": "ro_arm1", "workload": 500, "position": "position#1", "skills": ["pick(name)"]}


def test_each_driver_section_is_validated_by_its_registered_config():
    config = parse_agent_config({**ROBOT, "driver": {"type": "kinematic", "default_s": 0.5,
                                                     "fail": {"pick": "grasp_failed"}}})
    assert isinstance(config.driver, KinematicConfig) and config.driver.default_s == 0.5
    assert config.driver.options == {"default_s": 0.5, "fail": {"pick": "grasp_failed"}}
    assert isinstance(parse_agent_config({**ROBOT, "driver": "sim"}).driver, SimConfig)
    assert isinstance(parse_agent_config(ROBOT).driver, KinematicConfig)  # the default
    driver = build_driver(config.driver)
    assert driver.duration("pick") == 0.5


@pytest.mark.parametrize(("driver", "message"), [
    ({"type": "kinematic", "default_s": "soon"}, "driver: 'kinematic': default_s: Input should"),
    ({"type": "kinematic", "durations": {"pick": -1}}, "durations.pick: Input should be greater"),
    ({"type": "kinematic", "speed": 2}, "'kinematic': speed: Extra inputs are not permitted"),
    ({"type": "sim", "connect": ["tcp/127.0.0.1:7447"]}, "'sim': connect: Extra inputs"),
    ({"type": "sim", "query_timeout_s": 0}, "query_timeout_s: Input should be greater"),
    ({"type": "mavlink", "positions": {}}, "'mavlink': connection: Field required"),
    ({"type": "warp"}, "unknown driver 'warp'; known: kinematic, mavlink, sim"),
    (["kinematic"], "give a driver name or a mapping"),
])
def test_a_bad_option_is_one_line_naming_the_field(driver, message):
    with pytest.raises(AgentConfigError) as err:
        parse_agent_config({**ROBOT, "driver": driver}, "robot.yaml")
    text = str(err.value)
    assert text.startswith("robot.yaml: driver: ") and message in text and "\n" not in text


def test_build_driver_takes_a_name_and_raw_options_too():
    with pytest.raises(DriverError, match="default_s: Input should be a valid number"):
        build_driver("kinematic", {"default_s": "fast"})
    assert driver_config("sim", {"policy_device": "cuda"}).policy_device == "cuda"


def test_registering_a_driver_is_one_class():
    from typing import Literal

    @DriverConfig.register_subclass("t_echo", "robot_agent.drivers.kinematic:KinematicDriver")
    class EchoConfig(DriverConfig):
        type: Literal["t_echo"] = "t_echo"
        default_s: float = 0.0

    try:
        config = parse_agent_config({**ROBOT, "driver": {"type": "t_echo", "default_s": 0.1}})
        assert isinstance(config.driver, EchoConfig)
        assert build_driver(config.driver).duration("pick") == 0.1
        assert "EchoConfig" in robot_file_schema()["$defs"]
        with pytest.raises(ValueError, match="registered twice"):
            DriverConfig.register_subclass("t_echo", "x:Y")(EchoConfig)
    finally:
        DriverConfig.registry.pop("t_echo")


def test_fleet_agent_schema_prints_every_driver():
    out = subprocess.run([sys.executable, "-m", "fleet_cli", "agent", "--schema"], cwd=ROOT,
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    schema = json.loads(out.stdout)
    mapping = schema["properties"]["driver"]["discriminator"]["mapping"]
    assert set(mapping) >= {"kinematic", "sim", "mavlink"}
    sim = schema["$defs"]["SimConfig"]
    assert "connect" not in sim["properties"] and sim["additionalProperties"] is False
    assert set(schema["required"]) >= {"name", "workload", "position", "skills"}
