// The JavaScript surface of the WebAssembly module: the Session the worker drives, through the
// one reply convention (every call returns {error, value}; web/static/replies.mjs unwraps it),
// configured as the page configures it, with a run request's JSON; the registry the page builds
// its menus from; share links and command lines.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readdirSync } from 'node:fs';
import path from 'node:path';
import { assetsDir, loadCasevac, methodsReading, moduleHelpers, newSession, scenarioText } from './load_module.mjs';

const casevac = await loadCasevac();
const { unwrap } = await moduleHelpers();
const registry = JSON.parse(unwrap(casevac.Session.registryJson()));

/// Configures `session` as the page does: the run request `request` on the scenario `json`.
const configure = (session, request, json) => session.configure(JSON.stringify(request), json);

async function withSession(fn) {
  const session = await newSession(casevac);
  try {
    return await fn(session);
  } finally {
    session.delete();
  }
}

test('every call replies {error, value}', () => {
  const raw = new casevac.Session();
  try {
    assert.deepEqual(raw.configure('{"method": "optimum"}', scenarioText('paper-5x5')), { error: '', value: null });
    const refused = raw.step(0);
    assert.equal(refused.error, "action 'up' leaves the grid at (0, 0)");
    assert.equal(refused.value, null);
    assert.equal(raw.snapshot().error, '');
    assert.throws(() => unwrap(raw.configure('{"method": "optimum", "seed": "x1"}', scenarioText('paper-5x5'))), {
      message: "seed: must be an integer 0..18446744073709551615 (got 'x1')",
    });
  } finally {
    raw.delete();
  }
});

test('the initial snapshot shows the scenario start', () => withSession((session) => {
  configure(session, { method: 'optimum' }, scenarioText('paper-9x9'));
  const snapshot = session.snapshot();
  assert.deepEqual(snapshot.agent, [0, 0]);
  assert.deepEqual(snapshot.adversaries, [[0, 6], [6, 0]]);
  assert.deepEqual(snapshot.collected, [false, false]);
  assert.equal(snapshot.status, 'ongoing');
  assert.equal(snapshot.t, 0);
  assert.equal(snapshot.seed, '1');  // a request's default seed
  const scenario = JSON.parse(session.scenarioJson());
  assert.equal(scenario.size, 9);
  assert.equal(scenario.adversaries[0].territory.cells.length, 8);
}));

test('optimal play wins the clockwise 5x5 game with 294 in 8 steps', () => withSession((session) => {
  configure(session, { method: 'optimum' }, scenarioText('paper-5x5'));
  assert.equal(session.optimum().expected_return, 294);
  while (session.snapshot().status === 'ongoing') session.step(-1);
  const end = session.snapshot();
  assert.equal(end.status, 'success');
  assert.equal(end.score, 294);
  assert.equal(end.t, 8);
  assert.throws(() => session.step(1), /the game is over/);
}));

test('bad scenarios, requests and moves come back as the core\'s messages', () => withSession((session) => {
  const optimum = { method: 'optimum' };
  assert.throws(() => configure(session, optimum, '{"name": '), { message: /^malformed JSON/ });
  const json = JSON.parse(scenarioText('paper-5x5'));
  json.rewards[0].cell = [4, 4];
  assert.throws(() => configure(session, optimum, JSON.stringify(json)), { message: 'rewards[0].cell: (4, 4) is an exit' });
  configure(session, optimum, scenarioText('paper-5x5'));
  assert.throws(() => session.step(0), { message: "action 'up' leaves the grid at (0, 0)" });
  assert.throws(() => session.step(7), { message: 'action: must be -1 (the method\'s move) or 0-3' });
  assert.throws(() => unwrap(casevac.Session.validate('{"name": "x"}')), { message: /size/ });
  assert.equal(unwrap(casevac.Session.validate(scenarioText('ace'))), null);
  const refused = (request) => () => configure(session, request, scenarioText('paper-5x5'));
  assert.throws(refused({ ...optimum, seed: '-1' }), { message: /^seed: must be an integer/ });
  assert.throws(refused({ ...optimum, adversary: 'sideways' }), { message: /^adversary: unknown movement 'sideways'/ });
  assert.throws(refused({ ...optimum, epochs: '5' }), {
    message: `epochs: applies to method ${methodsReading(registry, 'epochs')} only, not to method optimum`,
  });
  assert.throws(refused({ ...optimum, seed: 1 }), { message: 'seed: must be a string (got number)' });
  // A refused request changes nothing: the game played so far goes on.
  session.step(-1);
  assert.throws(refused({ method: 'tabular', epochs: '0' }), { message: /^epochs: / });
  assert.equal(session.snapshot().t, 1);
}));

test('the same seed replays the same game', async () => {
  const play = (seed) => withSession((session) => {
    configure(session, { method: 'manual', seed: String(seed) }, scenarioText('ace'));
    const moves = [2, 1, 2, 1, 2, 1, 2, 1];
    for (const move of moves) {
      if (session.snapshot().status === 'ongoing') session.step(move);
    }
    return JSON.stringify(session.snapshot());
  });
  assert.equal(await play(5), await play(5));
  assert.notEqual(await play(5), await play(6));
});

