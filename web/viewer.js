// viewer.js: the sinew viewer. Connects to the WebSocket of `sinew serve`, builds the body from
// the model message (segments as capsules along their outline, muscles as instanced cylinders
// between path points) and redraws it from each frame: poses, activation colours, tension
// thickness, load arrows. Controls send JSON commands (server/session.h). window.sinew is the hook
// the browser tests drive.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const $ = (id) => document.getElementById(id);
const DEG = Math.PI / 180;

// activation colour map, the same stops as the colour bar in style.css
const STOPS = [[0, 0x3060ff], [1 / 3, 0x20c0c0], [2 / 3, 0xe0e020], [1, 0xe04010]].map(
  ([t, c]) => [t, new THREE.Color(c)]);
function activationColor(a, out) {
  a = Math.min(1, Math.max(0, a));
  for (let k = 1; k < STOPS.length; ++k) {
    if (a <= STOPS[k][0]) {
      const [t0, c0] = STOPS[k - 1], [t1, c1] = STOPS[k];
      return out.copy(c0).lerp(c1, (a - t0) / (t1 - t0));
    }
  }
  return out.copy(STOPS[STOPS.length - 1][1]);
}

// ---------------------------------------------------------------------------------------------
// scene
const view = $('view');
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
view.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x20232a);
const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 100);
const controls = new OrbitControls(camera, renderer.domElement);
scene.add(new THREE.HemisphereLight(0xffffff, 0x404050, 2.0));
const sun = new THREE.DirectionalLight(0xffffff, 1.5);
sun.position.set(2, 4, 3);
scene.add(sun);
const grid = new THREE.GridHelper(6, 30, 0x667788, 0x3a4050);
scene.add(grid);
const floor = new THREE.Mesh(new THREE.PlaneGeometry(6, 6),
  new THREE.MeshStandardMaterial({ color: 0x30343c, roughness: 1 }));
floor.rotation.x = -Math.PI / 2;
floor.position.y = -0.001;
scene.add(floor);

function resize() {
  const w = view.clientWidth, h = view.clientHeight;
  renderer.setSize(w, h);
  camera.aspect = w / Math.max(1, h);
  camera.updateProjectionMatrix();
}
window.addEventListener('resize', resize);
resize();

// ---------------------------------------------------------------------------------------------
// state
const S = {
  ws: null, model: null, frame: null, frames: 0, segments: [], segmentMeshes: [],
  muscleMesh: null, instanceMuscle: [], muscleFirstInstance: [], hiddenRegions: new Set(),
  loadArrows: [], selected: null, history: [], replay: null, lastSliderSync: 0,
  dragging: null, messages: [], errors: [], center: new THREE.Vector3(0, 1, 0),
};

function send(command) {
  if (S.ws && S.ws.readyState === WebSocket.OPEN) S.ws.send(JSON.stringify(command));
}

// translucent bones: the muscles run inside the capsules
const boneMaterial = new THREE.MeshStandardMaterial({ color: 0xe8dcc0, roughness: 0.6, transparent: true, opacity: 0.45, depthWrite: false });
const unitCylinder = new THREE.CylinderGeometry(1, 1, 1, 6, 1, true);
unitCylinder.translate(0, 0.5, 0);  // from its base along +y

