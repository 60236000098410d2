// The web page in a real browser (headless Debian chromium through playwright-core), served
// from build/wasm-release/web: no console errors, menus and fields that are the module's registry
// and the shipped scenario files, every available method plays to the end, the canvas shows the
// known cells, a shared URL and the printed command line restore the same run, an invalid upload
// shows the validator's message, training leaves the main thread responsive. Screenshots of each
// method go to CASEVAC_TEST_OUTPUT.
import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readdirSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { loadCasevac, methodsReading, moduleHelpers } from '../js/load_module.mjs';
import { idle, launch, openPage, screenshot, serve } from './harness.mjs';

// What the page must be built from: the module's registry and the shipped scenario files.
const { unwrap } = await moduleHelpers();
const registry = JSON.parse(unwrap((await loadCasevac()).Session.registryJson()));
const shippedScenarios = readdirSync(path.join(process.env.CASEVAC_ASSETS_DIR, 'scenarios'))
  .filter((f) => f.endsWith('.json')).map((f) => f.slice(0, -'.json'.length)).sort();
const methodNamed = (name) => registry.methods.find((m) => m.name === name);

let server;
let browser;
const work = mkdtempSync(path.join(tmpdir(), 'casevac-page-'));
const cliNetwork = path.join(work, 'network.json');  // a network saved by `casevac run`

before(async () => {
  server = await serve();
  browser = await launch();
  execFileSync(process.env.CASEVAC_NATIVE_CLI, ['run', '--scenario',
    path.join(process.env.CASEVAC_ASSETS_DIR, 'scenarios', 'paper-5x5.json'), '--method', 'dqn',
    '--save-model', cliNetwork], { stdio: 'ignore' });
});

after(async () => {
  await browser?.close();
  await server?.close();
  rmSync(work, { recursive: true, force: true });
});

const snapshot = (page) => page.evaluate(() => window.casevacApp.snapshot);

/// Chooses a setting through the form (each change applies it, as a user's would).
async function choose(page, fields) {
  for (const [id, value] of Object.entries(fields)) {
    const kind = await page.$eval(`#${id}`, (e) => (e.type === 'checkbox' ? 'checkbox' : e.tagName));
    if (kind === 'SELECT') await page.selectOption(`#${id}`, String(value));
    else if (kind === 'checkbox') await page.setChecked(`#${id}`, Boolean(value));
    else await page.fill(`#${id}`, String(value));
    await page.dispatchEvent(`#${id}`, 'change');
    await idle(page);
    await page.waitForFunction(() => window.casevacApp.snapshot?.t === 0);
  }
}

async function fastest(page) {
  await page.$eval('#speed', (e) => { e.value = e.max; e.dispatchEvent(new Event('input')); });
}

async function playToEnd(page) {
  await page.click('#play');
  await page.waitForFunction(() => window.casevacApp.snapshot.status !== 'ongoing', null, { timeout: 60000 });
  await idle(page);
}

async function trainToEnd(page) {
  await page.click('#train');
  await page.waitForFunction(() => {
    const { snapshot, busy } = window.casevacApp;
    return !busy && snapshot.epochs > 0 && snapshot.epochsDone === snapshot.epochs && snapshot.t === 0;
  }, null, { timeout: 90000 });
}

// The colour at the centre of cell [row, col] of the board, plus (dx, dy) in cell fractions.
function pixel(page, [row, col], [dx, dy] = [0, 0]) {
  return page.evaluate(({ row, col, dx, dy }) => {
    const canvas = document.getElementById('board');
    const n = window.casevacApp.scenario.size;
    const cell = canvas.width / n;
    const x = Math.floor((col + 0.5 + dx) * cell);
    const y = Math.floor((row + 0.5 + dy) * cell);
    return Array.from(canvas.getContext('2d').getImageData(x, y, 1, 1).data.slice(0, 3));
  }, { row, col, dx, dy });
}

