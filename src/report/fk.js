// cellsched report, part 1 of 5: the data, the timeline and OPW forward kinematics (docs/model.md
// §1 link model, §2 timeline). Link points are checked against the library's own, embedded by
// cellsched as fk_samples, when the page opens (CS.fkCheck).
'use strict';
const CS = {};
CS.data = JSON.parse(document.getElementById('cellsched-data').textContent);
CS.T = CS.data.T;
CS.linkNames = ['column', 'shoulder', 'upper arm', 'forearm', 'tool'];

/** 3×3 matrix (row-major array of 9) times vector. */
CS.mulMV = function (m, v) {
  return [m[0] * v[0] + m[1] * v[1] + m[2] * v[2],
          m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
          m[6] * v[0] + m[7] * v[1] + m[8] * v[2]];
};

/** 3×3 matrix product. */
CS.mulMM = function (a, b) {
  const r = new Array(9);
  for (let i = 0; i < 3; i++)
    for (let j = 0; j < 3; j++)
      r[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
  return r;
};

/** A pose of 12 numbers (rotation rows each followed by the translation) applied to a point. */
CS.applyPose = function (p, v) {
  return [p[0] * v[0] + p[1] * v[1] + p[2] * v[2] + p[3],
          p[4] * v[0] + p[5] * v[1] + p[6] * v[2] + p[7],
          p[8] * v[0] + p[9] * v[1] + p[10] * v[2] + p[11]];
};

/** Rotation R_0c of the arm, from θ1 and θ2 + θ3 (kinematics.cpp r_0c). */
CS.r0c = function (t1, t23) {
  const s1 = Math.sin(t1), c1 = Math.cos(t1), s23 = Math.sin(t23), c23 = Math.cos(t23);
  return [c1 * c23, -s1, c1 * s23, s1 * c23, c1, s1 * s23, -s23, 0, c23];
};

/** Rotation of the spherical wrist, Rz(θ4)·Ry(θ5)·Rz(θ6). */
CS.rce = function (t4, t5, t6) {
  const s4 = Math.sin(t4), c4 = Math.cos(t4), s5 = Math.sin(t5), c5 = Math.cos(t5);
  const s6 = Math.sin(t6), c6 = Math.cos(t6);
  return [c4 * c5 * c6 - s4 * s6, -c4 * c5 * s6 - s4 * c6, c4 * s5,
          s4 * c5 * c6 + c4 * s6, -s4 * c5 * s6 + c4 * c6, s4 * s5,
          -s5 * c6, s5 * s6, c5];
};

/** Wrist centre in the base frame from θ1…θ3. */
CS.wristCentre = function (p, t1, t2, t3) {
  const psi3 = Math.atan2(p.a2, p.c3), k = Math.hypot(p.a2, p.c3);
  const cx1 = p.c2 * Math.sin(t2) + k * Math.sin(t2 + t3 + psi3) + p.a1, cy1 = p.b;
  const cz1 = p.c2 * Math.cos(t2) + k * Math.cos(t2 + t3 + psi3);
  return [cx1 * Math.cos(t1) - cy1 * Math.sin(t1), cx1 * Math.sin(t1) + cy1 * Math.cos(t1),
          cz1 + p.c1];
};

/** Link points P0…P5 in the base frame for joint values q (radians, the robot's convention). */
CS.linkPointsBase = function (robot, q) {
  const p = robot.opw;
  const t = q.map((v, j) => v * p.signs[j] - p.offsets[j]);
  const s1 = Math.sin(t[0]), c1 = Math.cos(t[0]);
  const rz = (x, y) => [c1 * x - s1 * y, s1 * x + c1 * y, 0];
  const pts = [[0, 0, 0], [0, 0, p.c1]];
  const sh = rz(p.a1, p.b);
  pts.push([sh[0], sh[1], sh[2] + p.c1]);
  const el = rz(p.a1 + p.c2 * Math.sin(t[1]), p.b);
  pts.push([el[0], el[1], p.c1 + p.c2 * Math.cos(t[1])]);
  const r = CS.mulMM(CS.r0c(t[0], t[1] + t[2]), CS.rce(t[3], t[4], t[5]));
  const wc = CS.wristCentre(p, t[0], t[1], t[2]);
  pts.push(wc);
  const flange = [wc[0] + p.c4 * r[2], wc[1] + p.c4 * r[5], wc[2] + p.c4 * r[8]];
  const tool = robot.tool;
  const off = CS.mulMV(r, [tool[3], tool[7], tool[11]]);
  pts.push([flange[0] + off[0], flange[1] + off[1], flange[2] + off[2]]);
  return pts;
};

/** The interval of a robot's timeline that holds time t (the first whose end is not before t). */
CS.intervalAt = function (robot, t) {
  const ivs = robot.intervals;
  let lo = 0, hi = ivs.length - 1;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if (t <= ivs[mid].end) hi = mid; else lo = mid + 1;
  }
  return ivs[lo];
};

/** Joint values of a robot at time t: linear in time during a move, held otherwise (at home for a
 *  robot without intervals). */
CS.jointsAt = function (robot, t) {
  if (!robot.intervals.length) return robot.home.slice();
  const iv = CS.intervalAt(robot, t);
  const moving = iv.kind === 'move';
  const u = moving ? Math.min(1, Math.max(0, (t - iv.start) / (iv.end - iv.start))) : 0;
  return iv.q0.map((a, j) => a + u * (iv.q1[j] - a));
};

/** World link points P0…P5 of robot index r at time t. */
CS.linkPointsAt = function (r, t) {
  const robot = CS.data.robots[r];
  return CS.linkPointsBase(robot, CS.jointsAt(robot, t)).map((v) => CS.applyPose(robot.base, v));
};

/** Largest distance (m) between the page's link points and the library's at the embedded times. */
CS.fkCheck = function () {
  let maxError = 0, samples = 0;
  CS.data.robots.forEach((robot, r) => {
    for (const s of robot.fk_samples) {
      const pts = CS.linkPointsAt(r, s.t);
      s.points.forEach((p, i) => {
        maxError = Math.max(maxError, Math.hypot(p[0] - pts[i][0], p[1] - pts[i][1], p[2] - pts[i][2]));
      });
      samples++;
    }
  });
  return { maxError, samples };
};

/** Contacts that hold at time t (a span of one sample is shown for ±half a contact step). */
CS.contactsAt = function (t) {
  const pad = 0.5e-3;
  return CS.data.contacts.filter((c) => t >= c.start - pad && t <= c.end + pad);
};

/** Per robot, per link: true where the link is in contact at time t. */
CS.contactLinksAt = function (t) {
  const red = CS.data.robots.map(() => [false, false, false, false, false]);
  for (const c of CS.contactsAt(t)) {
    for (const [i, j] of c.links) {
      red[c.robots[0]][i] = true;
      red[c.robots[1]][j] = true;
    }
  }
  return red;
};

/** Seconds with three decimals. */
CS.fmt = function (v, digits) {
  if (v === null || v === undefined) return '–';
  return Number(v).toFixed(digits === undefined ? 3 : digits);
};
