// js_trace.mjs - development tool (see simavr_trace.c): "cycle pc" after every instruction on
// the JS machine, the byte 'a' sent at cycle A.   node js_trace.mjs firmware.hex N A > trace.txt
import { readFileSync, writeSync } from 'node:fs';
import { Machine } from '../src/machine.js';

const [hexPath, nStr, aStr] = process.argv.slice(2);
const m = new Machine(readFileSync(hexPath, 'utf8'), { timing: 'simavr' });
const n = Number(nStr), at = Number(aStr);
let sent = false;
let out = [];
for (let i = 0; i < n; i++) {
  if (!sent && m.now() >= at) { m.send('a'); sent = true; }
  m.runUntil(m.now() + 1);
  out.push(`${m.now()} ${(m.cpu.pc * 2).toString(16)}`);
  if (out.length >= 100000) { writeSync(1, out.join('\n') + '\n'); out = []; }
}
writeSync(1, out.join('\n') + '\n');
