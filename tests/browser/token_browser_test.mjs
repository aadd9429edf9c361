// Real-browser test of token mode: starts `prime serve --new-token` on 127.0.0.1 (token
// mode forced on loopback), checks that the page is refused without the token, opens the
// one-time URL it printed as a user would, and checks that the token left the address bar,
// that the HttpOnly cookie now carries it, and that everything the page does keeps working
// with it: scene list, prediction (POST), SVG and PNG downloads, and a shared link.
//
// usage: node token_browser_test.mjs PRIME_EXE SOURCE_DIR ARTIFACT_DIR
// exit 0: passed, 1: failed, 77: skipped (no Chromium or no playwright-core).
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { browserTestSetup, CHROMIUM_ARGS, fail, startServer as startPrime } from './browser_support.mjs';

const { primeExe, sourceDir, artifactDir, chromiumPath, chromium } = await browserTestSetup('token_browser_test.mjs');

async function startServer() {
  const env = { ...process.env };
  delete env.PRIME_TOKEN;
  return startPrime(primeExe, ['--port', '0', '--host', '127.0.0.1', '--new-token',
    '--data', path.join(sourceDir, 'samples'), '--static', path.join(sourceDir, 'static')],
    { cwd: sourceDir, env, urlPattern: /(http:\/\/127\.0\.0\.1:\d+\/\?token=[0-9a-f]+)/ });
}

const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'prime-chromium-'));
let context = null;
let serverProcess = null;
let exitCode = 0;
try {
  const started = await startServer();
  serverProcess = started.server;
  const tokenUrl = new URL(started.url);
  const token = tokenUrl.searchParams.get('token');
  const base = `${tokenUrl.origin}/`;
  if (!token || token.length < 32) fail(`the printed URL carries no usable token: ${started.url}`);
  console.log(`server at ${base} (token of ${token.length} characters)`);

  // Outside the browser: no token, no answer; the header form works for scripts.
  const bare = await fetch(`${base}api/health`);
  if (bare.status !== 401) fail(`/api/health without the token answered ${bare.status}, not 401`);
  const withHeader = await fetch(`${base}api/health`, { headers: { Authorization: `token ${token}` } });
  if (withHeader.status !== 200) fail(`/api/health with 'Authorization: token' answered ${withHeader.status}`);

  context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: chromiumPath,
    headless: true,
    acceptDownloads: true,
    viewport: { width: 1280, height: 800 },
    args: CHROMIUM_ARGS,
  });
  const page = context.pages()[0] || await context.newPage();
  const pageErrors = [];

  // The page without the token: refused, with the JSON error that says how to get in.
  const refused = await page.goto(base);
  if (refused.status() !== 401) fail(`the page without the token answered ${refused.status()}, not 401`);
  const refusal = JSON.parse(await page.textContent('body'));
  if (refusal.field !== 'token' || !refusal.error.includes('?token=')) fail(`unhelpful refusal: ${JSON.stringify(refusal)}`);

  page.on('pageerror', (e) => pageErrors.push(String(e)));
  // Chromium asks for /favicon.ico of the refused page on its own, sometimes after this point:
  // that 401 is the refusal working, not an error of the page.
  page.on('console', (m) => {
    if (m.type() === 'error' && !new URL(m.location().url || base).pathname.endsWith('/favicon.ico')) pageErrors.push(m.text());
  });

  // The one-time URL, as printed: the token goes into an HttpOnly cookie and out of the URL.
  await page.goto(started.url);
  await page.waitForSelector('body[data-ready=true]', { timeout: 30000 });
  if (page.url().includes('token')) fail(`the token stayed in the address bar: ${page.url()}`);
  const cookies = await context.cookies(base);
  const cookie = cookies.find((c) => c.value === token);
  if (!cookie) fail(`no cookie holds the token: ${JSON.stringify(cookies.map((c) => c.name))}`);
  if (!cookie.httpOnly) fail(`cookie ${cookie.name} is readable by scripts (not HttpOnly)`);
  if ((await page.evaluate(() => document.cookie)).includes(token)) fail('document.cookie shows the token');
  console.log(`cookie ${cookie.name}: HttpOnly, SameSite=${cookie.sameSite}`);

  // The page's own requests: scene list (GET), prediction (POST), both with the cookie only.
  const firstScene = page.locator('#scene-list button').first();
  if (!(await firstScene.count())) fail('the scene list is empty: GET /api/scenes failed with the token');
  const sceneId = await firstScene.getAttribute('data-scene');
  await firstScene.click();
  await page.waitForFunction(() => document.querySelector('#count-feasible').textContent !== '–', null, { timeout: 30000 });
  const before = Number(await page.textContent('#count-feasible'));
  console.log(`scene ${sceneId}: ${before} feasible candidates shown`);
  const slider = page.locator('input[data-param="constraints.max_curvature"]');
  if (!(await slider.count())) fail('no slider for constraints.max_curvature');
  await slider.focus();
  for (let i = 0; i < 25; ++i) await page.keyboard.press('ArrowLeft');
  await page.waitForFunction((b) => {
    const t = document.querySelector('#count-feasible').textContent;
    return t !== '–' && Number(t) !== b && document.querySelector('#busy').hidden;
  }, before, { timeout: 30000 });
  await page.waitForTimeout(300);  // let the last debounced prediction land
  const after = Number(await page.textContent('#count-feasible'));
  console.log(`after the slider: ${after} feasible (POST /api/predict with the cookie)`);

  // Downloads: the links are plain /api/figure.* URLs; the cookie makes them work.
  fs.mkdirSync(artifactDir, { recursive: true });
  for (const [id, check] of [['#download-svg', (b) => b.toString('utf8').includes('<svg')],
    ['#download-png', (b) => b.subarray(0, 8).equals(Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]))]]) {
    const href = await page.getAttribute(id, 'href');
    if (!href || href === '#' || href.includes('token')) fail(`${id} links to ${href}`);
    const [download] = await Promise.all([page.waitForEvent('download', { timeout: 60000 }), page.click(id)]);
    const failure = await download.failure();
    if (failure) fail(`${id} download failed: ${failure}`);
    const saved = path.join(artifactDir, `token_${download.suggestedFilename()}`);
    await download.saveAs(saved);
    const bytes = fs.readFileSync(saved);
    if (!check(bytes)) fail(`${id} saved ${bytes.length} bytes that are not the figure: ${bytes.subarray(0, 80)}`);
    console.log(`${id}: ${bytes.length} bytes, ${saved}`);
  }

  // A shared link (no token in it) reproduces the view in a tab that has the cookie.
  const second = await context.newPage();
  await second.goto(page.url());
  await second.waitForSelector('body[data-ready=true]', { timeout: 30000 });
  await second.waitForFunction(() => document.querySelector('#count-feasible').textContent !== '–', null, { timeout: 30000 });
  const reproduced = Number(await second.textContent('#count-feasible'));
  if (reproduced !== after) fail(`the link reproduced ${reproduced} feasible candidates, not ${after}`);
  await second.close();

  await page.screenshot({ path: path.join(artifactDir, 'token_workbench.png') });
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
