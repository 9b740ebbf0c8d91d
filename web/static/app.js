// The polyshade playground: every control writes the page's state; the state is
// written as a scene file by the wasm module and that text is rendered, so the
// exported TOML is exactly what the canvas shows. The state lives in the URL's hash.
import init, { Playground } from "./pkg/polyshade_web.js";

await init();
const pg = new Playground();

const $ = (id) => document.getElementById(id);
const canvas = $("canvas");
const canvasB = $("canvas-b");
const controls = $("controls");

const SHAPES = ["torus", "uv_sphere", "icosphere", "cube", "open_box", "plane_grid"];
const TESSELLATION = {
  uv_sphere: [["slices", 3, 256], ["stacks", 2, 128]],
  torus: [["major segments", 3, 256], ["minor segments", 3, 128]],
  icosphere: [["subdivisions", 0, 6]],
  cube: [["divisions", 1, 64]],
  open_box: [["divisions", 1, 64]],
  plane_grid: [["n", 1, 256]],
};
const DEFAULT_TESSELLATION = { uv_sphere: [48, 24], torus: [48, 24], icosphere: [3, 0], cube: [8, 0], open_box: [8, 0], plane_grid: [32, 0] };
const SHADINGS = [["flat", "flat (face normal at the centroid)"], ["flat_gl", "flat-gl (GL_FLAT, provoking vertex)"], ["gouraud", "Gouraud"], ["phong", "Phong (per pixel)"]];
const SPECULARS = [["blinn", "Blinn-Phong (n·h)^s"], ["phong", "Phong (r·v)^s"]];
const MAX_LIGHTS = 8;

// ---- state and the URL ----------------------------------------------------------

function stateFromHash() {
  const h = location.hash.slice(1);
  if (!h) return null;
  try {
    return JSON.parse(Playground.normalize_state(decodeURIComponent(h)));
  } catch (e) {
    showError(`the link's state cannot be read: ${e.message ?? e}`);
    return null;
  }
}

let state = stateFromHash() ?? JSON.parse(Playground.default_state());
let fileName = null; // the mesh file loaded on this page, if any
if (state.mesh.kind === "file") {
  // a link cannot carry the file's bytes: ask for it, show the shape meanwhile
  showError(`this link shows the mesh file "${state.mesh.file}": open it with the file input`);
  state.mesh.kind = "shape";
}

function writeHash() {
  history.replaceState(null, "", "#" + encodeURIComponent(JSON.stringify(state)));
}

function showError(text) {
  const e = $("error");
  e.textContent = text;
  e.hidden = !text;
}

// ---- rendering ------------------------------------------------------------------

let pending = null; // "draft" or "full"
let restTimer = 0;
let lastFull = null; // {toml, pixels}
let settledWaiters = [];

function sceneToml(s) {
  return pg.scene_toml(JSON.stringify(s));
}

// The state of the split view's right picture.
function stateB() {
  const b = structuredClone(state);
  if (state.split === "shading") b.shading = state.split_b;
  if (state.split === "specular") b.specular = state.split_b;
  return b;
}

function draw(target, s, draft) {
  const [w, h] = s.size;
  const toml = sceneToml(s);
  const [rw, rh, aa] = draft ? [Math.max(1, w >> 1), Math.max(1, h >> 1), 1] : [w, h, 2];
  const pixels = pg.render(toml, rw, rh, aa);
  const image = new ImageData(new Uint8ClampedArray(pixels.buffer, pixels.byteOffset, pixels.length), rw, rh);
  target.width = w;
  target.height = h;
  const ctx = target.getContext("2d");
  if (draft) {
    const small = new OffscreenCanvas(rw, rh);
    small.getContext("2d").putImageData(image, 0, 0);
    ctx.imageSmoothingEnabled = true;
    ctx.drawImage(small, 0, 0, w, h);
  } else {
    ctx.putImageData(image, 0, 0);
  }
  return { toml, pixels };
}

