// The page's Compare panel plays `casevac compare`'s units: for the same root seed, the units the
// page's generator (web/static/comparison.mjs) runs in WebAssembly equal, field by field, the
// native CLI's units.jsonl records (decision seconds aside, as they are times).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { assetsDir, loadCasevac, moduleHelpers, newSession, scenarioText, webDir } from './load_module.mjs';

const cli = process.env.CASEVAC_NATIVE_CLI;
const casevac = await loadCasevac();
const { unwrap } = await moduleHelpers();
const { comparisonUnits } = await import(pathToFileURL(path.join(webDir, 'comparison.mjs')));

// A unit as units.jsonl records it ("outcome"), its times left out.
function record(u) {
  return {
    outcome: u.outcome, success: u.success, reward: u.reward, optimum: u.optimum, steps: u.steps,
    training_games: u.training_games, policy: u.policy,
    timed: [u.decision_seconds_mean !== null, u.decision_seconds_max !== null],
  };
}

function nativeUnits(seed) {
  const work = mkdtempSync(path.join(tmpdir(), 'casevac-compare-'));
  try {
    execFileSync(cli, ['compare', '--scenario', path.join(assetsDir, 'scenarios', 'paper-5x5.json'),
      '--methods', 'tabular,online,optimum', '--profiles', 'improved', '--games', '2', '--seed', seed,
      '--quiet', '--json', '--out', work], { stdio: ['ignore', 'ignore', 'inherit'] });
    return readFileSync(path.join(work, 'units.jsonl'), 'utf8').trim().split('\n').map((l) => JSON.parse(l));
  } finally {
    rmSync(work, { recursive: true, force: true });
  }
}

test('the Compare panel\'s units are `casevac compare`\'s for the same seed', async () => {
  const seed = '5';
  const native = new Map(nativeUnits(seed).map((u) => [u.unit, u]));
  const columns = [
    { method: 'tabular', profile: 'improved', name: 'tabular/improved' },
    { method: 'online', profile: 'improved', name: 'online/improved' },
    { method: 'optimum', profile: 'reference', name: 'optimum' },
  ];
  const session = await newSession(casevac);
  const reports = [...comparisonUnits(casevac, unwrap, session, {
    json: scenarioText('paper-5x5'), adversary: 'scenario', seed, columns, units: 2,
  })];
  session.delete();
  assert.equal(reports.length, 6);
  const index = [0, 0, 0];
  for (const { column, unit, refused } of reports) {
    assert.equal(refused, undefined);
    const name = `compare/paper-5x5/scenario/${columns[column].name}/${index[column]++}`;
    const theirs = native.get(name);
    assert.ok(theirs, `the CLI has no unit ${name} (it has ${[...native.keys()].join(', ')})`);
    assert.equal(unit.seed, String(theirs.seed), name);
    assert.deepEqual(record(unit), record(theirs.outcome), name);
  }
});
