"""Site files: YAML (or JSON) holding one `protocol.site.Site`, and the examples in deploy/sites.

`load_site("office")` reads deploy/sites/office.yaml; any other argument is a path.
"""

from __future__ import annotations

import json
from pathlib import Path

import yaml
from pydantic import ValidationError

from protocol.errors import FleetError
from protocol.site import Site

MAX_SITE_BYTES = 1 << 20
EXAMPLES_DIR = Path(__file__).resolve().parent.parent / "deploy" / "sites"


class SiteFileError(FleetError, ValueError):
    """A site file that cannot be read or is not a valid site; the message names both."""


def example_sites() -> dict[str, Path]:
    """Example site name -> file, from deploy/sites."""
    if not EXAMPLES_DIR.is_dir():
        return {}
    return {p.stem: p for p in sorted(EXAMPLES_DIR.glob("*.yaml"))}


def resolve_site_path(name_or_path: str | Path) -> Path:
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml", ".json") or path.exists():
        return path
    examples = example_sites()
    if str(name_or_path) in examples:
        return examples[str(name_or_path)]
    known = ", ".join(examples) or "none installed"
    raise SiteFileError(f"site {str(name_or_path)!r} is neither a file nor an example "
                        f"site (examples: {known})")


def load_site(name_or_path: str | Path) -> Site:
    path = resolve_site_path(name_or_path)
    try:
        if path.stat().st_size > MAX_SITE_BYTES:
            raise SiteFileError(f"{path}: larger than {MAX_SITE_BYTES} bytes")
        text = path.read_text(encoding="utf-8")
        data = json.loads(text) if path.suffix == ".json" else yaml.safe_load(text)
    except OSError as exc:
        raise SiteFileError(f"{path}: cannot read: {exc.strerror or exc}") from None
    except (yaml.YAMLError, json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise SiteFileError(f"{path}: not valid YAML/JSON: {str(exc)[:200]}") from None
    if isinstance(data, dict) and isinstance(data.get("site"), dict):
        data = data["site"]  # a fleet file may nest the site under `site:`
    if not isinstance(data, dict):
        raise SiteFileError(f"{path}: expected a mapping with workspaces, objects, users")
    data.setdefault("name", path.stem)
    try:
        return Site.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        where = ".".join(str(p) for p in err["loc"]) or "file"
        raise SiteFileError(f"{path}: {where}: {err['msg']}") from None