test('the registry as the page builds from it: every method\'s profiles and parameters in the tables', () => {
  const profiles = registry.profiles.map((p) => p.name);
  const params = registry.params.map((p) => p.name);
  assert.equal(new Set(registry.methods.map((m) => m.name)).size, registry.methods.length);
  for (const m of registry.methods) {
    assert.ok(m.label && m.help && m.guide, `${m.name}: label, help and guide`);
    assert.ok(m.profiles.every((p) => profiles.includes(p)), `${m.name}: profiles ${m.profiles}`);
    assert.deepEqual(Object.keys(m.profile_help).sort(), [...m.profiles].sort(), `${m.name}: a paragraph per profile`);
    assert.ok(m.params.every((p) => params.includes(p)), `${m.name}: params ${m.params}`);
  }
  for (const p of registry.params) {
    assert.ok(['count', 'number', 'seed', 'switch'].includes(p.kind), `${p.name}: kind ${p.kind}`);
    assert.ok(p.label && p.help, `${p.name}: label and help`);
  }
  assert.ok(registry.profiles.every((p) => p.caption && p.help));
  assert.ok(registry.methods.some((m) => m.learns) && registry.methods.some((m) => !m.has_cli));
});

test('the shipped scenarios are the files of assets/scenarios', () => {
  const files = readdirSync(path.join(assetsDir, 'scenarios')).filter((f) => f.endsWith('.json')).map((f) => f.slice(0, -5));
  assert.deepEqual(unwrap(casevac.Session.shippedScenarios()), files.sort());
});

test('overlays: action values, forecast rows, visits; replications with unit seeds', () => withSession((session) => {
  configure(session, { method: 'optimum' }, scenarioText('paper-5x5'));
  const values = session.actionValues();
  assert.equal(values.values.length, 25);
  assert.equal(values.values[0][0], null);  // up from (0, 0) leaves the grid
  assert.equal(values.values[0][values.greedy[0]], 294);
  const forecast = session.forecast(3);
  assert.equal(forecast.length, 3);
  assert.equal(forecast[0][7], 1);  // clockwise from (1, 1) to (1, 2)
  assert.deepEqual(session.plannedPath(), []);
  assert.deepEqual(session.transitions(), []);
  session.step(-1);
  assert.equal(session.visits().reduce((a, b) => a + b, 0), 2);
  const unit = session.replicateNext();
  assert.equal(unit.seed, session.replicationSeed(0));
  assert.equal(unit.success, true);
  assert.equal(unit.reward, 294);
  assert.equal(unit.outcome, 'success');
  assert.deepEqual(session.replicationSummary(), { replications: 1, successes: 1, mean_reward: 294, mean_regret: 0 });
}));

test('a summary without successes has no mean (null), as in the CLI', () => withSession((session) => {
  configure(session, { method: 'tabular', profile: 'reference', epochs: '1' }, scenarioText('paper-5x5'));
  session.replicateNext();
  const summary = session.replicationSummary();
  assert.equal(summary.successes, 0);
  assert.equal(summary.mean_reward, null);
  assert.equal(summary.mean_regret, null);
}));

test('the planner without a plan ends the shown game as the CLI does', () => withSession((session) => {
  configure(session, { method: 'online', profile: 'reference' }, JSON.stringify({
    name: 'short horizon', size: 3, start: [1, 0], exits: [[0, 0]],
    rewards: [{ cell: [2, 2] }, { cell: [2, 0] }, { cell: [0, 2] }], adversaries: [],
  }));
  while (session.snapshot().status === 'ongoing') session.step(-1);
  const end = session.snapshot();
  assert.equal(end.status, 'infeasible');
  assert.match(end.message, /no plan reaches the destination/);
  assert.equal(session.replicateNext().outcome, 'infeasible');
}));

test('online overlays: the plan and the estimated beside the true matrix', () => withSession((session) => {
  configure(session, { method: 'online', profile: 'reference', observations: '8', phi: '1e5' }, scenarioText('paper-5x5'));
  session.step(-1);
  const path = session.plannedPath();
  assert.deepEqual(path[0], { t: 0, cell: [0, 0] });
  const [view] = session.transitions();
  assert.equal(view.territory.length, 8);
  assert.equal(view.estimated.length, 8);
  assert.deepEqual(view.estimated, view.truth);  // 8 clockwise moves visit every ring cell once
}));

