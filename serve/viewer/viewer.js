// fluoray's viewer: the page of `fluoray serve`. It keeps a copy of the session's scene,
// sends what the user changes as JSON merge patches (PATCH /api/sessions/ID/scene),
// and shows frames rendered on the server: previews sized to a frame-time budget while
// the user drags or moves a slider, the full-quality frame once the input rests.
//
// Frames, stated once: at most one frame request is in flight; a change made meanwhile
// marks the view dirty and the next request follows the answer. Every request carries
// an increasing sequence number and a frame is drawn only if it is newer than the one
// shown, so a late answer never replaces a newer picture. Frames are decoded off-screen
// (createImageBitmap) and drawn in one step: the canvas never shows a blank frame.
"use strict";

const REST_MS = 220;  // input quiet this long: render the full-quality frame
const api = (path, opts = {}) =>
  fetch(path, Object.assign({ headers: { "Content-Type": "application/json" } }, opts));

const state = {
  session: null,  // {id, dataset: {...}, scene}
  scene: null,
  pending: null,  // merge patch not yet sent
  patching: false,
  frameInFlight: false,
  dirty: false,
  wantFull: false,
  lastInput: 0,
  seq: 0,
  shownSeq: 0,
  shownQuality: "",
  framesShown: 0,
  fullShown: 0,
  restTimer: 0,
  cam: null,  // {right, down, fwd, zoom, pan: [x, y, z] (world), fov}
  playing: 0,
};
window.fluorayViewer = state;  // for tests and the curious

const $ = (id) => document.getElementById(id);
const canvas = $("view");
const ctx = canvas.getContext("2d");

// ---- Messages -------------------------------------------------------------------
function showMessage(text, isError) {
  const m = $("message");
  m.textContent = text || "";
  m.className = isError ? "error" : "";
}
async function errorText(res) {
  try {
    const j = await res.json();
    return (j.field ? j.field + ": " : "") + (j.error || res.statusText);
  } catch (e) {
    return res.status + " " + res.statusText;
  }
}

// ---- Merge patches (the server's rule: arrays of objects merge by index) --------
function isObj(x) { return x !== null && typeof x === "object" && !Array.isArray(x); }
function allObjects(a) { return Array.isArray(a) && a.length > 0 && a.every(isObj); }
function mergePatch(target, patch) {
  if (isObj(patch)) {
    const out = isObj(target) ? Object.assign({}, target) : {};
    for (const k of Object.keys(patch)) {
      if (patch[k] === null) delete out[k];
      else out[k] = mergePatch(out[k], patch[k]);
    }
    return out;
  }
  if (allObjects(patch) && allObjects(target)) {
    const out = target.slice();
    patch.forEach((p, i) => { out[i] = mergePatch(target[i], p); });
    return out;
  }
  return patch;
}
// Two patches as one (the later wins; null survives so it still removes on the server).
function combinePatches(a, b) {
  if (!a) return b;
  if (isObj(a) && isObj(b)) {
    const out = Object.assign({}, a);
    for (const k of Object.keys(b)) out[k] = k in a ? combinePatches(a[k], b[k]) : b[k];
    return out;
  }
  if (Array.isArray(a) && Array.isArray(b) && a.every(isObj) && b.every(isObj)) {
    const out = [];
    for (let i = 0; i < Math.max(a.length, b.length); i++)
      out.push(i < a.length && i < b.length ? combinePatches(a[i], b[i]) : (i < b.length ? b[i] : a[i]));
    return out;
  }
  return b;
}

// ---- The scene's channels ---------------------------------------------------------
// Every channel in layer order with a function that wraps a channel patch into a scene patch.
function channels() {
  const out = [];
  (state.scene.layers || []).forEach((layer, i) => {
    const pad = (n) => Array.from({ length: n }, () => ({}));
    if (layer.channel) {
      out.push({ ch: layer.channel, wrap: (p) => ({ layers: pad(i).concat([{ channel: p }]) }) });
    } else if (layer.group) {
      layer.group.channels.forEach((ch, j) => {
        out.push({ ch, wrap: (p) => ({ layers: pad(i).concat([{ group: { channels: pad(j).concat([p]) } }]) }) });
      });
    }
  });
  return out;
}
function groups() {
  return (state.scene.layers || []).map((l, i) => ({ group: l.group, index: i })).filter((g) => g.group);
}
function patchAllChannels(p) {
  let patch = null;
  for (const c of channels()) patch = combinePatches(patch, c.wrap(p));
  return patch;
}
function patchAllGroups(p) {
  const layers = (state.scene.layers || []).map((l) => (l.group ? { group: p } : {}));
  return { layers };
}

