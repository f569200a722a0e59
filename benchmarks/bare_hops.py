"""Benchmark anchor: a ring of bare cyclonedds hops, the per-step message path of the node graph without the graph.

Six processes, each one DDS participant (the node graph's are one per node): the driver writes a small sample
(a sequence number and seven float64, the size of a ``State``) on ``hop_0``; relay ``i`` (1-5) takes it from
``hop_{i-1}`` and writes it on ``hop_i``; the driver takes it back from ``hop_5``.  Reliable, keep-last 10, volatile
(the ROS default QoS the graph uses), woken by a WaitSet on a ReadCondition, as the graph's nodes are.  One round
is six hops; the time of a hop is the round's over six (best of the rounds measured, as a median of a block).

    .venv/bin/python benchmarks/bare_hops.py [--rounds 2000] [--domain 198]

prints a line and, last, a JSON object with ``hop_us`` (median per hop) and ``round_us``.  ``benchmarks/node_graph.py``
calls :func:`measure` in the same run as its graph and prints their ratio.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass

from cyclonedds.core import InstanceState, Policy, Qos, ReadCondition, SampleState, ViewState, WaitSet
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import float64, int64
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

HOPS = 6
"""Hops in the ring: the node graph's per-step path (simulator, sensor, filter, guidance, controllers,
allocation)."""


@dataclass
class Hop(IdlStruct, typename="shipsim_bench::Hop"):
    """The sample passed round the ring (the size of a ``State``: seven float64) with its sequence number."""

    seq: int64
    x: float64
    y: float64
    theta: float64
    u: float64
    v: float64
    r: float64
    t: float64


def _qos() -> Qos:
    return Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.History.KeepLast(10),
               Policy.Durability.Volatile)


class _End:
    """One participant with a reader on ``hop_{src}`` and a writer on ``hop_{dst}``."""

    def __init__(self, domain: int, src: int, dst: int) -> None:
        self.dp = DomainParticipant(domain)
        self.reader = DataReader(self.dp, Topic(self.dp, f"hop_{src}", Hop), qos=_qos())
        self.writer = DataWriter(self.dp, Topic(self.dp, f"hop_{dst}", Hop), qos=_qos())
        self.cond = ReadCondition(self.reader, SampleState.Any | ViewState.Any | InstanceState.Any)
        self.waitset = WaitSet(self.dp)
        self.waitset.attach(self.cond)

    def take(self, timeout_s: float) -> list[Hop]:
        if self.waitset.wait(int(timeout_s * 1e9)) == 0:
            return []
        return [s for s in self.reader.take(N=64, condition=self.cond) if isinstance(s, Hop)]


def relay(domain: int, index: int) -> None:
    """Relay ``index``: forward every sample of ``hop_{index-1}`` to ``hop_{index}`` until a negative sequence."""
    end = _End(domain, index - 1, index)
    parent = os.getppid()
    while os.getppid() == parent:  # a relay whose driver died stops by itself
        for s in end.take(1.0):
            end.writer.write(s)
            if s.seq < 0:
                time.sleep(0.2)  # let the stop sample go out before the participant is deleted
                return


def measure(rounds: int = 2000, domain: int = 198, warm: int = 200) -> dict[str, float]:
    """Start the five relays, pass ``warm`` rounds unmeasured, then ``rounds`` measured; stop the relays.

    Returns ``hop_us`` (the median round over :data:`HOPS`, us), ``round_us`` (median), ``round_min_us``."""
    env = {**os.environ, "ROS_DOMAIN_ID": str(domain)}
    procs = [subprocess.Popen([sys.executable, __file__, "--relay", str(i), "--domain", str(domain)], env=env)
             for i in range(1, HOPS)]
    try:
        driver = _End(domain, HOPS - 1, 0)
        seq = 0
        # until the ring is wired: a sample sent before every reader matched its writer is lost; resend
        deadline = time.monotonic() + 60.0
        while True:
            driver.writer.write(Hop(seq, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
            got = driver.take(0.5)
            if any(s.seq == seq for s in got):
                break
            if time.monotonic() > deadline:
                raise TimeoutError("the ring of bare hops did not wire within 60 s")
            seq += 1
        times: list[float] = []
        for k in range(warm + rounds):
            seq += 1
            t0 = time.perf_counter()
            driver.writer.write(Hop(seq, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, float(k)))
            while not any(s.seq == seq for s in driver.take(5.0)):
                pass
            if k >= warm:
                times.append(time.perf_counter() - t0)
        driver.writer.write(Hop(-1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
        round_s = statistics.median(times)
        return {"hop_us": round_s / HOPS * 1e6, "round_us": round_s * 1e6, "round_min_us": min(times) * 1e6,
                "rounds": float(rounds)}
    finally:
        for p in procs:
            try:
                p.wait(timeout=5.0)
            except subprocess.TimeoutExpired:
                p.kill()


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--rounds", type=int, default=2000)
    p.add_argument("--domain", type=int, default=198)
    p.add_argument("--relay", type=int, default=0, help=argparse.SUPPRESS)
    a = p.parse_args()
    if a.relay:
        relay(a.domain, a.relay)
        return
    m = measure(a.rounds, a.domain)
    print(f"bare cyclonedds ring of {HOPS} hops: {m['hop_us']:.0f} us per hop ({m['round_us']:.0f} us a round, "
          f"median of {a.rounds})")
    print(json.dumps(m))


if __name__ == "__main__":
    main()
