"""``shipsim launch``: the monograph's path_following.launch.py plus its backend, on either transport.

Starts every node as its own process on a DDS domain (``transport`` ``dds``: cyclonedds, no ROS 2 needed;
``rclpy``: genuine rclpy nodes, the launcher's own node too), initialises them through their services in the
backend's order (E.1 ``/start``: init_setpoints -> init_surge_control -> init_yaw_control -> init_simul) or waits
for the user's backend to (``wait_for_backend``), records every topic, runs to the end (guidance finished, time
limit, the simulator stopped by a grounding or a divergence, Ctrl-C or a dead node), stops every process it
started and returns a :class:`~shipsim.results.RunResult` built from what crossed the wire.
"""

from __future__ import annotations

import contextlib
import functools
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from shipsim.errors import InputError, ShipsimError
from shipsim.interfaces.cdr import flat_codec
from shipsim.interfaces.topics import (
    BOOL,
    DATA_TOPICS,
    INIT_VALUES,
    POSITIONS_XY,
    SQUAT,
    SQUAT_TOPIC,
    STATE,
    STATUS_TOPIC,
    STRING,
    TOPIC_TYPES,
    WAYPOINTS,
    WIRING_TOPIC,
    columns_from,
)
from shipsim.record.bag import BagWriter
from shipsim.ros import rostypes
from shipsim.ros.convert import bool_msg, state_msg
from shipsim.ros.nodes import NODE_NAMES, log
from shipsim.ros.transport import (
    Matches,
    check_domain_id,
    check_transport,
    make_node,
    parse_wiring_report,
    ros_domain_id,
    wiring_gaps,
)
from shipsim.scenario import Scenario
from shipsim.signals import COLUMNS, INTEGER_COLUMNS
from shipsim.status import RunStatus

if TYPE_CHECKING:
    from shipsim.results import RunResult

__all__ = ["DATA_TOPICS", "GraphWiringError", "LaunchTimeoutError", "NodeDiedError", "NodeProcess", "Recorder",
           "RecorderGapError", "check_complete", "drain", "launch", "settle_rows"]

ROW_TOPIC = "/desired_yaw_angle"
"""The guidance's output: its messages count the rows of the run (the guidance stops at the step it finishes)."""
INIT_SERVICES = ("/init_setpoints", "/init_surge_control", "/init_yaw_control", "/init_simul")
"""The services the launcher calls, in the backend's order (E.1 ``/start``)."""


BACKEND_READY = "[launch_node]: graph wired; waiting for a backend to call init_setpoints ... init_simul"
"""What ``--wait-for-backend`` prints on stderr once every node's topics are matched."""
START_TIMEOUT_S = 600.0
"""How long the launcher waits for the nodes' services, s: a node compiles its kernels on its first run after an
install (the simulator's step kernel about a minute on this 2-core machine, two on a slower one), and a node that
dies is reported at once, so the wait is long."""
WIRE_TIMEOUT_S = 60.0
"""How long the matches of the graph's readers and writers may take once every node has reported, s (a few
seconds as a rule)."""
START_ATTEMPTS = 2
"""Times :func:`launch` starts the nodes when the graph does not wire up (:class:`GraphWiringError`): a new set
of processes, as a user would start it again; nothing of the run has happened yet."""
SAY_WAITING_S = 20.0
"""After this long waiting for the services (s), the launcher says why on stderr, once."""
POLL_S = 0.01
"""How often the launcher takes what its recorders received, s."""
RECORD_DEPTH = 100_000
"""History depth of the launcher's recording readers: it observes without gating the graph, so it may lag."""
EVENT_TOPICS = ("/waypoints", "/end", "/shutdown")
"""The graph's topics besides the per-step ones: ``--record`` all topics records them too."""
ALL_TOPICS = (*DATA_TOPICS, *EVENT_TOPICS)
"""Every topic of the graph, in the order a bag lists them."""


class NodeDiedError(ShipsimError, RuntimeError):
    """A node process exited during the run; the message names it and the cause."""


class LaunchTimeoutError(ShipsimError, TimeoutError):
    """The graph did not start or stopped making progress."""


class GraphWiringError(LaunchTimeoutError):
    """The nodes started but some reader or writer of the graph did not match its other ends in time."""


class RecorderGapError(LaunchTimeoutError):
    """The launcher's recorder did not receive every message of the run (so no result is built from it)."""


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


