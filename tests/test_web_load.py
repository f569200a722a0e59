"""Load, bounded and on loopback: 500 status requests from 20 concurrent clients while 4 runs go, no error.

The figures (latency percentiles) are printed, not asserted: the point is "no error, no stall", and the machines
differ in speed by 3x and more from one session to the next.  ``benchmarks/web_load.py`` measures the latency.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[1] / "benchmarks" / "web_load.py"


def test_500_status_requests_from_20_clients_while_4_runs_go() -> None:
    spec = importlib.util.spec_from_file_location("web_load", BENCH)
    assert spec and spec.loader
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    res = mod.run_load(n_requests=500, n_clients=20, n_runs=4, pace=100.0, server="process")
    print(
        f"\nload: {res['requests']} requests, {len(res['errors'])} errors, p50 {res['p50_ms']:.1f} ms, "
        f"p90 {res['p90_ms']:.1f} ms, p99 {res['p99_ms']:.1f} ms, max {res['max_ms']:.1f} ms, "
        f"{res['throughput_rps']:.0f} req/s; runs after the load: {res['run_status_after_load']}"
    )
    assert res["requests"] == 500 and res["errors"] == []
    assert res["run_status_after_load"] == ["running"] * 4  # the runs went on during the whole load


def test_the_load_server_survives_a_port_taken_before_it_binds(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    """The child binds the port a moment after it is picked; another process taking it meanwhile (here: a socket
    listening on the first port picked) made the check fail instead of trying another port."""
    import socket

    import httpx

    spec = importlib.util.spec_from_file_location("web_load", BENCH)
    assert spec and spec.loader
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    taken = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    taken.bind(("127.0.0.1", 0))
    taken.listen()
    ports = iter([int(taken.getsockname()[1])])
    real = mod.free_port
    monkeypatch.setattr(mod, "free_port", lambda host="127.0.0.1": next(ports, None) or real(host))
    try:
        with mod._server_process(tmp_path, 1) as base:
            assert httpx.get(f"{base}/config", timeout=10.0).json()["base_case"] == "case01"  # loopback only
    finally:
        taken.close()
