"""What every role needs on zenoh: the one session-config builder (TLS included), the registry of
live robots, the operator's client. Importable by every role (planner, observer, agent, sim world,
CLI); imports protocol and zenoh only."""