def _request(sc: Scenario) -> dict[str, Any]:
    """The InitValues request fields for the scenario (waypoints without the start point)."""
    ini = sc.initial
    wp_cls = rostypes.msg_type(WAYPOINTS)
    xy_cls = rostypes.msg_type(POSITIONS_XY)
    waypoints = wp_cls(position=xy_cls(x=[w.x for w in sc.waypoints], y=[w.y for w in sc.waypoints]),
                       velocity=[w.speed for w in sc.waypoints])
    return {"initial_state": state_msg(ini.x, ini.y, ini.theta, ini.u, ini.v, ini.r, 0.0),
            "waypoints": waypoints, "surge": 0.0, "yaw": 0.0}


def launch(scenario: Scenario, seed: int | None = None, *, record: str | os.PathLike[str] | None = None,
           storage: str = "mcap", distro: str = "jazzy", topics: list[str] | None = None, pace: float = 0.0,
           domain_id: int | None = None, log_dir: str | os.PathLike[str] | None = None,
           start_timeout_s: float = START_TIMEOUT_S, stall_timeout_s: float = 20.0,
           on_started: Callable[[list[NodeProcess]], None] | None = None, transport: str = "dds",
           wait_for_backend: bool = False) -> RunResult:
    """Run ``scenario`` through the node graph and return its RunResult.

    ``pace`` 0 is lockstep (deterministic, float64 twins); > 0 is real time x ``pace``.  ``record`` writes a
    rosbag2 bag of ``topics`` (default all of the graph's topics, :data:`ALL_TOPICS`).  ``transport``: ``dds``
    (cyclonedds, no ROS 2 needed) or ``rclpy`` (genuine rclpy nodes, launcher included).  ``wait_for_backend``:
    do not call the init services; wait (up to ``start_timeout_s``) for another process, e.g. the user's own
    backend node, to call them, as with the monograph's launch file.  A graph whose nodes started but did not wire
    up (:class:`GraphWiringError`) is stopped and started again with new processes, up to :data:`START_ATTEMPTS`
    starts.  Raises :class:`NodeDiedError` when a node exits mid-run (after stopping the others and closing the
    bag).
    """
    chosen = _check_options(record, topics, domain_id, transport)
    bag_was_there = record is not None and Path(record).exists()
    attempt = 1
    while True:
        run = Launch(scenario, scenario.seed if seed is None else int(seed), pace, domain_id, log_dir, transport)
        try:
            run.spawn_nodes()
            if on_started is not None:
                on_started(run.procs)
            run.open_recorder()
            if record is not None:
                run.open_bag(record, chosen, storage, distro)
            try:
                if wait_for_backend:
                    run.wait_for_backend(start_timeout_s)
                else:
                    run.initialise(start_timeout_s)
            except GraphWiringError as exc:
                if attempt >= START_ATTEMPTS:
                    raise
                log("launch_node", f"{exc}; starting the nodes again (attempt {attempt + 1} of {START_ATTEMPTS})")
            else:
                status, rows = run.poll(stall_timeout_s)
                return run.result(status, rows)
        finally:
            run.teardown()
        if record is not None and not bag_was_there:  # the bag of the attempt that did not start: empty
            shutil.rmtree(record, ignore_errors=True)
        attempt += 1


def _check_options(record: str | os.PathLike[str] | None, topics: list[str] | None,
                   domain_id: int | None, transport: str = "dds") -> list[str]:
    """Fail before any process starts: a bad transport (or rclpy missing), a bad domain id, an existing bag
    folder, an unknown topic.  Returns the topics to record (with their leading ``/``; all of
    :data:`ALL_TOPICS` by default)."""
    if check_transport(transport) == "rclpy":
        from shipsim.ros.rcl import require_rclpy, ros_class

        require_rclpy()
        ros_class(INIT_VALUES)
    if domain_id is None:
        ros_domain_id()  # a bad ROS_DOMAIN_ID fails here, before any process starts
    else:
        check_domain_id(domain_id)
    if record is not None and Path(record).exists():
        raise InputError(f"bag directory {record} already exists; choose a new path")
    wanted = list(topics or ALL_TOPICS)
    unknown = [t for t in wanted if ("/" + t.lstrip("/")) not in ALL_TOPICS]
    if unknown:
        raise InputError(f"--topic: unknown topic(s) to record {unknown}; allowed: {', '.join(ALL_TOPICS)}")
    return ["/" + t.lstrip("/") for t in wanted]


