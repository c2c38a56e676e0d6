// The same firmware, scenario, host bytes and faults on both emulators: the simavr harness
// (firmware/twin, C, libsimavr 1.6, in lockstep) and the JS machine (src/machine.js, avr8js) must
// give the same serial bytes, at the same emulated times, and servo pulses within 10 us.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, readFileSync } from 'node:fs';
import { runJs, runTwin, TWIN, ELF, HEX } from './twin_driver.mjs';

// Base attitude (s, degrees: roll pitch yaw): rest, a 20 deg roll step at 1 s, a yaw ramp
// through +-180 deg, a pitch sine (0.5 Hz, Case II-like amplitude), back to rest.
function scenario() {
  const rows = [[0, 0, 0, 0], [1.0, 0, 0, 0], [1.02, 20, 0, 0], [2.5, 20, 0, 0], [3.0, 20, -10, 150], [3.5, 20, -10, 190]];
  for (let k = 1; k <= 40; k++) {
    const t = 3.5 + k * 0.1;
    rows.push([Number(t.toFixed(2)), 20 - k * 0.5, -10 + 15 * Math.sin(Math.PI * (t - 3.5)), 190 - k]);
  }
  rows.push([9.0, 0, 0, 0], [14.0, 0, 0, 0]);
  return rows;
}

// Host commands (PROTOCOL.md) and GY-87 faults, interleaved with runs.
// onboard: the firmware has protocol 2's T mode (issue 11): point at targets on board too
function schedule(onboard) {
  const s = [{ run: 0.3 }, { send: 'a' }, { run: 0.2 }, { send: 'I' }, { run: 0.1 }, { send: 'V1\n' }, { run: 0.1 }];
  const cmds = ['F', 'R', 'Q', 'U10 -20.5 30\n', 'F', 'U100 -5 -300\n', 'xyz', 'R', 'U10 20\n', 'S5\n'];
  if (onboard) cmds.push('T30 30\n', 'P', 'T-20.5 45.25\n', 'P');
  for (const c of cmds) s.push({ send: c }, { run: 0.15 });
  s.push({ run: 1.0 }, { send: 'S0\n' }, { run: 0.2 });
  const faults = [['noack-mpu', 4.0, 5.0], ['freeze-hmc', 5.5, 7.0], ['mag-overflow', 7.5, 8.2], ['noack-hmc', 8.6, 9.2], ['freeze-mpu', 9.5, 11.0]];
  let t = s.reduce((a, x) => a + (x.run || 0), 0);
  const polls = ['F', 'Q', 'R'];
  let k = 0;
  const at = (tt) => { if (tt > t) { s.push({ run: Number((tt - t).toFixed(6)) }); t = tt; } };
  for (const [name, on, off] of faults) {
    at(on); s.push({ fault: name, on: true });
    for (let tt = on + 0.25; tt < off; tt += 0.25) { at(Number(tt.toFixed(2))); s.push({ send: polls[k++ % 3] }); }
    at(off); s.push({ fault: name, on: false });
    at(off + 0.3); s.push({ send: 'Q' });
  }
  if (onboard) { at(11.3); s.push({ send: 'P' }); }
  at(11.6); s.push({ send: 'U-30 45 0\nF' });
  at(12.0);
  return s;
}

const fmt = (c) => (c / 16e6).toFixed(6);

test('simavr harness and JS machine: same serial bytes and servo pulses over 12 s, faults included', { timeout: 300000 }, async () => {
  for (const f of [TWIN, ELF, HEX]) assert.ok(existsSync(f), `${f} missing: run 'make firmware' first`);
  const opts = { scenario: scenario(), seed: 7 };
  const onboard = readFileSync(HEX, 'utf8').length > 0 && /proto=[2-9]/.test(readFileSync(ELF, 'latin1'));
  const sched = schedule(onboard);
  const tw = await runTwin(sched, opts);
  const js = runJs(sched, opts);
  assert.equal(js.cycles, tw.cycles, 'both ran the same number of cycles');
  const text = (x) => Buffer.from(x.serial.map((p) => p[1])).toString('latin1');
  const a = text(tw), b = text(js);
  // the run must exercise what it claims: banner, replies, stream rows, every fault flag
  assert.match(a, /MPU6050 connection successful/);
  assert.match(a, /^F \d+ /m);
  assert.match(a, /^E 7 R fault/m);
  assert.match(a, /^\d+(,-?\d+){9},[01]\r$/m);
  const flags = [...a.matchAll(/^Q \d+ (\d+) /gm)].reduce((o, m) => o | Number(m[1]), 0);
  assert.equal(flags & 0x3b, 0x3b, `latched flags seen: ${flags} (want MPU_NACK, MPU_FROZEN, HMC_NACK, HMC_FROZEN, HMC_OVERFLOW)`);
  if (onboard) assert.match(a, /^P 1 -20\.50 45\.25 /m);
  assert.equal(b, a, 'serial bytes differ');
  const ta = tw.serial.map((p) => p[0].toFixed(6)), tb = js.serial.map((p) => fmt(p[0]));
  assert.deepEqual(tb, ta, 'serial byte times differ');
  assert.ok(tw.pulses.length > 3 * 50 * 11, `only ${tw.pulses.length} pulses`);
  assert.equal(js.pulses.length, tw.pulses.length, 'number of servo pulses');
  let worst = 0;
  for (let i = 0; i < tw.pulses.length; i++) {
    const [t1, c1, w1] = tw.pulses[i], [t2, c2, w2] = js.pulses[i];
    assert.equal(c2, c1, `pulse ${i}: channel`);
    assert.ok(Math.abs(t2 - t1) < 2e-6, `pulse ${i}: rise at ${t2} vs ${t1}`);
    worst = Math.max(worst, Math.abs(w2 - w1));
  }
  assert.ok(worst <= 10, `servo widths differ by up to ${worst} us`);
  const widths = new Set(tw.pulses.map((p) => Math.round(p[2])));
  assert.ok(widths.size >= 4, 'the U commands moved the servos');
});

