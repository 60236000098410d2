// The page: the setting form, the shown game (play, pause, step, reset, manual moves), training
// with live charts, overlays, replications, the comparison, the share link and command line. The
// module runs in the worker (client.js); this thread only draws.
import { call, cancel } from './client.js';
import { cellAt, drawBoard } from './board.js';
import { TrainingCharts, drawTransitions } from './charts.js';
import { commandLine, downloadText, encodeHash, publishedFigure, uploadText } from './share.js';
import { Editor } from './editor.js';
import { Compare } from './compare.js';
import { Comparison } from './comparison-panel.js';

const $ = (id) => document.getElementById(id);
const kForecastSteps = 12;
const actionNames = ['up', 'right', 'down', 'left'];

const help = {
  tabular: 'Tabular Q-learning keeps one value Q(s, a) per situation (UAV cell and casualties picked up) and move, and learns it by playing the game over and over: after each move, Q moves toward the reward it got plus the best value of where the UAV landed. Early epochs explore at random (epsilon near 1); epsilon decays until the UAV just follows its best values. The table never sees the adversaries, so against a random adversary a learned route cannot dodge. Train, then Play the learned (greedy) policy. The reference profile is the authors\' code, bugs included; paper is the method as the paper describes it. The improved profile is the method as a practitioner builds it today: its table has a row for every game state (the UAV cell, each adversary\'s cell, the casualties picked up), so it can learn to dodge; it bootstraps from the best legal move, not after a win or capture, explores with epsilon falling from 1 to 0 over the first 80% of the epochs, and averages noisy targets against a random adversary. It needs more epochs than the paper\'s: leave Epochs empty for its own budget (the field\'s placeholder), with which its greedy policy, scored exactly, came within 0.5% of the optimum on every seed we measured.',
  dqn: 'Deep Q-learning replaces the table by a small neural network (n\u00b2 inputs, two hidden layers of n\u00b2, four outputs) that maps the grid to the four moves\' values, trained with Adam from a replay memory of the last 500 moves (the paper\'s Keras model, rewritten in C++). The network sees the UAV and the casualties, never the adversaries. In the reference profile (the authors\' code) it can only ever choose right or down, and training stops at the first win: the published results come from that bug, since a right/down walk soon wins the 5x5 game by chance. The paper profile chooses among the true moves and explores 20% of the time. The improved profile is the method as a practitioner builds it today: it sees the whole state (the UAV, each adversary, the casualties left), masks illegal moves, learns from a replay memory of up to 100,000 moves with a target network, the Double-DQN target and the Huber loss, explores less and less, and plays every game; its greedy policy is then scored exactly.',
  online: 'Online optimization needs no training: before the game the UAV watches the adversary for k moves and counts its transitions. At every step it forecasts where the adversaries may be (the cloud p_i^t), solves a small integer program for the cheapest route (each step costs, casualties pay, risk costs phi times p_i^t), flies the first move of the plan and plans again (GLPK, in this page\'s WebAssembly). The reference profile is the authors\' code (one estimate from adversary 0, never updated; the route planned leg by leg); paper is the method as the paper describes it. The improved profile plans the whole route to an exit with every casualty, updates each adversary\'s estimate from every move it sees (a Laplace prior), forecasts from where the adversaries are now, weighs risk by the capture\'s cost so the plan maximises its expected return, and may wait or double back to let a patrol pass; a dynamic program hands GLPK its first plan.',
  optimum: 'The exact optimum: value iteration over every state of the game (UAV cell, adversary cells, casualties picked up) gives the best possible expected return and the moves that reach it. It sees where the adversaries are and knows how they move, so it detours only when a capture is possible. It is the yardstick for the other methods.',
  manual: 'You fly: the arrow keys or the buttons move the UAV one cell; the adversaries move after each of your moves. The cloud shows where they may be next.',
};

