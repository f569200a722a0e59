"""``shipsim launch``: the monograph's path_following.launch.py plus its backend, without ROS.

Starts every node as its own process on a DDS domain, initialises them through their services in the backend's
order (E.1 ``/start``: init_setpoints -> init_surge_control -> init_yaw_control -> init_simul), records every
topic, runs to the end (guidance finished, time limit, Ctrl-C or a dead node), stops every process it started
and returns a :class:`~shipsim.results.RunResult` built from what crossed the wire.
"""

from __future__ import annotations

import contextlib
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from shipsim.errors import InputError, ShipsimError
from shipsim.ros import convert, rostypes
from shipsim.ros.dds import Node, check_domain_id, ros_domain_id
from shipsim.ros.nodes import NODE_NAMES
from shipsim.scenario import Scenario

DATA_TOPICS = ("/state", "/simulated_state", "/filtered_state", "/desired_yaw_angle", "/desired_surge_velocity",
               "/propeller_thrust", "/rudder_angle", "/propeller_rotation")


POLL_S = 0.01
"""How often the launcher takes what its recorders received, s."""
RECORD_DEPTH = 100_000
"""History depth of the launcher's recording readers: it observes without gating the graph, so it may lag."""


class NodeDiedError(ShipsimError, RuntimeError):
    """A node process exited during the run; the message names it and the cause."""


class LaunchTimeoutError(ShipsimError, TimeoutError):
    """The graph did not start or stopped making progress."""


@dataclass
class NodeProcess:
    """One started node: its name, process and log file."""

    name: str
    proc: subprocess.Popen[bytes]
    log_path: Path

    def cause(self) -> str:
        """Why it exited: exit code or signal, and the last log lines."""
        rc = self.proc.returncode
        if rc is None:
            return "still running"
        how = f"killed by signal {signal.Signals(-rc).name}" if rc < 0 else f"exited with code {rc}"
        try:
            tail = self.log_path.read_text(errors="replace").strip().splitlines()[-3:]
        except OSError:
            tail = []
        return how + (f"; last log lines: {' | '.join(tail)}" if tail else "")


@dataclass
class Recorder:
    """Collects the per-step messages of each topic, in arrival order (one per step in lockstep)."""

    rows: dict[str, list[tuple[float, ...]]] = field(default_factory=lambda: {t: [] for t in DATA_TOPICS})

    def add(self, topic: str, values: tuple[float, ...]) -> None:
        """Store one message's values (fields in order, nested flattened)."""
        self.rows[topic].append(values)

    @property
    def steps(self) -> int:
        """Complete steps: every topic has a message."""
        return min(len(v) for v in self.rows.values())


def _stop(procs: list[NodeProcess], shutdown: Callable[[], None] | None, grace_s: float = 3.0) -> None:
    """Ask every node to stop (``/shutdown``), then SIGTERM, then SIGKILL."""
    if shutdown is not None:
        with contextlib.suppress(Exception):  # best effort, processes are terminated below anyway
            shutdown()
    deadline = time.monotonic() + grace_s
    for p in procs:
        while p.proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
    for p in procs:
        if p.proc.poll() is None:
            p.proc.terminate()
    deadline = time.monotonic() + 2.0
    for p in procs:
        try:
            p.proc.wait(timeout=max(deadline - time.monotonic(), 0.05))
        except subprocess.TimeoutExpired:
            p.proc.kill()
            p.proc.wait()


def _request(cls: Any, sc: Scenario) -> dict[str, Any]:
    """The InitValues request fields for the scenario (waypoints without the start point)."""
    from shipsim.ros import rostypes

    ini = sc.initial
    wp_cls = rostypes.msg_type("path_following_interfaces/msg/Waypoints")
    xy_cls = rostypes.msg_type("path_following_interfaces/msg/PositionsXY")
    waypoints = wp_cls(position=xy_cls(x=[w.x for w in sc.waypoints], y=[w.y for w in sc.waypoints]),
                       velocity=[w.speed for w in sc.waypoints])
    return {"initial_state": convert.state_msg(ini.x, ini.y, ini.theta, ini.u, ini.v, ini.r, 0.0),
            "waypoints": waypoints, "surge": 0.0, "yaw": 0.0}


