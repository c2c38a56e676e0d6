// The ship's gyrocompass on the browser's emulated board (src/gyrocompass.js, Machine.gyrocompass):
// NMEA 0183 HDT sentences into the firmware's UART, as the simavr harness's `gyrocompass`
// command feeds them (firmware/twin/twin.c), and the firmware's H1 heading source
// (firmware/PROTOCOL.md "H and NMEA HDT") taking them.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync } from 'node:fs';
import { runJs, runTwin, TWIN, ELF, HEX } from './twin_driver.mjs';
import { hdtSentence } from '../src/gyrocompass.js';

const HDT_STALE = 1024; // PROTOCOL.md, flag bit 10
const text = (a) => Buffer.from(a.map((p) => p[1])).toString('latin1');

// the sentences among the bytes the UART received, each checked against NMEA 0183 itself: '$',
// the body, '*', two hex digits = XOR of the body's bytes, CR LF
function sentences(rx) {
  const out = [];
  for (const m of text(rx).matchAll(/\$([^*$\r\n]*)\*([0-9A-F]{2})\r\n/g)) {
    let x = 0;
    for (const ch of m[1]) x ^= ch.charCodeAt(0);
    assert.equal(parseInt(m[2], 16), x, `checksum of $${m[1]}`);
    const f = m[1].split(',');
    assert.equal(f.length, 3, m[0]);
    assert.equal(f[0], 'HEHDT');
    assert.equal(f[2], 'T');
    assert.match(f[1], /^\d{1,3}\.\d\d$/);
    out.push({ line: m[0], heading: Number(f[1]) });
  }
  return out;
}

const flagsOf = (serial) => [...serial.matchAll(/^Q (\d+) /gm)].map((m) => Number(m[1]));
const yawsOf = (serial) => [...serial.matchAll(/^F \d+ \S+ \S+ (\S+) \d+\r$/gm)].map((m) => Number(m[1]) * 180 / Math.PI);
const mean = (v) => v.reduce((a, b) => a + b, 0) / v.length;
const sd = (v) => Math.sqrt(mean(v.map((x) => (x - mean(v)) ** 2)));

test('HDT sentence: format, hundredths, wrap and the NMEA checksum', () => {
  // the checksum of PROTOCOL.md's example, and ones computed by hand (XOR of the body's bytes)
  assert.equal(hdtSentence(123.45), '$HEHDT,123.45,T*1E\r\n');
  assert.equal(hdtSentence(-0.004), '$HEHDT,0.00,T*1F\r\n'); // 359.996 rounds to 360 = 0
  assert.equal(hdtSentence(725.5), '$HEHDT,5.50,T*1F\r\n');
  assert.throws(() => hdtSentence(NaN), /finite/);
});