const app = {
  methods: [], results: null, texts: new Map(), optimum: null, scenario: null, snapshot: null,
  trail: [], moves: [], trained: false, overlays: {}, busy: false, playing: false,
  setting: null, customJson: null, lastError: '', applying: 0, defaultEpochs: null,
};
let charts = null;
let editor = null;
let compare = null;
let comparison = null;
let readyResolve;
const ready = new Promise((resolve) => { readyResolve = resolve; });

// ---------------------------------------------------------------------------------------------
// The setting

const entryOf = (name) => app.methods.find((m) => m.name === name);

function readSetting() {
  return {
    scenario: $('scenario').value, method: $('method').value, profile: $('profile').value,
    adversary: $('adversary').value, epochs: $('epochs').value.trim() === '' ? null : Number($('epochs').value),
    observations: Number($('observations').value), phi: $('phi').value.trim() === '' ? null : Number($('phi').value),
    seed: $('seed').value.trim(), customJson: app.customJson,
  };
}

function writeSetting(s) {
  $('scenario').value = s.scenario;
  $('method').value = s.method;
  $('profile').value = s.profile;
  $('adversary').value = s.adversary;
  $('epochs').value = s.epochs ?? '';
  $('observations').value = s.observations;
  $('phi').value = s.phi ?? '';
  $('seed').value = s.seed;
  if (s.customJson) app.customJson = s.customJson;
}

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
  const entry = entryOf(app.setting?.method);
  const busy = app.busy;
  for (const id of ['scenario', 'method', 'adversary', 'seed']) $(id).disabled = busy;
  $('profile').disabled = busy || !entry?.usesProfile;
  $('epochs').disabled = busy || !entry?.learns;
  $('observations').disabled = busy || !entry?.usesObservations;
  $('phi').disabled = busy || !entry?.usesObservations;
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
  $('network-save').disabled = busy;
  $('network-file').disabled = busy;
  for (const b of $('manual-pad').querySelectorAll('button')) b.disabled = busy || !ongoing;
  $('play').textContent = app.playing ? 'Pause' : 'Play';
  $('method-help').textContent = help[app.setting?.method] ?? '';
  const profileHelp = $('profile').selectedOptions[0]?.title ?? '';
  $('profile-help').textContent = entry?.usesProfile ? profileHelp : `${profileHelp} (this method has no profiles)`;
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
  const setting = readSetting();
  const json = await scenarioText(setting.scenario);
  if (!json) {
    showError('No custom scenario yet: build one in the scenario editor below.');
    return false;
  }
  const reply = await call('configure', {
    view: 'main', json, adversary: setting.adversary, method: setting.method, seed: setting.seed,
    params: { profile: setting.profile, epochs: setting.epochs ?? -1, observations: setting.observations, phi: setting.phi ?? -1 },
  });
  if (reply.error) {
    showError(reply.error);
    if (app.setting) writeSetting(app.setting);  // back to the setting in force
    updateControls();
    return false;
  }
  showError('');
  app.setting = setting;
  app.scenario = reply.scenario;
  app.defaultEpochs = reply.defaultEpochs;
  $('epochs').placeholder = reply.defaultEpochs === null ? '' : `${reply.defaultEpochs} (default)`;
  $('phi').placeholder = reply.defaultPhi === null ? '' : `${reply.defaultPhi} (default)`;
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
  await refresh();
  compare.setScenario(json, setting);
  comparison.setScenario(json, setting);
  return true;
}

/// The epochs the learner was asked for: the field's, or its profile's own budget.
const plannedEpochs = () => app.setting?.epochs ?? app.defaultEpochs;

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
  updateShare();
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

