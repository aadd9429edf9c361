// Real-browser test of the runs tab: evaluates the committed samples as a job array would
// (`prime eval --shard I/3 --out R`, three times), serves them with `prime serve --runs R`,
// and checks in headless Chromium that the tab lists that one run, that its table sorted by
// PRIME's minFDE6 (worst first) shows the same top rows and numbers as the merged records
// (`prime eval --merge R --per-sample`), and that clicking the worst row opens that sample in
// the interactive view with the run's numbers beside the live re-run. Prints how long the
// opening took (no assertion on time), and that the headline per initial-speed band counts
// the records that start in each band. Saves a screenshot.
//
// usage: node runs_browser_test.mjs PRIME_EXE SOURCE_DIR ARTIFACT_DIR
// exit 0: passed, 1: failed, 77: skipped (no Chromium or no playwright-core).
import { spawnSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { browserTestSetup, CHROMIUM_ARGS, fail, startServer } from './browser_support.mjs';

const { primeExe, sourceDir, artifactDir, chromiumPath, chromium } = await browserTestSetup('runs_browser_test.mjs');
const SAMPLES = 24;  // of the committed samples: enough for a sort to mean something, seconds to make

function prime(args) {
  const r = spawnSync(primeExe, args, { cwd: sourceDir, encoding: 'utf8' });
  if (r.status !== 0) fail(`prime ${args.join(' ')} exited with ${r.status}:\n${r.stderr}`);
  return r.stdout;
}

const work = fs.mkdtempSync(path.join(os.tmpdir(), 'prime-runs-'));
const runDir = path.join(work, 'R');
const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'prime-chromium-'));
let context = null;
let serverProcess = null;
let exitCode = 0;
try {
  for (let i = 0; i < 3; ++i) prime(['eval', '--data', 'samples', '--limit', String(SAMPLES), '--shard', `${i}/3`, '--out', runDir]);
  const merged = path.join(work, 'merged.jsonl');
  prime(['eval', '--merge', runDir, '--per-sample', merged, '--json']);
  const records = fs.readFileSync(merged, 'utf8').trim().split('\n').map((l) => JSON.parse(l)).filter((r) => r.scored);
  if (records.length !== SAMPLES) fail(`merged ${records.length} scored records, expected ${SAMPLES}`);
  records.sort((a, b) => b.methods.prime.minFDE6 - a.methods.prime.minFDE6 || a.index - b.index);

  const started = await startServer(primeExe, ['--port', '0', '--data', 'samples', '--runs', runDir,
    '--static', path.join(sourceDir, 'static')], { cwd: sourceDir, urlPattern: /(http:\/\/127\.0\.0\.1:\d+\/)/ });
  serverProcess = started.server;
  const { url } = started;
  console.log(`server at ${url}`);

  context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: chromiumPath, headless: true, viewport: { width: 1600, height: 1000 }, args: CHROMIUM_ARGS,
  });
  const page = context.pages()[0] || await context.newPage();
  const pageErrors = [];
  page.on('pageerror', (e) => pageErrors.push(String(e)));
  page.on('console', (m) => { if (m.type() === 'error') pageErrors.push(m.text()); });

  await page.goto(url);
  await page.waitForSelector('body[data-ready=true][data-runs-ready=true]', { timeout: 30000 });
  const covers = await page.getAttribute('#model-settings', 'data-covers');
  if (covers !== 'av1') fail(`the page says the loaded model covers '${covers}', expected av1`);
  await page.click('#runs-tab');
  const options = await page.locator('#runs-run option').count();
  if (options !== 1) fail(`the runs tab lists ${options} runs, expected 1`);
  const sourceText = await page.textContent('[data-meta=source]');
  if (!sourceText.includes('3 files')) fail(`run source shown as '${sourceText}', expected 3 shard files`);

  // The table opens sorted by PRIME's minFDE6, worst first.
  await page.waitForSelector('#runs-spacer .runs-row[data-filled=true]', { timeout: 30000 });
  const shown = await page.$$eval('#runs-spacer .runs-row[data-filled=true]', (rows) => rows
    .sort((a, b) => Number(a.dataset.row) - Number(b.dataset.row))
    .map((r) => ({ scene: r.dataset.scene, target: r.dataset.target, t0: Number(r.dataset.t0), cells: [...r.children].map((c) => c.textContent) })));
  const top = Math.min(5, shown.length);
  if (top < 5) fail(`only ${shown.length} rows drawn`);
  for (let i = 0; i < top; ++i) {
    const want = records[i];
    const got = shown[i];
    if (got.scene !== want.scene || got.target !== want.target || got.t0 !== want.t0)
      fail(`row ${i}: ${got.scene}/${got.target}/${got.t0}, the merged records' worst ${i + 1} is ${want.scene}/${want.target}/${want.t0}`);
    const minFDE6 = Number(got.cells[5]);
    if (Math.abs(minFDE6 - want.methods.prime.minFDE6) > 5e-4) fail(`row ${i}: minFDE6 shown ${minFDE6}, record ${want.methods.prime.minFDE6}`);
  }
  // The API behind the table gives the records' numbers exactly.
  const api = await page.evaluate(async () => (await (await fetch('/api/runs/R/samples?method=prime&sort=minFDE6&order=desc&limit=5')).json()).rows);
  for (let i = 0; i < top; ++i)
    for (const [k, v] of Object.entries(records[i].methods.prime))
      if (api[i].metrics.prime[k] !== v) fail(`API row ${i} prime.${k} = ${api[i].metrics.prime[k]}, record ${v}`);
  console.log(`table: top ${top} rows equal the merged records (worst minFDE6 ${records[0].methods.prime.minFDE6})`);

  // The headline per initial-speed band: each band's rows count the merged records whose
  // target starts in it (pipeline/training_domain.h's edges) and give their mean MR6.
  await page.selectOption('#runs-group', 'speed');
  await page.waitForSelector('.runs-headline[data-group=speed]');
  const bandOf = (v) => [3, 6, 10, 20].filter((edge) => v >= edge).length;
  const bandRows = await page.$$eval('.runs-headline tr[data-method=prime]', (rows) => rows
    .map((r) => ({ group: r.dataset.group, cells: [...r.children].map((c) => c.textContent) })));
  const bands = bandRows.filter((r) => r.group !== 'all');
  if (bands.length < 2) fail(`the headline per initial speed has ${bands.length} bands: ${JSON.stringify(bandRows)}`);
  let lastEdge = -1;
  for (const row of bands) {
    const low = parseFloat(row.group);
    if (!(low > lastEdge)) fail(`bands out of speed order: ${bands.map((b) => b.group).join(', ')}`);
    lastEdge = low;
    const inBand = records.filter((r) => bandOf(r.initial_speed_mps) === bandOf(low));
    if (Number(row.cells[1]) !== inBand.length) fail(`band ${row.group}: n ${row.cells[1]}, ${inBand.length} records start in it`);
    const mr6 = inBand.reduce((sum, r) => sum + r.methods.prime.MR6, 0) / inBand.length;
    // Columns: band, n, training share, method, minADE6, minFDE6, MR6, ...
    if (Math.abs(Number(row.cells[6]) - mr6) > 5e-4) fail(`band ${row.group}: MR6 ${row.cells[6]}, records ${mr6}`);
  }
  // Beside each band, the model's training share; this run was made on data without the
  // model's training scenes, so the page says it does not know, and why.
  const domainNote = await page.textContent('#runs-domain-note');
  const detail = await page.evaluate(async () => (await (await fetch('/api/runs/R')).json()).training_domain);
  if (!detail.unknown || !domainNote.includes(detail.unknown)) fail(`training-domain note '${domainNote}', the run's ${JSON.stringify(detail)}`);
  if (bands.some((b) => b.cells[2] !== '?')) fail(`a band shows a training share the run does not know: ${JSON.stringify(bands)}`);
  console.log(`headline per initial speed: ${bands.map((b) => `${b.group} n=${b.cells[1]}`).join(', ')}; ${domainNote}`);
  await page.selectOption('#runs-group', 'source');

  // The worst row opens in the interactive view, the run's numbers beside the live re-run.
  const worst = records[0];
  await page.click('#runs-spacer .runs-row[data-row="0"]');
  await page.waitForSelector('body[data-run-sample-ms]', { timeout: 30000 });
  const openMs = Number(await page.getAttribute('body', 'data-run-sample-ms'));
  const title = await page.textContent('#scene-title');
  if (!title.includes(worst.scene)) fail(`the view shows '${title}', expected scene ${worst.scene}`);
  const hash = await page.evaluate(() => location.hash);
  if (!hash.includes(`target=${worst.target}`) || !hash.includes(`t0=${worst.t0}`)) fail(`the view's link ${hash} is not the worst sample`);
  if (await page.isVisible('#runs-panel')) fail('the runs panel still covers the view');
  const runRow = await page.textContent('#run-sample-metrics tr[data-method=prime] td.num');
  if (Math.abs(Number(runRow) - worst.methods.prime.minFDE6) > 5e-4) fail(`run card minFDE6 ${runRow}, record ${worst.methods.prime.minFDE6}`);
  if (!(await page.locator('#run-sample-metrics tr[data-method=live]').count())) fail('no live re-run beside the run\'s numbers');
  const note = await page.textContent('#run-sample-note');
  console.log(`worst row opened in the view in ${openMs} ms (click to the live re-run drawn); ${note}`);
  if (!note.startsWith('reproduced')) fail(`the run's prediction re-made with its tunables does not give the file's numbers: ${note}`);

  fs.mkdirSync(artifactDir, { recursive: true });
  await page.screenshot({ path: path.join(artifactDir, 'runs.png') });
  await page.click('#run-sample-back');
  await page.screenshot({ path: path.join(artifactDir, 'runs_table.png') });
  if (pageErrors.length) fail(`page errors:\n${pageErrors.join('\n')}`);
  console.log('PASS');
} catch (e) {
  console.error(`FAIL: ${e.message}`);
  exitCode = 1;
} finally {
  if (context) await context.close();
  if (serverProcess) serverProcess.kill();
  fs.rmSync(userDataDir, { recursive: true, force: true });
  fs.rmSync(work, { recursive: true, force: true });
}
process.exit(exitCode);
