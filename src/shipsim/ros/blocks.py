"""The blocks one scenario runs (simulator and GNC), built exactly as the in-process loop builds them.

The node graph must reproduce ``shipsim run``, so the nodes take their blocks from
:func:`shipsim.run.build_blocks` (same vessel-derived parameters, autopilot overrides and seeds).
"""

from __future__ import annotations

from typing import Any

from shipsim.scenario import Scenario


def build_blocks(scenario: Scenario, seed: int | None = None) -> Any:
    """:class:`shipsim.run.RunBlocks` of ``scenario`` (seed: the scenario's by default): ``simulator``,
    ``sensor``, ``filter``, ``guidance``, ``yaw``, ``surge``, ``allocation``, ``vessel``, ``waypoints``."""
    from shipsim.run import build_blocks as run_build_blocks

    return run_build_blocks(scenario, seed)
