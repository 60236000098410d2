// The page's Compare panel plays `casevac compare`'s units: for the same root seed, the units the
// page's generator (web/static/comparison.mjs) runs in WebAssembly equal, field by field, the
// native CLI's units.jsonl records (decision seconds aside, as they are times; whether a unit has
// them is compared), and the rows the core computes from them for the page are the CLI's (times
// aside).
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
const { comparisonColumns, comparisonUnits } = await import(pathToFileURL(path.join(webDir, 'comparison.mjs')));
const { runRequest } = await import(pathToFileURL(path.join(webDir, 'request.mjs')));

// A unit as units.jsonl records it ("outcome"), its times left out.
function record(u) {
  return {
    outcome: u.outcome, success: u.success, reward: u.reward, optimum: u.optimum, steps: u.steps,
    training_games: u.training_games, policy: u.policy,
    timed: [u.decision_seconds_mean !== null, u.decision_seconds_max !== null],
  };
}

// The units.jsonl records of `casevac compare` on paper-5x5, by unit name, and its table's rows
// (--json: the one block's lines).
function nativeUnits({ seed, adversary, methods, profiles, units }) {
  const work = mkdtempSync(path.join(tmpdir(), 'casevac-compare-'));
  try {
    const table = execFileSync(cli, ['compare', '--scenario', path.join(assetsDir, 'scenarios', 'paper-5x5.json'),
      '--adversary', adversary, '--methods', methods.join(','), '--profiles', profiles.join(','),
      '--games', String(units), '--seed', seed, '--quiet', '--json', '--out', work],
    { stdio: ['ignore', 'pipe', 'inherit'], encoding: 'utf8' });
    const lines = readFileSync(path.join(work, 'units.jsonl'), 'utf8').trim().split('\n');
    const byName = new Map(lines.map((l) => JSON.parse(l)).map((u) => [u.unit, u]));
    return Object.assign(byName, { rows: JSON.parse(table).blocks[0].lines });
  } finally {
    rmSync(work, { recursive: true, force: true });
  }
}

// The columns `casevac compare --methods --profiles` makes, as the Compare panel does: one per
// profile, one for a method without profiles (the registry's entries say which), each a run
// request (request.mjs) with the profile alone.
const { methods: entries } = JSON.parse(unwrap(casevac.Session.registryJson()));
const columnsOf = ({ adversary, seed, methods, profiles }) => methods.flatMap((method) => {
  const entry = entries.find((e) => e.name === method);
  const column = (profile, name) => ({ name, request: runRequest(entry, { scenario: 'paper-5x5', adversary, profile, seed }) });
  return entry.profiles.length ? profiles.map((profile) => column(profile, `${method}/${profile}`)) : [column(undefined, method)];
});

const requests = [
  { seed: '5', adversary: 'scenario', methods: ['tabular', 'online', 'optimum'], profiles: ['improved'], units: 2 },
  // The other profiles, against random adversaries. The DQN is left out: its float rounding may
  // differ between builds (README, Determinism).
  { seed: '11', adversary: 'random', methods: ['tabular', 'online', 'optimum'], profiles: ['reference', 'paper'], units: 1 },
];

for (const request of requests) {
  const { adversary, methods, profiles, units } = request;
  test(`the Compare panel's units are \`casevac compare\`'s: ${methods.join(',')} ${profiles.join(',')}, adversary ${adversary}`, async () => {
    const native = nativeUnits(request);
    const columns = columnsOf(request);
    const session = await newSession(casevac);
    const reports = [...comparisonUnits(casevac.Session, unwrap, session, {
      json: scenarioText('paper-5x5'), columns: columns.map((c) => c.request), units,
    })];
    session.delete();
    assert.equal(reports.length, columns.length * units);
    assert.equal(native.size, reports.length);
    const index = columns.map(() => 0);
    for (const { column, unit, refused } of reports) {
      assert.equal(refused, undefined);
      const name = `compare/paper-5x5/${adversary}/${columns[column].name}/${index[column]++}`;
      const theirs = native.get(name);
      assert.ok(theirs, `the CLI has no unit ${name} (it has ${[...native.keys()].join(', ')})`);
      assert.equal(unit.seed, theirs.seed, name);
      assert.deepEqual(record(unit), record(theirs.outcome), name);
    }
    // The rows the page shows: the core's, from these units, as the CLI printed them.
    const byColumn = columns.map(() => ({ units: [] }));
    for (const { column, unit } of reports) byColumn[column].units.push({ unit, seconds: 0 });
    const rows = JSON.parse(unwrap(casevac.Session.comparisonRows(comparisonColumns(byColumn))));
    const timed = /[Ss]econds|milliseconds/;
    const shown = rows.filter((r) => !timed.test(r.label));
    assert.deepEqual(shown.map((r) => r.label), native.rows.map((l) => l.label).filter((l) => !timed.test(l)));
    for (const row of shown) {
      const theirs = native.rows.find((l) => l.label === row.label).ours;
      row.values.forEach((v, c) => {
        if (v === null || theirs[c] === null) assert.equal(v, theirs[c], `${row.label}, column ${c}`);
        else assert.ok(Math.abs(v - theirs[c]) <= 1e-9 * Math.max(1, Math.abs(v)), `${row.label}, column ${c}: ${v} vs ${theirs[c]}`);
      });
    }
  });
}
