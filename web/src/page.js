// page.js - entry of prototype.html: mounts the live prototype into #prototype.
import { mount } from './ui.js';

function start() {
  const root = document.getElementById('prototype');
  window.thesisPrototype = mount(root, { seed: 1, timing: 'bus' });
}
if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', start);
else start();
