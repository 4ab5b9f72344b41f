// mgp view: draws what `mgp view` computed (cli/src/view.rs). Nothing is computed here but
// colours and interpolation-free playback: every body's pose at every step comes from mgp.
// URL hash: #task=N (1-based) &step=K|mid|end (show that step, paused) &play=0|1.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const D = JSON.parse(document.getElementById('mgp-data').textContent);
const $ = (id) => document.getElementById(id);
const hash = new URLSearchParams(location.hash.slice(1));

THREE.Object3D.DEFAULT_UP.set(0, 0, 1);
const renderer = new THREE.WebGLRenderer({ canvas: $('view'), antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xeef1f4);
scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 2.2));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
sun.position.set(3, -4, 6);
scene.add(sun);
const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 100);
const controls = new OrbitControls(camera, renderer.domElement);

// ---- shapes (capsules and cylinders along local z, as in mgp) ----
function geometry(s) {
  switch (s.k) {
    case 'box': return new THREE.BoxGeometry(2 * s.h[0], 2 * s.h[1], 2 * s.h[2]);
    case 'sphere': return new THREE.SphereGeometry(s.r, 24, 16);
    case 'cylinder': return new THREE.CylinderGeometry(s.r, s.r, 2 * s.l, 32).rotateX(Math.PI / 2);
    case 'capsule': return new THREE.CapsuleGeometry(s.r, 2 * s.l, 8, 24).rotateX(Math.PI / 2);
    case 'mesh': {
      const g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.Float32BufferAttribute(s.v, 3));
      g.setIndex(s.t);
      g.computeVertexNormals();
      return g;
    }
    default: throw new Error('unknown shape ' + s.k);
  }
}
function place(o, p) {
  o.position.set(p[0], p[1], p[2]);
  o.quaternion.set(p[3], p[4], p[5], p[6]);
  return o;
}
function solid(s, pose, material, edges) {
  const g = geometry(s);
  const mesh = place(new THREE.Mesh(g, material), pose);
  if (edges) mesh.add(new THREE.LineSegments(new THREE.EdgesGeometry(g, 25), edges));
  return mesh;
}
// A capsule from a to b (body frame) as a wireframe: the paper's r-cylinder around a part.
function capsule(c, material) {
  const a = new THREE.Vector3(...c.a), b = new THREE.Vector3(...c.b);
  const len = a.distanceTo(b);
  const m = new THREE.Mesh(new THREE.CapsuleGeometry(c.r, len, 4, 12), material);
  m.position.copy(a).add(b).multiplyScalar(0.5);
  if (len > 0) m.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), b.clone().sub(a).normalize());
  return m;
}

// ---- the cell ----
const obstacles = new THREE.Group();
const obstacleMat = new THREE.MeshStandardMaterial({ color: 0x8fa3b8, transparent: true, opacity: 0.6, flatShading: true });
const obstacleEdge = new THREE.LineBasicMaterial({ color: 0x44556a });
for (const o of D.cell.obstacles) {
  const m = solid(o.shape, o.pose, obstacleMat, obstacleEdge);
  m.name = o.name;
  obstacles.add(m);
}
scene.add(obstacles);

const bodies = [];
const capsules = new THREE.Group();
const linkMat = new THREE.MeshStandardMaterial({ color: 0xff8a1f, flatShading: true });
const toolMat = new THREE.MeshStandardMaterial({ color: 0x2a74d6, flatShading: true });
const partEdge = new THREE.LineBasicMaterial({ color: 0x5a3000, transparent: true, opacity: 0.35 });
const capMat = new THREE.MeshBasicMaterial({ color: 0x9b30d0, wireframe: true, transparent: true, opacity: 0.35 });
D.cell.bodies.forEach((b) => {
  const g = new THREE.Group();
  g.name = b.name;
  for (const p of b.parts) g.add(solid(p.shape, p.pose, b.tool ? toolMat : linkMat, partEdge));
  const cg = new THREE.Group();
  for (const c of b.capsules) cg.add(capsule(c, capMat));
  g.add(cg);
  capsules.add(cg);
  bodies.push(g);
  scene.add(g);
});
// A ghost of the robot at the configuration chosen for the stop being headed for.
// LessDepth: where the ghost coincides with the robot (the links that do not move) it is not drawn.
const ghostMat = new THREE.MeshBasicMaterial({ color: 0x22aa55, transparent: true, opacity: 0.22, depthWrite: false, depthFunc: THREE.LessDepth });
const ghost = bodies.map((b, i) => {
  const g = new THREE.Group();
  for (const p of D.cell.bodies[i].parts) g.add(solid(p.shape, p.pose, ghostMat, null));
  g.visible = false;
  scene.add(g);
  return g;
});
const setCapsules = (on) => capsules.children.forEach((c) => { c.visible = on; });
setCapsules(false);

