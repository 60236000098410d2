// Draws a scenario and a game snapshot on a canvas.
const colours = {
  grid: '#d7dbe2', territory: '#f6d3d0', reward: '#3a9d5d', collected: '#b9dcc5',
  exit: '#e0b43c', start: '#9fb7e6', agent: '#1f5fd1', adversary: '#c62828', trail: '#1f5fd1',
};

export function drawBoard(canvas, scenario, snapshot, trail) {
  const ctx = canvas.getContext('2d');
  const n = scenario.size;
  const cell = canvas.width / n;
  const fill = ([row, col], colour, inset = 0) => {
    ctx.fillStyle = colour;
    ctx.fillRect(col * cell + inset, row * cell + inset, cell - 2 * inset, cell - 2 * inset);
  };
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  for (const adversary of scenario.adversaries) {
    for (const c of adversary.territory.cells) fill(c, colours.territory);
  }
  for (const exit of scenario.exits) fill(exit, colours.exit, cell * 0.08);
  fill(scenario.start, colours.start, cell * 0.3);
  scenario.rewards.forEach((reward, i) => {
    fill(reward.cell, snapshot.collected[i] ? colours.collected : colours.reward, cell * 0.15);
  });
  ctx.strokeStyle = colours.grid;
  ctx.lineWidth = 1;
  for (let i = 0; i <= n; ++i) {
    ctx.beginPath(); ctx.moveTo(i * cell, 0); ctx.lineTo(i * cell, canvas.height); ctx.stroke();
    ctx.beginPath(); ctx.moveTo(0, i * cell); ctx.lineTo(canvas.width, i * cell); ctx.stroke();
  }
  if (trail.length > 1) {
    ctx.strokeStyle = colours.trail;
    ctx.globalAlpha = 0.45;
    ctx.lineWidth = Math.max(2, cell * 0.12);
    ctx.beginPath();
    trail.forEach(([row, col], i) => {
      const x = (col + 0.5) * cell;
      const y = (row + 0.5) * cell;
      if (i === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
    });
    ctx.stroke();
    ctx.globalAlpha = 1;
  }
  const disc = ([row, col], colour) => {
    ctx.fillStyle = colour;
    ctx.beginPath();
    ctx.arc((col + 0.5) * cell, (row + 0.5) * cell, cell * 0.32, 0, 2 * Math.PI);
    ctx.fill();
  };
  for (const adversary of snapshot.adversaries) disc(adversary, colours.adversary);
  disc(snapshot.agent, colours.agent);
}
