// The page: the setting form, the shown game (play, pause, step, reset, manual moves), training
// with live charts, overlays, replications, the comparison, the share link and command line. The
// module runs in the worker (client.js); this thread only draws.
import { call, cancel } from './client.js';
import { cellAt, drawBoard } from './board.js';
import { TrainingCharts, drawTransitions } from './charts.js';
import { downloadText, publishedFigure, scenarioFile, uploadText } from './share.js';
import { runRequest } from './request.mjs';
import { SettingForm } from './setting-form.js';
import { Editor } from './editor.js';
import { SideBySide } from './side-by-side.js';
import { ComparePanel } from './compare-panel.js';

const $ = (id) => document.getElementById(id);
const kForecastSteps = 12;
const actionNames = ['up', 'right', 'down', 'left'];

// The setting in force is `setting` (the form's, SettingForm.read), played as `request` on the
// scenario text `json`; `defaults` are the values its unset parameters stand for.
const app = {
  registry: null, results: null, texts: new Map(), optimum: null, scenario: null, snapshot: null,
  trail: [], moves: [], trained: false, overlays: {}, busy: false, playing: false,
  setting: null, request: null, json: null, defaults: {}, customJson: null,
  lastError: '', applying: 0,
};
let form = null;
let charts = null;
let editor = null;
let sideBySide = null;
let comparePanel = null;
let readyResolve;
const ready = new Promise((resolve) => { readyResolve = resolve; });

// ---------------------------------------------------------------------------------------------
// The setting

/// The registry's entry of the method in force.
const methodInForce = () => app.setting && form.method(app.setting.method);

async function scenarioText(name) {
  if (name === 'custom') return app.customJson;
  if (!app.texts.has(name)) app.texts.set(name, await (await fetch(`assets/scenarios/${name}.json`)).text());
  return app.texts.get(name);
}

function showError(message) {
  app.lastError = message ?? '';
  $('error').textContent = app.lastError;
}

function updateControls() {
  const entry = methodInForce();
  const busy = app.busy;
  form.update(busy);
  const ongoing = app.snapshot?.status === 'ongoing';
  const trainedOut = app.snapshot && app.snapshot.epochsDone >= app.snapshot.epochs;
  $('train').disabled = busy || !entry?.learns || trainedOut;
  $('play').disabled = busy || !ongoing || app.setting?.method === 'manual';
  $('step').disabled = busy || !ongoing || app.setting?.method === 'manual';
  $('reset').disabled = busy;
  $('rep-run').disabled = busy || app.setting?.method === 'manual';
  $('cmp-run').disabled = busy;
  $('manual-pad').hidden = app.setting?.method !== 'manual';
  $('network-row').hidden = app.setting?.method !== 'dqn';
  // The Training panel's charts are a learner's: the planners and the optimum have none to show.
  document.querySelector('section.charts').hidden = !entry?.learns;
  $('network-save').disabled = busy;
  $('network-file').disabled = busy;
  for (const b of $('manual-pad').querySelectorAll('button')) b.disabled = busy || !ongoing;
  $('play').textContent = app.playing ? 'Pause' : 'Play';
}

/// Applies the form's setting in the worker: a new trial (untrained) with the seed.
async function applySetting() {
  app.applying += 1;
  try {
    return await configureMain();
  } finally {
    app.applying -= 1;
  }
}