test('DQN in WebAssembly: the reference network trains, stops at its first win, chooses right or down', () => withSession((session) => {
  configure(session, { method: 'dqn', profile: 'reference', epochs: '1000' }, scenarioText('paper-5x5'));
  let trained = session.train(50);
  while (trained.epochsDone < trained.epochs) trained = session.train(50);
  assert.ok(trained.epochs < 1000, `the replication stops at its first win (${trained.epochs} epochs)`);
  assert.ok(trained.episodes.every((e) => typeof e.status === 'string'));
  const values = session.actionValues();
  assert.equal(values.values.length, 25);
  assert.ok(values.greedy.every((a) => a === 1 || a === 2), `greedy moves ${values.greedy}`);
  const unit = session.replicateNext();
  assert.equal(unit.seed, session.replicationSeed(0));
  assert.equal(typeof unit.success, 'boolean');
}));

test('unset epochs train for the profile\'s own budget, which defaultEpochs gives', () => withSession((session) => {
  const paper5 = scenarioText('paper-5x5');
  configure(session, { method: 'tabular', profile: 'improved', seed: '1' }, paper5);
  const budget = session.defaultEpochs();
  assert.ok(Number.isInteger(budget) && budget > 0, `defaultEpochs: ${budget}`);
  assert.equal(session.snapshot().epochs, budget);
  assert.equal(session.runUnit('3').training_games, budget);
  configure(session, { method: 'tabular', profile: 'improved', epochs: '7' }, paper5);
  assert.equal(session.snapshot().epochs, 7);
  assert.equal(session.defaultEpochs(), budget);  // the profile's, whatever the request says
  configure(session, { method: 'optimum' }, paper5);
  assert.equal(session.defaultEpochs(), null);
  assert.equal(session.defaultPhi(), null);
  configure(session, { method: 'online', profile: 'improved', observations: '25' }, paper5);
  assert.equal(session.defaultPhi(), 999);  // step - capture: the improved planner's own
}));

// A share link as the page writes and reads it (the worker's shareHash and decodeHash).
const shareHash = (shared) => unwrap(casevac.Session.shareHash(JSON.stringify(shared)));
const parseShareHash = (hash) => {
  const shared = unwrap(casevac.Session.parseShareHash(hash));
  return shared === null ? null : JSON.parse(shared);
};

test('share links: the run request\'s fields by their table names, read back by the core', () => {
  const run = { scenario: 'paper-5x5', adversary: 'random', method: 'online', profile: 'improved', observations: '25', seed: '3' };
  const hash = shareHash({ run, custom_json: '', trained: 0, t: 4, moves: [] });
  assert.equal(hash, '#scenario=paper-5x5&adversary=random&method=online&profile=improved&observations=25&seed=3&t=4');
  assert.deepEqual(parseShareHash(hash), { run, custom_json: '', trained: 0, t: 4, moves: [] });
  // An unset parameter is left out, and means the profile's own; a link without a profile means
  // the method's first (reference).
  assert.equal(parseShareHash('scenario=paper-5x5&method=tabular').run.epochs, undefined);
  assert.equal(parseShareHash('scenario=paper-5x5&method=tabular').run.profile, 'reference');
  assert.equal(parseShareHash(''), null);
  const refused = (hash) => () => parseShareHash(hash);
  assert.throws(refused('scenario=paper-5x5&method=tabular&epochs=default'), { message: "epochs: must be an integer (got 'default')" });
  assert.throws(refused('scenario=paper-5x5&method=online&k=8'), { message: /^link: unknown field 'k'/ });
  assert.throws(refused('scenario=paper-5x5&method=optimum&phi=5'), {
    message: `phi: applies to method ${methodsReading(registry, 'phi')} only, not to method optimum`,
  });
  // A custom scenario travels inline (compact JSON).
  const custom = { ...run, scenario: 'custom' };
  const json = scenarioText('paper-5x5');
  const back = parseShareHash(shareHash({ run: custom, custom_json: json, trained: 250, t: 0, moves: [2, 1] }));
  assert.deepEqual({ ...back, custom_json: '' }, { run: custom, custom_json: '', trained: 250, t: 0, moves: [2, 1] });
  // The link's scenario is compact (defaults left out) and reads back as the same game.
  assert.ok(back.custom_json.length < json.length, back.custom_json);
  const readBack = (text) => {
    const session = new casevac.Session();
    try {
      unwrap(session.configure('{"method": "optimum"}', text));
      return JSON.parse(unwrap(session.scenarioJson()));
    } finally {
      session.delete();
    }
  };
  assert.deepEqual(readBack(back.custom_json), readBack(json));
});

test('the `casevac run` line of a request comes from the core', () => {
  const line = (request) => unwrap(casevac.Session.commandLine(JSON.stringify(request), 'assets/scenarios/paper-5x5.json'));
  assert.equal(line({ scenario: 'paper-5x5', method: 'optimum', seed: '1' }),
    'casevac run --scenario assets/scenarios/paper-5x5.json --method optimum --seed 1');
  assert.equal(line({ scenario: 'paper-5x5', adversary: 'clockwise', method: 'dqn', profile: 'paper', epochs: '30', 'all-epochs': 'true', seed: '2' }),
    'casevac run --scenario assets/scenarios/paper-5x5.json --adversary clockwise --method dqn --profile paper --epochs 30 --all-epochs --seed 2');
});
