"""The whole node graph, one process per node, on a loopback domain of its own.

Oracle for the lockstep run: ``shipsim run`` (shipsim.run.run_scenario) with the same seed.  The lockstep graph
exchanges the float64 twins of the messages and runs the same blocks in the same order, so the comparison is
exact (==), not approximate.
"""

from __future__ import annotations

import json
import math
import os
import signal
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from mcap_check import assert_mcap_reads_like_rosbags
from ros_domains import claim
from shipsim.record import bag_info, read_messages
from shipsim.ros.launch import NodeDiedError, launch
from shipsim.run import run_scenario
from shipsim.scenario import load_scenario, with_autopilot

BASE_DOMAIN = claim(160, 198, count=7)  # seven domains of this test process's own (see ros_domains.py)


def _no_orphans(procs):
    assert all(p.proc.poll() is not None for p in procs), "every started node process must have ended"
    # and each would stop by itself if the launcher were killed (test_nodes_exit_when_their_launcher_is_killed)
    assert all(f"--parent-pid={os.getpid()}" in p.proc.args for p in procs)


def _assert_same_metrics(res, ref, msg=""):
    """Every metric equal, except the achieved rudder's rate: the achieved rudder is not on the wire (State has no
    actuator fields), so the graph's runs report it as unknown."""
    a, b = dict(ref.to_json_dict()), dict(res.to_json_dict())
    assert b.pop("rudder_rate_mean_deg_s") is None and math.isfinite(a.pop("rudder_rate_mean_deg_s"))
    assert b == a, msg


def test_lockstep_robust_profile_equals_in_process_run(tmp_path):
    """Also a ship that starts underway: the simulator node starts from the scenario's initial propeller rate, as
    the in-process loop does (the robustness suite's files set it)."""
    sc = with_autopilot(load_scenario("case03"), "robust")
    sc = sc.model_copy(update={"initial": sc.initial.model_copy(update={"propeller": 0.6})})
    ref = run_scenario(sc, seed=3)
    res = launch(sc, seed=3, domain_id=BASE_DOMAIN + 5)
    assert res.status == ref.status == "finished"
    _assert_same_metrics(res, ref)
    a, b = ref.timeseries, res.timeseries
    assert len(a) == len(b)
    for col in a.columns:
        if col in ("rudder", "propeller"):
            continue
        np.testing.assert_array_equal(b[col].to_numpy(), a[col].to_numpy(), err_msg=col)


def test_a_graph_run_that_grounds_ends_grounded_with_the_in_process_rows(tmp_path):
    """Case 1 in 9 m of calm water (0.5 m under the keel) grounds as it speeds up.  Oracle: the in-process run of
    the same scenario and seed, which stops with status grounded and keeps the steps before.  The graph's simulator
    says why it stopped (``/_shipsim/simulator_status``) and the launcher ends the run at once with the same status,
    rows and metrics (before, it waited for guidance output that never came and failed without a result); the squat
    columns and ukc_min_m are the in-process ones too."""
    from shipsim.environment import load_environment
    from shipsim.scenario import case_scenario, scenario_from_dict

    base = case_scenario(1).model_dump(mode="json")
    env = {**load_environment("calm").model_dump(mode="json"), "water_depth": 9.0}
    sc = scenario_from_dict({**base, "environment": env}, "test")
    ref = run_scenario(sc, seed=1)
    assert ref.status == "grounded"
    res = launch(sc, seed=1, domain_id=BASE_DOMAIN + 6)
    assert res.status == "grounded" and "grounded" in res.message
    a, b = ref.timeseries, res.timeseries
    assert len(b) == len(a) > 1000
    assert np.isfinite(a["ukc_m"]).all() and a["ukc_m"].min() > 0.0
    for col in a.columns:
        if col in ("rudder", "propeller"):  # achieved actuators are not on the wire: NaN in the graph's series
            assert b[col].isna().all(), col
            continue
        # the squat of the LF state too, from the simulator's /_lockstep/squat twin
        np.testing.assert_array_equal(b[col].to_numpy(), a[col].to_numpy(), err_msg=col)
    assert res.metrics["ukc_min_m"] == ref.metrics["ukc_min_m"]
    for key in ("cte_mean", "cte_max", "we_mean", "we_max", "reached_final", "cte_path_mean"):
        assert res.metrics[key] == ref.metrics[key], key


