"""The channel studies API: bad study bodies (422 naming the field, nothing created), a short study POSTed and
followed to its end (summary, figures, tables, report, map), the list after a restart, a server stop leaving a
study interrupted with its stored runs, queued studies and the 503 beyond the queue, the token.

Oracle: issue 10's list of the summary's keys and of bad inputs; the stored runs in the study folder
(``shipsim.studies.store.StudyFolder``) for what the routes serve (each track of the map is the stored run's
track; the per-bin table and the summary agree); the PNG, HTML and CSV formats themselves.
"""

from __future__ import annotations

import io
import json
import shutil
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pandas as pd
import pytest
from fastapi.testclient import TestClient

from procs import session_members
from shipsim.web import ServerSettings, create_app

SHORT_STUDY: dict[str, Any] = {
    "name": "web_short",
    "description": "a 1 km straight channel, three runs: the web API's test study",
    "runs": 3,
    "seed": 5,
    "bin_m": 100.0,
    "channel": {"centreline": [[0.0, 0.0], [1000.0, 0.0]], "width": 200.0, "depth": 15.0, "speed": 4.0},
    "start": {"lateral_sd_m": 5.0, "heading_sd_deg": 1.0, "u": 4.0},
    "conditions": [
        {"name": "calm", "weight": 1.0, "environment": "calm"},
        {"name": "beam wind", "weight": 1.0, "wind": {"speed": [5.0, 10.0], "toward_deg": 90.0}},
    ],
}
SHORT_TOML = """\
name = "web_toml"
runs = 50
seed = 2

[channel]
centreline = [[0.0, 0.0], [1000.0, 0.0]]
width = 200.0
depth = 15.0
speed = 4.0

[[conditions]]
environment = "calm"
"""
ISSUE_KEYS = {"name", "runs", "completed", "failed", "bank_contact_probability", "bank_contact_ci95",
              "pianc_width_m", "max_width_p95_m", "max_width_p99_m", "bins", "out"}
BIN_KEYS = {"chainage_m", "port_p95_m", "stbd_p95_m", "width_p95_m", "width_p99_m", "channel_width_m",
            "contact_runs"}
FIGURES = ("tracks", "width", "excursions", "contact")
FINAL = ("finished", "error", "interrupted")


def _client(data_dir: Path, **kw: Any) -> TestClient:
    kw.setdefault("study_workers", 1)
    return TestClient(create_app(ServerSettings(data_dir=data_dir, **kw)), base_url="http://127.0.0.1")


def wait_study(get: Any, study_id: str, until: tuple[str, ...] = FINAL, timeout_s: float = 180.0,
               stored: int = 0) -> dict[str, Any]:
    """Poll ``GET /studies/{id}`` (``get(path) -> dict``) until its status is one of ``until`` and it has stored
    at least ``stored`` runs."""
    t0 = time.monotonic()
    while True:
        st: dict[str, Any] = get(f"/studies/{study_id}")
        if st["status"] in until and st["stored"] >= stored:
            return st
        if st["status"] in FINAL and st["status"] not in until:
            raise AssertionError(f"study {study_id} ended {st['status']}: {st['error']}")
        if time.monotonic() - t0 > timeout_s:
            raise AssertionError(f"study {study_id} still {st['status']} ({st['stored']} stored) after {timeout_s} s")
        time.sleep(0.1)


def _fields(resp: Any) -> list[str]:
    assert resp.status_code == 422, resp.text
    body = resp.json()
    assert body["success"] is False and body["message"]
    return [d["field"] for d in body["detail"]]


def _with(path: str, value: Any) -> dict[str, Any]:
    """SHORT_STUDY with the value at ``path`` (``channel.width``; ``conditions.1.wind``) replaced."""
    study = json.loads(json.dumps(SHORT_STUDY))
    *parents, last = path.split(".")
    node: Any = study
    for p in parents:
        node = node[int(p)] if isinstance(node, list) else node[p]
    node[int(last) if isinstance(node, list) else last] = value
    return study


