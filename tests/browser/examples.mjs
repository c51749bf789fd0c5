// Example reports for the report tests (CTest fixture report_examples): runs the cellsched CLI
// to make results of solve (two robots N = 8 with dwells; N = 18 with 2 islands and its
// history), exact, two-phase (mixed_cell: ABB and KUKA arms), a colliding schedule (solve
// --generations 0 on facing_pumas, whose random start collides, checked by evaluate) and two cells
// of more robots with schedules made from `inspect` and completed by `evaluate` (ring3: 3 arms;
// line4_welding: 4 arms, the welders doing every task they reach, so both grippers rest at home
// with empty tours), then writes a report of each.
//   node examples.mjs --cli PATH/cellsched --source SOURCE_DIR --work DIR
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';

/** Command-line options --name value as an object. */
export function options(argv) {
  const o = {};
  for (let i = 0; i < argv.length; i += 2) o[argv[i].replace(/^--/, '')] = argv[i + 1];
  return o;
}

/** The example reports: name → {config, result, html}. */
export function exampleList(work, source) {
  const cfg = (n) => path.join(source, 'configs', n);
  return {
    n8: { config: cfg('dwell_cell.json') },
    n18: { config: path.join(work, 'cell18.json') },
    colliding: { config: cfg('facing_pumas.json') },
    exact: { config: cfg('facing_pumas.json') },
    two_phase: { config: cfg('mixed_cell.json') },
    ring3: { config: cfg('ring3.json') },
    line4: { config: cfg('line4_welding.json') },
  };
}

/** A schedule of every task, each given to the first robot (by `prefer`, else config order) that
 *  reaches it, in its first valid configuration: `inspect --json` of the config. */
function handSchedule(inspect, prefer) {
  const robots = inspect.robots.map(() => ({ tour: [] }));
  for (const task of inspect.tasks) {
    const able = task.robots.map((r, b) => ({ r, b })).filter(({ r }) => r.valid_configs.length);
    able.sort((x, y) => Number(prefer(y.r.robot)) - Number(prefer(x.r.robot)));
    const { r, b } = able[0];
    robots[b].tour.push({ task: task.id, config: r.valid_configs[0].config });
  }
  return { robots };
}

function main() {
  const o = options(process.argv.slice(2));
  fs.rmSync(o.work, { recursive: true, force: true });
  fs.mkdirSync(o.work, { recursive: true });
  const run = (...args) => execFileSync(o.cli, args, { stdio: ['ignore', 'pipe', 'pipe'] }).toString();
  const list = exampleList(o.work, o.source);
  const out = (n) => path.join(o.work, n + '.result.json');
  run('generate', '--points', '18', '--seed', '7', '--out', list.n18.config);
  run('solve', list.n8.config, '--generations', '60', '--threads', '2', '--out', out('n8'));
  run('solve', list.n18.config, '--islands', '2', '--generations', '400', '--seed', '3',
      '--threads', '2', '--out', out('n18'));
  run('solve', list.colliding.config, '--generations', '0', '--population', '4', '--out', out('colliding_raw'));
  run('evaluate', list.colliding.config, out('colliding_raw'), '--out', out('colliding'));
  run('exact', list.exact.config, '--budget', '20', '--threads', '2', '--out', out('exact'));
  run('two-phase', list.two_phase.config, '--out', out('two_phase'));
  const hand = { ring3: () => false, line4: (name) => name.startsWith('welder') };
  for (const [name, prefer] of Object.entries(hand)) {
    const schedule = handSchedule(JSON.parse(run('inspect', '--json', list[name].config)), prefer);
    fs.writeFileSync(out(name + '_hand'), JSON.stringify(schedule));
    run('evaluate', list[name].config, out(name + '_hand'), '--out', out(name));
  }
  const idle = JSON.parse(fs.readFileSync(out('line4'), 'utf8')).robots.filter((r) => !r.tour.length);
  if (idle.length !== 2) throw new Error('line4: expected two robots with empty tours');
  const collisions = JSON.parse(fs.readFileSync(out('colliding'), 'utf8')).collisions;
  if (!(collisions > 0)) throw new Error('the colliding example has no collision');
  for (const [name, e] of Object.entries(list)) {
    run('report', out(name), '--config', e.config, '--out', path.join(o.work, name + '.html'));
  }
  console.log('examples: ' + Object.keys(list).join(', ') + ' in ' + o.work);
}

if (import.meta.url === 'file://' + process.argv[1]) main();
