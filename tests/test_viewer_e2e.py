"""End to end in headless Chromium (Debian's, driven by Playwright): open the viewer, drag a waypoint, start
case 3, see the ship move and the panel change, end, re-run; the screenshot is kept in test-artifacts/.

Oracle: the issue's acceptance list (what a user sees and does); the dragged position is checked against the
scenario the server ran (``GET /runs/{id}``), to the 0.1 m the viewer rounds a dragged position to.
"""

from __future__ import annotations

import contextlib
import json
import time
import urllib.request
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from shipsim.web import ServerSettings
from shipsim.web.background import serve_in_thread

ARTIFACTS = Path(__file__).resolve().parents[1] / "test-artifacts"
STATIC = Path(__file__).resolve().parents[1] / "src" / "shipsim" / "web" / "static"
FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
]

# chromium (the conftest fixture) and playwright: a skip outside CI, a failure in CI (see tests/conftest.py)
pytestmark = [pytest.mark.browser, pytest.mark.slow, pytest.mark.requires("playwright.sync_api")]




def _loopback_only(page: Any, blocked: list[str]) -> None:
    """Abort every request that is not to this machine (map tiles, anything else): the test stays offline."""

    def handle(route: Any) -> None:
        host = route.request.url.split("/")[2].split(":")[0]
        if host in ("127.0.0.1", "localhost"):
            route.continue_()
        else:
            blocked.append(route.request.url)
            route.abort()

    page.route("**/*", handle)


def _launch(pw: Any, chromium: Path, profile: Path) -> Any:
    return pw.chromium.launch_persistent_context(
        str(profile), executable_path=str(chromium), headless=True, args=FLAGS, viewport={"width": 1400, "height": 860}
    )


@contextlib.contextmanager
def _open_viewer(pw: Any, chromium: Path, profile: Path, base: str) -> Iterator[tuple[Any, list[str], list[str]]]:
    """The viewer at ``base`` in a fresh headless Chromium, offline, ready (``body[data-ready]``): (page, the page's
    script errors, the requests it tried to send off this machine); the browser is closed afterwards."""
    browser = _launch(pw, chromium, profile)
    try:
        page = browser.pages[0] if browser.pages else browser.new_page()
        blocked: list[str] = []
        _loopback_only(page, blocked)
        errors: list[str] = []
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.goto(base + "/", wait_until="load")
        page.wait_for_selector("body[data-ready='1']", timeout=30_000)
        yield page, errors, blocked
    finally:
        browser.close()


def _post(url: str, body: Any) -> Any:
    req = urllib.request.Request(url, data=json.dumps(body).encode(), headers={"Content-Type": "application/json"})
    with urllib.request.urlopen(req, timeout=10) as r:  # loopback only
        return json.loads(r.read())


def _get(url: str) -> Any:
    with urllib.request.urlopen(url, timeout=10) as r:  # loopback only
        return json.loads(r.read())


def _panel(page: Any) -> dict[str, str]:
    ids = ("p-time", "p-x", "p-y", "p-theta", "p-u", "p-rudder", "p-propeller", "p-waypoint", "p-cte", "p-status")
    return {i: page.text_content(f"#{i}") for i in ids}


