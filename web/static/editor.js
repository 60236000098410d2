// The scenario editor: click cells to place casualties, exits, the start, patrol cells and an
// adversary's start. Every edit is checked by the core validator (in the worker); a valid
// scenario is played at once. Download the JSON, or load a scenario file.
import { downloadText, uploadText } from './share.js';

const $ = (id) => document.getElementById(id);
const same = (a, b) => a[0] === b[0] && a[1] === b[1];
const without = (cells, cell) => cells.filter((c) => !same(c, cell));
const has = (cells, cell) => cells.some((c) => same(c, cell));

function defaultDraft() {
  const ring = [[2, 2], [2, 3], [2, 4], [3, 4], [4, 4], [4, 3], [4, 2], [3, 2]];
  return {
    name: 'custom', size: 7, start: [0, 0], exits: [[6, 6]],
    rewards: [{ cell: [3, 3], value: 200 }],
    adversaries: [{ start: [2, 2], territory: { cells: ring }, movement: 'random' }],
  };
}

export class Editor {
  constructor({ call, drawBoard, current, use, limits }) {
    Object.assign(this, { call, drawBoard, current, use, limits });
    this.draft = defaultDraft();
    this.selected = 0;
    this.timer = null;
    $('ed-board').addEventListener('click', (e) => this.click(e));
    $('ed-open').addEventListener('click', () => this.open());
    $('ed-add').addEventListener('click', () => this.addAdversary());
    $('ed-remove').addEventListener('click', () => this.removeAdversary());
    $('ed-download').addEventListener('click', () => this.download());
    $('ed-file').addEventListener('change', (e) => this.loadFile(e.target.files[0]));
    $('ed-adversary').addEventListener('change', () => {
      this.selected = Number($('ed-adversary').value);
      this.syncForm();
    });
    $('ed-movement').addEventListener('change', () => {
      const a = this.draft.adversaries[this.selected];
      if (a) a.movement = $('ed-movement').value;
      this.changed();
    });
    $('ed-name').addEventListener('change', () => { this.draft.name = $('ed-name').value || 'custom'; this.changed(); });
    $('ed-size').addEventListener('change', () => this.resize(Number($('ed-size').value)));
    $('ed-cap').addEventListener('change', () => {
      const cap = $('ed-cap').value.trim();
      if (cap === '') delete this.draft.step_cap; else this.draft.step_cap = Number(cap);
      this.changed();
    });
    $('ed-size').min = String(limits.minSize);
    $('ed-size').max = String(limits.maxSize);
    this.syncForm();
    this.render();
  }

  /// Copies the scenario in play into the editor.
  open() {
    const scenario = this.current();
    if (!scenario) return;
    this.draft = JSON.parse(JSON.stringify(scenario));
    this.selected = 0;
    this.syncForm();
    this.render();
    $('ed-error').textContent = '';
    $('ed-ok').textContent = `Editing '${this.draft.name}'.`;
  }

  syncForm() {
    $('ed-name').value = this.draft.name;
    $('ed-size').value = this.draft.size;
    $('ed-cap').value = this.draft.step_cap ?? '';
    const select = $('ed-adversary');
    select.replaceChildren(...this.draft.adversaries.map((_, k) => new Option(`adversary ${k + 1}`, String(k))));
    select.disabled = this.draft.adversaries.length === 0;
    if (this.selected >= this.draft.adversaries.length) this.selected = Math.max(0, this.draft.adversaries.length - 1);
    select.value = String(this.selected);
    $('ed-movement').value = this.draft.adversaries[this.selected]?.movement ?? 'random';
    $('ed-remove').disabled = this.draft.adversaries.length === 0;
    $('ed-add').disabled = this.draft.adversaries.length >= this.limits.maxAdversaries;
  }