// ---- Sending changes and asking for frames -----------------------------------------
function change(patch, { interactive = true } = {}) {
  state.scene = mergePatch(state.scene, patch);
  state.pending = combinePatches(state.pending, patch);
  if (interactive) noteInput();
  else state.wantFull = true;
  flush();
}
function noteInput() {
  state.lastInput = performance.now();
  clearTimeout(state.restTimer);
  state.restTimer = setTimeout(() => { state.wantFull = true; requestFrame(); }, REST_MS);
}
async function flush() {
  if (state.patching) return;
  if (!state.pending) { requestFrame(); return; }
  // One PATCH at a time, in order; changes made meanwhile are combined into the next.
  const patch = state.pending;
  state.pending = null;
  state.patching = true;
  try {
    const res = await api(`/api/sessions/${state.session.id}/scene`, { method: "PATCH", body: JSON.stringify(patch) });
    if (!res.ok) {
      showMessage(await errorText(res), true);
      const back = await api(`/api/sessions/${state.session.id}/scene`);  // what the server holds
      if (back.ok) { state.scene = await back.json(); buildPanels(); }
    } else {
      const server = await res.json();
      if (!state.pending) state.scene = server;  // nothing newer typed meanwhile
      showMessage("");
    }
  } catch (e) {
    showMessage("connection lost: " + e, true);
  }
  state.patching = false;
  requestFrame();  // the server holds this patch now; a frame in flight is marked stale
  if (state.pending) flush();
}
function frameSize() {
  const dpr = Math.min(window.devicePixelRatio || 1, 2);
  const w = Math.max(16, Math.min(8192, Math.round(canvas.clientWidth * dpr)));
  const h = Math.max(16, Math.min(8192, Math.round(canvas.clientHeight * dpr)));
  return [w, h];
}
async function requestFrame() {
  if (!state.session) return;
  if (state.frameInFlight) { state.dirty = true; return; }
  const resting = performance.now() - state.lastInput >= REST_MS && !state.dragging && !state.playing;
  const quality = resting || state.wantFull ? "full" : "preview";
  if (quality === "full") state.wantFull = false;
  state.dirty = false;
  state.frameInFlight = true;
  const seq = ++state.seq;
  const [w, h] = frameSize();
  const format = quality === "full" ? "png" : "jpeg";
  try {
    const res = await fetch(`/api/sessions/${state.session.id}/frame?size=${w}x${h}&quality=${quality}&format=${format}&seq=${seq}`);
    if (res.ok) {
      const bitmap = await createImageBitmap(await res.blob());
      if (seq > state.shownSeq) {
        if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
        ctx.imageSmoothingEnabled = true;
        ctx.drawImage(bitmap, 0, 0, w, h);
        state.shownSeq = seq;
        state.shownQuality = quality;
        state.framesShown++;
        if (quality === "full") state.fullShown++;
        canvas.dataset.seq = String(seq);
        canvas.dataset.quality = quality;
        canvas.dataset.frame = String(state.scene.view ? state.scene.view.frame : 0);
        $("frame-info").textContent =
          `${quality} ${res.headers.get("X-Frame-Size")} · ${res.headers.get("X-Render-Ms")} ms render`;
      }
      bitmap.close && bitmap.close();
    } else if (res.status !== 409) {  // 409: superseded by a newer request, nothing to show
      showMessage(await errorText(res), true);
    }
  } catch (e) {
    showMessage("connection lost: " + e, true);
  }
  state.frameInFlight = false;
  if (state.dirty || (state.wantFull && state.shownQuality !== "full")) requestFrame();
  if (state.playing) state.playing(quality);
}