function buildModel(m) {
  S.model = m;
  $('title').textContent = `sinew · ${m.name} · ${m.segments.length} segments, ${m.muscles.length} muscles`;
  // segments: a capsule per piece of the outline, in the segment frame
  for (const seg of m.segments) {
    const group = new THREE.Group();
    group.userData = { kind: 'segment', name: seg.name, index: S.segments.length };
    const pts = seg.geometry.map((p) => new THREE.Vector3(...p));
    if (pts.length < 2) pts.push(new THREE.Vector3(0, 0, 0), new THREE.Vector3(0, 0.001, 0));
    for (let k = 1; k < pts.length; ++k) {
      const a = pts[k - 1], b = pts[k];
      const len = a.distanceTo(b);
      if (len < 1e-6) continue;
      const mesh = new THREE.Mesh(new THREE.CapsuleGeometry(seg.radius, len, 3, 8), boneMaterial);
      mesh.position.copy(a).add(b).multiplyScalar(0.5);
      mesh.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), b.clone().sub(a).normalize());
      mesh.userData = group.userData;
      group.add(mesh);
      S.segmentMeshes.push(mesh);
    }
    scene.add(group);
    S.segments.push(group);
  }
  // muscles: one cylinder instance per straight piece of every path
  let n = 0;
  m.muscles.forEach((mu, i) => { S.muscleFirstInstance.push(n); n += mu.points - 1; for (let k = 1; k < mu.points; ++k) S.instanceMuscle.push(i); });
  S.muscleMesh = new THREE.InstancedMesh(unitCylinder,
    new THREE.MeshStandardMaterial({ roughness: 0.7 }), n);
  S.muscleMesh.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
  const white = new THREE.Color(1, 1, 1);
  for (let k = 0; k < n; ++k) S.muscleMesh.setColorAt(k, white);
  S.muscleMesh.userData = { kind: 'muscle' };
  S.muscleMesh.frustumCulled = false;
  scene.add(S.muscleMesh);
  S.maxForce = Math.max(...m.muscles.map((mu) => mu.max_force), 1);
  buildRegions(m);
  buildSliders(m);
  // modes this server offers
  document.querySelectorAll('#modes button').forEach((b) => { b.disabled = !m.modes.includes(b.dataset.mode); });
  if (m.replay) {
    S.replay = m.replay;
    $('timeline').min = m.replay.t0;
    $('timeline').max = m.replay.t1;
    $('source').textContent = m.replay.source;
  }
  $('support').querySelector('[value=standing]').disabled = !m.standing_available;
}

function buildRegions(m) {
  const regions = [...new Set(m.segments.map((s) => s.region))];
  const box = $('regions');
  for (const r of regions) {
    const label = document.createElement('label');
    const input = document.createElement('input');
    input.type = 'checkbox';
    input.checked = true;
    input.dataset.region = r;
    input.addEventListener('change', () => {
      if (input.checked) S.hiddenRegions.delete(r); else S.hiddenRegions.add(r);
      applyVisibility();
    });
    label.append(input, r === 'axial' ? 'axial (trunk, head)' : `${r} and below`);
    box.appendChild(label);
  }
}

function applyVisibility() {
  const bones = $('show-bones').checked;
  S.model.segments.forEach((seg, i) => { S.segments[i].visible = bones && !S.hiddenRegions.has(seg.region); });
  S.muscleMesh.visible = $('show-muscles').checked;
  if (S.frame) drawFrame(S.frame);
}

function buildSliders(m) {
  const box = $('sliders');
  S.sliders = [];
  m.coordinates.forEach((c, j) => {
    if (c.locked || c.max <= c.min) { S.sliders.push(null); return; }
    const scale = c.rotational ? 1 / DEG : 1;
    const label = document.createElement('label');
    label.dataset.name = c.name;
    const value = document.createElement('span');
    const input = document.createElement('input');
    input.type = 'range';
    input.min = c.min * scale;
    input.max = c.max * scale;
    input.step = c.rotational ? 0.5 : 0.005;
    input.value = c.default * scale;
    const show = () => { value.textContent = `${(+input.value).toFixed(c.rotational ? 1 : 3)} ${c.rotational ? '°' : 'm'}`; };
    show();
    input.addEventListener('input', () => { show(); send({ type: 'set', coordinate: c.name, value: input.value / scale }); setModeButtons('pose'); });
    label.append(`${c.name} `, value, input);
    box.appendChild(label);
    S.sliders.push({ input, show, scale });
  });
}

// ---------------------------------------------------------------------------------------------
// frames
const tmpM = new THREE.Matrix4(), tmpQ = new THREE.Quaternion(), tmpV = new THREE.Vector3();
const tmpA = new THREE.Vector3(), tmpB = new THREE.Vector3(), tmpS = new THREE.Vector3();
const up = new THREE.Vector3(0, 1, 0), tmpC = new THREE.Color();

