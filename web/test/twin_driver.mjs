// twin_driver.mjs - plays a schedule on the simavr harness (firmware/twin/build/twin) in lockstep
// and on the JS machine (src/machine.js), returning what the firmware sent and its servo pulses.
//
// A schedule is a list of steps, each one of
//   { run: seconds }            advance the emulated time
//   { send: 'text' }            bytes from the host, entering the UART now
//   { fault: 'name', on: bool } switch a GY-87 fault (names of the harness's `fault` command)
//   { gyrocompass: [hz, noise_deg, bias_deg] }   the ship's gyrocompass feed ($HEHDT sentences
//                               into the UART; hz 0: off), the harness's `gyrocompass` command
// Both emulators start with the same scenario (rows t roll pitch yaw, s and degrees), seed and
// sensor model ('thesis', or 'datasheet' with or without `calibrated`), the MCU reset at
// emulated time 0 (the harness's reset when its port is opened). Both return the bytes the
// firmware sent (serial) and, with the gyrocompass, those it received (rx).
import { spawn } from 'node:child_process';
import { mkdtempSync, openSync, closeSync, writeSync, readFileSync, writeFileSync, constants, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { Machine, F_CPU } from '../src/machine.js';
import { parseTable, SRC_SCENARIO, FAULTS } from '../src/gy87.js';

export const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), '..', '..');
// WEB_TWIN / WEB_ELF / WEB_HEX point the test at another build (e.g. another branch's harness)
export const TWIN = process.env.WEB_TWIN || join(ROOT, 'firmware', 'twin', 'build', 'twin');
export const ELF = process.env.WEB_ELF || join(ROOT, 'firmware', 'build', 'basecomp.elf');
export const HEX = process.env.WEB_HEX || join(ROOT, 'firmware', 'build', 'basecomp.hex');

/** Scenario rows as the harness's file format. */
export function scenarioText(rows) {
  return rows.map((r) => r.join(' ')).join('\n') + '\n';
}

/** Run the schedule on the JS machine. */
export function runJs(schedule, { scenario, seed = 1, magnetometer = 'hmc5883l', sensorModel = 'thesis', calibrated = false, hex = readFileSync(HEX, 'utf8') } = {}) {
  const serial = [];
  const pulses = [];
  const rx = [];
  const m = new Machine(hex, {
    seed,
    magnetometer,
    sensorModel,
    calibrated,
    timing: 'simavr',
    onSerial: (b, c) => serial.push([c, b]),
    onServo: (ch, w, t) => pulses.push([t, ch, w]),
    onRx: (b, c) => rx.push([c, b]),
  });
  if (scenario) m.gy.setScenario(parseTable(scenarioText(scenario), SRC_SCENARIO, 'scenario'));
  for (const s of schedule) {
    if (s.run !== undefined) m.runUntil(m.now() + Math.round(s.run * F_CPU));
    else if (s.send !== undefined) m.send(s.send);
    else if (s.fault !== undefined) {
      if (!(s.fault in FAULTS)) throw new Error(`unknown fault ${s.fault}`);
      if (s.on) m.gy.faults |= FAULTS[s.fault]; else m.gy.faults &= ~FAULTS[s.fault];
    } else if (s.gyrocompass !== undefined) m.gyrocompass(...s.gyrocompass);
  }
  return { serial, pulses, rx, cycles: m.now() };
}

function lineReader(stream, onLine) {
  let buf = '';
  stream.setEncoding('utf8');
  stream.on('data', (d) => {
    buf += d;
    let i;
    while ((i = buf.indexOf('\n')) >= 0) { onLine(buf.slice(0, i)); buf = buf.slice(i + 1); }
  });
}

