// The dashboard of `cellsched serve` in a real browser (CTest serve_dashboard): Debian's chromium,
// headless, driven by playwright-core. Starts a server on a free loopback port, submits a long job
// through the API, opens the page and checks: it lists the job, its generation changes while it
// runs, the result link answers, the stop button stops it, and the page made no request to any
// other origin and logged no error. Saves a screenshot to --screenshot.
//   node dashboard_test.mjs --cli CELLSCHED --source SOURCE_DIR [--screenshot PNG]
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { options } from './examples.mjs';

const o = options(process.argv.slice(2));
let failures = 0;
function expect(ok, what) {
  if (!ok) { console.error('FAIL: ' + what); failures++; }
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

/** `cellsched serve` on port 0; resolves to {proc, base} once it logs its address. */
function startServer(data) {
  const proc = spawn(o.cli, ['serve', '--listen', '127.0.0.1:0', '--data', data], { stdio: ['ignore', 'pipe', 'pipe'] });
  return new Promise((resolve, reject) => {
    let log = '';
    const timer = setTimeout(() => reject(new Error('serve did not start: ' + log)), 20000);
    const onData = (chunk) => {
      log += chunk;
      const m = log.match(/listening on (http:\/\/127\.0\.0\.1:\d+)/);
      if (m) { clearTimeout(timer); resolve({ proc, base: m[1] }); }
    };
    proc.stdout.on('data', onData);
    proc.stderr.on('data', onData);
    proc.on('exit', (code) => reject(new Error('serve exited with ' + code + ': ' + log)));
  });
}

async function main() {
  const work = fs.mkdtempSync(path.join(os.tmpdir(), 'cellsched-dashboard-'));
  const { proc, base } = await startServer(path.join(work, 'data'));
  const { chromium } = await import('playwright-core');
  const context = await chromium.launchPersistentContext(path.join(work, 'chromium'), {
    executablePath: '/usr/bin/chromium', headless: true, viewport: { width: 1300, height: 500 },
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
           '--disable-component-update', '--disable-sync'],
  });
  try {
    const config = JSON.parse(fs.readFileSync(path.join(o.source, 'configs', 'paper_case1.json'), 'utf8'));
    const options = { generations: 1000000, population: 30, islands: 2, migrants: 3 };
    const created = await (await fetch(base + '/jobs', {
      method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify({ config, options }),
    })).json();
    const page = await context.newPage();
    const errors = [], foreign = [];
    page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
    page.on('pageerror', (e) => errors.push(String(e)));
    page.on('request', (r) => { if (!r.url().startsWith(base)) foreign.push(r.url()); });
    await page.goto(base + '/');
    const row = page.locator(`tr.job[data-id="${created.id}"]`);
    await row.waitFor({ timeout: 10000 });
    const generation = row.locator('[data-field="generation"]');
    const first = await generation.textContent();
    await sleep(2500);
    const second = await generation.textContent();
    expect(first !== second, `the generation changes (${first} → ${second})`);
    expect((await row.locator('[data-field="status"]').textContent()) === 'running', 'the job runs');
    const href = await row.locator('a', { hasText: 'result' }).getAttribute('href');
    expect(href === `/jobs/${created.id}/result`, 'links to its result: ' + href);
    const result = await page.evaluate(async (h) => (await fetch(h)).status, href);
    expect(result === 200, 'the result link answers 200, got ' + result);
    if (o.screenshot) await page.screenshot({ path: o.screenshot });
    await row.locator('button.stop').click();
    await page.waitForFunction((id) => {
      const cell = document.querySelector(`tr.job[data-id="${id}"] [data-field="status"]`);
      return cell && cell.textContent === 'interrupted';
    }, created.id, { timeout: 10000 });
    expect(errors.length === 0, 'console errors: ' + errors.join('; '));
    expect(foreign.length === 0, 'requests to other origins: ' + foreign.join(', '));
    console.log(`dashboard: job ${created.id} listed, generation ${first} → ${second}, stopped`);
  } finally {
    await context.close();
    proc.kill('SIGTERM');
    fs.rmSync(work, { recursive: true, force: true });
  }
  if (failures) process.exit(1);
}

main().catch((e) => { console.error(e); process.exit(1); });
