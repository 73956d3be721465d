"""Read a Site and robot cards from YAML or JSON files, with one-line errors naming the problem.

Files are the CLI's business: the libraries (planner, simulator) take Site objects, so this one
loader serves every command. `load_site("office")` reads the example deploy/sites/office.yaml;
any other argument is a path. A site file holds a Site (`name`, `workspaces`, `objects`,
`users`), optionally under a `site:` key. A robots file holds a list of robot cards, or
`robots: [...]`, or one card; a card without `kind` gets the kind its name implies
(`ro_drone2` -> drone). Skills are signatures (`moveto(name, position#x)`) or OpenAI-style
schemas. `check_fleet` then makes sure the robots stand on positions the site has.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from protocol.errors import FleetError
from protocol.site import RobotCard, Site, kind_from_name

MAX_FILE_BYTES = 10_000_000
EXAMPLES_DIR = Path(__file__).resolve().parent.parent / "deploy" / "sites"


class SiteFileError(FleetError):
    """A site or robots file that is missing, unreadable or does not fit the schema."""


def example_sites() -> dict[str, Path]:
    """Example site name -> file, from deploy/sites."""
    if not EXAMPLES_DIR.is_dir():
        return {}
    return {p.stem: p for p in sorted(EXAMPLES_DIR.glob("*.yaml"))}


def resolve_site_path(name_or_path: str | Path) -> Path:
    path = Path(name_or_path)
    if path.suffix.lower() in (".yaml", ".yml", ".json") or path.exists():
        return path
    examples = example_sites()
    if str(name_or_path) in examples:
        return examples[str(name_or_path)]
    known = ", ".join(examples) or "none installed"
    raise SiteFileError(f"site {str(name_or_path)!r} is neither a file nor an example "
                        f"site (examples: {known})")


def read_data(path: str | Path, what: str = "file") -> Any:
    """JSON (by extension, or when it parses as JSON) or YAML."""
    path = Path(path)
    if not path.is_file():
        raise SiteFileError(f"no such {what}: {path}")
    if path.stat().st_size > MAX_FILE_BYTES:
        raise SiteFileError(f"{path}: larger than {MAX_FILE_BYTES} bytes")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise SiteFileError(f"{path}: cannot read it ({exc})") from None
    if path.suffix.lower() == ".json":
        try:
            return json.loads(text)
        except json.JSONDecodeError as exc:
            raise SiteFileError(f"{path}: not JSON: {exc.msg} at line {exc.lineno}") from None
    import yaml

    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise SiteFileError(f"{path}: not YAML or JSON: {problem}{where}") from None


def _first_error(exc: ValidationError, prefix: str = "") -> str:
    err = exc.errors()[0]
    loc = ".".join(str(p) for p in err["loc"])
    msg = err["msg"].removeprefix("Value error, ")
    where = ".".join(p for p in (prefix, loc) if p)
    return f"{where}: {msg}" if where else msg


def site_from_data(data: Any, source: str = "site") -> Site:
    if isinstance(data, dict) and "site" in data and "workspaces" not in data:
        data = data["site"]
    if not isinstance(data, dict):
        raise SiteFileError(f"{source}: a site is a mapping with workspaces, objects and users, "
                            f"got {type(data).__name__}")
    try:
        return Site.model_validate(data)
    except ValidationError as exc:
        raise SiteFileError(f"{source}: {_first_error(exc)}") from None


def _card(raw: Any, index: int, source: str) -> RobotCard:
    if not isinstance(raw, dict):
        raise SiteFileError(f"{source}: robot {index} must be a mapping, got {type(raw).__name__}")
    name = str(raw.get("name", "")).strip().lower()
    label = f"robot {index}" + (f" ({name})" if name else "")
    data = dict(raw)
    if _AGENT_ONLY & data.keys() or isinstance(data.get("driver"), dict):
        return _card_of_agent_config(data, f"{source}: {label}")
    if "kind" not in data and name:
        data["kind"] = kind_from_name(name)
    try:
        return RobotCard.model_validate(data)
    except ValidationError as exc:
        raise SiteFileError(f"{source}: {label}: {_first_error(exc)}") from None


# An agent's own config file (`fleet agent --config`) describes a robot too: take its card.
_AGENT_ONLY = frozenset({"namespace", "zenoh", "state_period_s", "stop_grace_s"})


def _card_of_agent_config(data: dict[str, Any], origin: str) -> RobotCard:
    from robot_agent.config import AgentConfigError, parse_agent_config

    try:
        return parse_agent_config(data, origin).card()
    except AgentConfigError as exc:
        raise SiteFileError(str(exc)) from None


def robots_from_data(data: Any, source: str = "robots") -> list[RobotCard]:
    if isinstance(data, dict):
        data = data.get("robots", [data])
    if not isinstance(data, list):
        raise SiteFileError(f"{source}: expected a list of robot cards, got {type(data).__name__}")
    cards = [_card(raw, i, source) for i, raw in enumerate(data, 1)]
    names = [c.name for c in cards]
    if dup := sorted({n for n in names if names.count(n) > 1}):
        raise SiteFileError(f"{source}: robot names repeat: {', '.join(dup)}")
    return cards


def load_site(name_or_path: str | Path) -> Site:
    path = resolve_site_path(name_or_path)
    data = read_data(path, "site file")
    if isinstance(data, dict) and "name" not in data and "site" not in data:
        data = {**data, "name": path.stem}
    return site_from_data(data, str(path))


def load_robots(path: str | Path) -> list[RobotCard]:
    return robots_from_data(read_data(path, "robots file"), str(path))


def check_fleet(site: Site, robots: Iterable[RobotCard], source: str = "robots") -> None:
    """Every robot stands on a position of the site."""
    positions = set(site.position_names())
    for card in robots:
        if card.position not in positions:
            raise SiteFileError(f"{source}: {card.name} stands on {card.position}, which site "
                                f"{site.name!r} does not have")
