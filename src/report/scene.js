// cellsched report, part 2 of 5: the 3D replay with three.js (Debian's libjs-three, inlined):
// floor grid, each robot's link capsules P0…P5 with their radii in its colour, task markers with
// labels in the colour of the robot that does them; links in contact turn red.
'use strict';
CS.contactColour = 0xe00000;

/** The renderer, scene, camera and orbit controls in element `host`. */
CS.makeScene = function (host) {
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  renderer.setClearColor(0xf4f6f8, 1);
  host.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  const camera = new THREE.PerspectiveCamera(45, 1, 0.01, 100);
  camera.up.set(0, 0, 1);
  const controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.enableDamping = false;
  controls.screenSpacePanning = true;
  scene.add(new THREE.AmbientLight(0xffffff, 0.55));
  const sun = new THREE.DirectionalLight(0xffffff, 0.6);
  sun.position.set(2, -3, 5);
  scene.add(sun);
  return { renderer, scene, camera, controls, host };
};

/** Bounding box of bases and tasks: [min xyz, max xyz]. */
CS.cellBounds = function () {
  const lo = [Infinity, Infinity, 0], hi = [-Infinity, -Infinity, 1];
  const grow = (p) => { for (let i = 0; i < 3; i++) { lo[i] = Math.min(lo[i], p[i]); hi[i] = Math.max(hi[i], p[i]); } };
  CS.data.robots.forEach((r) => grow([r.base[3], r.base[7], r.base[11]]));
  CS.data.tasks.forEach((t) => grow(t.xyz));
  return [lo, hi];
};

/** Floor grid in the XY plane (Z up) around the cell, 0.1 m cells. */
CS.addFloor = function (view) {
  const [lo, hi] = CS.cellBounds();
  const span = Math.ceil(Math.max(hi[0] - lo[0], hi[1] - lo[1]) + 2);
  const grid = new THREE.GridHelper(span, span * 10, 0xb0b0b0, 0xdedede);
  grid.rotation.x = Math.PI / 2;
  grid.position.set((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, 0);
  view.scene.add(grid);
  const centre = new THREE.Vector3((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, 0.4);
  const size = Math.max(hi[0] - lo[0], hi[1] - lo[1], 1);
  view.camera.position.set(centre.x + 0.9 * size, centre.y - 1.6 * size, centre.z + 1.1 * size);
  view.controls.target.copy(centre);
  view.controls.update();
};

/** One capsule mesh group (cylinder and two end spheres) of radius r. */
CS.makeCapsule = function (r, colour) {
  const material = new THREE.MeshLambertMaterial({ color: colour });
  const group = new THREE.Group();
  const body = new THREE.Mesh(new THREE.CylinderGeometry(r, r, 1, 20, 1, true), material);
  const a = new THREE.Mesh(new THREE.SphereGeometry(r, 20, 12), material);
  const b = new THREE.Mesh(new THREE.SphereGeometry(r, 20, 12), material);
  group.add(body, a, b);
  return { group, body, a, b, material, colour };
};

/** Places a capsule between points p and q (world). */
CS.placeCapsule = function (cap, p, q) {
  const pa = new THREE.Vector3(p[0], p[1], p[2]), pb = new THREE.Vector3(q[0], q[1], q[2]);
  const dir = new THREE.Vector3().subVectors(pb, pa);
  const len = dir.length();
  cap.a.position.copy(pa);
  cap.b.position.copy(pb);
  cap.body.visible = len > 1e-9;
  if (len > 1e-9) {
    cap.body.position.copy(pa).addScaledVector(dir, 0.5);
    cap.body.scale.set(1, len, 1);
    cap.body.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), dir.divideScalar(len));
  }
};

/** Meshes of every robot: five capsules each, in the robot's colour, and its name at its base. */
CS.addRobots = function (view) {
  view.robots = CS.data.robots.map((robot) => {
    const colour = new THREE.Color(robot.colour).getHex();
    const caps = robot.radii.map((r) => CS.makeCapsule(r, colour));
    caps.forEach((c) => view.scene.add(c.group));
    const name = CS.makeLabel(robot.name, robot.colour, true);
    name.position.set(robot.base[3], robot.base[7], robot.base[11] - 0.08);
    view.scene.add(name);
    return caps;
  });
};