class Launch:
    """One run of the node graph: its processes, the launcher's node with its recorder, and the bag.

    :func:`launch` calls the steps in order (spawn the nodes, open the recorder and the bag, initialise the graph
    through its services, poll until the end) and :meth:`teardown` in any case.
    """

    def __init__(self, scenario: Scenario, seed: int, pace: float, domain_id: int | None,
                 log_dir: str | os.PathLike[str] | None, transport: str = "dds") -> None:
        self.scenario = scenario
        self.transport = check_transport(transport)
        self.seed = seed
        self.pace = pace
        self.lockstep = pace <= 0.0
        self.domain_id = domain_id
        self.env = dict(os.environ)
        if domain_id is not None:
            self.env["ROS_DOMAIN_ID"] = str(domain_id)
        self._tmp = tempfile.TemporaryDirectory(prefix="shipsim_launch_")
        self.logs = Path(log_dir) if log_dir else Path(self._tmp.name)
        self.logs.mkdir(parents=True, exist_ok=True)
        self.scenario_file = Path(self._tmp.name) / "scenario.json"
        self.scenario_file.write_text(scenario.model_dump_json())
        self.procs: list[NodeProcess] = []
        self.node: Any = None
        """The launcher's own node (:func:`shipsim.ros.transport.make_node`)."""
        self._said_waiting = False
        self.rec = Recorder()
        self.finished = False
        """The guidance said it finished (``/end``), or someone sent ``/shutdown``."""
        self.stopped: tuple[RunStatus, int] | None = None
        """The simulator stopped stepping on its own (:data:`STATUS_TOPIC`): its status and the states it published."""
        self.bag: BagWriter | None = None
        self._bag_counts: dict[str, int] = {}
        self._last_state_k = 0
        self._shutdown_pub: Any = None
        self._end_pub: Any = None
        self._waypoints_pub: Any = None
        self.wiring: dict[int, Matches] = {}
        """The latest :data:`WIRING_TOPIC` report of each node, by process id."""
        self._t_start = 0.0
        self.wall_s = 0.0
        """Wall time of the run itself (from ``init_simul`` to the end), s."""

    # ---- the steps --------------------------------------------------------------------------------------
    def spawn_nodes(self) -> None:
        """Start every node as its own process (``python -m shipsim.ros NAME``), each logging to its file."""
        for name in NODE_NAMES:
            cmd = [sys.executable, "-m", "shipsim.ros", name, "--scenario-json", str(self.scenario_file),
                   "--seed", str(self.seed),
                   f"--parent-pid={os.getpid()}",  # a node stops by itself if this launcher is killed
                   f"--transport={self.transport}"]
            if name == "los_guidance":
                # finished -> /end (the simulator stops stepping), not /shutdown: a node stopped by /shutdown
                # could quit before the last step's commands reached it (two hops behind the guidance); the
                # launcher sends /shutdown itself once every topic holds the last row
                cmd.append("--on-finish=end")
            if self.lockstep:
                cmd.append("--precise")
            elif name == "simulator":
                cmd += ["--pace", str(self.pace)]
            log_path = self.logs / f"{name}.log"
            with log_path.open("wb") as fh:
                proc = subprocess.Popen(cmd, stdout=fh, stderr=subprocess.STDOUT, env=self.env,
                                        start_new_session=True)
            self.procs.append(NodeProcess(name, proc, log_path))

    def open_recorder(self) -> None:
        """The launcher's own node: it records every per-step topic, hears ``/end`` and ``/shutdown`` and
        publishes ``/shutdown``, ``/end`` and ``/waypoints``."""
        # domain None: ROS_DOMAIN_ID, as the nodes
        node = self.node = make_node(self.transport, "launch_node", domain_id=self.domain_id)
        for t in DATA_TOPICS:
            node.raw_subscription(t, TOPIC_TYPES[t], functools.partial(self.rec.add, t), precise=self.lockstep,
                                  depth=RECORD_DEPTH)
        if self.lockstep and _shallow(self.scenario):  # the simulator's squat twin: one more topic of every step
            self.rec.rows[SQUAT_TOPIC] = []
            node.raw_subscription(SQUAT_TOPIC, SQUAT, functools.partial(self.rec.add, SQUAT_TOPIC), precise=True,
                                  depth=RECORD_DEPTH)
        for t in ("/end", "/shutdown"):  # the guidance's "finished" (and a /shutdown from anyone else)
            node.subscription(t, BOOL, self._on_finished)
        node.subscription(STATUS_TOPIC, STRING, self._on_simulator_status)
        node.subscription(WIRING_TOPIC, STRING, self._on_wiring, depth=100)
        self._shutdown_pub = node.publisher("/shutdown", BOOL)
        self._end_pub = node.publisher("/end", BOOL)
        self._waypoints_pub = node.publisher("/waypoints", WAYPOINTS)

    def open_bag(self, record: str | os.PathLike[str], topics: list[str], storage: str, distro: str) -> None:
        """Open the rosbag2 bag at ``record`` and record ``topics`` into it as their float32 ROS messages."""
        assert self.node is not None, "open_recorder first"
        self.bag = BagWriter(record, storage=storage, distro=distro)
        self.bag.open()
        self._bag_counts = dict.fromkeys(topics, 0)
        for t in topics:
            self.bag.add_topic(t, TOPIC_TYPES[t])
            self.node.raw_subscription(t, TOPIC_TYPES[t], functools.partial(self._write_bag, t), depth=RECORD_DEPTH,
                                       as_bytes=True)

    def initialise(self, start_timeout_s: float) -> None:
        """Wait for every node's services and topics, then initialise the graph as the backend does:
        ``/waypoints``, then init_setpoints -> init_surge_control -> init_yaw_control -> init_simul (which
        starts the run)."""
        node = self.node
        assert node is not None, "open_recorder first"
        clients = {s: node.client(s, INIT_VALUES) for s in INIT_SERVICES}
        node.publish_graph()
        deadline = time.monotonic() + start_timeout_s
        for name, c in clients.items():
            self._wait_for_service(name, c, deadline, start_timeout_s)
        # every per-step reader and writer must be matched before the first state goes out
        self.wait_wired(deadline)
        # the services' request readers are not in the reports (rclpy does not count a server's matches): leave
        # the servers a moment to match our clients' request writers, which were announced after our readers
        end = time.monotonic() + node.service_settle_s
        while time.monotonic() < end:
            node.spin_once(0.05)
        req = _request(self.scenario)
        assert self._waypoints_pub is not None
        self._waypoints_pub.write(req["waypoints"])
        setpoints = clients["/init_setpoints"].call(**req)
        req["surge"] = setpoints.surge
        sc_resp = clients["/init_surge_control"].call(**req)
        req["yaw"] = setpoints.yaw
        yc_resp = clients["/init_yaw_control"].call(**req)
        req["surge"], req["yaw"] = sc_resp.surge, yc_resp.yaw
        self._t_start = time.monotonic()
        clients["/init_simul"].call(**req)

    def wait_for_backend(self, start_timeout_s: float) -> None:
        """Wait until the graph is wired, say so on stderr (:data:`BACKEND_READY`), then wait until someone else
        has initialised it: the simulator's first state (time 0) arrives.

        A backend that calls ``init_simul`` before that line may find some node-to-node subscriptions not matched
        yet (a lockstep run then loses its first messages and is no longer the in-process run)."""
        node = self.node
        assert node is not None, "open_recorder first"
        node.publish_graph()
        deadline = time.monotonic() + start_timeout_s
        self.wait_wired(deadline)
        sys.stderr.write(BACKEND_READY + "\n")
        sys.stderr.flush()
        while not self.rec.rows["/state"]:
            node.spin_once(0.05)
            self.check_alive()
            if time.monotonic() > deadline:
                raise LaunchTimeoutError(f"no backend called init_simul within {start_timeout_s} s")
        self._t_start = time.monotonic()

    def poll(self, stall_timeout_s: float) -> tuple[RunStatus, int]:
        """Take what the recorder received until the run ends: the guidance finished, the time limit (the
        scenario's row count, as the in-process loop), the simulator stopped (grounded or diverged, with the rows
        of the states it published), or Ctrl-C.  Returns the status and the rows of the run; raises
        :class:`NodeDiedError` or :class:`LaunchTimeoutError` (no guidance output for ``stall_timeout_s``)."""
        node, rec = self.node, self.rec
        assert node is not None, "open_recorder first"
        n_max = self.scenario.max_rows
        last_progress, last_len = time.monotonic(), 0
        try:
            while True:
                # poll (not wake per sample): the recorder is off the critical path and its readers are deep,
                # so it leaves the CPU to the nodes (2 cores for 8 processes here)
                time.sleep(POLL_S)
                node.spin_once(0.0)
                if self.stopped is not None and not self.finished:
                    # the simulator stopped; the guidance's /end of a run that finished at the step before is on
                    # another reader and may come later: take it first (the in-process loop ends at the finish)
                    drain(node, QUIET_S)
                n_des = len(rec.rows[ROW_TOPIC])
                if n_des != last_len:
                    last_len, last_progress = n_des, time.monotonic()
                if self.finished:
                    # the guidance stops at the step it finished: its outputs count the rows.  It writes /end
                    # once its last rows are in our readers' histories (GraphNode.flush), but /end is its own
                    # reader: take everything they hold first (a loaded launcher heard /end hundreds of steps
                    # before it had taken the last rows, and cut the run short)
                    drain(node, QUIET_S)
                    settle_rows(node, rec, lambda: len(rec.rows[ROW_TOPIC]), 0.2)
                    status, rows = RunStatus.FINISHED, len(rec.rows[ROW_TOPIC])
                    break
                if self.stopped is not None and self.stopped[1] < n_max:
                    # the simulator could not take the next step: the rows of the states it published are the run
                    # (as the in-process loop keeps the steps before a grounding or a divergence).  A stop at or
                    # after the time limit's row count is the time limit (the in-process loop does not take the
                    # step after its last row; the graph's simulator steps on until /end reaches it)
                    status, rows = self.stopped
                    settle_rows(node, rec, functools.partial(int, rows), 0.2)
                    break
                if n_des >= n_max or self.stopped is not None:
                    settle_rows(node, rec, lambda: n_max, 0.1)
                    status = RunStatus.FINISHED if self.finished else RunStatus.TIME_LIMIT
                    rows = n_max
                    assert self._end_pub is not None
                    self._end_pub.write(bool_msg(True))
                    break
                self.check_alive()
                if time.monotonic() - last_progress > stall_timeout_s:
                    raise LaunchTimeoutError(f"no new guidance output for {stall_timeout_s} s (at step {n_des}); "
                                             + _stall_hint(rec))
        except KeyboardInterrupt:
            status, rows = RunStatus.STOPPED, len(rec.rows[ROW_TOPIC])
        self.wall_s = time.monotonic() - self._t_start
        return status, rows

    def result(self, status: RunStatus, rows: int) -> RunResult:
        """The RunResult of what crossed the wire (:func:`_result`)."""
        if self.lockstep and status is not RunStatus.STOPPED:
            check_complete(self.rec, rows, self.scenario.dt)
        return _result(self.scenario, self.seed, self.rec, status, rows, self.wall_s, self.lockstep)

    def teardown(self) -> None:
        """Stop every process started (``/shutdown``, then SIGTERM, then SIGKILL), take the bag's last messages
        and close it, close the launcher's node and remove the temporary folder."""
        _stop(self.procs, self._shutdown if self._shutdown_pub is not None else None)
        if self.bag is not None:
            if self.node is not None:
                end = time.monotonic() + 0.1
                while time.monotonic() < end:
                    self.node.spin_once(0.02)
            self.bag.close()
        if self.node is not None:
            self.node.close()
        self._tmp.cleanup()

    # ---- helpers ----------------------------------------------------------------------------------------
    def wiring_gaps(self) -> list[str]:
        """What keeps the graph from being wired (``[]``: wired): a node that has not reported yet, or a topic
        on which some reader, or some writer, has not matched every end of the other kind (in its own view; the
        launcher's own readers included)."""
        missing = [f"node {p.name} has not reported its matches" for p in self.procs if p.proc.pid not in self.wiring]
        assert self.node is not None, "open_recorder first"
        return missing or wiring_gaps([*self.wiring.values(), self.node.data_matches()])

    def wait_wired(self, deadline: float) -> None:
        """Wait until the graph is wired (:meth:`wiring_gaps`): a message written before both of its ends have
        matched can be lost, which stalls a lockstep graph or, worse, pairs the wrong messages.  The nodes may take
        until ``deadline`` to report (they compile on a first run); once all have, the matches get
        :data:`WIRE_TIMEOUT_S`.  Raises :class:`GraphWiringError` naming what is still unmatched then, or
        :class:`LaunchTimeoutError` when some node has not reported by ``deadline``."""
        assert self.node is not None, "open_recorder first"
        wire_deadline = math.inf
        while True:
            self.node.spin_once(0.05)
            gaps = self.wiring_gaps()
            if not gaps:
                return
            self.check_alive()
            now = time.monotonic()
            if wire_deadline == math.inf and all(p.proc.pid in self.wiring for p in self.procs):
                wire_deadline = now + WIRE_TIMEOUT_S
            if now > wire_deadline:
                raise GraphWiringError("the node graph did not wire up in time: " + "; ".join(gaps))
            if now > deadline:  # some node never reported: it did not start (no restart for that)
                raise LaunchTimeoutError("the node graph did not start in time: " + "; ".join(gaps))

    def _on_wiring(self, msg: Any) -> None:
        """A node's :data:`WIRING_TOPIC` report; only those of the processes this launcher started count (another
        graph on the same domain reports too)."""
        try:
            pid, own = parse_wiring_report(str(msg.data))
        except ValueError as exc:
            log("launch_node", f"ignored {exc}")
            return
        if any(p.proc.pid == pid for p in self.procs):
            self.wiring[pid] = own

    def check_alive(self) -> None:
        """Raise :class:`NodeDiedError` naming the first node process that has exited, and why."""
        for p in self.procs:
            if p.proc.poll() is not None:
                raise NodeDiedError(f"node {p.name} (pid {p.proc.pid}) {p.cause()}")

    def _wait_for_service(self, name: str, client: Any, deadline: float, start_timeout_s: float) -> None:
        while not client.wait_for_service(0.2):
            self.check_alive()
            now = time.monotonic()
            if now > deadline:
                raise LaunchTimeoutError(f"service {name} not available after {start_timeout_s} s")
            if not self._said_waiting and now - (deadline - start_timeout_s) > SAY_WAITING_S:
                self._said_waiting = True
                log("launch_node", f"waiting for {name}: the nodes are still starting (the first run after an "
                                   "install compiles their kernels, a few minutes; later runs load them)")

    def _on_finished(self, _msg: Any) -> None:
        self.finished = True

    def _on_simulator_status(self, msg: Any) -> None:
        """``"<status> <states published>"`` from the simulator (grounded or diverged): the run ends with it."""
        try:
            value, count = str(msg.data).split()
            status = RunStatus(value)
            states = int(count)
        except ValueError:
            log("launch_node", f"ignored a malformed simulator status {msg.data!r}")
            return
        if status in (RunStatus.GROUNDED, RunStatus.DIVERGED):
            self.stopped = (status, states)

    def _shutdown(self) -> None:
        assert self._shutdown_pub is not None
        self._shutdown_pub.write(bool_msg(True))

    def _write_bag(self, topic: str, data: bytes) -> None:
        """Write one received message into the bag.

        Stamp: the simulation time of the message's step, k * dt in ns (as write_bag stamps a run): a State
        carries its time (float32, ~30 us off at 940 s, hence snapped to the step); on the other per-step topics the
        k-th message is step k's (one per step, reliable, in order); ``/waypoints``, ``/end`` and ``/shutdown`` get
        the step of the last ``/state`` recorded (0 before the run)."""
        dt = self.scenario.dt
        if topic in EVENT_TOPICS:  # /waypoints, /end, /shutdown: the step of the last state seen
            k = self._last_state_k
        elif TOPIC_TYPES[topic] == STATE:
            k = round(flat_codec(STATE).unpack(data).time / dt)
            if topic == "/state":
                self._last_state_k = k
        else:
            k = self._bag_counts[topic]
        self._bag_counts[topic] += 1
        assert self.bag is not None
        self.bag.write(topic, round(k * dt * 1e9), data)