def test_lockstep_case3_equals_in_process_run_and_records_a_bag(tmp_path):
    sc = load_scenario("case03")
    ref = run_scenario(sc, seed=3)
    started = []
    env_before = os.environ.get("ROS_DOMAIN_ID")
    res = launch(sc, seed=3, record=tmp_path / "bag", domain_id=BASE_DOMAIN, on_started=started.extend)
    _no_orphans(started)
    assert os.environ.get("ROS_DOMAIN_ID") == env_before  # domain_id is for this launch, not for the caller
    # the guidance ends the run with /end, so no node quits before the last step's commands (seen under load)
    assert "--on-finish=end" in next(p for p in started if p.name == "los_guidance").proc.args
    stale = ("if this fails right after a compiled module was edited, clear .cache/numba: numba does not invalidate "
             "a cached kernel when a module it calls changes, so in-process and node processes may run different code")
    assert res.status == ref.status, stale
    _assert_same_metrics(res, ref, stale)
    a, b = ref.timeseries, res.timeseries
    assert len(a) == len(b)
    for col in a.columns:
        if col in ("rudder", "propeller"):  # achieved actuator states are not on the wire (State has none)
            continue
        np.testing.assert_array_equal(b[col].to_numpy(), a[col].to_numpy(), err_msg=col)
    info = bag_info(tmp_path / "bag")
    counts = {t.topic: t.count for t in info.topics}
    # every state, including the finishing step's; the simulator may also have stepped once more with that step's
    # commands before the guidance's shutdown reached it (the graph is asynchronous there; the metrics are not)
    assert counts["/state"] in (len(a), len(a) + 1)
    assert counts["/desired_yaw_angle"] == len(a)
    assert info.storage == "mcap" and info.version == 9
    # stamps: the simulation time in ns, as `shipsim run --bag` stamps it (not the float32 time field's value,
    # which is off by up to 30 us at t = 940 s)
    # every topic: message k belongs to step k (a topic without a time field was stamped with the time of the
    # latest state the recorder had taken, up to 64 messages in one batch, 0.7 s off at the start)
    want = [round(t * 1e9) for t in a["time"]]
    for topic in ("/state", "/filtered_state", "/desired_yaw_angle", "/rudder_angle", "/propeller_rotation"):
        stamps = [t_ns for _, t_ns, _ in read_messages(tmp_path / "bag", [topic])]
        assert stamps[: len(a)] == want, topic
    first = next(m for t, _, m in read_messages(tmp_path / "bag", ["/state"]))
    assert first["position"]["x"] == pytest.approx(a["x"].iloc[0], rel=1e-6)  # the float32 ROS topic
    # every topic of the graph, the events too; and a second, independent reader agrees
    assert counts["/waypoints"] == 1 and counts["/end"] >= 1 and counts["/shutdown"] >= 1
    wp = next(m for t, _, m in read_messages(tmp_path / "bag", ["/waypoints"]))
    assert wp["position"]["x"] == pytest.approx([w.x for w in sc.waypoints])
    assert assert_mcap_reads_like_rosbags(tmp_path / "bag") == info.count


def test_killed_node_is_named_others_stopped_bag_readable(tmp_path):
    sc = load_scenario("case03")
    started = []

    def killer(procs):
        started.extend(procs)
        target = next(p for p in procs if p.name == "wave_filter")
        sim_log = next(p for p in procs if p.name == "simulator").log_path

        def run():
            deadline = time.monotonic() + 90
            while time.monotonic() < deadline:  # until init_simul: the run is under way
                if sim_log.exists() and b"initializing simulation" in sim_log.read_bytes():
                    break
                time.sleep(0.05)
            time.sleep(1.0)  # mid-run: case 3 takes about 9 s in lockstep
            os.kill(target.proc.pid, signal.SIGKILL)

        threading.Thread(target=run, daemon=True).start()

    with pytest.raises(NodeDiedError, match=r"node wave_filter \(pid \d+\) killed by signal SIGKILL"):
        launch(sc, record=tmp_path / "bag", domain_id=BASE_DOMAIN + 1, on_started=killer)
    _no_orphans(started)
    info = bag_info(tmp_path / "bag")
    assert info.count > 0 and any(t.topic == "/state" and t.count > 0 for t in info.topics)
    assert assert_mcap_reads_like_rosbags(tmp_path / "bag") == info.count


