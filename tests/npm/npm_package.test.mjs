// The npm package as a user gets it: `npm pack` of the staged package (build/<preset>/npm/,
// web/CMakeLists.txt), the tarball installed into a scratch project without a registry (the
// package has no dependencies), the README's example (examples/js/optimum.mjs) run there, and the
// TypeScript declarations (index.d.ts) checked against the module itself: its classes, the
// Session's functions and the fields of the values they return are exactly the declared ones.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { copyFileSync, mkdtempSync, readdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const npmDir = process.env.CASEVAC_NPM_DIR;
const sourceDir = process.env.CASEVAC_SOURCE_DIR;
const scenario = path.join(sourceDir, 'assets', 'scenarios', 'paper-5x5.json');
const work = mkdtempSync(path.join(tmpdir(), 'casevac-npm-'));
process.on('exit', () => rmSync(work, { recursive: true, force: true }));

const npm = (args, cwd) => execFileSync('npm', [...args, '--no-audit', '--no-fund', '--loglevel=error'],
  { cwd, encoding: 'utf8', stdio: ['ignore', 'pipe', 'inherit'] });
const version = JSON.parse(readFileSync(path.join(npmDir, 'package.json'), 'utf8')).version;
npm(['pack', npmDir, '--pack-destination', work], work);
const tarball = path.join(work, `casevac-${version}.tgz`);
const project = path.join(work, 'project');
execFileSync('mkdir', [project]);
writeFileSync(path.join(project, 'package.json'), JSON.stringify({ name: 'scratch', private: true }));
npm(['install', '--offline', tarball], project);
const installed = path.join(project, 'node_modules', 'casevac');

test('the tarball holds the package\'s files and nothing else', () => {
  assert.deepEqual(readdirSync(installed).sort(),
    ['LICENSE', 'casevac.mjs', 'casevac.wasm', 'index.d.ts', 'index.mjs', 'package.json']);
  const manifest = JSON.parse(readFileSync(path.join(installed, 'package.json'), 'utf8'));
  assert.equal(manifest.name, 'casevac');
  assert.equal(manifest.type, 'module');
  assert.equal(manifest.license, 'GPL-3.0-or-later');
  assert.equal(manifest.exports['.'].types, './index.d.ts');
});

test('the README\'s JavaScript example, installed from the tarball, prints the optimum of paper-5x5', () => {
  copyFileSync(path.join(sourceDir, 'examples', 'js', 'optimum.mjs'), path.join(project, 'optimum.mjs'));
  const out = execFileSync('node', ['optimum.mjs', scenario], { cwd: project, encoding: 'utf8' });
  assert.equal(out, 'optimum 294 over 400 states\n');
});

// The members of each `export interface NAME { ... }` of the declarations: NAME -> [member].
function declared(text) {
  const interfaces = new Map();
  for (const [, name, body] of text.matchAll(/^export interface (\w+)[^{]*\{\n([\s\S]*?)^\}/gm)) {
    const members = [...body.matchAll(/^ {2}(?:(new) |(\w+)\??[(:])/gm)].map((m) => m[1] ?? m[2]);
    interfaces.set(name, members.sort());
  }
  return interfaces;
}

test('index.d.ts declares exactly what the embind module exports', async () => {
  const interfaces = declared(readFileSync(path.join(installed, 'index.d.ts'), 'utf8'));
  const { default: createCasevac } = await import(pathToFileURL(path.join(installed, 'index.mjs')));
  const casevac = await createCasevac();
  // Embind's classes are the module's functions whose instances are handles (isAliasOf).
  const classes = Object.keys(casevac)
    .filter((k) => typeof casevac[k] === 'function' && typeof casevac[k].prototype?.isAliasOf === 'function');
  assert.deepEqual(classes.sort(), interfaces.get('CasevacModule'));
  const statics = Object.getOwnPropertyNames(casevac.Session)
    .filter((k) => typeof casevac.Session[k] === 'function');
  assert.deepEqual(['new', ...statics].sort(), interfaces.get('SessionClass'));
  const methods = Object.getOwnPropertyNames(casevac.Session.prototype).filter((k) => k !== 'constructor');
  assert.deepEqual(methods.sort(), interfaces.get('Session'));
  // Every handle's own functions (ClassHandle's) and every vector's are the declared ones.
  const own = (prototype) => Object.getOwnPropertyNames(prototype).filter((k) => k !== 'constructor').sort();
  assert.deepEqual(own(Object.getPrototypeOf(casevac.Session.prototype)), interfaces.get('Handle'));
  for (const name of classes.filter((k) => k !== 'Session')) {
    assert.deepEqual(own(casevac[name].prototype), interfaces.get('Vector'), name);
  }

  // The values the calls return have exactly the declared fields.
  const fields = (value, name) => assert.deepEqual(Object.keys(value).sort(), interfaces.get(name), name);
  fields(casevac.Session.inputLimits(), 'InputLimits');
  const session = new casevac.Session();
  const reply = session.load(readFileSync(scenario, 'utf8'));
  fields(reply, 'Reply');
  assert.equal(reply.error, '');
  fields(session.snapshot().value, 'Snapshot');
  fields(session.optimum().value, 'OptimumSummary');
  const spec = JSON.stringify({ method: 'tabular', epochs: '20' });
  assert.equal(session.configure(spec, readFileSync(scenario, 'utf8')).error, '');
  const slice = session.train(20).value;
  fields(slice, 'TrainingSlice');
  fields(slice.episodes.get(0), 'TrainingEpisode');
  slice.episodes.delete();
  fields(session.actionValues().value, 'ActionValues');
  const unit = session.runUnit('3').value;
  fields(unit, 'UnitOutcome');
  fields(session.evaluation().value, 'PolicyEvaluation');
  session.replicateNext();
  fields(session.replicationSummary().value, 'UnitSummary');
  const online = JSON.stringify({ method: 'online', profile: 'reference', observations: '8', phi: '1e5' });
  assert.equal(session.configure(online, readFileSync(scenario, 'utf8')).error, '');
  session.step(-1);
  const planned = session.plannedPath().value;
  assert.ok(planned.size() > 0, 'the online planner plans a path');
  fields(planned.get(0), 'PlannedStep');
  const transitions = session.transitions().value;
  assert.ok(transitions.size() > 0, 'the online planner estimates its transitions');
  fields(transitions.get(0), 'TransitionView');
  session.delete();
});

test('index.d.ts type-checks a TypeScript consumer of the installed package (tsc --strict)', () => {
  copyFileSync(path.join(sourceDir, 'tests', 'npm', 'check.mts'), path.join(project, 'check.mts'));
  try {
    execFileSync('tsc', ['--noEmit', '--strict', '--module', 'nodenext', '--moduleResolution', 'nodenext',
      '--target', 'es2022', 'check.mts'], { cwd: project, encoding: 'utf8' });
  } catch (error) {
    assert.fail(`tsc found errors:\n${error.stdout}${error.stderr}`);
  }
});
