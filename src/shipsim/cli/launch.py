"""``shipsim launch SCENARIO``: the whole node graph, one process per node, initialised like the backend."""

from __future__ import annotations

import json
import signal
import sys
from pathlib import Path
from typing import Annotated

import typer

from shipsim.cli.output import warn_once


def register(app: typer.Typer) -> None:
    """Add the ``launch`` command to ``app``."""

    @app.command("launch")
    def launch_cmd(
        scenario: Annotated[str, typer.Argument(help="scenario TOML file or built-in case (case03)")],
        seed: Annotated[int | None, typer.Option("--seed", min=0, help="seed (default: the scenario's)")] = None,
        record: Annotated[Path | None, typer.Option("--record", help="write a rosbag2 bag of the topics here")
                          ] = None,
        storage: Annotated[str, typer.Option("--storage", help="bag storage: mcap or sqlite3")] = "mcap",
        distro: Annotated[str, typer.Option("--distro", help="bag metadata: jazzy (v9) or humble (v8)")] = "jazzy",
        topic: Annotated[list[str] | None, typer.Option("--topic", "-t", help="topic(s) to record; default all")
                         ] = None,
        pace: Annotated[float, typer.Option("--pace", min=0.0, help="real time x this factor; 0 = lockstep")] = 0.0,
        log_dir: Annotated[Path | None, typer.Option("--log-dir", help="keep each node's log here")] = None,
        as_json: Annotated[bool, typer.Option("--json", help="print only the JSON object of `shipsim run --json`")
                           ] = False,
        autopilot: Annotated[str | None, typer.Option(
            "--autopilot", help="autopilot profile: monograph or robust (default: the scenario's)")] = None,
        transport: Annotated[str, typer.Option("--transport", help="dds (cyclonedds, no ROS 2 needed) or rclpy "
                                                                   "(genuine rclpy nodes; `make ros2`)")] = "dds",
        wait_for_backend: Annotated[bool, typer.Option("--wait-for-backend", help="do not call the init services: "
                                                       "wait for your own backend node to call them")] = False,
        start_timeout: Annotated[float, typer.Option("--start-timeout", min=1.0, help="wait this long for the "
                                                     "graph (and --wait-for-backend's init_simul), s")] = 90.0,
    ) -> None:
        """Start every node as its own process, run SCENARIO to the end, print the metrics, stop every process."""
        from shipsim.errors import ShipsimError
        from shipsim.results import campaign_success
        from shipsim.ros.launch import LaunchTimeoutError, NodeDiedError, launch
        from shipsim.scenario import load_scenario, with_autopilot

        def _terminate(*_: object) -> None:
            raise KeyboardInterrupt  # a plain `kill` ends the run as Ctrl-C does: nodes stopped, bag closed

        previous = signal.signal(signal.SIGTERM, _terminate)
        try:
            sc = with_autopilot(load_scenario(scenario), autopilot)
            res = launch(sc, seed=seed, record=record, storage=storage, distro=distro, topics=topic, pace=pace,
                         log_dir=log_dir, transport=transport,
                         wait_for_backend=wait_for_backend, start_timeout_s=start_timeout)
        except ShipsimError as exc:
            typer.echo(f"error: {exc}", err=True)
            # only a run that had started has a bag of its own (earlier errors happen before it is created)
            if record is not None and isinstance(exc, NodeDiedError | LaunchTimeoutError) and (
                    record / "metadata.yaml").is_file():
                typer.echo(f"the bag in {record} was closed and is readable", err=True)
            raise typer.Exit(2) from None
        except KeyboardInterrupt:  # during start-up (once running, Ctrl-C ends the run with status "stopped")
            typer.echo("interrupted; every node process was stopped", err=True)
            raise typer.Exit(130) from None
        finally:
            signal.signal(signal.SIGTERM, previous)
        from shipsim.run import route_warnings

        found = list(dict.fromkeys(route_warnings(sc) + res.warnings))
        summary = {"runs": [res.to_json_dict()], "success": campaign_success([res]),
                   "autopilot": sc.autopilot.profile, "warnings": found}
        for w in found:
            warn_once(w)
        if as_json:
            sys.stdout.write(json.dumps(summary) + "\n")
            return
        d = res.to_json_dict()
        typer.echo(f"{sc.name} through the node graph ({res.extra['mode']}, {transport}, seed {d['seed']}): "
                   f"status {d['status']}")
        for k in ("cte_mean", "cte_max", "we_mean", "we_max", "reached_final", "finish_time_s"):
            typer.echo(f"  {k:<14} {d[k]}")
        typer.echo(f"  {res.extra['steps']} steps in {res.extra['wall_s']:.2f} s wall: "
                   f"{res.extra['realtime_factor']:.0f}x real time")
        if record is not None:
            typer.echo(f"bag: {record}")
