"""Run one or more agents in this process until `stop` is set, then stop them cleanly.

Each agent gets its own zenoh session (its liveliness token then dies with its own link, as on a
separate machine). The caller supplies `open_session` so that this package never builds a zenoh
config itself (fleet_planner/zenoh_config.py does, called by the CLI), and sets `stop` on
SIGTERM or Ctrl-C.
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from contextlib import ExitStack

import zenoh

from .config import AgentConfig
from .drivers import build_driver
from .runtime import Agent

log = logging.getLogger(__name__)

SessionFactory = Callable[[AgentConfig], zenoh.Session]


def run_agents(configs: Sequence[AgentConfig], open_session: SessionFactory,
               stop: threading.Event,
               on_ready: Callable[[list[Agent]], None] | None = None, *,
               shared_session: bool = False) -> None:
    """Start every agent, wait for `stop`, stop them all (in parallel), close the sessions.

    `shared_session`: all agents use one session (the first config's), as a simulation host
    with hundreds of robots does: a router then serves one link per host, not per robot (a
    zenoh router accepts a few hundred client sessions), and a lost link takes every robot of
    the host away at once."""
    with ExitStack() as stack:
        agents: list[Agent] = []
        shared = stack.enter_context(open_session(configs[0])) if shared_session and configs \
            else None
        for config in configs:
            driver = build_driver(config.driver.type, config.driver.options)
            session = shared or stack.enter_context(open_session(config))
            agent = Agent(session, config.card(), driver, namespace=config.namespace,
                          state_period_s=config.state_period_s, stop_grace_s=config.stop_grace_s,
                          on_disconnect=config.on_disconnect)
            agents.append(agent.start())
            stack.callback(agent.stop)  # runs before this agent's session closes
        log.info("%d agent(s) running: %s", len(agents), ", ".join(a.name for a in agents))
        if on_ready is not None:
            on_ready(agents)
        stop.wait()
        _stop_all(agents)


def _stop_all(agents: list[Agent]) -> None:
    if len(agents) > 1:
        with ThreadPoolExecutor(max_workers=min(16, len(agents))) as pool:
            list(pool.map(lambda a: a.stop(), agents))
    for agent in agents:
        agent.stop()  # no-op for the stopped ones