// ---- Camera: a trackball over the orbit camera's angles -----------------------------
const V = {
  add: (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]],
  sub: (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]],
  mul: (a, s) => [a[0] * s, a[1] * s, a[2] * s],
  dot: (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2],
  cross: (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]],
  norm: (a) => { const l = Math.hypot(a[0], a[1], a[2]) || 1; return [a[0] / l, a[1] / l, a[2] / l]; },
};
// Rodrigues, as core/camera.cpp's Rotate.
function rotate(v, k, a) {
  const c = Math.cos(a), s = Math.sin(a);
  return V.add(V.add(V.mul(v, c), V.mul(V.cross(k, v), s)), V.mul(k, V.dot(k, v) * (1 - c)));
}
const RAD = Math.PI / 180;
// The basis OrbitCamera builds from the angles (core/camera.cpp).
function basisFromAngles(az, el, roll) {
  let right = [1, 0, 0], down = [0, 1, 0], fwd = [0, 0, 1];
  const up = [0, -1, 0];
  fwd = rotate(fwd, right, -el * RAD); down = rotate(down, right, -el * RAD);
  fwd = rotate(fwd, up, az * RAD); down = rotate(down, up, az * RAD); right = rotate(right, up, az * RAD);
  right = rotate(right, fwd, roll * RAD); down = rotate(down, fwd, roll * RAD);
  return { right, down, fwd };
}
// Its inverse: fwd = (−cos el sin az, sin el, cos el cos az); roll turns right about fwd.
function anglesFromBasis(b) {
  const el = Math.asin(Math.max(-1, Math.min(1, b.fwd[1])));
  let az, roll;
  if (Math.abs(b.fwd[1]) > 0.999999) {
    az = Math.atan2(b.right[2], b.right[0]);
    roll = 0;
  } else {
    az = Math.atan2(-b.fwd[0], b.fwd[2]);
    const right0 = [Math.cos(az), 0, Math.sin(az)];
    roll = Math.atan2(V.dot(V.cross(right0, b.right), b.fwd), V.dot(right0, b.right));
  }
  const r = (x) => Math.round(x / RAD * 1e6) / 1e6;
  return { azimuth: r(az), elevation: r(el), roll: r(roll) };
}
function extent() {
  const d = state.session.dataset;
  return [d.size.x * d.spacing.x, d.size.y * d.spacing.y, d.size.z * d.spacing.z];
}
function camFromScene() {
  const c = (state.scene.view && state.scene.view.camera) || {};
  if (c.look_at) {
    // A look-at camera from a loaded scene: its basis, target and window.
    const fwd = V.norm(V.sub(c.look_at.target, c.look_at.eye));
    const right = V.norm(V.cross(fwd, c.look_at.up));
    const down = V.cross(fwd, right);
    const ext = extent();
    state.cam = { right, down, fwd, zoom: c.zoom || 1, fov: c.fov || 30,
      pan: V.sub(c.look_at.target, V.mul(ext, 0.5)), orthoHeight: c.look_at.ortho_height || 0 };
  } else {
    const b = basisFromAngles(c.azimuth || 0, c.elevation || 0, c.roll || 0);
    state.cam = Object.assign(b, { zoom: c.zoom || 1, fov: c.fov || 30, pan: [0, 0, 0] });
  }
}
// The camera as a scene patch: the orbit angles, or a look-at camera once panned.
function cameraPatch() {
  const cam = state.cam;
  const panned = Math.hypot(cam.pan[0], cam.pan[1], cam.pan[2]) > 1e-9;
  if (!panned) return { view: { camera: Object.assign(anglesFromBasis(cam), { zoom: cam.zoom, fov: cam.fov, look_at: null }) } };
  const ext = extent();
  const [w, h] = frameSize();
  const halfH = 0.5 * Math.max(ext[1], ext[0] / (w / h));
  const radius = 0.5 * Math.hypot(ext[0], ext[1], ext[2]);
  const target = V.add(V.mul(ext, 0.5), cam.pan);
  const persp = state.scene.view.camera.projection === "perspective";
  const tanHalf = Math.tan(cam.fov * RAD / 2);
  const eye = V.sub(target, V.mul(cam.fwd, persp ? halfH / tanHalf : radius * 1.01 + 1e-3));
  const r6 = (v) => v.map((x) => Math.round(x * 1e6) / 1e6);
  return { view: { camera: {
    zoom: cam.zoom,
    fov: persp ? Math.atan(tanHalf / cam.zoom) * 2 / RAD : cam.fov,
    look_at: { eye: r6(eye), target: r6(target), up: r6(V.mul(cam.down, -1)), ortho_height: 2 * halfH / cam.zoom },
  } } };
}
function worldPerPixel() {
  const ext = extent();
  const w = canvas.clientWidth, h = canvas.clientHeight;
  const halfH = 0.5 * Math.max(ext[1], ext[0] / (w / h));
  return (2 * halfH / state.cam.zoom) / h;
}
function setupPointer() {
  let last = null;
  canvas.addEventListener("pointerdown", (e) => {
    if (!state.cam) return;
    canvas.setPointerCapture(e.pointerId);
    last = [e.clientX, e.clientY];
    state.dragging = true;
    canvas.classList.add("dragging");
  });
  canvas.addEventListener("pointermove", (e) => {
    if (!last) return;
    const dx = e.clientX - last[0], dy = e.clientY - last[1];
    last = [e.clientX, e.clientY];
    if (!dx && !dy) return;
    const cam = state.cam;
    if (e.shiftKey) {
      // Pan: the object follows the pointer.
      const s = worldPerPixel();
      cam.pan = V.sub(cam.pan, V.add(V.mul(cam.right, dx * s), V.mul(cam.down, dy * s)));
    } else {
      // Trackball: the object turns about the axis across the drag, half a turn per
      // canvas height; the camera turns the other way.
      const dWorld = V.add(V.mul(cam.right, dx), V.mul(cam.down, dy));
      const axis = V.norm(V.cross(dWorld, cam.fwd));
      const angle = -Math.hypot(dx, dy) * Math.PI / Math.max(200, canvas.clientHeight);
      cam.right = V.norm(rotate(cam.right, axis, angle));
      cam.down = V.norm(rotate(cam.down, axis, angle));
      cam.fwd = V.norm(V.cross(cam.right, cam.down));
      cam.down = V.cross(cam.fwd, cam.right);
    }
    change(cameraPatch());
  });
  const end = () => {
    if (!last) return;
    last = null;
    state.dragging = false;
    canvas.classList.remove("dragging");
    noteInput();
  };
  canvas.addEventListener("pointerup", end);
  canvas.addEventListener("pointercancel", end);
  canvas.addEventListener("wheel", (e) => {
    if (!state.cam) return;
    e.preventDefault();
    state.cam.zoom = Math.max(1e-3, Math.min(1e3, state.cam.zoom * Math.exp(-e.deltaY * 0.0015)));
    change(cameraPatch());
  }, { passive: false });
}

