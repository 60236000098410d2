// The Compare panel: `casevac compare` for the current scenario, adversary movement and seed,
// run in the worker (comparison.mjs), with a progress line and Cancel; then the table (a row per
// method and profile, the exact optimum's among them) and bar charts of regret and of successful
// units per row, and the equivalent command line.
import { barChart } from './charts.js';
import { runRequest } from './request.mjs';
import { compareCommandLine } from './share.js';

const $ = (id) => document.getElementById(id);

const fixed = (x, d) => (x === null || x === undefined ? '-' : x.toFixed(d));

function checkboxes(box, items, checked) {
  for (const { value, label } of items) {
    const wrap = document.createElement('label');
    const input = document.createElement('input');
    input.type = 'checkbox';
    input.value = value;
    input.checked = checked(value);
    wrap.append(input, ` ${label}`);
    box.append(wrap);
  }
}

const ticked = (box) => [...$(box).querySelectorAll('input:checked')].map((i) => i.value);

export class ComparePanel {
  /// `registry`: the module's (Session.registryJson); `setBusy(flag)`: the page's controls (Run
  /// among them) wait meanwhile.
  constructor(registry, { call, cancel, setBusy }) {
    Object.assign(this, { call, cancel, setBusy });
    this.methods = registry.methods.filter((m) => m.has_cli);
    this.charts = {};
    checkboxes($('cmp-methods'), this.methods.map((m) => ({ value: m.name, label: m.label })), () => true);
    // The profiles in menu order, the first (improved) ticked.
    const profiles = registry.profiles.filter((p) => this.methods.some((m) => m.profiles.includes(p.name)));
    checkboxes($('cmp-profiles'), profiles.map((p) => ({ value: p.name, label: p.name })), (p) => p === profiles[0]?.name);
    $('cmp-run').addEventListener('click', () => this.run());
    $('cmp-cancel').addEventListener('click', () => this.cancel());
  }

  /// The page's setting changed: a comparison for another game or seed is cleared.
  setScenario(json, setting) {
    const key = JSON.stringify([json, setting.adversary, setting.seed]);
    if (key !== this.key) this.clear();
    Object.assign(this, { key, json, setting });
  }

  clear() {
    $('cmp-table').replaceChildren();
    $('cmp-progress').textContent = '';
    $('cmp-command').textContent = '';
    for (const chart of Object.values(this.charts)) chart.destroy();
    this.charts = {};
  }

  /// The columns asked for: each ticked method under each ticked profile it has (one column for a
  /// method without profiles), as `casevac compare --methods --profiles` makes and labels them,
  /// each with its run request: the profile alone, the seed the comparison's root seed.
  columns(profiles) {
    const { scenario, adversary, seed } = this.setting;
    const column = (m, profile, label) => ({ method: m.name, label, request: runRequest(m, { scenario, adversary, profile, seed }) });
    const chosen = this.methods.filter((m) => ticked('cmp-methods').includes(m.name));
    return chosen.flatMap((m) => (m.profiles.length
      ? profiles.filter((p) => m.profiles.includes(p)).map((profile) => column(m, profile, `${m.name} ${profile}`))
      : [column(m, undefined, m.name)]));
  }

  async run() {
    const profiles = ticked('cmp-profiles');
    const columns = this.columns(profiles).map((c) => ({ ...c, units: [], refused: null }));
    const units = Math.max(1, Math.min(100, Number($('cmp-units').value) || 1));
    this.clear();
    if (!columns.length || !profiles.length) {
      $('cmp-progress').textContent = 'Choose at least one method and one profile.';
      return;
    }
    const { setting } = this;
    $('cmp-cancel').hidden = false;
    this.setBusy(true);
    const total = columns.length * units;
    let done = 0;
    const reply = await this.call('compare', {
      json: this.json, columns: columns.map((c) => c.request), units,
    }, (report) => {
      const column = columns[report.column];
      if (report.refused) {
        column.refused = report.refused;
        done += units;
      } else {
        column.units.push({ unit: report.unit, seconds: report.seconds });
        done += 1;
      }
      $('cmp-progress').textContent = `unit ${done} of ${total}: ${column.label}`;
      this.show(columns, report.rows);
    });
    this.setBusy(false);
    $('cmp-cancel').hidden = true;
    $('cmp-progress').textContent = reply.error ? `The comparison stopped: ${reply.error}`
      : reply.cancelled ? `Cancelled after ${done} of ${total} units.`
        : `Done: ${columns.reduce((n, c) => n + c.units.length, 0)} units run.`;
    if (reply.rows) this.show(columns, reply.rows);
    const methods = [...new Set(columns.map((c) => c.method))];
    $('cmp-command').textContent = `${compareCommandLine(setting, methods, profiles, units)}\n# the same units (seconds aside)`;
  }

  /// The table, a row per column (method and profile) and a cell per row of `rows`, the core's
  /// (the rows `casevac compare` prints, computed by the same code, in the worker), and the
  /// charts.
  show(columns, rows) {
    const regret = rows.find((r) => r.label.startsWith('Regret'));
    const table = $('cmp-table');
    table.replaceChildren();
    const tr = table.createTHead().insertRow();
    for (const h of ['Method', ...rows.map((r) => r.label)]) {
      tr.append(Object.assign(document.createElement('th'), { scope: 'col', textContent: h }));
    }
    const body = table.createTBody();
    for (const [c, column] of columns.entries()) {
      const row = body.insertRow();
      row.dataset.method = column.method;
      row.append(Object.assign(document.createElement('th'), { scope: 'row', textContent: column.label }));
      if (column.refused) {
        Object.assign(row.insertCell(), { colSpan: rows.length, className: 'refused', textContent: `not run: ${column.refused}` });
        continue;
      }
      for (const r of rows) {
        const cell = row.insertCell();
        cell.textContent = fixed(r.values[c], r.decimals);
        if (r === regret) cell.classList.add('regret');
      }
    }
    const ran = [...columns.keys()].filter((c) => !columns[c].refused);
    const labels = ran.map((c) => columns[c].label);
    const units = rows[0].values;
    const successes = rows.find((r) => r.label.startsWith('Successful units')).values;
    this.charts.regret = barChart($('cmp-chart-regret'), this.charts.regret, {
      title: regret.label, labels, values: ran.map((c) => regret.values[c]), yLabel: 'regret',
    });
    this.charts.success = barChart($('cmp-chart-success'), this.charts.success, {
      title: 'Successful units', labels, values: ran.map((c) => (units[c] ? successes[c] / units[c] : null)),
      yLabel: 'share of units', range: [0, 1],
    });
  }
}