test('the browser firmware takes the gyrocompass: H1 heading follows HDT, HDT_STALE set and cleared', { timeout: 60000 }, () => {
  assert.ok(existsSync(HEX), `${HEX} missing: run 'make firmware' first`);
  // the base at rest, yaw -30 deg (heading 30 deg); the onboard filter (O1): its heading turns
  // to each sentence with a 0.25 s time constant (PROTOCOL.md)
  const sched = [{ run: 0.3 }, { send: 'a' }, { run: 0.4 }, { send: 'O1\n' }, { run: 0.1 }, { send: 'H1\n' },
    { run: 0.4 }, { send: 'Q' }, { run: 0.1 }, { send: 'F' }, { run: 0.1 },
    { gyrocompass: [10, 0.2, 25] }, { run: 1.0 }, { send: 'Q' }, { run: 0.1 }, { send: 'F' }, { run: 0.1 },
    { gyrocompass: [10, 0.2, 60] }, { run: 1.0 }, { send: 'F' }, { run: 0.1 },
    { gyrocompass: [0] }, { run: 1.15 }, { send: 'Q' }, { run: 0.1 }];
  const js = runJs(sched, { scenario: [[0, 0, 0, -30], [10, 0, 0, -30]], seed: 2 });
  const out = text(js.serial);
  assert.match(out, /^H 1\r$/m);
  assert.doesNotMatch(out, /^E /m, 'the firmware refused something');
  const flags = flagsOf(out), yaws = yawsOf(out);
  assert.equal(flags.length, 3, out);
  assert.equal(yaws.length, 3, out);
  assert.ok(flags[0] & HDT_STALE, `H1 without a sentence: HDT_STALE expected, flags ${flags[0]}`);
  assert.ok(Math.abs(yaws[0] + 30) < 3, `before the feed the heading is the magnetometer's: yaw ${yaws[0]}`);
  assert.equal(flags[1] & HDT_STALE, 0, `sentences at 10 Hz: HDT_STALE must clear, flags ${flags[1]}`);
  // the true heading 30 deg + the feed's bias: the firmware's yaw is -heading
  assert.ok(Math.abs(yaws[1] + 55) < 0.7, `heading 55 deg sent: yaw ${yaws[1]}`);
  assert.ok(Math.abs(yaws[2] + 90) < 0.7, `heading 90 deg sent: yaw ${yaws[2]}`);
  assert.ok(flags[2] & HDT_STALE, `1.15 s without a sentence: HDT_STALE expected, flags ${flags[2]}`);
  // the sentences: 10 per second (one at once, then every 0.1 s, for 1.2 s and 1.1 s), around
  // 30 + bias, of the asked noise (0.2 deg RMS)
  const s = sentences(js.rx);
  const a = s.filter((x) => x.heading < 72.5).map((x) => x.heading), b = s.filter((x) => x.heading >= 72.5).map((x) => x.heading);
  assert.ok(Math.abs(a.length - 13) <= 1 && Math.abs(b.length - 12) <= 1, `${a.length} and ${b.length} sentences in 1.2 s and 1.1 s at 10 Hz`);
  assert.ok(Math.abs(mean(a) - 55) < 0.2 && Math.abs(mean(b) - 90) < 0.2, `means ${mean(a)}, ${mean(b)}`);
  assert.ok(sd(a) > 0.08 && sd(a) < 0.4 && sd(b) > 0.08 && sd(b) < 0.4, `RMS ${sd(a)}, ${sd(b)} (0.2 asked)`);
});

test('the same gyrocompass sentences on the simavr harness and in the browser for a seed', { timeout: 120000 }, async () => {
  for (const f of [TWIN, ELF, HEX]) assert.ok(existsSync(f), `${f} missing: run 'make firmware' first`);
  // a constant heading: the sentences depend only on the seeded noise, not on the instant (the
  // harness polls its I/O every 256 us, the browser sends at the sentence's cycle)
  const sched = [{ run: 0.3 }, { send: 'a' }, { run: 0.3 }, { send: 'O1\n' }, { run: 0.1 }, { send: 'H1\n' }, { run: 0.1 },
    { gyrocompass: [10, 0.5, 0.25] }, { run: 1.6 }, { send: 'Q' }, { run: 0.1 }];
  const opts = { scenario: [[0, 0, 0, -123.4], [10, 0, 0, -123.4]], seed: 4 };
  const tw = await runTwin(sched, opts);
  const js = runJs(sched, opts);
  const a = sentences(tw.rx).map((x) => x.line), b = sentences(js.rx).map((x) => x.line);
  assert.ok(a.length >= 15, `the harness sent only ${a.length} sentences`);
  assert.ok(Math.abs(a.length - b.length) <= 1, `${a.length} vs ${b.length} sentences`);
  const n = Math.min(a.length, b.length);
  assert.deepEqual(b.slice(0, n), a.slice(0, n), 'sentences differ');
  assert.ok(new Set(a).size > 5, 'the noise varied the sentences');
  const fa = flagsOf(text(tw.serial)), fb = flagsOf(text(js.serial));
  assert.equal(fa.length, 1);
  assert.equal(fa[0] & HDT_STALE, 0, `harness: HDT_STALE ${fa[0]}`);
  assert.equal(fb[0] & HDT_STALE, 0, `browser: HDT_STALE ${fb[0]}`);
});
