// Live charts (uPlot, served from vendor/): return per training episode, the success rate over
// the last episodes, and for the online planner its estimated vs true transition matrices.
const { uPlot } = globalThis;
const kWindow = 50;

function chartWidth(container) {
  return Math.max(240, Math.floor(container.clientWidth || 320));
}

function makePlot(container, title, series, yLabel, range) {
  const options = {
    title, width: chartWidth(container), height: 190,
    scales: { x: { time: false }, y: range ? { range } : {} },
    axes: [{ label: 'epoch' }, { label: yLabel, size: 64 }],
    legend: { live: false },
    series: [{ label: 'epoch' }, ...series],
  };
  return new uPlot(options, [[], ...series.map(() => [])], container);
}

export class TrainingCharts {
  constructor(returnsBox, successBox) {
    this.returns = makePlot(returnsBox, 'Return per training epoch', [
      { label: 'return', stroke: 'rgba(31, 95, 209, 0.35)', width: 1, points: { show: false } },
      { label: `mean of last ${kWindow}`, stroke: '#1f5fd1', width: 2 },
    ], 'return');
    this.success = makePlot(successBox, 'Success rate and exploration', [
      { label: `success rate (last ${kWindow})`, stroke: '#2e8b57', width: 2 },
      { label: 'epsilon', stroke: '#e3b23c', width: 2, dash: [6, 4] },
    ], 'fraction', [0, 1]);
    this.boxes = [returnsBox, successBox];
    this.clear();
    new ResizeObserver(() => this.resize()).observe(returnsBox);
  }

  clear() {
    this.data = { epoch: [], score: [], mean: [], success: [], epsilon: [], wins: [] };
    this.redraw();
  }

  /// Appends a training slice as the worker's train() reports it ({episodes: [...]}).
  append(slice) {
    const d = this.data;
    for (const episode of slice.episodes) {
      d.epoch.push(episode.epoch + 1);
      d.score.push(episode.score);
      d.wins.push(episode.status === 'success' ? 1 : 0);
      d.epsilon.push(episode.epsilon);
      const from = Math.max(0, d.score.length - kWindow);
      const last = d.score.slice(from);
      d.mean.push(last.reduce((a, b) => a + b, 0) / last.length);
      d.success.push(d.wins.slice(from).reduce((a, b) => a + b, 0) / last.length);
    }
  }

  redraw() {
    const d = this.data;
    this.returns.setData([d.epoch, d.score, d.mean]);
    this.success.setData([d.epoch, d.success, d.epsilon]);
  }

  resize() {
    for (const [plot, box] of [[this.returns, this.boxes[0]], [this.success, this.boxes[1]]]) {
      plot.setSize({ width: chartWidth(box), height: 190 });
    }
  }
}

/// Estimated (left) and true (right) transition matrices of each adversary, as heat maps.
export function drawTransitions(canvas, transitions) {
  const ctx = canvas.getContext('2d');
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  if (!transitions?.length) return;
  const view = transitions[0];
  const n = view.territory.length;
  const gap = 16;
  const side = Math.min((canvas.width - gap) / 2, canvas.height - 20);
  const cell = side / n;
  [['estimated', view.estimated], ['true', view.truth]].forEach(([label, rows], m) => {
    const x0 = m * (side + gap);
    ctx.fillStyle = '#1d2430';
    ctx.font = '12px system-ui, sans-serif';
    // Each caption fits over its own map (fillText's maxWidth narrows it rather than overrun).
    ctx.fillText(m === 0 ? `${label} from ${view.observations} observed moves` : label, x0, 12, side);
    rows.forEach((row, r) => row.forEach((p, c) => {
      ctx.fillStyle = p === null ? '#999' : `rgba(198, 40, 40, ${p.toFixed(3)})`;
      ctx.fillRect(x0 + c * cell, 18 + r * cell, cell - 1, cell - 1);
    }));
  });
}

/// A bar chart of one value per labelled bar (the Compare panel's regret and successful units);
/// null values leave their bar out. Replaces the chart `previous` held in `container`.
export function barChart(container, previous, { title, labels, values, yLabel, range }) {
  previous?.destroy();
  const bars = uPlot.paths.bars({ size: [0.6, 80] });
  const options = {
    title, width: chartWidth(container), height: 220,
    scales: { x: { time: false, range: [-0.5, labels.length - 0.5] }, y: range ? { range } : {} },
    axes: [
      { splits: () => labels.map((_, i) => i), values: (u, splits) => splits.map((i) => labels[i] ?? ''), size: 48 },
      { label: yLabel, size: 64 },
    ],
    legend: { show: false },
    cursor: { show: false },
    series: [{}, { label: yLabel, fill: 'rgba(31, 95, 209, 0.55)', stroke: '#1f5fd1', paths: bars, points: { show: false } }],
  };
  return new uPlot(options, [labels.map((_, i) => i), values], container);
}