// Floor grid and world axes, sized to the cell.
const box = new THREE.Box3().setFromObject(obstacles);
for (const t of D.tasks) for (const p of t.tcp) box.expandByPoint(new THREE.Vector3(...p));
if (D.tasks.length) {
  D.tasks[0].frames[0].forEach((p, b) => {
    place(bodies[b], p).updateMatrixWorld(true);
    box.expandByObject(bodies[b]);
  });
}
if (box.isEmpty()) box.set(new THREE.Vector3(-1, -1, 0), new THREE.Vector3(1, 1, 1));
const size = box.getSize(new THREE.Vector3());
const centre = box.getCenter(new THREE.Vector3());
const span = Math.max(2, Math.ceil(Math.max(size.x, size.y) * 1.4));
const grid = new THREE.GridHelper(span, span * 4, 0x8899aa, 0xc8d0d8);
grid.rotateX(Math.PI / 2);
scene.add(grid);
scene.add(new THREE.AxesHelper(0.4));
const radius = Math.max(0.8, size.length() * 0.65);
// Look from behind the robot's base, a little to the side and above, towards the cell.
const base = D.tasks.length ? new THREE.Vector3(...D.tasks[0].frames[0][0].slice(0, 3)) : new THREE.Vector3();
const back = base.clone().sub(centre).setZ(0);
if (back.length() < 0.1) back.set(1, -1.3, 0);
back.normalize().applyAxisAngle(new THREE.Vector3(0, 0, 1), -0.6).setZ(0.75).normalize();
camera.position.copy(centre).add(back.multiplyScalar(radius * 1.45));
controls.target.copy(centre);
controls.update();

const LABEL = 0.026;
// ---- a number label (sprite): a white disc, tinted by the material's colour ----
function label(text) {
  const c = document.createElement('canvas');
  c.width = 64; c.height = 64;
  const x = c.getContext('2d');
  x.fillStyle = '#fff'; x.beginPath(); x.arc(32, 32, 28, 0, 2 * Math.PI); x.fill();
  x.fillStyle = '#000'; x.font = 'bold 34px sans-serif'; x.textAlign = 'center'; x.textBaseline = 'middle';
  x.fillText(text, 32, 34);
  // A fixed size on screen (sizeAttenuation off: the scale is a fraction of the view's height).
  const s = new THREE.Sprite(new THREE.SpriteMaterial({ map: new THREE.CanvasTexture(c), depthTest: false, sizeAttenuation: false }));
  s.scale.set(LABEL, LABEL, 1);
  return s;
}

// Legs coloured by length: short blue, long red.
function legColour(len, lo, hi) {
  const t = hi > lo ? (len - lo) / (hi - lo) : 0;
  return new THREE.Color().setHSL(0.62 * (1 - t), 0.85, 0.45);
}

// ---- tasks ----
const tasks = D.tasks.map((t) => {
  const group = new THREE.Group();
  const n = t.frames.length;
  const legOf = new Int32Array(n).fill(-1);
  const legs = t.stops || [];
  const lens = legs.slice(0, -1).map((s) => s.leg_rad);
  const lo = Math.min(...lens), hi = Math.max(...lens);
  for (let k = 0; k + 1 < legs.length; k++) for (let i = legs[k].step; i < legs[k + 1].step; i++) legOf[i] = k;
  const pos = [], col = [];
  t.tcp.forEach((p, i) => {
    pos.push(...p);
    const c = legOf[i] >= 0 ? legColour(legs[legOf[i]].leg_rad, lo, hi) : new THREE.Color(0x1b8a3a);
    col.push(c.r, c.g, c.b);
  });
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(pos, 3));
  g.setAttribute('color', new THREE.Float32BufferAttribute(col, 3));
  group.add(new THREE.Line(g, new THREE.LineBasicMaterial({ vertexColors: true })));
  // Every pose as a small frame with its number in the visiting order.
  const markers = [];
  for (const p of t.poses || []) {
    if (!p.pose) continue;
    const f = place(new THREE.Group(), p.pose);
    f.add(new THREE.AxesHelper(0.05));
    const l = label(p.order ? String(p.order) : '–');
    l.position.set(0, 0, -0.045);
    f.add(l);
    f.userData = { order: p.order, label: l, name: p.name };
    markers.push(f);
    group.add(f);
  }
  group.visible = false;
  scene.add(group);
  return { t, n, group, markers, legOf, lo, hi };
});

