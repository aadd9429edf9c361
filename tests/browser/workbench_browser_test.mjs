// Real-browser test of the workbench page: starts `prime serve` on a free port with the
// committed samples, opens the page in headless Debian Chromium, opens a sample scene,
// moves a constraint slider and checks that the candidate count shown changes and equals
// what /api/predict answers for the same parameters. Saves a screenshot.
//
// usage: node workbench_browser_test.mjs PRIME_EXE SOURCE_DIR ARTIFACT_DIR
// exit 0: passed, 1: failed, 77: skipped (no Chromium or no playwright-core).
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { browserTestSetup, CHROMIUM_ARGS, fail, startServer as startPrime } from './browser_support.mjs';

const { primeExe, sourceDir, artifactDir, chromiumPath, chromium } = await browserTestSetup('workbench_browser_test.mjs');

async function startServer() {
  return startPrime(primeExe, ['--port', '0', '--data', path.join(sourceDir, 'samples'),
    '--static', path.join(sourceDir, 'static')],
    { cwd: sourceDir, urlPattern: /(http:\/\/127\.0\.0\.1:\d+\/)/ });
}

const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'prime-chromium-'));
let context = null;
let serverProcess = null;
let exitCode = 0;
try {
  const started = await startServer();
  serverProcess = started.server;
  const { url } = started;
  console.log(`server at ${url}`);

  context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: chromiumPath,
    headless: true,
    viewport: { width: 1280, height: 800 },
    args: CHROMIUM_ARGS,
  });
  const page = context.pages()[0] || await context.newPage();
  const pageErrors = [];
  page.on('pageerror', (e) => pageErrors.push(String(e)));
  page.on('console', (m) => { if (m.type() === 'error') pageErrors.push(m.text()); });

  await page.goto(url);
  await page.waitForSelector('body[data-ready=true]', { timeout: 30000 });
  const firstScene = page.locator('#scene-list button').first();
  const sceneId = await firstScene.getAttribute('data-scene');
  await firstScene.click();
  await page.waitForFunction(() => document.querySelector('#count-feasible').textContent !== '–', null, { timeout: 30000 });
  const before = Number(await page.textContent('#count-feasible'));
  console.log(`scene ${sceneId}: ${before} feasible candidates shown`);
  if (!(await page.locator('#view polyline[data-feasible]').count())) fail('no feasible candidate drawn in the view');

  // Compare mode: pin the defaults as A before changing anything.
  await page.click('button[data-tab="compare"]');
  await page.click('#pin-a');
  await page.waitForSelector('#compare table', { timeout: 30000 });
  await page.click('button[data-tab="constraints"]');

  // Move the curvature limit down with the keyboard, as a user would (0.33 -> 0.08 1/m).
  const slider = page.locator('input[data-param="constraints.max_curvature"]');
  if (!(await slider.count())) fail('no slider for constraints.max_curvature: the panel is not built from /api/params');
  await slider.focus();
  for (let i = 0; i < 25; ++i) await page.keyboard.press('ArrowLeft');
  await page.waitForFunction((b) => {
    const t = document.querySelector('#count-feasible').textContent;
    return t !== '–' && Number(t) !== b && document.querySelector('#busy').hidden;
  }, before, { timeout: 30000 });
  await page.waitForTimeout(300);  // the debounced request has been answered: let the last one land
  const after = Number(await page.textContent('#count-feasible'));
  const totalShown = Number(await page.textContent('#count-total'));
  const hash = new URLSearchParams(new URL(page.url()).hash.slice(1));
  const params = {};
  for (const [k, v] of hash) if (k.startsWith('p.')) params[k.slice(2)] = Number(v);
  if (!('constraints.max_curvature' in params)) fail(`the URL hash does not hold the changed parameter: ${page.url()}`);
  const body = { scene: hash.get('scene'), target: hash.get('target'), t0: Number(hash.get('t0')), params, states: 'none' };
  const api = await (await fetch(`${url}api/predict`, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) })).json();
  console.log(`after the slider: ${after} shown, API says ${api.counts.feasible} of ${api.counts.candidates}`);
  if (after === before) fail('the candidate count did not change');
  if (after !== api.counts.feasible) fail(`shown ${after} feasible, API ${api.counts.feasible}`);
  if (totalShown !== api.counts.candidates) fail(`shown ${totalShown} candidates, API ${api.counts.candidates}`);
  const curvatureShown = Number(await page.textContent('[data-reason-count="curvature"]'));
  if (curvatureShown !== api.rejected_by_reason.curvature) fail('rejections per reason differ from the API');

  // Compare: A (pinned defaults) against B (the changed limit), with the candidates lost.
  await page.click('button[data-tab="compare"]');
  await page.waitForFunction((b) => {
    const t = document.querySelector('#compare');
    return t && t.textContent.includes('lost') && t.textContent.includes(String(b));
  }, after, { timeout: 30000 });
  const compareText = await page.textContent('#compare');
  const lost = Number((compareText.match(/−(\d+) lost/) || [])[1]);
  const gained = Number((compareText.match(/\+(\d+) gained/) || [])[1]);
  console.log(`compare: +${gained} gained, -${lost} lost (A ${before}, B ${after})`);
  if (before - after !== lost - gained) fail(`compare says +${gained} -${lost}, but the counts went ${before} -> ${after}`);
  await page.click('button[data-tab="constraints"]');

  // A link reproduces the view: open the same URL in a new tab.
  const second = await context.newPage();
  await second.goto(page.url());
  await second.waitForSelector('body[data-ready=true]', { timeout: 30000 });
  await second.waitForFunction(() => document.querySelector('#count-feasible').textContent !== '–', null, { timeout: 30000 });
  const reproduced = Number(await second.textContent('#count-feasible'));
  if (reproduced !== after) fail(`the link reproduced ${reproduced} feasible candidates, not ${after}`);
  await second.close();

  fs.mkdirSync(artifactDir, { recursive: true });
  const shot = path.join(artifactDir, 'workbench.png');
  await page.screenshot({ path: shot });
  console.log(`screenshot: ${shot}`);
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
