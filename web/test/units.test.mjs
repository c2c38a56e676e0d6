// Small checks of the JS pieces against independent references (C semantics, the HEX format,
// the harness's error messages for bad scenario files).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { lround, parseTable, SRC_SCENARIO, SRC_COUNTS, mix64 } from '../src/gy87.js';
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
