// Watching: the chosen planners on the same map, stepped together in a Web Worker
// (watch-worker.js) so the page stays responsive however long a planning step takes; one canvas
// per planner with toggleable layers, a tooltip for subgoals and a summary at the end.
import { PALETTE } from './editor.js';

export const PLANNERS = [
  { id: 'known', title: 'Known (full map)' },
  { id: 'optimistic', title: 'Optimistic (non-learned)' },
  { id: 'lsp-local', title: 'LSP-Local (learned, local)' },
  { id: 'lsp-gnn', title: 'LSP-GNN (learned, graph)' },
  { id: 'lsp-oracle', title: 'LSP, oracle predictions' },
];
export const LAYERS = ['truth', 'partial', 'frontiers', 'subgoals', 'graph', 'route', 'trajectory'];
const faint = (rgb) => rgb.map((c) => Math.round((c + 3 * 140) / 4)); // washed out towards grey
// Opaque pixels as one 32-bit word each (ImageData bytes are R, G, B, A; words little-endian).
const rgba = ([r, g, b]) => ((255 << 24) | (b << 16) | (g << 8) | r) >>> 0;
const SEEN_RGBA = PALETTE.map(rgba);
const FAINT_RGBA = PALETTE.map((c) => rgba(faint(c)));
const FRONTIER_RGBA = rgba([255, 150, 0]);
// ps in [0, 1] → red (0) … green (1).
export const psColour = (ps) => `rgb(${Math.round(220 * (1 - ps))}, ${Math.round(60 + 140 * ps)}, 60)`;

export class Watch {
  /**
   * `module`: the compiled wasm module (the worker instantiates it); `elements`: { panels,
   * summary, tooltip, frameTime }; `onState(state)`: loading → ready ⇄ running ⇄ paused → finished.
   */
  constructor(module, elements, onState) {
    this.el = elements;
    this.onState = onState;
    this.panels = [];
    this.layers = new Set(LAYERS);
    this.speed = 10;
    this.state = 'loading';
    this.frameTimes = [];
    this.stepsDone = 0;
    this.worker = new Worker(new URL('./watch-worker.js', import.meta.url), { type: 'module' });
    this.worker.postMessage({ type: 'init', module });
    this.worker.onmessage = ({ data }) => this.receive(data);
    this.worker.onerror = (event) =>
      this.fail(new Error(`the simulation worker failed: ${event.message ?? 'unknown error'}`));
    this.inFlight = false;
    this.onError = () => {};
  }

  setState(state) {
    this.state = state;
    this.onState(state);
  }

  fail(error) {
    this.stop();
    this.inFlight = false;
    this.setState('loading');
    this.onError(error);
  }

  /** New trials of `planners` on the map `json`; learned planners use the models of `like`. */
  load(json, like, planners) {
    this.stop();
    this.el.panels.replaceChildren();
    this.el.summary.replaceChildren();
    this.frameTimes = [];
    this.playedMs = 0;
    this.drawTimes = [];
    this.panels = [];
    this.setState('loading');
    this.inFlight = true;
    this.worker.postMessage({
      type: 'load',
      json,
      like,
      planners: PLANNERS.filter((p) => planners.includes(p.id)).map((p) => p.id),
      graph: this.layers.has('graph'),
    });
    return new Promise((resolve) => {
      this.loaded = resolve;
    });
  }

  receive(data) {
    if (data.type === 'error') return this.fail(new Error(data.message));
    if (data.type === 'loaded') {
      this.panels = data.panels.map((p) => this.panel(p));
      return;
    }
    // A frame: the trials after the last step.
    this.inFlight = false;
    for (const snap of data.panels) {
      const panel = this.panels.find((p) => p.planner.id === snap.planner);
      panel.snap = snap;
      panel.subgoals = snap.subgoals;
      if (snap.graph) panel.graph = snap.graph;
    }
    const started = performance.now();
    this.render();
    if (this.loaded) {
      const failed = this.panels.find((p) => p.error);
      this.setState(this.panels.some((p) => p.snap) ? 'ready' : 'loading');
      this.loaded(failed ? new Error(failed.error) : null);
      this.loaded = null;
      return;
    }
    if (data.done) return this.finish();
    if (this.state === 'stepping') this.setState('paused');
    if (this.state === 'running') {
      this.drawTimes.push(performance.now() - started);
      if (this.drawTimes.length > 5000) this.drawTimes.shift();
    }
  }

