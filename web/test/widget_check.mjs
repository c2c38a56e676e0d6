// widget_check.mjs - the anywidget front end (dist/widget.js) in headless chromium with a stand-in
// for anywidget's model: render() must boot the firmware and pass its lines to model.send, and a
// Python-side message ({type:'send'}) must reach the firmware. Prints JSON on stdout.
//   node test/widget_check.mjs dist/widget.js
import { chromium } from 'playwright-core';
import { readFileSync } from 'node:fs';

const code = readFileSync(process.argv[2], 'utf8');
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
    '--disable-component-update', '--disable-sync', '--use-angle=swiftshader'],
});
const out = { errors: [], requests: [] };
try {
  const page = await browser.newPage();
  page.on('request', (r) => out.requests.push(r.url()));
  page.on('console', (m) => { if (m.type() === 'error') out.errors.push(m.text()); });
  page.on('pageerror', (e) => out.errors.push(e.message));
  await page.goto('about:blank');
  await page.evaluate(async (src) => {
    const url = URL.createObjectURL(new Blob([src], { type: 'text/javascript' }));
    const mod = await import(url);
    const handlers = [];
    window.widgetLines = [];
    window.widgetModel = {
      get: (k) => ({ seed: 1, timing: 'bus' })[k],
      on: (ev, f) => { if (ev === 'msg:custom') handlers.push(f); },
      off: () => {},
      send: (m) => { if (m.type === 'line') window.widgetLines.push(m.line); },
      fromPython: (m) => handlers.forEach((f) => f(m)),
    };
    const el = document.createElement('div');
    document.body.append(el);
    window.widgetCleanup = mod.default.render({ model: window.widgetModel, el });
  }, code);
  await page.waitForFunction(() => window.widgetLines.some((l) => l.startsWith('HMC5883l connection')), null, { timeout: 60000 });
  await page.evaluate(() => window.widgetModel.fromPython({ type: 'send', text: 'I' }));
  await page.waitForFunction(() => window.widgetLines.some((l) => l.startsWith('I basecomp')), null, { timeout: 30000 });
  out.lines = await page.evaluate(() => window.widgetLines);
  out.cleanup = await page.evaluate(() => typeof window.widgetCleanup);
} finally {
  await browser.close();
}
console.log(JSON.stringify(out));
