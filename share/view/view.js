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

// ---------------------------------------------------------------- 3D

const SPHERE_VS = `#version 300 es
in vec2 corner;
in vec4 sphere;
in float kind;
uniform mat4 view, proj;
uniform vec2 centre, wedgeDir;
uniform float wedgeCos, cut;
uniform vec3 smallColour, largeColour;
out vec3 vCentre;
out vec3 vPos;
out float vRadius;
out vec3 vColour;
void main() {
  vec3 c = sphere.xyz;
  vec2 d = c.xy - centre;
  float l = length(d);
  if (cut > 0.5 && l > 1e-6 && dot(d / l, wedgeDir) > wedgeCos) { gl_Position = vec4(2.0, 2.0, 2.0, 1.0); return; }
  vec4 vc = view * vec4(c, 1.0);
  float r = sphere.w;
  float dist = length(vc.xyz);
  float grow = dist / sqrt(max(dist * dist - r * r, 1e-6)) * 1.05;
  vPos = vc.xyz + vec3(corner * r * grow, 0.0);
  vCentre = vc.xyz;
  vRadius = r;
  vColour = kind > 0.5 ? largeColour : smallColour;
  gl_Position = proj * vec4(vPos, 1.0);
}`;

const SPHERE_FS = `#version 300 es
precision highp float;
in vec3 vCentre;
in vec3 vPos;
in float vRadius;
in vec3 vColour;
uniform mat4 proj;
out vec4 colour;
void main() {
  vec3 dir = normalize(vPos);
  float b = dot(dir, vCentre);
  float disc = b * b - dot(vCentre, vCentre) + vRadius * vRadius;
  if (disc < 0.0) discard;
  vec3 hit = dir * (b - sqrt(disc));
  vec3 n = (hit - vCentre) / vRadius;
  vec4 clip = proj * vec4(hit, 1.0);
  gl_FragDepth = 0.5 * clip.z / clip.w + 0.5;
  vec3 light = normalize(vec3(0.4, 0.7, 0.6));
  float diffuse = max(dot(n, light), 0.0);
  float spec = pow(max(dot(reflect(-light, n), -dir), 0.0), 24.0);
  colour = vec4(vColour * (0.35 + 0.65 * diffuse) + vec3(0.25 * spec), 1.0);
}`;

const BASE_VS = `#version 300 es
in vec3 position;
in vec3 normal;
uniform mat4 view, proj;
uniform float baseOffset;
out vec3 vWorld;
out vec3 vNormal;
void main() {
  vWorld = position + vec3(0.0, 0.0, baseOffset);
  vNormal = mat3(view) * normal;
  gl_Position = proj * view * vec4(vWorld, 1.0);
}`;

const BASE_FS = `#version 300 es
precision highp float;
in vec3 vWorld;
in vec3 vNormal;
uniform vec2 centre, wedgeDir;
uniform float wedgeCos, cut;
uniform vec3 baseColour;
out vec4 colour;
void main() {
  vec2 d = vWorld.xy - centre;
  float l = length(d);
  if (cut > 0.5 && l > 1e-6 && dot(d / l, wedgeDir) > wedgeCos) discard;
  vec3 n = normalize(vNormal);
  if (!gl_FrontFacing) n = -n;
  float diffuse = abs(dot(n, normalize(vec3(0.4, 0.7, 0.6))));
  colour = vec4(baseColour * (0.4 + 0.6 * diffuse), 1.0);
}`;

const mat4 = {
  perspective(fovy, aspect, near, far) {
    const f = 1 / Math.tan(fovy / 2), nf = 1 / (near - far);
    return new Float32Array([f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) * nf, -1, 0, 0, 2 * far * near * nf, 0]);
  },
  lookAt(eye, target, up) {
    const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    const norm = (a) => { const l = Math.hypot(...a); return [a[0] / l, a[1] / l, a[2] / l]; };
    const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    const z = norm(sub(eye, target)), x = norm(cross(up, z)), y = cross(z, x);
    return new Float32Array([x[0], y[0], z[0], 0, x[1], y[1], z[1], 0, x[2], y[2], z[2], 0,
      -dot(x, eye), -dot(y, eye), -dot(z, eye), 1]);
  },
};

