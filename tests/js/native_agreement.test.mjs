// WebAssembly and native give the same exact optimum, bit for bit, for every scenario in assets/
// and every movement its territories allow (the native CLI prints round-trip JSON doubles).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, readdirSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { assetsDir, loadCasevac, newSession } from './load_module.mjs';

const cli = process.env.CASEVAC_NATIVE_CLI;
const casevac = await loadCasevac();

test('native CLI is built', () => {
  assert.ok(cli && existsSync(cli), `native CLI not found at ${cli}: build the native-release preset first`);
});

// The larger shipped evacuations (millions of states) take minutes here; the CLI suite checks
// their exact models natively.
const kMaxStates = 200_000;

async function exactStates(text) {
  const session = await newSession(casevac);
  try {
    session.load(text);
    return session.exactStates();
  } finally {
    session.delete();
  }
}

const files = readdirSync(path.join(assetsDir, 'scenarios')).filter((f) => f.endsWith('.json'));
for (const file of files) {
  const scenarioPath = path.join(assetsDir, 'scenarios', file);
  const states = await exactStates(readFileSync(scenarioPath, 'utf8'));
  const skip = states > kMaxStates && `${states} states, beyond this test's ${kMaxStates}`;
  test(`optimum of ${file} agrees natively and in WebAssembly`, { skip }, async () => {
    const lines = execFileSync(cli, ['optimum', '--scenario', scenarioPath, '--adversary', 'all', '--json'],
      { encoding: 'utf8', stdio: ['ignore', 'pipe', 'ignore'] }).trim().split('\n');
    assert.ok(lines.length >= 1);
    for (const line of lines) {
      const native = JSON.parse(line);
      const json = JSON.parse(readFileSync(scenarioPath, 'utf8'));
      const movements = native.adversary.split('+');  // one per adversary where they differ
      json.adversaries.forEach((adversary, k) => { adversary.movement = movements[k] ?? movements[0]; });
      const session = await newSession(casevac);
      try {
        session.load(JSON.stringify(json));
        const wasm = session.optimum();
        assert.equal(wasm.states, native.states);
        assert.equal(wasm.expected_return, native.expected_return, `${file} ${native.adversary}`);
        assert.equal(wasm.success_probability, native.success_probability);
        assert.equal(wasm.expected_return.toFixed(6), native.expected_return.toFixed(6));
      } finally {
        session.delete();
      }
    }
  });
}
