// cellsched report, part 4 of 5: the convergence chart (best and mean E per generation from the
// result's history, log scale, one line per island when there are islands) and the summary
// (T, E, collisions, unreachable, solver and settings, each robot's tour as a table).
'use strict';

/** Series to draw: [{name, colour, dash, points: [[generation, E]…]}]. */
CS.convergenceSeries = function (history) {
  const islands = history.length && Array.isArray(history[0].island_best) ? history[0].island_best.length : 0;
  const series = [];
  const palette = ['#1f77b4', '#ff9f1c', '#2ca02c', '#9467bd', '#17becf', '#8c564b', '#e377c2', '#bcbd22'];
  const pick = (f) => history.map((h, i) => [h.generation !== undefined ? h.generation : i, f(h)])
    .filter((p) => Number.isFinite(p[1]) && p[1] > 0);
  if (islands > 1) {
    for (let k = 0; k < islands; k++) {
      const colour = palette[k % palette.length];
      series.push({ name: 'island ' + k + ' best', colour, dash: '', points: pick((h) => h.island_best[k]) });
      series.push({ name: 'island ' + k + ' mean', colour, dash: '4 3', points: pick((h) => h.island_mean[k]) });
    }
  }
  series.push({ name: 'best', colour: '#000', dash: '', width: 2, points: pick((h) => h.best) });
  series.push({ name: 'mean', colour: '#555', dash: '6 3', width: 1.5, points: pick((h) => h.mean) });
  return series.filter((s) => s.points.length);
};

/** Log-scale axes of the chart: returns x(g), y(E) and draws decade ticks. */
CS.convergenceAxes = function (svg, box, series) {
  const all = series.flatMap((s) => s.points);
  const g0 = Math.min(...all.map((p) => p[0])), g1 = Math.max(...all.map((p) => p[0]), g0 + 1);
  let e0 = Math.log10(Math.min(...all.map((p) => p[1]))), e1 = Math.log10(Math.max(...all.map((p) => p[1])));
  if (e1 - e0 < 0.1) { e0 -= 0.05; e1 += 0.05; }
  const x = (g) => box.left + ((g - g0) / (g1 - g0)) * (box.width - box.left - box.right);
  const y = (e) => box.top + (1 - (Math.log10(e) - e0) / (e1 - e0)) * (box.height - box.top - box.bottom);
  const axis = CS.svg('g', { class: 'axis' }, svg);
  const decades = e1 - e0 > 1.5;
  const step = decades ? Math.max(1, Math.ceil((e1 - e0) / 6)) : (e1 - e0) / 5;
  for (let v = decades ? Math.ceil(e0) : e0; v <= e1 + 1e-9; v += step) {
    const yv = y(10 ** v);
    CS.svg('line', { class: 'grid-line', x1: box.left, x2: box.width - box.right, y1: yv, y2: yv }, axis);
    const t = CS.svg('text', { x: box.left - 4, y: y(10 ** v) + 4, 'text-anchor': 'end' }, axis);
    t.textContent = decades ? '1e' + v : (10 ** v).toPrecision(4);
  }
  const gstep = CS.tickStep(g1 - g0, 8);
  for (let g = Math.ceil(g0 / gstep) * gstep; g <= g1; g += gstep) {
    const t = CS.svg('text', { x: x(g), y: box.height - box.bottom + 14, 'text-anchor': 'middle' }, axis);
    t.textContent = String(g);
  }
  const label = CS.svg('text', { x: box.width / 2, y: box.height - 2, 'text-anchor': 'middle' }, axis);
  label.textContent = 'generation (E, log scale)';
  return { x, y };
};

