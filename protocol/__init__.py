"""The wire: key expressions, message models, the msgpack codec, the action grammar, the site.

Names are re-exported lazily so that importing `protocol.errors` (the CLI does, at start) does
not pay for pydantic.
"""

from importlib import import_module

_EXPORTS = {
    "Action": "actions", "ParseError": "actions", "canonical": "actions",
    "format_action": "actions", "parse_action": "actions",
    "DecodeError": "codec", "decode": "codec", "encode": "codec",
    "FleetError": "errors",
    "DEFAULT_NAMESPACE": "keys", "Keys": "keys",
    "ObjectSpec": "site", "Position": "site", "RobotCard": "site", "RobotKind": "site",
    "Site": "site", "SkillSchema": "site", "UserSpec": "site", "Workspace": "site",
}
__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    if name in _EXPORTS:
        return getattr(import_module(f"{__name__}.{_EXPORTS[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
