// Draws a scenario, a game snapshot and the overlays on a canvas (device-pixel sharp).
export const colours = {
  // One tint per adversary's territory (the i-th adversary's is territories[i % 5]).
  background: '#ffffff', grid: '#d5dae1', territories: ['#f7d9d6', '#e4dcf3', '#fbe5c8', '#d4ece8', '#eceecd'],
  reward: '#2e8b57',
  collected: '#bfe0cc', exit: '#e3b23c', start: '#a9c2ee', agent: '#1f5fd1', adversary: '#c62828',
  trail: '#1f5fd1', arrow: '#27303d', plan: '#7b2cbf', forecast: '198, 40, 40', visits: '31, 95, 209',
};

const arrowAngles = [-Math.PI / 2, 0, Math.PI / 2, Math.PI];  // up, right, down, left

/// The canvas's backing store follows its CSS size and the device pixel ratio.
function fitCanvas(canvas) {
  const ratio = window.devicePixelRatio || 1;
  const size = Math.max(1, Math.round(canvas.clientWidth * ratio));
  if (canvas.width !== size || canvas.height !== size) {
    canvas.width = size;
    canvas.height = size;
  }
  return size;
}

/// The grid cell [row, col] under a mouse event, or null.
// The times at which a planned path is on each of its cells, in path order: [[cell, [t...]]...].
function plannedTimes(path) {
  const byCell = new Map();
  for (const step of path) {
    const key = step.cell.join(',');
    if (!byCell.has(key)) byCell.set(key, [step.cell, []]);
    byCell.get(key)[1].push(step.t);
  }
  return [...byCell.values()];
}

export function cellAt(canvas, n, event) {
  const rect = canvas.getBoundingClientRect();
  const col = Math.floor(((event.clientX - rect.left) / rect.width) * n);
  const row = Math.floor(((event.clientY - rect.top) / rect.height) * n);
  return row >= 0 && row < n && col >= 0 && col < n ? [row, col] : null;
}

// Blue (low) to teal to amber (high), for action values.
function valueColour(x) {
  const stops = [[68, 1, 84], [33, 145, 140], [253, 231, 37]];
  const f = Math.min(1, Math.max(0, x)) * (stops.length - 1);
  const i = Math.min(stops.length - 2, Math.floor(f));
  const u = f - i;
  const mix = stops[i].map((c, k) => Math.round(c + u * (stops[i + 1][k] - c)));
  return `rgba(${mix.join(',')}, 0.55)`;
}