// ---- the page ----
$('title').textContent = `${D.scene} — mgp ${D.mgp}`;
tasks.forEach((k, i) => $('task').add(new Option(`${i + 1}: ${k.t.name} (${k.t.kind.replace('_', '-')})`, i)));
let cur = null, step = 0, playing = false, clock = 0;
const unit = D.angle_unit, factor = D.angle_factor;

function fmtClear(t, i) {
  const c = t.clearance_mm[i];
  if (c === null) return '≥ 500 mm';
  return `${c.toFixed(1)} mm (${t.pairs[t.nearest[i]]})`;
}

function selectTask(i) {
  if (cur) cur.group.visible = false;
  cur = tasks[i];
  if (!cur) { $('summary').textContent = 'no solved task'; return; }
  $('task').value = i;
  cur.group.visible = true;
  const t = cur.t;
  $('scrub').max = cur.n - 1;
  $('summary').textContent = `${t.waypoints} waypoints, ${cur.n} steps, joint-space length ${t.length_rad} rad`;
  const mc = t.min_clearance;
  $('clearance').textContent = mc
    ? `smallest clearance ${mc.mm.toFixed(2)} mm at step ${mc.step}, between ${mc.between}${mc.colliding ? ' (COLLIDING)' : ''}`
    : 'clearance ≥ 500 mm everywhere';
  $('tomin').disabled = !mc;
  if (!t.stops) ghost.forEach((g) => { g.visible = false; });
  const st = $('stops');
  st.hidden = !t.stops;
  if (t.stops) {
    const rows = t.stops.map((s, k) => {
      const leg = k + 1 < t.stops.length ? legColour(s.leg_rad, cur.lo, cur.hi).getStyle() : 'transparent';
      return `<tr data-step="${s.step}"><td>${k}</td><td class="n">${s.name}</td><td>${s.configuration ?? '–'}</td>` +
        `<td>${k + 1 < t.stops.length ? s.leg_rad.toFixed(3) : ''}</td><td><span class="swatch" style="background:${leg}"></span></td><td>${s.step}</td></tr>`;
    });
    st.innerHTML = `<table><tr><th>#</th><th class="n">stop</th><th>cfg</th><th>leg (rad)</th><th></th><th>step</th></tr>${rows.join('')}</table>`;
    st.querySelectorAll('tr[data-step]').forEach((r) => r.addEventListener('click', () => { pause(); show(+r.dataset.step); }));
  }
  document.body.dataset.task = String(i + 1);
  document.body.dataset.poseMarkers = String(cur.markers.length);
  document.body.dataset.steps = String(cur.n);
  drawPlot();
  show(0);
}

function show(i) {
  if (!cur) return;
  step = Math.max(0, Math.min(cur.n - 1, Math.round(i)));
  const t = cur.t;
  t.frames[step].forEach((p, b) => place(bodies[b], p));
  $('scrub').value = step;
  const q = t.joints[step].map((v) => (v / factor).toFixed(unit === 'deg' ? 1 : 3));
  const wp = t.waypoint_steps.filter((s) => s <= step).length - 1;
  $('stepinfo').textContent = `step ${step}/${cur.n - 1}  waypoint ${wp}  q (${unit}) = [${q.join(', ')}]  clearance ${fmtClear(t, step)}`;
  // The stop being headed for (or reached) highlighted, its marker red; visited ones green.
  if (t.stops) {
    let next = t.stops.findIndex((s) => s.step >= step);
    if (next < 0) next = t.stops.length - 1;
    $('stops').querySelectorAll('tr[data-step]').forEach((r, k) => r.classList.toggle('current', k === next));
    const at = t.frames[t.stops[next].step];
    ghost.forEach((g, b) => { place(g, at[b]); g.visible = $('ghost').checked && next > 0; });
    const order = t.stops.slice(0, next + 1).filter((s) => s.pose !== null).length;
    const reached = t.stops[next].step === step;
    for (const m of cur.markers) {
      const o = m.userData.order;
      const c = !o ? 0x999999 : o < order || (o === order && reached) ? 0x4cc26a : o === order ? 0xff4a3a : 0xffd24a;
      m.userData.label.material.color.setHex(c);
      m.userData.label.scale.setScalar(o === order ? 1.5 * LABEL : LABEL);
    }
  }
  document.body.dataset.step = String(step);
  drawPlot();
}