  panel({ planner: id, error, width, height, truth }) {
    const planner = PLANNERS.find((p) => p.id === id);
    const section = document.createElement('section');
    section.className = 'panel';
    section.dataset.planner = planner.id;
    section.innerHTML = `<h2><span>${planner.title}</span><span class="status"></span></h2>
      <canvas></canvas>
      <div class="stats"><span>steps <b class="steps">0</b></span>
      <span>cost <b class="cost">0.0</b> cells (<b class="cost-m">0.0</b> m)</span>
      <span class="relative"></span></div>`;
    this.el.panels.append(section);
    const q = (s) => section.querySelector(s);
    const panel = {
      planner,
      section,
      canvas: q('canvas'),
      grid: document.createElement('canvas'),
      error: error ?? null,
      snap: null,
      status: q('.status'),
      steps: q('.steps'),
      cost: q('.cost'),
      costM: q('.cost-m'),
      relative: q('.relative'),
      subgoals: [],
      graph: null,
      width,
      height,
      truth,
    };
    if (error) {
      // One planner that cannot run here leaves the others running.
      section.dataset.status = 'unavailable';
      panel.status.className = 'status status-failed';
      panel.status.textContent = 'unavailable';
      panel.relative.textContent = error;
      panel.canvas.width = 0;
      return panel;
    }
    panel.scale = width * height > 150_000 ? 2 : 4;
    panel.grid.width = width;
    panel.grid.height = height;
    panel.image = new ImageData(width, height);
    panel.pixels = new Uint32Array(panel.image.data.buffer);
    panel.canvas.width = width * panel.scale;
    panel.canvas.height = height * panel.scale;
    this.attachHover(panel);
    return panel;
  }

  attachHover(panel) {
    const tip = this.el.tooltip;
    panel.canvas.addEventListener('mousemove', (event) => {
      const rect = panel.canvas.getBoundingClientRect();
      const x = ((event.clientX - rect.left) / rect.width) * panel.width;
      const y = ((event.clientY - rect.top) / rect.height) * panel.height;
      const near = panel.subgoals.find((s) => Math.hypot(s.x - x, s.y - y) < Math.max(2, 10 / panel.scale));
      if (!near) {
        tip.hidden = true;
        return;
      }
      // The cost of trying this subgoal first (paper Eq. 2, first term): travel there, then
      // ps × the cost beyond it, else (1 − ps) × the cost of exploring it and coming back.
      const expected = near.distance + near.ps * near.rs + (1 - near.ps) * near.re;
      tip.innerHTML = `<b>subgoal ${near.id}</b>${near.order === 0 ? ' (current target)' : ''}<br>
        ps <b>${near.ps.toFixed(2)}</b> · rs ${near.rs.toFixed(1)} · re ${near.re.toFixed(1)} cells<br>
        distance ${near.distance.toFixed(1)} cells<br>
        expected cost if tried first: ${expected.toFixed(1)} cells<br>
        ${near.order === null ? 'not searched' : `visiting order ${near.order}`}`;
      tip.hidden = false;
      tip.style.left = `${event.pageX + 14}px`;
      tip.style.top = `${event.pageY + 10}px`;
      tip.dataset.subgoal = String(near.id);
    });
    panel.canvas.addEventListener('mouseleave', () => {
      tip.hidden = true;
    });
  }

  drawMap(panel) {
    const { partial, frontier } = panel.snap;
    const pixels = panel.pixels;
    const unseen = this.layers.has('truth') ? FAINT_RGBA : SEEN_RGBA.map(() => SEEN_RGBA[0]);
    if (this.layers.has('partial')) {
      for (let i = 0; i < partial.length; i++) {
        const code = partial[i];
        pixels[i] = code !== 0 ? SEEN_RGBA[code] : unseen[panel.truth[i]];
      }
    } else {
      for (let i = 0; i < partial.length; i++) pixels[i] = unseen[panel.truth[i]];
    }
    if (this.layers.has('frontiers')) for (const c of frontier) pixels[c] = FRONTIER_RGBA;
    panel.grid.getContext('2d').putImageData(panel.image, 0, 0);
    const ctx = panel.canvas.getContext('2d');
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(panel.grid, 0, 0, panel.canvas.width, panel.canvas.height);
  }