BAD_JSON = [
    ("negative width", {"study": _with("channel.width", -5.0)}, "study.channel.width"),
    ("one centreline point", {"study": _with("channel.centreline", [[0.0, 0.0]])}, "study.channel.centreline"),
    ("zero-length leg", {"study": _with("channel.centreline", [[0.0, 0.0], [0.0, 0.0]])},
     "study.channel.centreline"),
    ("depth 0", {"study": _with("channel.depth", 0.0)}, "study.channel.depth"),
    ("unknown key", {"study": _with("channel.colour", "blue")}, "study.channel.colour"),
    ("low > high", {"study": _with("conditions.1.wind", {"speed": [10.0, 5.0]})}, "study.conditions[1].wind.speed"),
    ("weights sum to 0", {"study": _with("conditions", [{"weight": 0.0, "environment": "calm"}])}, "study"),
    ("a vessel path", {"study": _with("vessel", "/etc/passwd")}, "study.vessel"),
    ("an environment path", {"study": _with("conditions.0.environment", "../../x.toml")},
     "study.conditions[0].environment"),
    ("speed above the ship's", {"study": _with("channel.speed", 11.9)}, "study.channel.speed"),
    ("runs 0", {"study": SHORT_STUDY, "runs": 0}, "runs"),
    ("runs over the limit", {"study": SHORT_STUDY, "runs": 5001}, "runs"),
    ("study runs over the limit", {"study": _with("runs", 20_000)}, "study.runs"),
    ("workers over the cores", {"study": SHORT_STUDY, "workers": 4096}, "workers"),
    ("neither study nor name", {"runs": 3}, "study"),
    ("both study and name", {"study": SHORT_STUDY, "name": "demo_channel"}, "study"),
    ("not a built-in study", {"name": "../studies/demo_channel"}, "name"),
    ("unknown field", {"study": SHORT_STUDY, "pace": 3}, "pace"),
    ("study not an object", {"study": [1, 2]}, "study"),
]


def test_bad_study_bodies_are_422_naming_the_field_and_create_nothing(tmp_path: Path) -> None:
    data = tmp_path / "data"
    with _client(data) as c:
        for label, body, field in BAD_JSON:
            assert field in _fields(c.post("/studies", json=body)), label
        raw = [
            (b'{"study": {"name": "x",', "application/json", "body"),
            (b'{"study": {"name": "x", "bin_m": NaN}}', "application/json", "body"),
            (b"name = 'x'\n[channel\n", "application/toml", "body"),
            (SHORT_TOML.replace("width = 200.0", "width = -1.0").encode(), "application/toml", "study.channel.width"),
            (SHORT_TOML.replace('environment = "calm"', 'environment = "/tmp/env.toml"').encode(), "text/plain",
             "study.conditions[0].environment"),
        ]
        for content, ctype, field in raw:
            assert field in _fields(c.post("/studies", content=content, headers={"Content-Type": ctype})), content
        toml = {"Content-Type": "application/toml"}
        assert "query.runs" in _fields(c.post("/studies?runs=0", content=SHORT_TOML, headers=toml))
        assert "query.workers" in _fields(c.post("/studies?workers=4096", content=SHORT_TOML, headers=toml))
        r = c.post("/studies", content=SHORT_TOML, headers={"Content-Type": "image/png"})
        assert r.status_code == 415 and r.json()["detail"][0]["field"] == "Content-Type"
        assert c.get("/studies").json() == []
        assert c.get("/studies/nothere").status_code == 404
    assert not (data / "studies").exists() or not any((data / "studies").iterdir())