function renderNow(kind) {
  const draft = kind === "draft";
  const t0 = performance.now();
  try {
    const a = draw(canvas, state, draft);
    const split = state.split && state.split !== "none";
    $("figure-b").hidden = !split;
    if (split) draw(canvasB, stateB(), draft);
    const ms = performance.now() - t0;
    const [w, h] = state.size;
    $("frame-time").textContent = draft
      ? `draft ${w >> 1}x${h >> 1}: ${ms.toFixed(1)} ms`
      : `${w}x${h}, 2x2 samples: ${ms.toFixed(1)} ms${split ? " (both pictures)" : ""}`;
    $("caption-a").textContent = split ? captionOf(state) : "";
    $("caption-b").textContent = split ? captionOf(stateB()) : "";
    if (!draft) {
      lastFull = a;
      showCommand();
    }
  } catch (e) {
    showError(e.message ?? String(e));
  }
}

function captionOf(s) {
  const sh = SHADINGS.find((x) => x[0] === s.shading)?.[1] ?? s.shading;
  const sp = SPECULARS.find((x) => x[0] === s.specular)?.[1] ?? s.specular;
  return `${sh}, ${sp}`;
}

// Coalesces changes: a draft (half size, no supersampling) while the input moves,
// the full picture once it rests.
function schedule(kind = "full") {
  writeHash();
  if (pending !== "full") pending = kind;
  clearTimeout(restTimer);
  requestAnimationFrame(() => {
    if (!pending) return;
    const k = pending;
    pending = null;
    renderNow(k);
    if (k === "draft") {
      restTimer = setTimeout(() => schedule("full"), 180);
    } else {
      const w = settledWaiters;
      settledWaiters = [];
      w.forEach((f) => f());
    }
  });
}

// ---- controls -------------------------------------------------------------------

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === "class") e.className = v;
    else if (k in e && typeof v !== "string") e[k] = v;
    else e.setAttribute(k, v);
  }
  e.append(...children);
  return e;
}

function row(label, ...inputs) {
  return el("div", { class: "row" }, el("label", {}, label), ...inputs);
}

function select(id, options, get, set) {
  const s = el("select", { id });
  for (const [v, text] of options) s.append(el("option", { value: v }, text));
  s.value = get();
  s.addEventListener("change", () => { set(s.value); schedule(); });
  return s;
}

function check(id, get, set) {
  const c = el("input", { type: "checkbox", id });
  c.checked = get();
  c.addEventListener("change", () => { set(c.checked); schedule(); });
  return c;
}

function range(id, min, max, step, get, set) {
  const r = el("input", { type: "range", id, min: String(min), max: String(max), step: String(step) });
  const out = el("output", {}, "");
  r.value = String(get());
  out.textContent = r.value;
  r.addEventListener("input", () => { set(Number(r.value)); out.textContent = r.value; schedule("draft"); });
  r.addEventListener("change", () => schedule());
  return [r, out];
}

function number(id, step, get, set) {
  const n = el("input", { type: "number", id, step: String(step) });
  n.value = String(get());
  n.addEventListener("change", () => { const v = Number(n.value); if (Number.isFinite(v)) { set(v); schedule(); } });
  return n;
}

const hex = (c) => "#" + c.map((v) => Math.round(Math.min(1, Math.max(0, v)) * 255).toString(16).padStart(2, "0")).join("");
const unhex = (h) => [1, 3, 5].map((i) => parseInt(h.slice(i, i + 2), 16) / 255);

function color(id, get, set) {
  const c = el("input", { type: "color", id });
  c.value = hex(get());
  c.addEventListener("input", () => { set(unhex(c.value)); schedule("draft"); });
  c.addEventListener("change", () => schedule());
  return c;
}

function vec3(id, step, get, set) {
  return [0, 1, 2].map((k) => number(`${id}-${k}`, step, () => get()[k], (v) => { const a = get().slice(); a[k] = v; set(a); }));
}