function drawFrame(f) {
  const m = S.model;
  for (let s = 0; s < S.segments.length; ++s) {
    const o = 7 * s;
    S.segments[s].position.set(f.seg[o], f.seg[o + 1], f.seg[o + 2]);
    S.segments[s].quaternion.set(f.seg[o + 3], f.seg[o + 4], f.seg[o + 5], f.seg[o + 6]);
  }
  // muscles
  let p = 0, k = 0;
  const showMuscles = $('show-muscles').checked;
  m.muscles.forEach((mu, i) => {
    const hidden = !showMuscles || S.hiddenRegions.has(mu.region);
    const force = f.force[i];
    const radius = 0.003 + 0.01 * Math.sqrt(Math.max(0, force) / S.maxForce);
    const sel = S.selected && S.selected.kind === 'muscle' && S.selected.index === i;
    const resisting = f.resisting && f.resisting.includes(i);
    activationColor(f.act[i], tmpC);
    if (sel) tmpC.setRGB(1, 1, 1);
    for (let j = 1; j < mu.points; ++j, ++k) {
      tmpA.set(f.pts[3 * (p + j - 1)], f.pts[3 * (p + j - 1) + 1], f.pts[3 * (p + j - 1) + 2]);
      tmpB.set(f.pts[3 * (p + j)], f.pts[3 * (p + j) + 1], f.pts[3 * (p + j) + 2]);
      const len = tmpA.distanceTo(tmpB);
      tmpV.copy(tmpB).sub(tmpA);
      if (len > 1e-9) tmpQ.setFromUnitVectors(up, tmpV.divideScalar(len)); else tmpQ.identity();
      const r = hidden ? 0 : radius * (sel || resisting ? 1.6 : 1);
      tmpS.set(r, hidden ? 0 : len, r);
      tmpM.compose(tmpA, tmpQ, tmpS);
      S.muscleMesh.setMatrixAt(k, tmpM);
      S.muscleMesh.setColorAt(k, tmpC);
    }
    p += mu.points;
  });
  S.muscleMesh.instanceMatrix.needsUpdate = true;
  S.muscleMesh.instanceColor.needsUpdate = true;
  // loads: arrows from their point, 1 m per 1000 N
  const nl = f.loads.length / 6;
  while (S.loadArrows.length < nl) {
    const a = new THREE.ArrowHelper(up, new THREE.Vector3(), 1, 0x40ff80, 0.05, 0.03);
    scene.add(a);
    S.loadArrows.push(a);
  }
  S.loadArrows.forEach((a, i) => {
    a.visible = i < nl && $('show-loads').checked;
    if (i >= nl) return;
    tmpA.set(f.loads[6 * i], f.loads[6 * i + 1], f.loads[6 * i + 2]);
    tmpV.set(f.loads[6 * i + 3], f.loads[6 * i + 4], f.loads[6 * i + 5]);
    const len = tmpV.length() / 1000;
    a.visible = a.visible && len > 1e-3;
    a.position.copy(tmpA);
    if (len > 1e-9) a.setDirection(tmpV.normalize());
    a.setLength(Math.max(len, 1e-3), Math.min(0.05, 0.3 * len + 0.01), 0.03);
  });
}

function onFrame(f) {
  S.frame = f;
  S.frames += 1;
  drawFrame(f);
  setModeButtons(f.mode);
  $('replay-controls').hidden = !S.replay;
  $('live-controls').style.opacity = f.mode === 'live' ? 1 : 0.5;
  if (f.mode === 'replay') {
    $('time').textContent = `${f.t.toFixed(3)} s`;
    if (!S.scrubbing) $('timeline').value = f.t;
    $('play').textContent = f.playing ? 'pause' : 'play';
  }
  if (f.mode === 'live') {
    $('time').textContent = `${f.t.toFixed(2)} s`;
    $('rtf').textContent = `real-time factor ${f.rtf.toFixed(2)} (simulated s per computed s)`;
    $('help').textContent = `non-muscle help: reserves ${(100 * f.help_share).toFixed(1)} % of the joint torques; ` +
      `${f.support === 'standing' ? 'balance help on the root' : 'pelvis support'} ${f.help_force.toFixed(0)} N ` +
      `(${(100 * f.help_force / f.weight).toFixed(0)} % of body weight), ${f.help_moment.toFixed(1)} N·m`;
    if (document.activeElement !== $('support')) $('support').value = f.support;
    $('stiffness-reached').textContent = f.stiffness > 1
      ? `muscles reach ${(100 * f.stiffness_reached).toFixed(0)} % of the stiffness asked for` : 'least effort (no co-contraction)';
    $('contacts').textContent = `self-collision: ${f.self_contacts} segment contact${f.self_contacts === 1 ? '' : 's'}`;
    if (f.error) status(f.error, true);
  }
  // slider positions follow the shown pose, a few times a second
  if (f.mode !== 'pose' && performance.now() - S.lastSliderSync > 300 && !$('pose-panel').hidden) {
    S.lastSliderSync = performance.now();
    S.sliders.forEach((s, j) => { if (s) { s.input.value = f.q[j] * s.scale; s.show(); } });
  }
  recordSelection(f);
  if (S.watch && f.q_ref) {
    // the test hook's log: every frame's largest |q − q_ref| over the watched coordinates
    const e = Math.max(...S.watch.map((j) => Math.abs(f.q[j] - f.q_ref[j])));
    S.watchLog.push([f.t, f.pushing, e]);
  }
}

