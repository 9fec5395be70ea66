// Browser end-to-end test of web/dist/ in headless Debian Chromium (playwright-core; no browser is downloaded).
// Invariants it pins: the page loads from a local server and draws its first frame; the canvas shows the robot
// (a loose comparison with golden.png); the URL fragment sets the scenario and gains and reports bad keys; a gain
// slider dragged with the real mouse changes the gain in the simulation and in the fragment; "Export CSV" and
// "Screenshot PNG" download the plotted window (trajectory.csv's columns) and the window's pixels; a scenario
// uploaded through the file chooser replaces the run, and a broken one is reported by file and line while the run
// goes on; `#robot=panda` loads the Panda from the page's own files (its slider drags its gain), every other robot
// the build carries opens through the fragment (screenshots in e2e/out/, README's) and a robot
// folder uploaded with "Load robot folder…", a Menagerie folder as a .zip uploaded with "Load robot .zip/files…" and
// a folder's files dropped together by name only each open under a generated playground with their meshes, a
// broken .zip dropped says why; the view's K_x and Λ switches draw those ellipsoids at both hands (values published,
// the view changes; e2e/out/ellipsoids.png); the .wasm is at most 6.3 MB; no
// console error; no request leaves the page's origin. It also reports the first-frame time and, with ?bench, wasm steps/s.
//
//   node web/e2e/run.mjs            (web/e2e.sh builds web/dist first)
//   UPDATE_GOLDEN=1 node ...        rewrites golden.png from this run
// Environment: CHROMIUM (browser binary), E2E_DIST (folder served), NATIVE_STEPS_PER_S (native `impedance-lab
// bench` figure: the wasm/native ratio is reported, and enforced with E2E_REQUIRE_BENCH_RATIO=1),
// E2E_FIRST_FRAME_LIMIT_MS (default 10000; the 3 s target is reported), E2E_DEBUG=1 (logs each click and saves
// the page as it was, e2e/out/click-*.png).

import { chromium } from "playwright-core";
import http from "node:http";
import fs from "node:fs";
import path from "node:path";
import os from "node:os";
import { execFileSync } from "node:child_process";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const dist = path.resolve(process.env.E2E_DIST ?? path.join(here, "..", "dist"));
// one golden per build kind: the real meshes, or the collision primitives of a build without them
const goldenFor = (withMeshes) => path.join(here, withMeshes ? "golden.png" : "golden-primitives.png");
const outDir = path.join(here, "out");
// The issue's target is a first frame within 3 s; on a shared 2-core machine it varies by a second (SwiftShader
// renders on the same cores), so the target is reported and only a clearly broken start (the limit) fails.
const firstFrameTargetMs = 3000;
const firstFrameLimitMs = Number(process.env.E2E_FIRST_FRAME_LIMIT_MS ?? 10000);
// Golden tolerance: mean absolute difference of the 3-D view's 80×50-cell box-filtered images, per RGB channel,
// in 0–255 levels. The picture is not bit-exact between runs: the arms move on their circle in real time (the
// screenshot's sim time varies by a frame or more), SwiftShader's MSAA may differ slightly between Chromium
// versions; measured 1–2 between runs here. Primitives instead of meshes measured ~6, a missing robot or a
// black view far more.
const goldenTolerance = 3.0;
const viewport = { width: 1280, height: 800 };

const failures = [];
const check = (ok, what) => {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}`);
  if (!ok) failures.push(what);
};

// ---- a static server on 127.0.0.1 for dist/ -------------------------------------------------------------------
const types = {
  ".html": "text/html; charset=utf-8",
  ".js": "text/javascript; charset=utf-8",
  ".wasm": "application/wasm",
  ".png": "image/png",
  ".STL": "application/octet-stream",
  ".sha256": "text/plain; charset=utf-8",
};
const server = http.createServer((req, res) => {
  const url = new URL(req.url, "http://127.0.0.1");
  const rel = decodeURIComponent(url.pathname).replace(/^\/+/, "") || "index.html";
  const file = path.resolve(dist, rel);
  if (!file.startsWith(dist + path.sep) || !fs.existsSync(file) || !fs.statSync(file).isFile()) {
    res.writeHead(404).end("not found");
    return;
  }
  res.writeHead(200, { "content-type": types[path.extname(file)] ?? "application/octet-stream" });
  fs.createReadStream(file).pipe(res);
});
await new Promise((resolve) => server.listen(0, "127.0.0.1", resolve));
const origin = `http://127.0.0.1:${server.address().port}`;
console.log(`serving ${dist} at ${origin}`);

const executablePath =
  process.env.CHROMIUM ??
  ["/usr/lib/chromium/chromium", "/usr/bin/chromium"].find((p) => fs.existsSync(p)) ??
  "/usr/bin/chromium";
const browser = await chromium.launch({
  executablePath,
  headless: true,
  args: [
    "--no-sandbox",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-default-apps",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--ignore-gpu-blocklist",
  ],
});

