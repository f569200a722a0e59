"""The simulator node seen from a test client written only against the plain cyclonedds API, as a ROS 2 node
(rmw_cyclonedds_cpp) looks on the wire: hand-written IdlStructs with the ROS type names, ``rt/`` topics,
``rq/…Request`` / ``rr/…Reply`` with the 16-byte request header, ROS default QoS.

Oracle for the states: the in-process :class:`shipsim.simulator.Simulator` stepped with the same (float32)
commands; the node publishes float32 fields, so the comparison is ``np.float32(in-process) == received`` (exact:
both round the same float64 to the nearest float32).
"""

# no "from __future__ import annotations": cyclonedds resolves the field annotations at class creation

import math
import os
import subprocess
import sys
import time
from dataclasses import dataclass, field

import numpy as np
import pytest
from cyclonedds.core import Policy, Qos
from cyclonedds.domain import Domain, DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl import types as t
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

from ros_domains import claim
from shipsim.scenario import load_scenario
from shipsim.state import ShipState

# --- the ROS 2 wire types, written by hand (NOT derived from our .msg parser) ---------------------------------


@dataclass
class Position(IdlStruct, typename="path_following_interfaces::msg::dds_::Position_"):
    x: t.float32 = 0.0
    y: t.float32 = 0.0
    theta: t.float32 = 1.57079632679


@dataclass
class Velocity(IdlStruct, typename="path_following_interfaces::msg::dds_::Velocity_"):
    u: t.float32 = 1.0
    v: t.float32 = 0.0
    r: t.float32 = 0.0


@dataclass
class State(IdlStruct, typename="path_following_interfaces::msg::dds_::State_"):
    position: Position = field(default_factory=Position)
    velocity: Velocity = field(default_factory=Velocity)
    time: t.float32 = 0.0


@dataclass
class PositionsXY(IdlStruct, typename="path_following_interfaces::msg::dds_::PositionsXY_"):
    x: t.sequence[t.float32] = field(default_factory=list)
    y: t.sequence[t.float32] = field(default_factory=list)


@dataclass
class Waypoints(IdlStruct, typename="path_following_interfaces::msg::dds_::Waypoints_"):
    position: PositionsXY = field(default_factory=PositionsXY)
    velocity: t.sequence[t.float32] = field(default_factory=list)


@dataclass
class InitValuesRequest(IdlStruct, typename="path_following_interfaces::srv::dds_::InitValues_Request_"):
    guid: t.uint64 = 0  # rmw_cyclonedds cdds_request_header
    seq: t.int64 = 0
    initial_state: State = field(default_factory=State)
    waypoints: Waypoints = field(default_factory=Waypoints)
    surge: t.float32 = 0.0
    yaw: t.float32 = 0.0


@dataclass
class InitValuesResponse(IdlStruct, typename="path_following_interfaces::srv::dds_::InitValues_Response_"):
    guid: t.uint64 = 0
    seq: t.int64 = 0
    surge: t.float32 = 0.0
    yaw: t.float32 = 0.0


@dataclass
class Float32(IdlStruct, typename="std_msgs::msg::dds_::Float32_"):
    data: t.float32 = 0.0


@dataclass
class Bool(IdlStruct, typename="std_msgs::msg::dds_::Bool_"):
    data: bool = False


@dataclass
class Gid(IdlStruct, typename="rmw_dds_common::msg::dds_::Gid_"):
    data: t.array[t.uint8, 16] = field(default_factory=lambda: [0] * 16)


@dataclass
class NodeEntitiesInfo(IdlStruct, typename="rmw_dds_common::msg::dds_::NodeEntitiesInfo_"):
    node_namespace: t.bounded_str[256] = ""
    node_name: t.bounded_str[256] = ""
    reader_gid_seq: t.sequence[Gid] = field(default_factory=list)
    writer_gid_seq: t.sequence[Gid] = field(default_factory=list)


@dataclass
class ParticipantEntitiesInfo(IdlStruct, typename="rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_"):
    gid: Gid = field(default_factory=Gid)
    node_entities_info_seq: t.sequence[NodeEntitiesInfo] = field(default_factory=list)


LOOPBACK = ("<CycloneDDS><Domain Id='any'><General><Interfaces><NetworkInterface name='lo'/></Interfaces>"
            "<AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex>"
            "<MaxAutoParticipantIndex>32</MaxAutoParticipantIndex><Peers><Peer address='127.0.0.1'/></Peers>"
            "</Discovery></Domain></CycloneDDS>")
ROS_QOS = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.Durability.Volatile,
              Policy.History.KeepLast(10))
DOMAIN = claim(120, 159)  # a domain of this test process's own (see ros_domains.py)


def _wait(cond, timeout=30.0, what="condition"):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        v = cond()
        if v:
            return v
        time.sleep(0.01)
    raise AssertionError(f"timed out waiting for {what}")