const view3d = {
  gl: null, spheres: null, base: null, geometryKey: null,
  camera: { azimuth: -Math.PI / 2, elevation: 0.55, distance: 0, target: [0, 0, 0] },
  pending: false, frame: null, geometry: null,

  init() {
    const canvas = $("view3d");
    const gl = canvas.getContext("webgl2", { antialias: true, preserveDrawingBuffer: true });
    if (!gl) { $("hint").textContent = "this browser has no WebGL2: the 3D view cannot be drawn"; return false; }
    this.gl = gl;
    const program = (vs, fs) => {
      const p = gl.createProgram();
      for (const [type, src] of [[gl.VERTEX_SHADER, vs], [gl.FRAGMENT_SHADER, fs]]) {
        const s = gl.createShader(type);
        gl.shaderSource(s, src);
        gl.compileShader(s);
        if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
        gl.attachShader(p, s);
      }
      gl.linkProgram(p);
      if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(p));
      return p;
    };
    this.sphereProgram = program(SPHERE_VS, SPHERE_FS);
    this.baseProgram = program(BASE_VS, BASE_FS);
    this.vao = gl.createVertexArray();
    gl.bindVertexArray(this.vao);
    const quad = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, quad);
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array([-1, -1, 1, -1, -1, 1, 1, 1]), gl.STATIC_DRAW);
    const loc = (name) => gl.getAttribLocation(this.sphereProgram, name);
    gl.enableVertexAttribArray(loc("corner"));
    gl.vertexAttribPointer(loc("corner"), 2, gl.FLOAT, false, 0, 0);
    this.sphereBuffer = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, this.sphereBuffer);
    gl.enableVertexAttribArray(loc("sphere"));
    gl.vertexAttribPointer(loc("sphere"), 4, gl.FLOAT, false, 0, 0);
    gl.vertexAttribDivisor(loc("sphere"), 1);
    this.kindBuffer = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, this.kindBuffer);
    gl.enableVertexAttribArray(loc("kind"));
    gl.vertexAttribPointer(loc("kind"), 1, gl.UNSIGNED_BYTE, false, 0, 0);
    gl.vertexAttribDivisor(loc("kind"), 1);
    gl.bindVertexArray(null);
    this.baseVao = gl.createVertexArray();
    this.baseBuffer = gl.createBuffer();
    this.mouse(canvas);
    return true;
  },

  mouse(canvas) {
    let drag = null;
    canvas.addEventListener("pointerdown", (e) => { drag = [e.clientX, e.clientY]; canvas.setPointerCapture(e.pointerId); });
    canvas.addEventListener("pointerup", () => { drag = null; });
    canvas.addEventListener("pointermove", (e) => {
      if (!drag) return;
      const c = this.camera;
      c.azimuth -= 0.008 * (e.clientX - drag[0]);
      c.elevation = Math.max(-0.2, Math.min(1.55, c.elevation + 0.008 * (e.clientY - drag[1])));
      drag = [e.clientX, e.clientY];
      this.request();
    });
    canvas.addEventListener("wheel", (e) => {
      e.preventDefault();
      this.camera.distance *= Math.exp(0.0015 * e.deltaY);
      this.request();
    }, { passive: false });
    $("wedge").addEventListener("change", () => this.request());
  },

  // The base as a surface: the profile (top of the base grains) turned about the axis
  // (cylinder) or drawn out along y (box).
  buildBase(g) {
    const gl = this.gl;
    const top = g.base_z.map((z) => z + 0.5 * g.base_diameter);
    const s = g.base_s;
    const verts = [];
    const push = (p, n) => verts.push(p[0], p[1], p[2], n[0], n[1], n[2]);
    const slopeNormal = (k) => {
      const a = Math.max(0, k - 1), b = Math.min(s.length - 1, k + 1);
      const ds = s[b] - s[a] || 1, dz = top[b] - top[a];
      const l = Math.hypot(ds, dz);
      return [-dz / l, ds / l];  // (along s, along z)
    };
    if (g.cylinder) {
      const segments = 160;
      for (let k = 0; k + 1 < s.length; k++) {
        for (let j = 0; j < segments; j++) {
          const quad = [];
          for (const [kk, jj] of [[k, j], [k + 1, j], [k, j + 1], [k + 1, j + 1]]) {
            const phi = (2 * Math.PI * jj) / segments, c = Math.cos(phi), sn = Math.sin(phi);
            const [ns, nz] = slopeNormal(kk);
            quad.push([[s[kk] * c, s[kk] * sn, top[kk]], [ns * c, ns * sn, nz]]);
          }
          for (const q of [0, 1, 2, 2, 1, 3]) push(...quad[q]);
        }
      }
    } else {
      const y0 = 0, y1 = g.depth;
      for (let k = 0; k + 1 < s.length; k++) {
        const quad = [];
        for (const [kk, y] of [[k, y0], [k + 1, y0], [k, y1], [k + 1, y1]]) {
          const [ns, nz] = slopeNormal(kk);
          quad.push([[s[kk], y, top[kk]], [ns, 0, nz]]);
        }
        for (const q of [0, 1, 2, 2, 1, 3]) push(...quad[q]);
      }
    }
    gl.bindVertexArray(this.baseVao);
    gl.bindBuffer(gl.ARRAY_BUFFER, this.baseBuffer);
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(verts), gl.STATIC_DRAW);
    const pos = gl.getAttribLocation(this.baseProgram, "position"), nor = gl.getAttribLocation(this.baseProgram, "normal");
    gl.enableVertexAttribArray(pos);
    gl.vertexAttribPointer(pos, 3, gl.FLOAT, false, 24, 0);
    gl.enableVertexAttribArray(nor);
    gl.vertexAttribPointer(nor, 3, gl.FLOAT, false, 24, 12);
    gl.bindVertexArray(null);
    this.baseCount = verts.length / 6;
  },

  centre(g) { return g.cylinder ? [0, 0] : [0.5 * g.width, 0.5 * g.depth]; },

  draw(g, f) {
    if (!this.gl && !this.init()) return;
    const gl = this.gl;
    const key = JSON.stringify([g.width, g.depth, g.cylinder, g.base_s.length]);
    if (key !== this.geometryKey) {
      this.geometryKey = key;
      this.buildBase(g);
      let zTop = 0;
      for (let i = 0; i < f.n; i++) zTop = Math.max(zTop, f.xyzr[4 * i + 2]);
      const c = this.centre(g);
      const span = g.cylinder ? g.width : Math.max(g.width, g.depth);
      this.camera.target = [c[0], c[1], 0.4 * zTop];
      this.camera.distance = 1.5 * span + 2;
    }
    if (this.frame !== f) {
      this.frame = f;
      gl.bindBuffer(gl.ARRAY_BUFFER, this.sphereBuffer);
      gl.bufferData(gl.ARRAY_BUFFER, f.xyzr, gl.DYNAMIC_DRAW);
      gl.bindBuffer(gl.ARRAY_BUFFER, this.kindBuffer);
      gl.bufferData(gl.ARRAY_BUFFER, f.species, gl.DYNAMIC_DRAW);
    }
    this.geometry = g;
    this.render();
  },

  request() {
    if (this.pending || !this.frame) return;
    this.pending = true;
    requestAnimationFrame(() => { this.pending = false; this.render(); });
  },

  render() {
    const gl = this.gl, g = this.geometry, f = this.frame;
    if (!gl || !g || !f) return;
    const canvas = gl.canvas;
    const dpr = window.devicePixelRatio || 1;
    const w = Math.round(canvas.clientWidth * dpr), h = Math.round(canvas.clientHeight * dpr);
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
    gl.viewport(0, 0, w, h);
    gl.clearColor(0.96, 0.96, 0.96, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    const c = this.camera, t = c.target;
    const eye = [t[0] + c.distance * Math.cos(c.elevation) * Math.cos(c.azimuth),
      t[1] + c.distance * Math.cos(c.elevation) * Math.sin(c.azimuth), t[2] + c.distance * Math.sin(c.elevation)];
    const view = mat4.lookAt(eye, t, [0, 0, 1]);
    const proj = mat4.perspective(0.7, w / h, 0.02 * c.distance, 10 * c.distance);
    const centre = this.centre(g);
    const cut = $("wedge").checked ? 1 : 0;
    const common = (p) => {
      gl.useProgram(p);
      gl.uniformMatrix4fv(gl.getUniformLocation(p, "view"), false, view);
      gl.uniformMatrix4fv(gl.getUniformLocation(p, "proj"), false, proj);
      gl.uniform2fv(gl.getUniformLocation(p, "centre"), centre);
      gl.uniform2f(gl.getUniformLocation(p, "wedgeDir"), Math.cos(c.azimuth), Math.sin(c.azimuth));
      gl.uniform1f(gl.getUniformLocation(p, "wedgeCos"), Math.cos(Math.PI / 4));
      gl.uniform1f(gl.getUniformLocation(p, "cut"), cut);
    };
    common(this.baseProgram);
    gl.uniform1f(gl.getUniformLocation(this.baseProgram, "baseOffset"), f.baseOffset);
    gl.uniform3fv(gl.getUniformLocation(this.baseProgram, "baseColour"), COLOURS.base.map((v) => v / 255));
    gl.bindVertexArray(this.baseVao);
    gl.drawArrays(gl.TRIANGLES, 0, this.baseCount);
    common(this.sphereProgram);
    gl.uniform3fv(gl.getUniformLocation(this.sphereProgram, "smallColour"), COLOURS.small.map((v) => v / 255));
    gl.uniform3fv(gl.getUniformLocation(this.sphereProgram, "largeColour"), COLOURS.large.map((v) => v / 255));
    gl.bindVertexArray(this.vao);
    gl.drawArraysInstanced(gl.TRIANGLE_STRIP, 0, 4, f.n);
    gl.bindVertexArray(null);
  },
};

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
