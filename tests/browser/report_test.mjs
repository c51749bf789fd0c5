// The HTML report in a real browser (CTest report_browser): Debian's chromium, headless, driven by
// playwright-core (never a downloaded browser). Every example report (examples.mjs) is opened from
// file:// with every non-file request aborted and counted; after the page's ready flag it checks:
// no console error, no request, the 3D canvas not blank, one Gantt row per robot, the page's FK
// equal to the library's, two times during a move giving different pictures, clicking the Gantt
// chart seeking the replay, and the colliding schedule red at its contact time (link colours and
// pixels). Saves a screenshot of the N = 18 report to --screenshot, and to --docs-screenshot
// (docs/img/report.png, which the README shows) where that file is missing or the environment has
// CELLSCHED_UPDATE_SCREENSHOT=1: software rendering differs in a few pixels from run to run, so
// a plain test run leaves the committed picture alone.
//   node report_test.mjs --source SOURCE_DIR --work DIR [--screenshot PNG] [--docs-screenshot PNG]
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { exampleList, options } from './examples.mjs';

const o = options(process.argv.slice(2));
const kMaxBytes = 5 * 1024 * 1024;
let failures = 0;
/** Records a failed check. */
function expect(ok, what) {
  if (!ok) { console.error('FAIL: ' + what); failures++; }
}

/** Pixel statistics of the 3D canvas: non-background pixels, contact-red pixels, and pixels changed
 *  since the previous capture (kept in the page, so that no image crosses to Node.js). */
async function canvasPixels(page) {
  return page.evaluate(() => {
    const src = document.querySelector('#viewport canvas');
    const c = document.createElement('canvas');
    c.width = src.width; c.height = src.height;
    const g = c.getContext('2d');
    g.drawImage(src, 0, 0);
    const px = g.getImageData(0, 0, c.width, c.height).data;
    const before = window.__previousPixels;
    let drawn = 0, red = 0, changed = 0;
    for (let i = 0; i < px.length; i += 4) {
      const r = px[i], gr = px[i + 1], b = px[i + 2];
      if (Math.abs(r - 0xf4) + Math.abs(gr - 0xf6) + Math.abs(b - 0xf8) > 12) drawn++;
      if (r > 110 && gr < 50 && b < 50) red++;
      if (before && before.length === px.length &&
          Math.abs(r - before[i]) + Math.abs(gr - before[i + 1]) + Math.abs(b - before[i + 2]) > 30) changed++;
    }
    window.__previousPixels = px;
    return { drawn, red, changed, total: px.length / 4 };
  });
}

/** Opens one report from file:// with the network blocked; returns the page and its counters. */
async function openReport(context, file) {
  const page = await context.newPage();
  const seen = { errors: [], requests: [] };
  page.on('console', (m) => { if (m.type() === 'error') seen.errors.push(m.text()); });
  page.on('pageerror', (e) => seen.errors.push(String(e)));
  await page.route('**/*', (route) => {
    const url = route.request().url();
    if (url.startsWith('file:')) return route.continue();
    seen.requests.push(url);
    return route.abort();
  });
  page.on('request', (r) => { if (!r.url().startsWith('file:')) seen.requests.push(r.url()); });
  await page.goto('file://' + file);
  await page.waitForFunction(() => window.cellschedReport && window.cellschedReport.ready, null, { timeout: 30000 });
  return { page, seen };
}

/** The longest move of any robot: [start, end]. */
async function longestMove(page) {
  return page.evaluate(() => {
    let best = null;
    for (const c of CS.data.robots) for (const iv of c.intervals)
      if (iv.kind === 'move' && (!best || iv.end - iv.start > best[1] - best[0])) best = [iv.start, iv.end];
    return best;
  });
}

/** Every check on one report. */
async function checkReport(context, name, file) {
  const { page, seen } = await openReport(context, file);
  const info = await page.evaluate(() => ({ robots: CS.data.robots.length, rows: window.cellschedReport.ganttRows(),
                                           fk: window.cellschedReport.fkCheck(), T: window.cellschedReport.T }));
  expect(info.rows === info.robots && info.robots >= 2, `${name}: ${info.rows} Gantt rows for ${info.robots} robots`);
  expect(info.fk.samples > 0 && info.fk.maxError <= 1e-6, `${name}: page FK off by ${info.fk.maxError} m`);
  const [m0, m1] = await longestMove(page);
  await page.evaluate((t) => window.cellschedReport.seek(t), m0 + 0.25 * (m1 - m0));
  const a = await canvasPixels(page);
  await page.evaluate((t) => window.cellschedReport.seek(t), m0 + 0.75 * (m1 - m0));
  const b = await canvasPixels(page);
  expect(a.drawn > 0.02 * a.total, `${name}: the 3D canvas is blank (${a.drawn} of ${a.total} pixels drawn)`);
  expect(b.changed > 200, `${name}: seeking within a move changed only ${b.changed} pixels`);
  const box = await page.locator('#gantt-svg').boundingBox();
  await page.mouse.click(box.x + box.width * 0.6, box.y + box.height * 0.7);
  const clicked = await page.evaluate(() => window.cellschedReport.time());
  expect(clicked > 0 && clicked < info.T, `${name}: clicking the Gantt chart did not seek (t = ${clicked})`);
  if (name === 'colliding') await checkContact(page, name);
  await checkRobots(page, name);
  expect(seen.errors.length === 0, `${name}: console errors: ${seen.errors.join(' | ')}`);
  expect(seen.requests.length === 0, `${name}: requests went out: ${seen.requests.join(' ')}`);
  console.log(`${name}: ${info.robots} robots, T = ${info.T.toFixed(3)} s, ${a.drawn} pixels drawn, ` +
              `${b.changed} changed, ${seen.requests.length} requests, ${seen.errors.length} console errors`);
  return page;
}