async function configureMain() {
  stop();
  $('network-note').textContent = '';
  const setting = form.read();
  const json = await scenarioText(setting.scenario);
  if (!json) {
    showError('No custom scenario yet: build one in the scenario editor below.');
    return false;
  }
  const request = runRequest(form.method(setting.method), setting);
  const reply = await call('configure', { view: 'main', request, json });
  if (reply.error) {
    showError(reply.error);
    if (app.setting) form.write(app.setting);  // back to the setting in force
    updateControls();
    return false;
  }
  showError('');
  Object.assign(app, { setting, request, json, scenario: reply.scenario, defaults: reply.defaults });
  form.setPlaceholders(reply.defaults);
  startGame(reply.snapshot);
  app.trained = false;
  charts.clear();
  clearReplications();
  $('evaluation').textContent = '';
  $('optimum').textContent = 'Exact optimum: computing...';
  call('optimum', { view: 'main' }).then((optimum) => {
    app.optimum = optimum.error ? null : optimum;
    $('optimum').textContent = optimum.error
      ? `Exact optimum unavailable: ${optimum.error}`
      : `Exact optimum: expected return ${optimum.expected_return.toFixed(3)}, success probability ${optimum.success_probability.toFixed(4)} (${optimum.states} states)`;
    $('rep-optimum').textContent = optimum.error ? 'unavailable' : optimum.expected_return.toFixed(3);
  });
  await showCommandLine();
  await refresh();
  sideBySide.setScenario(json, setting);
  comparePanel.setScenario(json, setting);
  return true;
}

/// The epochs the learner was asked for: the request's, or its profile's own budget.
const plannedEpochs = () => (app.request?.epochs === undefined ? app.defaults.epochs : Number(app.request.epochs));

function startGame(snapshot) {
  app.snapshot = snapshot;
  app.trail = [snapshot.agent];
  app.moves = [];
}

// ---------------------------------------------------------------------------------------------
// The shown game

async function refresh() {
  app.overlays = await call('overlays', { view: 'main', steps: kForecastSteps });
  render();
  await updateShare();
  updateControls();
}

function render() {
  if (!app.scenario || !app.snapshot) return;
  const show = {
    forecast: $('show-forecast').checked, plan: $('show-plan').checked, values: $('show-values').checked,
    visits: $('show-visits').checked, trail: $('show-trail').checked,
  };
  drawBoard($('board'), {
    scenario: app.scenario, snapshot: app.snapshot, trail: app.trail, overlays: app.overlays, show,
    forecastStep: Number($('forecast-step').value),
  });
  const s = app.snapshot;
  const stopped = s.epochs && s.epochs < plannedEpochs() ? ' (stopped at the first win)' : '';
  const training = s.epochs ? ` · trained ${s.epochsDone} of ${s.epochs} epochs${stopped}` : '';
  const why = s.message ? ` (${s.message})` : '';
  $('status').textContent = `t = ${s.t} · score ${s.score} · ${s.status}${why}${training}`;
  const notes = [];
  if (show.values && !app.overlays.actionValues) notes.push('This method has no action values.');
  if (show.forecast) notes.push(app.overlays.transitions?.length
    ? 'The cloud comes from the planner\'s estimated matrix.'
    : 'The cloud comes from the true adversary model.');
  $('overlay-note').textContent = notes.join(' ');
  $('transitions-note').hidden = Boolean(app.overlays.transitions?.length);
  $('chart-transitions').hidden = !app.overlays.transitions?.length;
  drawTransitions($('chart-transitions'), app.overlays.transitions);
}

/// Plays one move (-1: the method's own) and shows it; `{ shown: false }` skips the redraw, for a
/// replay that shows only where it ends.
async function stepOnce(action = -1, { shown = true } = {}) {
  if (app.snapshot?.status !== 'ongoing') return false;
  const reply = await call('step', { view: 'main', action });
  showError(reply.error);
  if (reply.error) return false;
  app.snapshot = reply.snapshot;
  app.trail.push(reply.snapshot.agent);
  if (app.setting.method === 'manual') app.moves.push(action);
  if (shown) await refresh();
  return app.snapshot.status === 'ongoing';
}

function stop() {
  app.playing = false;
  updateControls();
}

async function togglePlay() {
  if (app.playing) return stop();
  if ($('play').disabled) return undefined;
  app.playing = true;
  updateControls();
  while (app.playing) {
    const started = performance.now();
    if (!(await stepOnce())) break;
    const wait = 1000 / Number($('speed').value) - (performance.now() - started);
    await new Promise((resolve) => setTimeout(resolve, Math.max(0, wait)));
  }
  return stop();
}

async function newGame() {
  const reply = await call('newGame', { view: 'main' });
  startGame(reply.snapshot);
  await refresh();
}