@pytest.fixture(scope="module")
def graph(tmp_path_factory):
    """A simulator node process (ROS wire: float32 topics) and a plain-cyclonedds client participant."""
    log = tmp_path_factory.mktemp("sim") / "simulator.log"
    env = {**os.environ, "ROS_DOMAIN_ID": str(DOMAIN)}
    env.pop("CYCLONEDDS_URI", None)
    with log.open("wb") as fh:
        # --parent-pid: the node stops by itself even if this pytest process is killed before the teardown
        proc = subprocess.Popen([sys.executable, "-m", "shipsim.ros", "simulator", "--scenario", "case03",
                                 f"--parent-pid={os.getpid()}"], stdout=fh, stderr=subprocess.STDOUT, env=env)
    domain = Domain(DOMAIN, LOOPBACK)
    dp = DomainParticipant(DOMAIN)
    c = {
        "proc": proc, "log": log, "dp": dp, "domain": domain,
        "state": DataReader(dp, Topic(dp, "rt/state", State), qos=ROS_QOS),
        "rudder": DataWriter(dp, Topic(dp, "rt/rudder_angle", Float32), qos=ROS_QOS),
        "prop": DataWriter(dp, Topic(dp, "rt/propeller_rotation", Float32), qos=ROS_QOS),
        "end": DataWriter(dp, Topic(dp, "rt/end", Bool), qos=ROS_QOS),
        "req": DataWriter(dp, Topic(dp, "rq/init_simulRequest", InitValuesRequest), qos=ROS_QOS),
        "rep": DataReader(dp, Topic(dp, "rr/init_simulReply", InitValuesResponse), qos=ROS_QOS),
        "seq": 0,
    }
    try:
        _wait(lambda: c["req"].get_matched_subscriptions() and c["rep"].get_matched_publications()
              and c["state"].get_matched_publications() and c["rudder"].get_matched_subscriptions()
              and c["prop"].get_matched_subscriptions() and c["end"].get_matched_subscriptions(),
              timeout=60, what="the simulator node's endpoints")
        yield c
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def _init(c, x=0.0, y=0.0, theta=1.2, u=2.0, surge=1.0, yaw=0.0):
    c["seq"] += 1
    guid = c["req"].instance_handle & 0xFFFFFFFFFFFFFFFF  # rmw: the request writer's instance handle
    c["req"].write(InitValuesRequest(guid=guid, seq=c["seq"], initial_state=State(
        Position(x, y, theta), Velocity(u, 0.0, 0.0), 0.0), surge=surge, yaw=yaw))
    rep = _wait(lambda: [s for s in c["rep"].take(N=10) if s.guid == guid and s.seq == c["seq"]],
                what="the init_simul reply")[0]
    return rep, _next_state(c)


def _next_state(c):
    return _wait(lambda: c["state"].take(N=1), what="a state")[0]


def _step(c, rudder, prop):
    c["rudder"].write(Float32(rudder))
    c["prop"].write(Float32(prop))
    return _next_state(c)


def _f32(v):
    return float(np.float32(v))


def test_init_simul_then_steps_equal_in_process_simulator(graph):
    from shipsim.run import build_blocks

    rep, s0 = _init(graph, surge=1.0, yaw=0.0)
    assert (rep.surge, rep.yaw) == (1.0, 0.0)
    sim = build_blocks(load_scenario("case03")).simulator
    ref = sim.reset(ShipState(x=0.0, y=0.0, theta=_f32(1.2), u=2.0))  # the node takes theta at float32 (1.2)...
    # ...unless it equals the scenario's value at float32 precision: then the scenario's float64 1.2 (snap rule)
    ref = sim.reset(ShipState(x=0.0, y=0.0, theta=1.2, u=2.0))
    assert s0.time == 0.0 and s0.position.x == _f32(ref.x) and s0.position.theta == _f32(ref.theta)
    for rudder, prop in [(0.1, 1.0), (-0.2, 1.2), (0.35, 0.8)]:
        s = _step(graph, rudder, prop)
        ref = sim.step(_f32(rudder), _f32(prop))
        got = (s.position.x, s.position.y, s.position.theta, s.velocity.u, s.velocity.v, s.velocity.r, s.time)
        want = tuple(_f32(v) for v in (ref.x, ref.y, ref.theta, ref.u, ref.v, ref.r, ref.time))
        assert got == want


def test_nan_command_is_rejected_and_last_valid_kept(graph):
    from shipsim.run import build_blocks

    _init(graph)
    sim = build_blocks(load_scenario("case03")).simulator
    sim.reset(ShipState(theta=1.2, u=2.0))
    _step(graph, 0.2, 1.1)
    sim.step(_f32(0.2), _f32(1.1))
    s = _step(graph, math.nan, 1.1)
    ref = sim.step(_f32(0.2), _f32(1.1))  # the NaN rudder is replaced by the last valid one
    assert s.position.theta == _f32(ref.theta) and s.velocity.r == _f32(ref.r)
    log = _wait(lambda: "rejected non-finite rudder_angle command nan" in graph["log"].read_text(),
                what="the rejection in the log")
    assert log