function buildControls() {
  controls.replaceChildren();
  const fs = (title, ...rows) => el("fieldset", {}, el("legend", {}, title), ...rows);

  // what is drawn
  const meshOptions = SHAPES.map((s) => [s, s]);
  meshOptions.push(["builtin", "the built-in scene"]);
  if (fileName) meshOptions.push(["file", `file: ${fileName}`]);
  const meshValue = state.mesh.kind === "shape" ? state.mesh.shape : state.mesh.kind;
  const meshRows = [
    row("mesh", select("mesh", meshOptions, () => meshValue, (v) => {
      if (v === "builtin") {
        state = JSON.parse(Playground.builtin_state(JSON.stringify(state)));
      } else if (v === "file") {
        state.mesh.kind = "file";
        state.mesh.file = fileName;
      } else {
        state.mesh.kind = "shape";
        state.mesh.shape = v;
        state.mesh.tessellation = DEFAULT_TESSELLATION[v].slice();
      }
      buildControls();
    })),
    row("open a file", el("input", { type: "file", id: "file", accept: ".obj,.ply,.stl,.gltf,.glb" })),
  ];
  if (state.mesh.kind === "shape") {
    TESSELLATION[state.mesh.shape].forEach(([label, min, max], i) => {
      meshRows.push(row(label, ...range(`tess-${i}`, min, max, 1, () => state.mesh.tessellation[i], (v) => { state.mesh.tessellation[i] = v; })));
    });
    if (["uv_sphere", "torus", "icosphere"].includes(state.mesh.shape)) {
      meshRows.push(row("faceted", check("faceted", () => state.mesh.faceted, (v) => { state.mesh.faceted = v; })));
    }
  } else {
    meshRows.push(row("own materials", check("scene-materials", () => state.scene_materials, (v) => { state.scene_materials = v; })));
  }
  controls.append(fs("Mesh", ...meshRows));

  controls.append(fs("Shading",
    row("shading", select("shading", SHADINGS, () => state.shading, (v) => { state.shading = v; })),
    row("specular", select("specular", SPECULARS, () => state.specular, (v) => { state.specular = v; })),
    row("terms", ...["emission", "ambient", "diffuse", "specular"].flatMap((t) => [
      check(`term-${t}`, () => state.terms[t], (v) => { state.terms[t] = v; }), el("span", {}, t)])),
    row("split view", select("split", [["none", "off"], ["shading", "shading"], ["specular", "specular model"]], () => state.split ?? "none", (v) => {
      state.split = v;
      state.split_b = v === "shading" ? (state.shading === "gouraud" ? "phong" : "gouraud") : (state.specular === "blinn" ? "phong" : "blinn");
      buildControls();
    })),
  ));
  if (state.split === "shading" || state.split === "specular") {
    const opts = state.split === "shading" ? SHADINGS : SPECULARS;
    controls.lastChild.append(row("right side", select("split-b", opts, () => state.split_b, (v) => { state.split_b = v; })));
  }

  const m = state.material;
  const presetNames = Playground.preset_names();
  controls.append(fs("Material (glMaterial)",
    row("preset", select("preset", [["", "(custom)"], ...presetNames.map((n) => [n, n])], () => m.preset, (v) => {
      const p = v && Playground.preset(v);
      if (p) state.material = JSON.parse(p);
      else state.material.preset = "";
      buildControls();
    })),
    ...["ambient", "diffuse", "specular", "emission"].map((k) =>
      row(k, color(`material-${k}`, () => m[k], (v) => { m[k] = v; m.preset = ""; }))),
    row("shininess", ...range("shininess", 0, 128, 0.5, () => m.shininess, (v) => { m.shininess = v; m.preset = ""; })),
  ));

  const lm = state.light_model;
  controls.append(fs("Light model (glLightModel)",
    row("global ambient", color("lm-ambient", () => lm.ambient, (v) => { lm.ambient = v; })),
    row("local viewer", check("local-viewer", () => lm.local_viewer, (v) => { lm.local_viewer = v; })),
    row("two-sided", check("two-side", () => lm.two_side, (v) => { lm.two_side = v; })),
    row("separate specular", check("separate-specular", () => lm.separate_specular, (v) => { lm.separate_specular = v; })),
    row("background", color("background", () => state.background, (v) => { state.background = v; })),
  ));

  const lights = fs("Lights (glLight)");
  state.lights.forEach((l, i) => lights.append(lightControls(l, i)));
  if (state.lights.length < MAX_LIGHTS) {
    const add = el("button", { id: "add-light" }, "add a light");
    add.addEventListener("click", () => {
      state.lights.push({ ...structuredClone(state.lights[0] ?? {}), enabled: true, kind: "point", space: "sphere", position: [0, 2, 2], diffuse: [0.5, 0.5, 0.5], specular: [0.5, 0.5, 0.5], ambient: [0, 0, 0], attenuation: [1, 0, 0], spot_direction: [0, -1, -1], spot_cutoff: 30, spot_exponent: 10 });
      buildControls();
      schedule();
    });
    lights.append(add);
  }
  controls.append(lights);

  controls.append(fs("Camera",
    row("azimuth", ...range("azimuth", 0, 360, 1, () => state.camera.azimuth, (v) => { state.camera.azimuth = v; })),
    row("elevation", ...range("elevation", -89, 89, 1, () => state.camera.elevation, (v) => { state.camera.elevation = v; })),
    row("zoom", ...range("zoom", 0.2, 4, 0.01, () => state.camera.zoom, (v) => { state.camera.zoom = v; })),
    row("field of view", ...range("fovy", 5, 120, 1, () => state.camera.fovy, (v) => { state.camera.fovy = v; })),
    row("size", number("width", 1, () => state.size[0], (v) => { state.size[0] = Math.round(Math.min(2048, Math.max(16, v))); }),
      number("height", 1, () => state.size[1], (v) => { state.size[1] = Math.round(Math.min(2048, Math.max(16, v))); })),
    row("", (() => { const b = el("button", { id: "reset" }, "reset everything"); b.addEventListener("click", () => { state = JSON.parse(Playground.default_state()); buildControls(); schedule(); }); return b; })()),
  ));

  $("file").addEventListener("change", (e) => { if (e.target.files[0]) loadFile(e.target.files[0]); });
}