@pytest.fixture(scope="module")
def finished(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[TestClient, str, Path]]:
    """SHORT_STUDY POSTed to a server and followed until it ended: the client, the study's id, the data folder."""
    data = tmp_path_factory.mktemp("studies") / "data"
    with _client(data) as c:
        r = c.post("/studies", json={"study": SHORT_STUDY, "workers": 1})
        assert r.status_code == 201, r.text
        body = r.json()
        assert set(body) == {"id", "status", "url"} and body["status"] in ("queued", "running")
        assert body["url"] == f"/studies/{body['id']}"
        wait_study(lambda p: c.get(p).json(), body["id"], until=("finished",))
        yield c, body["id"], data


def test_a_short_study_finishes_with_the_issues_summary(finished: tuple[TestClient, str, Path]) -> None:
    c, sid, _ = finished
    st = c.get(f"/studies/{sid}").json()
    assert (st["status"], st["stored"], st["runs"], st["progress"]) == ("finished", 3, 3, 1.0)
    s = st["summary"]
    assert set(s) >= ISSUE_KEYS, ISSUE_KEYS - set(s)
    assert (s["name"], s["runs"], s["completed"], s["failed"]) == ("web_short", 3, 3, 0)
    assert s["out"] == f"studies/{sid}"  # the folder, relative to the data folder (no server path)
    assert s["bins"] and all(set(b) >= BIN_KEYS for b in s["bins"])
    assert len(s["bins"]) == 10  # 1000 m in 100 m bins
    assert s["bank_contact_probability"] == s["bank_contact_runs"] / 3
    lo, hi = s["bank_contact_ci95"]
    assert 0.0 <= lo <= s["bank_contact_probability"] + 1e-12 and s["bank_contact_probability"] <= hi <= 1.0
    assert s["max_width_p95_m"] == max(b["width_p95_m"] for b in s["bins"] if b["width_p95_m"] is not None)
    assert s["pianc_width_m"] > 0
    assert st["study"]["name"] == "web_short" and st["study"]["runs"] == 3
    assert st["report"] == f"/studies/{sid}/report" and set(st["figures"]) == set(FIGURES)
    listed = c.get("/studies").json()
    assert [x["id"] for x in listed] == [sid] and listed[0]["status"] == "finished"


def test_its_figures_tables_report_and_geometry(finished: tuple[TestClient, str, Path]) -> None:
    from shipsim.studies.store import StudyFolder

    c, sid, data = finished
    for name in FIGURES:
        r = c.get(f"/studies/{sid}/figures/{name}")
        assert r.status_code == 200 and r.headers["content-type"] == "image/png", name
        assert r.content[:8] == b"\x89PNG\r\n\x1a\n" and len(r.content) > 5000
    assert c.get(f"/studies/{sid}/figures/tracks.png").content[:4] == b"\x89PNG"
    assert c.get(f"/studies/{sid}/figures/summary").status_code == 404
    summary = c.get(f"/studies/{sid}").json()["summary"]
    tables = {}
    for name in ("runs", "bins", "bins_by_condition"):
        r = c.get(f"/studies/{sid}/tables/{name}", params={"format": "csv"})
        assert r.status_code == 200 and r.headers["content-type"].startswith("text/csv"), name
        tables[name] = pd.read_csv(io.StringIO(r.text))
        pq = c.get(f"/studies/{sid}/tables/{name}", params={"format": "parquet"})
        assert pq.status_code == 200 and pq.content[:4] == b"PAR1"
        assert len(pd.read_parquet(io.BytesIO(pq.content))) == len(tables[name])
    assert sorted(tables["runs"]["index"]) == [0, 1, 2]
    assert len(tables["bins"]) == len(summary["bins"])
    assert tables["bins"]["width_p95_m"].tolist() == pytest.approx(
        [b["width_p95_m"] for b in summary["bins"]], rel=1e-5)  # the CSV keeps 6 significant digits
    assert set(tables["bins_by_condition"]["condition"]) == {0, 1}
    assert c.get(f"/studies/{sid}/tables/bins", params={"format": "xlsx"}).status_code == 422
    assert c.get(f"/studies/{sid}/tables/secrets").status_code == 404
    rep = c.get(f"/studies/{sid}/report")
    assert rep.status_code == 200 and rep.headers["content-type"].startswith("text/html")
    assert rep.text.lstrip().startswith("<!doctype html>") and rep.text.count("data:image/png;base64,") == 4
    geo = c.get(f"/studies/{sid}/geometry").json()
    assert set(geo) >= {"centreline", "edges", "tracks", "envelopes"}
    assert geo["centreline"] == SHORT_STUDY["channel"]["centreline"]
    assert set(geo["envelopes"]) == {"port_p95", "stbd_p95", "port_p99", "stbd_p99"}
    assert sorted(t["index"] for t in geo["tracks"]) == [0, 1, 2]  # one track per run
    folder = StudyFolder(data / "studies" / sid)
    for t in geo["tracks"]:
        stored = folder.read(t["index"]).track
        assert t["x"] == pytest.approx(stored["x"].tolist(), abs=0.006)  # rounded to the centimetre
        assert t["y"] == pytest.approx(stored["y"].tolist(), abs=0.006)
    thinned = c.get(f"/studies/{sid}/geometry", params={"max_tracks": 2}).json()
    assert len(thinned["tracks"]) == 2 and thinned["tracks_total"] == 3