async function train() {
  stop();
  setBusy(true, 'training...');
  let pendingFrame = false;
  const reply = await call('train', { view: 'main' }, ({ slice }) => {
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
  downloadText(`casevac-dqn-${app.setting.scenario}-seed${app.setting.seed}.json`, reply.json);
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
  const figure = publishedFigure(app.results, { ...app.setting, epochs: plannedEpochs() }, effectiveMovement());
  $('rep-paper').textContent = figure ? `Table ${figure.table}: ${figure.text}` : 'no published figure for this setting';
  $('rep-note').textContent = figure && app.setting.profile !== 'reference'
    ? 'The published figures come from the authors\' code: compare them with the reference profile.' : '';
}

const fixed = (x, d = 2) => (x === null || x === undefined ? 'N/A' : x.toFixed(d));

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
  const line = commandLine({ ...app.setting, seed: first.seed }, entryOf(app.setting.method));
  const unit = entryOf(app.setting.method).learns ? 'trial (its greedy policy scored exactly)' : 'game';
  $('rep-note').textContent = `${$('rep-note').textContent} Each replication is one ${unit} with its own seed; replication 0 is: ${line}`.trim();
  return undefined;
}

// ---------------------------------------------------------------------------------------------
// Sharing

function updateShare() {
  if (!app.setting) return;
  const hash = encodeHash(app.setting, { trained: app.trained, t: app.snapshot?.t, moves: app.moves });
  history.replaceState(null, '', hash);
  $('share-link').value = location.href;
  const line = commandLine(app.setting, entryOf(app.setting.method));
  const trainedNote = !entryOf(app.setting.method)?.learns ? ''
    : app.setting.method === 'dqn'
      ? '\n# trains as the page does (the same games until float rounding, which differs between builds, changes a choice), then plays the network once greedily'
      : '\n# trains as the page does (same wins and steps per epoch), then scores the learned policy exactly';
  $('command-line').textContent = line ? line + trainedNote : 'Manual play has no command line.';
}

const defaultSetting = {
  scenario: 'paper-5x5', method: 'optimum', profile: 'improved', adversary: 'scenario',
  epochs: null, observations: 8, phi: null, seed: '1',
};

/// Opens the run of a share link (checked by the core): the setting, the training, then the shown
/// game's moves. A link the core refuses, or whose setting does not apply, opens the default
/// setting with the reason shown; returns that reason ('' when the link opened).
async function openLink(hash) {
  const scenarios = [...$('scenario').options].map((o) => o.value).filter((v) => v !== 'custom');
  const decoded = await call('decodeHash', { hash, scenarios });
  if (!decoded.error && decoded.run) {
    const run = decoded.run;
    writeSetting({ ...run, customJson: run.scenario === 'custom' ? run.customJson : null });
    if (await applySetting()) {
      if (run.trained && entryOf(app.setting.method)?.learns) await train();
      // The game up to the link's step, drawn once at the end (a move and its redraw took 16 ms:
      // 4.1 s for a link of 250 moves).
      if (run.moves.length) {
        for (const action of run.moves) await stepOnce(action, { shown: false });
      } else {
        for (let i = 0; i < run.t && app.snapshot.status === 'ongoing'; ++i) await stepOnce(-1, { shown: false });
      }
      await refresh();
      return '';
    }
  }
  const reason = decoded.error ?? (decoded.run ? app.lastError : '');
  writeSetting(defaultSetting);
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
  for (const id of ['scenario', 'method', 'profile', 'adversary', 'epochs', 'observations', 'phi', 'seed']) {
    $(id).addEventListener('change', () => applySetting());
  }
  for (const id of ['show-forecast', 'show-plan', 'show-values', 'show-visits', 'show-trail']) {
    $(id).addEventListener('change', render);
  }
  $('forecast-step').addEventListener('input', () => {
    $('forecast-step-value').textContent = $('forecast-step').value;
    render();
  });
  $('speed').addEventListener('input', () => { $('speed-value').textContent = `${$('speed').value} steps/s`; });
  $('train').addEventListener('click', train);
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

function fillMethods() {
  const select = $('method');
  for (const m of app.methods) select.add(new Option(m.label, m.name));
}

async function main() {
  charts = new TrainingCharts($('chart-returns'), $('chart-success'));
  const hello = await call('hello');
  app.methods = hello.methods;
  app.limits = hello.limits;
  fillMethods();
  app.results = await (await fetch('assets/paper-results.json')).json();
  compare = new Compare(app.methods, { call, cancel, drawBoard });
  comparison = new Comparison(app.methods, {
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