function lightControls(l, i) {
  const p = `light${i}`;
  const box = el("div", { class: "light" });
  const remove = el("button", { id: `${p}-remove` }, "remove");
  remove.addEventListener("click", () => { state.lights.splice(i, 1); buildControls(); schedule(); });
  box.append(el("h4", {}, check(`${p}-enabled`, () => l.enabled, (v) => { l.enabled = v; }), `GL_LIGHT${i}`, remove));
  box.append(row("kind", select(`${p}-kind`, [["directional", "directional"], ["point", "point"], ["spot", "spot"]], () => l.kind, (v) => { l.kind = v; buildControls(); }),
    select(`${p}-space`, [["eye", "eye space"], ["sphere", "bounding radii"], ["world", "world"]], () => l.space, (v) => { l.space = v; })));
  box.append(row(l.kind === "directional" ? "direction" : "position", ...vec3(`${p}-position`, 0.1, () => l.position, (v) => { l.position = v; })));
  box.append(row("colors", el("span", {}, "amb"), color(`${p}-ambient`, () => l.ambient, (v) => { l.ambient = v; }),
    el("span", {}, "diff"), color(`${p}-diffuse`, () => l.diffuse, (v) => { l.diffuse = v; }),
    el("span", {}, "spec"), color(`${p}-specular`, () => l.specular, (v) => { l.specular = v; })));
  if (l.kind !== "directional") {
    box.append(row("attenuation", ...vec3(`${p}-att`, 0.01, () => l.attenuation, (v) => { l.attenuation = v; })));
  }
  if (l.kind === "spot") {
    box.append(row("spot direction", ...vec3(`${p}-spotdir`, 0.1, () => l.spot_direction, (v) => { l.spot_direction = v; })));
    box.append(row("cutoff", ...range(`${p}-cutoff`, 0, 90, 0.5, () => l.spot_cutoff, (v) => { l.spot_cutoff = v; })));
    box.append(row("exponent", ...range(`${p}-exponent`, 0, 128, 0.5, () => l.spot_exponent, (v) => { l.spot_exponent = v; })));
  }
  return box;
}

// ---- mesh files -----------------------------------------------------------------

async function loadFile(file) {
  const bytes = new Uint8Array(await file.arrayBuffer());
  try {
    const info = JSON.parse(pg.load_mesh(file.name, bytes));
    fileName = file.name;
    state.mesh.kind = "file";
    state.mesh.file = file.name;
    state.scene_materials = info.materials;
    $("mesh-info").textContent = info.summary;
    showError(info.warnings.join("\n"));
    buildControls();
    schedule();
  } catch (e) {
    // the loader's words; the picture and the mesh stay as they were
    showError(e.message ?? String(e));
  }
}

