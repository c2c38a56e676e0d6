// worker.js - runs the emulated prototype off the page's main thread (a Web Worker), paced to
// the wall clock: each slice runs the emulated time that has passed on the wall clock (at most
// 50 ms of it); when the machine cannot keep up it does not sprint to catch up but reports the
// ratio of emulated to wall time ("0.8x real time").
//
// Messages in:  {type:'start', seed, timing, sensorModel, calibrated} (again: a new board, power cycled)
//               {type:'send', text}   {type:'reset'}
//               {type:'gyrocompass', hz, noise, bias} the ship's gyrocompass: $HEHDT sentences of
//                 the true heading into the UART (hz 0: off; the harness's `gyrocompass` command)
//               {type:'attitude', att:[roll,pitch,yaw] rad, rate?}   {type:'scenario', rows} (rows [t, roll, pitch, yaw] rad, or + fx fy fz m/s², wx wy wz rad/s)
//               {type:'fault', name, on}   {type:'pause', on}   {type:'speed', factor}
// Messages out: {type:'serial', text}   {type:'state', t, ratio, joints, widths, att, pulses}
import { Machine, F_CPU } from './machine.js';
import { parseTable, SRC_SCENARIO, FAULTS } from './gy87.js';
import hex from '../../firmware/build/basecomp.hex';

let m = null;
let running = false;
let out = [];
let paused = false;
let factor = 1;
let wallRef = 0, emuRef = 0;
let statWall = 0, statEmu = 0, ratio = 1;

function post() {
  if (out.length) {
    self.postMessage({ type: 'serial', text: String.fromCharCode(...out) });
    out = [];
  }
  self.postMessage({
    type: 'state',
    t: m.seconds(),
    ratio,
    joints: m.joints(),
    widths: m.servo.map((s) => s.width),
    pulses: m.servo.map((s) => s.pulses),
    att: m.gy.attitudeNow(),
  });
}

function slice() {
  if (!m) return;
  const now = performance.now() / 1000;
  if (!paused) {
    let want = emuRef + (now - wallRef) * factor;
    const have = m.seconds();
    if (want - have > 0.25 * factor) { // fell behind: drop the backlog (no sprint to catch up)
      wallRef = now - 0.05; emuRef = have; want = have + 0.05 * factor;
    }
    const budgetEnd = performance.now() + 40; // then let messages in
    while (m.seconds() < want && performance.now() < budgetEnd) {
      m.runUntil(Math.min(Math.round(want * F_CPU), m.now() + 32000));
    }
    statEmu += m.seconds() - have;
  } else {
    wallRef = now; emuRef = m.seconds();
  }
  const dt = performance.now() / 1000 - statWall;
  if (dt >= 0.5) {
    ratio = paused ? 0 : statEmu / dt;
    statWall = performance.now() / 1000; statEmu = 0;
  }
  post();
  setTimeout(slice, 0);
}

self.onmessage = (ev) => {
  const msg = ev.data;
  try {
    if (msg.type === 'start') {
      if (m) post(); // the old board's last bytes
      m = new Machine(hex, { seed: msg.seed ?? 1, timing: msg.timing || 'bus', thesisCalibration: true,
        sensorModel: msg.sensorModel || 'thesis', calibrated: !!msg.calibrated,
        onSerial: (b) => out.push(b) });
      wallRef = statWall = performance.now() / 1000;
      emuRef = 0;
      if (!running) { running = true; setTimeout(slice, 0); }
    } else if (!m) {
      throw new Error(`worker: '${msg.type}' before 'start'`);
    } else if (msg.type === 'send') {
      m.send(msg.text);
    } else if (msg.type === 'reset') {
      m.reset();
    } else if (msg.type === 'attitude') {
      m.gy.setLive(msg.att, msg.rate || [0, 0, 0]);
    } else if (msg.type === 'scenario') {
      m.gy.setScenario(typeof msg.rows === 'string' ? parseTable(msg.rows, SRC_SCENARIO, 'scenario')
        : msg.rows.map((r) => ({ t: r[0], v: r.slice(1) }))); // [roll pitch yaw (rad)] or + f (m/s^2), w (rad/s)
    } else if (msg.type === 'fault') {
      if (!(msg.name in FAULTS)) throw new Error(`worker: unknown fault '${msg.name}'`);
      if (msg.on) m.gy.faults |= FAULTS[msg.name]; else m.gy.faults &= ~FAULTS[msg.name];
    } else if (msg.type === 'gyrocompass') {
      m.gyrocompass(Number(msg.hz) || 0, Number(msg.noise ?? 0), Number(msg.bias ?? 0));
    } else if (msg.type === 'pause') {
      paused = !!msg.on;
    } else if (msg.type === 'speed') {
      factor = Math.max(0.01, Math.min(10, Number(msg.factor) || 1));
      wallRef = performance.now() / 1000; emuRef = m.seconds();
    }
  } catch (e) {
    self.postMessage({ type: 'error', message: String(e && e.message ? e.message : e) });
  }
};
