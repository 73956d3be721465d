"""Shared CLI output: one console, and the `Kind: message` exit for user errors."""

from __future__ import annotations

import sys
from typing import NoReturn

from rich.console import Console

console = Console()
err_console = Console(stderr=True)


def fail(kind: str, message: str, code: int = 2) -> NoReturn:
    err_console.print(f"[bold red]{kind}[/]: {message}", highlight=False, soft_wrap=True)
    sys.exit(code)
