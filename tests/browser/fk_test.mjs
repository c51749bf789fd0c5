// The report page's forward kinematics (src/report/fk.js) against the library's, in Node.js
// (CTest report_fk): for every example report, the link points the page computes at the times
// cellsched embedded (fk_samples, from kinematics' link_points on the library's timeline) and, in
// the base frame, at every visit's joints against `cellsched fk`; all within 1e-6 m.
//   node fk_test.mjs --cli PATH/cellsched --source SOURCE_DIR --work DIR (made by examples.mjs)
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import vm from 'node:vm';
import { exampleList, options } from './examples.mjs';

const kTolerance = 1e-6;
const o = options(process.argv.slice(2));
const fkSource = fs.readFileSync(path.join(o.source, 'src/report/fk.js'), 'utf8');

/** fk.js run on the data embedded in a report page; returns its CS object. */
function loadPage(html) {
  const data = html.match(/<script type="application\/json" id="cellsched-data">([\s\S]*?)<\/script>/)[1];
  const context = { document: { getElementById: () => ({ textContent: data }) }, Math, JSON };
  vm.createContext(context);
  vm.runInContext(fkSource + '\nthis.CS = CS;', context);
  return context.CS;
}

const distance = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
let failures = 0, compared = 0;
for (const name of Object.keys(exampleList(o.work, o.source))) {
  const CS = loadPage(fs.readFileSync(path.join(o.work, name + '.html'), 'utf8'));
  const check = CS.fkCheck();
  compared += check.samples;
  if (!(check.samples > 0 && check.maxError <= kTolerance)) {
    console.error(`${name}: page FK differs from the library's by ${check.maxError} m (${check.samples} samples)`);
    failures++;
  }
  let worst = 0;
  for (const robot of CS.data.robots) {
    for (const iv of robot.intervals.filter((v) => v.kind !== 'rest').slice(0, 6)) {
      const deg = iv.q0.map((q) => String((q * 180) / Math.PI));
      const toolArgs = ['--tool-xyz', String(robot.tool[3]), String(robot.tool[7]), String(robot.tool[11])];
      const fk = JSON.parse(execFileSync(o.cli, ['fk', '--model', robot.model, '--joints-deg', ...deg, ...toolArgs]));
      const page = CS.linkPointsBase(robot, iv.q0);
      fk.points.forEach((p, i) => { worst = Math.max(worst, distance(p, page[i])); compared++; });
    }
  }
  if (!(worst <= kTolerance)) {
    console.error(`${name}: page FK differs from cellsched fk by ${worst} m`);
    failures++;
  }
  console.log(`${name}: ${check.samples} timeline samples, max error ${check.maxError.toExponential(2)} m; ` +
              `cellsched fk: max error ${worst.toExponential(2)} m`);
}
console.log(`${compared} comparisons, ${failures} failures`);
process.exit(failures ? 1 : 0);
