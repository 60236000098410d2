// The JavaScript surface of the WebAssembly module: the Session the worker drives, through the
// one reply convention (every call returns {error, value}; web/static/replies.mjs unwraps it).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { loadCasevac, moduleHelpers, newSession, scenarioText } from './load_module.mjs';

const casevac = await loadCasevac();
const { unwrap } = await moduleHelpers();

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
    assert.deepEqual(raw.load(scenarioText('paper-5x5')), { error: '', value: null });
    const refused = raw.step(0);
    assert.equal(refused.error, "action 'up' leaves the grid at (0, 0)");
    assert.equal(refused.value, null);
    assert.equal(raw.snapshot().error, '');
    assert.throws(() => unwrap(raw.reset('x1')), {
      message: "seed: must be an integer 0..18446744073709551615 (got 'x1')",
    });
  } finally {
    raw.delete();
  }
});

test('the initial snapshot shows the scenario start', () => withSession((session) => {
  session.load(scenarioText('paper-9x9'));
  const snapshot = session.snapshot();
  assert.deepEqual(snapshot.agent, [0, 0]);
  assert.deepEqual(snapshot.adversaries, [[0, 6], [6, 0]]);
  assert.deepEqual(snapshot.collected, [false, false]);
  assert.equal(snapshot.status, 'ongoing');
  assert.equal(snapshot.t, 0);
  assert.equal(snapshot.seed, '0');
  const scenario = JSON.parse(session.scenarioJson());
  assert.equal(scenario.size, 9);
  assert.equal(scenario.adversaries[0].territory.cells.length, 8);
}));

test('optimal play wins the clockwise 5x5 game with 294 in 8 steps', () => withSession((session) => {
  session.load(scenarioText('paper-5x5'));
  assert.equal(session.optimum().expected_return, 294);
  while (session.snapshot().status === 'ongoing') session.step(-1);
  const end = session.snapshot();
  assert.equal(end.status, 'success');
  assert.equal(end.score, 294);
  assert.equal(end.t, 8);
  assert.throws(() => session.step(1), /the game is over/);
}));

test('bad scenarios and moves come back as the validator\'s messages', () => withSession((session) => {
  assert.throws(() => session.load('{"name": '), { message: /^malformed JSON/ });
  const json = JSON.parse(scenarioText('paper-5x5'));
  json.rewards[0].cell = [4, 4];
  assert.throws(() => session.load(JSON.stringify(json)), { message: 'rewards[0].cell: (4, 4) is an exit' });
  session.load(scenarioText('paper-5x5'));
  assert.throws(() => session.step(0), { message: "action 'up' leaves the grid at (0, 0)" });
  assert.throws(() => session.step(7), { message: 'action: must be -1 (the method\'s move) or 0-3' });
  assert.throws(() => unwrap(casevac.Session.validate('{"name": "x"}')), { message: /size/ });
  assert.equal(unwrap(casevac.Session.validate(scenarioText('ace'))), null);
  assert.throws(() => session.reset('-1'), { message: /^seed: must be an integer/ });
  assert.throws(() => session.setAdversary('sideways'), { message: /^adversary: unknown movement 'sideways'/ });
}));

test('the same seed replays the same game', async () => {
  const play = (seed) => withSession((session) => {
    session.load(scenarioText('ace'));
    session.setMethod('manual', { profile: 'reference', epochs: 1, observations: 0, phi: 0 });
    session.reset(String(seed));
    const moves = [2, 1, 2, 1, 2, 1, 2, 1];
    for (const move of moves) {
      if (session.snapshot().status === 'ongoing') session.step(move);
    }
    return JSON.stringify(session.snapshot());
  });
  assert.equal(await play(5), await play(5));
  assert.notEqual(await play(5), await play(6));
});

test('the registry: every method listed with what it reads', () => {
  const methods = unwrap(casevac.Session.methods());
  assert.deepEqual(methods.map((m) => m.name), ['tabular', 'dqn', 'online', 'optimum', 'manual']);
  const online = methods.find((m) => m.name === 'online');
  assert.equal(online.usesObservations, true);
  assert.deepEqual(online.profiles, ['reference', 'paper', 'improved']);
  assert.deepEqual(methods.find((m) => m.name === 'dqn').profiles, ['reference', 'paper', 'improved']);
  assert.deepEqual(methods.find((m) => m.name === 'tabular').profiles, ['reference', 'paper', 'improved']);
  assert.equal(methods.find((m) => m.name === 'optimum').usesProfile, false);
  assert.equal(methods.find((m) => m.name === 'manual').hasCli, false);
  assert.ok(methods.every((m) => m.help.length > 0));
});