// ---- Controls -------------------------------------------------------------------
// A labelled slider with a number box; `set(v)` is called on every move.
const fmt = (v) => String(+(+v).toPrecision(4));  // 0.699999988 → "0.7"
function param(label, min, max, step, value, set, { title = "", hardMin = min, hardMax = max } = {}) {
  const row = document.createElement("div");
  row.className = "param";
  const l = document.createElement("label");
  l.textContent = label;
  l.title = title;
  const r = document.createElement("input");
  r.type = "range"; r.min = min; r.max = max; r.step = step; r.value = value;
  r.setAttribute("aria-label", label);
  const n = document.createElement("input");
  n.type = "number"; n.min = hardMin; n.max = hardMax; n.step = step; n.value = fmt(value);
  n.setAttribute("aria-label", label + " value");
  r.addEventListener("input", () => { n.value = fmt(r.value); set(parseFloat(r.value)); });
  n.addEventListener("change", () => {
    const v = parseFloat(n.value);
    if (!Number.isFinite(v)) return;
    r.value = v;
    set(v);
  });
  row.append(l, r, n);
  row.update = (v) => { r.value = v; n.value = fmt(v); };
  return row;
}
function select(options, value, set, label) {
  const s = document.createElement("select");
  s.setAttribute("aria-label", label);
  for (const o of options) {
    const opt = document.createElement("option");
    opt.value = o; opt.textContent = o;
    s.append(opt);
  }
  s.value = value;
  s.addEventListener("change", () => set(s.value));
  return s;
}
function checkbox(label, value, set) {
  const l = document.createElement("label");
  const c = document.createElement("input");
  c.type = "checkbox"; c.checked = !!value;
  c.addEventListener("change", () => set(c.checked));
  l.append(c, " " + label);
  return l;
}
const hex = (c) => "#" + c.map((x) => Math.round(Math.max(0, Math.min(1, x)) * 255).toString(16).padStart(2, "0")).join("");
const unhex = (h) => [1, 3, 5].map((i) => Math.round(parseInt(h.substr(i, 2), 16) / 255 * 1000) / 1000);