/** Every robot in its own colour and named in the legend; a robot with an empty tour shown resting
 *  at home: a Gantt row of one rest segment, its links at its home pose. */
async function checkRobots(page, name) {
  const r = await page.evaluate(() => {
    const legend = document.getElementById('legend').textContent;
    return CS.data.robots.map((robot, b) => {
      const row = document.querySelector(`#gantt-svg .gantt-row[data-robot="${b}"]`);
      const segments = [...row.querySelectorAll('rect.segment')].map((e) => e.getAttribute('class'));
      const home = CS.linkPointsBase(robot, robot.home).map((v) => CS.applyPose(robot.base, v));
      const now = window.cellschedReport.linkPoints(b, CS.T / 3);
      const offHome = Math.max(...home.map((p, i) => Math.hypot(p[0] - now[i][0], p[1] - now[i][1], p[2] - now[i][2])));
      return { colour: robot.colour, named: legend.includes(robot.name), empty: !robot.tour.length,
               segments, offHome, marked: row.getAttribute('data-empty') === 'true' };
    });
  });
  expect(new Set(r.map((x) => x.colour)).size === r.length, `${name}: robots share colours`);
  r.forEach((x, b) => {
    expect(x.named, `${name}: robot ${b} is not named in the legend`);
    if (!x.empty) return;
    expect(x.marked && x.segments.length === 1 && x.segments[0] === 'segment rest' && x.offHome < 1e-9,
           `${name}: robot ${b} has an empty tour but ${JSON.stringify(x)}`);
  });
  const idle = r.filter((x) => x.empty).length;
  if (name === 'line4') expect(idle === 2, `${name}: ${idle} robots at rest, expected 2`);
}

/** The colliding schedule: its touching links red at the contact time, in the picture too. */
async function checkContact(page, name) {
  const contacts = await page.evaluate(() => window.cellschedReport.contacts());
  expect(contacts.length > 0, `${name}: no contact in the report of a colliding schedule`);
  if (!contacts.length) return;
  const c = contacts[0], t = (c.start + c.end) / 2;
  const colours = await page.evaluate((tc) => window.cellschedReport.linkColours(tc), t);
  const [la, lb] = c.links[0];
  expect(colours[c.robots[0]][la] === '#e00000' && colours[c.robots[1]][lb] === '#e00000',
         `${name}: links ${la}/${lb} not red at t = ${t}: ${JSON.stringify(colours)}`);
  const atContact = await canvasPixels(page);
  const free = await page.evaluate(() => {
    for (let k = 0; k <= 200; k++) { const t = (k / 200) * CS.T; if (!CS.contactsAt(t).length) return t; }
    return null;
  });
  let redAfter = 0;
  if (free !== null) {
    await page.evaluate((tf) => window.cellschedReport.seek(tf), free);
    redAfter = (await canvasPixels(page)).red;
  }
  expect(atContact.red > 50 && redAfter === 0,
         `${name}: ${atContact.red} red pixels at the contact (t = ${t}), ${redAfter} without contact`);
  const ganttRed = await page.locator('#gantt-svg rect.contact').count();
  expect(ganttRed >= 2 * contacts.length, `${name}: ${ganttRed} red Gantt marks for ${contacts.length} contacts`);
  console.log(`${name}: contact at ${t.toFixed(3)} s, links ${JSON.stringify(c.links)}, ${atContact.red} red pixels`);
}

/** playwright-core from tests/browser/node_modules, with a clear message where it is missing. */
async function loadChromium() {
  try {
    return (await import('playwright-core')).chromium;
  } catch (e) {
    console.error('playwright-core is not installed: run scripts/setup.sh (npm ci in tests/browser)');
    throw e;
  }
}

async function main() {
  if (!fs.existsSync('/usr/bin/chromium')) throw new Error('/usr/bin/chromium missing: run scripts/setup.sh');
  const chromium = await loadChromium();
  const userData = fs.mkdtempSync(path.join(os.tmpdir(), 'cellsched-chromium-'));
  const context = await chromium.launchPersistentContext(userData, {
    executablePath: '/usr/bin/chromium', headless: true, viewport: { width: 1400, height: 1200 },
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
           '--disable-component-update', '--disable-sync', '--enable-unsafe-swiftshader'],
  });
  try {
    for (const name of Object.keys(exampleList(o.work, o.source))) {
      const file = path.join(o.work, name + '.html');
      const page = await checkReport(context, name, file);
      if (name === 'n18') {
        const bytes = fs.statSync(file).size;
        expect(bytes <= kMaxBytes, `n18: the report has ${bytes} bytes, more than 5 MB`);
        console.log(`n18: ${bytes} bytes`);
        await page.evaluate(() => window.cellschedReport.seek(window.cellschedReport.T * 0.4));
        if (o.screenshot) await page.screenshot({ path: o.screenshot, fullPage: false });
        const docs = o['docs-screenshot'];
        if (docs && (!fs.existsSync(docs) || process.env.CELLSCHED_UPDATE_SCREENSHOT === '1')) {
          await page.screenshot({ path: docs, fullPage: false });
          console.log('screenshot: ' + docs);
        }
      }
      await page.close();
    }
  } finally {
    await context.close();
    fs.rmSync(userData, { recursive: true, force: true });
  }
  console.log(failures ? `${failures} checks failed` : 'all checks passed');
  process.exit(failures ? 1 : 0);
}

await main();
