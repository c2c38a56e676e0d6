// ui.js - the live prototype in a page or a notebook cell: controls, the 3-D arm (three.js) on its
// tilted base, the pointing ray and the target, and a serial monitor (id "serial-log") where the
// firmware's lines appear and the reader types commands. The emulation runs in a Web Worker
// (worker.js, inlined into this bundle and started from a Blob URL, so it works from file://).
import * as THREE from 'three';
import workerCode from 'worker-code';
import scenarios from '../build/scenarios.json';
import { frames, pointing, solveClosedForm, deg, rad } from './arm.js';

const CSS = `
.tp-root{font:13px/1.35 system-ui,sans-serif;display:flex;flex-wrap:wrap;gap:12px;color:#222}
.tp-view{flex:1 1 420px;min-width:320px;height:420px;border:1px solid #ccc;border-radius:4px;position:relative}
.tp-hud{position:absolute;left:6px;top:4px;font:12px monospace;background:rgba(255,255,255,.8);padding:2px 4px}
.tp-side{flex:1 1 320px;min-width:300px;display:flex;flex-direction:column;gap:6px}
.tp-side fieldset{border:1px solid #ccc;border-radius:4px;padding:4px 8px;margin:0}
.tp-side label{display:flex;align-items:center;gap:6px}
.tp-side label span.n{width:9ch;flex:none}.tp-side input[type=range]{flex:1}
.tp-side output{width:7ch;text-align:right;font-family:monospace}
.tp-log{height:160px;overflow:auto;background:#111;color:#cfc;font:12px monospace;padding:4px;margin:0;white-space:pre-wrap}
.tp-row{display:flex;gap:6px}.tp-row input[type=text]{flex:1;font-family:monospace}
.tp-warn{color:#a40}`;

function el(tag, attrs = {}, ...kids) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') e.className = v; else if (k === 'text') e.textContent = v; else e.setAttribute(k, v);
  }
  for (const k of kids) e.append(k);
  return e;
}

function slider(id, name, min, max, value, unit = '°') {
  const input = el('input', { type: 'range', id, min, max, step: '0.5', value: String(value) });
  const out = el('output', { for: id, text: `${value}${unit}` });
  input.addEventListener('input', () => { out.textContent = `${input.value}${unit}`; });
  return { input, row: el('label', {}, el('span', { class: 'n', text: name }), input, out) };
}

/**
 * Mount the live prototype into `root`. Options: seed (noise seed, 1), timing ('bus' | 'simavr'),
 * sensors ('thesis' | 'datasheet' | 'datasheet-calibrated': the GY-87's sensor model, the
 * harness's --sensor-model [--calibrated]; a select on the page changes it, power-cycling the
 * board). Returns a handle: {worker, state(), send(text), destroy()}.
 */