function buildPanels() {
  const scene = state.scene;
  const chans = channels();
  const first = chans.length ? chans[0].ch : {};

  // View: render mode, colour map, channel mode.
  const vc = $("view-controls");
  vc.textContent = "";
  const modeRow = document.createElement("div");
  modeRow.className = "row";
  modeRow.append("mode ", select(["dvr", "mip", "cmip"], first.mode || "dvr", (m) => change(patchAllChannels({ mode: m }), { interactive: false }), "render mode"));
  modeRow.append(" map ", select(["rainbow", "hot", "cool", "diverging", "monochrome", "primary-secondary", "high-key", "low-key", "increased-transparency"],
    (first.colormap && first.colormap.name) || "rainbow", (m) => change(patchAllChannels({ colormap: { name: m } }), { interactive: false }), "colour map"));
  vc.append(modeRow);
  const g = groups();
  if (g.length) {
    const cm = document.createElement("div");
    cm.className = "row";
    cm.append("channels ", select(["composite", "depth", "layered"], g[0].group.mode, (m) => change(patchAllGroups({ mode: m }), { interactive: false }), "channel mode"));
    vc.append(cm);
  }
  $("perspective").checked = scene.view.camera.projection === "perspective";

  // Channels.
  const box = $("channels");
  box.textContent = "";
  chans.forEach(({ ch, wrap }, i) => {
    const el = document.createElement("div");
    el.className = "channel";
    const h = document.createElement("h3");
    const vis = document.createElement("input");
    vis.type = "checkbox"; vis.checked = ch.visible !== false; vis.title = "visible";
    vis.setAttribute("aria-label", `channel ${i} visible`);
    vis.addEventListener("change", () => change(wrap({ visible: vis.checked }), { interactive: false }));
    const col = document.createElement("input");
    col.type = "color"; col.value = hex(ch.color); col.title = "colour";
    col.addEventListener("input", () => change(wrap({ color: unhex(col.value) })));
    const name = document.createElement("span");
    name.className = "name"; name.textContent = ch.name || `channel ${i}`;
    const auto = document.createElement("button");
    auto.textContent = "Auto"; auto.title = "auto-contrast: low threshold and offset from the 0.35 % and 99.65 % percentiles";
    auto.addEventListener("click", () => autoContrast(i));
    h.append(vis, col, name, auto);
    const hist = document.createElement("canvas");
    hist.className = "histogram"; hist.id = `histogram-${i}`;
    el.append(h, hist);
    const p = (label, key, min, max, step, title, hard) =>
      el.append(param(label, min, max, step, ch[key], (v) => change(wrap({ [key]: v })), Object.assign({ title }, hard || {})));
    p("gamma", "gamma3d", 0.1, 4, 0.01, "3D gamma (falloff)", { hardMin: 0.01, hardMax: 10 });
    p("offset", "offset", 0.001, 1, 0.001, "saturation: t reaches 1 at v = offset", { hardMin: 0.0001, hardMax: 100 });
    p("boundary", "boundary", 0, 0.5, 0.001, "extract boundary (gradient threshold)", { hardMax: 1 });
    p("low", "low", 0, 1, 0.001, "low threshold");
    p("high", "high", 0, 1, 0.001, "high threshold");
    p("alpha", "alpha", 0, 1, 0.01, "alpha");
    p("luminance", "luminance", 0, 4, 0.01, "luminance", { hardMax: 10 });
    p("sample rate", "sample_rate", 0.1, 5, 0.05, "samples per voxel", { hardMin: 0.01, hardMax: 16 });
    box.append(el);
    loadHistogram(i);
  });

  // Tone map (of the groups).
  const tone = $("tone");
  tone.textContent = "";
  const gt = g.length ? g[0].group.tone : { gamma: 1, brightness: 1, equalize: 0 };
  const scalar = (x) => (Array.isArray(x) ? x[0] : x);
  tone.append(param("gamma", 0.1, 4, 0.01, scalar(gt.gamma), (v) => change(patchAllGroups({ tone: { gamma: v } })), { hardMin: 0.01, hardMax: 100 }));
  tone.append(param("brightness", 0, 2, 0.01, scalar(gt.brightness), (v) => change(patchAllGroups({ tone: { brightness: v } })), { hardMax: 256 }));
  tone.append(param("equalize", 0, 1, 0.01, scalar(gt.equalize), (v) => change(patchAllGroups({ tone: { equalize: v } }))));

  // Clip box (every channel).
  const clip = $("clip");
  clip.textContent = "";
  const c0 = first.clip || { lo: [0, 0, 0], hi: [1, 1, 1] };
  const clipState = { lo: c0.lo.slice(), hi: c0.hi.slice() };
  ["x", "y", "z"].forEach((axis, a) => {
    clip.append(param(`${axis} from`, 0, 1, 0.005, clipState.lo[a], (v) => { clipState.lo[a] = v; change(patchAllChannels({ clip: { lo: clipState.lo.slice() } })); }));
    clip.append(param(`${axis} to`, 0, 1, 0.005, clipState.hi[a], (v) => { clipState.hi[a] = v; change(patchAllChannels({ clip: { hi: clipState.hi.slice() } })); }));
  });

  // Shading and shadow (every channel).
  const sh = $("shading");
  sh.textContent = "";
  const r1 = document.createElement("div");
  r1.className = "row";
  r1.append(checkbox("shading", first.shading, (v) => change(patchAllChannels({ shading: v }), { interactive: false })),
    checkbox("MIP shading overlay", first.shading_overlay, (v) => change(patchAllChannels({ shading_overlay: v }), { interactive: false })),
    checkbox("shadow", first.shadow && first.shadow.enabled, (v) => change(patchAllChannels({ shadow: { enabled: v } }), { interactive: false })));
  sh.append(r1);
  sh.append(param("shadow", 0, 1, 0.01, first.shadow ? first.shadow.intensity : 0.67, (v) => change(patchAllChannels({ shadow: { intensity: v } }))));
  sh.append(param("low shading", 0, 2, 0.01, first.low_shading, (v) => change(patchAllChannels({ low_shading: v }))));
  sh.append(param("high shading", 0, 10, 0.1, first.high_shading, (v) => change(patchAllChannels({ high_shading: v })), { hardMax: 100 }));

  // Time.
  const frames = state.session.dataset.frames;
  $("time-box").hidden = frames <= 1;
  $("time").max = Math.max(0, frames - 1);
  $("time").value = scene.view.frame || 0;
  $("time-out").textContent = `${scene.view.frame || 0} / ${frames - 1}`;
  $("save-scene").href = `/api/sessions/${state.session.id}/scene.json`;
}