/** A page on `url` with the console, page errors and every request recorded. */
async function open(url) {
  const context = await browser.newContext({ viewport, deviceScaleFactor: 1 });
  const page = await context.newPage();
  const log = { errors: [], console: [], foreign: [] };
  page.on("console", (m) => {
    log.console.push(`${m.type()}: ${m.text()}`);
    if (m.type() === "error") log.errors.push(m.text());
  });
  page.on("pageerror", (e) => log.errors.push(`page error: ${e.message}`));
  page.on("request", (r) => {
    const u = r.url();
    if (!u.startsWith(origin + "/") && !u.startsWith("data:") && !u.startsWith("blob:")) log.foreign.push(u);
  });
  await page.goto(origin + url, { waitUntil: "load" });
  return { context, page, log };
}

const repo = path.resolve(here, "..", "..");

/**
 * Scrolls the side panel until `find(state)` is a visible widget that stays where it is over two frames (egui
 * animates a wheel scroll, and the page draws a few frames per second here: a widget read mid-scroll has moved
 * by the time it is clicked). Returns [state, widget], or throws naming `what` and `shown(state)`. The side panel
 * is taller than the 800-px page (its top holds the scenario and robot buttons, its end the arms' sliders and
 * Export CSV); egui paints no widget outside the panel's clip, so one not listed is looked for up, then down.
 */
async function onScreen(page, find, what, shown) {
  let last;
  let ups = 0;
  for (let i = 0; i < 60; i++) {
    const state = await lab(page);
    const w = find(state);
    if (w?.visible) {
      if (last && state.frame >= last.frame + 2 && JSON.stringify(last.w) === JSON.stringify(w)) return [state, w];
      if (!last || JSON.stringify(last.w) !== JSON.stringify(w)) last = { w, frame: state.frame };
      await page.waitForTimeout(100);
      continue;
    }
    last = undefined;
    const dy = w ? (w.y * state.cssPerPoint < 400 ? -200 : 200) : ups++ < 3 ? -200 : 200;
    await page.mouse.move(150, 400);
    await page.mouse.wheel(0, dy);
    await waitLab(page, (s) => s.frame >= state.frame + 3, "three frames", 20000);
  }
  throw new Error(`${what} never came on screen: ${JSON.stringify(shown(await lab(page)))}`);
}

/** Clicks one of the app's published buttons once it is on screen ([`onScreen`]). */
async function clickButton(page, label) {
  const [state, b] = await onScreen(page, (s) => s.buttons?.[label], `the "${label}" button`, (s) => s.buttons);
  await clickAt(page, state, b, label);
}

/**
 * Clicks a button (scrolled on screen first, so the wait counts from the click) and returns the page event it
 * causes: a file chooser, a download.
 */
async function clickFor(page, label, event) {
  for (let attempt = 1; ; attempt++) {
    const [state, b] = await onScreen(page, (s) => s.buttons?.[label], `the "${label}" button`, (s) => s.buttons);
    const awaited = page.waitForEvent(event, { timeout: 10000 });
    await clickAt(page, state, b, label);
    try {
      return await awaited;
    } catch (e) {
      // a click egui did not take (seen after an earlier file chooser, at ~1 frame/s): again, up to 8 times (each click a new user activation; the browser opens a chooser only within one)
      if (attempt >= 8) throw e;
      console.log(`note: no ${event} within 10 s of clicking "${label}" (try ${attempt}): clicking again`);
    }
  }
}
const fileChooser = (page, label) => clickFor(page, label, "filechooser");

/** Clicks the centre of a published button `b` (points → CSS pixels); E2E_DEBUG=1 saves what was on screen. */
async function clickAt(page, state, b, label) {
  if (process.env.E2E_DEBUG) {
    console.log("click", label, JSON.stringify(b), state.cssPerPoint);
    fs.writeFileSync(path.join(outDir, `click-${label.replace(/[^a-z]/gi, "_")}.png`), await page.screenshot());
  }
  await page.mouse.click(b.x * state.cssPerPoint, b.y * state.cssPerPoint);
}

/** A gain slider of the side panel, scrolled on screen: [state, slider], or [undefined, undefined, why]. */
const sliderOnScreen = (page, label) =>
  onScreen(
    page,
    (s) => (s.sliders ?? []).find((w) => w.label === label),
    `the "${label}" slider`,
    (s) => (s.sliders ?? []).map((w) => w.label),
  ).catch((e) => [undefined, undefined, e.message]);

const lab = (page) => page.evaluate(() => window.__impedanceLab ?? null);
async function waitLab(page, predicate, what, timeoutMs = 30000) {
  const t0 = Date.now();
  for (;;) {
    const state = await lab(page);
    if (state && predicate(state)) return state;
    if (Date.now() - t0 > timeoutMs) throw new Error(`timed out waiting for ${what}: ${JSON.stringify(state)}`);
    await page.waitForTimeout(100);
  }
}

