// The page: a small state machine (loading → ready ⇄ running ⇄ paused → finished) driving one
// wasm Session per planner, and one draw function per canvas layer.
import init, { Session } from './pkg/lsp_gnn.js';

const PLANNERS = [
  { id: 'known', title: 'Known (full map)' },
  { id: 'optimistic', title: 'Optimistic (non-learned)' },
  { id: 'lsp-local', title: 'LSP-Local (learned, local)' },
  { id: 'lsp-gnn', title: 'LSP-GNN (learned, graph)' },
  { id: 'lsp-oracle', title: 'LSP, oracle predictions' },
];
// Cell codes → RGB, as src/render.rs: unknown, wall, hallway, room, red, blue.
const PALETTE = [[24, 24, 30], [60, 60, 70], [236, 236, 228], [214, 200, 160], [226, 92, 80], [82, 128, 226]];
const faint = (rgb) => rgb.map((c) => Math.round((c + 2 * 150) / 3));
let SCALE = 4; // canvas pixels per cell for vector overlays (2 on large university floors)

const $ = (id) => document.getElementById(id);
const ui = {
  env: $('env'), seed: $('seed'), random: $('random'), play: $('play'), step: $('step'), reset: $('reset'),
  speed: $('speed'), speedValue: $('speed-value'), showTruth: $('show-truth'), showPlan: $('show-plan'),
  showSubgoals: $('show-subgoals'), showGraph: $('show-graph'),
  message: $('message'), panels: $('panels'),
};

const app = { state: 'loading', panels: [], lastTime: 0, pending: 0 };

function setState(state) {
  app.state = state;
  document.body.dataset.state = state;
  ui.play.textContent = state === 'running' ? '⏸ Pause' : '▶ Play';
  ui.play.disabled = state === 'finished' || state === 'loading';
  ui.step.disabled = state === 'finished' || state === 'loading' || state === 'running';
}

function showError(error) {
  ui.message.textContent = error instanceof Error ? error.message : String(error);
}

function buildPanels() {
  ui.panels.replaceChildren();
  app.panels = PLANNERS.map((planner) => {
    const section = document.createElement('section');
    section.className = 'panel';
    section.dataset.planner = planner.id;
    section.innerHTML = `<h2><span>${planner.title}</span><span class="status"></span></h2>
      <canvas></canvas>
      <div class="stats"><span>steps <b class="steps">0</b></span>
      <span>cost <b class="cost">0.0</b> cells (<b class="cost-m">0.0</b> m)</span>
      <span class="relative"></span></div>`;
    ui.panels.append(section);
    const panel = {
      planner, section, session: null, canvas: section.querySelector('canvas'),
      grid: document.createElement('canvas'), image: null,
      status: section.querySelector('.status'), steps: section.querySelector('.steps'),
      cost: section.querySelector('.cost'), costM: section.querySelector('.cost-m'),
      relative: section.querySelector('.relative'),
    };
    attachHover(panel);
    return panel;
  });
}

// Hovering a subgoal shows its properties.
function attachHover(panel) {
  panel.canvas.addEventListener('mousemove', (event) => {
    const rect = panel.canvas.getBoundingClientRect();
    const x = ((event.clientX - rect.left) / rect.width) * panel.canvas.width / SCALE;
    const y = ((event.clientY - rect.top) / rect.height) * panel.canvas.height / SCALE;
    const near = (panel.lastSubgoals ?? []).find((s) => Math.hypot(s.x - x, s.y - y) < 3);
    panel.canvas.title = near
      ? `subgoal ${near.id}: ps ${near.ps.toFixed(2)}, rs ${near.rs.toFixed(1)}, re ${near.re.toFixed(1)} cells` +
        (near.order === null ? ' (not searched)' : `, visiting order ${near.order}`)
      : '';
  });
}