async function loadHistogram(i) {
  const res = await fetch(`/api/sessions/${state.session.id}/histogram?channel=${i}&bins=128`);
  if (!res.ok) return;
  const h = await res.json();
  const c = $(`histogram-${i}`);
  if (!c) return;
  const w = (c.width = c.clientWidth || 300), ht = (c.height = 56);
  const g = c.getContext("2d");
  g.clearRect(0, 0, w, ht);
  const logs = h.bins.map((b) => Math.log1p(b));
  const top = Math.max(...logs, 1);
  g.fillStyle = "#7f8a96";
  logs.forEach((v, k) => {
    const bh = (v / top) * (ht - 2);
    g.fillRect((k / logs.length) * w, ht - bh, Math.max(1, w / logs.length), bh);
  });
  const mark = (v, color) => { g.fillStyle = color; g.fillRect(Math.min(w - 1, v * w), 0, 1.5, ht); };
  mark(h.low, "#ff6b6b");
  if (h.high < 1) mark(h.high, "#ff9f43");
  mark(Math.min(1, h.offset), "#ffd93d");
  c.title = `data ${h.data_min}–${h.data_max}; red: low, yellow: offset (saturation)`;
}

async function autoContrast(i) {
  const res = await api(`/api/sessions/${state.session.id}/auto-contrast`, { method: "POST", body: JSON.stringify({ channel: i }) });
  if (!res.ok) { showMessage(await errorText(res), true); return; }
  state.scene = await res.json();
  buildPanels();
  state.wantFull = true;
  requestFrame();
}

