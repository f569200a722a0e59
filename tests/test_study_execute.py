"""Running a study: local pool against Dask, SIGKILL and --resume, dying workers, --only, --json, bad input.

Oracle: an uninterrupted study of the same file, run once on the local pool (the ``reference`` fixture).  A
run's results do not depend on the executor, on being retried or resumed, or on the study's number of runs
(run ``i``'s condition and seed come from the study seed and ``i`` alone), so every comparison is ``==`` on the
stored files: metrics, time series, per-bin figures, track.  The study is a 2.6 km channel, about 30 ms a run.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import time
from functools import partial
from pathlib import Path

import pytest
from typer.testing import CliRunner

import study_faults
from procs import session_members
from shipsim.cli import app
from shipsim.studies.config import Study, load_study
from shipsim.studies.execute import run_study
from shipsim.studies.outcome import RunOutcome
from shipsim.studies.store import StudyFolder

STUDY_TOML = """\
name = "short_channel"
description = "a 2.6 km channel with one bend, for the executor tests"
runs = 6
seed = 7
bin_m = 100.0

[channel]
centreline = [[0.0, 0.0], [1500.0, 0.0], [2500.0, 500.0]]
width = 250.0
depth = 15.0
speed = 4.0

[start]
lateral_sd_m = 10.0
heading_sd_deg = 1.0
u = 4.0

[[conditions]]
name = "main"
weight = 1.0
environment = "main"

