// What every real-browser test shares: its arguments and skip rules, `prime serve` started
// on a free loopback port (the URL read from what it prints), and Debian's Chromium
// launched headless with the flags this machine's closed network needs.
import { spawn } from 'node:child_process';
import fs from 'node:fs';

export const SKIP = 77;

export function fail(message) {
  throw new Error(message);
}

// PRIME_EXE SOURCE_DIR ARTIFACT_DIR from the command line, and playwright's chromium; exits
// 2 on a usage error and SKIP when Chromium or playwright-core is missing.
export async function browserTestSetup(scriptName) {
  const [primeExe, sourceDir, artifactDir] = process.argv.slice(2);
  const chromiumPath = process.env.PRIME_CHROMIUM || '/usr/bin/chromium';
  if (!primeExe || !sourceDir || !artifactDir) {
    console.error(`usage: node ${scriptName} PRIME_EXE SOURCE_DIR ARTIFACT_DIR`);
    process.exit(2);
  }
  if (!fs.existsSync(chromiumPath)) {
    console.log(`SKIP: ${chromiumPath} not found (apt-get install chromium)`);
    process.exit(SKIP);
  }
  let chromium;
  try {
    ({ chromium } = await import('playwright-core'));
  } catch {
    console.log('SKIP: playwright-core is not installed (cd tests/browser && npm ci)');
    process.exit(SKIP);
  }
  return { primeExe, sourceDir, artifactDir, chromiumPath, chromium };
}

// Starts `prime serve ARGS` and resolves once its stdout prints a URL matching urlPattern
// (group 1 is the URL); rejects after 60 s or when the server exits first.
export async function startServer(primeExe, args, { cwd, env = process.env, urlPattern }) {
  const server = spawn(primeExe, ['serve', ...args], { cwd, env, stdio: ['ignore', 'pipe', 'pipe'] });
  const log = [];
  server.stderr.on('data', (d) => log.push(d.toString()));
  const url = await new Promise((resolve, reject) => {
    let out = '';
    const timer = setTimeout(() => reject(new Error(`prime serve printed no URL in 60 s:\n${out}\n${log.join('')}`)), 60000);
    server.stdout.on('data', (d) => {
      out += d.toString();
      const m = out.match(urlPattern);
      if (m) { clearTimeout(timer); resolve(m[1]); }
    });
    server.on('exit', (code) => { clearTimeout(timer); reject(new Error(`prime serve exited with ${code}:\n${out}\n${log.join('')}`)); });
  });
  return { server, url, log };
}

// Chromium flags as ../shared/STACK.md measured them: without the background-networking
// ones Chromium keeps trying hosts this machine cannot reach.
export const CHROMIUM_ARGS = ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run',
  '--disable-background-networking', '--disable-component-update', '--disable-sync'];

// The number of predictions the page has drawn so far (app.js counts them in body's
// data-drawn), and a wait for one more than `after` with the page idle again.
export async function drawnCount(page) {
  return Number(await page.evaluate(() => document.body.dataset.drawn || 0));
}
export async function waitForDraw(page, after, timeout = 30000) {
  await page.waitForFunction((n) => Number(document.body.dataset.drawn || 0) > n && document.body.dataset.busy !== 'true',
    after, { timeout });
}

// The colour [r, g, b] of the canvas at CSS pixel (x, y) of its own box.
export async function canvasPixel(page, selector, x, y) {
  return page.evaluate(([sel, px, py]) => {
    const canvas = document.querySelector(sel);
    const k = canvas.width / canvas.getBoundingClientRect().width;
    return Array.from(canvas.getContext('2d').getImageData(Math.round(px * k), Math.round(py * k), 1, 1).data.slice(0, 3));
  }, [selector, x, y]);
}

// POST /api/predict from the test itself (the numbers the page must agree with).
export async function predictFromTest(url, body) {
  const reply = await fetch(`${url}api/predict`, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) });
  return { status: reply.status, body: await reply.json() };
}