def test_cli_launch_json_and_paced_mode(tmp_path):
    from shipsim.cli import app

    text = (load_scenario("case03").model_dump_json())
    short = json.loads(text)
    short["time_limit_s"] = 10.0
    short.pop("reported", None)
    path = tmp_path / "short.toml"
    lines = [f"{k} = {json.dumps(v)}" for k, v in short.items() if not isinstance(v, dict | list)]
    lines += ["[initial]"] + [f"{k} = {json.dumps(v)}" for k, v in short["initial"].items()]
    for w in short["waypoints"]:
        lines += ["[[waypoints]]"] + [f"{k} = {json.dumps(v)}" for k, v in w.items()]
    path.write_text("\n".join(lines) + "\n")
    env = {"ROS_DOMAIN_ID": str(BASE_DOMAIN + 2)}
    old = {k: os.environ.get(k) for k in env}
    os.environ.update(env)
    try:
        out = CliRunner().invoke(app, ["launch", str(path), "--pace", "20", "--json"])
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    assert out.exit_code == 0, out.output
    obj = json.loads(out.output.strip().splitlines()[-1])
    assert set(obj) == {"runs", "success", "autopilot", "warnings"}  # the object of `shipsim run --json`
    run = obj["runs"][0]
    assert run["status"] == "time_limit" and run["seed"] == 3
    assert set(run) == {"cte_mean", "cte_max", "we_mean", "we_max", "cte_path_mean", "cte_path_max",
                        "rudder_rate_mean_deg_s", "reached_final", "finish_time_s", "status", "seed", "warnings",
                      "success_path", "settle_distance_m", "overshoot_m", "cte_path_settled_mean_m", "limit_cycle",
                      "overspeed", "ukc_min_m"}


