// Real-browser test of the workbench page: starts `prime serve` on a free port with the
// committed samples, opens the page in headless Debian Chromium and uses it as a debugging
// user would: the landing view draws the first scene on a canvas (no DOM node per
// candidate), the ground truth is on top with its end marker, hovering a candidate shows
// what it is, a click selects it and the selection follows its identity across a slider
// move, the candidate count equals what /api/predict answers, compare shows the candidates
// lost and draws them, links restore tab, pin and selection, a bad URL value is reset and
// explained, counts are whole and switches are checkboxes, a short window explains which
// tunables to change, downloads are the view on screen, playback advances, the metric strip
// fills and the failure list exports. Saves a screenshot.
//
// usage: node workbench_browser_test.mjs PRIME_EXE SOURCE_DIR ARTIFACT_DIR
// exit 0: passed, 1: failed, 77: skipped (no Chromium or no playwright-core).
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import {
  browserTestSetup, canvasPixel, CHROMIUM_ARGS, drawnCount, fail, predictFromTest, startServer as startPrime, waitForDraw,
} from './browser_support.mjs';

const { primeExe, sourceDir, artifactDir, chromiumPath, chromium } = await browserTestSetup('workbench_browser_test.mjs');

async function startServer() {
  return startPrime(primeExe, ['--port', '0', '--data', path.join(sourceDir, 'samples'),
    '--static', path.join(sourceDir, 'static')],
    { cwd: sourceDir, urlPattern: /(http:\/\/127\.0\.0\.1:\d+\/)/ });
}

const startedAt = Date.now();
const log = (text) => console.log(`[${((Date.now() - startedAt) / 1000).toFixed(1)} s] ${text}`);
const hashOf = (page) => new URLSearchParams(new URL(page.url()).hash.slice(1));
const near = (a, b, tolerance = 12) => a.every((v, i) => Math.abs(v - b[i]) <= tolerance);

