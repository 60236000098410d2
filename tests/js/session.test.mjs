// The JavaScript surface of the WebAssembly module: Session load/reset/step/snapshot/optimum.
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
  assert.equal(session.step(7), 'action: must be -1 (optimal) or 0-3');
}));

test('the same seed replays the same game', () => {
  const play = (seed) => withSession((session) => {
    session.load(scenarioText('ace'));
    session.reset(seed);
    const moves = [2, 1, 2, 1, 2, 1, 2, 1];
    for (const move of moves) session.step(move);
    return JSON.stringify(session.snapshot());
  });
  assert.equal(play(5), play(5));
  assert.notEqual(play(5), play(6));
});
