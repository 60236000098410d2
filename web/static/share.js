// Files in and out (downloads, uploads), the scenario file the command lines name, the
// `casevac compare` line of the Compare panel, and the paper's published figure for a setting
// (assets/paper-results.json). The share link and the `casevac run` line come from the core
// (the worker's shareHash and commandLine).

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

/// The published figure matching a run: {table, title, text} or null. `run` holds its scenario,
/// method, epochs and observations (numbers; null: not known); `movement` is the adversaries'
/// effective movement in the played scenario.
export function publishedFigure(results, run, movement) {
  if (!results) return null;
  const tables = Object.entries(results.tables).filter(([, t]) =>
    t.method === run.method && t.scenario === run.scenario);
  for (const [number, t] of tables) {
    if (t.column_kind === 'observations') {
      if (movement !== 'random') continue;
      const column = t.columns.indexOf(run.observations);
      if (column < 0) continue;
      return figure(number, t, column, `${t.columns[column]} observations`);
    }
    const column = t.columns.indexOf(movement);
    if (column < 0) continue;
    if (t.blocks) {
      const block = t.blocks[String(run.epochs)];
      if (!block) continue;
      const rows = Object.entries(block).map(([key, values]) => `${t.row_labels[key]}: ${format(values[column])}`);
      return { table: number, title: t.title, text: `${run.epochs} epochs, ${movement}, of ${t.trials} trials:\n${rows.join('\n')}` };
    }
    if (t.observations !== undefined && t.observations !== run.observations) continue;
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

const format = (x) => (x === null || x === undefined ? '-' : String(x));  // the CLI's mark for no value
