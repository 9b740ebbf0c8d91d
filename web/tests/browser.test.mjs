// The playground's browser test: Debian's chromium, headless, driven by
// playwright-core, on the page scripts/build-web.sh built into target/web. Each
// check compares the canvas with `target/release/polyshade render` of the scene
// file the page exports, byte for byte (RGBA). Run by .ci/run after both builds:
//   node web/tests/browser.test.mjs
// Writes the page's screenshot to target/web-test/page.png.
import { chromium } from "playwright-core";
import { PNG } from "pngjs";
import { execFileSync } from "node:child_process";
import fs from "node:fs";
import http from "node:http";
import os from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), "../..");
const site = path.join(root, "target/web");
const polyshade = path.join(root, "target/release/polyshade");
const outDir = path.join(root, "target/web-test");
const chromiumPath = process.env.CHROMIUM ?? "/usr/bin/chromium";
fs.mkdirSync(outDir, { recursive: true });
const work = fs.mkdtempSync(path.join(os.tmpdir(), "polyshade-web-"));

for (const need of [path.join(site, "index.html"), polyshade, chromiumPath]) {
  if (!fs.existsSync(need)) {
    console.error(`browser test: ${need} is missing (scripts/build-web.sh, cargo build --release, apt-get install chromium)`);
    process.exit(1);
  }
}

// ---- a static server on the loopback ----
const types = { ".html": "text/html", ".js": "text/javascript", ".css": "text/css", ".wasm": "application/wasm" };
const server = http.createServer((req, res) => {
  const url = new URL(req.url, "http://localhost");
  const file = path.join(site, path.normalize(decodeURIComponent(url.pathname)).replace(/^(\.\.[/\\])+/, ""));
  const target = file.endsWith(path.sep) ? path.join(file, "index.html") : file;
  fs.readFile(target, (err, data) => {
    if (err) { res.writeHead(404); res.end(); return; }
    res.writeHead(200, { "content-type": types[path.extname(target)] ?? "application/octet-stream" });
    res.end(data);
  });
});
await new Promise((r) => server.listen(0, "127.0.0.1", r));
const base = `http://127.0.0.1:${server.address().port}/`;

const browser = await chromium.launch({ executablePath: chromiumPath, args: ["--no-sandbox"] });
let passed = 0;
let failed = 0;

async function check(name, f) {
  try {
    await f();
    passed++;
    console.log(`ok - ${name}`);
  } catch (e) {
    failed++;
    console.log(`FAIL - ${name}\n  ${String(e.stack ?? e).split("\n").join("\n  ")}`);
  }
}

function assert(cond, message) {
  if (!cond) throw new Error(message);
}

async function openPage(url) {
  const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
  const errors = [];
  page.on("pageerror", (e) => errors.push(String(e)));
  await page.goto(url);
  await page.waitForFunction(() => window.polyshade !== undefined, null, { timeout: 60000 });
  await settle(page);
  page.errors = errors;
  return page;
}

const settle = (page) => page.evaluate(() => window.polyshade.settled());

async function canvasPixels(page) {
  const b64 = await page.evaluate(() => {
    const c = document.getElementById("canvas");
    const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
    let s = "";
    for (let i = 0; i < d.length; i += 0x8000) s += String.fromCharCode(...d.subarray(i, i + 0x8000));
    return [c.width, c.height, btoa(s)];
  });
  return { width: b64[0], height: b64[1], data: Buffer.from(b64[2], "base64") };
}

// `polyshade render` of the page's exported scene file, decoded to RGBA.
function nativeRender(toml, name) {
  const scene = path.join(work, `${name}.toml`);
  const png = path.join(work, `${name}.png`);
  fs.writeFileSync(scene, toml);
  execFileSync(polyshade, ["render", scene, "-o", png], { stdio: ["ignore", "ignore", "pipe"] });
  const img = PNG.sync.read(fs.readFileSync(png));
  return { width: img.width, height: img.height, data: img.data };
}

function assertSame(canvas, native, name) {
  assert(canvas.width === native.width && canvas.height === native.height,
    `${name}: canvas ${canvas.width}x${canvas.height}, native ${native.width}x${native.height}`);
  if (!canvas.data.equals(native.data)) {
    let differ = 0;
    let worst = 0;
    for (let i = 0; i < canvas.data.length; i++) {
      const d = Math.abs(canvas.data[i] - native.data[i]);
      if (d) { differ++; worst = Math.max(worst, d); }
    }
    const save = (img, suffix) => {
      const png = new PNG({ width: img.width, height: img.height });
      img.data.copy(png.data);
      fs.writeFileSync(path.join(outDir, `${name}-${suffix}.png`), PNG.sync.write(png));
    };
    save(canvas, "canvas");
    save(native, "native");
    throw new Error(`${name}: ${differ} bytes differ (largest ${worst}); see target/web-test/${name}-*.png`);
  }
}

