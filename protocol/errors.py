"""The root of the project's own exceptions: the CLI prints `Kind: message` for these."""


class FleetError(Exception):
    """An error a user can act on; its message names what was wrong."""