QUIET_S = 0.3
"""Idle time that ends :func:`drain` (no callback run for that long), s."""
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


def drain(node: Any, quiet_s: float, max_s: float = SETTLE_MAX_S) -> None:
    """Take messages until none has come for ``quiet_s`` (or ``max_s`` has passed)."""
    start = last = time.monotonic()
    while True:
        if node.spin_once(0.02):
            last = time.monotonic()
        now = time.monotonic()
        if now - last >= quiet_s or now - start >= max_s:
            return


def _stall_hint(rec: Recorder) -> str:
    """Where a stalled lockstep graph lost its message: the messages recorded per topic (a topic with fewer than
    the others is downstream of the loss; the node logs, ``--log-dir``, say more)."""
    counts = {t: len(v) for t, v in rec.rows.items()}
    most = max(counts.values(), default=0)
    short = [t for t, c in counts.items() if c < most]
    where = (f"the first messages missing are on {', '.join(short)}" if short
             else "every topic has as many messages: the simulator did not take the next step")
    return "messages recorded per topic: " + ", ".join(f"{t} {c}" for t, c in counts.items()) + f"; {where}"


def _shallow(sc: Scenario) -> bool:
    """Whether the scenario's water is of finite depth (its simulator then publishes the squat twin)."""
    return sc.environment_config().is_shallow


