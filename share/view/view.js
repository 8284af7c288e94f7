// granseg view: the player, curves and status of one run, fed by the server's JSON, binary
// frames (GSF1, see src/app/view_frames.hpp) and server-sent events. No libraries: 2D is
// drawn on a canvas, 3D with WebGL2 (spheres as ray-cast impostors, so that 166k grains
// are one instanced draw call).
"use strict";

const COLOURS = {
  small: [240, 160, 48],   // light orange
  large: [43, 95, 179],    // dark blue
  base: [136, 136, 136],
  wall: [60, 60, 60],
};
const rgb = (c) => `rgb(${c[0]},${c[1]},${c[2]})`;
const $ = (id) => document.getElementById(id);

const state = {
  run: null,          // the selected run, relative to the served folder
  info: null,         // /api/run: geometry, snapshots, status, now
  series: { columns: [], rows: [] },
  profiles: { columns: [], rows: [] },
  frames: new Map(),  // cycle -> decoded frame (a few, least recent dropped)
  index: 0,           // the frame shown, into info.snapshots
  shown: null,        // the decoded frame on screen
  playing: false,
  loading: false,
  request: 0,         // counts frame requests; a stale answer is dropped
  zTop: 0,            // 2D: the highest grain top seen (the picture's height never shrinks)
  events: null,
  rate: null,         // first status seen: {t, cycles}, for the time left
  stats: { frameMs: 0, frameBytes: 0, frames: 0 },
};
window.granseg = state;  // for the browser tests and the console (loadFrame, draw, gl added below)

async function getJson(path, params) {
  const q = new URLSearchParams(params || {}).toString();
  const r = await fetch(q ? `${path}?${q}` : path);
  if (!r.ok) throw new Error(`${path}: ${r.status}`);
  return r.json();
}

// ---------------------------------------------------------------- frames

function decodeFrame(buf) {
  const dv = new DataView(buf);
  const magic = String.fromCharCode(dv.getUint8(0), dv.getUint8(1), dv.getUint8(2), dv.getUint8(3));
  if (magic !== "GSF1") throw new Error("not a granseg frame");
  const n = dv.getUint32(4, true);
  return {
    n,
    cycle: dv.getFloat64(8, true),
    baseOffset: dv.getFloat32(16, true),
    xyzr: new Float32Array(buf, 24, 4 * n),
    species: new Uint8Array(buf, 24 + 16 * n, n),
  };
}

async function loadFrame(cycle) {
  if (state.frames.has(cycle)) {
    const f = state.frames.get(cycle);
    state.frames.delete(cycle);
    state.frames.set(cycle, f);
    return f;
  }
  const t0 = performance.now();
  const r = await fetch(`/api/frame?${new URLSearchParams({ run: state.run, cycle })}`);
  if (!r.ok) throw new Error(`frame ${cycle}: ${r.status}`);
  const buf = await r.arrayBuffer();
  const f = decodeFrame(buf);
  state.stats = { frameMs: performance.now() - t0, frameBytes: buf.byteLength, frames: state.stats.frames + 1 };
  state.frames.set(cycle, f);
  while (state.frames.size > 12) state.frames.delete(state.frames.keys().next().value);
  return f;
}

async function showIndex(i) {
  const snaps = state.info ? state.info.snapshots : [];
  if (!snaps.length) return;
  i = Math.max(0, Math.min(snaps.length - 1, i));
  state.index = i;
  $("scrub").value = i;
  const token = ++state.request;  // only the newest request is shown (scrubbing fires many)
  state.loading = true;
  try {
    const f = await loadFrame(snaps[i]);
    if (token !== state.request) return;
    state.shown = f;
    if (state.playing && i + 1 < snaps.length) loadFrame(snaps[i + 1]).catch(() => {});
    $("frame-label").textContent = `cycle ${f.cycle} (${i + 1}/${snaps.length}), ${f.n} grains`;
    draw();
    drawPlots();
  } catch (e) {
    $("hint").textContent = String(e.message || e);
  } finally {
    if (token === state.request) state.loading = false;
  }
}

function draw() {
  const g = state.info && state.info.geometry;
  if (!g || !state.shown) return;
  if (g.dimension === 3) view3d.draw(g, state.shown);
  else draw2d(g, state.shown);
}