// ---------------------------------------------------------------------------------------------
// selection and its time plot
function describeSelection(f) {
  const sel = S.selected;
  if (!sel) return 'click a muscle or a segment';
  if (sel.kind === 'muscle') {
    const mu = S.model.muscles[sel.index];
    let text = `muscle ${mu.name}\ngroup ${mu.group || '–'}\nactivation ${f.act[sel.index].toFixed(3)}\n` +
      `tension ${f.force[sel.index].toFixed(1)} N (max ${mu.max_force.toFixed(0)} N)\nlength ${(1000 * f.len[sel.index]).toFixed(1)} mm`;
    if (sel.arms) text += '\nmoment arms: ' + Object.entries(sel.arms).map(([c, r]) => `${c} ${(1000 * r).toFixed(1)} mm`).join(', ');
    return text;
  }
  const seg = S.model.segments[sel.index];
  const coords = S.model.coordinates.map((c, j) => [c, j]).filter(([c]) => c.segment === seg.name);
  let text = `segment ${seg.name}\nmass ${seg.mass.toFixed(3)} kg\nregion ${seg.region}`;
  const o = 7 * sel.index;
  text += `\norigin (${f.seg[o].toFixed(3)}, ${f.seg[o + 1].toFixed(3)}, ${f.seg[o + 2].toFixed(3)}) m`;
  return text + coords.map(([c, j]) => `\n${c.name} ${(f.q[j] / DEG).toFixed(1)}°`).join('');
}

function recordSelection(f) {
  const sel = S.selected;
  $('selected').textContent = describeSelection(f);
  if (!sel) return;
  const value = sel.kind === 'muscle' ? [f.act[sel.index], f.force[sel.index]]
    : [f.seg[7 * sel.index + 1], 0];
  if (S.history.length && f.t < S.history[S.history.length - 1][0]) S.history = [];
  S.history.push([f.t, ...value]);
  if (S.history.length > 600) S.history.shift();
  drawPlot();
}

function drawPlot() {
  const c = $('plot'), g = c.getContext('2d');
  g.clearRect(0, 0, c.width, c.height);
  const h = S.history;
  if (h.length < 2) return;
  const t0 = h[0][0], t1 = h[h.length - 1][0] || t0 + 1;
  const series = S.selected.kind === 'muscle'
    ? [[1, 1, '#e0e020', 'activation'], [2, Math.max(1, ...h.map((r) => r[2])), '#66ccff', 'tension']]
    : [[1, null, '#e8dcc0', 'height of origin']];
  series.forEach(([col, max, color, name], n) => {
    let lo = 0, hi = max;
    if (max === null) { lo = Math.min(...h.map((r) => r[col])); hi = Math.max(...h.map((r) => r[col])) + 1e-6; }
    g.strokeStyle = color;
    g.beginPath();
    h.forEach((r, i) => {
      const x = ((r[0] - t0) / Math.max(1e-9, t1 - t0)) * c.width;
      const y = c.height - 4 - ((r[col] - lo) / (hi - lo)) * (c.height - 14);
      if (i) g.lineTo(x, y); else g.moveTo(x, y);
    });
    g.stroke();
    g.fillStyle = color;
    g.fillText(name + (max && max !== 1 ? ` (max ${max.toFixed(0)} N)` : ''), 4 + 120 * n, 10);
  });
}

const raycaster = new THREE.Raycaster();
const pointer = new THREE.Vector2();
function pick(event) {
  const r = renderer.domElement.getBoundingClientRect();
  pointer.set(((event.clientX - r.left) / r.width) * 2 - 1, -((event.clientY - r.top) / r.height) * 2 + 1);
  raycaster.setFromCamera(pointer, camera);
  const targets = [...S.segmentMeshes.filter((m) => m.parent.visible)];
  if (S.muscleMesh && S.muscleMesh.visible) targets.push(S.muscleMesh);
  const hits = raycaster.intersectObjects(targets, false);
  return hits.length ? hits[0] : null;
}