/** Run the schedule on the simavr harness in lockstep. */
export async function runTwin(schedule, { scenario, seed = 1, magnetometer = 'hmc5883l', sensorModel = 'thesis', calibrated = false, twin = TWIN, elf = ELF, timeoutMs = 120000 } = {}) {
  const dir = mkdtempSync(join(tmpdir(), 'web-equiv-'));
  const ulog = join(dir, 'uart.log'), slog = join(dir, 'servo.log');
  const args = ['--lockstep', '--quiet', '--boot-ms', '0', '--seed', String(seed), '--uart-log', ulog, '--servo-log', slog];
  // the harness runs with its idle skip on (cycle-exact: tests/test_twin_speed.py), so the
  // browser is compared with the twin as the library runs it
  if (magnetometer !== 'hmc5883l') args.push('--magnetometer', magnetometer);
  if (sensorModel !== 'thesis') args.push('--sensor-model', sensorModel);
  if (calibrated) args.push('--calibrated');
  if (scenario) {
    writeFileSync(join(dir, 'scenario.txt'), scenarioText(scenario));
    args.push('--scenario', join(dir, 'scenario.txt'));
  }
  args.push(elf);
  const proc = spawn(twin, args, { stdio: ['pipe', 'pipe', 'pipe'] });
  const lines = [];
  let waiter = null;
  let stderr = '';
  proc.stderr.on('data', (d) => { stderr += d; });
  lineReader(proc.stdout, (l) => { lines.push(l); if (waiter) waiter(); });
  const exited = new Promise((res) => proc.on('exit', res));
  const waitFor = (pred, what) => new Promise((res, rej) => {
    const timer = setTimeout(() => { waiter = null; rej(new Error(`twin: no '${what}' within ${timeoutMs} ms; stderr: ${stderr.slice(-500)}`)); }, timeoutMs);
    const check = () => {
      const i = lines.findIndex(pred);
      if (i >= 0) { clearTimeout(timer); waiter = null; res(lines.splice(0, i + 1).pop()); }
    };
    waiter = check;
    check();
  });
  let fd = -1;
  try {
    const pty = (await waitFor((l) => l.startsWith('pty '), 'pty')).slice(4).trim();
    await waitFor((l) => l.startsWith('ready'), 'ready');
    fd = openSync(pty, constants.O_RDWR | constants.O_NOCTTY | constants.O_NONBLOCK);
    await waitFor((l) => l.startsWith('event reset'), 'event reset');
    let sent = 0;
    for (const s of schedule) {
      if (s.run !== undefined) {
        proc.stdin.write(`run ${s.run} ${sent}\n`);
        const r = await waitFor((l) => l.startsWith('ok run') || l.startsWith('err'), 'ok run');
        if (r.startsWith('err')) throw new Error(`twin: ${r}`);
      } else if (s.send !== undefined) {
        const b = Buffer.from(s.send, 'latin1');
        writeSync(fd, b);
        sent += b.length;
      } else if (s.fault !== undefined) {
        proc.stdin.write(`fault ${s.fault} ${s.on ? 'on' : 'off'}\n`);
        const r = await waitFor((l) => l.startsWith('ok fault') || l.startsWith('err'), 'ok fault');
        if (r.startsWith('err')) throw new Error(`twin: ${r}`);
      } else if (s.gyrocompass !== undefined) {
        const [hz, noise = 0, bias = 0] = s.gyrocompass;
        proc.stdin.write(hz ? `gyrocompass ${hz} ${noise} ${bias}\n` : 'gyrocompass off\n');
        const r = await waitFor((l) => l.startsWith('ok gyrocompass') || l.startsWith('err'), 'ok gyrocompass');
        if (r.startsWith('err')) throw new Error(`twin: ${r}`);
      }
    }
    proc.stdin.write('time\n');
    const tl = await waitFor((l) => l.startsWith('ok time'), 'ok time');
    proc.stdin.write('quit\n');
    await exited;
    const serial = [], rx = [];
    for (const l of readFileSync(ulog, 'utf8').split('\n')) {
      const p = l.trim().split(/\s+/);
      if (p.length === 3 && p[1] === '>') serial.push([Number(p[0]), parseInt(p[2], 16)]);
      if (p.length === 3 && p[1] === '<') rx.push([Number(p[0]), parseInt(p[2], 16)]);
    }
    const pulses = [];
    for (const l of readFileSync(slog, 'utf8').split('\n')) {
      if (!l || l[0] === '#') continue;
      const p = l.trim().split(/\s+/).map(Number);
      pulses.push([p[0], p[1], p[2]]);
    }
    const cycles = Number(/cycle=(\d+)/.exec(tl)[1]);
    return { serial, pulses, rx, cycles };
  } finally {
    if (fd >= 0) closeSync(fd);
    if (proc.exitCode === null) proc.kill('SIGTERM');
    rmSync(dir, { recursive: true, force: true });
  }
}
