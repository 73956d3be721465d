"""The wire: key expressions, message models, the msgpack codec, the action grammar, the site."""

from .actions import Action, ParseError, canonical, format_action, parse_action
from .codec import DecodeError, decode, encode
from .errors import FleetError
from .keys import DEFAULT_NAMESPACE, Keys
from .site import ObjectSpec, Position, RobotCard, RobotKind, Site, SkillSchema, UserSpec, Workspace

__all__ = [
    "Action", "ParseError", "canonical", "format_action", "parse_action",
    "DecodeError", "decode", "encode", "FleetError", "DEFAULT_NAMESPACE", "Keys",
    "ObjectSpec", "Position", "RobotCard", "RobotKind", "Site", "SkillSchema", "UserSpec",
    "Workspace",
]
