// The workbench as a user meets it, measured in headless Debian Chromium (playwright-core,
// software rendering, 1600x1000): time to the first drawn scene, slider change -> redraw,
// bytes per predict reply on the wire, pan/zoom frames per second at the default candidate
// set and at about 8,000 candidates, and playback steps per second. Runs on the committed
// samples and, when ../shared/data is there, on a real Argoverse 2 sensor log.
//
// usage: node bench/browser/workbench_bench.mjs PRIME_EXE SOURCE_DIR OUT_DIR [--changes N]
// (playwright-core from tests/browser/node_modules: npm ci there). Prints one JSON document
// on stdout, a table on stderr. Not a test: nothing here asserts a time.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { browserTestSetup, CHROMIUM_ARGS, startServer } from '../../tests/browser/browser_support.mjs';

const { primeExe, sourceDir, artifactDir, chromiumPath, chromium } = await browserTestSetup('workbench_bench.mjs');
const changesArg = process.argv.indexOf('--changes');
const CHANGES = changesArg > 0 ? Number(process.argv[changesArg + 1]) : 20;

const quantile = (values, q) => {
  const sorted = [...values].sort((a, b) => a - b);
  if (!sorted.length) return null;
  const at = (sorted.length - 1) * q, lo = Math.floor(at), hi = Math.ceil(at);
  return sorted[lo] + (sorted[hi] - sorted[lo]) * (at - lo);
};
const round = (v, d = 1) => (v === null || v === undefined ? null : Number(v.toFixed(d)));

// Wire bytes (encodedDataLength: headers and compressed body) and decoded body bytes of
// every POST /api/predict the page makes, from the DevTools protocol.
async function watchPredicts(context, page) {
  const cdp = await context.newCDPSession(page);
  await cdp.send('Network.enable');
  const urls = new Map(), decoded = new Map(), replies = [];
  cdp.on('Network.requestWillBeSent', (e) => urls.set(e.requestId, e.request.url));
  cdp.on('Network.dataReceived', (e) => decoded.set(e.requestId, (decoded.get(e.requestId) || 0) + e.dataLength));
  cdp.on('Network.loadingFinished', (e) => {
    if ((urls.get(e.requestId) || '').endsWith('/api/predict')) replies.push({ wire: e.encodedDataLength, decoded: decoded.get(e.requestId) || 0 });
  });
  return replies;
}

// Frames per second of a pan: the view moves a little every animation frame for `ms`, as
// a drag does (the canvas redraws on the frame after each move).
async function panFps(page, ms = 2000) {
  return page.evaluate((duration) => new Promise((resolve) => {
    const v = window.workbench.view;
    const start = performance.now(), frames0 = v.frames, view0 = { ...v.view };
    const step = () => {
      const t = performance.now() - start;
      if (t >= duration) {
        v.setView(view0);
        resolve({ fps: ((v.frames - frames0) * 1000) / t, frames: v.frames - frames0 });
        return;
      }
      v.setView({ cx: view0.cx + Math.sin(t / 300) * view0.w * 0.1, cy: view0.cy, w: view0.w * (1 + 0.2 * Math.sin(t / 500)) });
      requestAnimationFrame(step);
    };
    requestAnimationFrame(step);
  }), ms);
}

// One full vector drawing of every layer (what a frame costs once the view rests), median of
// 7; a one-pixel read makes the canvas rasterise what was drawn, so the time is the real one.
async function fullDrawMs(page) {
  return page.evaluate(() => {
    const v = window.workbench.view;
    const times = [];
    for (let i = 0; i < 7; ++i) {
      v.viewMovedAt = -Infinity;
      v.version += 1;
      const start = performance.now();
      v.draw();
      v.canvas.getContext('2d').getImageData(0, 0, 1, 1);
      times.push(performance.now() - start);
    }
    times.sort((a, b) => a - b);
    return times[3];
  });
}

