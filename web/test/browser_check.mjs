// browser_check.mjs - opens prototype.html in headless Debian chromium (playwright-core, no
// browser download) from file://, offline, and reports as JSON on stdout what tests/test_web.py
// checks: the time to the firmware's banner in #serial-log, every request the page made, every
// console error, the emulation speed, and the decoded joint angles after the reader moves the
// sliders in a pointing mode (onboard "T", or the thesis's host loop when the firmware has no T).
//   node test/browser_check.mjs PAGE.html SCREENSHOT.png [settings.json]
// settings.json: [{"base": [roll, pitch, yaw], "target": [yaw, elev]}, ...] in degrees.
import { chromium } from 'playwright-core';
import { pathToFileURL } from 'node:url';
import { readFileSync, mkdirSync, existsSync } from 'node:fs';
import { dirname, resolve } from 'node:path';

const [page_, shot, settingsPath] = process.argv.slice(2);
const pagePath = resolve(page_);
if (!existsSync(pagePath)) { console.error(`browser_check: ${pagePath} does not exist`); process.exit(2); }
const settings = settingsPath ? JSON.parse(readFileSync(settingsPath, 'utf8'))
  : [{ base: [0, 0, 0], target: [30, 30] }, { base: [20, 0, 0], target: [30, 30] }, { base: [-10, 15, 40], target: [-20, 45] }];
const exe = process.env.CHROMIUM || '/usr/bin/chromium';
const browser = await chromium.launch({
  executablePath: exe,
  headless: true,
  args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
    '--disable-component-update', '--disable-sync', '--disable-default-apps', '--use-angle=swiftshader'],
});
const out = { page: pagePath, requests: [], errors: [], samples: [] };
try {
  const ctx = await browser.newContext({ viewport: { width: 1200, height: 900 } });
  const page = await ctx.newPage();
  page.on('request', (r) => out.requests.push(r.url()));
  page.on('console', (m) => { if (m.type() === 'error') out.errors.push(`console: ${m.text()}`); });
  page.on('pageerror', (e) => out.errors.push(`pageerror: ${e.message}`));
  const t0 = Date.now();
  await page.goto(pathToFileURL(pagePath).href);
  await page.waitForFunction(() => /HMC5883l connection (successful|failed)\n/.test(document.getElementById('serial-log')?.textContent || ''), null, { timeout: 60000 });
  out.banner_ms = Date.now() - t0;
  out.banner = await page.evaluate(() => document.getElementById('serial-log').textContent);
  const emu = () => page.evaluate(() => window.thesisPrototype.state());
  const waitEmu = async (dt) => {
    const t1 = (await emu()).t;
    await page.waitForFunction((t) => window.thesisPrototype.state().t >= t, t1 + dt, { timeout: 120000, polling: 100 });
  };
  // speed: emulated vs wall time over 4 s
  const s0 = await emu(), w0 = Date.now();
  await page.waitForTimeout(4000);
  const s1 = await emu();
  out.speed = (s1.t - s0.t) / ((Date.now() - w0) / 1000);
  out.worker_ratio = s1.ratio;
  // pointing mode: onboard when the firmware knows T, else the host loop
  await page.selectOption('#pointing-mode', 'onboard');
  await waitEmu(0.5);
  const log = await page.evaluate(() => document.getElementById('serial-log').textContent);
  out.mode = /E \d+ T /.test(log) ? 'host' : 'onboard';
  if (out.mode === 'host') await page.selectOption('#pointing-mode', 'host');
  const setSlider = (id, v) => page.evaluate(([i, x]) => {
    const e = document.getElementById(i); e.value = String(x); e.dispatchEvent(new Event('input', { bubbles: true }));
  }, [id, v]);
  for (const s of settings) {
    await setSlider('base-roll', s.base[0]);
    await setSlider('base-pitch', s.base[1]);
    await setSlider('base-yaw', s.base[2]);
    await setSlider('target-yaw', s.target[0]);
    await setSlider('target-elev', s.target[1]);
    await waitEmu(6.0); // filters settle, the loop moves the servos
    const n0 = await page.evaluate(() => document.getElementById('serial-log').textContent.length);
    await page.evaluate(() => window.thesisPrototype.send('F'));
    await page.waitForFunction((n) => /\nF \d+ [^\n]*\n/.test(document.getElementById('serial-log').textContent.slice(n - 1)), n0, { timeout: 30000 });
    const st = await emu();
    const tail = await page.evaluate((n) => document.getElementById('serial-log').textContent.slice(n - 1), n0);
    const f = /\nF (\d+) (\S+) (\S+) (\S+) (\d+)/.exec(tail);
    out.samples.push({ ...s, joints: st.joints, att: st.att, widths: st.widths, t: st.t, estimate: [+f[2], +f[3], +f[4]], flags: +f[5] });
  }
  // a scenario plays (the step: 20 deg roll at 1 s) and a fault switch reaches the GY-87
  await page.selectOption('#scenario', 'step');
  await waitEmu(2.0);
  out.scenario_att = (await emu()).att;
  await page.check('#fault-noack-mpu');
  await waitEmu(0.5);
  const n1 = await page.evaluate(() => document.getElementById('serial-log').textContent.length);
  await page.fill('#serial-input', 'Q');
  await page.press('#serial-input', 'Enter');
  await page.waitForFunction((n) => /\nQ \d+ /.test(document.getElementById('serial-log').textContent.slice(n - 1)), n1, { timeout: 30000 });
  const q = /\nQ (\d+) (\d+) /.exec(await page.evaluate((n) => document.getElementById('serial-log').textContent.slice(n - 1), n1));
  out.fault_flags = [+q[1], +q[2]];
  await page.uncheck('#fault-noack-mpu');
  // the ship's gyrocompass: the checkbox starts the worker's HDT feed and sends H1; with the
  // sentences coming, HDT_STALE (1024) stays clear; unticked, H0
  await page.check('#gyrocompass');
  await waitEmu(1.5);
  const n2 = await page.evaluate(() => document.getElementById('serial-log').textContent.length);
  await page.fill('#serial-input', 'Q');
  await page.press('#serial-input', 'Enter');
  await page.waitForFunction((n) => /\nQ \d+ /.test(document.getElementById('serial-log').textContent.slice(n - 1)), n2, { timeout: 30000 });
  const q2 = /\nQ (\d+) (\d+) /.exec(await page.evaluate((n) => document.getElementById('serial-log').textContent.slice(n - 1), n2));
  await page.uncheck('#gyrocompass');
  await waitEmu(0.3);
  const logGc = await page.evaluate(() => document.getElementById('serial-log').textContent);
  out.gyrocompass = { flags: +q2[1], h1: /\nH 1\n/.test(logGc), h0: /\nH 0\n/.test(logGc.slice(n2 - 1)) };
  mkdirSync(dirname(resolve(shot)), { recursive: true });
  await page.screenshot({ path: shot });
  out.log_tail = (await page.evaluate(() => document.getElementById('serial-log').textContent)).slice(-400);
} finally {
  await browser.close();
}
console.log(JSON.stringify(out));
