"""Benchmark: monograph case 3 through the node graph in lockstep (one process per node, on either transport).

Prints a short report, then as its last line a JSON object with ``realtime_factor`` (simulated seconds per wall
second of the run itself, from init_simul to the end; process start-up is reported separately as
``startup_s``), ``steps_per_s`` and whether the metrics equal ``shipsim run``'s (``equal_to_in_process``; all
but the rudder rate, ``rudder_rate_mean_deg_s``: the achieved rudder is not on the wire), and
``ratio_to_bare_hops``: six bare cyclonedds hops (``benchmarks/bare_hops.py``, the per-step message path without
the graph) over the graph's wall time per step, each the best of ``--rounds`` interleaved rounds (graph, ring,
graph, ring, ...) in the same run.

    .venv/bin/python benchmarks/node_graph.py [--case case03] [--domain 199] [--transport dds|rclpy] [--rounds 3]

``--transport dds`` (default) is the cyclonedds transport on loopback; ``rclpy`` runs genuine rclpy nodes (Fast
DDS from ``make ros2``).  The JSON object is the same for both, plus its ``transport``.
"""

from __future__ import annotations

import argparse
import json
import time

import bare_hops
from shipsim.ros.launch import launch
from shipsim.run import run_scenario
from shipsim.scenario import load_scenario


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--case", default="case03")
    p.add_argument("--domain", type=int, default=199)
    p.add_argument("--transport", default="dds", choices=("dds", "rclpy"))
    p.add_argument("--rounds", type=int, default=3, help="interleaved rounds of graph and ring; best of each")
    p.add_argument("--hop-rounds", type=int, default=2000, help="round trips of the ring per round")
    a = p.parse_args()
    sc = load_scenario(a.case)
    t0 = time.perf_counter()
    ref = run_scenario(sc)
    t_ref = time.perf_counter() - t0
    best = None
    hops: list[float] = []
    for k in range(a.rounds):
        t0 = time.perf_counter()
        r = launch(sc, domain_id=a.domain, transport=a.transport)
        done = (r, time.perf_counter() - t0)
        if best is None or r.extra["wall_s"] / r.extra["steps"] < best[0].extra["wall_s"] / best[0].extra["steps"]:
            best = done
        hops.append(bare_hops.measure(a.hop_rounds, domain=(a.domain + 1) % 233)["hop_us"])
        print(f"round {k + 1}: graph {r.extra['wall_s'] / r.extra['steps'] * 1e6:.0f} us per step, bare hop "
              f"{hops[-1]:.0f} us", flush=True)
    assert best is not None
    res, total = best
    wall, steps = res.extra["wall_s"], res.extra["steps"]
    step_us = wall / steps * 1e6
    hop_us = min(hops)
    sim_s = float(res.timeseries["time"].iloc[-1])
    # the achieved rudder is not on the wire (State has no rudder field), so the graph's run has no rudder rate
    ja, jb = res.to_json_dict(), ref.to_json_dict()
    ma, mb = dict(res.metrics), dict(ref.metrics)
    for d in (ja, jb, ma, mb):
        d.pop("rudder_rate_mean_deg_s", None)
    equal = ja == jb and ma == mb
    print(f"{a.case} lockstep graph ({a.transport}): {steps} steps, {sim_s:.1f} s simulated in {wall:.2f} s "
          f"({sim_s / wall:.0f}x real time); start-up and shutdown {total - wall:.1f} s; "
          f"in-process {t_ref:.2f} s; metrics equal: {equal}")
    print(f"per step {step_us:.0f} us against {bare_hops.HOPS} bare hops of {hop_us:.0f} us: ratio "
          f"{bare_hops.HOPS * hop_us / step_us:.3f} (best of {a.rounds} interleaved rounds each)")
    print(json.dumps({
        "case": a.case, "mode": "lockstep", "transport": a.transport, "steps": steps, "sim_time_s": sim_s,
        "wall_s": wall,
        "realtime_factor": sim_s / wall, "steps_per_s": steps / wall, "startup_s": total - wall,
        "in_process_wall_s": t_ref, "equal_to_in_process": equal, "status": res.status.value,
        "graph_step_us": step_us, "bare_hop_us": hop_us, "ratio_to_bare_hops": bare_hops.HOPS * hop_us / step_us,
    }))


if __name__ == "__main__":
    main()
