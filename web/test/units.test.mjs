// Small checks of the JS pieces against independent references (C semantics, the HEX format,
// the harness's error messages for bad scenario files).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { lround, parseTable, SRC_SCENARIO, SRC_COUNTS, mix64, GY87 } from '../src/gy87.js';
import { parseHex } from '../src/machine.js';

test('lround rounds halves away from zero, as C', () => {
  assert.deepEqual([2.5, -2.5, 0.49999999999999994, -0.5, 1e15 + 0.5].map(lround), [3, -3, 0, -1, 1e15 + 1]);
});

test('splitmix64 finaliser: the reference value of mix64(0)', () => {
  // splitmix64's first output for state 0 (Vigna's reference): 0xE220A8397B1DCDAF
  assert.equal(mix64(0n), 0xe220a8397b1dcdafn);
});

test('scenario and counts tables: bad rows are named by line and field', () => {
  assert.throws(() => parseTable('0 0 0 0\n1 2 x 4\n', SRC_SCENARIO, 'f.txt'), /f\.txt:2: field 3 is not a number/);
  assert.throws(() => parseTable('0 0 0\n', SRC_SCENARIO, 'f.txt'), /f\.txt:1: expected 4 columns/);
  assert.throws(() => parseTable('1 0 0 0\n1 0 0 0\n', SRC_SCENARIO, 'f.txt'), /f\.txt:2: time 1 does not increase/);
  assert.throws(() => parseTable('# only a comment\n', SRC_SCENARIO, 'f.txt'), /no data rows/);
  const r = parseTable('# c\n0, 90 0 -180\n', SRC_SCENARIO);
  assert.deepEqual(r[0].v.map((x) => +x.toFixed(12)), [+(Math.PI / 2).toFixed(12), 0, +(-Math.PI).toFixed(12)]);
  assert.equal(parseTable('0 1 2 3 4 5 6 7 8 9\n', SRC_COUNTS)[0].v[8], 9);
  // six degrees of freedom: 10 columns, f and w kept as given (m/s^2, rad/s), angles in rad
  const six = parseTable('0 90 0 0 1 2 9.8 0.1 0.2 0.3\n1 0 0 0 0 0 9.8 0 0 0\n', SRC_SCENARIO);
  assert.deepEqual(six[0].v.slice(3), [1, 2, 9.8, 0.1, 0.2, 0.3]);
  assert.throws(() => parseTable('0 0 0 0 0 0 9.8 0 0 0\n1 0 0 0\n', SRC_SCENARIO, 'f.txt'), /f\.txt:2: expected 10 columns .*fx fy fz/);
});

test('Intel HEX: data, checksum and errors by line', () => {
  const f = parseHex(':0400100001020304E2\n:00000001FF\n');
  assert.deepEqual([...f.slice(0x10, 0x14)], [1, 2, 3, 4]);
  assert.throws(() => parseHex(':0400100001020304E3\n'), /hex line 1: bad checksum/);
  assert.throws(() => parseHex('\n0400\n'), /hex line 2: does not start with ':'/);
});

// The datasheet sensor model against the datasheets' own figures (MPU-6050 PS rev 3.4 6.1-6.2:
// 0.005 deg/s/sqrt(Hz), 400 ug/sqrt(Hz), RMS = density x sqrt(DLPF bandwidth); HMC5883L: 2 mG
// per sample, / sqrt(n averaged)), the numbers written here, not read from hardware.json: the
// sample RMS of 4000 independent samples at rest (one per 1 kHz noise index) within 5 %, the
// counts' rounding (1/12 count^2) added.
test('datasheet sensor model: noise RMS by DLPF bandwidth and magnetometer averaging, as the datasheets say', () => {
  const g = new GY87(() => 0, 16e6, 5, 'hmc5883l', { sensorModel: 'datasheet', calibrated: true });
  const rms = (v) => { const m = v.reduce((a, b) => a + b, 0) / v.length; return Math.sqrt(v.reduce((a, b) => a + (b - m) ** 2, 0) / v.length); };
  const cases = [[0, 260, 256, 0x10, 1], [3, 44, 42, 0x70, 8], [6, 5, 5, 0x30, 2]];
  for (const [dlpf, accBw, gyroBw, cra, navg] of cases) {
    g.mpu[0x1a] = dlpf;
    g.hmc[0] = cra;
    const c = [];
    for (let k = 0; k < 4000; k++) c.push(g.counts((k + 0.5) / 1000));
    const want = [
      16500 * 400e-6 * Math.sqrt(accBw), // accelerometer y: 16500 counts per g
      (131 * 180 / Math.PI) * 0.005 * (Math.PI / 180) * Math.sqrt(gyroBw), // 131 LSB per deg/s
      355 * 0.002 / (354 / 1370) / Math.sqrt(navg), // 2 mG in counts of the 354-count unit at 1370/G
    ];
    const got = [rms(c.map((x) => x[1])), rms(c.map((x) => x[3])), rms(c.map((x) => x[6]))];
    for (let i = 0; i < 3; i++) {
      const w = Math.sqrt(want[i] ** 2 + 1 / 12);
      assert.ok(Math.abs(got[i] / w - 1) < 0.05, `DLPF ${dlpf}, ${navg} averaged: ${['accel', 'gyro', 'mag'][i]} RMS ${got[i].toFixed(3)} counts, datasheet ${w.toFixed(3)}`);
    }
  }
  // the uncalibrated board: seeded zero-g offsets within the tolerance (50, 50, 80 mg), a hull
  // whose hard iron is 0.2 of the field, the same seed giving the same board
  const a = new GY87(() => 0, 16e6, 5, 'hmc5883l', { sensorModel: 'datasheet' });
  const b = new GY87(() => 0, 16e6, 5, 'hmc5883l', { sensorModel: 'datasheet' });
  assert.deepEqual(a.accOffsetG, b.accOffsetG);
  [0.05, 0.05, 0.08].forEach((tol, i) => assert.ok(Math.abs(a.accOffsetG[i]) <= tol && a.accOffsetG[i] !== 0, `offset ${a.accOffsetG[i]} g`));
  assert.ok(Math.abs(Math.hypot(...a.hardIron) - 0.2) < 1e-12);
  for (let i = 0; i < 3; i++) for (let j = 0; j < 3; j++) assert.ok(Math.abs(a.softIron[i][j] - (i === j)) <= 0.05 && a.softIron[i][j] === a.softIron[j][i]);
  assert.notDeepEqual(new GY87(() => 0, 16e6, 6, 'hmc5883l', { sensorModel: 'datasheet' }).accOffsetG, a.accOffsetG);
  assert.throws(() => new GY87(() => 0, 16e6, 5, 'hmc5883l', { sensorModel: 'ideal' }), /sensorModel/);
  assert.throws(() => new GY87(() => 0, 16e6, 5, 'hmc5883l', { calibrated: true }), /calibrated needs/);
});
