// build.mjs - bundles the browser prototype with esbuild (pinned in package-lock.json):
//   dist/prototype.html  one self-contained page (works from file://, makes no request)
//   dist/widget.js       the anywidget ES module (thesis_lib/classroom/webwidget.py)
// The firmware HEX (../firmware/build/basecomp.hex) and build/scenarios.json (made by
// tools/make_scenarios.py) are inlined. The Web Worker is bundled first and inlined as text.
import * as esbuild from 'esbuild';
import { readFileSync, writeFileSync, mkdirSync, existsSync } from 'node:fs';
import { resolve } from 'node:path';

// WEB_HEX: bundle another firmware build (e.g. another branch's) instead of ../firmware/build
const hexPath = process.env.WEB_HEX ? resolve(process.env.WEB_HEX) : resolve('../firmware/build/basecomp.hex');
const need = [hexPath, 'build/scenarios.json'];
for (const f of need) {
  if (!existsSync(f)) { console.error(`build.mjs: ${f} missing (make firmware; python tools/make_scenarios.py)`); process.exit(1); }
}
// third-party notices travel with the bundle (both MIT)
const banner = { js: '/*! avr8js 0.21.1, Copyright (c) Uri Shaked and contributors, MIT License. three.js 0.187.0, Copyright 2010-2026 Three.js Authors, MIT License. The firmware HEX and the rest: this project. */' };
const common = { bundle: true, minify: true, target: 'es2020', loader: { '.hex': 'text', '.json': 'json' }, logLevel: 'warning', legalComments: 'eof', banner };
const firmware = {
  name: 'firmware-hex',
  setup(b) { b.onResolve({ filter: /basecomp\.hex$/ }, () => ({ path: hexPath })); },
};
const w = await esbuild.build({ ...common, entryPoints: ['src/worker.js'], format: 'iife', write: false, plugins: [firmware] });
const workerCode = w.outputFiles[0].text;
const inlineWorker = {
  name: 'worker-code',
  setup(b) {
    b.onResolve({ filter: /^worker-code$/ }, () => ({ path: 'worker-code', namespace: 'wc' }));
    b.onLoad({ filter: /.*/, namespace: 'wc' }, () => ({ contents: `export default ${JSON.stringify(workerCode)};`, loader: 'js' }));
  },
};
mkdirSync('dist', { recursive: true });
const page = await esbuild.build({ ...common, entryPoints: ['src/page.js'], format: 'iife', write: false, plugins: [inlineWorker] });
const html = readFileSync('src/prototype.html', 'utf8').replace('/*BUNDLE*/', () => page.outputFiles[0].text.replace(/<\/script/gi, '<\\/script'));
writeFileSync('dist/prototype.html', html);
await esbuild.build({ ...common, entryPoints: ['src/widget.js'], format: 'esm', outfile: 'dist/widget.js', plugins: [inlineWorker] });
console.log(`web: firmware ${hexPath}\nweb: dist/prototype.html ${(html.length / 1024).toFixed(0)} kB (worker ${(workerCode.length / 1024).toFixed(0)} kB), dist/widget.js`);