/** Mean absolute RGB difference (0–255) of two PNGs box-filtered to 80×50, computed in a blank page. */
async function compare(pngA, pngB, rect) {
  const context = await browser.newContext();
  const page = await context.newPage();
  const result = await page.evaluate(
    async ([a, b, r]) => {
      const load = async (b64) => {
        const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
        const bitmap = await createImageBitmap(new Blob([bytes], { type: "image/png" }));
        if (bitmap.width < r.x + r.w || bitmap.height < r.y + r.h) return { w: bitmap.width, h: bitmap.height, cells: [] };
        const [w, h] = [r.w, r.h];
        const full = new OffscreenCanvas(bitmap.width, bitmap.height).getContext("2d");
        full.drawImage(bitmap, 0, 0);
        const px = full.getImageData(r.x, r.y, w, h).data;
        const [cw, ch] = [80, 50];
        const cells = new Float64Array(cw * ch * 3);
        const counts = new Float64Array(cw * ch);
        for (let y = 0; y < h; y++) {
          for (let x = 0; x < w; x++) {
            const c = Math.floor((y * ch) / h) * cw + Math.floor((x * cw) / w);
            const i = (y * w + x) * 4;
            cells[c * 3] += px[i];
            cells[c * 3 + 1] += px[i + 1];
            cells[c * 3 + 2] += px[i + 2];
            counts[c] += 1;
          }
        }
        for (let c = 0; c < cw * ch; c++) for (let k = 0; k < 3; k++) cells[c * 3 + k] /= counts[c];
        return { w, h, cells };
      };
      const [x, y] = [await load(a), await load(b)];
      if (x.w !== y.w || x.h !== y.h || !x.cells.length) return { sizeMismatch: [x.w, x.h, y.w, y.h] };
      let sum = 0;
      for (let i = 0; i < x.cells.length; i++) sum += Math.abs(x.cells[i] - y.cells[i]);
      return { meanAbs: sum / x.cells.length };
    },
    [pngA.toString("base64"), pngB.toString("base64"), rect],
  );
  await context.close();
  return result;
}

/** How many pixels inside a rectangle of a PNG are within `tol` (each channel) of the colour `rgb`. */
async function colorCount(png, rect, rgb, tol) {
  const context = await browser.newContext();
  const page = await context.newPage();
  const n = await page.evaluate(
    async ([b64, r, c, t]) => {
      const bytes = Uint8Array.from(atob(b64), (ch) => ch.charCodeAt(0));
      const bitmap = await createImageBitmap(new Blob([bytes], { type: "image/png" }));
      const g = new OffscreenCanvas(bitmap.width, bitmap.height).getContext("2d");
      g.drawImage(bitmap, 0, 0);
      const px = g.getImageData(r.x, r.y, r.w, r.h).data;
      let count = 0;
      for (let i = 0; i < px.length; i += 4) {
        if (Math.abs(px[i] - c[0]) <= t && Math.abs(px[i + 1] - c[1]) <= t && Math.abs(px[i + 2] - c[2]) <= t) count += 1;
      }
      return count;
    },
    [png.toString("base64"), rect, rgb, tol],
  );
  await context.close();
  return n;
}

/** Standard deviation of the grey level inside a rectangle of a PNG (a uniform view means no robot). */
async function spread(png, rect) {
  const context = await browser.newContext();
  const page = await context.newPage();
  const sd = await page.evaluate(
    async ([b64, r]) => {
      const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
      const bitmap = await createImageBitmap(new Blob([bytes], { type: "image/png" }));
      const g = new OffscreenCanvas(bitmap.width, bitmap.height).getContext("2d");
      g.drawImage(bitmap, 0, 0);
      const px = g.getImageData(r.x, r.y, r.w, r.h).data;
      let [s, s2, n] = [0, 0, 0];
      for (let i = 0; i < px.length; i += 4) {
        const v = (px[i] + px[i + 1] + px[i + 2]) / 3;
        s += v;
        s2 += v * v;
        n += 1;
      }
      return Math.sqrt(Math.max(0, s2 / n - (s / n) ** 2));
    },
    [png.toString("base64"), rect],
  );
  await context.close();
  return sd;
}

// ---- 0. the size budget of the issue: the .wasm (after wasm-opt) at most 6 MB ----------------------------------------
// (deterministic for a toolchain: web/build.sh's profile keeps the core at opt-level 3 and the rest at "s")
const wasmBytes = fs.statSync(path.join(dist, "impedance_lab_bg.wasm")).size;
// Budget: 6 MB until issue 12 brought the robots into the browser (loading MJCF folders from memory, mesh inertia,
// the OBJ reader, the generated playground, the robot presets): 6.2 MB; issue 13 (the formula panel, the null-space
// projection, the ellipsoid overlays, the zip reader): 6.3 MB — see web/README.md for what it costs.
check(wasmBytes <= 6_300_000, `impedance_lab_bg.wasm is ${(wasmBytes / 1e6).toFixed(2)} MB ≤ 6.3 MB`);

