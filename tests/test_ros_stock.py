"""shipsim's graph against a stock ROS 2: Kilted's rclpy on Fast DDS from PyPI (``make ros2``).

The ROS side is a short standalone script (``tests/stock_ros/``) that imports only rclpy, std_msgs and the
generated ``path_following_interfaces``, never shipsim, run as its own process:

* against ``shipsim launch case03 --transport rclpy --wait-for-backend``, it plays the monograph's backend node
  (calls the four init services, follows ``/state`` to the final waypoint, lists the graph's nodes); oracle for the
  run itself: ``shipsim run`` with the same seed, exactly (lockstep, float64 twins);
* beside the default cyclonedds graph (a paced simulator node), it publishes the commands and reads ``/state``:
  found within 2 s with no setting on the ROS side; listing our nodes needs the one Fast DDS setting of
  docs/ros2.md (``fastdds.type_propagation = disabled``), because cyclonedds 11.0.1 rejects the type objects Fast
  DDS sends for types with arrays or sequences, so ``ros_discovery_info`` never matches without it.

Also here, as they need the same ``make ros2``: the rclpy transport's paced launch, and its lockstep run equal to
``shipsim run`` column by column (as ``tests/test_ros_launch.py`` checks the cyclonedds transport).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import missing
from mcap_check import assert_mcap_reads_like_rosbags
from ros_domains import claim

STOCK = Path(__file__).resolve().parent / "stock_ros"
SHIPSIM = str(Path(sys.executable).parent / "shipsim")
DOMAIN = claim(120, 159, count=3)
ROS_NAMES = ("pydyna_simple_node", "gps_imu_simul_node", "wave_filter_node", "los_guidance_node",
             "yaw_controller_node", "surge_controller_node", "control_allocation_node")
"""Our seven nodes as ``ros2 node list`` names them (the launcher adds ``launch_node``)."""


def _without_rudder_rate(run: dict) -> dict:
    """A run's JSON object without ``rudder_rate_mean_deg_s``: the achieved rudder is not on the wire (State has no
    actuator fields), so a graph's run reports it as unknown (None) where the in-process run has it."""
    out = dict(run)
    out.pop("rudder_rate_mean_deg_s")
    return out


@pytest.fixture(scope="module", autouse=True)
def _stock_ros2():
    probe = subprocess.run([sys.executable, "-c", "import rclpy, path_following_interfaces.srv"],
                           capture_output=True, text=True, timeout=60)
    if probe.returncode != 0:
        missing(f"stock ROS 2 (rclpy + path_following_interfaces) not importable: run `make ros2` "
                f"({probe.stderr.strip().splitlines()[-1] if probe.stderr.strip() else ''})")


def _env(domain: int, **extra: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith(("ROS_", "RMW_", "FASTDDS_", "CYCLONEDDS_"))}
    env["ROS_DOMAIN_ID"] = str(domain)
    env.update(extra)
    return env


def _case3_json(tmp_path: Path) -> Path:
    from shipsim.scenario import load_scenario

    sc = load_scenario("case03")
    ini = sc.initial
    case = {"initial": {"x": ini.x, "y": ini.y, "theta": ini.theta, "u": ini.u, "v": ini.v, "r": ini.r},
            "waypoints": [[w.x, w.y, w.speed] for w in sc.waypoints], "radius": sc.R_w_final, "timeout": 240.0}
    path = tmp_path / "case03.json"
    path.write_text(json.dumps(case))
    return path