def check_complete(rec: Recorder, rows: int, dt: float) -> None:
    """Raise :class:`RecorderGapError` when the recorder does not hold every step of a lockstep run's ``rows``:
    a topic with fewer messages, or states that are not the steps 0, 1, ... ``rows - 1`` (their times k * dt).  A
    result built from such a recording would pair the wrong messages, or end early."""
    counts = {t: len(v) for t, v in rec.rows.items()}
    short = {t: c for t, c in counts.items() if c < rows}
    if short:
        raise RecorderGapError(f"the launcher's recorder missed messages: {rows} rows, but only {short} on "
                               f"{', '.join(short)} (all counts {counts})")
    timed = [t for t in DATA_TOPICS if TOPIC_TYPES[t] == STATE] + [t for t in (SQUAT_TOPIC,) if t in rec.rows]
    for topic in timed:  # the states (and the squat) carry their step's time: 0, dt, 2 dt, ... with none left out
        times = np.asarray([m[-1] for m in rec.rows[topic][:rows]], dtype=np.float64)
        bad = np.nonzero(np.rint(times / dt) != np.arange(rows))[0]
        if len(bad):
            k = int(bad[0])
            raise RecorderGapError(f"the launcher's recorder missed messages: its message {k} on {topic} has time "
                                   f"{float(times[k]):g} s, not step {k}'s ({k * dt:g} s); counts {counts}")