def test_the_list_survives_a_restart(finished: tuple[TestClient, str, Path], tmp_path: Path) -> None:
    _, sid, data = finished
    # the fixture's server still holds its folder (one server per data folder), so the restarted server gets a
    # copy of it: the database and the study folders, as a stopped server leaves them
    copy = tmp_path / "data"
    shutil.copytree(data, copy, ignore=shutil.ignore_patterns("serve.lock"))
    with _client(copy) as again:  # a new app on the (copied) data folder
        listed = again.get("/studies").json()
        assert [(x["id"], x["status"], x["stored"]) for x in listed] == [(sid, "finished", 3)]
        assert again.get(f"/studies/{sid}").json()["summary"]["completed"] == 3
        assert again.get(f"/studies/{sid}/figures/width").content[:4] == b"\x89PNG"


def test_a_server_stop_leaves_the_running_study_interrupted_and_the_queue_too(tmp_path: Path) -> None:
    """One study at a time: the second and third wait queued (one of them the TOML file, one the built-in with
    fewer runs), a fourth is 503; stopping the server interrupts the running one, whose stored runs stay."""
    data = tmp_path / "data"
    with _client(data, max_queued_studies=2) as c:
        running = c.post("/studies", json={"study": {**SHORT_STUDY, "runs": 400}, "workers": 1}).json()["id"]
        wait_study(lambda p: c.get(p).json(), running, until=("running",))  # taken off the queue
        toml = c.post("/studies?runs=7", content=SHORT_TOML, headers={"Content-Type": "application/toml"})
        assert toml.status_code == 201, toml.text
        builtin = c.post("/studies", json={"name": "demo_channel", "runs": 2})
        assert builtin.status_code == 201, builtin.text
        busy = c.post("/studies", json={"study": SHORT_STUDY})
        assert busy.status_code == 503 and "queued" in busy.json()["message"]
        queued = c.get(f"/studies/{toml.json()['id']}").json()
        assert (queued["status"], queued["queue_position"], queued["runs"]) == ("queued", 1, 7)
        assert queued["study"]["name"] == "web_toml"
        assert c.get(f"/studies/{builtin.json()['id']}").json()["study"]["name"] == "demo_channel"
        st = wait_study(lambda p: c.get(p).json(), running, until=("running",), stored=1)
        assert 0 < st["progress"] < 1 and st["summary"] is None
        assert c.get(f"/studies/{running}/report").status_code == 409  # its outputs come when it ends
    with _client(data) as c:
        by_id = {x["id"]: x for x in c.get("/studies").json()}
        assert [x["id"] for x in c.get("/studies").json()] == [builtin.json()["id"], toml.json()["id"], running]
        st = c.get(f"/studies/{running}").json()
        assert st["status"] == "interrupted" and "server stopped" in st["error"]
        assert 1 <= st["stored"] < 400 and st["summary"] is None
        stored = sorted((data / "studies" / running / "runs").glob("run_*.json"))
        assert len(stored) >= st["stored"]  # what was stored stays
        for other in (toml.json()["id"], builtin.json()["id"]):
            assert (by_id[other]["status"], by_id[other]["stored"]) == ("interrupted", 0)
        assert c.get(f"/studies/{running}/geometry").status_code == 404


