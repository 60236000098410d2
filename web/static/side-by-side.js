// Side-by-side mode: two to four methods on the same scenario and seed, each in its own worker
// Session, stepping in lockstep (one worker command steps them all) against the same adversary
// draws. Learners train first.
import { runRequest } from './request.mjs';

const $ = (id) => document.getElementById(id);

export class SideBySide {
  /// `methods`: the registry's (Session.registryJson).
  constructor(methods, { call, drawBoard }) {
    Object.assign(this, { call, drawBoard });
    this.methods = methods.filter((m) => m.name !== 'manual');
    this.views = [];
    this.playing = false;
    const box = $('compare-methods');
    for (const m of this.methods) {
      const label = document.createElement('label');
      const input = document.createElement('input');
      input.type = 'checkbox';
      input.value = m.name;
      input.checked = true;
      label.append(input, ` ${m.label}`);
      box.append(label);
    }
    $('compare-start').addEventListener('click', () => this.prepare());
    $('compare-step').addEventListener('click', () => { this.playing = false; this.step(); });
    $('compare-play').addEventListener('click', () => this.togglePlay());
  }

  /// The main view's setting changed: the boards are stale until prepared again.
  setScenario(json, setting) {
    this.json = json;
    this.setting = setting;
    this.playing = false;
    $('compare-play').disabled = true;
    $('compare-step').disabled = true;
    $('compare-play').textContent = 'Play all';
    for (const v of this.views) v.caption.textContent = `${v.label}: press Prepare for the new setting`;
  }

  selected() {
    return [...$('compare-methods').querySelectorAll('input:checked')].map((i) => this.methods.find((m) => m.name === i.value));
  }

  async prepare() {
    const chosen = this.selected();
    if (chosen.length < 2 || chosen.length > 4) {
      $('compare-boards').textContent = 'Choose two to four methods.';
      return;
    }
    this.playing = false;
    for (const v of this.views) await this.call('dispose', { view: v.view });
    $('compare-boards').replaceChildren();
    this.views = chosen.map((m, i) => {
      const figure = document.createElement('figure');
      const canvas = document.createElement('canvas');
      canvas.setAttribute('role', 'img');
      canvas.setAttribute('aria-label', `${m.label} board`);
      const caption = document.createElement('figcaption');
      figure.append(canvas, caption);
      $('compare-boards').append(figure);
      return { view: `side-${i}`, method: m, label: m.label, canvas, caption, trail: [] };
    });
    $('compare-start').disabled = true;
    for (const v of this.views) {
      v.caption.textContent = `${v.label}: preparing...`;
      const request = runRequest(v.method, this.setting);
      const reply = await this.call('configure', { view: v.view, request, json: this.json });
      if (reply.error) { v.caption.textContent = `${v.label}: ${reply.error}`; continue; }
      v.scenario = reply.scenario;
      if (v.method.learns) {
        await this.call('train', { view: v.view }, ({ slice }) => {
          v.caption.textContent = `${v.label}: training ${slice.epochsDone}/${slice.epochs}`;
        });
        await this.call('newGame', { view: v.view });
      }
      v.snapshot = (await this.call('snapshot', { view: v.view })).snapshot;
      v.trail = [v.snapshot.agent];
      this.draw(v);
    }
    $('compare-start').disabled = false;
    $('compare-play').disabled = false;
    $('compare-step').disabled = false;
  }

  draw(v) {
    if (!v.scenario) return;
    this.drawBoard(v.canvas, { scenario: v.scenario, snapshot: v.snapshot, trail: v.trail, show: { trail: true } });
    v.caption.textContent = `${v.label}: t = ${v.snapshot.t}, score = ${v.snapshot.score}, ${v.snapshot.status}`;
  }

  /// One lockstep tick; false once every game is over.
  async step() {
    const ready = this.views.filter((v) => v.scenario);
    const { snapshots } = await this.call('stepAll', { views: ready.map((v) => v.view) });
    snapshots.forEach((snapshot, i) => {
      const v = ready[i];
      if (snapshot.t !== v.snapshot.t) v.trail.push(snapshot.agent);
      v.snapshot = snapshot;
      this.draw(v);
    });
    return snapshots.some((s) => s.status === 'ongoing');
  }

  async togglePlay() {
    if (this.playing) { this.playing = false; return; }
    this.playing = true;
    $('compare-play').textContent = 'Pause all';
    while (this.playing && (await this.step())) {
      await new Promise((resolve) => setTimeout(resolve, 1000 / Number($('speed').value)));
    }
    this.playing = false;
    $('compare-play').textContent = 'Play all';
  }
}