// ---------------------------------------------------------------------------------------------
// Training

function setBusy(busy, text = '') {
  app.busy = busy;
  $('progress-row').hidden = !busy;
  $('progress-text').textContent = text;
  updateControls();
}

/// Trains the shown trial to its budget, or to `until` epochs (a link's).
async function train(until = undefined) {
  stop();
  setBusy(true, 'training...');
  let pendingFrame = false;
  const reply = await call('train', { view: 'main', until }, ({ slice }) => {
    charts.append(slice);
    $('progress').value = slice.epochsDone / slice.epochs;
    $('progress-text').textContent = `epoch ${slice.epochsDone} of ${slice.epochs}`;
    if (!pendingFrame) {
      pendingFrame = true;
      requestAnimationFrame(() => { pendingFrame = false; charts.redraw(); });
    }
  });
  charts.redraw();
  setBusy(false);
  if (reply.error) return showError(reply.error);
  app.trained = true;
  await newGame();
  const { evaluation } = await call('evaluation', { view: 'main' });
  $('evaluation').textContent = evaluation && !evaluation.error
    ? `Learned policy, scored exactly: expected return ${evaluation.expected_return === null ? 'none (it may never end)' : evaluation.expected_return.toFixed(3)}, success probability ${evaluation.success_probability.toFixed(4)}`
    : '';
  return undefined;
}

// The DQN's network: download it, or play a saved one (the page's or `casevac run --save-model`'s).
async function saveNetwork() {
  const reply = await call('networkJson', { view: 'main' });
  if (reply.error) return showError(reply.error);
  downloadText(`casevac-dqn-${app.request.scenario}-seed${app.request.seed}.json`, reply.json);
  return undefined;
}

async function loadNetwork(file) {
  if (!file) return undefined;
  stop();
  const { text, error } = await uploadText(file, app.limits.networkBytes);
  $('network-file').value = '';
  if (error) return showError(error);
  const reply = await call('loadNetwork', { view: 'main', json: text });
  if (reply.error) {
    $('network-note').textContent = '';
    return showError(`${file.name}: ${reply.error}`);
  }
  showError('');
  $('network-note').textContent = `playing ${file.name} (reset to train a new network)`;
  app.trained = true;
  await newGame();
  return undefined;
}

// ---------------------------------------------------------------------------------------------
// Replications

function effectiveMovement() {
  const movements = new Set(app.scenario?.adversaries.map((a) => a.movement));
  return movements.size === 1 ? [...movements][0] : 'mixed';
}

function clearReplications() {
  for (const id of ['rep-successes', 'rep-reward', 'rep-regret']) $(id).textContent = '-';
  const { scenario, method, observations, profile } = app.request;
  const run = { scenario, method, epochs: plannedEpochs(), observations: observations === undefined ? null : Number(observations) };
  const figure = publishedFigure(app.results, run, effectiveMovement());
  $('rep-paper').textContent = figure ? `Table ${figure.table}: ${figure.text}` : 'no published figure for this setting';
  $('rep-note').textContent = figure && profile !== 'reference'
    ? 'The published figures come from the authors\' code: compare them with the reference profile.' : '';
}

const fixed = (x, d = 2) => (x === null || x === undefined ? '-' : x.toFixed(d));

async function replicate() {
  stop();
  const count = Math.max(1, Math.min(1000, Number($('rep-count').value) || 1));
  clearReplications();
  setBusy(true, 'replicating...');
  const first = await call('replicationSeed', { view: 'main', index: 0 });
  let done = 0;
  const show = (summary) => {
    $('rep-successes').textContent = `${summary.successes} of ${summary.replications}`;
    $('rep-reward').textContent = fixed(summary.mean_reward);
    $('rep-regret').textContent = fixed(summary.mean_regret);
  };
  const reply = await call('replicate', { view: 'main', count }, ({ summary }) => {
    done += 1;
    $('progress').value = done / count;
    $('progress-text').textContent = `replication ${done} of ${count}`;
    show(summary);
  });
  setBusy(false);
  if (reply.error) return showError(reply.error);
  show(reply.summary);
  const line = await commandLineOf({ ...app.request, seed: first.seed });
  const unit = methodInForce().learns ? 'trial (its greedy policy scored exactly)' : 'game';
  $('rep-note').textContent = `${$('rep-note').textContent} Each replication is one ${unit} with its own seed; replication 0 is: ${line}`.trim();
  return undefined;
}

