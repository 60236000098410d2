// The page's tabular training (the WebAssembly Session, trained in slices as the worker does)
// is the native CLI's `casevac run --method tabular` for the same seed: same wins, captures,
// truncations and steps, and the same exact score of the learned policy.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import path from 'node:path';
import { assetsDir, loadCasevac, newSession, scenarioText } from './load_module.mjs';

const cli = process.env.CASEVAC_NATIVE_CLI;
const casevac = await loadCasevac();

const settings = [
  { scenario: 'paper-5x5', adversary: 'clockwise', profile: 'reference', epochs: 300, seed: '7' },
  { scenario: 'paper-5x5', adversary: 'random', profile: 'paper', epochs: 200, seed: '18446744073709551557' },
  { scenario: 'paper-9x9', adversary: 'random', profile: 'reference', epochs: 40, seed: '3' },
];

for (const s of settings) {
  test(`tabular ${s.scenario} ${s.adversary} ${s.profile} seed ${s.seed}: WebAssembly = CLI`, async () => {
    const native = JSON.parse(execFileSync(cli, ['run', '--scenario', path.join(assetsDir, 'scenarios', `${s.scenario}.json`),
      '--method', 'tabular', '--profile', s.profile, '--adversary', s.adversary, '--epochs', String(s.epochs),
      '--seed', s.seed, '--json'], { encoding: 'utf8' }));
    const session = await newSession(casevac);
    try {
      const request = { adversary: s.adversary, method: 'tabular', profile: s.profile, epochs: String(s.epochs), seed: s.seed };
      session.configure(JSON.stringify(request), scenarioText(s.scenario));
      const counts = { wins: 0, captures: 0, truncations: 0, steps: 0 };
      for (;;) {
        const slice = session.train(17);
        for (const episode of slice.episodes) {
          counts.wins += episode.status === 'success';
          counts.captures += episode.status === 'captured';
          counts.truncations += episode.status === 'truncated';
          counts.steps += episode.steps;
        }
        if (slice.epochsDone === slice.epochs) break;
      }
      assert.deepEqual(counts, {
        wins: native.trial.wins, captures: native.trial.captures,
        truncations: native.trial.truncations, steps: native.trial.steps,
      });
      const evaluation = session.evaluation();
      assert.equal(evaluation.success_probability, native.trial.greedy.evaluation.success_probability);
      assert.equal(evaluation.expected_return, native.trial.greedy.evaluation.expected_return);
      assert.equal(session.snapshot().seed, s.seed);
    } finally {
      session.delete();
    }
  });
}