// Six degrees of freedom (issue 19): a scenario of 10 columns (t roll pitch yaw in s and degrees,
// fx fy fz in m/s^2, wx wy wz in rad/s) is what the accelerometer and gyroscope feel; both
// emulators must stream the same raw counts from it, and those counts must follow the scenario's
// specific force, not a body at rest.
function scenario6() {
  const rows = [];
  const g = 9.80665;
  for (let k = 0; k <= 300; k++) {
    const t = k * 0.02, w = 2 * Math.PI / 2.0;
    const roll = 10 * Math.sin(w * t), droll = (10 * Math.PI / 180) * w * Math.cos(w * t);
    const r = roll * Math.PI / 180;
    // a sensor 15 m up a mast: centripetal and tangential terms on top of gravity
    const fy = g * Math.sin(r) - 15 * (-(10 * Math.PI / 180) * w * w * Math.sin(w * t));
    const fz = g * Math.cos(r) - 15 * droll * droll;
    rows.push([Number(t.toFixed(2)), Number(roll.toFixed(5)), 0, 0, 0, Number(fy.toFixed(5)), Number(fz.toFixed(5)), Number(droll.toFixed(6)), 0, 0]);
  }
  return rows;
}

test('six-degree-of-freedom scenario: same streamed counts on both emulators, following its specific force', { timeout: 120000 }, async () => {
  for (const f of [TWIN, ELF, HEX]) assert.ok(existsSync(f), `${f} missing: run 'make firmware' first`);
  const scn = scenario6();
  const sched = [{ run: 0.3 }, { send: 'a' }, { run: 0.3 }, { send: 'S10\n' }, { run: 4.0 }, { send: 'S0\n' }, { run: 0.1 }];
  const tw = await runTwin(sched, { scenario: scn, seed: 3 });
  const js = runJs(sched, { scenario: scn, seed: 3 });
  const text = (x) => Buffer.from(x.serial.map((p) => p[1])).toString('latin1');
  const a = text(tw);
  assert.equal(text(js), a, 'serial bytes differ');
  const rows = [...a.matchAll(/^(\d+)((?:,-?\d+){9}),[01]\r$/gm)].map((m) => [Number(m[1]), ...m[2].slice(1).split(',').map(Number)]);
  assert.ok(rows.length >= 30, `only ${rows.length} stream rows`);
  let worstAz = 0, worstRest = 0;
  for (const [tUs, , , azWord] of rows) {
    const t = tUs * 1e-6;
    const az = 4 * azWord;  // the firmware's +-8 g word -> counts at the sketch's +-2 g (x4)
    const k = Math.min(scn.length - 2, Math.floor(t / 0.02)), u = (t - scn[k][0]) / (scn[k + 1][0] - scn[k][0]);
    const fz = scn[k][6] + u * (scn[k + 1][6] - scn[k][6]);
    const roll = (scn[k][1] + u * (scn[k + 1][1] - scn[k][1])) * Math.PI / 180;
    worstAz = Math.max(worstAz, Math.abs(az - (16600 * fz / 9.80665 - 800)));
    worstRest = Math.max(worstRest, Math.abs(az - (16600 * Math.cos(roll) - 800)));
  }
  // noise sigma 60 counts (the thesis default) and a few ms between the read and t_us
  assert.ok(worstAz < 400, `az is ${worstAz} counts from the scenario's specific force`);
  assert.ok(worstRest > 1000, `az is only ${worstRest} counts from a body at rest: the scenario's f was not played`);
});

