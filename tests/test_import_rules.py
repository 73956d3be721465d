"""The import rules of DESIGN.md, checked on the source: each package imports only the packages its
row allows (an edge robot installs without the planner's stack; the CLI alone knows every role)."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
OURS = {"protocol", "fleet_bus", "fleet_planner", "fleet_observer", "fleet_lab", "robot_agent",
        "sim_world", "fleet_cli"}
ALLOWED = {
    "protocol": set(),
    "fleet_bus": {"protocol"},
    "fleet_planner": {"protocol", "fleet_bus"},
    "fleet_observer": {"protocol", "fleet_bus"},
    "fleet_lab": {"protocol", "fleet_planner"},
    "robot_agent": {"protocol", "fleet_bus"},
    "sim_world": {"protocol", "fleet_bus"},
    "fleet_cli": OURS,
}
THIRD_PARTY_LIMITS = {"protocol": {"zenoh"}}  # the wire knows no transport


def imported(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
        elif isinstance(node, ast.Constant) and isinstance(node.value, str) and ":" in node.value:
            head = node.value.split(":")[0]  # "package.module:attr" factory tables
            if head.split(".")[0] in OURS and head.replace(".", "").replace("_", "").isalnum():
                names.add(head.split(".")[0])
    return names


def test_every_package_imports_only_what_its_row_allows():
    broken = []
    for package, allowed in ALLOWED.items():
        for path in sorted((ROOT / package).rglob("*.py")):
            names = imported(path)
            bad = (names & OURS) - allowed - {package}
            bad |= names & THIRD_PARTY_LIMITS.get(package, set())
            if bad:
                broken.append(f"{path.relative_to(ROOT)} imports {', '.join(sorted(bad))}")
    assert not broken, "\n".join(broken)