def test_viewer_drag_start_case3_watch_and_end(tmp_path: Path, chromium: Path) -> None:
    from playwright import sync_api

    settings = ServerSettings(port=0, data_dir=tmp_path / "data", pace=60.0)
    ARTIFACTS.mkdir(exist_ok=True)
    shot = ARTIFACTS / "viewer_e2e.png"
    with (serve_in_thread(settings, live_factory=None) as base, sync_api.sync_playwright() as pw,
          _open_viewer(pw, chromium, tmp_path / "chromium-profile", base) as (page, errors, blocked)):
        # case03 is the viewer's first case already, and picking it again reloads it: pick another case
        # first, so that no reload is still in flight (it would undo the drag below) once case03 is shown
        page.select_option("#case-select", "case01")
        page.wait_for_function("(window.shipsimViewer.state.scenario || {}).name === 'case01'")
        page.select_option("#case-select", "case03")
        page.wait_for_function("(window.shipsimViewer.state.scenario || {}).name === 'case03'")
        before = page.evaluate("window.shipsimViewer.state.scenario.waypoints[1]")
        sx, sy = page.evaluate("window.shipsimViewer.waypointScreen(2)")
        page.mouse.move(sx, sy)
        page.mouse.down()
        for k in range(1, 11):
            page.mouse.move(sx + 8 * k, sy + 3 * k)
        page.mouse.up()
        after = page.evaluate("window.shipsimViewer.state.scenario.waypoints[1]")
        assert after["x"] > before["x"] + 10 and after["y"] < before["y"] - 1, (before, after)
        assert "wp 2" in (page.text_content("#p-selected") or "")
        page.fill("#pace", "150")
        page.click("#btn-start")
        page.wait_for_function("window.shipsimViewer.state.stateCount >= 3", timeout=60_000)
        first = _panel(page)
        page.wait_for_function(
            "(t0) => { const s = window.shipsimViewer.state.snap; return s && s.time > t0 + 5; }",
            arg=float(first["p-time"].split()[0]), timeout=60_000,
        )
        time.sleep(0.3)
        second = _panel(page)
        assert second["p-time"] != first["p-time"] and second["p-x"] != first["p-x"], (first, second)
        assert second["p-status"] == "running"
        run_id = page.text_content("#p-run")
        run = _get(f"{base}/runs/{run_id}")
        wp = run["scenario"]["waypoints"][1]
        assert (wp["x"], wp["y"]) == (after["x"], after["y"])  # start used the dragged position
        assert len(page.evaluate("window.shipsimViewer.state.track")) >= 2
        page.wait_for_function("window.shipsimViewer.state.snap.time > 450", timeout=60_000)  # mid-path
        time.sleep(0.2)
        page.screenshot(path=str(shot))
        page.click("#btn-end")
        page.wait_for_function("window.shipsimViewer.state.run.status === 'stopped'", timeout=30_000)
        assert _get(f"{base}/runs/{run_id}")["status"] == "stopped"
        page.click("#btn-rerun")  # the same scenario again, a new run
        page.wait_for_function(
            "(old) => { const r = window.shipsimViewer.state.run; return r.id !== old && r.status === 'running'; }",
            arg=run_id, timeout=60_000,
        )
        rerun_id = page.text_content("#p-run")
        assert _get(f"{base}/runs/{rerun_id}")["scenario"]["waypoints"][1]["x"] == after["x"]
        page.click("#btn-end")
        page.wait_for_function("window.shipsimViewer.state.run.status === 'stopped'", timeout=30_000)
        assert not errors, errors
        assert not blocked, blocked  # the page asked for nothing outside this server
    assert shot.stat().st_size > 10_000


