// The JavaScript surface of the WebAssembly module: the Session the worker drives.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { loadCasevac, scenarioText } from './load_module.mjs';

const casevac = await loadCasevac();

function withSession(fn) {
  const session = new casevac.Session();
  try {
    return fn(session);
  } finally {
    session.delete();
  }
}

test('the initial snapshot shows the scenario start', () => withSession((session) => {
  assert.equal(session.load(scenarioText('paper-9x9')), '');
  const snapshot = session.snapshot();
  assert.deepEqual(snapshot.agent, [0, 0]);
  assert.deepEqual(snapshot.adversaries, [[0, 6], [6, 0]]);
  assert.deepEqual(snapshot.collected, [false, false]);
  assert.equal(snapshot.status, 'ongoing');
  assert.equal(snapshot.t, 0);
  const scenario = JSON.parse(session.scenarioJson());
  assert.equal(scenario.size, 9);
  assert.equal(scenario.adversaries[0].territory.cells.length, 8);
}));

test('optimal play wins the clockwise 5x5 game with 294 in 8 steps', () => withSession((session) => {
  assert.equal(session.load(scenarioText('paper-5x5')), '');
  assert.equal(session.optimum().expected_return, 294);
  while (session.snapshot().status === 'ongoing') assert.equal(session.step(-1), '');
  const end = session.snapshot();
  assert.equal(end.status, 'success');
  assert.equal(end.score, 294);
  assert.equal(end.t, 8);
  assert.match(session.step(1), /the game is over/);
}));

test('bad scenarios and moves come back as the validator\'s messages', () => withSession((session) => {
  assert.match(session.load('{"name": '), /^malformed JSON/);
  const json = JSON.parse(scenarioText('paper-5x5'));
  json.rewards[0].cell = [4, 4];
  assert.equal(session.load(JSON.stringify(json)), 'rewards[0].cell: (4, 4) is an exit');
  assert.equal(session.load(scenarioText('paper-5x5')), '');
  assert.equal(session.step(0), "action 'up' leaves the grid at (0, 0)");
  assert.equal(session.step(7), 'action: must be -1 (the method\'s move) or 0-3');
  assert.match(casevac.Session.validate('{"name": "x"}'), /size/);
  assert.equal(casevac.Session.validate(scenarioText('ace')), '');
  assert.equal(session.reset('x1'), 'seed: must be an integer 0..18446744073709551615');
}));

test('the same seed replays the same game', () => {
  const play = (seed) => withSession((session) => {
    session.load(scenarioText('ace'));
    session.setMethod('manual', { profile: 'reference', epochs: 1, observations: 0, phi: 0 });
    session.reset(String(seed));
    const moves = [2, 1, 2, 1, 2, 1, 2, 1];
    for (const move of moves) session.step(move);
    return JSON.stringify(session.snapshot());
  });
  assert.equal(play(5), play(5));
  assert.notEqual(play(5), play(6));
});

test('the registry: every method listed and available', () => {
  const methods = casevac.Session.methods();
  assert.deepEqual(methods.map((m) => m.name), ['tabular', 'dqn', 'online', 'optimum', 'manual']);
  assert.deepEqual(methods.filter((m) => !m.available).map((m) => m.name), []);
  assert.equal(methods.find((m) => m.name === 'online').usesObservations, true);
});

test('overlays: action values, forecast rows, visits; replications with unit seeds', () => withSession((session) => {
  assert.equal(session.load(scenarioText('paper-5x5')), '');
  const values = session.actionValues();
  assert.equal(values.values.length, 25);
  assert.equal(values.values[0][0], null);  // up from (0, 0) leaves the grid
  assert.equal(values.values[0][values.greedy[0]], 294);
  const forecast = session.forecast(3);
  assert.equal(forecast.length, 3);
  assert.equal(forecast[0][7], 1);  // clockwise from (1, 1) to (1, 2)
  assert.deepEqual(session.plannedPath(), []);
  assert.deepEqual(session.transitions(), []);
  assert.equal(session.step(-1), '');
  assert.equal(session.visits().reduce((a, b) => a + b, 0), 2);
  const unit = session.replicateNext();
  assert.equal(unit.seed, session.replicationSeed(0));
  assert.equal(unit.success, true);
  assert.equal(unit.reward, 294);
  assert.deepEqual(session.replicationSummary(), { replications: 1, successes: 1, mean_reward: 294, mean_regret: 0 });
}));

test('DQN in WebAssembly: the reference network trains, stops at its first win, chooses right or down', () => withSession((session) => {
  assert.equal(session.load(scenarioText('paper-5x5')), '');
  assert.equal(session.setMethod('dqn', { profile: 'reference', epochs: 1000, observations: 8, phi: 1e5 }), '');
  let trained = session.train(50);
  while (trained.epochsDone < trained.epochs) trained = session.train(50);
  assert.ok(trained.epochs < 1000, `the replication stops at its first win (${trained.epochs} epochs)`);
  const values = session.actionValues();
  assert.equal(values.values.length, 25);
  assert.ok(values.greedy.every((a) => a === 1 || a === 2), `greedy moves ${values.greedy}`);
  const unit = session.replicateNext();
  assert.equal(unit.seed, session.replicationSeed(0));
  assert.equal(typeof unit.success, 'boolean');
}));