def _stock_backend_run(folder: Path) -> tuple[subprocess.CompletedProcess[str], subprocess.Popen[str], str, str]:
    """``shipsim launch case03 --transport rclpy --wait-for-backend`` driven by the stock backend; returns the
    backend's completed process, the launcher, and the launcher's stdout and stderr."""
    folder.mkdir(parents=True, exist_ok=True)
    env = _env(DOMAIN)
    launcher = subprocess.Popen(
        [SHIPSIM, "launch", "case03", "--transport", "rclpy", "--wait-for-backend",
         "--json", "--record", str(folder / "bag"), "--log-dir", str(folder / "logs"), "--start-timeout", "240"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        # the contract of --wait-for-backend: call the services once the launcher says the graph is wired
        assert launcher.stderr is not None
        for line in launcher.stderr:
            if "graph wired" in line:
                break
        else:
            raise AssertionError(f"the launcher ended before the graph was wired: {launcher.communicate()}")
        stock = subprocess.run([sys.executable, str(STOCK / "backend.py"), str(_case3_json(folder))],
                               capture_output=True, text=True, env=env, timeout=400)
        out, err = launcher.communicate(timeout=120)
    finally:
        if launcher.poll() is None:
            launcher.kill()
            launcher.wait()
    return stock, launcher, out, err


@pytest.mark.slow
def test_a_stock_backend_drives_case3_through_the_rclpy_nodes(tmp_path):
    from shipsim.run import run_scenario
    from shipsim.scenario import load_scenario

    stock, launcher, out, err = _stock_backend_run(tmp_path)
    assert stock.returncode == 0, stock.stdout + stock.stderr + err[-3000:]
    seen = json.loads(stock.stdout.strip().splitlines()[-1])
    assert set(seen["responses"]) == {"/init_setpoints", "/init_surge_control", "/init_yaw_control", "/init_simul"}
    sc = load_scenario("case03")
    assert seen["closest_to_final_m"] <= sc.R_w_final, (seen, err[-3000:])  # it saw the ship reach the final wp
    # it received /state to the end (a stock subscriber keeps the last 10: at ~700 steps/s it skips some)
    assert seen["states"] > 1000 and seen["last"][2] > 900.0
    assert set(ROS_NAMES) | {"launch_node", "stock_backend"} <= set(seen["nodes"])
    assert launcher.returncode == 0, err[-3000:]
    got = json.loads(out.strip().splitlines()[-1])["runs"][0]
    ref = run_scenario(sc, seed=3)
    assert _without_rudder_rate(got) == _without_rudder_rate(ref.to_json_dict())  # lockstep over rclpy = in-process
    assert_mcap_reads_like_rosbags(tmp_path / "bag")
    from shipsim.record import bag_info

    counts = {t.topic: t.count for t in bag_info(tmp_path / "bag").topics}
    events = {t: counts[t] for t in ("/waypoints", "/end", "/shutdown")}
    assert min(events.values()) >= 1, events


def _paced_simulator(domain: int, log: Path) -> subprocess.Popen[bytes]:
    with log.open("wb") as fh:
        return subprocess.Popen([SHIPSIM, "node", "simulator", "--vessel", "tanker_l186",
                                 "--environment", "calm", "--pace", "5"],
                                stdout=fh, stderr=subprocess.STDOUT, env=_env(domain))


def _init_simul_over_cyclone(domain: int) -> None:
    from shipsim.interfaces.topics import INIT_VALUES
    from shipsim.ros.convert import state_msg
    from shipsim.ros.dds import Node

    node = Node("test_backend", domain_id=domain)
    try:
        node.client("/init_simul", INIT_VALUES).call(timeout_s=90.0, initial_state=state_msg(0, 0, 1.2, 2, 0, 0, 0),
                                                     surge=1.5, yaw=0.0)
    finally:
        node.close()


def _commands(domain: int, seconds: float, **extra: str) -> dict:
    proc = subprocess.run([sys.executable, str(STOCK / "commands.py"), "0.3", "1.5", str(seconds)],
                          capture_output=True, text=True, env=_env(domain, **extra), timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


@pytest.mark.slow
def test_a_stock_node_beside_the_cyclonedds_graph(tmp_path):
    domain = DOMAIN + 1
    sim = _paced_simulator(domain, tmp_path / "sim.log")
    try:
        _init_simul_over_cyclone(domain)  # services do not cross the middlewares (docs/ros2.md)
        # no setting on the ROS side: found within 2 s, topics both ways
        seen = _commands(domain, 4.0)
        assert seen["state_publisher_after_s"] is not None and seen["state_publisher_after_s"] < 2.0, seen
        assert seen["rudder_matched_after_s"] is not None and seen["rudder_matched_after_s"] < 2.0, seen
        assert seen["topics"]["/state"] == ["path_following_interfaces/msg/State"]
        assert seen["states"] > 10
        # its rudder command reached our simulator (calm water: without it the ship would not turn): positive
        # rudder turns the ship to port (r > 0, growing)
        assert seen["r"][1] > 1e-4 and seen["r"][1] > seen["r"][0], seen
        # listing our nodes: only with Fast DDS's type propagation off (cyclonedds rejects its type objects)
        listed = _commands(domain, 2.0, FASTDDS_DEFAULT_PROFILES_FILE=str(STOCK / "fastdds_no_type_propagation.xml"))
        assert "pydyna_simple_node" in listed["nodes"], listed
        assert listed["states"] > 0
    finally:
        sim.terminate()
        try:
            sim.wait(timeout=10)
        except subprocess.TimeoutExpired:
            sim.kill()
            sim.wait()


@pytest.mark.slow
def test_paced_launch_on_rclpy(tmp_path):
    from shipsim import resources

    text = Path(resources.resolve("cases", "case03")).read_text()
    assert "time_limit_s = 3600.0" in text
    path = tmp_path / "short.toml"
    path.write_text(text.replace("time_limit_s = 3600.0", "time_limit_s = 10.0"))
    out = subprocess.run([SHIPSIM, "launch", str(path), "--transport", "rclpy", "--pace", "10", "--json"],
                         capture_output=True, text=True, env=_env(DOMAIN), timeout=300)
    assert out.returncode == 0, out.stderr[-3000:]
    run = json.loads(out.stdout.strip().splitlines()[-1])["runs"][0]
    assert run["status"] == "time_limit" and run["seed"] == 3


@pytest.mark.slow
def test_rclpy_lockstep_equals_the_in_process_run_column_by_column():
    import numpy as np

    from shipsim.ros.launch import launch
    from shipsim.run import run_scenario
    from shipsim.scenario import load_scenario

    sc = load_scenario("case03")
    ref = run_scenario(sc, seed=3)
    # no retry: the launcher starts once every reader and writer is matched in its own process's view (the
    # nodes' wiring reports); before, 5 of 10 loaded launches lost a first message and stalled at step 0 or 1
    # (benchmarks/launch_startup.py)
    res = launch(sc, seed=3, domain_id=DOMAIN + 2, transport="rclpy")  # not the paced launch's domain
    assert _without_rudder_rate(res.to_json_dict()) == _without_rudder_rate(ref.to_json_dict())
    a, b = ref.timeseries, res.timeseries
    assert len(a) == len(b)
    for col in a.columns:
        if col in ("rudder", "propeller"):  # achieved actuator states are not on the wire (State has none)
            continue
        np.testing.assert_array_equal(b[col].to_numpy(), a[col].to_numpy(), err_msg=col)


def test_each_rclpy_node_sees_its_own_matches():
    # the wiring check on the stock RMW (Fast DDS): its matched counts, in each process's own view
    from test_ros_transport import two_nodes_match

    two_nodes_match("rclpy", DOMAIN + 1)