/** The convergence chart in `host`, or a note where the result has no history. */
CS.makeConvergence = function (host) {
  const history = CS.data.history;
  if (!Array.isArray(history) || !history.length) {
    host.textContent = 'This result has no history (exact, two-phase and evaluate results have none).';
    return;
  }
  const series = CS.convergenceSeries(history);
  const box = { width: 560, height: 300, left: 64, right: 110, top: 10, bottom: 34 };
  const svg = CS.svg('svg', { viewBox: '0 0 ' + box.width + ' ' + box.height, id: 'convergence-svg' }, host);
  const { x, y } = CS.convergenceAxes(svg, box, series);
  series.forEach((s, i) => {
    const d = s.points.map((p, k) => (k ? 'L' : 'M') + x(p[0]).toFixed(1) + ' ' + y(p[1]).toFixed(1)).join('');
    CS.svg('path', { d, fill: 'none', stroke: s.colour, 'stroke-width': s.width || 1,
                     'stroke-dasharray': s.dash, class: 'series' }, svg);
    const ly = box.top + 10 + i * 13;
    if (ly > box.height - box.bottom) return;
    CS.svg('line', { x1: box.width - box.right + 6, x2: box.width - box.right + 24, y1: ly, y2: ly,
                     stroke: s.colour, 'stroke-dasharray': s.dash, 'stroke-width': s.width || 1 }, svg);
    const t = CS.svg('text', { x: box.width - box.right + 28, y: ly + 4, 'font-size': 10 }, svg);
    t.textContent = s.name;
  });
};

/** An HTML table from a header row and body rows; cells in `textColumns` are left-aligned. */
CS.table = function (header, rows, textColumns) {
  const table = document.createElement('table');
  const tr = table.insertRow();
  header.forEach((h, i) => {
    const th = document.createElement('th');
    th.textContent = h;
    if (textColumns && textColumns.includes(i)) th.className = 'text';
    tr.appendChild(th);
  });
  for (const row of rows) {
    const r = table.insertRow();
    row.forEach((v, i) => {
      const td = r.insertCell();
      td.textContent = v;
      if (textColumns && textColumns.includes(i)) td.className = 'text';
    });
  }
  return table;
};

/** Settings of the search block as "key: value" text. */
CS.settingsText = function (search) {
  if (!search || typeof search !== 'object') return '–';
  return Object.entries(search).filter(([k]) => k !== 'solver')
    .map(([k, v]) => k + ': ' + (typeof v === 'object' ? JSON.stringify(v) : v)).join(', ');
};

/** The summary in `host`: headline numbers, then one tour table per robot. */
CS.makeSummary = function (host) {
  const s = CS.data.summary;
  const search = s.search || {};
  const rows = [['T (cycle time)', CS.fmt(s.cycle_time_s) + ' s'], ['E (objective)', String(s.objective)],
                ['collisions', String(s.collisions)], ['unreachable', String(s.unreachable)],
                ['status', s.status || '–'], ['solver', search.solver || '–'],
                ['settings', CS.settingsText(search)],
                ['collision model', 'enabled: ' + s.collision.enabled + ', penalty ct: ' + s.collision.penalty +
                                    ', clearance: ' + s.collision.clearance_m + ' m']];
  if (s.obstacle_collisions !== undefined) rows.splice(3, 0, ['obstacle collisions', String(s.obstacle_collisions)]);
  const grid = CS.table(['', ''], rows, [1]);
  grid.className = 'summary-grid';
  grid.deleteRow(0);
  host.appendChild(grid);
  const differs = (a, b) => Math.abs(a - b) > 1e-9 * Math.max(1, b);
  if (typeof s.file_objective === 'number' && differs(s.file_objective, s.objective)) {
    const w = document.createElement('p');
    w.className = 'warning';
    w.textContent = 'The result file says E = ' + s.file_objective +
                    '; recomputed from its tours: ' + s.objective + '.';
    host.appendChild(w);
  }
  CS.data.robots.forEach((robot) => {
    const h = document.createElement('h3');
    h.textContent = robot.name + ' (' + robot.model + '), t = ' + CS.fmt(robot.cycle_time) + ' s' +
                    (robot.sets_T ? ', sets T' : '') +
                    (robot.unreachable_tasks.length ? ', unreachable: ' + robot.unreachable_tasks.join(' ') : '');
    h.style.color = robot.colour;
    host.appendChild(h);
    if (!robot.tour.length) {
      const idle = document.createElement('p');
      idle.className = 'hint';
      idle.textContent = 'No visits: the robot rests at home for the whole cycle.';
      host.appendChild(idle);
      return;
    }
    host.appendChild(CS.table(['task', 'config', 'arrive (s)', 'depart (s)', 'wait (s)'],
      robot.tour.map((v) => [v.task, v.label, CS.fmt(v.arrive), CS.fmt(v.depart), CS.fmt(v.wait)]), [1]));
  });
};
