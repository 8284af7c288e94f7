// granseg view, the 3D view: spheres as ray-cast impostors drawn in one instanced WebGL2
// call (166k grains stay one draw), the base surface, the wedge cut away, orbit and zoom.
// Loaded before view.js, whose globals (state, COLOURS, $) it reads when it draws.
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
