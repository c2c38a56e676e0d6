// burst.test.mjs - issue 18 on the browser emulator (src/machine.js: the firmware HEX on avr8js):
// 500 x "U45 -45 30" written at once (as fast as the emulated UART takes them, like the simavr
// harness's pty) in V1 mode. Every acknowledgement must be of the command sent, every servo
// pulse 0 deg (boot) or the commanded angles, and the drops counted (Q rx_lost) -- the same
// verdict as tests/test_framing.py on the simavr twin.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { Machine } from '../src/machine.js';
import { HEX } from './twin_driver.mjs';

const lines = (bytes) => String.fromCharCode(...bytes).split('\r\n').filter((l) => l);

test('a burst of 500 commands never executes a command nobody sent', () => {
  const out = [];
  const pulses = [];
  const m = new Machine(readFileSync(HEX, 'utf8'), {
    seed: 5, timing: 'simavr', onSerial: (b) => out.push(b), onServo: (ch, w, t) => pulses.push([ch, w, t]),
  });
  m.runSeconds(0.3);
  m.send('a');
  m.runSeconds(0.5);
  m.send('V1\n');
  m.runSeconds(0.3);
  assert.ok(lines(out).includes('V 1'), lines(out).join('|'));
  out.length = 0;
  const burst = 'U45 -45 30\n'.repeat(500);
  for (let i = 0; i < burst.length;) {
    i += m.send(burst.slice(i, i + 64));
    m.runSeconds(0.0005);
  }
  for (let quiet = 0, n = -1; quiet < 2; quiet = out.length === n ? quiet + 1 : 0) {
    n = out.length;
    m.runSeconds(1.0);  // until 2 s without a byte
  }
  const got = lines(out);
  const kinds = new Map();
  for (const l of got) kinds.set(l, (kinds.get(l) || 0) + 1);
  console.log('burst on avr8js:', JSON.stringify(Object.fromEntries(kinds)));
  const allowed = new Set(['U 45 -45 30 0', 'E 9 U overrun', 'E 9 ? overrun', 'E 5 U timeout']);
  for (const k of kinds.keys()) assert.ok(allowed.has(k), `unexpected reply ${JSON.stringify(k)}`);
  assert.ok((kinds.get('U 45 -45 30 0') || 0) >= 50);
  out.length = 0;
  m.send('Q');
  m.runSeconds(0.3);
  const q = lines(out).find((l) => l.startsWith('Q '));
  assert.ok(q, lines(out).join('|'));
  const f = q.split(' ').slice(1).map(Number);
  assert.equal(f.length, 11);
  assert.ok(f[7] > 0, `rx_lost ${f[7]}`);
  const want = { 1: [0, 45], 2: [0, -45], 3: [0, 30] };
  for (const [ch, w] of pulses) {
    const joint = 90 - ((w - 544) * 180) / 1856;
    const ok = want[ch] || want[ch + 1];
    assert.ok(ok.some((j) => Math.abs(joint - j) < 1.5), `servo ${ch}: ${joint.toFixed(2)} deg`);
  }
  assert.ok(pulses.length > 100);
});