// A GY-87 clone (QMC5883L at 0x0D instead of the HMC5883L): the same bytes on both emulators,
// the magnetometer faults included (they act on whichever chip is fitted).
test('simavr harness and JS machine agree with a QMC5883L', { timeout: 300000 }, async () => {
  const rows = [[0, 0, 0, 0], [1.0, 0, 0, 30], [2.0, 10, -5, 120], [6.0, 10, -5, 120]];
  const s = [{ run: 0.3 }, { send: 'a' }, { run: 0.3 }, { send: 'I' }, { run: 0.2 }, { send: 'S10\n' },
    { run: 1.0 }, { send: 'S0\n' }, { run: 0.3 }];
  for (const [name, dur] of [['freeze-hmc', 1.3], ['mag-overflow', 0.5], ['noack-hmc', 0.5]]) {
    s.push({ fault: name, on: true }, { run: dur }, { send: 'Q' }, { run: 0.2 });
    s.push({ fault: name, on: false }, { run: 1.2 }, { send: 'F' }, { run: 0.2 });
  }
  const opts = { scenario: rows, seed: 5, magnetometer: 'qmc5883l' };
  const tw = await runTwin(s, opts);
  const js = runJs(s, opts);
  const text = (x) => Buffer.from(x.serial.map((p) => p[1])).toString('latin1');
  const a = text(tw);
  assert.match(a, /QMC5883L connection successful/);
  assert.match(a, /mag=qmc5883l/);
  const flags = [...a.matchAll(/^Q \d+ (\d+) /gm)].reduce((o, m) => o | Number(m[1]), 0);
  assert.equal(flags & 0x38, 0x38, `latched flags seen: ${flags} (want HMC_NACK, HMC_FROZEN, HMC_OVERFLOW)`);
  assert.equal(text(js), a, 'serial bytes differ');
  assert.equal(js.cycles, tw.cycles);
});

// The datasheet sensor model (the harness's --sensor-model datasheet [--calibrated]; gy87.c
// datasheet_sensor, gy87.js datasheetSensor; the figures of firmware/hardware.json section
// gy87_datasheet): for the same seed both emulators must give the firmware the same counts,
// exactly: the streamed raw words are compared byte for byte. Both use the same integer hash
// (splitmix64's finaliser, BigInt in JS) and the same Box-Muller deviate; the only floating-point
// functions on the way are sqrt (correctly rounded in both) and log/cos (glibc's and V8's agree
// on these arguments; a last-bit difference would show here as a count one apart).
test('datasheet sensor model: the same counts on both emulators for a seed, calibrated or not', { timeout: 120000 }, async () => {
  for (const f of [TWIN, ELF, HEX]) assert.ok(existsSync(f), `${f} missing: run 'make firmware' first`);
  const scn = [[0, 0, 0, 0], [0.8, 0, 0, 30], [1.6, 10, -5, 120], [3.0, -10, 5, 200]];
  const sched = [{ run: 0.3 }, { send: 'a' }, { run: 0.3 }, { send: 'S10\n' }, { run: 2.6 }, { send: 'S0\n' }, { run: 0.1 }];
  const text = (x) => Buffer.from(x.serial.map((p) => p[1])).toString('latin1');
  const rowsOf = (s) => [...s.matchAll(/^(\d+)((?:,-?\d+){9}),[01]\r$/gm)].map((m) => m[2].slice(1).split(',').map(Number));
  const streams = {};
  for (const calibrated of [false, true]) {
    const opts = { scenario: scn, seed: 9, sensorModel: 'datasheet', calibrated };
    const tw = await runTwin(sched, opts);
    const js = runJs(sched, opts);
    const a = text(tw);
    assert.match(a, /HMC5883l connection successful/);
    assert.equal(text(js), a, `serial bytes differ (calibrated ${calibrated})`);
    assert.equal(js.cycles, tw.cycles);
    streams[calibrated] = rowsOf(a);
    assert.ok(streams[calibrated].length >= 25, `only ${streams[calibrated].length} stream rows`);
  }
  // not vacuous: the uncalibrated board carries the accelerometer's zero-g offsets (the
  // datasheet's tolerance: 50 mg X, Y, 80 mg Z) and the hull's iron; the noise, the bias walk
  // and the seed are the same, so an accelerometer word differs by a constant, within the
  // tolerance (counts of the thesis's range / 4 at the firmware's +-8 g; +-2 words of rounding)
  const [raw, cal] = [streams[false], streams[true]];
  assert.equal(raw.length, cal.length);
  const tol = [0.050, 0.050, 0.080], gain = [16400, 16500, 16600];
  let magDiff = 0;
  for (let i = 0; i < 3; i++) {
    const d = raw.map((r, k) => r[i] - cal[k][i]);
    assert.ok(Math.max(...d) - Math.min(...d) <= 2, `accel ${'xyz'[i]}: the offset is not constant (${Math.min(...d)}..${Math.max(...d)})`);
    assert.ok(Math.abs(d[0]) <= tol[i] * gain[i] / 4 + 2, `accel ${'xyz'[i]}: offset ${d[0]} words beyond the datasheet's tolerance`);
    assert.ok(Math.abs(d[0]) >= 1, `accel ${'xyz'[i]}: no zero-g offset`);
    for (let k = 0; k < raw.length; k++) magDiff = Math.max(magDiff, Math.abs(raw[k][6 + i] - cal[k][6 + i]));
    for (let k = 0; k < raw.length; k++) assert.equal(raw[k][3 + i], cal[k][3 + i], 'the gyro is the same calibrated or not');
  }
  assert.ok(magDiff >= 10, `the hull's iron moved the magnetometer by only ${magDiff} counts`);
});
