// The shareable URL hash, the equivalent `casevac run` command line, and the paper's published
// figure for a setting (assets/paper-results.json).

const base64url = (text) => btoa(String.fromCharCode(...new TextEncoder().encode(text)))
  .replace(/\+/g, '-').replace(/\//g, '_').replace(/=+$/, '');

const moveLetters = 'URDL';

/// The hash of a run: the setting, whether the learner was trained, and the shown game (its
/// length, or the moves of a manual game). The core reads it back (core/casevac/session/share.h,
/// the worker's 'decodeHash'), checking every field; epochs=default and phi=default are empty
/// Epochs and phi fields (the profile's own).
export function encodeHash(setting, run) {
  const fields = {
    scenario: setting.scenario, method: setting.method, profile: setting.profile,
    adversary: setting.adversary, epochs: setting.epochs ?? 'default', k: setting.observations, phi: setting.phi ?? 'default',
    seed: setting.seed,
  };
  if (setting.scenario === 'custom') fields.custom = base64url(setting.customJson);
  if (run.trained) fields.trained = 1;
  if (run.moves?.length) fields.moves = run.moves.map((a) => moveLetters[a]).join('');
  else if (run.t) fields.t = run.t;
  return '#' + new URLSearchParams(fields).toString();
}

/// Offers `text` as a file download named `name`.
export function downloadText(name, text) {
  const link = document.createElement('a');
  link.href = URL.createObjectURL(new Blob([text], { type: 'application/json' }));
  link.download = name;
  link.click();
  URL.revokeObjectURL(link.href);
}

/// An uploaded file's text, or {error} naming the file when it is longer than `limit` bytes (the
/// core's input limit for its kind, from the module): never read whole into memory then.
export async function uploadText(file, limit) {
  if (file.size > limit) {
    return { error: `${file.name}: ${file.size} bytes, longer than the limit of ${limit / 2 ** 20} MiB` };
  }
  return { text: await file.text() };
}

/// `casevac run ...` for the setting (null for a method without a command line); without epochs
/// (an empty field) both train for the profile's own budget.
export function commandLine(setting, entry) {
  if (!entry?.hasCli) return null;
  const file = scenarioFile(setting);
  const parts = ['casevac run', `--scenario ${file}`, `--method ${setting.method}`];
  if (entry.usesProfile) parts.push(`--profile ${setting.profile}`);
  if (setting.adversary !== 'scenario') parts.push(`--adversary ${setting.adversary}`);
  if (entry.learns && setting.epochs !== null) parts.push(`--epochs ${setting.epochs}`);
  if (entry.usesObservations) parts.push(`--observations ${setting.observations}`);
  if (entry.usesObservations && setting.phi !== null) parts.push(`--phi ${setting.phi}`);
  parts.push(`--seed ${setting.seed}`);
  return parts.join(' ');
}

/// The scenario file of a setting as the command lines name it.
export const scenarioFile = (setting) =>
  (setting.scenario === 'custom' ? 'custom.json' : `assets/scenarios/${setting.scenario}.json`);

/// `casevac compare ...` for a comparison of `methods` under `profiles` with `units` units per column.
export function compareCommandLine(setting, methods, profiles, units) {
  const parts = ['casevac compare', `--scenario ${scenarioFile(setting)}`];
  if (setting.adversary !== 'scenario') parts.push(`--adversary ${setting.adversary}`);
  parts.push(`--methods ${methods.join(',')}`, `--profiles ${profiles.join(',')}`, `--games ${units}`,
    `--seed ${setting.seed}`);
  return parts.join(' ');
}

/// The published figure matching a setting: {table, title, text} or null. `movement` is the
/// adversaries' effective movement in the played scenario.
export function publishedFigure(results, setting, movement) {
  if (!results) return null;
  const tables = Object.entries(results.tables).filter(([, t]) =>
    t.method === setting.method && t.scenario === setting.scenario);
  for (const [number, t] of tables) {
    if (t.column_kind === 'observations') {
      if (movement !== 'random') continue;
      const column = t.columns.indexOf(setting.observations);
      if (column < 0) continue;
      return figure(number, t, column, `${t.columns[column]} observations`);
    }
    const column = t.columns.indexOf(movement);
    if (column < 0) continue;
    if (t.blocks) {
      const block = t.blocks[String(setting.epochs)];
      if (!block) continue;
      const rows = Object.entries(block).map(([key, values]) => `${t.row_labels[key]}: ${format(values[column])}`);
      return { table: number, title: t.title, text: `${setting.epochs} epochs, ${movement}, of ${t.trials} trials:\n${rows.join('\n')}` };
    }
    if (t.observations !== undefined && t.observations !== setting.observations) continue;
    return figure(number, t, column, movement);
  }
  return null;
}

function figure(number, t, column, label) {
  const count = t.replications ?? t.trials;
  const rows = Object.entries(t.rows).filter(([key]) => !/seconds|days|hours/.test(key))
    .map(([key, values]) => `${t.row_labels[key]}: ${format(values[column])}`);
  return { table: number, title: t.title, text: `${label}, of ${count}:\n${rows.join('\n')}` };
}

const format = (x) => (x === null || x === undefined ? 'N/A' : String(x));