// Slider change -> the new prediction drawn (data-drawn bumped, then the frame that draws it).
async function sliderRedraw(page, name, values) {
  const times = [], server = [], evaluator = [];
  for (const value of values) {
    const ms = await page.evaluate(([param, v]) => new Promise((resolve, reject) => {
      const input = document.querySelector(`input[data-param="${param}"]`);
      const drawn = Number(document.body.dataset.drawn || 0);
      const start = performance.now();
      const timer = setTimeout(() => reject(new Error(`no redraw after ${param}=${v}`)), 60000);
      const observer = new MutationObserver(() => {
        if (Number(document.body.dataset.drawn || 0) > drawn && document.body.dataset.busy !== 'true') {
          observer.disconnect();
          requestAnimationFrame(() => requestAnimationFrame(() => { clearTimeout(timer); resolve(performance.now() - start); }));
        }
      });
      observer.observe(document.body, { attributes: true });
      input.value = v;
      input.dispatchEvent(new Event('input'));
    }), [name, value]);
    times.push(ms);
    const p = await page.evaluate(() => { const q = window.workbench.view.prediction; return [q.server_ms, q.timing_ms.evaluator]; });
    server.push(p[0]);
    evaluator.push(p[1]);
  }
  return { times, server, evaluator };
}

async function measure(label, serverArgs, sceneChoice) {
  const started = await startServer(primeExe, ['--port', '0', '--static', path.join(sourceDir, 'static'), ...serverArgs],
    { cwd: sourceDir, urlPattern: /(http:\/\/127\.0\.0\.1:\d+\/)/ });
  const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'prime-bench-'));
  const context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: chromiumPath, headless: true, viewport: { width: 1600, height: 1000 }, args: CHROMIUM_ARGS,
  });
  try {
    const { url } = started;
    const list = await (await fetch(`${url}api/scenes?limit=50`)).json();
    const scene = sceneChoice(list.scenes);
    const page = context.pages()[0] || await context.newPage();
    const replies = await watchPredicts(context, page);
    const result = { label, scene: scene.id };

    // First drawn scene: navigation start -> the first prediction drawn (a link to the scene),
    // then a click on another scene of the list -> drawn.
    await page.goto(`${url}#scene=${encodeURIComponent(scene.id)}`);
    await page.waitForSelector('body[data-ready=true]', { timeout: 120000 });
    result.first_scene_ms = round(await page.evaluate(() => new Promise((resolve) => requestAnimationFrame(() =>
      resolve(performance.getEntriesByName('prime-first-prediction')[0].startTime)))));
    const other = list.scenes.slice(0, 20).find((s) => s.id !== scene.id && !s.error && s.samples > 0);
    if (other) {
      result.click_to_scene_ms = round(await page.evaluate((id) => new Promise((resolve) => {
        const drawn = Number(document.body.dataset.drawn || 0);
        const start = performance.now();
        const observer = new MutationObserver(() => {
          if (Number(document.body.dataset.drawn || 0) > drawn) {
            observer.disconnect();
            requestAnimationFrame(() => resolve(performance.now() - start));
          }
        });
        observer.observe(document.body, { attributes: true });
        document.querySelector(`#scene-list button[data-scene="${id}"]`).click();
      }), other.id));
      await page.goto(`${url}#scene=${encodeURIComponent(scene.id)}`);
      await page.reload();
      await page.waitForSelector('body[data-ready=true]', { timeout: 120000 });
    }
    const defaultReply = replies[replies.length - 1];
    result.default_reply = { wire_bytes: defaultReply.wire, decoded_bytes: defaultReply.decoded,
      candidates: await page.evaluate(() => window.workbench.view.prediction.counts.candidates) };

    // Slider -> redraw: constraints.max_curvature through distinct values (no cache hits).
    const values = Array.from({ length: CHANGES }, (_, i) => (0.33 - 0.012 * (i + 1)).toFixed(3));
    const { times, server, evaluator } = await sliderRedraw(page, 'constraints.max_curvature', values);
    result.slider_redraw_ms = { n: times.length, p50: round(quantile(times, 0.5)), p95: round(quantile(times, 0.95)), max: round(Math.max(...times)),
      server_p50: round(quantile(server, 0.5)), evaluator_p50: round(quantile(evaluator, 0.5)) };
    await page.click('#reset-params');
    await page.waitForTimeout(400);
    await page.waitForFunction(() => document.body.dataset.busy !== 'true', null, { timeout: 60000 });
    await page.waitForTimeout(300);

    result.pan_fps_default = round((await panFps(page)).fps);
    result.full_draw_ms_default = round(await fullDrawMs(page));

    // Playback: steps shown per second over 3 s (the next frames are fetched ahead), and the
    // share of them that showed the evaluator's scored reply.
    await page.click('#play');
    await page.waitForTimeout(3000);
    const playback = await page.evaluate(() => {
      const p = window.workbench.playback;
      return { steps: p.steps, scored: p.scoredSteps || 0, s: (performance.now() - p.started) / 1000,
        shown_s: p.lastShown && p.steps > 1 ? (p.lastShown - p.firstShown) / 1000 : null };
    });
    await page.evaluate(() => { if (document.body.dataset.playing === 'true') document.querySelector('#play').click(); });
    result.playback_steps_per_s = round(playback.steps / playback.s);
    // From the first step shown to the last (the first frame's fetch left out).
    result.playback_steady_steps_per_s = playback.shown_s ? round((playback.steps - 1) / playback.shown_s) : null;
    result.playback_scored_share = playback.steps ? round(playback.scored / playback.steps, 2) : null;
    await page.waitForFunction(() => document.body.dataset.busy !== 'true', null, { timeout: 60000 });

    // About 8,000 candidates: a sample with two or more paths (the first of up to 20 tried),
    // enough end speeds for its paths at 41 end offsets.
    const doc = await (await fetch(`${url}api/scenes/${encodeURIComponent(scene.id)}`)).json();
    let p = await page.evaluate(() => window.workbench.view.prediction);
    for (const s of doc.sampling.samples.slice(0, 20)) {
      if (p.counts.paths >= 2) break;
      const reply = await fetch(`${url}api/predict`, { method: 'POST', headers: { 'Content-Type': 'application/json' },
        body: JSON.stringify({ scene: scene.id, target: s.target, t0: s.t0, states: 'none' }) });
      const q = await reply.json();
      if (reply.ok && q.counts.paths > p.counts.paths) p = q;
    }
    const perSpeed = p.counts.paths * 41;
    const speeds = Math.max(1, Math.min(101, Math.round(8000 / perSpeed)));
    const heavy = `${url}#scene=${encodeURIComponent(scene.id)}&target=${p.target}&t0=${p.t0}&p.sampling.offset_count=41&p.sampling.speed_count=${speeds}`;
    await page.goto(heavy);
    await page.reload();
    await page.waitForSelector('body[data-ready=true]', { timeout: 120000 });
    const heavyCount = await page.evaluate(() => window.workbench.view.prediction && window.workbench.view.prediction.counts.candidates);
    const heavyReply = replies[replies.length - 1];
    result.heavy = { candidates: heavyCount, wire_bytes: heavyReply.wire, decoded_bytes: heavyReply.decoded, pan_fps: round((await panFps(page)).fps),
      full_draw_ms: round(await fullDrawMs(page)) };
    await page.screenshot({ path: path.join(artifactDir, `bench_${label}.png`) });
    return result;
  } finally {
    await context.close().catch(() => {});
    started.server.kill('SIGTERM');
    fs.rmSync(userDataDir, { recursive: true, force: true });
  }
}

