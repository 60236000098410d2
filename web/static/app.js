// The page: talks to the worker, keeps the trail, draws, and wires the controls.
import { drawBoard } from './board.js';

const worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
const pending = new Map();
let nextId = 0;
function call(cmd, args = {}) {
  const id = nextId++;
  return new Promise((resolve) => {
    pending.set(id, resolve);
    worker.postMessage({ id, cmd, args });
  });
}
worker.onmessage = ({ data }) => {
  const resolve = pending.get(data.id);
  pending.delete(data.id);
  resolve(data);
};

const $ = (id) => document.getElementById(id);
const view = { scenario: null, snapshot: null, trail: [], timer: null };

function render() {
  if (!view.scenario) return;
  drawBoard($('board'), view.scenario, view.snapshot, view.trail);
  const s = view.snapshot;
  $('status').textContent = `t = ${s.t}   score = ${s.score}   status: ${s.status}`;
}

function showError(message) {
  $('error').textContent = message ?? '';
}

async function loadScenario(name) {
  stop();
  const json = await (await fetch(`assets/scenarios/${name}.json`)).text();
  const reply = await call('load', { json });
  showError(reply.error);
  if (reply.error) return;
  view.scenario = reply.scenario;
  await reset();
  const optimum = await call('optimum');
  $('optimum').textContent = optimum.error
    ? `Exact optimum unavailable: ${optimum.error}`
    : `Exact optimum: expected return ${optimum.expected_return.toFixed(3)}, success probability ${optimum.success_probability.toFixed(4)} (${optimum.states} states)`;
}

async function reset() {
  const reply = await call('reset', { seed: Number($('seed').value) || 0 });
  view.snapshot = reply.snapshot;
  view.trail = [reply.snapshot.agent];
  render();
}

async function stepOnce() {
  if (!view.snapshot || view.snapshot.status !== 'ongoing') {
    stop();
    return;
  }
  const reply = await call('step', { action: -1 });
  showError(reply.error);
  view.snapshot = reply.snapshot;
  view.trail.push(reply.snapshot.agent);
  render();
}

function stop() {
  clearInterval(view.timer);
  view.timer = null;
  $('play').textContent = 'Play';
}

function togglePlay() {
  if (view.timer) return stop();
  view.timer = setInterval(stepOnce, 250);
  $('play').textContent = 'Pause';
}

$('scenario').addEventListener('change', (e) => loadScenario(e.target.value));
$('reset').addEventListener('click', () => { stop(); reset(); });
$('step').addEventListener('click', stepOnce);
$('play').addEventListener('click', togglePlay);
document.addEventListener('keydown', (e) => {
  if (e.target instanceof HTMLInputElement || e.target instanceof HTMLSelectElement) return;
  if (e.key === ' ') { e.preventDefault(); togglePlay(); }
  if (e.key === 's') stepOnce();
});

loadScenario($('scenario').value);
