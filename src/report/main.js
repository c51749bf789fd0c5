// cellsched report, part 5 of 5: the player (play, pause, scrub over [0, T], speed, loop) that
// keeps the 3D view, the Gantt playhead and the clock on one time, and the hooks the browser
// tests use (window.cellschedReport).
'use strict';

/** The page: builds every part, then runs the animation loop. */
CS.start = function () {
  const d = CS.data;
  document.getElementById('title').textContent = 'cellsched report: ' + (d.cell || 'cell');
  document.getElementById('headline').textContent =
    'T = ' + CS.fmt(d.summary.cycle_time_s) + ' s, E = ' + d.summary.objective + ', collisions ' +
    d.summary.collisions + ', unreachable ' + d.summary.unreachable + ', ' + d.robots.length +
    ' robots, ' + d.tasks.length + ' tasks' +
    (d.summary.search && d.summary.search.solver ? ', solver ' + d.summary.search.solver : '');
  const view = CS.makeScene(document.getElementById('viewport'));
  CS.addFloor(view);
  CS.addRobots(view);
  CS.addTasks(view);
  CS.addObstacles(view);
  const player = { t: 0, playing: false, speed: 1, loop: true, last: null };
  const scrub = document.getElementById('scrub'), clock = document.getElementById('clock');
  const play = document.getElementById('play');
  const gantt = CS.makeGantt(document.getElementById('gantt'), (t) => seek(t));
  CS.makeConvergence(document.getElementById('convergence'));
  CS.makeSummary(document.getElementById('summary'));

  function show() {
    CS.updateScene(view, player.t);
    gantt.setTime(player.t);
    scrub.value = String(Math.round((CS.T > 0 ? player.t / CS.T : 0) * 1000));
    clock.textContent = CS.fmt(player.t) + ' s';
    view.renderer.render(view.scene, view.camera);
  }
  function seek(t) {
    player.t = Math.min(CS.T, Math.max(0, t));
    show();
  }
  function setPlaying(on) {
    player.playing = on;
    player.last = null;
    play.textContent = on ? 'Pause' : 'Play';
    if (on && player.t >= CS.T) player.t = 0;
  }
  function frame(now) {
    if (player.playing && CS.T > 0) {
      if (player.last !== null) player.t += ((now - player.last) / 1000) * player.speed;
      player.last = now;
      if (player.t >= CS.T) {
        if (player.loop) player.t %= CS.T; else { player.t = CS.T; setPlaying(false); }
      }
      show();
    }
    requestAnimationFrame(frame);
  }
  play.addEventListener('click', () => setPlaying(!player.playing));
  scrub.addEventListener('input', () => seek((Number(scrub.value) / 1000) * CS.T));
  document.getElementById('speed').addEventListener('change', (e) => { player.speed = Number(e.target.value); });
  document.getElementById('loop').addEventListener('change', (e) => { player.loop = e.target.checked; });
  view.controls.addEventListener('change', () => view.renderer.render(view.scene, view.camera));
  window.addEventListener('resize', () => { CS.resizeScene(view); show(); });
  CS.resizeScene(view);
  show();
  requestAnimationFrame(frame);
  CS.exposeHooks(view, player, seek, setPlaying);
};

/** window.cellschedReport: the ready flag and the hooks of the browser tests. */
CS.exposeHooks = function (view, player, seek, setPlaying) {
  const check = CS.fkCheck();
  if (!(check.maxError <= 1e-6))
    console.error('cellsched report: forward kinematics differs from the library by ' + check.maxError + ' m');
  window.cellschedReport = {
    T: CS.T,
    fkCheck: () => check,
    seek: (t) => { setPlaying(false); seek(t); return player.t; },
    time: () => player.t,
    play: () => setPlaying(true),
    pause: () => setPlaying(false),
    linkColours: (t) => { setPlaying(false); seek(t); return CS.sceneColours(view); },
    linkPoints: (r, t) => CS.linkPointsAt(r, t),
    contacts: () => CS.data.contacts,
    ganttRows: () => document.querySelectorAll('#gantt-svg .gantt-row').length,
    ready: true,
  };
};

CS.start();