const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'prime-chromium-'));
let context = null;
let serverProcess = null;
let exitCode = 0;
try {
  const started = await startServer();
  serverProcess = started.server;
  const { url } = started;
  log(`server at ${url}`);

  context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: chromiumPath,
    headless: true,
    viewport: { width: 1280, height: 800 },
    args: CHROMIUM_ARGS,
    acceptDownloads: true,
  });
  const page = context.pages()[0] || await context.newPage();
  const pageErrors = [];
  page.on('pageerror', (e) => pageErrors.push(String(e)));
  page.on('console', (m) => { if (m.type() === 'error') pageErrors.push(m.text()); });

  // Landing view: the first scene is drawn without a click.
  await page.goto(url);
  await page.waitForSelector('body[data-ready=true]', { timeout: 30000 });
  const sceneId = await page.locator('#scene-list button').first().getAttribute('data-scene');
  if (hashOf(page).get('scene') !== sceneId) fail(`the landing view did not open the first scene ${sceneId}: ${page.url()}`);
  const before = Number(await page.textContent('#count-feasible'));
  if (!(before > 0)) fail(`the landing view shows ${before} feasible candidates`);
  log(`landing view: scene ${sceneId}, ${before} feasible candidates drawn`);
  // Drawn on a canvas: no element per candidate.
  const domNodes = await page.evaluate(() => document.querySelectorAll('#view-wrap polyline, #view-wrap path, #view *').length);
  if (domNodes) fail(`${domNodes} DOM nodes in the scene view: candidates must be drawn on the canvas`);

  // The ground truth on top, with its end marker: the marker's centre has the truth's colour.
  const gtEnd = await page.evaluate(() => {
    const v = window.workbench.view;
    const gt = v.prediction.ground_truth;
    const n = gt.x.length - 1;
    return v.screenOf(gt.x[n], gt.y[n]);
  });
  const gtColour = await canvasPixel(page, '#view', gtEnd.x, gtEnd.y);
  if (!near(gtColour, [0x2c, 0xa0, 0x2c])) fail(`the ground truth's end marker is not on top: colour ${gtColour} at ${JSON.stringify(gtEnd)}`);

  // Hover: a tooltip names the candidate (path, end speed, end offset, score or reason).
  const canvasBox = await page.locator('#view').boundingBox();
  const spot = await page.evaluate(() => {
    const v = window.workbench.view;
    const c = v.prediction.feasible_candidates[Math.floor(v.prediction.feasible_candidates.length / 2)];
    const i = c.states.x.length - 3;
    return v.screenOf(c.states.x[i], c.states.y[i]);
  });
  await page.mouse.move(canvasBox.x + spot.x, canvasBox.y + spot.y);
  await page.waitForSelector('#tooltip:not([hidden])', { timeout: 10000 });
  const tip = await page.textContent('#tooltip');
  for (const word of ['path', 'end speed', 'end offset']) if (!tip.includes(word)) fail(`the tooltip lacks '${word}': ${tip}`);
  if (!/score|rejected|feasible/.test(tip)) fail(`the tooltip says neither score nor reason: ${tip}`);

  // Click: the candidate is selected, its identity goes into the URL.
  await page.mouse.click(canvasBox.x + spot.x, canvasBox.y + spot.y);
  await page.waitForFunction(() => new URLSearchParams(location.hash.slice(1)).has('sel'), null, { timeout: 10000 });
  const selected = hashOf(page).get('sel');
  if ((await page.getAttribute('#inspector', 'data-identity')) !== selected) fail(`the inspector does not show the selection ${selected}`);
  // The view's replies carry positions only; a selection brings the other columns for its plots.
  await page.waitForFunction(() => document.querySelectorAll('#inspector svg.plot').length === 3, null, { timeout: 30000 });
  // The most probable mode, selected by its identity in the URL: the inspector says what its
  // probability was made of (covered mass and spread, as /api/predict gives them).
  const top = await page.evaluate(() => {
    const p = window.workbench.view.prediction;
    const t = p.prediction.trajectories[0];
    const c = p.feasible_candidates[t.candidate_index];
    return { sel: `${c.path}.${c.speed_index}.${c.offset_index}`, mass: t.mass.toFixed(3), spread: `${t.spread_m.toFixed(2)} m` };
  });
  // A link restores its selection when it is opened, so the page is opened on that link.
  const openSelected = async (sel) => {
    const h = hashOf(page);
    h.set('sel', sel);
    await page.evaluate((text) => { location.hash = text; }, h.toString());
    await page.reload();
    await page.waitForSelector('body[data-ready=true]', { timeout: 30000 });
    await page.waitForFunction((s) => document.querySelector('#inspector').dataset.identity === s, sel, { timeout: 30000 });
  };
  await openSelected(top.sel);
  const inspected = await page.textContent('#inspector');
  for (const word of ['selected rank1 of', 'covered mass' + top.mass, 'spread' + top.spread])
    if (!inspected.replace(/\s+/g, '').includes(word.replace(/\s+/g, ''))) fail(`the inspector of the top mode lacks '${word}': ${inspected.slice(0, 400)}`);
  await openSelected(selected);  // back to the clicked candidate, which the steps below follow
  await page.waitForFunction(() => document.querySelectorAll('#inspector svg.plot').length === 3, null, { timeout: 30000 });

  // Compare mode: pin the defaults as A; the methods come from the pipeline's registry.
  await page.click('button[data-tab="compare"]');
  await page.click('#pin-a');
  await page.waitForSelector('#compare table', { timeout: 30000 });
  const methods = await page.$$eval('#methods li', (items) => items.map((li) => li.dataset.method));
  if (!methods.includes('cv') || !methods.includes('prime')) fail(`the compare tab lists methods ${methods}`);
  // ...and runs them on the sample in view, each drawn on the map with its metrics.
  await page.click('#run-methods');
  await page.waitForSelector('#method-results tr[data-method="cv"]', { timeout: 60000 });
  const ran = await page.$$eval('#method-results tr[data-method]', (rows) => rows.map((r) => [r.dataset.method, Number(r.dataset.trajectories)]));
  for (const name of ['prime', 'cv', 'ranker', 'regressor']) {
    const row = ran.find(([m]) => m === name);
    if (!row || !(row[1] > 0)) fail(`compare did not run ${name} on the sample: ${JSON.stringify(ran)}`);
  }
  const onMap = await page.evaluate(() => window.workbench.view.methods.map((m) => m.name));
  if (!onMap.includes('cv') || !onMap.includes('regressor')) fail(`the map draws methods ${onMap}`);
  log(`compare ran ${ran.map(([m, n]) => `${m} (${n})`).join(', ')}`);
  await page.click('#clear-methods');
  await page.click('button[data-tab="constraints"]');

  // Switches are checkboxes, counts move in whole steps (and the server refuses 2.5).
  if ((await page.getAttribute('input[data-param="constraints.environment"]', 'type')) !== 'checkbox') fail('constraints.environment is not a checkbox');
  if ((await page.getAttribute('input[data-param="sampling.offset_count"]', 'step')) !== '1') fail('sampling.offset_count does not step by 1');
  const fraction = await predictFromTest(url, { scene: sceneId, params: { 'sampling.offset_count': 2.5 }, states: 'none' });
  if (fraction.status !== 400 || fraction.body.field !== 'params.sampling.offset_count') fail(`offset_count 2.5 answered ${fraction.status}`);

  // Move the curvature limit down with the keyboard, as a user would (0.33 -> 0.08 1/m).
  const slider = page.locator('input[data-param="constraints.max_curvature"]');
  if (!(await slider.count())) fail('no slider for constraints.max_curvature: the panel is not built from /api/params');
  let drawn = await drawnCount(page);
  await slider.focus();
  for (let i = 0; i < 25; ++i) await page.keyboard.press('ArrowLeft');
  await page.waitForFunction((b) => {
    const t = document.querySelector('#count-feasible').textContent;
    return t !== '–' && Number(t) !== b && document.body.dataset.busy !== 'true';
  }, before, { timeout: 30000 });
  await page.waitForTimeout(300);  // the debounced request has been answered: let the last one land
  const after = Number(await page.textContent('#count-feasible'));
  const totalShown = Number(await page.textContent('#count-total'));
  const hash = hashOf(page);
  const params = {};
  for (const [k, v] of hash) if (k.startsWith('p.')) params[k.slice(2)] = Number(v);
  if (!('constraints.max_curvature' in params)) fail(`the URL hash does not hold the changed parameter: ${page.url()}`);
  const api = (await predictFromTest(url, { scene: hash.get('scene'), target: hash.get('target'), t0: Number(hash.get('t0')), params, states: 'none' })).body;
  log(`after the slider: ${after} shown, API says ${api.counts.feasible} of ${api.counts.candidates}`);
  if (after === before) fail('the candidate count did not change');
  if (after !== api.counts.feasible) fail(`shown ${after} feasible, API ${api.counts.feasible}`);
  if (totalShown !== api.counts.candidates) fail(`shown ${totalShown} candidates, API ${api.counts.candidates}`);
  const curvatureShown = Number(await page.textContent('[data-reason-count="curvature"]'));
  if (curvatureShown !== api.rejected_by_reason.curvature) fail('rejections per reason differ from the API');

  // The selection followed the candidate's identity, or was cleared with a word.
  const [path0, speed0, offset0] = selected.split('.').map(Number);
  const stillThere = [...api.feasible_candidates, ...api.rejected_candidates]
    .some((c) => c.path === path0 && c.speed_index === speed0 && c.offset_index === offset0);
  if (stillThere) {
    if ((await page.getAttribute('#inspector', 'data-identity')) !== selected) fail(`the selection ${selected} did not follow its candidate`);
  } else if (!(await page.textContent('#note')).includes('Selection cleared')) fail('the selection vanished without a word');
  log(`selection ${selected}: ${stillThere ? 'followed' : 'cleared with a note'}`);

  // Compare: A (pinned defaults) against B (the changed limit), lost candidates on the map.
  await page.click('button[data-tab="compare"]');
  await page.waitForFunction((b) => {
    const t = document.querySelector('#compare');
    return t && t.textContent.includes('lost') && t.textContent.includes(String(b)) && document.body.dataset.compareBusy !== 'true';
  }, after, { timeout: 30000 });
  const compareText = await page.textContent('#compare');
  const lost = Number((compareText.match(/−(\d+) lost/) || [])[1]);
  const gained = Number((compareText.match(/\+(\d+) gained/) || [])[1]);
  log(`compare: +${gained} gained, -${lost} lost (A ${before}, B ${after})`);
  if (before - after !== lost - gained) fail(`compare says +${gained} -${lost}, but the counts went ${before} -> ${after}`);
  const drawnDelta = await page.evaluate(() => window.workbench.view.delta && [window.workbench.view.delta.gained.length, window.workbench.view.delta.lost.length]);
  if (!drawnDelta || drawnDelta[0] !== gained || drawnDelta[1] !== lost) fail(`the map draws ${drawnDelta} gained/lost, compare says ${gained}/${lost}`);

  // Downloads are what is on screen: after a pan the links carry the view and the size.
  await page.mouse.move(canvasBox.x + 300, canvasBox.y + 300);
  await page.mouse.down();
  await page.mouse.move(canvasBox.x + 380, canvasBox.y + 340, { steps: 5 });
  await page.mouse.up();
  const shownView = await page.evaluate(() => window.workbench.state.view);
  const png = new URL(await page.getAttribute('#download-png', 'href'), url);
  const linkView = png.searchParams.get('view').split(',').map(Number);
  if (Math.abs(linkView[0] - shownView.cx) > 0.01 || Math.abs(linkView[1] - shownView.cy) > 0.01 || Math.abs(linkView[2] - shownView.w) > 0.01)
    fail(`the PNG link's view ${linkView} is not the view on screen ${JSON.stringify(shownView)}`);
  const [w, h] = png.searchParams.get('size').split('x').map(Number);
  if (Math.abs(w - canvasBox.width) > 1 || Math.abs(h - canvasBox.height) > 1) fail(`the PNG link's size ${w}x${h} is not the canvas ${canvasBox.width}x${canvasBox.height}`);
  const figure = await fetch(png);
  if (figure.status !== 200) fail(`the on-screen PNG answered ${figure.status}`);
  // ...and the layers shown: the scores layer switched on and a hidden rejection reason
  // (curvature, in its colour) are what the SVG draws.
  await page.click('button[data-tab="constraints"]');
  await page.click('input[aria-label="show curvature"]');
  await page.check('input[data-layer="scores"]');
  const svgLink = new URL(await page.getAttribute('#download-svg', 'href'), url);
  if (!svgLink.searchParams.get('layers').split(',').includes('scores')) fail(`the SVG link leaves out the scores layer on screen: ${svgLink}`);
  if (svgLink.searchParams.get('hide') !== 'curvature') fail(`the SVG link draws the hidden curvature rejections: ${svgLink}`);
  const curvatureColour = await page.evaluate(() => window.workbench.view.prediction.reasons.find((r) => r.name === 'curvature').colour);
  const svgText = await (await fetch(svgLink)).text();
  if (svgText.includes(curvatureColour)) fail(`the downloaded SVG draws the hidden reason (${curvatureColour})`);
  if (!svgText.includes('#fde725')) fail('the downloaded SVG has no scores layer (its best-score colour)');
  await page.click('input[aria-label="show curvature"]');
  await page.uncheck('input[data-layer="scores"]');
  await page.click('button[data-tab="compare"]');
  log('downloads: view, size, scores layer and hidden reasons as on screen');

  // A link restores the view: tab, compare pin and selection included.
  const second = await context.newPage();
  await second.goto(page.url());
  await second.waitForSelector('body[data-ready=true]', { timeout: 30000 });
  const reproduced = Number(await second.textContent('#count-feasible'));
  if (reproduced !== after) fail(`the link reproduced ${reproduced} feasible candidates, not ${after}`);
  if ((await second.getAttribute('button[data-tab="compare"]', 'aria-selected')) !== 'true') fail('the link did not restore the compare tab');
  if (await second.isHidden('#unpin-a')) fail('the link did not restore the compare pin');
  await second.waitForSelector('#compare table', { timeout: 30000 });
  if (stillThere && hashOf(second).get('sel') !== selected) fail('the link did not restore the selection');
  await second.close();
  log('the link restored tab, pin and selection');

  // A bad value in the URL is shown, reset and explained; the page then works with the default.
  const third = await context.newPage();
  await third.goto(`${url}#scene=${sceneId}&p.constraints.max_curvature=5`);
  await third.waitForSelector('body[data-ready=true]', { timeout: 30000 });
  const note = await third.textContent('#note');
  if (await third.isHidden('#note') || !note.includes('constraints.max_curvature') || !note.includes('reset')) fail(`no word on the bad URL value: '${note}'`);
  if (hashOf(third).has('p.constraints.max_curvature')) fail(`the bad value stayed in the URL: ${third.url()}`);
  const sliderValue = Number(await third.inputValue('input[data-param="constraints.max_curvature"]'));
  const defaultCount = Number(await third.textContent('#count-feasible'));
  if (Math.abs(sliderValue - 0.33) > 1e-9 || defaultCount !== before) fail(`after the reset: slider ${sliderValue}, ${defaultCount} feasible (defaults: ${before})`);

  // A window longer than the scene says which tunables would make it usable.
  await third.goto(`${url}#scene=${sceneId}&p.sample.history_s=10&p.sample.future_s=10`);
  await third.reload();
  await third.waitForSelector('body[data-ready=true]', { timeout: 30000 });
  await third.waitForSelector('#sample-hint:not([hidden])', { timeout: 30000 });
  const hint = await third.textContent('#sample-hint');
  if (!hint.includes('sample.history_s') || !hint.includes('sample.future_s')) fail(`the short-scene hint names no tunable: ${hint}`);
  if (!(await third.isHidden('#error'))) fail(`a short scene shows an error: ${await third.textContent('#error-text')}`);
  await third.close();
  log('bad URL value reset and explained; short window explained');

  // Playback advances t0 on its own (its 10 steps/s are measured in bench/browser).
  await page.click('button[data-tab="constraints"]');
  await page.click('#reset-params');
  await page.waitForTimeout(400);
  const t0Before = Number(hashOf(page).get('t0'));
  drawn = await drawnCount(page);
  await page.click('#play');
  await waitForDraw(page, drawn + 3);
  await page.click('#play');
  const t0After = Number(hashOf(page).get('t0'));
  if (!(t0After > t0Before)) fail(`playback did not advance t0 (${t0Before} -> ${t0After})`);
  // Frames come from the generator alone; on stopping, the shown step is the scored reply
  // with every state column (the inspector's plots need them).
  await page.waitForFunction(() => document.body.dataset.busy !== 'true' && window.workbench.view.prediction.scored !== false, null, { timeout: 30000 });
  const stopped = await page.evaluate(() => {
    const p = window.workbench.view.prediction;
    return { t0: p.t0, scored: p.scored, selected: p.prediction ? p.prediction.trajectories.length : 0, fields: p.state_columns.fields };
  });
  if (stopped.t0 !== t0After || !stopped.scored || !(stopped.selected > 0) || !stopped.fields.includes('x'))
    fail(`after playback the view shows ${JSON.stringify(stopped)} for t0 ${t0After}`);
  log(`playback: t0 ${t0Before} -> ${t0After}`);

  // The metric over t0 for the current target fills its strip.
  await page.click('button[data-tab="metrics"]');
  await page.selectOption('#strip-metric', 'feasible');
  await page.click('#strip-run');
  await page.waitForSelector('#strip[data-points]', { timeout: 60000 });
  if (!(Number(await page.getAttribute('#strip', 'data-points')) > 0)) fail('the metric strip holds no point');
  log(`metric strip: ${await page.getAttribute('#strip', 'data-points')} points`);

  // The failure list exports as CSV and JSON with the rows shown.
  await page.click('button[data-tab="failures"]');
  await page.selectOption('#failure-metric', 'oracleFDE');
  await page.fill('#failure-threshold', '0');
  await page.click('#failure-form button[type=submit]');
  await page.waitForSelector('#failure-export:not([hidden])', { timeout: 120000 });
  const rowsShown = await page.locator('#failure-list li').count();
  fs.mkdirSync(artifactDir, { recursive: true });
  for (const id of ['#failure-csv', '#failure-json']) {
    const [download] = await Promise.all([page.waitForEvent('download', { timeout: 30000 }), page.click(id)]);
    const saved = path.join(artifactDir, download.suggestedFilename());
    await download.saveAs(saved);
    const text = fs.readFileSync(saved, 'utf8');
    const rows = id === '#failure-csv' ? text.trim().split('\n').length - 1 : JSON.parse(text).rows.length;
    if (rows !== rowsShown) fail(`${id} holds ${rows} rows, the list shows ${rowsShown}`);
  }
  log(`failure list: ${rowsShown} rows exported as CSV and JSON`);

  const shot = path.join(artifactDir, 'workbench.png');
  await page.screenshot({ path: shot });
  log(`screenshot: ${shot}`);
  if (pageErrors.length) fail(`errors in the page:\n${pageErrors.join('\n')}`);
  console.log('PASS');
} catch (e) {
  console.error(`FAIL: ${e.stack || e}`);
  exitCode = 1;
} finally {
  if (context) await context.close().catch(() => {});
  if (serverProcess) serverProcess.kill('SIGTERM');
  fs.rmSync(userDataDir, { recursive: true, force: true });
}
process.exit(exitCode);
