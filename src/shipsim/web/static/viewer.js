/* shipsim viewer: the ship to scale with its rudder, the start point (green), the waypoints (red), the path
 * (yellow), the acceptance circles, the track, a data panel and live plots, over the run's WebSocket; or a
 * finished channel study: its channel edges, centreline, every run's track and the 95 % / 99 % envelopes, with
 * its headline figures, over its bathymetry's depth contours and its current field's arrows when it has them.
 *
 * Coordinates: local metric, x east, y north, metres from the scenario's origin; theta from east,
 * counterclockwise (shipsim.conventions).  Body frame of the hull outline: forward, port.  A positive rudder
 * angle turns the ship counterclockwise (its trailing edge swings to port).  With the map on, the scene is
 * placed around the geographic origin (equirectangular: fine over the few kilometres of a scene).
 */
(function () {
  "use strict";

  const R_EARTH = 6371008.8; // m, mean Earth radius
  const TILE_URL = "https://tile.openstreetmap.org/{z}/{x}/{y}.png";
  const HIT_PX = 12;
  const MAX_STUDY_TRACKS = 1000; // a study's map draws at most this many of its tracks (evenly picked)

  const qs = new URLSearchParams(window.location.search);
  const token = qs.get("token");

  const S = {
    config: null,
    scenario: null, // the scenario drawn and started (waypoints follow drags)
    vessel: null, // {L_pp, beam, outline, rudder_chord}
    run: null, // {id, status}
    lastScenario: null, // for re-run
    ws: null,
    snap: null,
    track: [], // [[x, y], ...]
    series: { time: [], cte: [], rudder: [], propeller: [] },
    view: { cx: 0, cy: 0, scale: 0.2 }, // metric mode: world centre (m) and px per m
    drag: null, // {kind: "waypoint"|"pan", index, x0, y0}
    selected: null,
    map: null,
    mapOn: false,
    stateCount: 0,
    seenRuns: new Set(),
    seenInit: false,
    study: null, // a finished study shown instead of the case: {id, name, summary, geometry, drawnTracks}
    studyStatus: {}, // every listed study's status, by id (the stop and delete buttons)
  };

  const $ = (id) => document.getElementById(id);
  const canvas = $("scene");
  const ctx2d = canvas.getContext("2d");

  // ---- server access ---------------------------------------------------------------------------------
  function headers(extra) {
    const h = Object.assign({}, extra || {});
    if (token) h["X-Shipsim-Token"] = token;
    return h;
  }
  async function api(path, opts) {
    opts = opts || {};
    const res = await fetch(path, Object.assign({}, opts, { headers: headers(opts.headers) }));
    let body = null;
    const text = await res.text();
    try { body = text ? JSON.parse(text) : null; } catch (e) { body = { message: text }; }
    if (!res.ok) {
      const msg = (body && (body.message || JSON.stringify(body.detail))) || res.statusText;
      throw new Error(res.status + ": " + msg);
    }
    return body;
  }
  function postJSON(path, data) {
    return api(path, { method: "POST", body: JSON.stringify(data), headers: { "Content-Type": "application/json" } });
  }
  function setStatus(text, isError) {
    const el = $("status");
    el.textContent = text;
    el.title = text;
    el.classList.toggle("error", !!isError);
  }

  // ---- coordinates -----------------------------------------------------------------------------------
  function toLatLng(x, y) {
    const o = S.config.origin;
    const lat = o.lat + (y / R_EARTH) * 180 / Math.PI;
    const lon = o.lon + (x / (R_EARTH * Math.cos(o.lat * Math.PI / 180))) * 180 / Math.PI;
    return [lat, lon];
  }
  function fromLatLng(lat, lon) {
    const o = S.config.origin;
    return [
      (lon - o.lon) * Math.PI / 180 * R_EARTH * Math.cos(o.lat * Math.PI / 180),
      (lat - o.lat) * Math.PI / 180 * R_EARTH,
    ];
  }
  function worldToScreen(x, y) {
    if (S.mapOn && S.map) {
      const p = S.map.latLngToContainerPoint(toLatLng(x, y));
      return [p.x, p.y];
    }
    const v = S.view;
    return [canvas.clientWidth / 2 + (x - v.cx) * v.scale, canvas.clientHeight / 2 - (y - v.cy) * v.scale];
  }
  function screenToWorld(px, py) {
    if (S.mapOn && S.map) {
      const ll = S.map.containerPointToLatLng([px, py]);
      return fromLatLng(ll.lat, ll.lng);
    }
    const v = S.view;
    return [v.cx + (px - canvas.clientWidth / 2) / v.scale, v.cy - (py - canvas.clientHeight / 2) / v.scale];
  }
  function pxPerMetre() {
    const a = worldToScreen(0, 0), b = worldToScreen(100, 0);
    return Math.hypot(b[0] - a[0], b[1] - a[1]) / 100;
  }
  function points() { // waypoint 0 is the start point
    const sc = S.scenario;
    if (!sc) return [];
    return [[sc.initial.x, sc.initial.y]].concat(sc.waypoints.map((w) => [w.x, w.y]));
  }
  function studyPoints() {
    const g = S.study.geometry;
    return g.centreline.concat(g.edges.port, g.edges.starboard);
  }
  function fit() {
    const pts = S.study ? studyPoints() : points().concat(S.track);
    if (!pts.length) return;
    let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
    for (const [x, y] of pts) { x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y); }
    const pad = 150;
    x0 -= pad; x1 += pad; y0 -= pad; y1 += pad;
    if (S.mapOn && S.map) {
      S.map.fitBounds([toLatLng(x0, y0), toLatLng(x1, y1)], { animate: false });
    } else {
      const w = canvas.clientWidth || 800, h = canvas.clientHeight || 600;
      S.view.cx = (x0 + x1) / 2; S.view.cy = (y0 + y1) / 2;
      S.view.scale = Math.min(w / (x1 - x0), h / (y1 - y0));
    }
    draw();
  }

  // ---- drawing ---------------------------------------------------------------------------------------
  function resize() {
    const dpr = window.devicePixelRatio || 1;
    canvas.width = Math.round(canvas.clientWidth * dpr);
    canvas.height = Math.round(canvas.clientHeight * dpr);
    ctx2d.setTransform(dpr, 0, 0, dpr, 0, 0);
    if (S.map) S.map.invalidateSize();
    draw();
  }
  function niceStep(raw) {
    const p = Math.pow(10, Math.floor(Math.log10(raw)));
    for (const m of [1, 2, 5, 10]) if (m * p >= raw) return m * p;
    return 10 * p;
  }
  function drawGrid(w, h) {
    const step = niceStep(80 / S.view.scale);
    const [wx0, wy1] = screenToWorld(0, 0), [wx1, wy0] = screenToWorld(w, h);
    ctx2d.strokeStyle = "rgba(120, 170, 200, 0.15)";
    ctx2d.fillStyle = "rgba(160, 200, 220, 0.55)";
    ctx2d.lineWidth = 1;
    ctx2d.font = "11px system-ui, sans-serif";
    for (let x = Math.ceil(wx0 / step) * step; x <= wx1; x += step) {
      const [sx] = worldToScreen(x, 0);
      ctx2d.beginPath(); ctx2d.moveTo(sx, 0); ctx2d.lineTo(sx, h); ctx2d.stroke();
      ctx2d.fillText(x + " m", sx + 3, h - 30);
    }
    for (let y = Math.ceil(wy0 / step) * step; y <= wy1; y += step) {
      const [, sy] = worldToScreen(0, y);
      ctx2d.beginPath(); ctx2d.moveTo(0, sy); ctx2d.lineTo(w, sy); ctx2d.stroke();
      ctx2d.fillText(y + " m", 3, sy - 3);
    }
  }
  function circle(x, y, rPx, fill, stroke) {
    const [sx, sy] = worldToScreen(x, y);
    ctx2d.beginPath(); ctx2d.arc(sx, sy, rPx, 0, 2 * Math.PI);
    if (fill) { ctx2d.fillStyle = fill; ctx2d.fill(); }
    if (stroke) { ctx2d.strokeStyle = stroke; ctx2d.stroke(); }
  }
  function drawShip(snap) {
    const v = S.vessel;
    if (!v || !snap) return;
    const c = Math.cos(snap.theta), s = Math.sin(snap.theta);
    const place = (bx, by) => worldToScreen(snap.x + c * bx - s * by, snap.y + s * bx + c * by);
    ctx2d.beginPath();
    v.outline.forEach(([bx, by], i) => { const [px, py] = place(bx, by); if (i) ctx2d.lineTo(px, py); else ctx2d.moveTo(px, py); });
    ctx2d.closePath();
    ctx2d.fillStyle = "rgba(255, 65, 54, 0.25)";
    ctx2d.fill();
    ctx2d.strokeStyle = "#2ecc40";
    ctx2d.lineWidth = 2;
    ctx2d.stroke();
    // rudder: its chord hinged at the stern, trailing edge toward port for a positive angle
    let sternX = Infinity;
    for (const [bx] of v.outline) sternX = Math.min(sternX, bx);
    const d = snap.rudder || 0, chord = Math.max(v.rudder_chord, 0.02 * v.L_pp);
    const a = place(sternX, 0), b = place(sternX - chord * Math.cos(d), chord * Math.sin(d));
    ctx2d.beginPath(); ctx2d.moveTo(a[0], a[1]); ctx2d.lineTo(b[0], b[1]);
    ctx2d.strokeStyle = "orange"; ctx2d.lineWidth = 3; ctx2d.stroke();
    if (v.L_pp * pxPerMetre() < 8) { // too small to see at this zoom: a marker on top, the hull stays to scale
      const [sx, sy] = worldToScreen(snap.x, snap.y);
      ctx2d.beginPath(); ctx2d.arc(sx, sy, 4, 0, 2 * Math.PI); ctx2d.strokeStyle = "#2ecc40"; ctx2d.stroke();
    }
  }
  function polyline(pts) { // [[x, y], ...]; a point with a null coordinate breaks the line
    let pen = false;
    for (const p of pts) {
      if (!p || p[0] === null || p[1] === null) { pen = false; continue; }
      const [px, py] = worldToScreen(p[0], p[1]);
      if (pen) ctx2d.lineTo(px, py); else ctx2d.moveTo(px, py);
      pen = true;
    }
  }
  function stroke(pts, style, width, dash) {
    ctx2d.beginPath(); polyline(pts);
    ctx2d.strokeStyle = style; ctx2d.lineWidth = width; ctx2d.setLineDash(dash || []); ctx2d.stroke();
    ctx2d.setLineDash([]);
  }
  function drawStudy() {
    const g = S.study.geometry;
    for (const c of g.bathymetry || []) { // depth contours under everything (depth 0: the coastline)
      for (const line of c.lines) stroke(line, c.depth_m === 0 ? "#8a7a50" : "rgba(120, 140, 160, 0.55)",
                                         c.depth_m === 0 ? 1.5 : 0.7);
    }
    if (g.currents) { // the field's arrows at its strongest frame: 1 m/s drawn as a twentieth of the view's span
      const cur = g.currents, span = Math.min(canvas.clientWidth, canvas.clientHeight) / 20;
      ctx2d.beginPath();
      for (let i = 0; i < cur.x.length; i++) {
        const [px, py] = worldToScreen(cur.x[i], cur.y[i]);
        const ex = px + cur.u[i] * span, ey = py - cur.v[i] * span;
        ctx2d.moveTo(px, py); ctx2d.lineTo(ex, ey);
        const a = Math.atan2(ey - py, ex - px);
        ctx2d.moveTo(ex, ey); ctx2d.lineTo(ex - 4 * Math.cos(a - 0.4), ey - 4 * Math.sin(a - 0.4));
        ctx2d.moveTo(ex, ey); ctx2d.lineTo(ex - 4 * Math.cos(a + 0.4), ey - 4 * Math.sin(a + 0.4));
      }
      ctx2d.strokeStyle = "rgba(70, 130, 180, 0.6)"; ctx2d.lineWidth = 1; ctx2d.stroke();
      S.study.drawnCurrents = cur.x.length;
    }
    stroke(g.edges.port, "#c08040", 2); stroke(g.edges.starboard, "#c08040", 2);
    stroke(g.centreline, "#d4a017", 1.5, [8, 6]);
    let drawn = 0;
    for (const contact of [false, true]) { // one path per colour: hundreds of tracks in two strokes
      ctx2d.beginPath();
      for (const t of g.tracks) {
        if (!!t.contact !== contact || t.x.length < 2) continue;
        polyline(t.x.map((x, i) => [x, t.y[i]]));
        drawn += 1;
      }
      const alpha = Math.min(0.8, Math.max(0.15, 8 / Math.max(1, g.tracks.length))); // fainter when there are many
      ctx2d.strokeStyle = contact ? `rgba(240, 18, 190, ${Math.max(alpha, 0.5)})` : `rgba(127, 219, 255, ${alpha})`;
      ctx2d.lineWidth = 1; ctx2d.stroke();
    }
    const env = g.envelopes || {};
    for (const side of ["port", "stbd"]) {
      if (env[`${side}_p95`]) stroke(env[`${side}_p95`], "#ff4f6d", 2);
      if (env[`${side}_p99`]) stroke(env[`${side}_p99`], "#ff4f6d", 2, [2, 4]);
    }
    S.study.drawnTracks = drawn;
  }
  function draw() {
    const w = canvas.clientWidth, h = canvas.clientHeight;
    ctx2d.clearRect(0, 0, w, h);
    if (!S.mapOn) drawGrid(w, h);
    if (S.study) { drawStudy(); return; }
    const sc = S.scenario;
    if (!sc) return;
    const pts = points();
    const k = pxPerMetre();
    // acceptance circles (R_w, and R_w_final around the last waypoint)
    ctx2d.lineWidth = 1;
    ctx2d.setLineDash([5, 4]);
    for (let i = 1; i < pts.length; i++) {
      const R = i === pts.length - 1 ? sc.R_w_final : sc.R_w;
      if (R > 0) circle(pts[i][0], pts[i][1], R * k, null, S.mapOn ? "#b36b00" : "rgba(255, 220, 0, 0.7)");
    }
    ctx2d.setLineDash([]);
    // path lines
    ctx2d.beginPath();
    pts.forEach(([x, y], i) => { const [px, py] = worldToScreen(x, y); if (i) ctx2d.lineTo(px, py); else ctx2d.moveTo(px, py); });
    ctx2d.strokeStyle = "#ffdc00"; ctx2d.lineWidth = 3; ctx2d.stroke();
    // track
    if (S.track.length > 1) {
      ctx2d.beginPath();
      S.track.forEach(([x, y], i) => { const [px, py] = worldToScreen(x, y); if (i) ctx2d.lineTo(px, py); else ctx2d.moveTo(px, py); });
      ctx2d.strokeStyle = "#7fdbff"; ctx2d.lineWidth = 2; ctx2d.stroke();
    }
    // start (green) and waypoints (red)
    ctx2d.lineWidth = 2;
    pts.forEach(([x, y], i) => {
      const sel = S.selected === i;
      circle(x, y, sel ? 9 : 7, i === 0 ? "#2ecc40" : "#ff4136", sel ? "#ffffff" : "#071722");
      if (i > 0) {
        const [px, py] = worldToScreen(x, y);
        ctx2d.fillStyle = "#ffffff"; ctx2d.font = "11px system-ui, sans-serif";
        ctx2d.fillText(String(i), px + 9, py - 8);
      }
    });
    drawShip(S.snap || (S.run ? null : { x: sc.initial.x, y: sc.initial.y, theta: sc.initial.theta, rudder: 0 }));
    $("scale-note").textContent = S.vessel ? `ship to scale: ${S.vessel.L_pp} m x ${S.vessel.beam} m` : "";
  }

  // ---- plots -----------------------------------------------------------------------------------------
  function plot(id, t, ys, label, unit, color) {
    const cv = $(id), g = cv.getContext("2d");
    const dpr = window.devicePixelRatio || 1;
    const W = cv.clientWidth || 320, H = cv.clientHeight || 110;
    if (cv.width !== Math.round(W * dpr)) { cv.width = Math.round(W * dpr); cv.height = Math.round(H * dpr); }
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.clearRect(0, 0, W, H);
    g.fillStyle = "#9fc3d6"; g.font = "11px system-ui, sans-serif";
    g.fillText(`${label} [${unit}]`, 6, 12);
    const n = t.length;
    if (n < 2) return;
    let lo = Infinity, hi = -Infinity;
    for (const y of ys) if (y !== null && isFinite(y)) { lo = Math.min(lo, y); hi = Math.max(hi, y); }
    if (!isFinite(lo)) return;
    if (hi - lo < 1e-9) { hi += 1; lo -= 1; }
    const t0 = t[0], t1 = t[n - 1] > t0 ? t[n - 1] : t0 + 1;
    const L = 40, R = 6, T = 18, B = 16;
    const X = (v) => L + (v - t0) / (t1 - t0) * (W - L - R), Y = (v) => T + (hi - v) / (hi - lo) * (H - T - B);
    g.strokeStyle = "rgba(120, 170, 200, 0.3)"; g.lineWidth = 1;
    g.beginPath(); g.moveTo(L, T); g.lineTo(L, H - B); g.lineTo(W - R, H - B); g.stroke();
    if (lo < 0 && hi > 0) { g.beginPath(); g.moveTo(L, Y(0)); g.lineTo(W - R, Y(0)); g.stroke(); }
    g.fillText(hi.toFixed(2), 2, T + 4); g.fillText(lo.toFixed(2), 2, H - B);
    g.fillText(`${t1.toFixed(0)} s`, W - R - 40, H - 3);
    g.beginPath();
    let started = false;
    for (let i = 0; i < n; i++) {
      const y = ys[i];
      if (y === null || !isFinite(y)) { started = false; continue; }
      if (started) g.lineTo(X(t[i]), Y(y)); else { g.moveTo(X(t[i]), Y(y)); started = true; }
    }
    g.strokeStyle = color; g.lineWidth = 1.5; g.stroke();
  }
  function drawPlots() {
    const s = S.series;
    plot("plot-cte", s.time, s.cte, "cross-track error", "m", "#ff851b");
    plot("plot-rudder", s.time, s.rudder.map((v) => v === null ? null : v * 180 / Math.PI), "rudder", "deg", "orange");
    plot("plot-propeller", s.time, s.propeller, "propeller", "rev/s", "#7fdbff");
  }

  // ---- panel -----------------------------------------------------------------------------------------
  function fmt(v, digits, unit) {
    return v === null || v === undefined || !isFinite(v) ? "\u2013" : `${Number(v).toFixed(digits)} ${unit}`;
  }
  function updatePanel() {
    const s = S.snap;
    $("p-run").textContent = S.run ? S.run.id : "\u2013";
    $("p-status").textContent = S.run ? S.run.status : "not started";
    if (s) {
      $("p-time").textContent = fmt(s.time, 1, "s");
      $("p-x").textContent = fmt(s.x, 2, "m");
      $("p-y").textContent = fmt(s.y, 2, "m");
      $("p-theta").textContent = fmt(s.theta, 3, "rad");
      $("p-u").textContent = fmt(s.u, 2, "m/s");
      $("p-v").textContent = fmt(s.v, 3, "m/s");
      $("p-r").textContent = fmt(s.r, 4, "rad/s");
      $("p-rudder").textContent = fmt(s.rudder * 180 / Math.PI, 2, "deg");
      $("p-propeller").textContent = fmt(s.propeller, 3, "rev/s");
      $("p-waypoint").textContent = s.waypoint === undefined ? "\u2013" : String(s.waypoint);
      $("p-cte").textContent = fmt(s.cte, 2, "m");
      $("p-progress").textContent = fmt(100 * (s.progress || 0), 0, "%");
    } else if (S.scenario) {
      const i = S.scenario.initial;
      $("p-time").textContent = fmt(0, 1, "s");
      $("p-x").textContent = fmt(i.x, 2, "m");
      $("p-y").textContent = fmt(i.y, 2, "m");
      $("p-theta").textContent = fmt(i.theta, 3, "rad");
      $("p-u").textContent = fmt(i.u, 2, "m/s");
      $("p-v").textContent = fmt(i.v, 3, "m/s");
      $("p-r").textContent = fmt(i.r, 4, "rad/s");
      for (const id of ["p-rudder", "p-propeller", "p-waypoint", "p-cte", "p-progress"]) $(id).textContent = "\u2013";
    }
    $("p-vessel").textContent = S.vessel ? `${S.vessel.name} (${S.vessel.L_pp} m)` : "\u2013";
    const sel = S.selected;
    if (sel !== null && S.scenario) {
      const w = sel === 0 ? { x: S.scenario.initial.x, y: S.scenario.initial.y, speed: S.scenario.initial.u } : S.scenario.waypoints[sel - 1];
      $("p-selected").textContent = `${sel === 0 ? "start" : "wp " + sel}: ${w.x.toFixed(1)}, ${w.y.toFixed(1)} m @ ${w.speed.toFixed(1)} m/s`;
    } else {
      $("p-selected").textContent = "\u2013";
    }
  }
  function buttons() {
    const active = !!(S.run && ["queued", "starting", "running"].includes(S.run.status));
    $("btn-start").disabled = active || !S.scenario || !!S.study;
    $("study-select").disabled = active;
    const sid = $("study-select").value;
    const sst = sid ? S.studyStatus[sid] : undefined;
    const studyActive = ["queued", "starting", "running"].includes(sst);
    $("btn-study-stop").disabled = !sid || !studyActive;
    $("btn-study-delete").disabled = !sid || sst === undefined || studyActive;
    $("btn-end").disabled = !active;
    $("btn-rerun").disabled = active || !S.lastScenario;
    $("case-select").disabled = active;
    $("autopilot-select").disabled = active;
    $("upload").disabled = active;
  }

  // ---- studies ---------------------------------------------------------------------------------------
  function fmtPct(p) { return p === null || p === undefined ? "\u2013" : `${(100 * p).toFixed(1)} %`; }
  function updateStudyPanel() {
    const st = S.study;
    if (!st) return;
    const j = st.summary || {};
    $("s-name").textContent = `${st.name} (${st.id})`;
    $("s-runs").textContent = `${j.completed} of ${j.runs}` + (j.failed ? `, ${j.failed} failed` : "");
    const ci = j.bank_contact_ci95 || [];
    $("s-contact").textContent = fmtPct(j.bank_contact_probability)
      + (ci.length === 2 ? ` (${(100 * ci[0]).toFixed(1)}\u2013${(100 * ci[1]).toFixed(1)} %)` : "");
    $("s-p95").textContent = fmt(j.max_width_p95_m, 0, "m");
    $("s-p99").textContent = fmt(j.max_width_p99_m, 0, "m");
    $("s-channel").textContent = fmt(j.channel_width_m, 0, "m");
    $("s-pianc").textContent = fmt(j.pianc_width_m, 0, "m");
    $("s-report").href = `/studies/${encodeURIComponent(st.id)}/report` + (token ? `?token=${encodeURIComponent(token)}` : "");
  }
  async function showStudy(id) {
    try {
      const [st, geo] = await Promise.all([
        api(`/studies/${encodeURIComponent(id)}`),
        api(`/studies/${encodeURIComponent(id)}/geometry?max_tracks=${MAX_STUDY_TRACKS}`),
      ]);
      S.study = { id: st.id, name: st.name, summary: st.summary, geometry: geo, drawnTracks: 0 };
      S.selected = null;
      document.body.classList.add("study-mode");
      updateStudyPanel(); buttons(); fit();
      const total = geo.tracks_total === undefined ? geo.tracks.length : geo.tracks_total;
      setStatus(`study ${st.name}: ${total} tracks` + (total > geo.tracks.length ? ` (${geo.tracks.length} drawn)` : "")
        + "; pick a case to leave the study");
    } catch (e) { setStatus(`study ${id}: ${e.message || e}`, true); }
  }
  function hideStudy() { // back to the case or run
    if (!S.study) return;
    S.study = null;
    document.body.classList.remove("study-mode");
    $("study-select").value = "";
    buttons(); fit(); updatePanel(); drawPlots();
  }
  async function refreshStudies() {
    try {
      const studies = await api("/studies?limit=100");
      S.studyStatus = {};
      for (const s of studies) S.studyStatus[s.id] = s.status;
      const sel = $("study-select");
      const keep = S.study ? S.study.id : sel.value;
      const label = (s) => s.status === "finished" ? `${s.name} (${s.runs} runs, ${s.id})`
        : `${s.name} (${s.status}, ${s.stored} of ${s.runs} runs, ${s.id})`;
      const want = ['<option value="">(studies)</option>'].concat(studies.map((s) => `${s.id}:${label(s)}`)).join("|");
      if (sel.dataset.list !== want) { // unchanged: keep the open list as it is
        sel.dataset.list = want;
        sel.innerHTML = '<option value="">(studies)</option>';
        for (const s of studies) {
          const o = document.createElement("option");
          o.value = s.id; o.textContent = label(s);
          sel.appendChild(o);
        }
        sel.value = studies.some((s) => s.id === keep) ? keep : "";
      }
      buttons();
    } catch (e) { /* the list is a convenience */ }
  }
  async function pickStudy(id) {
    if (!id) { hideStudy(); return; }
    if (S.studyStatus[id] === "finished") { await showStudy(id); return; }
    if (S.study) { S.study = null; document.body.classList.remove("study-mode"); fit(); updatePanel(); drawPlots(); }
    buttons();
    setStatus(`study ${id} is ${S.studyStatus[id] || "unknown"}: its map comes when it has finished`);
  }
  async function stopStudy() {
    const id = $("study-select").value;
    if (!id) return;
    setStatus(`stopping study ${id} ...`);
    try {
      const st = await api(`/studies/${encodeURIComponent(id)}/stop`, { method: "POST" });
      setStatus(`study ${st.name}: ${st.status}, ${st.stored} of ${st.runs} runs stored`);
    } catch (e) { setStatus(`study ${id}: ${e.message || e}`, true); }
    await refreshStudies();
  }
  async function deleteStudy() {
    const id = $("study-select").value;
    if (!id) return;
    try {
      await api(`/studies/${encodeURIComponent(id)}`, { method: "DELETE" });
      if (S.study && S.study.id === id) hideStudy();
      $("study-select").value = "";
      setStatus(`study ${id} deleted`);
    } catch (e) { setStatus(`study ${id}: ${e.message || e}`, true); }
    await refreshStudies();
  }

  // ---- scenario --------------------------------------------------------------------------------------
  async function setScenario(sc, label) {
    S.scenario = JSON.parse(JSON.stringify(sc));
    S.run = null; S.snap = null; S.track = []; S.selected = null;
    for (const k in S.series) S.series[k] = [];
    if (!S.vessel || S.vessel.name !== sc.vessel) S.vessel = await api(`/vessels/${encodeURIComponent(sc.vessel)}`);
    fit(); updatePanel(); drawPlots(); buttons();
    setStatus(`${label}: ${sc.waypoints.length} waypoints; drag them, then Start`);
  }
  async function loadCase(name) {
    hideStudy();
    try { await setScenario(await api(`/cases/${encodeURIComponent(name)}`), name); } catch (e) { setStatus(String(e.message || e), true); }
  }
  async function upload(file) {
    hideStudy();
    const text = await file.text();
    const isJson = file.name.toLowerCase().endsWith(".json");
    try {
      const r = await api("/scenarios/check", { method: "POST", body: text, headers: { "Content-Type": isJson ? "application/json" : "application/toml" } });
      const sel = $("case-select");
      let opt = sel.querySelector("option[value='']");
      if (!opt) { opt = document.createElement("option"); opt.value = ""; sel.insertBefore(opt, sel.firstChild); }
      opt.textContent = `(${file.name})`;
      sel.value = "";
      await setScenario(r.scenario, file.name);
    } catch (e) { setStatus(`${file.name}: ${e.message || e}`, true); }
  }

  // ---- runs ------------------------------------------------------------------------------------------
  function paceValue() {
    const p = Number($("pace").value);
    return isFinite(p) && p >= 0 ? p : S.config.pace;
  }
  async function start(scenario) {
    try {
      const sc = JSON.parse(JSON.stringify(scenario));
      delete sc.reported;
      const body = { scenario: sc, pace: paceValue() };
      const profile = $("autopilot-select").value;
      if (profile) body.autopilot = profile;
      const r = await postJSON("/runs", body);
      if (r.warnings && r.warnings.length) setStatus(`warning: ${r.warnings.join("; ")}`, true);
      S.lastScenario = sc;
      S.selected = null;
      watch(r.id);
      refreshRuns();
    } catch (e) { setStatus(`start: ${e.message || e}`, true); }
  }
  async function end() {
    if (!S.run) return;
    try { await api(`/runs/${S.run.id}/stop`, { method: "POST" }); } catch (e) { setStatus(`end: ${e.message || e}`, true); }
  }
  function watch(id) {
    hideStudy();
    if (S.ws) { S.ws.onclose = null; S.ws.close(); }
    S.run = { id: id, status: "queued" };
    S.snap = null; S.track = []; S.stateCount = 0;
    for (const k in S.series) S.series[k] = [];
    const proto = window.location.protocol === "https:" ? "wss:" : "ws:";
    const url = `${proto}//${window.location.host}/ws/runs/${id}` + (token ? `?token=${encodeURIComponent(token)}` : "");
    const ws = new WebSocket(url);
    S.ws = ws;
    ws.onmessage = (ev) => onMessage(JSON.parse(ev.data));
    ws.onclose = () => { if (S.ws === ws) S.ws = null; buttons(); };
    ws.onerror = () => setStatus("WebSocket error", true);
    buttons(); updatePanel();
  }
  let pending = false;
  function schedule() {
    if (pending) return;
    pending = true;
    requestAnimationFrame(() => { pending = false; draw(); updatePanel(); drawPlots(); });
  }
  async function onMessage(m) {
    if (m.type === "hello") {
      const changed = m.scenario && JSON.stringify(m.scenario.waypoints) !== JSON.stringify((S.scenario || {}).waypoints);
      S.scenario = m.scenario || S.scenario;
      if (!S.vessel || S.vessel.name !== S.scenario.vessel) S.vessel = await api(`/vessels/${encodeURIComponent(S.scenario.vessel)}`);
      S.run.status = m.run.status;
      S.run.pace = m.run.pace;
      const h = m.history || {};
      S.track = (h.x || []).map((x, i) => [x, h.y[i]]);
      S.series = { time: h.time || [], cte: h.cte || [], rudder: h.rudder || [], propeller: h.propeller || [] };
      if (m.snapshot) S.snap = m.snapshot;
      if (changed) fit();
      setStatus(`run ${m.run.id}: ${m.run.status}`);
      buttons(); schedule();
    } else if (m.type === "state") {
      S.snap = m;
      S.stateCount += 1;
      if (S.run.status !== "running") {
        setStatus(`run ${S.run.id}: running ` + (S.run.pace ? `at ${S.run.pace}x real time` : "in fast time"));
      }
      S.run.status = "running";
      const last = S.track[S.track.length - 1];
      if (!last || Math.hypot(m.x - last[0], m.y - last[1]) > 0.5) S.track.push([m.x, m.y]);
      const s = S.series, tl = s.time[s.time.length - 1];
      if (tl === undefined || m.time - tl >= 0.5) {
        s.time.push(m.time); s.cte.push(m.cte); s.rudder.push(m.rudder); s.propeller.push(m.propeller);
      }
      buttons(); schedule();
    } else if (m.type === "end") {
      S.run.status = m.status;
      const met = m.metrics || {};
      const cte = met.cte_mean === undefined || met.cte_mean === null ? "" : `, mean cte ${Number(met.cte_mean).toFixed(1)} m`;
      setStatus(`run ${S.run.id}: ${m.status}${cte}${m.error ? " (" + m.error + ")" : ""}`, m.status === "error");
      buttons(); schedule(); refreshRuns();
    } else if (m.type === "error") {
      setStatus(m.message, true);
    }
  }
  async function refreshRuns() {
    try {
      const runs = await api("/runs?limit=50");
      followStart(runs);
      const sel = $("run-select");
      const keep = sel.value;
      sel.innerHTML = '<option value="">(runs)</option>';
      for (const r of runs) {
        const o = document.createElement("option");
        o.value = r.id; o.textContent = `${r.id} ${r.name || ""} ${r.status}`;
        sel.appendChild(o);
      }
      sel.value = keep;
    } catch (e) { /* the list is a convenience */ }
  }

  // A run started over the monograph's HTTP API (GET /start) is shown as it starts, as Venus did, unless
  // the viewer is following an active run of its own.
  function followStart(runs) {
    const fresh = runs.filter((r) => !S.seenRuns.has(r.id));
    for (const r of runs) S.seenRuns.add(r.id);
    if (!S.seenInit) { S.seenInit = true; return; }
    const busy = S.run && ["queued", "starting", "running"].includes(S.run.status);
    const started = fresh.find((r) => r.source === "start" && ["queued", "starting", "running"].includes(r.status));
    if (started && !busy && !S.drag) watch(started.id);
  }

  // ---- interaction -----------------------------------------------------------------------------------
  function hit(px, py) {
    if (S.study) return null; // the study's map has nothing to drag
    const pts = points();
    for (let i = pts.length - 1; i >= 0; i--) {
      const [sx, sy] = worldToScreen(pts[i][0], pts[i][1]);
      if (Math.hypot(sx - px, sy - py) <= HIT_PX) return i;
    }
    return null;
  }
  const editable = () => !!S.scenario && !S.study && !(S.run && ["queued", "starting", "running"].includes(S.run.status));
  function local(ev) { const r = canvas.getBoundingClientRect(); return [ev.clientX - r.left, ev.clientY - r.top]; }
  canvas.addEventListener("pointerdown", (ev) => {
    const [px, py] = local(ev);
    const i = hit(px, py);
    canvas.setPointerCapture(ev.pointerId);
    if (i !== null) S.selected = i;
    if (i !== null && i > 0 && editable()) {
      if (S.run) { S.run = null; S.snap = null; S.track = []; } // editing after a run: a new scenario
      S.drag = { kind: "waypoint", index: i };
    } else {
      S.drag = { kind: "pan", x0: px, y0: py };
    }
    canvas.classList.add("dragging");
    updatePanel(); draw();
  });
  canvas.addEventListener("pointermove", (ev) => {
    if (!S.drag) return;
    const [px, py] = local(ev);
    if (S.drag.kind === "waypoint") {
      const [x, y] = screenToWorld(px, py);
      const w = S.scenario.waypoints[S.drag.index - 1];
      w.x = Math.round(x * 10) / 10; w.y = Math.round(y * 10) / 10;
    } else if (S.mapOn && S.map) {
      S.map.panBy([S.drag.x0 - px, S.drag.y0 - py], { animate: false });
      S.drag.x0 = px; S.drag.y0 = py;
    } else {
      S.view.cx -= (px - S.drag.x0) / S.view.scale; S.view.cy += (py - S.drag.y0) / S.view.scale;
      S.drag.x0 = px; S.drag.y0 = py;
    }
    updatePanel(); draw();
  });
  function endDrag() {
    if (S.drag && S.drag.kind === "waypoint") {
      postJSON("/gui/waypoints", { waypoints: S.scenario.waypoints }).catch((e) => setStatus(String(e.message || e), true));
      setStatus(`waypoint ${S.drag.index} moved; Start uses the new positions`);
      buttons();
    }
    S.drag = null;
    canvas.classList.remove("dragging");
  }
  canvas.addEventListener("pointerup", endDrag);
  canvas.addEventListener("pointercancel", endDrag);
  canvas.addEventListener("wheel", (ev) => {
    ev.preventDefault();
    const [px, py] = local(ev);
    if (S.mapOn && S.map) {
      const z = S.map.getZoom() + (ev.deltaY < 0 ? 1 : -1);
      S.map.setZoomAround(S.map.containerPointToLatLng([px, py]), z, { animate: false });
    } else {
      const [wx, wy] = screenToWorld(px, py);
      S.view.scale *= ev.deltaY < 0 ? 1.2 : 1 / 1.2;
      const [nx, ny] = screenToWorld(px, py);
      S.view.cx += wx - nx; S.view.cy += wy - ny;
    }
    draw();
  }, { passive: false });

  function setupMap() {
    if (typeof window.L === "undefined") {
      $("map-toggle-label").title = "the map library is not installed (make web); the metric view works offline";
      return;
    }
    $("map-toggle").disabled = false;
    $("map-toggle").addEventListener("change", (ev) => {
      S.mapOn = ev.target.checked;
      $("map").classList.toggle("on", S.mapOn);
      if (S.mapOn && !S.map) {
        const o = S.config.origin;
        S.map = window.L.map("map", { zoomControl: false, attributionControl: true, dragging: false, scrollWheelZoom: false,
          doubleClickZoom: false, boxZoom: false, keyboard: false, zoomSnap: 0 }).setView([o.lat, o.lon], 14);
        const tiles = window.L.tileLayer(TILE_URL, { maxZoom: 19, attribution: "&copy; OpenStreetMap contributors" });
        tiles.on("tileerror", () => setStatus("map tiles unreachable: the metric scene is still drawn"));
        tiles.addTo(S.map);
        S.map.on("move zoom", draw);
      }
      if (S.map) S.map.invalidateSize();
      fit();
    });
  }

  // ---- start -----------------------------------------------------------------------------------------
  async function init() {
    try {
      S.config = await api("/config");
      $("pace").value = String(S.config.pace);
      const cases = await api("/cases");
      const sel = $("case-select");
      for (const c of cases) {
        const o = document.createElement("option");
        o.value = c.name; o.textContent = c.name; o.title = c.description;
        sel.appendChild(o);
      }
      const initial = qs.get("case") || (cases.some((c) => c.name === "case03") ? "case03" : cases[0].name);
      sel.value = initial;
      sel.addEventListener("change", () => { if (sel.value) loadCase(sel.value); });
      $("upload").addEventListener("change", (ev) => { if (ev.target.files.length) upload(ev.target.files[0]); });
      $("btn-start").addEventListener("click", () => start(S.scenario));
      $("btn-end").addEventListener("click", end);
      $("btn-rerun").addEventListener("click", () => { if (S.lastScenario) { S.scenario = JSON.parse(JSON.stringify(S.lastScenario)); start(S.scenario); } });
      $("btn-fit").addEventListener("click", fit);
      $("run-select").addEventListener("change", (ev) => { if (ev.target.value) watch(ev.target.value); });
      $("study-select").addEventListener("change", (ev) => pickStudy(ev.target.value));
      $("btn-study-stop").addEventListener("click", stopStudy);
      $("btn-study-delete").addEventListener("click", deleteStudy);
      setupMap();
      resize();
      await loadCase(initial);
      await refreshRuns();
      await refreshStudies();
      setInterval(() => { refreshRuns(); refreshStudies(); }, 2000);
      document.body.dataset.ready = "1";
    } catch (e) {
      setStatus(`cannot reach the server: ${e.message || e}`, true);
    }
  }
  // the scene's box changes without a window resize too (the toolbar wraps when the status text grows): a
  // stale backing store would be stretched by the browser (hull off scale, clicks off the waypoints)
  if (typeof ResizeObserver !== "undefined") new ResizeObserver(() => resize()).observe(canvas);
  else window.addEventListener("resize", resize);

  // what the end-to-end test (and a curious user's console) can look at
  window.shipsimViewer = {
    state: S,
    waypointScreen: (i) => { const p = points()[i]; const r = canvas.getBoundingClientRect(); const [x, y] = worldToScreen(p[0], p[1]); return [r.left + x, r.top + y]; },
    screenToWorld: screenToWorld,
    worldToScreen: (x, y) => { const r = canvas.getBoundingClientRect(); const [sx, sy] = worldToScreen(x, y); return [r.left + sx, r.top + sy]; },
  };
  init();
})();