  click(event) {
    const n = this.draft.size;
    const rect = $('ed-board').getBoundingClientRect();
    const cell = [Math.floor(((event.clientY - rect.top) / rect.height) * n),
      Math.floor(((event.clientX - rect.left) / rect.width) * n)];
    if (cell[0] < 0 || cell[0] >= n || cell[1] < 0 || cell[1] >= n) return;
    const d = this.draft;
    const adversary = d.adversaries[this.selected];
    switch ($('ed-tool').value) {
      case 'reward':
        d.rewards = d.rewards.some((r) => same(r.cell, cell))
          ? d.rewards.filter((r) => !same(r.cell, cell)) : [...d.rewards, { cell, value: 200 }];
        break;
      case 'exit': d.exits = has(d.exits, cell) ? without(d.exits, cell) : [...d.exits, cell]; break;
      case 'start': d.start = cell; break;
      case 'patrol':
        if (!adversary) return;
        adversary.territory.cells = has(adversary.territory.cells, cell)
          ? without(adversary.territory.cells, cell) : [...adversary.territory.cells, cell];
        break;
      case 'adversary': if (adversary) adversary.start = cell; break;
      default:
        d.rewards = d.rewards.filter((r) => !same(r.cell, cell));
        d.exits = without(d.exits, cell);
        for (const a of d.adversaries) a.territory.cells = without(a.territory.cells, cell);
    }
    this.changed();
  }

  /// A new adversary patrolling two cells of the bottom row (a territory needs two at least).
  addAdversary() {
    const n = this.draft.size;
    this.draft.adversaries.push({ start: [n - 1, 0], territory: { cells: [[n - 1, 0], [n - 1, 1]] }, movement: 'random' });
    this.selected = this.draft.adversaries.length - 1;
    this.syncForm();
    this.changed();
  }

  removeAdversary() {
    this.draft.adversaries.splice(this.selected, 1);
    this.syncForm();
    this.changed();
  }

  resize(size) {
    if (!(size >= this.limits.minSize && size <= this.limits.maxSize)) return;
    const inside = ([r, c]) => r < size && c < size;
    const d = this.draft;
    d.size = size;
    d.exits = d.exits.filter(inside);
    d.rewards = d.rewards.filter((r) => inside(r.cell));
    for (const a of d.adversaries) a.territory.cells = a.territory.cells.filter(inside);
    this.changed();
  }

  json() { return JSON.stringify(this.draft, null, 2); }

  changed() {
    this.render();
    clearTimeout(this.timer);
    this.timer = setTimeout(() => this.check(), 200);
  }

  async check() {
    const json = this.json();
    const { error } = await this.call('validate', { json });
    $('ed-error').textContent = error ?? '';
    $('ed-ok').textContent = '';
    if (error) return;
    if (await this.use(json)) $('ed-ok').textContent = `Valid: now playing '${this.draft.name}'.`;
  }

  render() {
    const d = this.draft;
    const snapshot = { agent: d.start, adversaries: d.adversaries.map((a) => a.start), collected: d.rewards.map(() => false) };
    this.drawBoard($('ed-board'), { scenario: d, snapshot, show: {} });
  }

  download() {
    downloadText(`${this.draft.name || 'custom'}.json`, this.json() + '\n');
  }

  async loadFile(file) {
    if (!file) return;
    const { text, error } = await uploadText(file, this.limits.scenarioBytes);
    $('ed-file').value = '';
    if (error) {
      $('ed-error').textContent = error;
      return;
    }
    const reply = await this.call('normalize', { json: text });
    $('ed-ok').textContent = '';
    if (reply.error) {
      $('ed-error').textContent = `${file.name}: ${reply.error}`;
      return;
    }
    $('ed-error').textContent = '';
    this.draft = JSON.parse(reply.json);
    this.selected = 0;
    this.syncForm();
    this.render();
    if (await this.use(reply.json)) $('ed-ok').textContent = `Loaded ${file.name}: now playing '${this.draft.name}'.`;
  }
}