/** A text sprite (canvas texture) in the given CSS colour; `wide`: room for a robot's name. */
CS.makeLabel = function (text, colour, wide) {
  const canvas = document.createElement('canvas');
  canvas.width = wide ? 512 : 128; canvas.height = 64;  // powers of two: WebGL 1 resizes others
  const g = canvas.getContext('2d');
  g.font = 'bold 44px sans-serif';
  g.textAlign = 'center'; g.textBaseline = 'middle';
  g.lineWidth = 6; g.strokeStyle = 'rgba(255,255,255,0.9)';
  const x = canvas.width / 2;
  g.strokeText(text, x, 32);
  g.fillStyle = colour;
  g.fillText(text, x, 32);
  const texture = new THREE.CanvasTexture(canvas);
  const sprite = new THREE.Sprite(new THREE.SpriteMaterial({ map: texture, depthTest: false }));
  sprite.scale.set(wide ? 0.96 : 0.16, wide ? 0.12 : 0.08, 1);
  return sprite;
};

/** Static obstacles (docs/model.md §3a), grey; a tool_may_touch workpiece green. */
CS.addObstacles = function (view) {
  (CS.data.obstacles || []).forEach((o) => {
    const colour = o.tool_may_touch ? 0x7fb27f : 0x9a9a9a;
    const material = new THREE.MeshLambertMaterial({ color: colour, transparent: true, opacity: 0.75,
                                                     side: THREE.DoubleSide });
    const group = new THREE.Group();
    const upright = (mesh) => { mesh.rotation.x = Math.PI / 2; return mesh; };  // three's y → z
    if (o.kind === 'box') {
      group.add(new THREE.Mesh(new THREE.BoxGeometry(o.size[0], o.size[1], o.size[2]), material));
    } else if (o.kind === 'sphere') {
      group.add(new THREE.Mesh(new THREE.SphereGeometry(o.radius, 24, 16), material));
    } else if (o.kind === 'cylinder' || o.kind === 'capsule') {
      group.add(upright(new THREE.Mesh(new THREE.CylinderGeometry(o.radius, o.radius, o.length, 24), material)));
      if (o.kind === 'capsule') {
        [-0.5, 0.5].forEach((f) => {
          const end = new THREE.Mesh(new THREE.SphereGeometry(o.radius, 24, 16), material);
          end.position.set(0, 0, f * o.length);
          group.add(end);
        });
      }
    } else if (o.kind === 'mesh') {
      const geometry = new THREE.BufferGeometry();
      const positions = new THREE.Float32BufferAttribute(o.triangles, 3);
      if (geometry.setAttribute) geometry.setAttribute('position', positions);
      else geometry.addAttribute('position', positions);
      geometry.computeVertexNormals();
      group.add(new THREE.Mesh(geometry, material));
    }
    const p = o.pose;
    group.matrixAutoUpdate = false;
    group.matrix.set(p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8], p[9], p[10], p[11], 0, 0, 0, 1);
    view.scene.add(group);
  });
};

/** Task markers (small spheres) and their id labels, coloured by the robot doing the task. */
CS.addTasks = function (view) {
  for (const task of CS.data.tasks) {
    const robot = CS.data.robots[task.robot];
    const css = robot ? robot.colour : '#777777';
    const marker = new THREE.Mesh(new THREE.SphereGeometry(0.018, 16, 10),
                                  new THREE.MeshLambertMaterial({ color: new THREE.Color(css).getHex() }));
    marker.position.set(task.xyz[0], task.xyz[1], task.xyz[2]);
    view.scene.add(marker);
    const label = CS.makeLabel(String(task.id), css);
    label.position.set(task.xyz[0], task.xyz[1], task.xyz[2] + 0.06);
    view.scene.add(label);
  }
};

/** Poses every robot at time t and colours the links in contact red. */
CS.updateScene = function (view, t) {
  const red = CS.contactLinksAt(t);
  view.robots.forEach((caps, r) => {
    const pts = CS.linkPointsAt(r, t);
    caps.forEach((cap, l) => {
      CS.placeCapsule(cap, pts[l], pts[l + 1]);
      cap.material.color.setHex(red[r][l] ? CS.contactColour : cap.colour);
    });
  });
};

/** Link colours as shown (per robot, per link, '#rrggbb'): the test hook. */
CS.sceneColours = function (view) {
  return view.robots.map((caps) => caps.map((c) => '#' + c.material.color.getHexString()));
};

/** Fits the renderer to its host element. */
CS.resizeScene = function (view) {
  const w = Math.max(1, view.host.clientWidth), h = Math.max(1, view.host.clientHeight);
  view.renderer.setSize(w, h, true);
  view.camera.aspect = w / h;
  view.camera.updateProjectionMatrix();
};