let exitCode = 0;
let current = null; // the log of the page under test, printed when something throws
try {
  // ---- 1. load with a fragment: first frame, meshes, scenario and gain from the URL, a bad key reported ------
  const { context, page, log } = await open("/?e2e#scenario=fig3&right.position.k=300&bogus=1");
  current = log;
  const first = await waitLab(page, (s) => s.firstFrameMs !== undefined && s.sliders, "the first frame");
  const t = first.timings ?? {};
  console.log(
    `first frame: ${first.firstFrameMs.toFixed(0)} ms after navigation start (wasm started ${t.startMs?.toFixed(0)} ms, ` +
      `meshes ready ${t.meshesMs?.toFixed(0)} ms, app built ${t.appMs?.toFixed(0)} ms); ${first.meshes}`,
  );
  check(first.firstFrameMs <= firstFrameLimitMs, `first frame within ${firstFrameLimitMs} ms (${first.firstFrameMs.toFixed(0)} ms)`);
  console.log(`     first-frame target ≤ ${firstFrameTargetMs} ms: ${first.firstFrameMs <= firstFrameTargetMs ? "met" : "MISSED"}`);
  // index.html removes it on its next animation frame after the app's first one
  const loadingGone = await page
    .waitForSelector("#loading", { state: "detached", timeout: 2000 })
    .then(() => true)
    .catch(() => false);
  check(loadingGone, "the loading indicator is gone after the first frame");
  check(first.scenario === "fig3", `scenario from the fragment (${first.scenario})`);
  check(Math.abs(first.gains["right.position.k"] - 300) < 1e-9, `right.position.k = 300 from the fragment (${first.gains["right.position.k"]})`);
  check(Math.abs(first.gains["left.position.k"] - 500) < 1e-9, `left.position.k keeps the preset's 500 (${first.gains["left.position.k"]})`);
  check(first.problems.some((p) => p.includes("bogus")), `the unknown key is reported (${JSON.stringify(first.problems)})`);

  // ---- 2. the canvas shows the robot ---------------------------------------------------------------------------
  await page.waitForTimeout(1500);
  const shot = await page.screenshot();
  fs.mkdirSync(outDir, { recursive: true });
  // the 3-D view: right of the side panel (330 pt), above the plots (240 pt)
  const view = { x: 360, y: 60, w: viewport.width - 400, h: viewport.height - 340 };
  const sd = await spread(shot, view);
  check(sd > 8, `the 3-D view is not uniform (grey-level SD ${sd.toFixed(1)})`);
  const goldenPath = goldenFor(!first.meshes.includes("primitives"));
  if (process.env.UPDATE_GOLDEN === "1" || !fs.existsSync(goldenPath)) {
    fs.writeFileSync(goldenPath, shot);
    console.log(`wrote ${goldenPath}`);
  } else {
    const diff = await compare(shot, fs.readFileSync(goldenPath), view);
    const ok = diff.meanAbs !== undefined && diff.meanAbs <= goldenTolerance;
    check(ok, `the 3-D view matches ${path.basename(goldenPath)} (mean |Δ| ${diff.meanAbs?.toFixed(2) ?? JSON.stringify(diff)} ≤ ${goldenTolerance})`);
    if (!ok) {
      fs.writeFileSync(path.join(outDir, "screenshot.new.png"), shot);
      console.log(`new screenshot: ${path.join(outDir, "screenshot.new.png")}`);
    }
  }

  // ---- 3. a changed fragment changes the gain -------------------------------------------------------------------
  await page.evaluate(() => {
    location.hash = "#scenario=fig3&right.position.k=800";
  });
  const after = await waitLab(page, (s) => s.gains["right.position.k"] === 800, "right.position.k = 800", 10000).catch((e) => e);
  check(!(after instanceof Error), "a new fragment sets right.position.k = 800");

  // ---- 4. drag a gain slider with the mouse ----------------------------------------------------------------------
  const [state, slider, why] = await sliderOnScreen(page, "right position K");
  check(slider !== undefined, `the "right position K" slider is on screen${why ? `: ${why}` : ""}`);
  if (slider) {
    const k = state.cssPerPoint;
    const [x0, x1, y] = [slider.x0 * k, slider.x1 * k, slider.y * k];
    await page.mouse.move(x0 + 0.5 * (x1 - x0), y);
    await page.mouse.down();
    for (let i = 1; i <= 5; i++) await page.mouse.move(x0 + (0.5 + 0.06 * i) * (x1 - x0), y);
    await page.mouse.up();
    const dragged = await waitLab(page, (s) => s.gains["right.position.k"] !== 800, "the dragged gain", 5000).catch((e) => e);
    if (dragged instanceof Error) {
      check(false, "dragging the slider changes right.position.k");
    } else {
      const gain = dragged.gains["right.position.k"];
      const inHash = Number(/right\.position\.k=([0-9.eE+-]+)/.exec(decodeURIComponent(dragged.hash))?.[1]);
      console.log(`dragged: right.position.k 800 → ${gain.toFixed(1)} N/m; fragment ${dragged.hash}`);
      check(gain > 800 && gain <= 10000, `dragging right raises right.position.k (800 → ${gain.toFixed(1)} N/m)`);
      check(Math.abs(inHash - gain) <= 5e-4 * gain, `the fragment follows the slider (${inHash} vs ${gain.toFixed(3)}, 4 significant digits)`);
      check(Math.abs(dragged.gains["left.position.k"] - 500) < 1e-9, "the other arm's gain is untouched");
      fs.writeFileSync(path.join(outDir, "after-drag.png"), await page.screenshot());
    }
  }

  // ---- 5. downloads: the plotted window as CSV, the window as PNG ---------------------------------------------------
  const csvDownload = await clickFor(page, "Export CSV", "download");
  const csvText = fs.readFileSync(await csvDownload.path(), "utf8");
  const csvLines = csvText.trim().split("\n");
  const header = csvLines[0].split(",");
  console.log(`CSV download ${csvDownload.suggestedFilename()}: ${csvLines.length - 1} rows × ${header.length} columns`);
  check(/^impedance-lab-fig3-t[0-9.]+\.csv$/.test(csvDownload.suggestedFilename()), `the CSV's name (${csvDownload.suggestedFilename()})`);
  check(header[0] === "t" && header.includes("p0.right_ee.x") && header.includes("tau_term.right.position.right_s0"), `trajectory.csv's columns (${header.slice(0, 4).join(",")}…)`);
  check(csvLines.length > 10 && csvLines.slice(1).every((l) => l.split(",").length === header.length && l.split(",").every((v) => Number.isFinite(Number(v)))), "every CSV row is complete and numeric");
  const pngDownload = await clickFor(page, "Screenshot PNG", "download");
  const pngBytes = fs.readFileSync(await pngDownload.path());
  const [pngW, pngH] = [pngBytes.readUInt32BE(16), pngBytes.readUInt32BE(20)];
  check(pngBytes.subarray(1, 4).toString() === "PNG" && pngW === page.viewportSize().width && pngH === page.viewportSize().height, `the screenshot is the page's ${page.viewportSize().width}×${page.viewportSize().height} PNG (${pngW}×${pngH})`);
  fs.writeFileSync(path.join(outDir, "downloaded-screenshot.png"), pngBytes);
  const pngSd = await spread(pngBytes, view);
  check(pngSd > 8, `the downloaded screenshot shows the 3-D view (grey-level SD ${pngSd.toFixed(1)})`);

  // ---- 5b. the ellipsoids: the view's K_x and Λ switches draw them at both hands, values in the legend ----------------
  const beforeEllipsoids = await page.screenshot();
  await clickButton(page, "K_x");
  await clickButton(page, "Λ");
  const drawn = await waitLab(page, (s) => (s.ellipsoids ?? []).length === 4, "four ellipsoids (K_x and Λ at both arms)", 10000).catch((e) => e);
  if (drawn instanceof Error) {
    check(false, `the switches draw the ellipsoids (${JSON.stringify((await lab(page)).ellipsoids)})`);
  } else {
    const kinds = drawn.ellipsoids.map((e) => `${e.arm}.${e.kind}`).sort();
    check(JSON.stringify(kinds) === JSON.stringify(["left.inertia", "left.stiffness", "right.inertia", "right.stiffness"]), `K_x and Λ at both arms (${kinds.join(", ")})`);
    check(drawn.ellipsoids.every((e) => e.semi_axes?.length === 3 && e.semi_axes.every((v) => Number.isFinite(v) && v > 0)), `each drawn with positive finite semi-axes (${JSON.stringify(drawn.ellipsoids.map((e) => e.semi_axes?.map((v) => v.toPrecision(3))))})`);
    await page.waitForTimeout(500);
    const withEllipsoids = await page.screenshot();
    fs.writeFileSync(path.join(outDir, "ellipsoids.png"), withEllipsoids);
    // the inertia ellipsoid's orange (ellipsoid_color in src/render/overlay.rs: 1.0, 0.6, 0.1) appears in the view
    const [orangeBefore, orangeAfter] = [await colorCount(beforeEllipsoids, view, [255, 153, 26], 25), await colorCount(withEllipsoids, view, [255, 153, 26], 25)];
    check(orangeAfter > orangeBefore + 200, `the inertia ellipsoids' orange is drawn (${orangeBefore} → ${orangeAfter} pixels)`);
    await clickButton(page, "K_x");
    await clickButton(page, "Λ");
    const off = await waitLab(page, (s) => (s.ellipsoids ?? []).length === 0, "no ellipsoids", 10000).catch((e) => e);
    check(!(off instanceof Error), "switched off again, none is drawn");
  }

  // ---- 6. upload a scenario through the file chooser ----------------------------------------------------------------
  const preset = fs.readFileSync(path.join(repo, "assets", "scenarios", "fig3.toml"), "utf8");
  const mine = preset.replace('name = "fig3"', 'name = "my_circle"').replace("stiffness = 500.0", "stiffness = 640.0");
  const upload = async (name, text) => {
    const chooser = await fileChooser(page, "Upload scenario…");
    await chooser.setFiles({ name, mimeType: "text/plain", buffer: Buffer.from(text) });
  };
  await upload("my_circle.toml", mine);
  const uploaded = await waitLab(page, (s) => s.scenario === "my_circle", "the uploaded scenario", 10000).catch((e) => e);
  check(!(uploaded instanceof Error), "the uploaded scenario replaces the run");
  if (!(uploaded instanceof Error)) {
    check(uploaded.gains["right.position.k"] === 640, `its right.position.k = 640 (${uploaded.gains["right.position.k"]})`);
    check(uploaded.message?.includes("my_circle.toml"), `the status line names the file (${uploaded.message})`);
    const broken = mine.split("\n").map((l, i) => (i === 7 ? "duration =" : l)).join("\n");
    const t0 = uploaded.timeS;
    await upload("broken.toml", broken);
    const refused = await waitLab(page, (s) => s.message?.includes("broken.toml"), "the broken upload's message", 10000).catch((e) => e);
    check(!(refused instanceof Error) && refused.message.includes("line 8"), `a broken upload is reported by file and line (${refused.message ?? refused})`);
    if (!(refused instanceof Error)) {
      await page.waitForTimeout(300);
      const later = await lab(page);
      check(later.scenario === "my_circle" && later.timeS > t0, `the run goes on (${later.scenario}, t ${t0.toFixed(2)} → ${later.timeS.toFixed(2)} s)`);
    }
  }

  check(log.errors.length === 0, `no console errors (${JSON.stringify(log.errors)})`);
  check(log.foreign.length === 0, `no request outside ${origin} (${JSON.stringify(log.foreign)})`);
  if (failures.length) console.log(log.console.slice(-30).join("\n"));
  await context.close();

  // ---- 8. a built-in robot: #robot=panda loads the Panda from the page's own files ---------------------------------
  const robots = fs.existsSync(path.join(dist, "robots", "ROBOTS"))
    ? fs.readFileSync(path.join(dist, "robots", "ROBOTS"), "utf8").split("\n").filter(Boolean)
    : [];
  check(robots.includes("panda"), `this build carries the Panda (robots/ROBOTS: ${robots.join(", ") || "none"})`);
  if (robots.includes("panda")) {
    const r = await open("/?e2e#robot=panda");
    current = r.log;
    const t0 = Date.now();
    const panda = await waitLab(r.page, (s) => s.scenario === "panda_playground" && s.gains?.["panda.position.k"] !== undefined, "the Panda's playground", 90000).catch((e) => e);
    check(!(panda instanceof Error), `#robot=panda opens panda_playground (${panda instanceof Error ? panda.message.slice(0, 300) : `${Date.now() - t0} ms`})`);
    if (!(panda instanceof Error)) {
      check(Math.abs(panda.gains["panda.position.k"] - 300) < 1e-9, `the Panda's position K is the preset's 300 (${panda.gains["panda.position.k"]})`);
      check(/robot=panda/.test(panda.hash), `the fragment names the robot (${panda.hash})`);
      await r.page.waitForTimeout(1500);
      const shot = await r.page.screenshot();
      fs.writeFileSync(path.join(outDir, "robot-panda.png"), shot);
      const sd = await spread(shot, view);
      check(sd > 8, `the Panda's 3-D view is not uniform (grey-level SD ${sd.toFixed(1)})`);
      const [st, sl, why] = await sliderOnScreen(r.page, "panda position K");
      check(sl !== undefined, `the "panda position K" slider is on screen${why ? `: ${why}` : ""}`);
      if (sl) {
        const k = st.cssPerPoint;
        const [x0, x1, y] = [sl.x0 * k, sl.x1 * k, sl.y * k];
        await r.page.mouse.move(x0 + 0.3 * (x1 - x0), y);
        await r.page.mouse.down();
        for (let i = 1; i <= 5; i++) await r.page.mouse.move(x0 + (0.3 + 0.08 * i) * (x1 - x0), y);
        await r.page.mouse.up();
        const moved = await waitLab(r.page, (s) => s.gains["panda.position.k"] !== 300, "the dragged Panda gain", 5000).catch((e) => e);
        check(!(moved instanceof Error) && moved.gains["panda.position.k"] > 300, `dragging the Panda's slider raises its position K (300 → ${moved instanceof Error ? "?" : moved.gains["panda.position.k"].toFixed(1)} N/m)`);
      }
    }

    // ---- 8b. every other robot the build carries, through the fragment (screenshots for README) -----------------
    for (const name of robots.filter((n) => n !== "panda")) {
      await r.page.evaluate((n) => {
        location.hash = `#robot=${n}`;
      }, name);
      const other = await waitLab(r.page, (s) => s.scenario === `${name}_playground`, `${name}'s playground`, 90000).catch((e) => e);
      check(!(other instanceof Error), `#robot=${name} opens ${name}_playground`);
      if (!(other instanceof Error)) {
        await r.page.waitForTimeout(1500);
        const shot = await r.page.screenshot();
        fs.writeFileSync(path.join(outDir, `robot-${name}.png`), shot);
        const sd = await spread(shot, view);
        check(sd > 8, `${name}'s 3-D view is not uniform (grey-level SD ${sd.toFixed(1)})`);
      }
    }

    // ---- 9. "Load robot folder…": a user's robot folder uploaded through the chooser ---------------------------------
    const folder = path.join(repo, "..", "shared", "assets", "menagerie_models", "kinova_gen3");
    if (fs.existsSync(folder)) {
      const chooser = await fileChooser(r.page, "Load robot folder…");
      await chooser.setFiles(folder);
      const gen3 = await waitLab(r.page, (s) => s.message?.startsWith("opened kinova_gen3/"), "the uploaded robot folder", 60000).catch((e) => e);
      check(!(gen3 instanceof Error), `the uploaded folder opens under a generated playground (${gen3 instanceof Error ? gen3.message.slice(0, 300) : gen3.message})`);
      if (!(gen3 instanceof Error)) {
        check(gen3.message.includes("arm (7 joints)") && !gen3.message.includes("primitives"), `its arm is found and its meshes drawn (${gen3.message})`);
        check(gen3.gains["arm.position.k"] === 300, `its playground's position K (${gen3.gains["arm.position.k"]})`);
        await r.page.waitForTimeout(1500);
        fs.writeFileSync(path.join(outDir, "robot-upload-gen3.png"), await r.page.screenshot());
      }
    } else {
      check(false, `the robot folder to upload exists (${folder})`);
    }
    // ---- 9b. "Load robot .zip/files…": a Menagerie folder as a .zip (made here with Python's zipfile, deflated, in a
    // temporary folder), read by the core's zip reader and inflated by the browser's DecompressionStream -----------
    const menagerie = path.join(repo, "..", "shared", "assets", "menagerie_models");
    const iiwa = path.join(menagerie, "kuka_iiwa_14");
    if (fs.existsSync(iiwa)) {
      const tmp = fs.mkdtempSync(path.join(os.tmpdir(), "impedance-e2e-"));
      const zipPath = path.join(tmp, "kuka_iiwa_14.zip");
      const py = [
        "import pathlib, sys, zipfile",
        "src = pathlib.Path(sys.argv[1])",
        "with zipfile.ZipFile(sys.argv[2], 'w', zipfile.ZIP_DEFLATED) as z:",
        "    for p in sorted(src.rglob('*')):",
        "        if p.is_file(): z.write(p, pathlib.Path(src.name) / p.relative_to(src))",
      ].join("\n");
      execFileSync("python3", ["-c", py, iiwa, zipPath]);
      const chooser = await fileChooser(r.page, "Load robot .zip/files…");
      await chooser.setFiles(zipPath);
      const zipped = await waitLab(r.page, (s) => s.message?.startsWith("opened kuka_iiwa_14.zip/"), "the uploaded .zip", 60000).catch((e) => e);
      check(!(zipped instanceof Error), `the uploaded .zip opens under a generated playground (${zipped instanceof Error ? zipped.message.slice(0, 300) : zipped.message})`);
      if (!(zipped instanceof Error)) {
        check(zipped.message.includes("arm (7 joints)") && !zipped.message.includes("primitives"), `the .zip's arm is found and its meshes drawn (${zipped.message})`);
        await r.page.waitForTimeout(1500);
        const shot = await r.page.screenshot();
        fs.writeFileSync(path.join(outDir, "robot-upload-zip-iiwa14.png"), shot);
        const sd = await spread(shot, view);
        check(sd > 8, `the .zip robot's 3-D view is not uniform (grey-level SD ${sd.toFixed(1)})`);
      }
      fs.rmSync(tmp, { recursive: true, force: true });
    } else {
      check(false, `the robot folder to zip exists (${iiwa})`);
    }

    // ---- 9c. several files dropped together, by name only (no folders: the MJCF's meshdir="assets" is found by
    // name), as a DataTransfer of Files built in the page and dropped on the canvas --------------------------------
    const xarm = path.join(menagerie, "ufactory_xarm7");
    if (fs.existsSync(xarm)) {
      const files = [];
      const walk = (d) => {
        for (const e of fs.readdirSync(d, { withFileTypes: true })) {
          const p = path.join(d, e.name);
          if (e.isDirectory()) walk(p);
          else files.push([e.name, fs.readFileSync(p).toString("base64")]);
        }
      };
      walk(xarm);
      const drop = (list) =>
        r.page.evaluate((list) => {
          const transfer = new DataTransfer();
          for (const [name, b64] of list) transfer.items.add(new File([Uint8Array.from(atob(b64), (c) => c.charCodeAt(0))], name));
          const canvas = document.getElementById("the_canvas");
          canvas.dispatchEvent(new DragEvent("dragover", { dataTransfer: transfer, bubbles: true, cancelable: true }));
          canvas.dispatchEvent(new DragEvent("drop", { dataTransfer: transfer, bubbles: true, cancelable: true }));
        }, list);
      await drop(files);
      const dropped = await waitLab(r.page, (s) => s.message?.startsWith("opened dropped files/"), "the dropped files", 60000).catch((e) => e);
      check(!(dropped instanceof Error), `${files.length} files dropped together open under a generated playground (${dropped instanceof Error ? dropped.message.slice(0, 300) : dropped.message})`);
      if (!(dropped instanceof Error)) {
        check(/arm \(7 joints\)/.test(dropped.message) && !dropped.message.includes("primitives"), `their arm is found and the meshes drawn by name (${dropped.message})`);
        await r.page.waitForTimeout(1500);
        const shot = await r.page.screenshot();
        fs.writeFileSync(path.join(outDir, "robot-drop-files-xarm7.png"), shot);
        const sd = await spread(shot, view);
        check(sd > 8, `the dropped robot's 3-D view is not uniform (grey-level SD ${sd.toFixed(1)})`);
      }
      // a broken .zip dropped alone (eframe's drop path): the message line says why, the run goes on
      await drop([["broken.zip", Buffer.from("PK\x03\x04 not really a zip").toString("base64")]]);
      const broken = await waitLab(r.page, (s) => s.message?.startsWith("broken.zip: "), "the broken .zip's message", 10000).catch((e) => e);
      check(!(broken instanceof Error) && broken.message.includes("zip archive"), `a broken .zip says why (${broken.message ?? broken})`);
    } else {
      check(false, `the robot folder to drop exists (${xarm})`);
    }

    check(r.log.errors.length === 0, `robot page: no console errors (${JSON.stringify(r.log.errors)})`);
    check(r.log.foreign.length === 0, "robot page: no request outside the origin");
    await r.context.close();

    // ---- 10. ?bench on the Panda page: wasm steps/s of the Panda vs native ------------------------------------------
    const pb = await open("/?e2e&bench=20000#robot=panda");
    current = pb.log;
    const pbench = (await waitLab(pb.page, (s) => s.robotBench, "the Panda's bench figures", 180000).catch((e) => ({ robotBench: null }))).robotBench;
    const pline = pb.log.console.find((l) => l.includes("bench (panda)"));
    console.log(`wasm ${pline ?? JSON.stringify(pbench)}`);
    check(pbench?.engineStepsPerS > 0, "the Panda page times the Panda");
    const nativePanda = Number(process.env.NATIVE_PANDA_STEPS_PER_S ?? NaN);
    if (pbench && Number.isFinite(nativePanda) && nativePanda > 0) {
      const ratio = pbench.engineStepsPerS / nativePanda;
      console.log(`(reported, not enforced) Panda: wasm engine ${pbench.engineStepsPerS.toFixed(0)} steps/s = ${(100 * ratio).toFixed(0)} % of native ${nativePanda.toFixed(0)}`);
    }
    await pb.context.close();
  }

  // ---- 7. ?bench: steps/s in wasm ----------------------------------------------------------------------------------
  const b = await open("/?bench=100000");
  current = b.log;
  const bench = (await waitLab(b.page, (s) => s.bench, "the bench figures", 120000)).bench;
  const line = b.log.console.find((l) => l.includes("bench:"));
  console.log(`wasm ${line ?? JSON.stringify(bench)}`);
  const native = Number(process.env.NATIVE_STEPS_PER_S ?? NaN);
  if (Number.isFinite(native) && native > 0) {
    const ratio = bench.engineStepsPerS / native;
    const what = `wasm engine steps/s ${bench.engineStepsPerS.toFixed(0)} ≥ 50 % of native ${native.toFixed(0)} (${(100 * ratio).toFixed(0)} %)`;
    // timings on a shared machine are noisy: a failure only when asked for (E2E_REQUIRE_BENCH_RATIO=1)
    if (process.env.E2E_REQUIRE_BENCH_RATIO === "1") check(ratio >= 0.5, what);
    else console.log(`${ratio >= 0.5 ? "met " : "MISSED"} (target, not enforced) ${what}`);
  } else {
    console.log("(no NATIVE_STEPS_PER_S: the wasm/native ratio is not checked)");
  }
  check(b.log.errors.length === 0, `bench page: no console errors (${JSON.stringify(b.log.errors)})`);
  check(b.log.foreign.length === 0, "bench page: no request outside the origin");
  await b.context.close();
} catch (e) {
  console.log(`FAIL ${e.stack ?? e}`);
  if (current) console.log(current.console.slice(-40).join("\n"));
  failures.push(String(e));
} finally {
  await browser.close();
  server.close();
}
if (failures.length) {
  console.log(`\n${failures.length} check(s) failed`);
  exitCode = 1;
} else {
  console.log("\nall browser checks passed");
}
process.exit(exitCode);