// ---------------------------------------------------------------------------------------------
// Sharing

/// The `casevac run` line of a request, from the core (null for a method it does not play).
async function commandLineOf(request) {
  if (!form.method(request.method).has_cli) return null;
  return (await call('commandLine', { request, file: scenarioFile(request) })).line ?? null;
}

async function showCommandLine() {
  const line = await commandLineOf(app.request);
  const entry = methodInForce();
  const trainedNote = !entry.learns ? ''
    : entry.name === 'dqn'
      ? '\n# trains as the page does (the same games until float rounding, which differs between builds, changes a choice), then plays the network once greedily'
      : '\n# trains as the page does (same wins and steps per epoch), then scores the learned policy exactly';
  $('command-line').textContent = line ? line + trainedNote : 'Manual play has no command line.';
}

/// The link to the shown run, from the core: the request, the custom scenario, the epochs the
/// learner trained, and the shown game (its length, or a manual game's moves).
async function updateShare() {
  if (!app.request) return;
  const shared = {
    run: app.request, custom_json: app.request.scenario === 'custom' ? app.json : '',
    trained: app.trained ? app.snapshot?.epochsDone ?? 0 : 0, t: app.snapshot?.t ?? 0, moves: app.moves,
  };
  const { hash } = await call('shareHash', { shared });
  if (hash) history.replaceState(null, '', hash);
  $('share-link').value = location.href;
}

/// The setting the page opens on, and a link it cannot open falls back to.
const defaultSetting = () => ({
  scenario: 'paper-5x5', method: 'optimum', profile: app.registry.profiles[0].name, adversary: 'scenario', seed: '1',
});

/// Opens the run of a share link (checked by the core): the setting, the training, then the shown
/// game's moves. A link the core refuses, or whose setting does not apply, opens the default
/// setting with the reason shown; returns that reason ('' when the link opened).
async function openLink(hash) {
  const { shared, error } = await call('decodeHash', { hash });
  if (!error && shared) {
    form.write(shared.run);
    if (shared.run.scenario === 'custom') app.customJson = shared.custom_json;
    if (await applySetting()) {
      if (shared.trained && methodInForce().learns) await train(shared.trained);
      // The game up to the link's step, drawn once at the end (a move and its redraw took 16 ms:
      // 4.1 s for a link of 250 moves).
      if (shared.moves.length) {
        for (const action of shared.moves) await stepOnce(action, { shown: false });
      } else {
        for (let i = 0; i < shared.t && app.snapshot.status === 'ongoing'; ++i) await stepOnce(-1, { shown: false });
      }
      await refresh();
      return '';
    }
  }
  const reason = error ?? (shared ? app.lastError : '');
  form.write(defaultSetting());
  await applySetting();
  if (reason) showError(`This link cannot be opened (${reason}); the default setting is shown instead.`);
  return reason;
}

// ---------------------------------------------------------------------------------------------
// Wiring

function hoverText(cell) {
  if (!cell || !app.scenario) return '';
  const n = app.scenario.size;
  const i = cell[0] * n + cell[1];
  const parts = [`cell (${cell[0]}, ${cell[1]})`];
  const values = app.overlays.actionValues;
  if (values) {
    const q = values.values[i].map((x, a) => (x === null ? null : `${actionNames[a]} ${x.toFixed(1)}`)).filter(Boolean);
    parts.push(`Q: ${q.join(', ')}; greedy ${actionNames[values.greedy[i]]}`);
  }
  if (app.overlays.visits?.length) parts.push(`visits ${app.overlays.visits[i]}`);
  const t = Number($('forecast-step').value);
  if (t > 0 && app.overlays.forecast?.[t - 1]) parts.push(`cloud at t+${t}: ${(100 * app.overlays.forecast[t - 1][i]).toFixed(1)}%`);
  return parts.join(' | ');
}