def test_end_then_new_init_simul_starts_a_new_run(graph):
    from shipsim.run import build_blocks

    _init(graph)
    _step(graph, 0.0, 1.0)
    ended = graph["log"].read_text().count("user requested simulation to end")
    graph["end"].write(Bool(True))
    # wait for the node to have handled `end` (a fixed pause let late commands step the ship under load)
    _wait(lambda: graph["log"].read_text().count("user requested simulation to end") > ended, what="end handled")
    graph["rudder"].write(Float32(0.0))
    graph["prop"].write(Float32(1.0))
    time.sleep(0.3)
    assert graph["state"].take(N=10) == []  # ended: commands no longer step the ship
    _, s0 = _init(graph, x=100.0, y=-50.0, theta=0.5, u=3.0)
    ref = build_blocks(load_scenario("case03")).simulator.reset(ShipState(x=100.0, y=-50.0, theta=0.5, u=3.0))
    # reported state = manoeuvring state + first-order wave motion, hence the oracle rather than 100, -50
    assert (s0.time, s0.position.x, s0.position.y) == (0.0, _f32(ref.x), _f32(ref.y))
    s1 = _step(graph, 0.0, 1.0)
    assert s1.time == _f32(0.1)
    assert graph["proc"].poll() is None  # same process throughout


def test_ros_graph_metadata(graph):
    """USER_DATA as rmw_cyclonedds sets it and the node in ros_discovery_info (what `ros2 node list` reads).

    (cyclonedds 11.0.1's Python builtin-topic readers crash on take(); the matched-endpoint data gives the same.)
    """
    from shipsim.interfaces.hashes import rihs01

    h = graph["state"].get_matched_publications()[0]
    p = graph["state"].get_matched_publication_data(h)
    assert p.topic_name == "rt/state" and p.type_name == "path_following_interfaces::msg::dds_::State_"
    assert bytes(p.qos[Policy.Userdata].data) == f"typehash={rihs01('path_following_interfaces/msg/State')};".encode()
    assert p.qos[Policy.Reliability] == Policy.Reliability.Reliable(duration(seconds=1))
    assert p.qos[Policy.History] == Policy.History.KeepLast(10)
    assert p.qos[Policy.Durability] == Policy.Durability.Volatile
    h = graph["req"].get_matched_subscriptions()[0]
    ud = bytes(graph["req"].get_matched_subscription_data(h).qos[Policy.Userdata].data)
    assert ud.startswith(b"serviceid=") and f"typehash={rihs01('path_following_interfaces/srv/InitValues')};" \
        .encode() in ud
    dp = graph["dp"]
    info = DataReader(dp, Topic(dp, "ros_discovery_info", ParticipantEntitiesInfo), qos=Qos(
        Policy.Reliability.Reliable(duration(seconds=1)), Policy.Durability.TransientLocal, Policy.History.KeepAll))
    names = _wait(lambda: [n for s in info.take(N=20) for n in s.node_entities_info_seq],
                  what="ros_discovery_info")
    node = next(n for n in names if n.node_name == "pydyna_simple_node")
    assert node.node_namespace == "/" and len(node.writer_gid_seq) >= 2 and len(node.reader_gid_seq) >= 5


def test_a_client_that_goes_away_does_not_stop_the_node(graph):
    """``ros2 service call`` exits once answered: its request writer goes away and the server's request reader then
    gets an invalid sample (instance not alive, no writers), which is no request and must not stop the node."""
    dp = graph["dp"]
    gone = DataWriter(dp, Topic(dp, "rq/init_simulRequest", InitValuesRequest), qos=ROS_QOS)
    _wait(lambda: gone.get_matched_subscriptions(), what="the second client's match")
    gone.write(InitValuesRequest(guid=gone.instance_handle & 0xFFFFFFFFFFFFFFFF, seq=1, initial_state=State(
        Position(0.0, 0.0, 1.2), Velocity(2.0, 0.0, 0.0), 0.0)))
    _next_state(graph)  # served: the initial state of that run
    gone.__del__()  # dds_delete of the writer, as when the client process exits
    time.sleep(0.5)
    assert graph["proc"].poll() is None, graph["log"].read_text()
    graph["state"].take(N=100)
    _, s0 = _init(graph)  # and it still serves
    assert s0.time == 0.0


def test_an_invalid_request_is_rejected_and_the_node_keeps_serving(graph):
    """A request the block refuses (a NaN initial position) is answered, logged with the block's reason, and
    changes nothing; the node keeps serving (it used to die on the exception)."""
    c = graph
    c["seq"] += 1
    guid = c["req"].instance_handle & 0xFFFFFFFFFFFFFFFF
    c["req"].write(InitValuesRequest(guid=guid, seq=c["seq"], initial_state=State(
        Position(math.nan, 0.0, 1.2), Velocity(2.0, 0.0, 0.0), 0.0)))
    _wait(lambda: [s for s in c["rep"].take(N=10) if s.guid == guid and s.seq == c["seq"]],
          what="the answer to the invalid request")
    assert _wait(lambda: "initial_state.x must be finite" in c["log"].read_text(), what="the logged reason")
    assert c["proc"].poll() is None
    c["state"].take(N=100)
    _, s0 = _init(c)
    assert s0.time == 0.0