def _node_pids(domain: int) -> list[int]:
    """PIDs of node processes (``python -m shipsim.ros ...``) running on ``domain``."""
    out = []
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            cmd = Path(f"/proc/{d}/cmdline").read_bytes()
            env = Path(f"/proc/{d}/environ").read_bytes()
        except OSError:
            continue
        if b"shipsim.ros" in cmd and f"ROS_DOMAIN_ID={domain}\0".encode() in env:
            out.append(int(d))
    return out


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_ctrl_c_or_sigterm_stops_the_run_and_every_process_and_closes_the_bag(tmp_path, sig):
    """Ctrl-C (SIGINT) or a plain `kill` (SIGTERM) mid-run: status "stopped", every node stopped and the bag
    closed (readable).  SIGTERM used to end the launcher at once: no metadata.yaml, an unreadable bag."""
    import subprocess
    import sys

    domain = BASE_DOMAIN + 3
    env = {**os.environ, "ROS_DOMAIN_ID": str(domain)}
    # Ctrl-C reaches a foreground process, whose SIGINT is at its default (Python's KeyboardInterrupt).  A test run
    # started in the background of a shell without job control inherits SIGINT *ignored* (POSIX: the shell ignores
    # it for background commands), and so would the launcher, which then never sees this signal (a CI run here
    # timed out so): give the launcher the foreground's disposition, as Python gives itself at start-up.
    code = ("import signal; signal.signal(signal.SIGINT, signal.default_int_handler); "
            "from shipsim.cli import main; main()")
    proc = subprocess.Popen([sys.executable, "-c", code, "launch", "case03",
                             "--pace", "1", "--log-dir", str(tmp_path / "logs"), "--record", str(tmp_path / "bag"),
                             "--json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    try:
        deadline = time.monotonic() + 90
        log = tmp_path / "logs" / "simulator.log"
        while time.monotonic() < deadline and not (log.exists() and b"initializing" in log.read_bytes()):
            time.sleep(0.1)
        assert len(_node_pids(domain)) == 7
        time.sleep(0.5)
        proc.send_signal(sig)
        out, _err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, _err.decode()
    assert json.loads(out.decode().strip().splitlines()[-1])["runs"][0]["status"] == "stopped"
    assert _node_pids(domain) == []
    assert bag_info(tmp_path / "bag").count > 0


def test_bad_record_options_fail_before_any_process_starts(tmp_path, monkeypatch):
    from shipsim.errors import InputError

    started = []
    monkeypatch.setenv("ROS_DOMAIN_ID", "300")
    with pytest.raises(InputError, match=r"ROS_DOMAIN_ID=300 must be in \[0, 232\]"):
        launch(load_scenario("case03"), on_started=started.extend)
    with pytest.raises(InputError, match=r"domain 233 must be in \[0, 232\]"):
        launch(load_scenario("case03"), domain_id=233, on_started=started.extend)
    monkeypatch.delenv("ROS_DOMAIN_ID")
    with pytest.raises(InputError, match="already exists"):
        launch(load_scenario("case03"), record=tmp_path, on_started=started.extend)
    with pytest.raises(InputError, match="unknown topic"):
        launch(load_scenario("case03"), record=tmp_path / "b", topics=["/nope"], on_started=started.extend)
    assert started == []


def test_nodes_exit_when_their_launcher_is_killed(tmp_path):
    """A launcher killed with SIGKILL cannot stop its nodes: each node started with ``--parent-pid`` (as the
    launcher starts them) watches its parent and stops when it is gone, so no orphan keeps running."""
    import subprocess
    import sys

    domain = BASE_DOMAIN + 4
    env = {**os.environ, "ROS_DOMAIN_ID": str(domain)}
    script = tmp_path / "launcher.sh"  # a stand-in launcher: a shell that starts the node and waits
    script.write_text(f"{sys.executable} -m shipsim.ros simulator --scenario case03 --parent-pid $$ "
                      f"> {tmp_path / 'sim.log'} 2>&1 &\nwait\n")
    wrapper = subprocess.Popen(["sh", str(script)], env=env)
    try:
        deadline = time.monotonic() + 60
        log = tmp_path / "sim.log"
        while time.monotonic() < deadline and b"ready" not in (log.read_bytes() if log.exists() else b""):
            time.sleep(0.1)
        assert len(_node_pids(domain)) == 1, log.read_text()
        wrapper.kill()  # the "launcher" dies without stopping its node
        wrapper.wait()
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and _node_pids(domain):
            time.sleep(0.1)
        assert _node_pids(domain) == [], (tmp_path / "sim.log").read_text()
    finally:
        for pid in _node_pids(domain):
            os.kill(pid, signal.SIGKILL)
        if wrapper.poll() is None:
            wrapper.kill()


def test_settle_waits_for_the_last_rows_of_every_topic(monkeypatch):
    """The end of a run waits until every topic holds the rows counted (not a fixed pause): here the last
    propeller command arrives 0.5 s late, as it did on a loaded machine.  The clock is a fake one that each
    ``spin_once(timeout_s)`` advances by ``timeout_s``, so the bounds are checked without wall time."""
    from types import SimpleNamespace

    import shipsim.ros.launch as launch_mod
    from shipsim.ros.launch import DATA_TOPICS, Recorder, settle_rows

    clock = [1000.0]
    monkeypatch.setattr(launch_mod, "time", SimpleNamespace(monotonic=lambda: clock[0]))
    rec = Recorder()
    for t in DATA_TOPICS:
        rec.add(t, (1.0,))
    rec.rows["/propeller_rotation"].clear()
    start = clock[0]

    class LateNode:
        spins = 0

        def spin_once(self, timeout_s):
            self.spins += 1
            clock[0] += timeout_s
            if clock[0] - start > 0.5 and not rec.rows["/propeller_rotation"]:
                rec.add("/propeller_rotation", (1.0,))

    node = LateNode()
    settle_rows(node, rec, lambda: 1, 0.2)
    assert rec.steps == 1
    assert 0.5 < clock[0] - start <= 0.5 + 0.02 + 1e-9  # it waited for the late row, and returned on it
    node.spins, t0 = 0, clock[0]
    settle_rows(node, rec, lambda: 2, 0.0, max_s=0.3)  # rows that never come: bounded wait
    assert 0.3 <= clock[0] - t0 <= 0.3 + 0.02 + 1e-9
    assert node.spins <= 16


@pytest.mark.parametrize(("states", "finished", "want"), [
    (30, False, ("grounded", 30)),  # a grounding mid-run: the rows of the states published
    (60, False, ("time_limit", 51)),  # after the time limit's row count: the time limit, as the in-process loop
    (51, False, ("time_limit", 51)),  # the step after the last row (the in-process loop does not take it)
    (30, True, ("finished", 30)),  # the guidance's /end, heard after the status of the step after the finish
])
def test_a_simulator_stop_ends_the_run_as_the_in_process_loop(monkeypatch, states, finished, want):
    """Launch.poll with a fake launcher node (no processes): the simulator's status ``grounded N`` ends the run with
    N rows, unless the time limit (51 rows: 5 s at 0.1 s) or the guidance's finish came first in the in-process
    order; /end may reach the launcher after the status (different writers, no order between them)."""
    from types import SimpleNamespace

    import shipsim.ros.launch as launch_mod
    from shipsim.ros.launch import DATA_TOPICS, Launch

    monkeypatch.setattr(launch_mod, "drain", lambda node, quiet_s: node.spin_once(0.0))
    monkeypatch.setattr(launch_mod, "settle_rows", lambda *a, **k: None)
    sc = load_scenario("case01").model_copy(update={"time_limit_s": 5.0})
    run = Launch(sc, seed=1, pace=0.0, domain_id=0, log_dir=None)
    assert sc.max_rows == 51
    for t in DATA_TOPICS:
        for k in range(min(states, 51)):
            run.rec.add(t, (0.0,) * 6 + (k * 0.1,))
    ends: list[bool] = []

    class FakeNode:
        def spin_once(self, timeout_s):
            if run.stopped is None:
                run._on_simulator_status(SimpleNamespace(data=f"grounded {states}"))
            elif finished:
                run._on_finished(None)  # /end after the status
            return 0

    run.node = FakeNode()
    run._end_pub = SimpleNamespace(write=lambda msg: ends.append(msg.data))
    status, rows = run.poll(stall_timeout_s=5.0)
    assert (status.value, rows) == want
    assert ends == ([True] if want[0] == "time_limit" else [])
    run._on_simulator_status(SimpleNamespace(data="not a status"))  # malformed: ignored, logged


def test_a_stalled_graph_says_where_its_message_was_lost(monkeypatch):
    """Launch.poll with a fake launcher node and a fake clock: no new guidance output for the stall timeout is a
    LaunchTimeoutError that gives the messages recorded per topic and names the topics short of the others (as
    the rclpy start-up race looked: the simulator's first state recorded, the GPS node's output missing)."""
    from types import SimpleNamespace

    import shipsim.ros.launch as launch_mod
    from shipsim.ros.launch import DATA_TOPICS, Launch, LaunchTimeoutError

    clock = [1000.0]
    monkeypatch.setattr(launch_mod, "time", SimpleNamespace(monotonic=lambda: clock[0],
                                                            sleep=lambda s: clock.__setitem__(0, clock[0] + s)))
    sc = load_scenario("case01").model_copy(update={"time_limit_s": 5.0})
    run = Launch(sc, seed=1, pace=0.0, domain_id=0, log_dir=None)
    run.rec.add("/state", (0.0,) * 7)
    run.node = SimpleNamespace(spin_once=lambda timeout_s: 0)
    with pytest.raises(LaunchTimeoutError) as err:
        run.poll(stall_timeout_s=5.0)
    text = str(err.value)
    assert text.startswith("no new guidance output for 5.0 s (at step 0); messages recorded per topic: /state 1, ")
    assert text.endswith("the first messages missing are on " + ", ".join(DATA_TOPICS[1:]))


def test_drain_takes_messages_until_the_readers_are_quiet(monkeypatch):
    """After /end the launcher takes what its readers hold until nothing has come for ``quiet_s`` (the last rows
    may still be queued behind /end on a loaded machine), bounded by ``max_s``.  Fake clock as above."""
    from types import SimpleNamespace

    import shipsim.ros.launch as launch_mod
    from shipsim.ros.launch import drain

    clock = [1000.0]
    monkeypatch.setattr(launch_mod, "time", SimpleNamespace(monotonic=lambda: clock[0]))

    class Busy:
        def __init__(self, busy_s):
            self.until = clock[0] + busy_s

        def spin_once(self, timeout_s):
            clock[0] += timeout_s
            return 5 if clock[0] <= self.until else 0

    t0 = clock[0]
    drain(Busy(1.0), 0.3)
    assert 1.3 <= clock[0] - t0 <= 1.3 + 0.04 + 1e-9
    t0 = clock[0]
    drain(Busy(100.0), 0.3, max_s=2.0)  # never quiet: bounded
    assert 2.0 <= clock[0] - t0 <= 2.0 + 0.02 + 1e-9


def test_a_recording_with_a_missed_message_is_refused():
    """A lockstep result is built from the recorder only when it holds every step: a topic short of the rows, or a
    state missing in the middle (its times skip a step), raises RecorderGapError instead of a shifted result."""
    from shipsim.ros.launch import DATA_TOPICS, Recorder, RecorderGapError, check_complete

    dt = 0.1

    def full(n: int) -> Recorder:
        rec = Recorder()
        for t in DATA_TOPICS:
            for k in range(n):
                rec.add(t, (0.0,) * 6 + (k * dt,))
        return rec

    check_complete(full(5), 5, dt)
    rec = full(6)  # one more state than rows (the simulator's step after the finish): fine
    check_complete(rec, 5, dt)
    rec = full(5)
    del rec.rows["/desired_yaw_angle"][2]
    with pytest.raises(RecorderGapError, match="/desired_yaw_angle"):
        check_complete(rec, 5, dt)
    rec = full(6)
    del rec.rows["/filtered_state"][2]  # still 5 messages, but step 2 is not among them
    with pytest.raises(RecorderGapError, match=r"/filtered_state has time 0\.3 s, not step 2"):
        check_complete(rec, 5, dt)
    rec = full(5)  # shallow water: the squat twin is one more per-step topic, with its step's time too
    rec.rows["/squat"] = [(0.1, 0.1, 2.0, k * dt) for k in range(6)]
    check_complete(rec, 5, dt)
    del rec.rows["/squat"][2]
    with pytest.raises(RecorderGapError, match=r"/squat has time 0\.3 s, not step 2"):
        check_complete(rec, 5, dt)


def test_cli_launch_error_before_the_run_claims_no_bag(tmp_path):
    from typer.testing import CliRunner

    from shipsim.cli import app

    (tmp_path / "old").mkdir()
    out = CliRunner().invoke(app, ["launch", "case03", "--record", str(tmp_path / "old")])
    assert out.exit_code == 2 and "already exists" in out.output
    assert "readable" not in out.output  # no bag was written by this launch
    out = CliRunner().invoke(app, ["launch", "no_such_case", "--record", str(tmp_path / "new")])
    assert out.exit_code == 2 and "readable" not in out.output and not (tmp_path / "new").exists()


def test_two_test_processes_never_claim_the_same_domain(tmp_path):
    """Two test runs at once: the second process gets other domains than this one's (oracle: the lock files)."""
    import subprocess
    import sys

    code = ("import sys; sys.path.insert(0, sys.argv[1]); from ros_domains import claim; "
            "print(claim(160, 198, count=5))")
    other = int(subprocess.check_output([sys.executable, "-c", code, str(Path(__file__).parent)], text=True))
    assert not set(range(other, other + 5)) & set(range(BASE_DOMAIN, BASE_DOMAIN + 7))


def test_a_graph_that_does_not_wire_up_is_started_again_once(monkeypatch, capfd):
    # the first start's graph never wires (a gap that stays): its nodes are stopped and new ones started, which
    # run the case as the in-process loop does; when no start wires, the error names the gap
    import shipsim.ros.launch as ln

    sc = load_scenario("case03")
    ref = run_scenario(sc, seed=3)
    monkeypatch.setattr(ln, "WIRE_TIMEOUT_S", 1.0)
    real = ln.Launch.wiring_gaps
    first: list[object] = []

    def gaps(self):
        if not first:
            first.append(self)
        return ["a reader that never matches (test)"] if self is first[0] else real(self)

    monkeypatch.setattr(ln.Launch, "wiring_gaps", gaps)
    started = []
    res = launch(sc, seed=3, domain_id=BASE_DOMAIN, on_started=started.append)
    assert len(started) == 2
    _assert_same_metrics(res, ref)
    for procs in started:
        _no_orphans(procs)
    assert ("did not wire up in time: a reader that never matches (test); starting the nodes again (attempt 2 of 2)"
            in capfd.readouterr().err)

    monkeypatch.setattr(ln.Launch, "wiring_gaps", lambda self: ["a writer that never matches (test)"])
    monkeypatch.setattr(ln, "START_ATTEMPTS", 1)  # the last start: the error goes out
    started.clear()
    with pytest.raises(ln.GraphWiringError, match="a writer that never matches"):
        launch(sc, seed=3, domain_id=BASE_DOMAIN, on_started=started.append)
    assert len(started) == 1
    _no_orphans(started[0])