[[conditions]]
name = "beam wind"
weight = 1.0
wind = { speed = [5.0, 10.0], toward_deg = 90.0 }
current = { speed = [0.2, 0.5], toward_deg = 90.0 }
"""
REF_RUNS = 40
"""Runs of the reference study (the SIGKILL test needs enough of them to be killed mid-study)."""
SHIPSIM = [sys.executable, "-c", "from shipsim.cli import main; main()"]
runner = CliRunner()


@pytest.fixture(scope="module")
def study_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("study") / "short_channel.toml"
    path.write_text(STUDY_TOML)
    return path


@pytest.fixture(scope="module")
def study(study_file: Path) -> Study:
    return load_study(study_file)


@pytest.fixture(scope="module")
def reference(study: Study, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict]:
    """The uninterrupted study of REF_RUNS runs on the local pool: its folder and summary."""
    out = tmp_path_factory.mktemp("reference") / "study"
    summary = run_study(study, runs=REF_RUNS, workers=2, out=out, progress=False, report=False)
    doc = summary.to_json()
    assert doc["completed"] == REF_RUNS and doc["failed"] == 0 and doc["computed"] == REF_RUNS
    return out, doc


def assert_same_runs(folder: Path, reference: Path, indices) -> None:
    """Every run in ``indices`` is stored in both folders with equal metrics, time series, bins and track."""
    for i in indices:
        a = RunOutcome.read(folder / "runs", i, timeseries=True)
        b = RunOutcome.read(reference / "runs", i, timeseries=True)
        assert (a.index, a.condition, a.seed, a.status, a.message) == (b.index, b.condition, b.seed, b.status,
                                                                       b.message), i
        assert a.metrics == b.metrics, i
        assert a.metrics["steps"] > 1000 and len(a.timeseries) == a.metrics["steps"], i
        assert a.timeseries.equals(b.timeseries), i
        assert a.bins.equals(b.bins), i
        assert a.track.equals(b.track), i


def _mtimes(runs_dir: Path) -> dict[str, int]:
    return {p.name: p.stat().st_mtime_ns for p in runs_dir.glob("run_*")}


@pytest.mark.slow
def test_dask_local_gives_the_local_pools_runs_bit_for_bit(study: Study, reference, tmp_path: Path) -> None:
    ref, _ = reference
    summary = run_study(study, runs=4, workers=2, dask="local", out=tmp_path / "dask", progress=False, report=False)
    doc = summary.to_json()
    assert (doc["completed"], doc["failed"], doc["computed"], doc["executor"]) == (4, 0, 4, "dask local")
    assert sorted(RunOutcome.stored(tmp_path / "dask" / "runs")) == [0, 1, 2, 3]
    assert_same_runs(tmp_path / "dask", ref, range(4))


@pytest.mark.slow
def test_dask_by_scheduler_address_in_chunks_gives_the_local_pools_runs(study: Study, reference,
                                                                        tmp_path: Path) -> None:
    """A scheduler given by its address is a remote cluster: the runs come back with their files encoded, and
    20 runs on 2 workers go two to a task at first (the guided chunks), one at the end."""
    from distributed import LocalCluster

    from shipsim.studies.execute import _dask_chunk

    assert [_dask_chunk(n, 2) for n in (20, 16, 15, 8, 7, 1)] == [2, 2, 1, 1, 1, 1]
    assert _dask_chunk(500, 2) == 8  # at most 8 a task
    ref, _ = reference
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        summary = run_study(study, runs=20, dask=cluster.scheduler_address, out=tmp_path / "remote",
                            progress=False, report=False)
    doc = summary.to_json()
    assert (doc["completed"], doc["failed"], doc["computed"]) == (20, 0, 20)
    assert_same_runs(tmp_path / "remote", ref, range(20))
    for i in range(20):  # the JSON records the parent wrote from the workers' encoding, and a local worker's
        a = (tmp_path / "remote" / "runs" / f"run_{i:05d}.json").read_text()
        assert a == (ref / "runs" / f"run_{i:05d}.json").read_text(), i


@pytest.mark.slow
def test_a_dask_chunk_whose_worker_always_dies_fails_only_that_run(study: Study, reference,
                                                                   tmp_path: Path) -> None:
    """Run 5 goes in a task of two (chunks of 2 for 20 runs on 2 workers) and kills its worker: the task fails as a
    whole (no retry allowed), its runs go again one a task, run 4 completes, run 5 fails for itself."""
    ref, _ = reference
    log = tmp_path / "tries"
    summary = run_study(study, runs=20, workers=2, dask="local", max_retries=0, out=tmp_path / "w",
                        progress=False, report=False, compute=partial(study_faults.die_always, str(log), 5))
    doc = summary.to_json()
    assert study_faults.tries(log) == [5, 5]  # in its chunk, then alone
    assert (doc["completed"], doc["failed"]) == (19, 1)
    assert "died too often" in doc["failures"]["5"]
    done = [i for i in range(20) if i != 5]
    assert RunOutcome.stored(tmp_path / "w" / "runs") == done
    assert_same_runs(tmp_path / "w", ref, done)


@pytest.mark.slow
def test_a_study_killed_by_sigkill_resumes_to_the_uninterrupted_result(study_file: Path, reference,
                                                                       tmp_path: Path) -> None:
    ref, ref_doc = reference
    out = tmp_path / "killed"
    args = ["study", str(study_file), "--runs", str(REF_RUNS), "--workers", "2", "--out", str(out), "--json"]
    proc = subprocess.Popen([*SHIPSIM, *args], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 300.0  # a guard against hanging, not a speed requirement
        while len(RunOutcome.stored(out / "runs")) < 3:
            assert proc.poll() is None, f"the study ended before it was killed: {proc.stderr.read().decode()}"
            assert time.monotonic() < deadline, "no run was stored"
            time.sleep(0.002)
        os.killpg(proc.pid, signal.SIGKILL)  # the study, its forkserver and its workers
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        proc.stderr.close()
    assert proc.returncode == -signal.SIGKILL
    stored = RunOutcome.stored(out / "runs")  # a run is stored once its JSON is (its time series went first)
    assert 3 <= len(stored) < REF_RUNS and not (out / "summary.json").exists()
    mtimes = _mtimes(out / "runs")  # of the stored runs' files (a run being stored may have its parquet only)
    before = {name: mtimes[name] for i in stored for name in (f"run_{i:05d}.json", f"run_{i:05d}.parquet")}

    res = subprocess.run([*SHIPSIM, *args, "--resume"], capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    doc = json.loads(res.stdout)
    assert (doc["completed"], doc["failed"], doc["computed"]) == (REF_RUNS, 0, REF_RUNS - len(stored))
    after = _mtimes(out / "runs")
    assert {name: after[name] for name in before} == before  # nothing stored was written again
    assert len(after) == 2 * REF_RUNS and not list((out / "runs").glob(".*"))
    assert_same_runs(out, ref, range(REF_RUNS))
    assert doc["bins"] == ref_doc["bins"]
    assert doc["bank_contact_probability"] == ref_doc["bank_contact_probability"]
    assert (out / "report.html").is_file()


@pytest.mark.slow
def test_a_worker_killed_mid_study_has_its_run_retried(study: Study, reference, tmp_path: Path) -> None:
    ref, _ = reference
    marker = tmp_path / "died"
    summary = run_study(study, runs=8, workers=2, out=tmp_path / "w", progress=False, report=False,
                        compute=partial(study_faults.die_once, str(marker), 3))
    doc = summary.to_json()
    assert study_faults.tries(marker) == [3]  # run 3's worker did die, once
    assert (doc["completed"], doc["failed"], doc["computed"]) == (8, 0, 8)
    assert_same_runs(tmp_path / "w", ref, range(8))


@pytest.mark.slow
def test_a_queued_run_is_not_blamed_for_a_death_after_its_neighbour_was_stored(study: Study, reference,
                                                                               tmp_path: Path) -> None:
    """One worker, run 1 computing and run 2 queued behind it: run 1 is stored, then the worker dies.  Run 1 is
    read back, run 2 (the only run lost, never started) is re-run, not failed, even with no retry allowed."""
    ref, _ = reference
    out, marker = tmp_path / "w", tmp_path / "died"
    summary = run_study(study, runs=4, workers=1, max_retries=0, out=out, progress=False, report=False,
                        compute=partial(study_faults.die_after_storing, str(out / "runs"), str(marker), 1))
    doc = summary.to_json()
    assert study_faults.tries(marker) == [1]
    assert (doc["completed"], doc["failed"]) == (4, 0), doc["failures"]
    assert_same_runs(out, ref, range(4))


def test_a_study_storing_no_time_series_resumes_without_computing_again(study: Study, tmp_path: Path) -> None:
    first = run_study(study, runs=3, workers=1, out=tmp_path / "s", progress=False, report=False,
                      timeseries="none")
    assert first.extra["computed"] == 3 and not list((tmp_path / "s" / "runs").glob("*.parquet"))
    again = run_study(study, runs=3, workers=1, out=tmp_path / "s", resume=True, progress=False, report=False,
                      timeseries="none")
    assert again.extra["computed"] == 0 and again.to_json()["completed"] == 3


@pytest.mark.slow
def test_a_run_whose_worker_always_dies_is_failed_after_two_retries(study: Study, reference,
                                                                    tmp_path: Path) -> None:
    ref, _ = reference
    log = tmp_path / "tries"
    summary = run_study(study, runs=6, workers=2, max_retries=2, out=tmp_path / "w", progress=False, report=False,
                        compute=partial(study_faults.die_always, str(log), 2))
    doc = summary.to_json()
    assert study_faults.tries(log) == [2, 2, 2]  # the first try and two retries
    assert (doc["completed"], doc["failed"]) == (5, 1)
    assert "died 3 times" in doc["failures"]["2"]
    assert RunOutcome.stored(tmp_path / "w" / "runs") == [0, 1, 3, 4, 5]
    assert_same_runs(tmp_path / "w", ref, [0, 1, 3, 4, 5])


def test_a_run_that_raises_is_failed_at_once_and_the_rest_completes(study: Study, reference,
                                                                    tmp_path: Path) -> None:
    ref, _ = reference
    log = tmp_path / "tries"
    summary = run_study(study, runs=6, workers=2, out=tmp_path / "w", progress=False, report=False,
                        compute=partial(study_faults.raise_at, str(log), 4))
    doc = summary.to_json()
    assert study_faults.tries(log) == [4]  # an error is not retried: it would fail again
    assert (doc["completed"], doc["failed"]) == (5, 1)
    assert doc["failures"] == {"4": "RuntimeError: run 4 cannot be computed (a test fault)"}
    assert_same_runs(tmp_path / "w", ref, [0, 1, 2, 3, 5])


def test_only_computes_run_2_as_in_the_whole_study(study_file: Path, reference, tmp_path: Path) -> None:
    ref, _ = reference
    res = runner.invoke(app, ["study", str(study_file), "--only", "2", "--out", str(tmp_path / "one"), "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    want = RunOutcome.read(ref / "runs", 2)
    assert doc["index"] == 2 and doc["seed"] == want.seed and doc["status"] == want.status.value
    assert doc["cte_mean"] == want.metrics["cte_mean"] and doc["steps"] == want.metrics["steps"]
    (tmp_path / "one" / "runs").mkdir()  # compare through the same reader as the study's runs
    for suffix in (".json", ".parquet"):
        (tmp_path / "one" / f"run_00002{suffix}").rename(tmp_path / "one" / "runs" / f"run_00002{suffix}")
    assert_same_runs(tmp_path / "one", ref, [2])


def test_json_prints_one_object_with_the_promised_keys(study_file: Path, reference, tmp_path: Path) -> None:
    out = tmp_path / "s"
    res = runner.invoke(app, ["study", str(study_file), "--runs", "3", "--workers", "2", "--out", str(out),
                              "--json"])
    assert res.exit_code == 0, res.output
    assert res.stdout.count("\n") == 1
    doc = json.loads(res.stdout)
    assert set(doc) >= {"name", "runs", "completed", "failed", "bank_contact_probability", "bank_contact_ci95",
                        "pianc_width_m", "max_width_p95_m", "max_width_p99_m", "bins", "out"}
    assert (doc["name"], doc["runs"], doc["completed"], doc["failed"], doc["out"]) == ("short_channel", 3, 3, 0,
                                                                                      str(out))
    assert len(doc["bins"]) == 27  # 1500 m + 1118 m of centreline in 100 m bins
    assert set(doc["bins"][0]) >= {"chainage_m", "port_p95_m", "stbd_p95_m", "width_p95_m", "width_p99_m",
                                   "channel_width_m", "contact_runs"}
    assert doc["bins"][0]["channel_width_m"] == 250.0 and doc["bins"][26]["chainage_m"] == 2600.0
    low, high = doc["bank_contact_ci95"]
    assert 0.0 <= low <= doc["bank_contact_probability"] <= high <= 1.0
    assert doc["pianc_width_m"] > 0.0 and doc["max_width_p99_m"] >= doc["max_width_p95_m"] > 0.0
    assert json.loads((out / "summary.json").read_text()) == doc
    assert (out / "report.html").is_file() and (out / "study.json").is_file()
    assert_same_runs(out, reference[0], range(3))
    # the runs' range warnings (15 m of water is h/T 1.76 for the tanker: Raven's resistance is extrapolated below
    # h/T 2.5), each once with the number of runs that gave it, in the summary and the report
    raven = [w for w in doc["warnings"] if w["message"].startswith("shallow-water resistance (Raven")]
    assert len(raven) == 1 and raven[0]["runs"] == 3 and "h/T = 1.765" in raven[0]["message"]
    assert "<h2>Warnings</h2>" in (out / "report.html").read_text()
    assert "ConfinedWaterWarning" not in res.stderr

    # the folder holds a study now: running it again needs --resume, and --resume needs the same study
    again = runner.invoke(app, ["study", str(study_file), "--runs", "3", "--out", str(out)])
    assert again.exit_code == 2 and again.stderr.startswith("error: --out: ") and "--resume" in again.stderr
    other = runner.invoke(app, ["study", str(study_file), "--runs", "4", "--out", str(out), "--resume"])
    assert other.exit_code == 2 and "differs from the given one in runs" in other.stderr
    same = runner.invoke(app, ["study", str(study_file), "--runs", "3", "--out", str(out), "--resume", "--json"])
    assert same.exit_code == 0, same.output
    assert json.loads(same.stdout)["computed"] == 0
    table = runner.invoke(app, ["study", str(study_file), "--runs", "3", "--out", str(out), "--resume"])
    assert table.exit_code == 0, table.output
    assert table.stderr.count(f"warning: {raven[0]['message']} (3 of 3 runs)\n") == 1


@pytest.mark.parametrize(("change", "field"), [
    (("seed = 7", "seed = 7\ncolour = 'red'"), "colour"),
    (("centreline = [[0.0, 0.0], [1500.0, 0.0], [2500.0, 500.0]]", "centreline = [[0.0, 0.0]]"),
     "channel.centreline"),
    (("width = 250.0", "width = 0.0"), "channel.width"),
    (("speed = [5.0, 10.0]", "speed = [10.0, 5.0]"), "conditions.1.wind.speed"),
])
def test_bad_input_is_one_error_naming_the_field_before_any_run(tmp_path: Path, change, field) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(STUDY_TOML.replace(*change))
    res = runner.invoke(app, ["study", str(path), "--out", str(tmp_path / "out")])
    assert res.exit_code == 2
    assert res.stderr.startswith(f"error: invalid study {path}:") and f"  {field}: " in res.stderr
    assert "Traceback" not in res.output and not (tmp_path / "out").exists()


def test_a_folder_is_locked_while_a_study_runs_in_it(study: Study, tmp_path: Path) -> None:
    from shipsim.errors import InputError

    with StudyFolder(tmp_path / "f").open(study, resume=False), pytest.raises(
            InputError, match=rf"another process is running a study in .* \(pid {os.getpid()}\)"):
        StudyFolder(tmp_path / "f").open(study, resume=True)
    with StudyFolder(tmp_path / "f").open(study, resume=True) as folder:  # released: resumable
        assert folder.stored_indices() == []


@pytest.mark.slow
@pytest.mark.parametrize(("executor", "moment"), [
    ("local", "start-up"), ("local", "mid-run"), ("local", "summary"), ("dask", "start-up"), ("dask", "mid-run"),
    ("dask", "summary"),
])
def test_a_study_whose_own_process_is_sigkilled_leaves_no_worker_and_resumes(study_file: Path, reference,
                                                                             tmp_path: Path, executor: str,
                                                                             moment: str) -> None:
    """SIGKILL to the study's process alone (not its group: its pool's workers or Dask's cluster must notice and
    end by themselves), at start-up (the folder just locked), mid-run (3 runs stored) or once every run is stored
    (the summary being written, or just written); within 30 s no process of its session is left, and ``--resume``
    gives the uninterrupted study's runs and figures."""
    ref, ref_doc = reference
    out = tmp_path / "killed"
    args = ["study", str(study_file), "--runs", str(REF_RUNS), "--workers", "2", "--out", str(out), "--json",
            *(["--dask", "local"] if executor == "dask" else [])]
    proc = subprocess.Popen([*SHIPSIM, *args], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    want = {"start-up": 0, "mid-run": 3, "summary": REF_RUNS}[moment]
    try:
        deadline = time.monotonic() + 300.0  # a guard against hanging, not a speed requirement
        while not (out / ".lock").exists() or len(RunOutcome.stored(out / "runs")) < want:
            assert proc.poll() is None, "the study ended before it was killed"
            assert time.monotonic() < deadline, f"{want} runs were not stored"
            time.sleep(0.002)
        os.kill(proc.pid, signal.SIGKILL)  # the study's own process only
        proc.wait()
        deadline = time.monotonic() + 30.0
        while session_members(proc.pid) and time.monotonic() < deadline:
            time.sleep(0.1)
        left = session_members(proc.pid)
        assert left == [], f"processes outlived the study: {left}"
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)  # no test leaves a process behind
    assert proc.returncode == -signal.SIGKILL
    stored = RunOutcome.stored(out / "runs") if (out / "runs").exists() else []
    res = subprocess.run([*SHIPSIM, *args, "--resume"], capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    doc = json.loads(res.stdout)
    assert (doc["completed"], doc["failed"], doc["computed"]) == (REF_RUNS, 0, REF_RUNS - len(stored))
    assert_same_runs(out, ref, range(REF_RUNS))
    assert doc["bins"] == ref_doc["bins"] and (out / "report.html").is_file()