def launch(scenario: Scenario, seed: int | None = None, *, record: str | os.PathLike[str] | None = None,
           storage: str = "mcap", distro: str = "jazzy", topics: list[str] | None = None, pace: float = 0.0,
           domain_id: int | None = None, log_dir: str | os.PathLike[str] | None = None,
           start_timeout_s: float = 90.0, stall_timeout_s: float = 20.0,
           on_started: Callable[[list[NodeProcess]], None] | None = None) -> Any:
    """Run ``scenario`` through the node graph and return its RunResult.

    ``pace`` 0 is lockstep (deterministic, float64 twins); > 0 is real time x ``pace``.  ``record`` writes a
    rosbag2 bag of ``topics`` (default all of the graph's topics).  Raises :class:`NodeDiedError` when a node
    exits mid-run (after stopping the others and closing the bag).
    """
    from shipsim.record.bag import BagWriter

    seed = scenario.seed if seed is None else int(seed)
    lockstep = pace <= 0.0
    if domain_id is None:
        ros_domain_id()  # a bad ROS_DOMAIN_ID fails here, before any process starts
    else:
        check_domain_id(domain_id)
    if record is not None and Path(record).exists():
        raise InputError(f"bag directory {record} already exists; choose a new path")
    unknown = [t for t in (topics or []) if ("/" + t.lstrip("/")) not in DATA_TOPICS]
    if unknown:
        raise InputError(f"unknown topic(s) to record {unknown}; allowed: {', '.join(DATA_TOPICS)}")
    env = dict(os.environ)
    if domain_id is not None:
        env["ROS_DOMAIN_ID"] = str(domain_id)
    tmp = tempfile.TemporaryDirectory(prefix="shipsim_launch_")
    logs = Path(log_dir) if log_dir else Path(tmp.name)
    logs.mkdir(parents=True, exist_ok=True)
    sc_file = Path(tmp.name) / "scenario.json"
    sc_file.write_text(scenario.model_dump_json())
    procs: list[NodeProcess] = []
    node: Node | None = None
    bag: BagWriter | None = None
    shutdown_pub: Any = None
    try:
        for name in NODE_NAMES:
            cmd = [sys.executable, "-m", "shipsim.ros", name, "--scenario-json", str(sc_file), "--seed", str(seed),
                   f"--parent-pid={os.getpid()}"]  # a node stops by itself if this launcher is killed
            if name == "los_guidance":
                # finished -> /end (the simulator stops stepping), not /shutdown: a node stopped by /shutdown
                # could quit before the last step's commands reached it (two hops behind the guidance); the
                # launcher sends /shutdown itself once every topic holds the last row
                cmd.append("--on-finish=end")
            if lockstep:
                cmd.append("--precise")
            elif name == "simulator":
                cmd += ["--pace", str(pace)]
            log_path = logs / f"{name}.log"
            with log_path.open("wb") as fh:
                proc = subprocess.Popen(cmd, stdout=fh, stderr=subprocess.STDOUT, env=env,
                                        start_new_session=True)
            procs.append(NodeProcess(name, proc, log_path))
        if on_started is not None:
            on_started(procs)
        node = Node("launch_node", domain_id=domain_id)  # None: ROS_DOMAIN_ID, as the nodes
        rec = Recorder()
        finished = {"flag": False}
        for t in DATA_TOPICS:
            node.raw_subscription(t, convert.TOPIC_TYPES[t], (lambda tt: lambda m: rec.add(tt, m))(t),
                                  precise=lockstep, depth=RECORD_DEPTH)
        for t in ("/end", "/shutdown"):  # the guidance's "finished" (and a /shutdown from anyone else)
            node.subscription(t, convert.BOOL, lambda m: finished.__setitem__("flag", True))
        shutdown_pub = node.publisher("/shutdown", convert.BOOL)
        end_pub = node.publisher("/end", convert.BOOL)
        waypoints_pub = node.publisher("/waypoints", convert.WAYPOINTS)
        if record is not None:
            chosen = [t if t.startswith("/") else "/" + t for t in (topics or list(DATA_TOPICS))]
            bag = BagWriter(record, storage=storage, distro=distro)
            bag.open()
            state_codec = rostypes.flat_codec(convert.STATE)
            dt = scenario.dt
            counts = dict.fromkeys(chosen, 0)
            for t in chosen:
                bag.add_topic(t, convert.TOPIC_TYPES[t])

                def _rec(data: bytes, tt: str = t) -> None:
                    # stamp: the simulation time of the message's step, k * dt in ns (as write_bag stamps a run):
                    # a State carries its time (float32, ~30 us off at 940 s, hence snapped to the step); on the
                    # other topics the k-th message is step k's (one per step, reliable, in order)
                    if convert.TOPIC_TYPES[tt] == convert.STATE:
                        k = round(state_codec.unpack(data)[6] / dt)
                    else:
                        k = counts[tt]
                    counts[tt] += 1
                    assert bag is not None
                    bag.write(tt, round(k * dt * 1e9), data)
                node.raw_subscription(t, convert.TOPIC_TYPES[t], _rec, depth=RECORD_DEPTH, as_bytes=True)
        clients = {s: node.client(s, convert.INIT_VALUES) for s in
                   ("/init_setpoints", "/init_surge_control", "/init_yaw_control", "/init_simul")}
        node.publish_graph()

        def check_alive() -> None:
            for p in procs:
                if p.proc.poll() is not None:
                    raise NodeDiedError(f"node {p.name} (pid {p.proc.pid}) {p.cause()}")

        deadline = time.monotonic() + start_timeout_s
        for name, c in clients.items():
            while not c.wait_for_service(0.2):
                check_alive()
                if time.monotonic() > deadline:
                    raise LaunchTimeoutError(f"service {name} not available after {start_timeout_s} s")
        # the ROS-side subscriptions of every node must be matched before the first state goes out
        _wait_matched(node, procs, check_alive, deadline)
        req = _request(None, scenario)
        waypoints_pub.write(req["waypoints"])
        sp = clients["/init_setpoints"].call(**req)
        req["surge"] = sp.surge
        sc_resp = clients["/init_surge_control"].call(**req)
        req["yaw"] = sp.yaw
        yc_resp = clients["/init_yaw_control"].call(**req)
        req["surge"], req["yaw"] = sc_resp.surge, yc_resp.yaw
        t_start = time.monotonic()
        clients["/init_simul"].call(**req)
        n_max = math.floor(scenario.time_limit_s / scenario.dt + 1e-9) + 1  # rows, as shipsim.run
        status = "running"
        rows = 0
        last_progress, last_len = time.monotonic(), 0

        try:
            while True:
                # poll (not wake per sample): the recorder is off the critical path and its readers are deep,
                # so it leaves the CPU to the nodes (2 cores for 8 processes here)
                time.sleep(POLL_S)
                node.spin_once(0.0)
                n_des = len(rec.rows["/desired_yaw_angle"])
                if n_des != last_len:
                    last_len, last_progress = n_des, time.monotonic()
                if finished["flag"]:
                    # the guidance stops at the step it finished: its outputs count the rows
                    settle_rows(node, rec, lambda: len(rec.rows["/desired_yaw_angle"]), 0.2)
                    status, rows = "finished", len(rec.rows["/desired_yaw_angle"])
                    break
                if n_des >= n_max:
                    settle_rows(node, rec, lambda: n_max, 0.1)
                    status = "finished" if finished["flag"] else "time_limit"
                    rows = n_max
                    end_pub.write(convert.bool_msg(True))
                    break
                check_alive()
                if time.monotonic() - last_progress > stall_timeout_s:
                    raise LaunchTimeoutError(f"no new guidance output for {stall_timeout_s} s (at step {n_des})")
        except KeyboardInterrupt:
            status, rows = "stopped", len(rec.rows["/desired_yaw_angle"])
        wall = time.monotonic() - t_start
        return _result(scenario, seed, rec, status, rows, wall, lockstep)
    finally:
        _stop(procs, (lambda: shutdown_pub.write(convert.bool_msg(True))) if shutdown_pub is not None else None)
        if bag is not None:
            if node is not None:
                end = time.monotonic() + 0.1
                while time.monotonic() < end:
                    node.spin_once(0.02)
            bag.close()
        if node is not None:
            node.close()
        tmp.cleanup()