// ---------------------------------------------------------------- 2D

function draw2d(g, f) {
  const canvas = $("view2d");
  const baseTop = Math.max(...g.base_z, 0) + g.base_diameter;
  const baseLow = Math.min(...g.base_z, 0) - g.base_diameter;
  for (let i = 0; i < f.n; i++) state.zTop = Math.max(state.zTop, f.xyzr[4 * i + 2] + f.xyzr[4 * i + 3]);
  const margin = 0.8;
  const z0 = baseLow - margin;
  const z1 = Math.max(state.zTop, baseTop + 2) + f.baseOffset + margin;
  const x0 = -margin, x1 = g.width + margin;
  const cssWidth = canvas.parentElement.clientWidth;
  const dpr = window.devicePixelRatio || 1;
  const w = Math.max(200, Math.round(cssWidth * dpr));
  const scale = w / (x1 - x0);
  const h = Math.round(scale * (z1 - z0));
  if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
  const ctx = canvas.getContext("2d");
  const px = (x) => (x - x0) * scale, py = (z) => h - (z - z0) * scale;
  ctx.fillStyle = "#fff";
  ctx.fillRect(0, 0, w, h);
  const discs = (filter, colour, list) => {
    ctx.fillStyle = rgb(colour);
    ctx.beginPath();
    list(filter);
    ctx.fill();
  };
  discs(null, COLOURS.base, () => {
    const r = 0.5 * g.base_diameter * scale;
    for (let k = 0; k < g.base_s.length; k++) {
      const cx = px(g.base_s[k]), cy = py(g.base_z[k] + f.baseOffset);
      ctx.moveTo(cx + r, cy);
      ctx.arc(cx, cy, r, 0, 2 * Math.PI);
    }
  });
  for (const [sp, colour] of [[0, COLOURS.small], [1, COLOURS.large]]) {
    discs(sp, colour, () => {
      for (let i = 0; i < f.n; i++) {
        if (f.species[i] !== sp) continue;
        const cx = px(f.xyzr[4 * i]), cy = py(f.xyzr[4 * i + 2]), r = f.xyzr[4 * i + 3] * scale;
        ctx.moveTo(cx + r, cy);
        ctx.arc(cx, cy, r, 0, 2 * Math.PI);
      }
    });
  }
  if (g.walls) {
    ctx.strokeStyle = rgb(COLOURS.wall);
    ctx.lineWidth = Math.max(2, 0.15 * scale);
    ctx.beginPath();
    for (const x of [0, g.width]) { ctx.moveTo(px(x), py(z0)); ctx.lineTo(px(x), py(z1)); }
    ctx.stroke();
  }
}

// ---------------------------------------------------------------- curves

function niceTicks(lo, hi, count) {
  if (!(hi > lo)) { hi = lo + 1; lo -= 1; }
  const raw = (hi - lo) / count, mag = Math.pow(10, Math.floor(Math.log10(raw)));
  const step = [1, 2, 5, 10].map((m) => m * mag).find((s) => s >= raw);
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) out.push(Math.abs(v) < 1e-12 * step ? 0 : v);
  return out;
}