def test_viewer_upload_and_map_mode_offline(tmp_path: Path, chromium: Path) -> None:
    """Upload a scenario file, tick the map (tiles unreachable: blocked here), run it: the scene is still drawn."""
    from playwright import sync_api

    from shipsim.resources import resolve

    settings = ServerSettings(port=0, data_dir=tmp_path / "data", pace=200.0)
    with (serve_in_thread(settings) as base, sync_api.sync_playwright() as pw,
          _open_viewer(pw, chromium, tmp_path / "chromium-profile", base) as (page, errors, blocked)):
        page.set_input_files("#upload", str(resolve("cases", "case08")))
        page.wait_for_function("(window.shipsimViewer.state.scenario || {}).name === 'case08'")
        assert page.eval_on_selector("#case-select", "e => e.value") == ""
        if page.is_enabled("#map-toggle"):  # leaflet copied in by `make web`
            page.check("#map-toggle")
            page.wait_for_selector("#map.on .leaflet-tile-pane", state="attached", timeout=10_000)
        page.click("#btn-start")
        page.wait_for_function("window.shipsimViewer.state.stateCount >= 3", timeout=60_000)
        wp = page.evaluate("window.shipsimViewer.waypointScreen(1)")
        assert 0 < wp[0] < 1400 and 0 < wp[1] < 860  # the scene is placed inside the view
        page.click("#btn-end")
        page.wait_for_function("window.shipsimViewer.state.run.status === 'stopped'", timeout=30_000)
        page.screenshot(path=str(ARTIFACTS / "viewer_upload_map.png"))
        # the monograph's flow from an HTTP client: the viewer shows the run GET /start starts, as Venus did
        from test_web_api import FIG34, FIG35

        _post(f"{base}/initialCondition", FIG34)
        _post(f"{base}/waypoints", FIG35)
        started = _get(f"{base}/start")["run_id"]
        page.wait_for_function(
            "(id) => { const r = window.shipsimViewer.state.run; return r.id === id && r.status === 'running'; }",
            arg=started, timeout=30_000,
        )
        assert page.evaluate("window.shipsimViewer.state.scenario.waypoints.length") == 5
        assert _get(f"{base}/end") == {"success": True, "ended": [started]}
        page.wait_for_function("window.shipsimViewer.state.run.status === 'stopped'", timeout=30_000)
        if (STATIC / "vendor" / "swagger-ui").is_dir():  # the OpenAPI pages render from local assets
            page.goto(base + "/docs", wait_until="load")
            page.wait_for_selector(".opblock-summary-path", timeout=30_000)
            assert "/initialCondition" in (page.text_content(".swagger-ui") or "")
        assert not errors, errors
        assert all("tile.openstreetmap.org" in u for u in blocked), blocked  # only tiles left the page


_CANVAS_FITS = """() => {
    const c = document.getElementById('scene'), dpr = window.devicePixelRatio || 1;
    return c.clientHeight > 0 && c.width === Math.round(c.clientWidth * dpr)
        && c.height === Math.round(c.clientHeight * dpr);
}"""


def test_viewer_canvas_follows_its_box_when_the_toolbar_wraps(tmp_path: Path, chromium: Path) -> None:
    """The scene's backing store must match its CSS box, or the browser stretches the drawing (the hull is no
    longer to scale) and clicks land off the drawn waypoints.  A status message long enough to wrap the toolbar
    changes the box without any window resize.  Oracle: the canvas size contract (backing = CSS size x dpr)."""
    from playwright import sync_api

    settings = ServerSettings(port=0, data_dir=tmp_path / "data")
    with serve_in_thread(settings) as base, sync_api.sync_playwright() as pw:
        browser = _launch(pw, chromium, tmp_path / "chromium-profile")
        try:
            page = browser.pages[0] if browser.pages else browser.new_page()
            _loopback_only(page, [])
            page.goto(base + "/", wait_until="load")
            page.wait_for_selector("body[data-ready='1']", timeout=30_000)
            for text in ("x", "a status message long enough to wrap the toolbar onto a second row " * 3, "y"):
                page.evaluate("(t) => { document.getElementById('status').textContent = t; }", text)
                page.wait_for_function(_CANVAS_FITS, timeout=3_000)
        finally:
            browser.close()