SETTLE_MAX_S = 5.0
"""Longest wait for the last rows' messages once the run has ended (they cross up to six process hops), s."""


def settle_rows(node: Any, rec: Recorder, rows: Callable[[], int], min_s: float,
                max_s: float = SETTLE_MAX_S) -> None:
    """Keep taking messages for at least ``min_s`` and until every topic holds ``rows()`` messages (the last
    rows complete: a fixed pause lost the last propeller command under load) or ``max_s`` has passed."""
    start = time.monotonic()
    while True:
        node.spin_once(0.02)
        elapsed = time.monotonic() - start
        if elapsed >= max_s or (elapsed >= min_s and all(len(v) >= rows() for v in rec.rows.values())):
            return


def _wait_matched(node: Node, procs: list[NodeProcess], check_alive: Callable[[], None], deadline: float) -> None:
    """Wait until our data subscriptions see a publisher on every topic (the graph is wired)."""
    readers = [r for name, r in node.reader_topics if name.startswith("rt/") and name not in ("rt/shutdown", "rt/end")]
    while time.monotonic() < deadline:
        if all(r.get_matched_publications() for r in readers):
            time.sleep(0.2)  # node-to-node matches settle too
            return
        check_alive()
        time.sleep(0.05)
    raise LaunchTimeoutError("the node graph did not wire up in time")