// Lines on a canvas: lines = [{x: [], y: [], colour, label}]; marker: a vertical line at x.
function plot(canvas, title, xlabel, lines, marker) {
  const dpr = window.devicePixelRatio || 1;
  const w = Math.round(canvas.clientWidth * dpr), h = Math.round(canvas.clientHeight * dpr);
  if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
  const ctx = canvas.getContext("2d");
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  const W = w / dpr, H = h / dpr, L = 52, R = 10, T = 20, B = 30;
  ctx.fillStyle = "#fff";
  ctx.fillRect(0, 0, W, H);
  ctx.fillStyle = "#222";
  ctx.font = "12px system-ui, sans-serif";
  ctx.fillText(title, L, 13);
  let points = 0, x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
  for (const l of lines) {
    for (let i = 0; i < l.x.length; i++) {
      if (!Number.isFinite(l.y[i]) || !Number.isFinite(l.x[i])) continue;
      points++;
      x0 = Math.min(x0, l.x[i]); x1 = Math.max(x1, l.x[i]); y0 = Math.min(y0, l.y[i]); y1 = Math.max(y1, l.y[i]);
    }
  }
  canvas.dataset.points = points;
  if (!points) { ctx.fillStyle = "#888"; ctx.fillText("no data yet", L, H / 2); return; }
  if (x1 === x0) { x0 -= 1; x1 += 1; }
  if (y1 === y0) { y0 -= 1; y1 += 1; }
  const pad = 0.05 * (y1 - y0);
  y0 -= pad; y1 += pad;
  const sx = (x) => L + ((x - x0) / (x1 - x0)) * (W - L - R), sy = (y) => H - B - ((y - y0) / (y1 - y0)) * (H - T - B);
  ctx.strokeStyle = "#ddd";
  ctx.lineWidth = 1;
  ctx.fillStyle = "#555";
  ctx.textAlign = "right";
  for (const v of niceTicks(y0, y1, 4)) {
    ctx.beginPath(); ctx.moveTo(L, sy(v)); ctx.lineTo(W - R, sy(v)); ctx.stroke();
    ctx.fillText(+v.toPrecision(4), L - 4, sy(v) + 4);
  }
  ctx.textAlign = "center";
  for (const v of niceTicks(x0, x1, 5)) ctx.fillText(+v.toPrecision(5), sx(v), H - B + 14);
  ctx.fillText(xlabel, (L + W - R) / 2, H - 3);
  ctx.textAlign = "left";
  ctx.strokeStyle = "#999";
  ctx.strokeRect(L, T, W - L - R, H - T - B);
  if (marker !== undefined && marker >= x0 && marker <= x1) {
    ctx.strokeStyle = "#c33";
    ctx.beginPath(); ctx.moveTo(sx(marker), T); ctx.lineTo(sx(marker), H - B); ctx.stroke();
  }
  let lx = W - R - 6;
  for (const l of [...lines].reverse()) {
    ctx.strokeStyle = rgb(l.colour);
    ctx.lineWidth = 1.6;
    ctx.beginPath();
    let started = false;
    for (let i = 0; i < l.x.length; i++) {
      if (!Number.isFinite(l.y[i])) { started = false; continue; }
      if (started) ctx.lineTo(sx(l.x[i]), sy(l.y[i])); else ctx.moveTo(sx(l.x[i]), sy(l.y[i]));
      started = true;
    }
    ctx.stroke();
    if (l.x.length <= 60) {  // few samples: each one marked
      ctx.fillStyle = rgb(l.colour);
      for (let i = 0; i < l.x.length; i++) {
        if (!Number.isFinite(l.y[i])) continue;
        ctx.beginPath();
        ctx.arc(sx(l.x[i]), sy(l.y[i]), 2.5, 0, 2 * Math.PI);
        ctx.fill();
      }
    }
    const tw = ctx.measureText(l.label).width;
    lx -= tw;
    ctx.fillStyle = rgb(l.colour);
    ctx.fillText(l.label, lx, 13);
    lx -= 14;
  }
}

function column(table, name) {
  const k = table.columns.indexOf(name);
  return k < 0 ? null : table.rows.map((r) => r[k]);
}

function drawPlots() {
  const s = state.series;
  const cycle = column(s, "cycle") || [];
  const marker = state.shown ? state.shown.cycle : undefined;
  const radial = s.columns.includes("com_large_r");
  const h = radial ? "r" : "x";
  const line = (name, colour, label) => ({ x: cycle, y: column(s, name) || [], colour, label });
  plot($("plot-com"), `centre of mass ${h}`, "cycle",
    [line(`com_large_${h}`, COLOURS.large, "large"), line(`com_small_${h}`, COLOURS.small, "small")], marker);
  plot($("plot-comz"), "centre of mass z", "cycle",
    [line("com_large_z", COLOURS.large, "large"), line("com_small_z", COLOURS.small, "small")], marker);
  plot($("plot-ke"), "kinetic energy per grain", "cycle", [line("kinetic_energy", [90, 90, 90], "energy")], marker);
  // The profile of the interval nearest the frame shown (the newest without one).
  const p = state.profiles;
  const pc = column(p, "cycle") || [];
  const px = p.columns.includes("r") ? "r" : "x";
  let want = marker === undefined ? Math.max(...pc) : marker, best = null;
  for (const c of new Set(pc)) if (best === null || Math.abs(c - want) < Math.abs(best - want)) best = c;
  const rows = p.rows.filter((r, i) => pc[i] === best);
  const sub = { columns: p.columns, rows };
  const xs = column(sub, px) || [];
  plot($("plot-profile"), best === null ? "profile" : `profile at cycle ${best}`, px,
    [{ x: xs, y: column(sub, "large") || [], colour: COLOURS.large, label: "large" },
      { x: xs, y: column(sub, "small") || [], colour: COLOURS.small, label: "small" }]);
}