test('overlays: action values, forecast rows, visits; replications with unit seeds', () => withSession((session) => {
  session.load(scenarioText('paper-5x5'));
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
  session.load(scenarioText('paper-5x5'));
  session.setMethod('tabular', { profile: 'reference', epochs: 1, observations: 8, phi: 1e5 });
  session.replicateNext();
  const summary = session.replicationSummary();
  assert.equal(summary.successes, 0);
  assert.equal(summary.mean_reward, null);
  assert.equal(summary.mean_regret, null);
}));

test('the planner without a plan ends the shown game as the CLI does', () => withSession((session) => {
  session.load(JSON.stringify({
    name: 'short horizon', size: 3, start: [1, 0], exits: [[0, 0]],
    rewards: [{ cell: [2, 2] }, { cell: [2, 0] }, { cell: [0, 2] }], adversaries: [],
  }));
  session.setMethod('online', { profile: 'reference', epochs: 1, observations: 8, phi: 1e5 });
  while (session.snapshot().status === 'ongoing') session.step(-1);
  const end = session.snapshot();
  assert.equal(end.status, 'infeasible');
  assert.match(end.message, /no plan reaches the destination/);
  assert.equal(session.replicateNext().outcome, 'infeasible');
}));

test('online overlays: the plan and the estimated beside the true matrix', () => withSession((session) => {
  session.load(scenarioText('paper-5x5'));
  session.setMethod('online', { profile: 'reference', epochs: 1, observations: 8, phi: 1e5 });
  session.step(-1);
  const path = session.plannedPath();
  assert.deepEqual(path[0], { t: 0, cell: [0, 0] });
  const [view] = session.transitions();
  assert.equal(view.territory.length, 8);
  assert.equal(view.estimated.length, 8);
  assert.deepEqual(view.estimated, view.truth);  // 8 clockwise moves visit every ring cell once
}));

test('DQN in WebAssembly: the reference network trains, stops at its first win, chooses right or down', () => withSession((session) => {
  session.load(scenarioText('paper-5x5'));
  session.setMethod('dqn', { profile: 'reference', epochs: 1000, observations: 8, phi: 1e5 });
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

test('unset epochs (a negative number) train for the profile\'s own budget, which defaultEpochs gives', async () => {
  await withSession(async (session) => {
    session.load(scenarioText('paper-5x5'));
    session.setMethod('tabular', { profile: 'improved', epochs: -1, observations: -1, phi: -1 });
    session.reset('1');
    const budget = session.defaultEpochs();
    assert.ok(Number.isInteger(budget) && budget > 0, `defaultEpochs: ${budget}`);
    assert.equal(session.snapshot().epochs, budget);
    assert.equal(session.runUnit('3').training_games, budget);
    session.setMethod('tabular', { profile: 'improved', epochs: 7, observations: -1, phi: -1 });
    assert.equal(session.snapshot().epochs, 7);
    assert.equal(session.defaultEpochs(), budget);  // the profile's, whatever the field says
    session.setMethod('optimum', { profile: 'improved', epochs: -1, observations: -1, phi: -1 });
    assert.equal(session.defaultEpochs(), null);
    assert.equal(session.defaultPhi(), null);
    session.setMethod('online', { profile: 'improved', epochs: -1, observations: 25, phi: -1 });
    assert.equal(session.defaultPhi(), 999);  // step - capture: the improved planner's own
  });
  const names = new casevac.StringVector();
  names.push_back('paper-5x5');
  try {
    const link = (epochs) => unwrap(casevac.Session.parseShareHash(`scenario=paper-5x5&method=tabular${epochs}`, names));
    assert.equal(link('&epochs=default').epochs, null);
    assert.equal(link('').epochs, 1000);  // links made before the choice existed
    assert.equal(link('').profile, 'reference');
  } finally {
    names.delete();
  }
});