// The clearance along the path (a sparkline), the current step and the smallest clearance.
function drawPlot() {
  const c = $('plot');
  const w = (c.width = c.clientWidth * devicePixelRatio), h = (c.height = c.clientHeight * devicePixelRatio);
  const x = c.getContext('2d');
  x.clearRect(0, 0, w, h);
  if (!cur) return;
  const t = cur.t, n = cur.n;
  const vals = t.clearance_mm.map((v) => (v === null ? 500 : v));
  const top = Math.min(500, Math.max(10, ...vals));
  const X = (i) => (n > 1 ? (i / (n - 1)) * (w - 2) + 1 : w / 2), Y = (v) => h - 2 - (Math.min(v, top) / top) * (h - 14);
  x.strokeStyle = '#2a74d6'; x.lineWidth = devicePixelRatio; x.beginPath();
  vals.forEach((v, i) => (i ? x.lineTo(X(i), Y(v)) : x.moveTo(X(i), Y(v))));
  x.stroke();
  x.fillStyle = '#555'; x.font = `${10 * devicePixelRatio}px sans-serif`;
  x.fillText(`clearance (mm, top ${top.toFixed(0)})`, 4, 11 * devicePixelRatio);
  if (t.min_clearance) {
    x.fillStyle = '#d00'; x.beginPath();
    x.arc(X(t.min_clearance.step), Y(t.min_clearance.mm), 3 * devicePixelRatio, 0, 2 * Math.PI); x.fill();
  }
  x.strokeStyle = '#000'; x.beginPath(); x.moveTo(X(step), 0); x.lineTo(X(step), h); x.stroke();
}

function pause() { playing = false; $('play').textContent = '▶ play'; }
function play() {
  if (cur && step >= cur.n - 1) show(0);
  playing = true; clock = step; $('play').textContent = '❚❚ pause';
}
$('play').addEventListener('click', () => (playing ? pause() : play()));
$('scrub').addEventListener('input', (e) => { pause(); show(+e.target.value); });
$('task').addEventListener('change', (e) => { pause(); selectTask(+e.target.value); });
$('caps').addEventListener('change', (e) => setCapsules(e.target.checked));
$('ghost').addEventListener('change', () => show(step));
$('obst').addEventListener('change', (e) => { obstacles.visible = e.target.checked; });
$('tomin').addEventListener('click', () => { if (cur && cur.t.min_clearance) { pause(); show(cur.t.min_clearance.step); } });

function resize() {
  const w = window.innerWidth, h = window.innerHeight;
  renderer.setSize(w, h, false);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
  drawPlot();
}
window.addEventListener('resize', resize);

let last = performance.now();
function frame(now) {
  const dt = Math.min(0.1, (now - last) / 1000);
  last = now;
  if (playing && cur) {
    clock += dt * 60 * +$('speed').value; // 60 steps (1° each at most) per second at 1x
    if (clock >= cur.n - 1) { show(cur.n - 1); pause(); } else show(clock);
  }
  controls.update();
  renderer.render(scene, camera);
  requestAnimationFrame(frame);
}

resize();
selectTask(Math.max(0, Math.min(tasks.length - 1, (+hash.get('task') || 1) - 1)));
const s = hash.get('step');
if (s !== null && cur) show(s === 'end' ? cur.n - 1 : s === 'mid' ? (cur.n - 1) / 2 : +s);
if (hash.get('play') === '1' || (s === null && hash.get('play') !== '0')) play();
renderer.render(scene, camera);
document.body.dataset.ready = '1';
requestAnimationFrame(frame);