const hex = (h) => [1, 3, 5].map((i) => parseInt(h.slice(i, i + 2), 16));
function assertColour(actual, expected, what) {
  const e = hex(expected);
  assert.ok(actual.every((c, i) => Math.abs(c - e[i]) <= 6), `${what}: ${actual} is not ${expected} (${e})`);
}

/// The options of a menu: [{value, text, title, disabled, hidden}].
const options = (page, id) => page.$$eval(`#${id} option`, (o) => o.map((x) => ({
  value: x.value, text: x.textContent, title: x.title, disabled: x.disabled, hidden: x.hidden,
})));

test('the page loads with no console error; its menus and fields are the registry\'s and the shipped files\'', async () => {
  const page = await openPage(browser.context, server.url);
  await idle(page);
  const methods = await options(page, 'method');
  assert.deepEqual(methods.map((o) => [o.value, o.text]), registry.methods.map((m) => [m.name, m.label]));
  assert.deepEqual(methods.filter((o) => o.disabled).map((o) => o.value), []);
  const profiles = (await options(page, 'profile')).filter((o) => o.value !== '');
  assert.deepEqual(profiles.map((o) => [o.value, o.text, o.title]), registry.profiles.map((p) => [p.name, p.caption, p.help]));
  // Every shipped scenario, smallest grid first, labelled from its file; then the editor's.
  const scenarios = await options(page, 'scenario');
  assert.deepEqual(scenarios.map((o) => o.value).slice(0, -1).sort(), shippedScenarios);
  assert.deepEqual(scenarios.at(-1), { value: 'custom', text: 'Custom (editor)', title: '', disabled: false, hidden: false });
  assert.equal(scenarios[0].text, 'paper-5x5 (5x5, 1 casualty, 1 patrol)');
  assert.equal(scenarios.find((o) => o.value === 'evac-16').text, 'evac-16 (16x16, 3 casualties, 3 patrols)');
  // A field per parameter, in the table's order, its id the parameter's name.
  const names = registry.params.map((p) => p.name);
  const fields = await page.$$eval('#setting input', (inputs) => inputs.map((i) => ({ id: i.id, type: i.type })));
  assert.deepEqual(fields.map((f) => f.id).filter((id) => names.includes(id)), names);
  for (const p of registry.params) {
    assert.equal(fields.find((f) => f.id === p.name).type, p.kind === 'switch' ? 'checkbox' : p.kind === 'seed' ? 'text' : 'number', p.name);
  }
  const optimum = await page.textContent('#optimum');
  assert.match(optimum, /Exact optimum: expected return 294\.000/);
  assert.match(await page.textContent('#command-line'), /casevac run --scenario assets\/scenarios\/paper-5x5\.json --method optimum --seed 1/);
  assert.deepEqual(page.errors, []);
  await page.close();
});

/// The paragraphs of the method's help.
const methodHelp = (page) => page.$$eval('#method-help p', (p) => p.map((x) => x.textContent));