function covered(img) {
  const bg = img.data.subarray(0, 4);
  let n = 0;
  for (let i = 0; i < img.data.length; i += 4) if (!img.data.subarray(i, i + 4).equals(bg)) n++;
  return n;
}

// a small OBJ: an octahedron, written here (no mesh files in the repository)
const OCTAHEDRON = "v 1 0 0\nv -1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nv 0 0 -1\n" +
  "f 1 3 5\nf 3 2 5\nf 2 4 5\nf 4 1 5\nf 3 1 6\nf 2 3 6\nf 4 2 6\nf 1 4 6\n";
const BAD_OBJ = "v 0 0 0\nv 1 0 0\nf 1 2 9\n";

const page = await openPage(base);
let afterShininess = null;
let shininessUrl = null;

await check("the default canvas is polyshade render of the exported scene file", async () => {
  const canvas = await canvasPixels(page);
  assert(covered(canvas) > 1000, "the default picture is empty");
  assertSame(canvas, nativeRender(await page.evaluate(() => window.polyshade.toml()), "default"), "default");
});

await check("the shininess slider and Gouraud shading give the native render of the new state", async () => {
  const before = await canvasPixels(page);
  await page.$eval("#shininess", (r) => {
    r.value = "77.5";
    r.dispatchEvent(new Event("input"));
    r.dispatchEvent(new Event("change"));
  });
  await page.selectOption("#shading", "gouraud");
  await settle(page);
  const state = await page.evaluate(() => window.polyshade.state());
  assert(state.material.shininess === 77.5 && state.shading === "gouraud", JSON.stringify(state.material));
  const toml = await page.evaluate(() => window.polyshade.toml());
  assert(toml.includes("shininess = 77.5") && toml.includes('shading = "gouraud"'), toml);
  afterShininess = await canvasPixels(page);
  assert(!afterShininess.data.equals(before.data), "the canvas did not change");
  assertSame(afterShininess, nativeRender(toml, "gouraud"), "gouraud");
  shininessUrl = page.url();
});

await check("a URL with the state in its hash reproduces the canvas", async () => {
  assert(shininessUrl && shininessUrl.includes("#"), `no state in the URL: ${shininessUrl}`);
  const other = await openPage(shininessUrl);
  const canvas = await canvasPixels(other);
  assert(afterShininess && canvas.data.equals(afterShininess.data), "the linked page's canvas differs");
  assert(other.errors.length === 0, other.errors.join("\n"));
  await other.close();
});

await check("an OBJ through the file input renders it, as polyshade render does", async () => {
  const file = path.join(work, "octahedron.obj");
  fs.writeFileSync(file, OCTAHEDRON);
  const before = await canvasPixels(page);
  await page.setInputFiles("#file", file);
  await page.waitForFunction(() => window.polyshade.state().mesh.kind === "file");
  await settle(page);
  const canvas = await canvasPixels(page);
  assert(!canvas.data.equals(before.data), "the canvas did not change");
  assert(covered(canvas) > 1000, "the octahedron is not drawn");
  const toml = await page.evaluate(() => window.polyshade.toml());
  assert(toml.includes('mesh = "octahedron.obj"'), toml);
  // the scene file names the mesh by its name: it lies beside it in `work`
  assertSame(canvas, nativeRender(toml, "octahedron"), "octahedron");
});

await check("a malformed file shows the loader's error and keeps the picture", async () => {
  const file = path.join(work, "broken.obj");
  fs.writeFileSync(file, BAD_OBJ);
  const before = await canvasPixels(page);
  await page.setInputFiles("#file", file);
  await page.waitForFunction(() => window.polyshade.error() !== "");
  const shown = await page.evaluate(() => window.polyshade.error());
  // the command line's words for the same file
  let cli = "";
  try {
    execFileSync(polyshade, ["render", file, "-o", path.join(work, "broken.png")], { cwd: work, stdio: ["ignore", "ignore", "pipe"] });
  } catch (e) {
    cli = e.stderr.toString();
  }
  const message = shown.replace(/^broken\.obj/, "");
  assert(shown.startsWith("broken.obj:") && cli.includes(message), `page: ${shown}\ncli: ${cli}`);
  await settle(page);
  const after = await canvasPixels(page);
  assert(after.data.equals(before.data), "the picture changed");
  await page.screenshot({ path: path.join(outDir, "error.png") });
});

await check("the page's screenshot", async () => {
  const fresh = await openPage(base);
  await fresh.screenshot({ path: path.join(outDir, "page.png"), fullPage: false });
  assert(fresh.errors.length === 0, fresh.errors.join("\n"));
  await fresh.close();
});

await browser.close();
server.close();
fs.rmSync(work, { recursive: true, force: true });
console.log(`browser: ${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