for (const target of [canvas, canvasB]) {
  target.addEventListener("dragover", (e) => { e.preventDefault(); target.classList.add("drop"); });
  target.addEventListener("dragleave", () => target.classList.remove("drop"));
  target.addEventListener("drop", (e) => {
    e.preventDefault();
    target.classList.remove("drop");
    if (e.dataTransfer.files[0]) loadFile(e.dataTransfer.files[0]);
  });
}

// ---- the camera by mouse --------------------------------------------------------

let dragFrom = null;
for (const target of [canvas, canvasB]) {
  target.addEventListener("pointerdown", (e) => {
    dragFrom = [e.clientX, e.clientY];
    target.setPointerCapture(e.pointerId);
    target.classList.add("dragging");
  });
  target.addEventListener("pointermove", (e) => {
    if (!dragFrom) return;
    const [dx, dy] = [e.clientX - dragFrom[0], e.clientY - dragFrom[1]];
    dragFrom = [e.clientX, e.clientY];
    state.camera.azimuth = (((state.camera.azimuth - dx * 0.5) % 360) + 360) % 360;
    state.camera.elevation = Math.max(-89, Math.min(89, state.camera.elevation + dy * 0.5));
    schedule("draft");
  });
  const end = () => {
    if (!dragFrom) return;
    dragFrom = null;
    target.classList.remove("dragging");
    buildControls();
    schedule();
  };
  target.addEventListener("pointerup", end);
  target.addEventListener("pointercancel", end);
  target.addEventListener("wheel", (e) => {
    e.preventDefault();
    state.camera.zoom = Math.max(0.2, Math.min(4, state.camera.zoom * Math.exp(e.deltaY * 0.001)));
    schedule("draft");
  }, { passive: false });
}

// ---- export ---------------------------------------------------------------------

function download(name, blob) {
  const a = el("a", { href: URL.createObjectURL(blob), download: name });
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

function showText(text) {
  const t = $("export-text");
  t.value = text;
  t.hidden = false;
}

function showCommand() {
  $("command").textContent = "polyshade render scene.toml -o scene.png";
}

$("export-png").addEventListener("click", () => canvas.toBlob((b) => download("polyshade.png", b), "image/png"));
$("export-toml").addEventListener("click", () => {
  const text = sceneToml(state);
  showText(text);
  download("scene.toml", new Blob([text], { type: "application/toml" }));
});
$("export-gl").addEventListener("click", () => {
  try {
    const text = pg.gl_calls(sceneToml(state));
    showText(text);
    download("polyshade-gl.c", new Blob([text], { type: "text/x-c" }));
  } catch (e) {
    showError(e.message ?? String(e));
  }
});
$("copy-link").addEventListener("click", async () => {
  writeHash();
  try { await navigator.clipboard.writeText(location.href); } catch { showText(location.href); }
});

window.addEventListener("hashchange", () => {
  const s = stateFromHash();
  if (s && JSON.stringify(s) !== JSON.stringify(state)) {
    state = s;
    if (state.mesh.kind === "file" && state.mesh.file !== fileName) state.mesh.kind = "shape";
    buildControls();
    schedule();
  }
});

// ---- for the browser test and the benchmark ---------------------------------------

window.polyshade = {
  // resolves once the full picture of the current state is on the canvas
  settled: () => new Promise((resolve) => {
    if (!pending && lastFull) resolve();
    else settledWaiters.push(resolve);
  }),
  state: () => structuredClone(state),
  toml: () => sceneToml(state),
  error: () => ($("error").hidden ? "" : $("error").textContent),
  // times `frames` full renders of the current state (ms each)
  time: (frames, aa = 1) => {
    const toml = sceneToml(state);
    const [w, h] = state.size;
    const times = [];
    for (let i = 0; i < frames; i++) {
      const t0 = performance.now();
      pg.render(toml, w, h, aa);
      times.push(performance.now() - t0);
    }
    return times;
  },
};

buildControls();
schedule();