def test_a_study_is_stopped_and_deleted_on_the_server(tmp_path: Path) -> None:
    """POST /studies/{id}/stop: a running study ends 'stopped' with its stored runs kept and no process left, a
    queued one leaves the queue 'stopped' with nothing stored; a second stop is 409; DELETE removes a stopped
    study's row and folder; DELETE of a running study is 409; bad ids are 404."""
    data = tmp_path / "data"
    with _client(data) as c:
        running = c.post("/studies", json={"study": {**SHORT_STUDY, "runs": 400}, "workers": 1}).json()["id"]
        queued = c.post("/studies", json={"study": SHORT_STUDY}).json()["id"]
        wait_study(lambda p: c.get(p).json(), running, until=("running",), stored=1)
        job = c.app.state.ctx.studies._current  # type: ignore[attr-defined]
        sid = job.proc.pid  # the study process leads a session of its own; its pool workers are in it
        assert len(session_members(sid)) >= 2  # the study process and at least one pool worker
        assert c.delete(f"/studies/{running}").status_code == 409  # active: stop it first
        assert c.delete(f"/studies/{queued}").status_code == 409
        st = c.post(f"/studies/{queued}/stop")
        assert st.status_code == 200 and st.json()["status"] == "stopped" and st.json()["stored"] == 0
        st = c.post(f"/studies/{running}/stop")
        assert st.status_code == 200, st.text
        st = st.json()
        assert st["status"] == "stopped" and 1 <= st["stored"] < 400 and "resume" in st["error"]
        folder = data / "studies" / running
        assert session_members(sid) == []  # the study process and its pool are gone
        assert c.post(f"/studies/{running}/stop").status_code == 409  # nothing to stop any more
        assert c.post("/studies/nosuchstudy/stop").status_code == 404
        assert c.delete("/studies/nosuchstudy").status_code == 404
        assert c.post("/studies/../x/stop").status_code == 404
        stored = len(list((folder / "runs").glob("run_*.json")))
        assert stored >= st["stored"]
        gone = c.delete(f"/studies/{queued}")
        assert gone.status_code == 200 and c.get(f"/studies/{queued}").status_code == 404
        assert not (data / "studies" / queued).exists()
        assert {x["id"] for x in c.get("/studies").json()} == {running}


def test_serve_has_a_flag_for_every_study_setting() -> None:
    from typer.testing import CliRunner

    from shipsim.cli import app

    res = CliRunner().invoke(app, ["serve", "--help"], env={"COLUMNS": "200"})
    for flag in ("--max-study-runs", "--max-queued-studies", "--study-workers"):
        assert flag in res.output


def test_the_studies_routes_need_the_token_off_loopback(tmp_path: Path) -> None:
    with _client(tmp_path / "data", host="0.0.0.0", token="s3cret") as c:
        assert c.get("/studies").status_code == 401
        assert c.post("/studies", json={"study": SHORT_STUDY}).status_code == 401
        assert c.get("/studies", headers={"Authorization": "Bearer nope"}).status_code == 403
        assert c.get("/studies", headers={"X-Shipsim-Token": "s3cret"}).json() == []
        assert c.get("/studies/abc/report", params={"token": "s3cret"}).status_code == 404