function select(kind, index) {
  S.selected = kind ? { kind, index } : null;
  S.history = [];
  if (kind === 'muscle') send({ type: 'inspect', muscle: S.model.muscles[index].name });
  if (S.frame) { drawFrame(S.frame); recordSelection(S.frame); }
}

// pushing: in live mode a drag on a segment pulls it with a spring towards the cursor
const dragPlane = new THREE.Plane();
const springLine = new THREE.Line(new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(), new THREE.Vector3()]),
  new THREE.LineBasicMaterial({ color: 0xff4060 }));
springLine.visible = false;
scene.add(springLine);
let downAt = null;
renderer.domElement.addEventListener('pointerdown', (e) => {
  downAt = [e.clientX, e.clientY];
  if (!S.frame || S.frame.mode !== 'live') return;
  const hit = pick(e);
  if (!hit || hit.object.userData.kind !== 'segment') return;
  const s = hit.object.userData.index;
  const local = S.segments[s].worldToLocal(hit.point.clone());
  dragPlane.setFromNormalAndCoplanarPoint(camera.getWorldDirection(new THREE.Vector3()).negate(), hit.point);
  S.dragging = { segment: S.model.segments[s].name, index: s, local, target: hit.point.clone(), sent: 0 };
  controls.enabled = false;
  pushTo(hit.point);
});
function pushTo(target) {
  const d = S.dragging;
  d.target.copy(target);
  const now = performance.now();
  if (now - d.sent > 30) {
    d.sent = now;
    send({ type: 'push', segment: d.segment, point: d.local.toArray(), target: target.toArray() });
  }
}
renderer.domElement.addEventListener('pointermove', (e) => {
  if (!S.dragging) return;
  const r = renderer.domElement.getBoundingClientRect();
  pointer.set(((e.clientX - r.left) / r.width) * 2 - 1, -((e.clientY - r.top) / r.height) * 2 + 1);
  raycaster.setFromCamera(pointer, camera);
  const p = new THREE.Vector3();
  if (raycaster.ray.intersectPlane(dragPlane, p)) pushTo(p);
});
window.addEventListener('pointerup', (e) => {
  if (S.dragging) {
    send({ type: 'release' });
    S.dragging = null;
    controls.enabled = true;
    return;
  }
  if (downAt && Math.hypot(e.clientX - downAt[0], e.clientY - downAt[1]) < 4 && e.target === renderer.domElement) {
    const hit = pick(e);
    if (!hit) select(null);
    else if (hit.object === S.muscleMesh) select('muscle', S.instanceMuscle[hit.instanceId]);
    else select('segment', hit.object.userData.index);
  }
  downAt = null;
});

// ---------------------------------------------------------------------------------------------
// controls
function setModeButtons(mode) {
  document.querySelectorAll('#modes button').forEach((b) => b.classList.toggle('active', b.dataset.mode === mode));
}
document.querySelectorAll('#modes button').forEach((b) => b.addEventListener('click', () => send({ type: 'mode', mode: b.dataset.mode })));
document.querySelectorAll('[data-view]').forEach((b) => b.addEventListener('click', () => setView(b.dataset.view)));
$('play').addEventListener('click', () => send({ type: S.frame && S.frame.playing ? 'pause' : 'play' }));
$('speed').addEventListener('change', () => send({ type: 'speed', value: +$('speed').value }));
$('timeline').addEventListener('input', () => { S.scrubbing = true; send({ type: 'pause' }); send({ type: 'seek', time: +$('timeline').value }); });
$('timeline').addEventListener('change', () => { S.scrubbing = false; });
$('support').addEventListener('change', () => send({ type: 'support', mode: $('support').value }));
$('reset-live').addEventListener('click', () => send({ type: 'reset_live' }));
$('stiffness').addEventListener('input', () => {
  const s = +$('stiffness').value;
  $('stiffness-value').textContent = s.toFixed(1);
  send({ type: 'stiffness', value: s });
});
['show-bones', 'show-muscles', 'show-loads'].forEach((id) => $(id).addEventListener('change', applyVisibility));
$('toggle-pose').addEventListener('click', () => {
  $('pose-panel').hidden = !$('pose-panel').hidden;
  $('toggle-pose').textContent = `Pose sliders ${$('pose-panel').hidden ? '▸' : '▾'}`;
});
$('pose-filter').addEventListener('input', () => {
  const f = $('pose-filter').value.toLowerCase();
  document.querySelectorAll('#sliders label').forEach((l) => { l.hidden = !l.dataset.name.toLowerCase().includes(f); });
});
$('reset-pose').addEventListener('click', () => {
  send({ type: 'reset_pose' });
  S.model.coordinates.forEach((c, j) => { const s = S.sliders[j]; if (s) { s.input.value = c.default * s.scale; s.show(); } });
});