test('the page opens on the improved profile; the Compare panel holds every method against the optimum', async () => {
  const page = await openPage(browser.context, server.url);
  await idle(page);
  // The exact optimum, shown first, has no profiles: the menu shows none.
  assert.equal(await page.inputValue('#profile'), '');
  assert.equal(await page.isDisabled('#profile'), true);
  assert.equal(await page.textContent('#profile-help'), '');
  assert.deepEqual(await methodHelp(page), [methodNamed('optimum').guide]);
  await choose(page, { method: 'tabular' });
  assert.equal(await page.inputValue('#profile'), 'improved');
  assert.equal(await page.textContent('#profile-help'), registry.profiles.find((p) => p.name === 'improved').help);
  // The selected profile's paragraph first, then how to use the method.
  assert.deepEqual(await methodHelp(page), [methodNamed('tabular').profile_help.improved, methodNamed('tabular').guide]);
  await choose(page, { profile: 'reference' });
  assert.deepEqual(await methodHelp(page), [methodNamed('tabular').profile_help.reference, methodNamed('tabular').guide]);
  await choose(page, { profile: 'improved' });
  assert.equal(await page.inputValue('#epochs'), '');
  assert.match(await page.getAttribute('#epochs', 'placeholder'), /^\d+ \(default\)$/);
  assert.doesNotMatch(await page.textContent('#command-line'), /--epochs/);
  // An empty phi field is the planner's own: the capture's cost in the improved profile.
  await choose(page, { method: 'online' });
  assert.equal(await page.inputValue('#phi'), '');
  assert.equal(await page.getAttribute('#phi', 'placeholder'), '999 (default)');
  assert.doesNotMatch(await page.textContent('#command-line'), /--phi/);
  await choose(page, { method: 'tabular' });
  // The DQN's units take the longest: this test runs the others, one unit each.
  await page.uncheck('#cmp-methods input[value="dqn"]');
  await page.fill('#cmp-units', '1');
  await page.click('#cmp-run');
  await page.waitForFunction(() => document.getElementById('cmp-progress').textContent.startsWith('Done'), null, { timeout: 60000 });
  const rows = await page.$$eval('#cmp-table tbody tr', (r) => r.map((x) => ({
    method: x.dataset.method, regret: x.querySelector('.regret')?.textContent,
  })));
  assert.deepEqual(rows.map((r) => r.method), ['tabular', 'online', 'optimum']);
  assert.equal(Number(rows[2].regret), 0);
  for (const r of rows) assert.ok(Number.isFinite(Number(r.regret)), `${r.method}: regret ${r.regret}`);
  assert.ok(await page.$('#cmp-chart-regret canvas'));
  assert.ok(await page.$('#cmp-chart-success canvas'));
  assert.match(await page.textContent('#cmp-command'), /^casevac compare --scenario assets\/scenarios\/paper-5x5\.json --methods tabular,online,optimum --profiles improved --games 1 --seed 1/);
  await page.locator('.comparison').screenshot({ path: `${process.env.CASEVAC_TEST_OUTPUT ?? '/tmp'}/comparison.png` });
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('the canvas shows the known cells of the 5x5 game', async () => {
  const page = await openPage(browser.context, server.url);
  await idle(page);
  assertColour(await pixel(page, [0, 0]), '#1f5fd1', 'the UAV on its start');
  assertColour(await pixel(page, [1, 1]), '#c62828', 'the adversary');
  assertColour(await pixel(page, [2, 2]), '#2e8b57', 'the casualty');
  assertColour(await pixel(page, [4, 4]), '#e3b23c', 'the exit');
  assertColour(await pixel(page, [3, 1]), '#f7d9d6', 'patrol territory');
  assertColour(await pixel(page, [0, 4]), '#ffffff', 'an empty cell');
  // The forecast cloud: at t + 1 the clockwise adversary is on (1, 2) for sure.
  const cloud = await pixel(page, [1, 2], [0, -0.3]);
  assert.ok(cloud[0] > 180 && cloud[1] < 140, `cloud at (1, 2): ${cloud}`);
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('each adversary\'s territory has a tint of its own', async () => {
  const page = await openPage(browser.context, server.url);
  await choose(page, { scenario: 'paper-9x9', method: 'optimum' });
  // Corners of cells the forecast cloud (at the cell centres) does not reach at t = 0.
  assertColour(await pixel(page, [2, 7], [-0.35, -0.35]), '#f7d9d6', 'the first patrol\'s territory');
  assertColour(await pixel(page, [8, 1], [-0.35, -0.35]), '#e4dcf3', 'the second patrol\'s territory');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('the exact optimum plays the ACE game to the end', async () => {
  const page = await openPage(browser.context, server.url);
  await choose(page, { scenario: 'ace', seed: 4 });
  await fastest(page);
  await screenshot(page, 'optimum-ace-start');
  await playToEnd(page);
  const end = await snapshot(page);
  assert.notEqual(end.status, 'ongoing');
  assert.equal(end.status, 'success');
  await screenshot(page, 'optimum-ace');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('tabular Q-learning trains, shows its values and plays its policy to the end', async () => {
  const page = await openPage(browser.context, server.url);
  await choose(page, { method: 'tabular', profile: 'reference', epochs: 1000, seed: 2 });
  assert.equal(await page.isVisible('section.charts'), true, 'a learner shows its training charts');
  await trainToEnd(page);
  const trained = await snapshot(page);
  assert.equal(trained.epochsDone, 1000);
  assert.match(await page.textContent('#evaluation'), /Learned policy, scored exactly/);
  await page.check('#show-values');
  await fastest(page);
  await playToEnd(page);
  assert.notEqual((await snapshot(page)).status, 'ongoing');
  await screenshot(page, 'tabular-5x5');
  await page.setViewportSize({ width: 390, height: 844 });
  await page.waitForTimeout(200);
  await screenshot(page, 'tabular-5x5-phone');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('Deep Q-learning trains in the worker, shows its values and the published Table 2 figure', async () => {
  const page = await openPage(browser.context, server.url);
  await choose(page, { method: 'dqn', profile: 'reference', adversary: 'clockwise', epochs: 1000, seed: 2 });
  await trainToEnd(page);
  const trained = await snapshot(page);
  assert.ok(trained.epochsDone >= 1 && trained.epochsDone === trained.epochs, `stopped at the first win: ${trained.epochsDone}`);
  await page.check('#show-values');
  await fastest(page);
  await playToEnd(page);
  assert.notEqual((await snapshot(page)).status, 'ongoing');
  await page.fill('#rep-count', '3');
  await page.click('#rep-run');
  await page.waitForFunction(() => !window.casevacApp.busy && document.getElementById('rep-note').textContent.includes('replication 0 is'), null, { timeout: 90000 });
  assert.match(await page.textContent('#rep-paper'), /^Table 2: clockwise, of 50:\n# of Successes: 50\n/);
  assert.match(await page.textContent('#command-line'), /casevac run .* --adversary clockwise --method dqn --profile reference --epochs 1000 --seed 2/);
  await screenshot(page, 'dqn-5x5');
  // The network downloads, and a saved one (here the CLI's) loads and plays.
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#network-save')]);
  assert.match(download.suggestedFilename(), /^casevac-dqn-paper-5x5-seed2\.json$/);
  await page.setInputFiles('#network-file', cliNetwork);
  await page.waitForFunction(() => document.getElementById('network-note').textContent.startsWith('playing'));
  const loaded = await snapshot(page);
  assert.equal(loaded.t, 0);
  assert.equal(loaded.epochsDone, loaded.epochs);
  await page.setInputFiles('#network-file', { name: 'bad.json', mimeType: 'application/json', buffer: Buffer.from('{"format": 1}') });
  await page.waitForFunction(() => document.getElementById('error').textContent.startsWith('bad.json: '));
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('online optimization plans every move and wins the clockwise 9x9 game with 475', async () => {
  const page = await openPage(browser.context, server.url);
  await choose(page, { scenario: 'paper-9x9', method: 'online', profile: 'reference', adversary: 'clockwise', observations: 8, seed: 3 });
  assert.equal(await page.isHidden('section.charts'), true, 'a planner has no training charts');
  await page.check('#show-plan');
  await page.check('#show-forecast');
  await fastest(page);
  await page.click('#step');
  await page.waitForFunction(() => window.casevacApp.snapshot.t === 1);
  await idle(page);
  const path = await page.evaluate(() => window.casevacApp.overlays?.plannedPath ?? null);
  assert.ok(Array.isArray(path) && path.length > 2, `no planned path: ${JSON.stringify(path)}`);
  await screenshot(page, 'online-9x9-plan');
  await playToEnd(page);
  const end = await snapshot(page);
  assert.equal(end.status, 'success');
  assert.equal(end.score, 475);
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('manual play from the keyboard wins the 5x5 game with 294', async () => {
  const page = await openPage(browser.context, server.url);
  await choose(page, { method: 'manual' });
  await page.click('h1');  // focus the page, not a control
  for (const key of ['ArrowDown', 'ArrowDown', 'ArrowRight', 'ArrowRight', 'ArrowRight', 'ArrowDown', 'ArrowDown', 'ArrowRight']) {
    const t = (await snapshot(page)).t;
    await page.keyboard.press(key);
    await page.waitForFunction((before) => window.casevacApp.snapshot.t === before + 1, t);
  }
  const end = await snapshot(page);
  assert.equal(end.status, 'success');
  assert.equal(end.score, 294);
  // The link follows the move once the core has written it.
  await page.waitForFunction(() => document.getElementById('share-link').value.endsWith('&moves=DDRRRDDR'));
  await screenshot(page, 'manual-5x5');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('space plays and pauses, s steps', async () => {
  const page = await openPage(browser.context, server.url);
  await choose(page, { scenario: 'paper-9x9' });
  await page.click('h1');
  await page.keyboard.press('s');
  await page.waitForFunction(() => window.casevacApp.snapshot.t === 1);
  await page.keyboard.press(' ');
  await page.waitForFunction(() => window.casevacApp.snapshot.t >= 3);
  await page.keyboard.press(' ');
  await idle(page);
  await page.waitForTimeout(400);  // a step in flight lands
  const paused = (await snapshot(page)).t;
  await page.waitForTimeout(500);
  assert.equal((await snapshot(page)).t, paused);
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('a shared URL restores the same run', async () => {
  for (const [fields, train] of [
    [{ method: 'tabular', profile: 'paper', adversary: 'random', epochs: 300, seed: 5 }, true],
    [{ scenario: 'ace', seed: 11 }, false],
  ]) {
    const page = await openPage(browser.context, server.url);
    await choose(page, fields);
    if (train) await trainToEnd(page);
    await fastest(page);
    await playToEnd(page);
    const original = await snapshot(page);
    const url = await page.inputValue('#share-link');
    assert.match(url, new RegExp(`t=${original.t}`));
    const restored = await openPage(browser.context, url);
    await idle(restored);
    const again = await snapshot(restored);
    for (const key of ['t', 'score', 'status', 'agent', 'adversaries', 'collected', 'seed', 'method']) {
      assert.deepEqual(again[key], original[key], key);
    }
    assert.deepEqual([...page.errors, ...restored.errors], []);
    await page.close();
    await restored.close();
  }
});

test('a parameter field is enabled only for a method that reads it', async () => {
  const page = await openPage(browser.context, server.url);
  await idle(page);
  for (const method of registry.methods) {
    await choose(page, { method: method.name });
    for (const { name } of registry.params) {
      assert.equal(await page.isDisabled(`#${name}`), !method.params.includes(name), `#${name} for ${method.name}`);
    }
    assert.equal(await page.isDisabled('#profile'), !method.profiles.length, `#profile for ${method.name}`);
  }
  // A value typed for one method is not part of another's request.
  await choose(page, { method: 'online', profile: 'paper', phi: 500 });
  await choose(page, { method: 'optimum' });
  assert.doesNotMatch(await page.inputValue('#share-link'), /phi|profile/);
  assert.doesNotMatch(await page.textContent('#command-line'), /--phi|--profile/);
  assert.deepEqual(page.errors, []);
  await page.close();
});

/// The setting the form shows: every control's value.
const formValues = (page) => page.$$eval('#setting select, #setting input',
  (controls) => controls.map((c) => [c.id, c.type === 'checkbox' ? c.checked : c.value]));

test('the share link and the command line round-trip: the same setting in a new page and in `casevac run`', async () => {
  const page = await openPage(browser.context, server.url);
  await choose(page, { scenario: 'paper-9x9', method: 'online', profile: 'paper', adversary: 'random', observations: 25, phi: 500, seed: 7 });
  const setting = await formValues(page);
  const link = await page.inputValue('#share-link');
  const line = await page.textContent('#command-line');
  assert.match(link, /#scenario=paper-9x9&adversary=random&method=online&profile=paper&observations=25&phi=500&seed=7$/);
  assert.equal(line, 'casevac run --scenario assets/scenarios/paper-9x9.json --adversary random --method online --profile paper --observations 25 --phi 500 --seed 7');
  // The page's own link opens the same setting, with the same link and command line.
  const opened = await openPage(browser.context, link);
  await idle(opened);
  assert.deepEqual(await formValues(opened), setting);
  assert.equal(await opened.inputValue('#share-link'), link);
  assert.equal(await opened.textContent('#command-line'), line);
  // The command line runs natively, with the page's setting.
  const [, ...args] = line.split(' ');
  const run = JSON.parse(execFileSync(process.env.CASEVAC_NATIVE_CLI, [...args, '--json'],
    { cwd: path.dirname(process.env.CASEVAC_ASSETS_DIR), encoding: 'utf8' }));
  assert.deepEqual([run.method, run.profile, run.adversary, run.seed], ['online', 'paper', 'random', '7']);
  assert.deepEqual([run.config.observations, run.config.phi], [25, 500]);
  assert.deepEqual([...page.errors, ...opened.errors], []);
  await page.close();
  await opened.close();
});

test('a malformed or hostile link shows why inline and opens the default setting', async () => {
  const bad = { name: 'bad', size: 5, start: [0, 0], exits: [[4, 4]], rewards: [{ cell: [4, 4], value: 200 }], adversaries: [] };
  const custom = Buffer.from(JSON.stringify(bad)).toString('base64url');
  const rest = 'profile=reference&adversary=scenario';
  for (const [hash, message] of [
    [`scenario=mars&method=tabular&${rest}&seed=1`, `scenario: unknown scenario 'mars' (available: ${shippedScenarios.join(', ')}, custom)`],
    [`scenario=paper-5x5&method=sarsa&seed=1`, `method: unknown method 'sarsa' (available: ${registry.methods.map((m) => m.name).join(', ')})`],
    [`scenario=paper-5x5&method=optimum&epochs=5&seed=1`, `epochs: applies to method ${methodsReading(registry, 'epochs')} only, not to method optimum`],
    [`scenario=paper-5x5&method=online&${rest}&k=8&seed=1`, "link: unknown field 'k'"],
    [`scenario=paper-5x5&method=tabular&${rest}&seed=abc`, "seed: must be an integer 0..18446744073709551615 (got 'abc')"],
    [`scenario=paper-5x5&method=tabular&${rest}&epochs=1e300&seed=1`, "epochs: must be an integer (got '1e300')"],
    [`scenario=paper-5x5&method=tabular&${rest}&epochs=99999999999&seed=1`, "epochs: must be an integer (got '99999999999')"],
    [`scenario=paper-5x5&method=tabular&${rest}&epochs=20000000&seed=1`, `epochs: must be 1..${registry.params.find((p) => p.name === 'epochs').max} (got 20000000)`],
    [`scenario=custom&method=optimum&seed=1&custom=${custom}`, 'custom scenario: rewards[0].cell: (4, 4) is an exit'],
    [`scenario=ace&method=optimum&adversary=clockwise&seed=1`, 'clockwise needs a territory that is a simple loop'],
  ]) {
    const page = await openPage(browser.context, `${server.url}#${hash}`);
    await idle(page);
    const error = await page.textContent('#error');
    assert.ok(error.includes(message) && error.includes('the default setting is shown instead'), `${hash}: ${error}`);
    const shown = await snapshot(page);
    assert.equal(shown.method, 'optimum');
    assert.equal(await page.inputValue('#scenario'), 'paper-5x5');
    assert.match(await page.textContent('#optimum'), /Exact optimum: expected return 294\.000/);
    assert.deepEqual(page.errors, []);
    await page.close();
  }
});

test('at 1280x800 the outcome line and a link\'s error are in view, above the board', async () => {
  const page = await openPage(browser.context, `${server.url}#scenario=mars&method=tabular&seed=1`, { width: 1280, height: 800 });
  await idle(page);
  assert.match(await page.textContent('#error'), /unknown scenario 'mars'/);
  const board = await page.locator('#board').boundingBox();
  for (const id of ['#status', '#error']) {
    const box = await page.locator(id).boundingBox();
    assert.ok(box.y + box.height <= board.y && box.y >= 0, `${id} at y = ${box.y}, the board at ${board.y}`);
  }
  assert.match(await page.textContent('#status'), /t = 0/);
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('a link to a custom scenario without adversaries plays every method', async () => {
  const noAdversary = { name: 'noadv', size: 4, start: [0, 0], exits: [[3, 3]], rewards: [{ cell: [1, 2], value: 200 }], adversaries: [] };
  const custom = Buffer.from(JSON.stringify(noAdversary)).toString('base64url');
  for (const method of ['tabular', 'dqn', 'online', 'optimum']) {
    const learner = methodNamed(method).learns ? '&epochs=200&trained=1' : '';
    const page = await openPage(browser.context, `${server.url}#scenario=custom&method=${method}&seed=3&custom=${custom}${learner}`);
    await idle(page);
    assert.equal(await page.textContent('#error'), '', method);
    assert.equal((await snapshot(page)).method, method);
    await fastest(page);
    await playToEnd(page);
    assert.notEqual((await snapshot(page)).status, 'ongoing', method);
    assert.deepEqual(page.errors, [], method);
    await page.close();
  }
});

test('an invalid scenario upload shows the validator\'s message', async () => {
  const page = await openPage(browser.context, server.url);
  const bad = { name: 'bad', size: 5, start: [0, 0], exits: [[4, 4]], rewards: [{ cell: [4, 4], value: 200 }], adversaries: [] };
  await page.setInputFiles('#ed-file', { name: 'bad.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(bad)) });
  await page.waitForFunction(() => document.getElementById('ed-error').textContent !== '');
  assert.equal(await page.textContent('#ed-error'), 'bad.json: rewards[0].cell: (4, 4) is an exit');
  await page.setInputFiles('#ed-file', { name: 'broken.json', mimeType: 'application/json', buffer: Buffer.from('{"name": ') });
  await page.waitForFunction(() => document.getElementById('ed-error').textContent.startsWith('broken.json: malformed JSON'));
  // A depth bomb is refused by the core's nesting limit; a file over the input limit is refused
  // before it is read.
  const bomb = '{"name":' + '['.repeat(100000) + ']'.repeat(100000) + '}';
  await page.setInputFiles('#ed-file', { name: 'bomb.json', mimeType: 'application/json', buffer: Buffer.from(bomb) });
  await page.waitForFunction(() => document.getElementById('ed-error').textContent.startsWith('bomb.json: '));
  assert.equal(await page.textContent('#ed-error'), 'bomb.json: arrays and objects nested deeper than the limit of 64 levels (at byte 71)');
  const huge = Buffer.alloc(16 * 2 ** 20 + 1, 32);
  await page.setInputFiles('#ed-file', { name: 'huge.json', mimeType: 'application/json', buffer: huge });
  await page.waitForFunction(() => document.getElementById('ed-error').textContent.startsWith('huge.json: '));
  assert.equal(await page.textContent('#ed-error'), 'huge.json: 16777217 bytes, longer than the limit of 16 MiB');
  // A valid file is played at once.
  const good = { ...bad, rewards: [{ cell: [2, 2], value: 200 }] };
  await page.setInputFiles('#ed-file', { name: 'good.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(good)) });
  await page.waitForFunction(() => window.casevacApp.scenario?.name === 'bad' && document.getElementById('ed-error').textContent === '');
  assert.equal(await page.inputValue('#scenario'), 'custom');
  await idle(page);
  // An added adversary is a valid one (two cells of the bottom row), played at once; the editor's
  // limits are the core's.
  await page.click('#ed-add');
  await page.waitForFunction(() => document.getElementById('ed-ok').textContent.startsWith('Valid'));
  assert.equal(await page.textContent('#ed-error'), '');
  assert.equal(await page.getAttribute('#ed-size', 'max'), '128');
  await idle(page);
  await page.locator('.editor').screenshot({ path: `${process.env.CASEVAC_TEST_OUTPUT ?? '/tmp'}/editor.png` });
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('replications: ours beside the published figure and the optimum', async () => {
  const page = await openPage(browser.context, server.url);
  await choose(page, { method: 'tabular', profile: 'reference', adversary: 'clockwise', epochs: 1000 });
  await page.fill('#rep-count', '3');
  await page.click('#rep-run');
  await page.waitForFunction(() => !window.casevacApp.busy && document.getElementById('rep-note').textContent.includes('replication 0 is'), null, { timeout: 90000 });
  assert.match(await page.textContent('#rep-successes'), /^\d of 3$/);
  assert.match(await page.textContent('#rep-paper'), /^Table 1: clockwise, of 10:\n# of Successes: 7\n/);
  assert.equal(await page.textContent('#rep-optimum'), '294.000');
  assert.match(await page.textContent('#rep-note'), /replication 0 is: casevac run .* --seed \d+/);
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('side by side: methods step in lockstep against the same adversary', async () => {
  const page = await openPage(browser.context, server.url);
  await choose(page, { method: 'tabular', profile: 'reference', adversary: 'random', epochs: 200, seed: 9 });
  await page.click('#compare-start');
  await page.waitForFunction(() => !document.getElementById('compare-step').disabled, null, { timeout: 60000 });
  for (let i = 0; i < 3; ++i) {
    await page.click('#compare-step');
    await page.waitForFunction((t) => [...document.querySelectorAll('.compare-boards figcaption')]
      .every((c) => c.textContent.includes(`t = ${t}`) || !c.textContent.includes('ongoing')), i + 1);
  }
  const captions = await page.$$eval('.compare-boards figcaption', (c) => c.map((x) => x.textContent));
  const chosen = await page.$$eval('#compare-methods input:checked', (c) => c.length);
  assert.ok(chosen >= 2);
  assert.equal(captions.length, chosen);
  await page.locator('.compare').screenshot({ path: `${process.env.CASEVAC_TEST_OUTPUT ?? '/tmp'}/side-by-side.png` });
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('the main thread stays responsive while 1000 epochs train in the worker', async () => {
  const page = await openPage(browser.context, server.url);
  await choose(page, { scenario: 'paper-9x9', method: 'tabular', profile: 'reference', adversary: 'random', epochs: 1000, seed: 1 });
  await page.evaluate(() => {
    window.frameGaps = { last: performance.now(), longest: 0, frames: 0, running: true };
    const tick = (now) => {
      const g = window.frameGaps;
      g.longest = Math.max(g.longest, now - g.last);
      g.last = now;
      g.frames += 1;
      if (g.running) requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  });
  const started = Date.now();
  await trainToEnd(page);
  const seconds = (Date.now() - started) / 1000;
  const gaps = await page.evaluate(() => { window.frameGaps.running = false; return window.frameGaps; });
  console.log(`# 1000 epochs of 9x9 random tabular: ${seconds.toFixed(1)} s, ${gaps.frames} frames, longest frame gap ${gaps.longest.toFixed(0)} ms`);
  assert.equal((await snapshot(page)).epochsDone, 1000);
  assert.ok(gaps.frames > 10, `only ${gaps.frames} frames`);
  assert.ok(gaps.longest < 500, `the longest frame gap was ${gaps.longest} ms`);
  await screenshot(page, 'tabular-9x9-training');
  assert.deepEqual(page.errors, []);
  await page.close();
});
