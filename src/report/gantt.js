// cellsched report, part 3 of 5: the Gantt chart. One row per robot with its move, dwell, wait and
// rest segments, task ids and configuration labels, the robot that sets T marked, contacts in red
// and a playhead that follows the replay; clicking or dragging on the chart seeks the replay.
'use strict';
CS.svgNS = 'http://www.w3.org/2000/svg';

/** An SVG element with attributes, appended to `parent` when given. */
CS.svg = function (tag, attrs, parent) {
  const el = document.createElementNS(CS.svgNS, tag);
  for (const [k, v] of Object.entries(attrs || {})) el.setAttribute(k, v);
  if (parent) parent.appendChild(el);
  return el;
};

/** A colour `amount` (0…1) of the way from `hex` to black. */
CS.darker = function (hex, amount) {
  const n = parseInt(hex.slice(1), 16);
  const f = (c) => Math.round(c * (1 - amount));
  return 'rgb(' + f(n >> 16) + ',' + f((n >> 8) & 255) + ',' + f(n & 255) + ')';
};

/** "Nice" tick step for a span of `span` seconds and about `count` ticks. */
CS.tickStep = function (span, count) {
  const raw = span / Math.max(1, count), mag = Math.pow(10, Math.floor(Math.log10(raw)));
  for (const m of [1, 2, 5, 10]) if (raw <= m * mag) return m * mag;
  return 10 * mag;
};

/** Gantt geometry: widths, row height, time → x. */
CS.ganttLayout = function () {
  const L = { width: 1200, left: 170, right: 20, top: 22, row: 38, gap: 8 };
  L.plot = L.width - L.left - L.right;
  L.T = CS.T > 0 ? CS.T : 1;
  L.x = (t) => L.left + (t / L.T) * L.plot;
  L.t = (x) => Math.min(L.T, Math.max(0, ((x - L.left) / L.plot) * L.T));
  L.height = L.top + CS.data.robots.length * (L.row + L.gap) + 4;
  return L;
};

/** The time axis with ticks along the top. */
CS.ganttAxis = function (svg, L) {
  const axis = CS.svg('g', { class: 'axis' }, svg);
  const step = CS.tickStep(L.T, 10);
  for (let t = 0; t <= L.T + 1e-9; t += step) {
    CS.svg('line', { class: 'grid-line', x1: L.x(t), x2: L.x(t), y1: L.top - 4, y2: L.height }, axis);
    const label = CS.svg('text', { x: L.x(t), y: L.top - 8, 'text-anchor': 'middle' }, axis);
    label.textContent = (Math.round(t * 1000) / 1000) + ' s';
  }
};

/** The segments, labels and name of robot r in its row. */
CS.ganttRow = function (svg, L, r) {
  const robot = CS.data.robots[r];
  const y = L.top + r * (L.row + L.gap);
  const row = CS.svg('g', { class: 'gantt-row', 'data-robot': r }, svg);
  const name = CS.svg('text', { class: 'robot-name', x: 4, y: y + 15 }, row);
  name.textContent = robot.name;
  const info = CS.svg('text', { x: 4, y: y + 30, class: robot.sets_T ? 'sets-t' : '' }, row);
  info.textContent = robot.tour.length === 0 ? 'no visits: rests at home'
    : 't = ' + CS.fmt(robot.cycle_time) + ' s' + (robot.sets_T ? '  ★ sets T' : '');
  if (robot.tour.length === 0) row.setAttribute('data-empty', 'true');
  const fills = { move: robot.colour, dwell: CS.darker(robot.colour, 0.45) };
  for (const iv of robot.intervals) {
    const rect = CS.svg('rect', { class: 'segment ' + iv.kind, x: L.x(iv.start), y: y + 6,
                                  width: Math.max(0.5, L.x(iv.end) - L.x(iv.start)), height: L.row - 12 }, row);
    if (fills[iv.kind]) rect.setAttribute('fill', fills[iv.kind]);
    const title = CS.svg('title', {}, rect);
    const what = iv.kind === 'move' ? iv.from_task + ' → ' + iv.to_task + ' (' + iv.label + ')'
                                    : 'task ' + iv.from_task + ' (' + iv.label + ')';
    title.textContent = iv.kind + ' ' + what + ': ' + CS.fmt(iv.start) + '–' + CS.fmt(iv.end) + ' s';
  }
  for (const v of robot.tour) {
    const text = CS.svg('text', { class: 'visit-label', x: L.x(v.arrive) + 2, y: y + 4 }, row);
    text.textContent = v.task + '·' + v.label;
  }
  return row;
};

/** Red marks on both robots' rows for every contact. */
CS.ganttContacts = function (svg, L) {
  const g = CS.svg('g', { class: 'contacts' }, svg);
  for (const c of CS.data.contacts) {
    for (const r of c.robots) {
      const y = L.top + r * (L.row + L.gap);
      const x0 = L.x(c.start), w = Math.max(3, L.x(c.end) - x0);
      const rect = CS.svg('rect', { class: 'contact', x: x0 - (w <= 3 ? 1.5 : 0), y: y + 2,
                                    width: w, height: L.row - 4 }, g);
      rect.setAttribute('fill', '#e00000');
    }
  }
};

/** The chart in `host`; `onSeek(t)` is called when the user clicks or drags on it. */
CS.makeGantt = function (host, onSeek) {
  const L = CS.ganttLayout();
  const svg = CS.svg('svg', { viewBox: '0 0 ' + L.width + ' ' + L.height, id: 'gantt-svg' }, host);
  CS.ganttAxis(svg, L);
  CS.data.robots.forEach((_, r) => CS.ganttRow(svg, L, r));
  CS.ganttContacts(svg, L);
  const playhead = CS.svg('line', { class: 'playhead', y1: L.top - 4, y2: L.height }, svg);
  const toTime = (ev) => {
    const box = svg.getBoundingClientRect();
    return L.t(((ev.clientX - box.left) / box.width) * L.width);
  };
  let dragging = false;
  svg.addEventListener('pointerdown', (ev) => { dragging = true; onSeek(toTime(ev)); });
  svg.addEventListener('pointermove', (ev) => { if (dragging) onSeek(toTime(ev)); });
  window.addEventListener('pointerup', () => { dragging = false; });
  CS.ganttLegend(document.getElementById('legend'));
  return {
    svg, layout: L,
    setTime(t) { playhead.setAttribute('x1', L.x(t)); playhead.setAttribute('x2', L.x(t)); },
  };
};

/** The legend under the chart: the robots by name and colour, then the kinds of segment. */
CS.ganttLegend = function (host) {
  if (!host) return;
  const first = CS.data.robots.length ? CS.data.robots[0].colour : '#1f77b4';
  const items = CS.data.robots.map((r) => [r.name, r.colour]).concat(
    [['move', first], ['dwell', CS.darker(first, 0.45)], ['wait', '#f3d36b'], ['rest', '#e4e4e4'],
     ['contact', '#e00000']]);
  host.innerHTML = '';
  for (const [name, colour] of items) {
    const span = document.createElement('span');
    const swatch = document.createElement('i');
    swatch.style.background = colour;
    span.append(swatch, name);
    host.appendChild(span);
  }
  const note = document.createElement('span');
  note.textContent = 'labels: task·configuration at arrival; move and dwell in the robot’s colour';
  host.appendChild(note);
};