def test_viewer_shows_a_finished_study(tmp_path: Path, chromium: Path) -> None:
    """POST the short test study, let it finish, pick it in the viewer: its channel, every run's track and the
    envelopes are drawn on the metric canvas and the panel holds its headline figures.  Oracle: the study's own
    ``GET /studies/{id}`` (runs, PIANC width) and map (one drawn track per run, all inside the canvas)."""
    from playwright import sync_api

    from test_web_studies import SHORT_STUDY, wait_study

    settings = ServerSettings(port=0, data_dir=tmp_path / "data", study_workers=1)
    ARTIFACTS.mkdir(exist_ok=True)
    shot = ARTIFACTS / "viewer_study.png"
    with serve_in_thread(settings) as base, sync_api.sync_playwright() as pw:
        sid = _post(f"{base}/studies", {"study": SHORT_STUDY, "workers": 1})["id"]
        st = wait_study(lambda p: _get(base + p), sid, until=("finished",))
        with _open_viewer(pw, chromium, tmp_path / "chromium-profile", base) as (page, errors, blocked):
            page.wait_for_selector(f"#study-select option[value='{sid}']", state="attached", timeout=10_000)
            page.select_option("#study-select", sid)
            page.wait_for_function(
                "(n) => { const s = window.shipsimViewer.state.study; return s && s.drawnTracks === n; }",
                arg=SHORT_STUDY["runs"], timeout=10_000,
            )
            geo = page.evaluate("window.shipsimViewer.state.study.geometry")
            assert len(geo["tracks"]) == SHORT_STUDY["runs"] and set(geo["envelopes"]) >= {"port_p95", "stbd_p99"}
            for t in geo["tracks"]:  # the fitted view holds every track
                for x, y in ((t["x"][0], t["y"][0]), (t["x"][-1], t["y"][-1])):
                    sx, sy = page.evaluate("([x, y]) => window.shipsimViewer.worldToScreen(x, y)", [x, y])
                    assert 0 <= sx <= 1400 and 0 <= sy <= 860, (x, y, sx, sy)
            assert page.is_visible("#study-panel") and not page.is_visible("#panel")
            assert page.text_content("#s-runs") == "3 of 3"
            assert page.text_content("#s-pianc") == f"{st['summary']['pianc_width_m']:.0f} m"
            assert page.get_attribute("#s-report", "href") == f"/studies/{sid}/report"
            assert page.is_disabled("#btn-start")  # a study is not started from the viewer
            page.screenshot(path=str(shot))
            page.select_option("#case-select", "case05")  # picking a case leaves the study
            page.wait_for_function("(window.shipsimViewer.state.scenario || {}).name === 'case05'")
            assert page.evaluate("window.shipsimViewer.state.study") is None
            assert page.is_visible("#panel") and page.eval_on_selector("#study-select", "e => e.value") == ""
            assert not errors, errors
            assert not blocked, blocked
    assert shot.stat().st_size > 10_000


def test_viewer_stops_and_deletes_a_study(tmp_path: Path, chromium: Path) -> None:
    """A running study is listed with its status; picked, its Stop button ends it (the server says stopped, its
    stored runs kept) and its Delete button, enabled once it has ended, removes it from the server and the list.
    Oracle: ``GET /studies/{id}`` and ``GET /studies``."""
    import urllib.error

    from playwright import sync_api

    from test_web_studies import SHORT_STUDY, wait_study

    settings = ServerSettings(port=0, data_dir=tmp_path / "data", study_workers=1)
    with serve_in_thread(settings) as base, sync_api.sync_playwright() as pw:
        sid = _post(f"{base}/studies", {"study": {**SHORT_STUDY, "runs": 400}, "workers": 1})["id"]
        wait_study(lambda p: _get(base + p), sid, until=("running",), stored=1)
        with _open_viewer(pw, chromium, tmp_path / "chromium-profile", base) as (page, errors, blocked):
            page.wait_for_selector(f"#study-select option[value='{sid}']", state="attached", timeout=10_000)
            page.select_option("#study-select", sid)
            page.wait_for_function("!document.getElementById('btn-study-stop').disabled", timeout=10_000)
            assert page.is_disabled("#btn-study-delete")  # a running study is stopped before it is deleted
            page.click("#btn-study-stop")
            st = wait_study(lambda p: _get(base + p), sid, until=("stopped",), timeout_s=60.0)
            assert st["stored"] >= 1
            page.wait_for_function("!document.getElementById('btn-study-delete').disabled", timeout=10_000)
            assert page.is_disabled("#btn-study-stop")
            page.click("#btn-study-delete")
            page.wait_for_function(f"!document.querySelector(\"#study-select option[value='{sid}']\")",
                                   timeout=10_000)
            with pytest.raises(urllib.error.HTTPError) as gone:
                _get(f"{base}/studies/{sid}")
            assert gone.value.code == 404 and _get(f"{base}/studies") == []
            assert not errors, errors
            assert not blocked, blocked