function wire() {
  for (const id of form.ids) $(id).addEventListener('change', () => applySetting());
  for (const id of ['show-forecast', 'show-plan', 'show-values', 'show-visits', 'show-trail']) {
    $(id).addEventListener('change', render);
  }
  $('forecast-step').addEventListener('input', () => {
    $('forecast-step-value').textContent = $('forecast-step').value;
    render();
  });
  $('speed').addEventListener('input', () => { $('speed-value').textContent = `${$('speed').value} steps/s`; });
  $('train').addEventListener('click', () => train());
  $('play').addEventListener('click', togglePlay);
  $('step').addEventListener('click', () => { stop(); stepOnce(); });
  $('reset').addEventListener('click', () => applySetting());
  $('cancel').addEventListener('click', () => cancel());
  $('rep-run').addEventListener('click', replicate);
  $('network-save').addEventListener('click', saveNetwork);
  $('network-file').addEventListener('change', (e) => loadNetwork(e.target.files[0]));
  $('copy-link').addEventListener('click', () => navigator.clipboard?.writeText($('share-link').value));
  for (const b of $('manual-pad').querySelectorAll('button')) {
    b.addEventListener('click', () => stepOnce(Number(b.dataset.action)));
  }
  $('board').addEventListener('mousemove', (e) => {
    $('hover').textContent = hoverText(cellAt($('board'), app.scenario?.size ?? 1, e));
  });
  $('board').addEventListener('mouseleave', () => { $('hover').textContent = ''; });
  new ResizeObserver(() => render()).observe($('board'));
  const arrows = { ArrowUp: 0, ArrowRight: 1, ArrowDown: 2, ArrowLeft: 3 };
  document.addEventListener('keydown', (e) => {
    const t = e.target;
    if (t instanceof HTMLInputElement || t instanceof HTMLSelectElement || t instanceof HTMLButtonElement ||
        t instanceof HTMLTextAreaElement || e.ctrlKey || e.metaKey || e.altKey) return;
    if (e.key === ' ') { e.preventDefault(); togglePlay(); }
    if (e.key === 's' && !$('step').disabled) { stop(); stepOnce(); }
    if (e.key in arrows && app.setting?.method === 'manual' && !app.busy) {
      e.preventDefault();
      stepOnce(arrows[e.key]);
    }
  });
}

/// The shipped scenarios in menu order, smallest grid first: [{name, scenario}] (their texts kept).
async function shippedScenarios(names) {
  const scenarios = await Promise.all(names.map(async (name) => ({ name, scenario: JSON.parse(await scenarioText(name)) })));
  return scenarios.sort((a, b) => a.scenario.size - b.scenario.size || a.name.localeCompare(b.name));
}

async function main() {
  charts = new TrainingCharts($('chart-returns'), $('chart-success'));
  const hello = await call('hello');
  app.registry = hello.registry;
  app.limits = hello.limits;
  form = new SettingForm(hello.registry, await shippedScenarios(hello.scenarios));
  app.results = await (await fetch('assets/paper-results.json')).json();
  sideBySide = new SideBySide(app.registry.methods, { call, cancel, drawBoard });
  comparePanel = new ComparePanel(app.registry, {
    call, cancel,
    setBusy: (busy) => { app.busy = busy; updateControls(); },
  });
  editor = new Editor({
    call, drawBoard, limits: app.limits,
    current: () => app.scenario,
    use: async (json) => {
      app.customJson = json;
      $('scenario').value = 'custom';
      return applySetting();
    },
  });
  wire();
  await openLink(location.hash);
  readyResolve();
}

// A small hook for the browser tests (and curious readers): the state of the shown game.
window.casevacApp = {
  ready,
  get snapshot() { return app.snapshot; },
  get scenario() { return app.scenario; },
  get overlays() { return app.overlays; },
  get busy() { return app.busy || app.applying > 0; },
  get playing() { return app.playing; },
  get lastError() { return app.lastError; },
};

main();