def _result(sc: Scenario, seed: int, rec: Recorder, status: RunStatus, rows: int, wall_s: float,
            lockstep: bool) -> RunResult:
    """A RunResult from the recorded messages, its metrics computed as :class:`shipsim.run.LiveRun` does."""
    from shipsim.metrics import track_metrics
    from shipsim.results import RunResult
    from shipsim.run import hull_points, run_metrics
    from shipsim.vessel import load_vessel

    r = rec.rows
    n = min(rows, len(r["/state"]), len(r[ROW_TOPIC]))
    cols: dict[str, np.ndarray] = {c: np.full(n, np.nan) for c in COLUMNS}

    def fill(topic: str) -> None:
        if not r[topic]:
            return
        arr = np.asarray(r[topic][:n], dtype=np.float64)
        for name, j in columns_from(topic):
            cols[name][: len(arr)] = arr[:, j]

    for topic in DATA_TOPICS:
        fill(topic)
    if r.get(SQUAT_TOPIC):  # lockstep in shallow water: the squat of the LF state (else NaN: not on the wire)
        sq = np.asarray(r[SQUAT_TOPIC][:n], dtype=np.float64)
        for j, name in enumerate(("sinkage_bow_m", "sinkage_stern_m", "ukc_m")):
            cols[name][: len(sq)] = sq[:, j]
    vessel = load_vessel(sc.vessel)
    hull = hull_points(vessel)
    wps = np.ascontiguousarray(sc.waypoint_array(), dtype=np.float64)
    track_metrics(wps, hull, sc.R_w, cols["x"], cols["y"], cols["theta"], cols["cte"], cols["we"], cols["cte_path"])
    ts = pd.DataFrame(cols)
    for name in INTEGER_COLUMNS:
        ts[name] = ts[name].astype(np.int64)
    mets = run_metrics(ts, sc, vessel.beam, finished=status is RunStatus.FINISHED)
    last_t = float(cols["time"][n - 1]) if n else None
    sim_time = last_t or 0.0
    extra = {"wall_s": wall_s, "steps": n, "realtime_factor": sim_time / wall_s if wall_s > 0 else math.nan,
             "mode": "lockstep" if lockstep else "paced"}
    from shipsim.run import end_message
    from shipsim.simulator import confined_water_warnings

    message = end_message(status, sc.time_limit_s)
    return RunResult(scenario=sc, seed=seed, status=status, metrics=mets, timeseries=ts,
                     message=message, extra=extra, warnings=confined_water_warnings(vessel, sc.environment_config()))