function setView(name) {
  // ground X forward, Y up, Z right (the model's convention): front looks along −X
  const c = S.center, d = 3.2;
  const at = { front: [d, 0, 0], side: [0, 0, d], top: [0.001, d, 0] }[name];
  camera.position.set(c.x + at[0], c.y + at[1], c.z + at[2]);
  controls.target.copy(c);
  controls.update();
}

function status(text, error = false) {
  $('status').textContent = text;
  $('status').classList.toggle('error', error);
}

// ---------------------------------------------------------------------------------------------
// connection
function connect() {
  const ws = new WebSocket(`ws://${location.host}/ws`);
  S.ws = ws;
  ws.onopen = () => status('connected');
  ws.onclose = () => status('disconnected from sinew serve', true);
  ws.onmessage = (e) => {
    const msg = JSON.parse(e.data);
    if (msg.type === 'model') {
      buildModel(msg);
      status(`connected · ${msg.modes.join(', ')}`);
    } else if (msg.type === 'frame') {
      const first = !S.frames;
      onFrame(msg);
      if (first) {
        // centre the camera on the body as its first frame poses it
        const box = new THREE.Box3();
        S.segments.forEach((g) => box.expandByObject(g));
        box.getCenter(S.center);
        setView('front');
      }
      // flow control: the server sends at most two frames ahead of what was drawn
      ws.send('{"type":"ack"}');
    } else if (msg.type === 'error') {
      S.errors.push(msg.message);
      status(msg.message, true);
    } else if (msg.type === 'muscle') {
      if (S.selected && S.selected.kind === 'muscle' && S.model.muscles[S.selected.index].name === msg.name) S.selected.arms = msg.moment_arms;
    }
    S.messages.push(msg.type);
    if (S.messages.length > 200) S.messages.shift();
  };
}
connect();

renderer.setAnimationLoop(() => {
  // the cursor's spring while dragging: from the grabbed point to the cursor
  springLine.visible = !!S.dragging;
  if (S.dragging) {
    const d = S.dragging;
    springLine.geometry.setFromPoints([S.segments[d.index].localToWorld(d.local.clone()), d.target]);
  }
  controls.update();
  renderer.render(scene, camera);
});

// the hook the browser tests use
window.sinew = {
  get ready() { return !!S.model && S.frames > 0; },
  get model() { return S.model; },
  get frame() { return S.frame; },
  get frames() { return S.frames; },
  get errors() { return S.errors; },
  send,
  setView,
  select,
  render() { renderer.render(scene, camera); },
  /** The drawn world position of a segment's origin (from the scene graph, as rendered). */
  segmentPosition(name) {
    const i = S.model.segments.findIndex((s) => s.name === name);
    return S.segments[i].getWorldPosition(new THREE.Vector3()).toArray();
  },
  setRegionVisible(region, visible) {
    const box = document.querySelector(`#regions input[data-region="${region}"]`);
    box.checked = visible;
    box.dispatchEvent(new Event('change'));
  },
  /** Logs [t, pushing, max |q − q_ref| over coordinates] of every live frame from now on. */
  watch(coordinates) { S.watch = coordinates; S.watchLog = []; },
  get watchLog() { return S.watchLog; },
  /** Frames after the next one that satisfies pred (resolves with it). */
  waitFrame(pred, timeoutMs = 10000) {
    return new Promise((resolve, reject) => {
      const t0 = performance.now();
      const poll = () => {
        if (S.frame && pred(S.frame)) return resolve(S.frame);
        if (performance.now() - t0 > timeoutMs) return reject(new Error('no such frame in time'));
        setTimeout(poll, 10);
      };
      poll();
    });
  },
};