// ---------------------------------------------------------------- status and live updates

function showStatus() {
  const st = state.info && state.info.status;
  const el = $("status");
  if (!st) { el.textContent = "no run.json"; el.className = "status"; $("progress-text").textContent = ""; return; }
  el.textContent = st.status || "unknown";
  el.className = `status ${st.status || ""}`;
  // run.json is rewritten at checkpoints; series.csv says how far the run got since.
  const cycles = column(state.series, "cycle") || [];
  const last = cycles.length ? cycles[cycles.length - 1] : 0;
  const done = Math.max(st.cycles_done || 0, st.status === "running" ? last : 0), planned = st.cycles_planned || 0;
  $("progress").value = planned > 0 ? Math.min(1, done / planned) : 0;
  let text = `${Math.round(done)} / ${Math.round(planned)} cycles`;
  if (st.status === "running" && planned > done) {
    const now = Date.now();
    if (!state.rate || done < state.rate.cycles) state.rate = { t: now, cycles: done };
    let perSecond = null;
    if (now - state.rate.t > 2000 && done > state.rate.cycles) perSecond = (done - state.rate.cycles) / ((now - state.rate.t) / 1000);
    else if (st.start_time && state.info.now) {
      const elapsed = (Date.parse(state.info.now) - Date.parse(st.start_time)) / 1000;
      if (elapsed > 0 && done > 0) perSecond = done / elapsed;
    }
    if (perSecond) text += `, ${formatDuration((planned - done) / perSecond)} left`;
  }
  if (st.message) text += ` (${st.message})`;
  $("progress-text").textContent = text;
}

function formatDuration(s) {
  if (s < 90) return `${Math.round(s)} s`;
  if (s < 5400) return `${Math.round(s / 60)} min`;
  return `${(s / 3600).toFixed(1)} h`;
}

async function refresh() {
  const run = state.run;
  const info = await getJson("/api/run", { run });
  if (run !== state.run) return;
  const before = state.info ? state.info.snapshots.length : 0;
  const atEnd = !state.info || state.index >= before - 1;
  state.info = info;
  const series = await getJson("/api/series", { run, from: state.series.rows.length }).catch(() => null);
  if (series && run === state.run) {
    if (series.reset) state.series = { columns: series.columns, rows: [] };
    state.series.columns = series.columns;
    for (const row of series.rows) state.series.rows.push(row);
  }
  showStatus();
  const profiles = await getJson("/api/profiles", { run }).catch(() => null);
  if (profiles && run === state.run) state.profiles = profiles;
  const n = info.snapshots.length;
  $("scrub").max = Math.max(0, n - 1);
  $("no-frames").hidden = n > 0;
  if (n > 0 && (!state.shown || (n > before && atEnd && $("follow").checked && !state.playing))) await showIndex(n - 1);
  else { drawPlots(); if (state.shown) $("frame-label").textContent = `cycle ${state.shown.cycle} (${state.index + 1}/${n}), ${state.shown.n} grains`; }
}

let refreshing = null;
function scheduleRefresh() {
  if (refreshing) { refreshing.again = true; return; }
  refreshing = { again: false };
  refresh().catch((e) => { $("hint").textContent = String(e.message || e); }).finally(() => {
    const again = refreshing.again;
    refreshing = null;
    if (again) scheduleRefresh();
  });
}