  drawOverlay(panel) {
    const ctx = panel.canvas.getContext('2d');
    const s = panel.scale;
    const snap = panel.snap;
    if (this.layers.has('graph') && panel.graph) {
      const graph = panel.graph;
      const goal = graph.nodes.length - 1;
      ctx.strokeStyle = 'rgba(40, 40, 60, 0.7)';
      ctx.lineWidth = 1.5;
      for (const [a, b] of graph.edges) {
        if (a === goal || b === goal) continue;
        ctx.beginPath();
        ctx.moveTo(graph.nodes[a].x * s, graph.nodes[a].y * s);
        ctx.lineTo(graph.nodes[b].x * s, graph.nodes[b].y * s);
        ctx.stroke();
      }
      for (const n of graph.nodes) if (n.kind === 'structural') disc(ctx, n, s, 3.5, '#222');
    }
    if (this.layers.has('route')) {
      ctx.setLineDash([6, 5]);
      polyline(ctx, snap.path, s, '#d07a00', 2);
      ctx.setLineDash([]);
    }
    if (this.layers.has('subgoals')) {
      for (const g of snap.subgoals) {
        disc(ctx, g, s, 5, psColour(g.ps));
        if (g.order === 0) {
          ctx.strokeStyle = '#111';
          ctx.lineWidth = 2;
          ctx.beginPath();
          ctx.arc(g.x * s, g.y * s, 9, 0, 2 * Math.PI);
          ctx.stroke();
        }
      }
    }
    if (this.layers.has('trajectory')) polyline(ctx, snap.trajectory, s, '#148c3c', 3);
    disc(ctx, snap.goal, s, 7, '#c828c8');
    const robot = snap.robot;
    disc(ctx, robot, s, 6, '#0b5d2a');
    ctx.strokeStyle = '#fff';
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.moveTo(robot.x * s, robot.y * s);
    ctx.lineTo((robot.x + 2.5 * Math.cos(robot.heading)) * s, (robot.y + 2.5 * Math.sin(robot.heading)) * s);
    ctx.stroke();
  }

  drawStats(panel, knownCost) {
    const st = panel.snap.stats;
    panel.steps.textContent = st.steps;
    panel.cost.textContent = st.costCells.toFixed(1);
    panel.costM.textContent = st.costM.toFixed(1);
    const status = st.success ? 'succeeded' : st.done ? 'failed' : 'running';
    panel.status.className = `status status-${status}`;
    panel.status.textContent = st.success
      ? 'reached the goal'
      : st.done
        ? 'failed'
        : st.steps === 0
          ? 'at the start'
          : 'driving';
    panel.status.title = st.failure ?? '';
    panel.section.dataset.status = status;
    panel.relative.textContent =
      st.done && knownCost > 0 ? `${(st.costCells / knownCost).toFixed(2)}× Known` : (st.failure ?? '');
  }

  /** Draws every panel from its last snapshot (layer changes redraw without stepping). */
  render() {
    const known = this.panels.find((p) => p.planner.id === 'known' && p.snap)?.snap.stats;
    const knownCost = known?.done ? known.costCells : 0;
    for (const panel of this.panels) {
      if (!panel.snap) continue;
      this.drawMap(panel);
      this.drawOverlay(panel);
      this.drawStats(panel, knownCost);
    }
  }

  /** Asks the worker for `steps` more steps (one request at a time). */
  request(steps) {
    this.inFlight = true;
    this.worker.postMessage({ type: 'step', steps, graph: this.layers.has('graph') });
  }

  step() {
    if (this.inFlight || (this.state !== 'ready' && this.state !== 'paused')) return;
    this.setState('stepping');
    this.request(1);
  }