def _result(sc: Scenario, seed: int, rec: Recorder, status: str, rows: int, wall_s: float, lockstep: bool) -> Any:
    """A RunResult from the recorded messages, its metrics computed as :class:`shipsim.run.LiveRun` does."""
    from shipsim.metrics import METRIC_NOUT, MO_CTE, MO_WE, metric_step
    from shipsim.results import TIMESERIES_COLUMNS, RunResult, RunStatus
    from shipsim.run import hull_points, run_metrics
    from shipsim.vessel import load_vessel

    r = rec.rows
    n = min(rows, len(r["/state"]), len(r["/desired_yaw_angle"]))
    cols: dict[str, np.ndarray] = {c: np.full(n, np.nan) for c in TIMESERIES_COLUMNS}

    def fill(topic: str, names: tuple[str, ...], idx: tuple[int, ...]) -> None:
        if not r[topic]:
            return
        arr = np.asarray(r[topic][:n], dtype=np.float64)
        for name, j in zip(names, idx, strict=True):
            cols[name][: len(arr)] = arr[:, j]

    fill("/state", ("x", "y", "theta", "u", "v", "r", "time"), (0, 1, 2, 3, 4, 5, 6))
    fill("/simulated_state", ("x_s", "y_s", "theta_s", "u_s", "v_s", "r_s"), (0, 1, 2, 3, 4, 5))
    fill("/filtered_state", ("x_f", "y_f", "theta_f", "u_f", "v_f", "r_f"), (0, 1, 2, 3, 4, 5))
    fill("/desired_yaw_angle", ("theta_d", "waypoint"), (0, 2))
    fill("/desired_surge_velocity", ("u_d",), (0,))
    fill("/propeller_thrust", ("thrust_cmd",), (0,))
    fill("/rudder_angle", ("rudder_cmd",), (0,))
    fill("/propeller_rotation", ("propeller_cmd",), (0,))
    vessel = load_vessel(sc.vessel)
    hull = hull_points(vessel)
    wps = np.ascontiguousarray(sc.waypoint_array(), dtype=np.float64)
    mout = np.empty(METRIC_NOUT)
    for i in range(n):
        metric_step(wps, hull, cols["x"][i], cols["y"][i], cols["theta"][i], cols["waypoint"][i], mout)
        cols["cte"][i], cols["we"][i] = mout[MO_CTE], mout[MO_WE]
    ts = pd.DataFrame(cols)
    ts["waypoint"] = ts["waypoint"].astype(np.int64)
    mets = run_metrics(ts, sc, vessel.beam, finished=status == "finished")
    last_t = float(cols["time"][n - 1]) if n else None
    sim_time = last_t or 0.0
    extra = {"wall_s": wall_s, "steps": n, "realtime_factor": sim_time / wall_s if wall_s > 0 else math.nan,
             "mode": "lockstep" if lockstep else "paced"}
    message = {"finished": "reached the final waypoint", "stopped": "ended by the user"}.get(
        status, f"time limit {sc.time_limit_s:g} s reached")
    return RunResult(scenario=sc, seed=seed, status=RunStatus(status), metrics=mets, timeseries=ts, message=message,
                     extra=extra)
