// bench_browser.mjs - numbers for benchmarks/bench_web.py, from headless Debian chromium:
//   load_ms      page load (goto) -> the firmware's last banner line in #serial-log, per run
//   paced        emulated / wall time with the page's real-time pacing (should be 1)
//   capacity     emulated / wall time when the worker is asked for 10x (what the machine can do)
//   node         the same machine in Node (no browser), free run, for reference
//   node test/bench_browser.mjs dist/prototype.html [runs]
import { chromium } from 'playwright-core';
import { pathToFileURL } from 'node:url';
import { readFileSync } from 'node:fs';
import { resolve } from 'node:path';
import { Machine } from '../src/machine.js';

const page_ = resolve(process.argv[2]);
const runs = Number(process.argv[3] || 3);
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
    '--disable-component-update', '--disable-sync', '--use-angle=swiftshader'],
});
const out = { load_ms: [], paced: [], capacity: [] };
try {
  for (let i = 0; i < runs; i++) {
    const ctx = await browser.newContext();
    const page = await ctx.newPage();
    const t0 = Date.now();
    await page.goto(pathToFileURL(page_).href);
    await page.waitForFunction(() => /HMC5883l connection (successful|failed)\n/.test(document.getElementById('serial-log')?.textContent || ''), null, { timeout: 60000, polling: 10 });
    out.load_ms.push(Date.now() - t0);
    const emu = () => page.evaluate(() => window.thesisPrototype.state().t);
    const measure = async (ms) => { const a = await emu(), w = Date.now(); await page.waitForTimeout(ms); return (await emu() - a) / ((Date.now() - w) / 1000); };
    await page.waitForTimeout(500);
    out.paced.push(await measure(3000));
    await page.evaluate(() => window.thesisPrototype.worker.postMessage({ type: 'speed', factor: 10 }));
    await page.waitForTimeout(500);
    out.capacity.push(await measure(3000));
    await ctx.close();
  }
} finally {
  await browser.close();
}
const m = new Machine(readFileSync(resolve('../firmware/build/basecomp.hex'), 'utf8'), { timing: 'bus' });
m.runSeconds(0.3); m.send('a'); m.runSeconds(0.5);
const w0 = performance.now();
m.runSeconds(3);
out.node = 3 / ((performance.now() - w0) / 1000);
console.log(JSON.stringify(out));