async function selectRun(run) {
  state.run = run;
  state.info = null;
  state.series = { columns: [], rows: [] };
  state.profiles = { columns: [], rows: [] };
  state.frames.clear();
  state.shown = null;
  state.index = 0;
  state.zTop = 0;
  state.rate = null;
  state.request++;
  view3d.geometryKey = null;
  if (location.hash.slice(1) !== `run=${encodeURIComponent(run)}`) history.replaceState(null, "", `#run=${encodeURIComponent(run)}`);
  if (state.events) state.events.close();
  await refresh();
  const g = state.info.geometry;
  $("view2d").hidden = !g || g.dimension !== 2 || !state.info.snapshots.length;
  $("view3d").hidden = !g || g.dimension !== 3 || !state.info.snapshots.length;
  $("wedge-label").hidden = !g || g.dimension !== 3;
  $("hint").textContent = g && g.dimension === 3 ? "drag to turn, wheel to zoom" : "";
  if (state.shown) draw();
  state.events = new EventSource(`/api/events?${new URLSearchParams({ run })}`);
  state.events.addEventListener("change", scheduleRefresh);
  showFigures();
}

let listing = null;
function showFigures() {
  const box = $("figures");
  box.textContent = "";
  if (!listing) return;
  const prefix = state.run ? `${state.run}/` : "";
  const mine = listing.figures.filter((f) => f.startsWith(prefix));
  // Beside the run's own: the figures of the means, and those of no run (an experiment's).
  const inRun = (f) => listing.runs.some((r) => r !== "" && f.startsWith(`${r}/`));
  const others = listing.figures.filter((f) => !f.startsWith(prefix) && (/(^|\/)mean\//.test(f) || !inRun(f)));
  for (const f of [...mine, ...others]) {
    const fig = document.createElement("figure");
    const a = document.createElement("a");
    a.href = `/files/${f.split("/").map(encodeURIComponent).join("/")}`;
    a.target = "_blank";
    const img = document.createElement("img");
    img.src = a.href;
    img.alt = f;
    img.loading = "lazy";
    a.append(img);
    const cap = document.createElement("figcaption");
    cap.textContent = f;
    fig.append(a, cap);
    box.append(fig);
  }
  $("figures-box").hidden = !box.children.length;
}

// ---------------------------------------------------------------- player controls

function step(d) { state.playing = false; $("play").textContent = "play"; showIndex(state.index + d); }

setInterval(() => {
  if (!state.playing || state.loading || !state.info) return;
  const n = state.info.snapshots.length;
  if (state.index >= n - 1) {
    if (!(state.info.status && state.info.status.status === "running")) { state.playing = false; $("play").textContent = "play"; }
    return;
  }
  showIndex(state.index + 1);
}, 100);

function start() {
  $("prev").onclick = () => step(-1);
  $("next").onclick = () => step(1);
  $("play").onclick = () => {
    state.playing = !state.playing;
    $("play").textContent = state.playing ? "pause" : "play";
    if (state.playing && state.info && state.index >= state.info.snapshots.length - 1) showIndex(0);
  };
  $("scrub").oninput = (e) => { state.playing = false; $("play").textContent = "play"; showIndex(Number(e.target.value)); };
  window.addEventListener("keydown", (e) => {
    if (e.target.tagName === "SELECT") return;
    if (e.key === "ArrowLeft") step(-1);
    else if (e.key === "ArrowRight") step(1);
    else if (e.key === " ") { e.preventDefault(); $("play").click(); }
  });
  window.addEventListener("resize", () => { draw(); drawPlots(); });
  // A fallback for a browser or proxy that holds server-sent events back.
  setInterval(() => { if (state.info && state.info.status && state.info.status.status === "running") scheduleRefresh(); }, 5000);
  getJson("/api/list").then((l) => {
    listing = l;
    const sel = $("run");
    for (const r of l.runs) {
      const o = document.createElement("option");
      o.value = r;
      o.textContent = r === "" ? `${l.root} (this folder)` : r;
      sel.append(o);
    }
    sel.onchange = () => selectRun(sel.value);
    const fromHash = decodeURIComponent((location.hash.match(/run=([^&]*)/) || [])[1] || "");
    const first = l.runs.includes(fromHash) ? fromHash : (l.runs.find((r) => !/(^|\/)mean$/.test(r)) ?? l.runs[0]);
    if (first === undefined) { $("status").textContent = "no runs in this folder"; showFigures(); return; }
    sel.value = first;
    selectRun(first).catch((e) => { $("hint").textContent = String(e.message || e); });
  });
}

state.loadFrame = loadFrame;
state.draw = draw;
Object.defineProperty(state, "gl", { get: () => view3d.gl });
start();
