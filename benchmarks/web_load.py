"""Bounded loopback load check of ``shipsim serve``: status requests from concurrent clients while runs go.

    .venv/bin/python benchmarks/web_load.py [--requests 500] [--clients 20] [--runs 4] [--pace 100]

Starts ``shipsim serve`` in a child process on 127.0.0.1 (a free port, a temporary data folder), starts
``--runs`` runs of case 3 (``--pace`` simulated s per wall s; 0 = fast time), sends ``--requests``
``GET /runs/{id}`` from ``--clients`` concurrent clients (round robin over the runs), then stops the runs.
Every request has a 10 s timeout and the whole check a 120 s deadline; only loopback is ever contacted.
Prints the latency percentiles and exits non-zero on any error.
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import json
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx

from shipsim.web import ServerSettings
from shipsim.web.background import free_port, serve_in_thread

DEADLINE_S = 120.0
REQUEST_TIMEOUT_S = 10.0


def percentile(sorted_values: list[float], q: float) -> float:
    """Nearest-rank percentile of an ascending list (q in [0, 100])."""
    if not sorted_values:
        return float("nan")
    k = max(0, min(len(sorted_values) - 1, round(q / 100.0 * len(sorted_values) + 0.5) - 1))
    return sorted_values[k]


async def _hammer(base: str, run_ids: list[str], n_requests: int, n_clients: int) -> dict[str, Any]:
    latencies: list[float] = []
    errors: list[str] = []
    counter = iter(range(n_requests))
    limits = httpx.Limits(max_connections=n_clients, max_keepalive_connections=n_clients)

    async def client_loop(client: httpx.AsyncClient) -> None:
        for i in counter:
            url = f"{base}/runs/{run_ids[i % len(run_ids)]}"
            t0 = time.perf_counter()
            try:
                r = await client.get(url)
                if r.status_code != 200 or "status" not in r.json():
                    errors.append(f"{url}: HTTP {r.status_code}")
            except httpx.HTTPError as exc:
                errors.append(f"{url}: {type(exc).__name__}: {exc}")
            latencies.append(time.perf_counter() - t0)

    t_start = time.perf_counter()
    async with httpx.AsyncClient(timeout=REQUEST_TIMEOUT_S, limits=limits) as client:
        await asyncio.wait_for(
            asyncio.gather(*(client_loop(client) for _ in range(n_clients))), timeout=DEADLINE_S
        )
    wall = time.perf_counter() - t_start
    lat = sorted(latencies)
    return {
        "requests": len(latencies),
        "clients": n_clients,
        "errors": errors,
        "wall_s": wall,
        "throughput_rps": len(latencies) / wall if wall > 0 else float("nan"),
        "p50_ms": 1e3 * percentile(lat, 50),
        "p90_ms": 1e3 * percentile(lat, 90),
        "p99_ms": 1e3 * percentile(lat, 99),
        "max_ms": 1e3 * lat[-1] if lat else float("nan"),
        "mean_ms": 1e3 * statistics.fmean(lat) if lat else float("nan"),
    }


@contextlib.contextmanager
def _server_process(data_dir: Path, max_parallel: int, attempts: int = 3) -> Iterator[str]:
    """``shipsim serve`` in a child process on 127.0.0.1 (a free port); yields the base URL.

    The port is picked here and bound by the child a moment later; when another process took it meanwhile
    (the child exits with "address already in use"), another port is tried, ``attempts`` times in all.
    """
    for attempt in range(1, attempts + 1):
        port = free_port()
        cmd = [sys.executable, "-c", "from shipsim.cli import main; main()", "serve", "--port", str(port),
               "--data-dir", str(data_dir), "--max-parallel", str(max_parallel), "--log-level", "warning"]
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        base = f"http://127.0.0.1:{port}"
        try:
            t0 = time.monotonic()
            while True:
                try:
                    if httpx.get(f"{base}/config", timeout=1.0).status_code == 200:
                        break
                except httpx.HTTPError:
                    pass
                if proc.poll() is not None or time.monotonic() - t0 > 60.0:
                    err = proc.stderr.read() if proc.stderr and proc.poll() is not None else ""
                    if "address already in use" in err.lower() and attempt < attempts:
                        break
                    raise RuntimeError(f"shipsim serve did not start: {err}")
                time.sleep(0.1)
            if proc.poll() is not None:  # the port was taken: try another
                continue
            yield base
            return
        finally:
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)
                try:
                    proc.wait(timeout=30)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    proc.wait()


def run_load(
    *,
    n_requests: int = 500,
    n_clients: int = 20,
    n_runs: int = 4,
    pace: float = 100.0,
    live_factory: Any = None,
    server: str = "process",
) -> dict[str, Any]:
    """The whole check; returns the figures and the runs' statuses after the load.

    ``server``: ``process`` (``shipsim serve`` in a child process: the clients do not share its GIL) or
    ``thread`` (in this process; needed to pass ``live_factory``).
    """
    with contextlib.ExitStack() as stack:
        tmp = Path(stack.enter_context(tempfile.TemporaryDirectory()))
        if server == "process":
            base = stack.enter_context(_server_process(tmp, max(4, n_runs)))
        else:
            settings = ServerSettings(port=0, data_dir=tmp, max_parallel=max(4, n_runs))
            base = stack.enter_context(serve_in_thread(settings, live_factory=live_factory))
        c = stack.enter_context(httpx.Client(timeout=REQUEST_TIMEOUT_S))
        ids = [c.post(f"{base}/runs", json={"case": "case03", "pace": pace, "seed": i}).json()["id"]
               for i in range(n_runs)]
        t0 = time.monotonic()
        while any(c.get(f"{base}/runs/{i}").json()["status"] in ("queued", "starting") for i in ids):
            if time.monotonic() - t0 > 60.0:
                raise RuntimeError("the runs did not start within 60 s")
            time.sleep(0.05)
        out = asyncio.run(_hammer(base, ids, n_requests, n_clients))
        after = [c.get(f"{base}/runs/{i}").json() for i in ids]
        out["run_status_after_load"] = [r["status"] for r in after]
        out["sim_time_s"] = [r["sim_time"] for r in after]
        c.get(f"{base}/shutdown")
    out.update(n_runs=n_runs, pace=pace, server=server)
    return out


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--requests", type=int, default=500)
    p.add_argument("--clients", type=int, default=20)
    p.add_argument("--runs", type=int, default=4)
    p.add_argument("--pace", type=float, default=100.0, help="sim s per wall s of the runs (0 = fast time)")
    p.add_argument("--server", choices=("process", "thread"), default="process")
    a = p.parse_args()
    res = run_load(n_requests=a.requests, n_clients=a.clients, n_runs=a.runs, pace=a.pace, server=a.server)
    print(json.dumps({k: v for k, v in res.items() if k != "errors"}, indent=2))
    print(f"{res['requests']} requests, {len(res['errors'])} errors; latency p50 {res['p50_ms']:.1f} ms, "
          f"p90 {res['p90_ms']:.1f} ms, p99 {res['p99_ms']:.1f} ms, max {res['max_ms']:.1f} ms; "
          f"{res['throughput_rps']:.0f} req/s with {res['n_runs']} runs going (pace {res['pace']})")
    for e in res["errors"][:10]:
        print("error:", e, file=sys.stderr)
    return 1 if res["errors"] else 0


if __name__ == "__main__":
    sys.exit(main())