function reset() {
  ui.message.textContent = '';
  for (const panel of app.panels) panel.session?.free();
  const env = ui.env.value;
  const seed = Number(ui.seed.value);
  const errors = [];
  for (const panel of app.panels) {
    panel.session = null;
    panel.section.dataset.status = 'unavailable';
    try {
      panel.session = new Session(env, seed, panel.planner.id, undefined);
    } catch (error) {
      // One planner that cannot run here (e.g. no trained model yet) leaves the others running.
      errors.push(error);
      panel.status.className = 'status status-failed';
      panel.status.textContent = 'unavailable';
      panel.relative.textContent = error.message;
      panel.canvas.width = 0;
      continue;
    }
    const { width, height } = panel.session;
    SCALE = width * height > 150000 ? 2 : 4;
    panel.grid.width = width;
    panel.grid.height = height;
    panel.image = new ImageData(width, height);
    panel.truth = panel.session.trueMap();
    panel.canvas.width = width * SCALE;
    panel.canvas.height = height * SCALE;
  }
  const running = app.panels.filter((p) => p.session);
  if (running.length === 0) {
    showError(errors[0]);
    setState('loading');
  } else {
    setState('ready');
  }
  render();
}

// Layer 1+2: the true map (faint) under the robot's partial map.
function drawMap(panel) {
  const partial = panel.session.partialMap();
  const data = panel.image.data;
  const showTruth = ui.showTruth.checked;
  for (let i = 0; i < partial.length; i++) {
    const code = partial[i];
    const rgb = code !== 0 ? PALETTE[code] : showTruth ? faint(PALETTE[panel.truth[i]]) : PALETTE[0];
    data[4 * i] = rgb[0]; data[4 * i + 1] = rgb[1]; data[4 * i + 2] = rgb[2]; data[4 * i + 3] = 255;
  }
  panel.grid.getContext('2d').putImageData(panel.image, 0, 0);
  const ctx = panel.canvas.getContext('2d');
  ctx.imageSmoothingEnabled = false;
  ctx.drawImage(panel.grid, 0, 0, panel.canvas.width, panel.canvas.height);
}

function polyline(ctx, flat, colour, width) {
  if (flat.length < 4) return;
  ctx.strokeStyle = colour; ctx.lineWidth = width; ctx.lineJoin = 'round';
  ctx.beginPath();
  ctx.moveTo(flat[0] * SCALE, flat[1] * SCALE);
  for (let i = 2; i < flat.length; i += 2) ctx.lineTo(flat[i] * SCALE, flat[i + 1] * SCALE);
  ctx.stroke();
}

function disc(ctx, p, radius, colour) {
  ctx.fillStyle = colour;
  ctx.beginPath(); ctx.arc(p.x * SCALE, p.y * SCALE, radius, 0, 2 * Math.PI); ctx.fill();
}

// ps in [0, 1] → red (0) … green (1).
const psColour = (ps) => `rgb(${Math.round(220 * (1 - ps))}, ${Math.round(60 + 140 * ps)}, 60)`;

// Layer: subgoals, coloured by ps; the current target ringed.
function drawSubgoals(ctx, panel) {
  panel.lastSubgoals = panel.session.subgoals();
  for (const s of panel.lastSubgoals) {
    disc(ctx, s, 5, psColour(s.ps));
    if (s.order === 0) {
      ctx.strokeStyle = '#111'; ctx.lineWidth = 2;
      ctx.beginPath(); ctx.arc(s.x * SCALE, s.y * SCALE, 9, 0, 2 * Math.PI); ctx.stroke();
    }
  }
}

// Layer: the skeleton graph the GNN reads (goal edges left out).
function drawGraph(ctx, panel) {
  const graph = panel.session.graph();
  panel.lastGraph = graph;
  const goal = graph.nodes.length - 1;
  ctx.strokeStyle = 'rgba(40, 40, 60, 0.7)'; ctx.lineWidth = 1.5;
  for (const [a, b] of graph.edges) {
    if (a === goal || b === goal) continue;
    ctx.beginPath();
    ctx.moveTo(graph.nodes[a].x * SCALE, graph.nodes[a].y * SCALE);
    ctx.lineTo(graph.nodes[b].x * SCALE, graph.nodes[b].y * SCALE);
    ctx.stroke();
  }
  for (const n of graph.nodes) {
    if (n.kind === 'structural') disc(ctx, n, 3.5, '#222');
    else if (n.kind === 'subgoal') disc(ctx, n, 3.5, '#f58c00');
  }
}