// ---- Sessions -------------------------------------------------------------------
function b64urlDecode(s) {
  s = s.replace(/-/g, "+").replace(/_/g, "/");
  while (s.length % 4) s += "=";
  return decodeURIComponent(escape(atob(s)));
}
function b64urlEncode(s) {
  return btoa(unescape(encodeURIComponent(s))).replace(/\+/g, "-").replace(/\//g, "_").replace(/=+$/, "");
}
async function openDataset(name, scene) {
  if (state.session) closeSession(state.session.id);
  state.session = null;
  const body = { dataset: name };
  if (scene) body.scene = scene;
  const res = await api("/api/sessions", { method: "POST", body: JSON.stringify(body) });
  if (!res.ok) { showMessage(await errorText(res), true); return; }
  state.session = await res.json();
  state.scene = state.session.scene;
  state.seq = state.shownSeq = 0;
  camFromScene();
  const url = new URL(location.href);
  url.searchParams.set("dataset", name);
  url.searchParams.delete("scene");
  url.searchParams.delete("token");
  history.replaceState(null, "", url);
  $("dataset").value = name;
  buildPanels();
  showInfo(name);
  showMessage("");
  state.wantFull = true;
  requestFrame();
}
function closeSession(id) {
  fetch(`/api/sessions/${id}`, { method: "DELETE", keepalive: true }).catch(() => {});
}
async function showInfo(name) {
  const dl = $("info");
  dl.textContent = "";
  const d = state.session.dataset;
  const add = (k, v) => { const dt = document.createElement("dt"); dt.textContent = k; const dd = document.createElement("dd"); dd.textContent = v; dl.append(dt, dd); };
  add("size", `${d.size.x} × ${d.size.y} × ${d.size.z}`);
  add("channels", d.channels);
  add("time points", d.frames);
  add("type", d.dtype);
  add("voxel", `${+d.spacing.x.toPrecision(4)} × ${+d.spacing.y.toPrecision(4)} × ${+d.spacing.z.toPrecision(4)} ${d.unit}`);
  const res = await fetch(`/api/datasets/${name.split("/").map(encodeURIComponent).join("/")}`);
  if (res.ok && state.session && state.session.dataset.name === name) {
    const info = (await res.json()).info;
    add("format", info.format);
    (info.range || []).forEach((r, c) => add(`range ${c}`, `${r[0]} – ${r[1]}`));
  }
}

// ---- Buttons ----------------------------------------------------------------------
function setupButtons() {
  $("dataset").addEventListener("change", () => openDataset($("dataset").value));
  $("reset-view").addEventListener("click", () => {
    Object.assign(state.cam, basisFromAngles(0, 0, 0), { zoom: 1, pan: [0, 0, 0] });
    change(cameraPatch(), { interactive: false });
  });
  $("perspective").addEventListener("change", () => {
    change({ view: { camera: { projection: $("perspective").checked ? "perspective" : "orthographic" } } }, { interactive: false });
    change(cameraPatch(), { interactive: false });
  });
  $("time").addEventListener("input", () => {
    const t = parseInt($("time").value, 10);
    $("time-out").textContent = `${t} / ${state.session.dataset.frames - 1}`;
    change({ view: { frame: t } });
    // The histograms follow the time point once the slider rests.
    clearTimeout(state.histogramTimer);
    state.histogramTimer = setTimeout(() => channels().forEach((c, i) => loadHistogram(i)), 400);
  });
  $("play").addEventListener("click", () => {
    if (state.playing) { state.playing = 0; $("play").innerHTML = "&#9654;"; noteInput(); return; }
    $("play").innerHTML = "&#10074;&#10074;";
    // One time point per frame shown: playback paces itself by the render time.
    state.playing = () => {
      if (!state.playing) return;
      const n = state.session.dataset.frames;
      const t = ((state.scene.view.frame || 0) + 1) % n;
      $("time").value = t;
      $("time-out").textContent = `${t} / ${n - 1}`;
      setTimeout(() => state.playing && change({ view: { frame: t } }), 30);
    };
    state.playing();
  });
  $("load-scene").addEventListener("change", async () => {
    const file = $("load-scene").files[0];
    if (!file) return;
    let scene;
    try { scene = JSON.parse(await file.text()); } catch (e) { showMessage(`${file.name}: not JSON`, true); return; }
    const res = await api(`/api/sessions/${state.session.id}/scene`, { method: "PUT", body: JSON.stringify(scene) });
    if (!res.ok) { showMessage(`${file.name}: ${await errorText(res)}`, true); return; }
    state.scene = await res.json();
    camFromScene();
    buildPanels();
    state.wantFull = true;
    requestFrame();
  });
  $("copy-link").addEventListener("click", async () => {
    const url = new URL(location.href);
    url.searchParams.set("dataset", state.session.dataset.name);
    url.searchParams.set("scene", b64urlEncode(JSON.stringify(state.scene)));
    try { await navigator.clipboard.writeText(url.toString()); showMessage("link copied"); }
    catch (e) { prompt("Link to this view:", url.toString()); }
  });
  $("snapshot").addEventListener("click", () => {
    const size = $("still-size").value.trim();
    const q = `format=${$("still-format").value}` + (size ? `&size=${encodeURIComponent(size)}` : "");
    const a = document.createElement("a");
    a.href = `/api/sessions/${state.session.id}/still?${q}`;
    a.download = "";
    document.body.append(a); a.click(); a.remove();
  });
  $("movie-start").addEventListener("click", startMovie);
  window.addEventListener("resize", () => { if (state.cam && Math.hypot(...state.cam.pan) > 0) change(cameraPatch()); else { noteInput(); requestFrame(); } });
  window.addEventListener("pagehide", () => { if (state.session) closeSession(state.session.id); });
}

async function startMovie() {
  const body = {};
  const rot = $("movie-rotate").value.trim(), time = $("movie-time").value.trim(), frames = $("movie-frames").value.trim();
  if (rot) body.rotate = rot;
  if (time) body.time = time;
  if (frames) body.frames = parseInt(frames, 10);
  const res = await api(`/api/sessions/${state.session.id}/movies`, { method: "POST", body: JSON.stringify(body) });
  if (!res.ok) { $("movie-state").textContent = await errorText(res); return; }
  let job = await res.json();
  const prog = $("movie-progress"), cancel = $("movie-cancel"), link = $("movie-result");
  prog.hidden = false; cancel.hidden = false; link.hidden = true;
  cancel.onclick = () => fetch(`/api/jobs/${job.id}`, { method: "DELETE" });
  while (job.state === "running") {
    prog.value = job.progress;
    $("movie-state").textContent = `${job.done} of ${job.frames} frames`;
    await new Promise((r) => setTimeout(r, 500));
    const s = await fetch(`/api/jobs/${job.id}`);
    if (!s.ok) break;
    job = await s.json();
  }
  cancel.hidden = true;
  prog.value = job.progress;
  $("movie-state").textContent = job.state + (job.error ? ": " + job.error : "");
  if (job.state === "done") { link.href = job.result; link.download = ""; link.hidden = false; link.className = "button"; }
}

// ---- Start ------------------------------------------------------------------------
async function start() {
  setupPointer();
  setupButtons();
  const res = await fetch("/api/datasets");
  if (!res.ok) { showMessage(await errorText(res), true); return; }
  const list = (await res.json()).datasets;
  const sel = $("dataset");
  for (const d of list) {
    const o = document.createElement("option");
    o.value = d.name;
    o.textContent = d.name + (d.error ? " (unreadable)" : "");
    o.disabled = !!d.error;
    if (d.error) o.title = d.error;
    sel.append(o);
  }
  const params = new URLSearchParams(location.search);
  let scene = null;
  if (params.get("scene")) {
    try { scene = JSON.parse(b64urlDecode(params.get("scene"))); } catch (e) { showMessage("the link's scene is not readable", true); }
  }
  const wanted = params.get("dataset") || (list.find((d) => !d.error) || {}).name;
  if (wanted) openDataset(wanted, scene);
  else showMessage("no readable datasets under the served folders", true);
}
start();