/// view: {scenario, snapshot, trail, overlays: {forecast, forecastStep, actionValues, visits,
/// plannedPath}, show: {forecast, values, visits, plan, trail}}.
export function drawBoard(canvas, view) {
  const { scenario, snapshot } = view;
  const show = view.show ?? {};
  const overlays = view.overlays ?? {};
  const side = fitCanvas(canvas);
  const ctx = canvas.getContext('2d');
  const n = scenario.size;
  const cell = side / n;
  const index = ([row, col]) => row * n + col;
  const centre = ([row, col]) => [(col + 0.5) * cell, (row + 0.5) * cell];
  const fill = ([row, col], colour, inset = 0) => {
    ctx.fillStyle = colour;
    ctx.fillRect(col * cell + inset, row * cell + inset, cell - 2 * inset, cell - 2 * inset);
  };
  const forEachCell = (visit) => {
    for (let row = 0; row < n; ++row) for (let col = 0; col < n; ++col) visit([row, col], row * n + col);
  };

  ctx.fillStyle = colours.background;
  ctx.fillRect(0, 0, side, side);
  scenario.adversaries.forEach((adversary, i) => {
    const tint = colours.territories[i % colours.territories.length];
    for (const c of adversary.territory.cells) fill(c, tint);
  });
  if (show.visits && overlays.visits?.length) {
    const top = Math.max(...overlays.visits);
    forEachCell((c, i) => {
      if (overlays.visits[i] > 0) {
        fill(c, `rgba(${colours.visits}, ${(0.06 + 0.64 * Math.sqrt(overlays.visits[i] / top)).toFixed(3)})`);
      }
    });
  }
  const values = show.values ? overlays.actionValues : null;
  if (values) {
    const best = values.values.map((q) => Math.max(...q.filter((x) => x !== null)));
    // Colour by rank between the 10th percentile and the top, so that a few capture-heavy
    // cells do not wash out the rest.
    const finite = best.filter(Number.isFinite).sort((a, b) => a - b);
    const lo = finite[Math.floor(0.1 * (finite.length - 1))];
    const hi = finite[finite.length - 1];
    forEachCell((c, i) => {
      if (Number.isFinite(best[i])) fill(c, valueColour(hi > lo ? (best[i] - lo) / (hi - lo) : 0.5));
    });
  }
  const exits = new Set(scenario.exits.map(index));
  for (const exit of scenario.exits) fill(exit, colours.exit, cell * 0.08);
  fill(scenario.start, colours.start, cell * 0.3);
  scenario.rewards.forEach((reward, i) => {
    fill(reward.cell, snapshot.collected[i] ? colours.collected : colours.reward, cell * 0.15);
  });
  ctx.strokeStyle = colours.grid;
  ctx.lineWidth = Math.max(1, side / 600);
  for (let i = 0; i <= n; ++i) {
    ctx.beginPath(); ctx.moveTo(i * cell, 0); ctx.lineTo(i * cell, side); ctx.stroke();
    ctx.beginPath(); ctx.moveTo(0, i * cell); ctx.lineTo(side, i * cell); ctx.stroke();
  }

  // The adversary cloud p_i^t: t = 0 is where the adversaries are now.
  if (show.forecast && overlays.forecast) {
    const t = view.forecastStep ?? 1;
    const p = t === 0 ? null : overlays.forecast[t - 1];
    const probability = new Array(n * n).fill(0);
    if (p) p.forEach((x, i) => { probability[i] = x; });
    else for (const a of snapshot.adversaries) probability[index(a)] += 1;
    ctx.textAlign = 'center';
    ctx.textBaseline = 'middle';
    ctx.font = `${Math.round(cell * 0.24)}px system-ui, sans-serif`;
    forEachCell((c, i) => {
      if (probability[i] <= 1e-9) return;
      fill(c, `rgba(${colours.forecast}, ${(0.15 + 0.55 * Math.min(1, probability[i])).toFixed(3)})`, cell * 0.04);
      if (cell > 34) {
        ctx.fillStyle = '#5a0c0c';
        const [x, y] = centre(c);
        ctx.fillText(`${Math.round(100 * probability[i])}%`, x, y + cell * 0.32);
      }
    });
  }

  if (show.trail && view.trail?.length > 1) {
    ctx.strokeStyle = colours.trail;
    ctx.globalAlpha = 0.45;
    ctx.lineWidth = Math.max(2, cell * 0.12);
    ctx.lineJoin = 'round';
    ctx.beginPath();
    view.trail.forEach((c, i) => {
      const [x, y] = centre(c);
      if (i === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
    });
    ctx.stroke();
    ctx.globalAlpha = 1;
  }

  if (values) {
    ctx.fillStyle = colours.arrow;
    forEachCell((c, i) => {
      if (exits.has(i) && snapshot.collected.every(Boolean)) return;
      const [x, y] = centre(c);
      const angle = arrowAngles[values.greedy[i]];
      const r = cell * 0.26;
      ctx.save();
      ctx.translate(x, y);
      ctx.rotate(angle);
      ctx.beginPath();
      ctx.moveTo(r, 0);
      ctx.lineTo(-r * 0.5, r * 0.55);
      ctx.lineTo(-r * 0.5, -r * 0.55);
      ctx.closePath();
      ctx.globalAlpha = 0.7;
      ctx.fill();
      ctx.restore();
    });
    ctx.globalAlpha = 1;
  }

  if (show.plan && overlays.plannedPath?.length) {
    ctx.strokeStyle = colours.plan;
    ctx.setLineDash([cell * 0.15, cell * 0.1]);
    ctx.lineWidth = Math.max(2, cell * 0.06);
    ctx.beginPath();
    overlays.plannedPath.forEach((step, i) => {
      const [x, y] = centre(step.cell);
      if (i === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
    });
    ctx.stroke();
    ctx.setLineDash([]);
    ctx.font = `bold ${Math.round(cell * 0.26)}px system-ui, sans-serif`;
    ctx.textAlign = 'left';
    ctx.textBaseline = 'top';
    ctx.fillStyle = colours.plan;
    for (const [[row, col], times] of plannedTimes(overlays.plannedPath)) {
      // A revisited cell (waiting by stepping back and forth) stacks its times, three at most.
      const lines = times.length > 3 ? [...times.slice(0, 2).map((t) => `t${t}`), '…'] : times.map((t) => `t${t}`);
      lines.forEach((text, k) => ctx.fillText(text, col * cell + cell * 0.06, row * cell + cell * (0.04 + 0.27 * k)));
    }
  }

  const disc = (c, colour, radius, label) => {
    const [x, y] = centre(c);
    ctx.fillStyle = colour;
    ctx.beginPath();
    ctx.arc(x, y, cell * radius, 0, 2 * Math.PI);
    ctx.fill();
    ctx.strokeStyle = '#ffffff';
    ctx.lineWidth = Math.max(1.5, cell * 0.04);
    ctx.stroke();
    if (label && cell > 22) {
      ctx.fillStyle = '#ffffff';
      ctx.font = `bold ${Math.round(cell * 0.28)}px system-ui, sans-serif`;
      ctx.textAlign = 'center';
      ctx.textBaseline = 'middle';
      ctx.fillText(label, x, y);
    }
  };
  snapshot.adversaries.forEach((a, k) => disc(a, colours.adversary, 0.3, snapshot.adversaries.length > 1 ? String(k + 1) : ''));
  disc(snapshot.agent, colours.agent, 0.34, '');
}