export function mount(root, opts = {}) {
  if (!document.getElementById('tp-style')) document.head.append(el('style', { id: 'tp-style', text: CSS }));
  const view = el('div', { class: 'tp-view' });
  const hud = el('div', { class: 'tp-hud', id: 'tp-hud', text: 'starting…' });
  view.append(hud);
  const roll = slider('base-roll', 'base roll', -45, 45, 0);
  const pitch = slider('base-pitch', 'base pitch', -45, 45, 0);
  const yaw = slider('base-yaw', 'base yaw', -180, 180, 0);
  const tyaw = slider('target-yaw', 'target yaw', -90, 90, 30);
  const tel = slider('target-elev', 'target elev.', 0, 85, 30);
  const scen = el('select', { id: 'scenario' }, el('option', { value: '', text: 'sliders (live)' }));
  for (const [k, s] of Object.entries(scenarios)) if (k[0] !== '_') scen.append(el('option', { value: k, text: s.label }));
  const skipped = Object.keys(scenarios._skipped || {});
  const mode = el('select', { id: 'pointing-mode' },
    el('option', { value: 'off', text: 'off: servos as commanded (U)' }),
    el('option', { value: 'host', text: 'host: page reads F, solves IK, sends U (thesis)' }),
    el('option', { value: 'onboard', text: 'onboard: firmware solves IK (T yaw elev)' }));
  const faults = el('fieldset', {}, el('legend', { text: 'GY-87 faults' }));
  const faultBoxes = {};
  for (const f of ['noack-mpu', 'noack-hmc', 'freeze-mpu', 'freeze-hmc', 'mag-overflow']) {
    const cb = el('input', { type: 'checkbox', id: `fault-${f}` });
    cb.addEventListener('change', () => worker.postMessage({ type: 'fault', name: f, on: cb.checked }));
    faultBoxes[f] = cb;
    faults.append(el('label', {}, cb, f));
  }
  // the GY-87's sensor model (gy87.js; the harness's --sensor-model): a new board on change
  const sensors = el('select', { id: 'sensor-model' },
    el('option', { value: 'thesis', text: 'thesis (noise sigmas of the thesis)' }),
    el('option', { value: 'datasheet', text: 'datasheet: noise densities, zero-g offsets, bias walk, steel hull' }),
    el('option', { value: 'datasheet-calibrated', text: 'datasheet, calibrated (no offsets, no hull iron)' }));
  sensors.value = ['thesis', 'datasheet', 'datasheet-calibrated'].includes(opts.sensors) ? opts.sensors : 'thesis';
  faults.append(el('label', {}, 'sensors', sensors));
  // the ship's gyrocompass (PROTOCOL.md "H and NMEA HDT"): $HEHDT sentences of the true heading
  // into the firmware's UART (worker.js, gyrocompass.js) and H1; unticked: no feed and H0
  const gcBox = el('input', { type: 'checkbox', id: 'gyrocompass' });
  const num = (id, value, min, max, step) => el('input', { type: 'number', id, value: String(value), min: String(min), max: String(max), step: String(step), style: 'width:6ch' });
  const gcHz = num('gc-hz', 10, 1, 50, 1), gcNoise = num('gc-noise', 0.1, 0, 5, 0.05), gcBias = num('gc-bias', 0, -20, 20, 0.5);
  const heading = el('fieldset', {}, el('legend', { text: 'heading' }),
    el('label', {}, gcBox, "ship's gyrocompass (H1): NMEA $HEHDT into the serial port"),
    el('label', {}, gcHz, 'Hz, noise', gcNoise, '° RMS, bias', gcBias, '°'));
  const log = el('pre', { class: 'tp-log', id: 'serial-log' });
  const cmd = el('input', { type: 'text', id: 'serial-input', placeholder: 'R, F, Q, I, U10 -20 30, T 30 30, S5 …' });
  const sendBtn = el('button', { id: 'serial-send', text: 'send' });
  const resetBtn = el('button', { id: 'reset', text: 'reset (DTR)' });
  const status = el('div', { id: 'tp-status', class: 'tp-warn' });
  const side = el('div', { class: 'tp-side' },
    el('fieldset', {}, el('legend', { text: 'base attitude' }), el('label', {}, 'play', scen), roll.row, pitch.row, yaw.row,
      skipped.length ? el('div', { class: 'tp-warn', text: `not in this build: ${skipped.join(', ')}` }) : ''),
    el('fieldset', {}, el('legend', { text: 'pointing' }), el('label', {}, mode), tyaw.row, tel.row),
    heading, faults,
    el('div', {}, el('b', { text: 'serial monitor' }), ' (9600 baud; the firmware waits for ', el('code', { text: 'a' }), ')'),
    log, el('div', { class: 'tp-row' }, cmd, sendBtn, resetBtn), status);
  root.append(el('div', { class: 'tp-root' }, view, side));

  // ---------------------------------------------------------------- the worker
  const url = URL.createObjectURL(new Blob([workerCode], { type: 'text/javascript' }));
  const worker = new Worker(url);
  let st = { t: 0, ratio: 1, joints: [0, 0, 0], widths: [0, 0, 0], att: [0, 0, 0], pulses: [0, 0, 0] };
  let lineBuf = '';
  let lines = 0;
  const listeners = [];
  const appendLog = (text) => {
    log.append(text);
    lines += (text.match(/\n/g) || []).length;
    while (lines > 400 && log.firstChild) { log.removeChild(log.firstChild); lines = (log.textContent.match(/\n/g) || []).length; }
    log.scrollTop = log.scrollHeight;
  };
  worker.onmessage = (ev) => {
    const m = ev.data;
    if (m.type === 'serial') {
      appendLog(m.text.replace(/\r/g, ''));
      lineBuf += m.text;
      let i;
      while ((i = lineBuf.indexOf('\n')) >= 0) {
        const line = lineBuf.slice(0, i).replace(/\r$/, '');
        lineBuf = lineBuf.slice(i + 1);
        onLine(line);
      }
    } else if (m.type === 'state') {
      st = m;
    } else if (m.type === 'error') {
      status.textContent = m.message;
    }
  };
  worker.onerror = (e) => { status.textContent = `worker: ${e.message}`; };
  const startBoard = () => worker.postMessage({ type: 'start', seed: opts.seed ?? 1, timing: opts.timing || 'bus',
    sensorModel: sensors.value === 'thesis' ? 'thesis' : 'datasheet', calibrated: sensors.value === 'datasheet-calibrated' });
  startBoard();
  const send = (text) => worker.postMessage({ type: 'send', text });
  const postGyrocompass = () => {
    const hz = Math.min(50, Math.max(1, Number(gcHz.value) || 10));
    const noise = Math.max(0, Number(gcNoise.value) || 0), bias = Number(gcBias.value) || 0;
    worker.postMessage({ type: 'gyrocompass', hz: gcBox.checked ? hz : 0, noise, bias });
  };
  gcBox.addEventListener('change', () => {
    postGyrocompass();
    if (ready) send(gcBox.checked ? 'H1\n' : 'H0\n');
  });
  for (const i of [gcHz, gcNoise, gcBias]) i.addEventListener('change', () => { if (gcBox.checked) postGyrocompass(); });
  sensors.addEventListener('change', () => { // a new board: the same base, faults and gyrocompass
    ready = false;
    startBoard();
    if (scen.value) worker.postMessage({ type: 'scenario', rows: scenarios[scen.value].rows });
    else sendAttitude();
    for (const [f, cb] of Object.entries(faultBoxes)) if (cb.checked) worker.postMessage({ type: 'fault', name: f, on: true });
    postGyrocompass();
  });

  // handshake: answer the firmware's "a" (the thesis host's first step)
  let ready = false;
  let theta = [0, 0, 0];
  let lastT = null;
  function onLine(line) {
    if (line === 'a') { ready = false; send('a'); }
    if (line.startsWith('HMC5883l connection')) {
      ready = true; lastT = null; applyMode(); setTimeout(startScene, 0);
      if (gcBox.checked) send('H1\n'); // after a reset the firmware boots with its stored source
    }
    for (const f of listeners) f(line);
    if (mode.value === 'host' && line.startsWith('F ')) {
      const p = line.split(/\s+/);
      if (p.length >= 6 && Number(p[5]) === 0) {
        const base = [Number(p[2]), Number(p[3]), Number(p[4])];
        const th = solveClosedForm([rad(Number(tyaw.input.value)), -rad(Number(tel.input.value))], base, theta);
        if (th) { theta = th; send(`U${deg(th[0]).toFixed(1)} ${deg(th[1]).toFixed(1)} ${deg(th[2]).toFixed(1)}\n`); }
      }
    }
  }
  const sendAttitude = () => {
    if (scen.value) return;
    worker.postMessage({ type: 'attitude', att: [rad(+roll.input.value), rad(+pitch.input.value), rad(+yaw.input.value)] });
  };
  for (const s of [roll, pitch, yaw]) s.input.addEventListener('input', sendAttitude);
  scen.addEventListener('change', () => {
    if (scen.value) worker.postMessage({ type: 'scenario', rows: scenarios[scen.value].rows });
    else sendAttitude();
  });
  // onboard (protocol 2): "T yaw elev" when the target changes, at most every 250 ms (each T
  // writes the EEPROM record); leaving it takes a U (PROTOCOL.md): hold the present joints
  let tTimer = 0;
  function applyMode() {
    if (!ready) return;
    if (mode.value === 'onboard') {
      if (tTimer) return;
      const t = `T${(+tyaw.input.value).toFixed(1)} ${(+tel.input.value).toFixed(1)}\n`;
      if (t !== lastT) {
        send(t); lastT = t;
        tTimer = setTimeout(() => { tTimer = 0; applyMode(); }, 250);
      }
    } else if (lastT !== null) {
      send(`U${st.joints.map((j) => Math.trunc(j)).join(' ')}\n`);
      lastT = null;
    }
  }
  mode.addEventListener('change', applyMode);
  for (const s of [tyaw, tel]) s.input.addEventListener('input', applyMode);
  const hostTimer = setInterval(() => { if (ready && mode.value === 'host') send('F'); }, 100);
  const doSend = () => { if (cmd.value) { send(cmd.value + '\n'); appendLog(`> ${cmd.value}\n`); cmd.value = ''; } };
  sendBtn.addEventListener('click', doSend);
  cmd.addEventListener('keydown', (e) => { if (e.key === 'Enter') doSend(); });
  resetBtn.addEventListener('click', () => worker.postMessage({ type: 'reset' }));

  // ---------------------------------------------------------------- three.js scene
  // Set up after the firmware's banner (or 1.5 s): creating the WebGL context blocks the main
  // thread for a while (much longer with software GL), and the serial monitor comes first.
  let raf = 0;
  let renderer = null;
  let sceneStarted = false;
  function startScene() {
    if (sceneStarted) return;
    sceneStarted = true;
    renderer = new THREE.WebGLRenderer({ antialias: true });
    renderer.setPixelRatio(Math.min(2, window.devicePixelRatio || 1));
    view.prepend(renderer.domElement);
    const scene = new THREE.Scene();
    scene.background = new THREE.Color(0xf4f6f8);
    const camera = new THREE.PerspectiveCamera(40, 1, 0.1, 500);
    camera.up.set(0, 0, 1);
    camera.position.set(34, -40, 30);
    camera.lookAt(6, 2, 8);
    scene.add(new THREE.HemisphereLight(0xffffff, 0x777788, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.5);
    sun.position.set(20, -10, 40);
    scene.add(sun);
    const grid = new THREE.GridHelper(60, 12, 0x99aabb, 0xccd4dd);
    grid.rotation.x = Math.PI / 2;
    scene.add(grid);
    const world = new THREE.AxesHelper(8);
    scene.add(world);
    const baseGroup = new THREE.Group();
    scene.add(baseGroup);
    const plate = new THREE.Mesh(new THREE.BoxGeometry(16, 12, 0.8), new THREE.MeshStandardMaterial({ color: 0x8899aa }));
    plate.position.z = -0.4;
    baseGroup.add(plate);
    baseGroup.add(new THREE.AxesHelper(6));
    const linkMat = new THREE.MeshStandardMaterial({ color: 0xdd7722 });
    const jointMat = new THREE.MeshStandardMaterial({ color: 0x334455 });
    const links = [0, 1, 2].map(() => { const m = new THREE.Mesh(new THREE.CylinderGeometry(0.6, 0.6, 1, 16), linkMat); scene.add(m); return m; });
    const joints = [0, 1, 2, 3].map(() => { const m = new THREE.Mesh(new THREE.SphereGeometry(0.9, 16, 12), jointMat); scene.add(m); return m; });
    const rayGeo = new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(), new THREE.Vector3()]);
    const ray = new THREE.Line(rayGeo, new THREE.LineBasicMaterial({ color: 0xcc0000 }));
    scene.add(ray);
    const tgtGeo = new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(), new THREE.Vector3()]);
    const tgt = new THREE.Line(tgtGeo, new THREE.LineDashedMaterial({ color: 0x0044cc, dashSize: 1.5, gapSize: 1 }));
    scene.add(tgt);
    const star = new THREE.Mesh(new THREE.SphereGeometry(1.2, 12, 8), new THREE.MeshBasicMaterial({ color: 0x0044cc }));
    scene.add(star);
    const yAxis = new THREE.Vector3(0, 1, 0);
    function place(mesh, a, b) {
      const d = new THREE.Vector3().subVectors(b, a);
      mesh.position.copy(a).addScaledVector(d, 0.5);
      mesh.scale.set(1, Math.max(d.length(), 1e-6), 1);
      mesh.quaternion.setFromUnitVectors(yAxis, d.normalize());
    }
    let lastDraw = 0;
    function draw(now) {
      raf = requestAnimationFrame(draw);
      if (now - lastDraw < 33) return; // 30 frames/s: leave the cores to the emulation
      lastDraw = now;
      const w = view.clientWidth || 420, h = view.clientHeight || 420;
      if (renderer.domElement.width !== Math.round(w * renderer.getPixelRatio())) {
        renderer.setSize(w, h, false);
        renderer.domElement.style.width = '100%';
        renderer.domElement.style.height = '100%';
        camera.aspect = w / h;
        camera.updateProjectionMatrix();
      }
      const th = st.joints.map(rad);
      const F = frames(th, st.att);
      const R = F[0];
      baseGroup.setRotationFromMatrix(new THREE.Matrix4().set(R[0][0], R[0][1], R[0][2], 0, R[1][0], R[1][1], R[1][2], 0, R[2][0], R[2][1], R[2][2], 0, 0, 0, 0, 1));
      const pts = F.map((T) => new THREE.Vector3(T[0][3], T[1][3], T[2][3]));
      for (let i = 0; i < 3; i++) place(links[i], pts[i], pts[i + 1]);
      for (let i = 0; i < 4; i++) joints[i].position.copy(pts[i]);
      const T = F[3];
      const tip = pts[3];
      const dir = new THREE.Vector3(T[0][0], T[1][0], T[2][0]);
      rayGeo.setFromPoints([tip, tip.clone().addScaledVector(dir, 18)]);
      const ty = rad(+tyaw.input.value), te = rad(+tel.input.value);
      const tdir = new THREE.Vector3(Math.cos(ty) * Math.cos(te), Math.sin(ty) * Math.cos(te), Math.sin(te));
      tgtGeo.setFromPoints([tip, tip.clone().addScaledVector(tdir, 20)]);
      tgt.computeLineDistances();
      star.position.copy(tip).addScaledVector(tdir, 20);
      renderer.render(scene, camera);
      const [pe, el2] = pointing(th, st.att);
      const slow = st.ratio < 0.95 ? ` (machine too slow: ${st.ratio.toFixed(2)}× real time)` : '';
      hud.textContent = `t ${st.t.toFixed(1)} s  ${st.ratio.toFixed(2)}× real time${slow}\n`
        + `joints ${st.joints.map((j) => j.toFixed(1)).join(' ')}°  pointing yaw ${deg(pe).toFixed(1)}° elev ${(-deg(el2)).toFixed(1)}°`;
      hud.style.whiteSpace = 'pre';
    }
    raf = requestAnimationFrame(draw);
  }
  const sceneTimer = setTimeout(startScene, 1500);

  return {
    worker,
    state: () => st,
    send,
    onLine: (f) => listeners.push(f),
    destroy() {
      cancelAnimationFrame(raf);
      clearInterval(hostTimer);
      clearTimeout(tTimer);
      worker.terminate();
      URL.revokeObjectURL(url);
      clearTimeout(sceneTimer);
      if (renderer) renderer.dispose();
      root.replaceChildren();
    },
  };
}