fs.mkdirSync(artifactDir, { recursive: true });
const load = os.loadavg().map((v) => round(v, 2));
const results = [];
results.push(await measure('samples', ['--data', path.join(sourceDir, 'samples')], (scenes) => scenes.find((s) => !s.error && s.samples > 0)));
const sensor = path.join(sourceDir, '..', 'shared', 'data', 'av2', 'sensor');
if (fs.existsSync(sensor)) {
  results.push(await measure('av2_sensor', ['--data', sensor], (scenes) => scenes.find((s) => !s.error && s.samples > 0)));
} else {
  console.error(`(no ${sensor}: the AV2 sensor-log run is skipped)`);
}
const doc = { machine: { cpus: os.cpus().length, load_before: load, load_after: os.loadavg().map((v) => round(v, 2)) }, results };
console.log(JSON.stringify(doc, null, 1));
for (const r of results) {
  console.error(`${r.label} (${r.scene}): first scene ${r.first_scene_ms} ms (click ${r.click_to_scene_ms ?? '-'} ms); ` +
    `slider->redraw p50 ${r.slider_redraw_ms.p50} ms p95 ${r.slider_redraw_ms.p95} ms (server p50 ${r.slider_redraw_ms.server_p50} ms, evaluator ${r.slider_redraw_ms.evaluator_p50} ms); default reply ${r.default_reply.wire_bytes} B on the wire ` +
    `(${r.default_reply.decoded_bytes} B decoded, ${r.default_reply.candidates} candidates); pan ${r.pan_fps_default} fps (full draw ${r.full_draw_ms_default} ms); ` +
    `${r.heavy.candidates} candidates: ${r.heavy.wire_bytes} B, pan ${r.heavy.pan_fps} fps (full draw ${r.heavy.full_draw_ms} ms); playback ${r.playback_steps_per_s} steps/s (steady ${r.playback_steady_steps_per_s}; ${r.playback_scored_share} of them scored)`);
}