  play() {
    if (this.state === 'running') {
      this.stop();
      this.setState('paused');
      return;
    }
    if (this.state !== 'ready' && this.state !== 'paused') return;
    this.setState('running');
    this.runStart = performance.now();
    this.lastTime = 0;
    this.pending = 1;
    this.frameRequest = requestAnimationFrame((t) => this.frame(t));
  }

  stop() {
    if (this.frameRequest) cancelAnimationFrame(this.frameRequest);
    this.frameRequest = 0;
    if (this.runStart) this.playedMs += performance.now() - this.runStart;
    this.runStart = 0;
  }

  /** Steps per second while playing, since the trials were loaded. */
  rate() {
    const steps = Math.max(0, ...this.panels.map((p) => p.snap?.stats.steps ?? 0));
    return this.playSeconds() > 0 ? steps / this.playSeconds() : 0;
  }

  /** Seconds spent playing since the trials were loaded. */
  playSeconds() {
    return (this.playedMs + (this.runStart ? performance.now() - this.runStart : 0)) / 1000;
  }

  /** One animation frame while playing: owe steps at the chosen speed, ask for them when the worker is free. */
  frame(time) {
    if (this.state !== 'running') return;
    const started = performance.now();
    const elapsed = Math.min(250, time - (this.lastTime || time));
    this.lastTime = time;
    this.pending = Math.min(this.pending + (elapsed / 1000) * this.speed, 4); // no backlog the worker cannot pay
    if (!this.inFlight && this.pending >= 1) {
      const steps = Math.floor(this.pending);
      this.pending -= steps;
      this.request(steps);
    }
    this.frameTimes.push(performance.now() - started);
    if (this.frameTimes.length > 5000) this.frameTimes.shift();
    const draws = this.drawTimes.slice(-30);
    this.el.frameTime.textContent = `drawing ${median(draws).toFixed(1)} ms per update · ${this.rate().toFixed(1)} steps/s`;
    this.frameRequest = requestAnimationFrame((t) => this.frame(t));
  }

  finish() {
    this.stop();
    this.setState('finished');
    this.summary();
  }

  /** The end-of-run table: every planner's cost and its ratio to Known. */
  summary() {
    const rows = this.panels
      .filter((p) => p.snap)
      .map((p) => ({ title: p.planner.title, id: p.planner.id, ...p.snap.stats }));
    const known = rows.find((r) => r.id === 'known');
    const table = document.createElement('table');
    table.innerHTML = `<caption>Summary</caption><thead><tr><th>planner</th><th>result</th><th>steps</th>
      <th>cost (m)</th><th>cost / Known</th></tr></thead>`;
    const body = document.createElement('tbody');
    for (const r of rows) {
      const tr = document.createElement('tr');
      tr.dataset.planner = r.id;
      const ratio = known?.success && r.success ? (r.costCells / known.costCells).toFixed(2) : '—';
      tr.innerHTML = `<td>${r.title}</td><td>${r.success ? 'reached the goal' : 'failed'}</td><td>${r.steps}</td>
        <td>${r.costM.toFixed(1)}</td><td class="ratio">${ratio}</td>`;
      if (!r.success) tr.title = r.failure ?? '';
      body.append(tr);
    }
    table.append(body);
    this.el.summary.replaceChildren(table);
  }
}

export function median(values) {
  if (values.length === 0) return 0;
  const sorted = [...values].sort((a, b) => a - b);
  return sorted[Math.floor(sorted.length / 2)];
}

function polyline(ctx, flat, scale, colour, width) {
  if (flat.length < 4) return;
  ctx.strokeStyle = colour;
  ctx.lineWidth = width;
  ctx.lineJoin = 'round';
  ctx.beginPath();
  ctx.moveTo(flat[0] * scale, flat[1] * scale);
  for (let i = 2; i < flat.length; i += 2) ctx.lineTo(flat[i] * scale, flat[i + 1] * scale);
  ctx.stroke();
}

function disc(ctx, p, scale, radius, colour) {
  ctx.fillStyle = colour;
  ctx.beginPath();
  ctx.arc(p.x * scale, p.y * scale, radius, 0, 2 * Math.PI);
  ctx.fill();
}
