// Times the playground in headless chromium: a mesh file through the file input,
// a 640x480 Phong frame rendered N times (1 and 2x2 samples), and the .wasm's size.
//   node web/tests/bench.mjs MESH [FRAMES]
// (scripts/build-web.sh first). Prints the median and the range; never a test.
import { chromium } from "playwright-core";
import fs from "node:fs";
import http from "node:http";
import path from "node:path";
import { fileURLToPath } from "node:url";

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), "../..");
const site = path.join(root, "target/web");
const [mesh, framesArg] = process.argv.slice(2);
if (!mesh) {
  console.error("usage: node web/tests/bench.mjs MESH [FRAMES]");
  process.exit(2);
}
const frames = Number(framesArg ?? 10);
const types = { ".html": "text/html", ".js": "text/javascript", ".css": "text/css", ".wasm": "application/wasm" };
const server = http.createServer((req, res) => {
  const p = new URL(req.url, "http://localhost").pathname;
  const file = path.join(site, p === "/" ? "index.html" : path.normalize(p));
  fs.readFile(file, (err, data) => {
    if (err) { res.writeHead(404); res.end(); return; }
    res.writeHead(200, { "content-type": types[path.extname(file)] ?? "application/octet-stream" });
    res.end(data);
  });
});
await new Promise((r) => server.listen(0, "127.0.0.1", r));
const browser = await chromium.launch({ executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium", args: ["--no-sandbox"] });
const page = await browser.newPage();
await page.goto(`http://127.0.0.1:${server.address().port}/`);
await page.waitForFunction(() => window.polyshade !== undefined);
await page.evaluate(() => window.polyshade.settled());
const t0 = Date.now();
await page.setInputFiles("#file", mesh);
await page.waitForFunction(() => window.polyshade.state().mesh.kind === "file" || window.polyshade.error() !== "", null, { timeout: 120000 });
const loadMs = Date.now() - t0;
await page.selectOption("#shading", "phong");
await page.evaluate(() => window.polyshade.settled());
const info = await page.evaluate(() => document.getElementById("mesh-info").textContent);
const median = (t) => t.slice().sort((a, b) => a - b)[t.length >> 1];
const wasm = fs.statSync(path.join(site, "pkg/polyshade_web_bg.wasm")).size;
console.log(`${info} (loaded and normals in ${loadMs} ms)`);
for (const aa of [1, 2]) {
  const t = await page.evaluate(([n, aa]) => window.polyshade.time(n, aa), [frames, aa]);
  console.log(`640x480 phong, ${aa}x${aa} samples: median ${median(t).toFixed(1)} ms, ${Math.min(...t).toFixed(1)}..${Math.max(...t).toFixed(1)} ms over ${frames} frames`);
}
console.log(`wasm: ${wasm} bytes`);
await browser.close();
server.close();