// Layers: graph, planned route, subgoals, trajectory, robot and goal.
function drawOverlay(panel) {
  const ctx = panel.canvas.getContext('2d');
  if (ui.showGraph.checked && panel.planner.id.startsWith('lsp')) drawGraph(ctx, panel);
  if (ui.showSubgoals.checked) drawSubgoals(ctx, panel);
  if (ui.showPlan.checked) {
    ctx.setLineDash([6, 5]);
    polyline(ctx, panel.session.plannedPath(), '#d07a00', 2);
    ctx.setLineDash([]);
  }
  polyline(ctx, panel.session.trajectory(), '#148c3c', 3);
  disc(ctx, panel.session.goal(), 7, '#c828c8');
  const robot = panel.session.robot();
  disc(ctx, robot, 6, '#0b5d2a');
  ctx.strokeStyle = '#fff'; ctx.lineWidth = 2;
  ctx.beginPath();
  ctx.moveTo(robot.x * SCALE, robot.y * SCALE);
  ctx.lineTo((robot.x + 2.5 * Math.cos(robot.heading)) * SCALE, (robot.y + 2.5 * Math.sin(robot.heading)) * SCALE);
  ctx.stroke();
}

function drawStats(panel, knownCost) {
  const s = panel.session.stats();
  panel.steps.textContent = s.steps;
  panel.cost.textContent = s.costCells.toFixed(1);
  panel.costM.textContent = s.costM.toFixed(1);
  const status = s.success ? 'succeeded' : s.done ? 'failed' : 'running';
  panel.status.className = `status status-${status}`;
  panel.status.textContent = s.success ? 'reached the goal' : s.done ? 'failed' : 'driving';
  panel.status.title = s.failure ?? '';
  panel.section.dataset.status = status;
  panel.relative.textContent = s.done && knownCost > 0 ? `${(s.costCells / knownCost).toFixed(2)}× Known` : '';
  return s;
}

function render() {
  const known = app.panels.find((p) => p.planner.id === 'known')?.session?.stats();
  const knownCost = known?.done ? known.costCells : 0;
  for (const panel of app.panels) {
    if (!panel.session) continue;
    drawMap(panel);
    drawOverlay(panel);
    drawStats(panel, knownCost);
  }
}

function stepAll() {
  let allDone = true;
  if (!app.panels.some((p) => p.session)) return true;
  for (const panel of app.panels) {
    if (!panel.session) continue;
    allDone = panel.session.step() && allDone;
  }
  return allDone;
}

function frame(time) {
  if (app.state !== 'running') return;
  const elapsed = Math.min(250, time - (app.lastTime || time));
  app.lastTime = time;
  app.pending += (elapsed / 1000) * Number(ui.speed.value);
  let done = false;
  // Cap the work per frame so the page stays responsive at any speed.
  for (let n = 0; app.pending >= 1 && n < 40 && !done; n++, app.pending -= 1) done = stepAll();
  render();
  if (done) setState('finished');
  else requestAnimationFrame(frame);
}

function play() {
  if (app.state === 'running') { setState('paused'); return; }
  if (app.state !== 'ready' && app.state !== 'paused') return;
  setState('running');
  app.lastTime = 0;
  app.pending = 1;
  requestAnimationFrame(frame);
}

ui.play.addEventListener('click', play);
ui.step.addEventListener('click', () => {
  if (app.state !== 'ready' && app.state !== 'paused') return;
  const done = stepAll();
  render();
  setState(done ? 'finished' : 'paused');
});
ui.reset.addEventListener('click', reset);
ui.env.addEventListener('change', reset);
ui.seed.addEventListener('change', reset);
ui.random.addEventListener('click', () => { ui.seed.value = Math.floor(Math.random() * 1e6); reset(); });
ui.speed.addEventListener('input', () => { ui.speedValue.textContent = ui.speed.value; });
ui.showTruth.addEventListener('change', render);
ui.showPlan.addEventListener('change', render);
ui.showSubgoals.addEventListener('change', render);
ui.showGraph.addEventListener('change', render);

const params = new URLSearchParams(location.search);
if (params.has('env')) ui.env.value = params.get('env');
if (params.has('seed')) ui.seed.value = params.get('seed');
if (params.has('speed')) { ui.speed.value = params.get('speed'); ui.speedValue.textContent = ui.speed.value; }

await init();
buildPanels();
reset();
// For tests and the console: the LSP panel's subgoals as last drawn.
window.__lspSubgoals = () => app.panels.find((p) => p.planner.id === 'lsp-oracle')?.lastSubgoals ?? [];
window.__lspGraph = () => app.panels.find((p) => p.planner.id === 'lsp-oracle')?.lastGraph ?? null;
