// Watching: the chosen planners on the same map, stepped together in a Web Worker
// (watch-worker.js) so the page stays responsive however long a planning step takes. Every step
// of every trial is kept, so the timeline can show any of them; one panel is large (the focus)
// and the others small, all sharing one zoom and pan; the explanation panel says why the focused
// LSP planner chose its target.
import { drawOverlay, MapImage } from 'lsp-gnn';
import { explain } from './why.js';

export const PLANNERS = [
  { id: 'known', title: 'Known (full map)' },
  { id: 'optimistic', title: 'Optimistic (non-learned)' },
  { id: 'lsp-local', title: 'LSP-Local (learned, local)' },
  { id: 'lsp-gnn', title: 'LSP-GNN (learned, graph)' },
  { id: 'lsp-oracle', title: 'LSP, oracle predictions' },
];
export const LAYERS = ['truth', 'partial', 'frontiers', 'subgoals', 'graph', 'route', 'trajectory'];
const MAX_ZOOM = 64;

export class Watch {
  /**
   * `module`: the compiled wasm module (the worker instantiates it); `elements`: { panels,
   * summary, tooltip, frameTime, timeline, timeLabel, why }; `onState(state)`: loading → ready ⇄
   * running ⇄ paused → finished.
   */
  constructor(module, elements, onState) {
    this.el = elements;
    this.onState = onState;
    this.panels = [];
    this.layers = new Set(LAYERS);
    this.speed = 10;
    this.state = 'loading';
    this.frameTimes = [];
    this.drawTimes = [];
    this.time = 0;
    this.live = 0;
    this.focus = null;
    this.view = { zoom: 1, cx: null, cy: null };
    this.module = module;
    this.workers = new Map(); // planner id → its worker, kept across loads
    this.generation = 0;
    this.team = [];
    this.replies = { loaded: [], steps: [] };
    this.inFlight = false;
    this.onError = () => {};
    this.el.timeline.addEventListener('input', () => {
      this.pause();
      this.seek(Number(this.el.timeline.value));
    });
    new ResizeObserver(() => this.render()).observe(this.el.panels);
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
    this.el.why.replaceChildren();
    for (const panel of this.panels) panel.map?.free();
    this.frameTimes = [];
    this.playedMs = 0;
    this.drawTimes = [];
    this.panels = [];
    this.time = 0;
    this.live = 0;
    this.setState('loading');
    this.inFlight = true;
    const wanted = PLANNERS.filter((p) => planners.includes(p.id)).map((p) => p.id);
    this.generation++;
    this.team = wanted;
    this.replies = { loaded: [], steps: [] };
    for (const id of wanted) {
      this.workerFor(id).postMessage({
        type: 'load',
        generation: this.generation,
        json,
        like,
        planners: [id],
        graph: this.layers.has('graph'),
      });
    }
    return new Promise((resolve) => {
      this.loaded = resolve;
    });
  }

  /** The worker that runs `id`'s trial (one per planner, so they step in parallel). */
  workerFor(id) {
    if (!this.workers.has(id)) {
      const worker = new Worker(new URL('./watch-worker.js', import.meta.url), { type: 'module' });
      worker.postMessage({ type: 'init', module: this.module });
      worker.onmessage = ({ data }) => this.collect(data);
      worker.onerror = (event) =>
        this.fail(new Error(`the simulation worker failed: ${event.message ?? 'unknown error'}`));
      this.workers.set(id, worker);
    }
    return this.workers.get(id);
  }

  /** Sends a message to every worker of the current load. */
  broadcast(message) {
    for (const id of this.team) this.workerFor(id).postMessage({ ...message, generation: this.generation });
  }

  /** Gathers one reply of each worker, then handles them as one (steps merged by step number). */
  collect(data) {
    if (data.generation !== this.generation) return; // an answer to an earlier load
    if (data.type === 'error') return this.fail(new Error(data.message));
    // Workers answer in any order: a fast one's steps may come before a slow one's 'loaded'.
    const waiting = this.replies[data.type];
    waiting.push(data);
    if (waiting.length < this.team.length) return;
    const replies = waiting.splice(0);
    if (data.type === 'loaded') return this.receive({ type: 'loaded', panels: replies.flatMap((r) => r.panels) });
    const steps = [];
    for (const r of replies) {
      for (const [k, records] of r.steps.entries()) steps[k] = [...(steps[k] ?? []), ...records];
    }
    this.receive({
      type: 'steps',
      steps,
      trajectories: Object.assign({}, ...replies.map((r) => r.trajectories)),
      done: replies.every((r) => r.done),
    });
  }

  receive(data) {
    if (data.type === 'loaded') {
      const order = PLANNERS.map((p) => p.id);
      data.panels.sort((a, b) => order.indexOf(a.planner) - order.indexOf(b.planner));
      this.panels = data.panels.map((p) => this.panel(p));
      const ids = this.panels.filter((p) => !p.error).map((p) => p.planner.id);
      if (!ids.includes(this.focus)) this.focus = ids.includes('lsp-gnn') ? 'lsp-gnn' : (ids[0] ?? null);
      this.layout();
      return;
    }
    // Records of one or more steps.
    this.inFlight = false;
    const following = this.time === this.live;
    for (const records of data.steps) {
      for (const record of records) this.keep(this.byId(record.planner), record);
    }
    for (const [id, trajectory] of Object.entries(data.trajectories)) this.byId(id).trajectory = trajectory;
    this.live = Math.max(0, ...this.panels.map((p) => p.records.length - 1));
    this.done = data.done;
    if (following) this.time = this.live;
    const started = performance.now();
    this.show();
    if (this.loaded) {
      const failed = this.panels.find((p) => p.error);
      this.setState(this.panels.some((p) => p.records.length) ? 'ready' : 'loading');
      this.loaded(failed ? new Error(failed.error) : null);
      this.loaded = null;
      return;
    }
    if (this.state === 'running') {
      this.drawTimes.push(performance.now() - started);
      if (this.drawTimes.length > 5000) this.drawTimes.shift();
    }
    if (this.state === 'stepping') this.settle();
  }

  byId(id) {
    return this.panels.find((p) => p.planner.id === id);
  }

  /** Adds one step's record to a panel's history; the cells it revealed get this step's number. */
  keep(panel, record) {
    panel.map.record(record.revealed);
    panel.records.push(record);
  }

  /** The state after a step or a seek: finished at the end, paused elsewhere. */
  settle() {
    if (this.state === 'running') return;
    if (this.done && this.time === this.live) this.finish();
    else this.setState(this.time === 0 && this.live === 0 ? 'ready' : 'paused');
  }

  panel({ planner: id, error, width, height, truth, goal }) {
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
      records: [],
      snap: null,
      status: q('.status'),
      steps: q('.steps'),
      cost: q('.cost'),
      costM: q('.cost-m'),
      relative: q('.relative'),
      subgoals: [],
      trajectory: new Float32Array(0),
      width,
      height,
      truth,
      goal,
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
    panel.grid.width = width;
    panel.grid.height = height;
    // The map layers, drawn by the library's renderer and kept between steps.
    panel.map = new MapImage(truth, width);
    this.attachPointer(panel);
    return panel;
  }

  /** Focus: the focused panel large with the explanation under it, the others in a column beside it. */
  layout() {
    const main = document.createElement('div');
    main.className = 'focus-column';
    const side = document.createElement('div');
    side.className = 'side-column';
    for (const p of this.panels) {
      const focused = p.planner.id === this.focus;
      p.section.classList.toggle('focused', focused);
      (focused ? main : side).append(p.section);
    }
    main.append(this.el.why);
    this.el.panels.replaceChildren(main, side);
    this.el.panels.classList.toggle('solo', this.panels.length === 1);
    this.render();
  }

  setFocus(id) {
    if (id === this.focus || !this.byId(id) || this.byId(id).error) return;
    this.focus = id;
    // LSP-GNN's opinion on LSP-Local's subgoals costs a GNN inference per step: only once asked.
    if (id === 'lsp-local') this.workerFor(id).postMessage({ type: 'compare', planner: id });
    this.layout();
  }

  // ---- View: one zoom and centre (cell units) for every panel -----------------------------

  /** Scale (device pixels per cell) and offset of a panel's canvas for the shared view. */
  transform(panel) {
    const { width: cw, height: ch } = panel.canvas;
    const fit = Math.min(cw / panel.width, ch / panel.height);
    const k = fit * this.view.zoom;
    const cx = this.view.cx ?? panel.width / 2;
    const cy = this.view.cy ?? panel.height / 2;
    return { k, ox: cw / 2 - cx * k, oy: ch / 2 - cy * k };
  }

  /** The cell coordinates under a client (CSS pixel) position on a panel's canvas. */
  cellAt(panel, clientX, clientY) {
    const rect = panel.canvas.getBoundingClientRect();
    const sx = ((clientX - rect.left) / rect.width) * panel.canvas.width;
    const sy = ((clientY - rect.top) / rect.height) * panel.canvas.height;
    const { k, ox, oy } = this.transform(panel);
    return { x: (sx - ox) / k, y: (sy - oy) / k, sx, sy };
  }

  /** The client (CSS pixel) position of cell coordinates (x, y) on the panel of `id`. */
  clientPoint(id, x, y) {
    const panel = this.byId(id);
    const rect = panel.canvas.getBoundingClientRect();
    const { k, ox, oy } = this.transform(panel);
    return {
      x: rect.left + ((x * k + ox) / panel.canvas.width) * rect.width,
      y: rect.top + ((y * k + oy) / panel.canvas.height) * rect.height,
    };
  }

  /** Zooms by `factor` keeping the cell under (sx, sy) of `panel`'s canvas in place. */
  zoomAt(panel, sx, sy, factor) {
    const { k, ox, oy } = this.transform(panel);
    const x = (sx - ox) / k;
    const y = (sy - oy) / k;
    const zoom = Math.min(MAX_ZOOM, Math.max(1, this.view.zoom * factor));
    const k2 = (k / this.view.zoom) * zoom;
    this.view.zoom = zoom;
    this.setCentre(panel, x - (sx - panel.canvas.width / 2) / k2, y - (sy - panel.canvas.height / 2) / k2);
  }

  /** Moves the view by (dx, dy) device pixels of `panel`'s canvas. */
  panBy(panel, dx, dy) {
    const { k } = this.transform(panel);
    const cx = this.view.cx ?? panel.width / 2;
    const cy = this.view.cy ?? panel.height / 2;
    this.setCentre(panel, cx - dx / k, cy - dy / k);
  }

  setCentre(panel, cx, cy) {
    this.view.cx = Math.min(panel.width, Math.max(0, cx));
    this.view.cy = Math.min(panel.height, Math.max(0, cy));
    if (this.view.zoom === 1) this.view.cx = this.view.cy = null;
    this.render();
  }

  resetView() {
    this.view = { zoom: 1, cx: null, cy: null };
    this.render();
  }

  /** Wheel and pinch zoom, drag to pan, click a small panel to focus it, hover a subgoal. */
  attachPointer(panel) {
    const canvas = panel.canvas;
    const pointers = new Map();
    let moved = 0;
    let pinch = null;
    canvas.addEventListener(
      'wheel',
      (event) => {
        event.preventDefault();
        const { sx, sy } = this.cellAt(panel, event.clientX, event.clientY);
        this.zoomAt(panel, sx, sy, Math.exp(-event.deltaY * 0.0015));
      },
      { passive: false },
    );
    canvas.addEventListener('pointerdown', (event) => {
      try {
        canvas.setPointerCapture(event.pointerId);
      } catch {
        // A synthetic pointer (tests) cannot be captured; the drag still works over the canvas.
      }
      pointers.set(event.pointerId, { x: event.clientX, y: event.clientY });
      moved = 0;
      pinch = null;
    });
    canvas.addEventListener('pointermove', (event) => {
      const last = pointers.get(event.pointerId);
      if (!last) return this.hover(panel, event);
      const ratio = canvas.width / canvas.getBoundingClientRect().width;
      if (pointers.size === 2) {
        pointers.set(event.pointerId, { x: event.clientX, y: event.clientY });
        const [a, b] = [...pointers.values()];
        const distance = Math.hypot(a.x - b.x, a.y - b.y);
        const mid = this.cellAt(panel, (a.x + b.x) / 2, (a.y + b.y) / 2);
        if (pinch) this.zoomAt(panel, mid.sx, mid.sy, distance / pinch);
        pinch = distance;
        moved += 10;
        return;
      }
      const dx = event.clientX - last.x;
      const dy = event.clientY - last.y;
      moved += Math.abs(dx) + Math.abs(dy);
      pointers.set(event.pointerId, { x: event.clientX, y: event.clientY });
      if (moved > 3) this.panBy(panel, dx * ratio, dy * ratio);
    });
    const up = (event) => {
      if (!pointers.delete(event.pointerId)) return;
      if (pointers.size === 0 && moved <= 3) this.setFocus(panel.planner.id);
      pinch = null;
    };
    canvas.addEventListener('pointerup', up);
    canvas.addEventListener('pointercancel', up);
    canvas.addEventListener('dblclick', () => this.resetView());
    canvas.addEventListener('mouseleave', () => {
      this.el.tooltip.hidden = true;
    });
  }

  hover(panel, event) {
    const tip = this.el.tooltip;
    const { sx, sy } = this.cellAt(panel, event.clientX, event.clientY);
    const { k, ox, oy } = this.transform(panel);
    const reach = 10 * (panel.canvas.width / panel.canvas.getBoundingClientRect().width);
    const near = panel.subgoals.find((s) => Math.hypot(s.x * k + ox - sx, s.y * k + oy - sy) < reach);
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
  }

  // ---- Drawing ----------------------------------------------------------------------------

  /** Sizes a canvas's backing store to its box (device pixels), the map's shape within limits. */
  fitCanvas(panel, css) {
    const dpr = window.devicePixelRatio || 1;
    const limit = panel.section.classList.contains('focused') ? 0.72 * window.innerHeight : 0.4 * window.innerHeight;
    const cssHeight = Math.max(80, Math.min(limit, css * (panel.height / panel.width)));
    const style = `${Math.round(cssHeight)}px`;
    // Written only when it changes: a style write makes the next size read lay the page out.
    if (panel.canvas.style.height !== style) panel.canvas.style.height = style;
    const w = Math.max(1, Math.round(css * dpr));
    const h = Math.max(1, Math.round(cssHeight * dpr));
    if (panel.canvas.width !== w || panel.canvas.height !== h) {
      panel.canvas.width = w;
      panel.canvas.height = h;
    }
    return dpr;
  }

  /** The map image at `step` (the library repaints only what changed since the last paint). */
  paintGrid(panel, step) {
    panel.map.paint(step, { layers: [...this.layers], frontier: panel.snap.frontier });
    panel.map.put(panel.grid);
  }

  drawMap(panel, step) {
    this.paintGrid(panel, step);
    const ctx = panel.canvas.getContext('2d');
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.fillStyle = '#18181e';
    ctx.fillRect(0, 0, panel.canvas.width, panel.canvas.height);
    const { k, ox, oy } = this.transform(panel);
    ctx.imageSmoothingEnabled = false;
    ctx.setTransform(k, 0, 0, k, ox, oy);
    ctx.drawImage(panel.grid, 0, 0);
    ctx.setTransform(1, 0, 0, 1, 0, 0);
  }

  /** Lines and markers, drawn by the library at the canvas's resolution (the same size at any zoom). */
  drawOverlay(panel, dpr) {
    const { k, ox, oy } = this.transform(panel);
    const snap = panel.snap;
    drawOverlay(panel.canvas, {
      ...snap.overlay,
      trajectory: panel.trajectory,
      trajectoryLength: snap.trajectoryLength,
      layers: [...this.layers],
      view: { scale: k, x: ox, y: oy, unit: dpr * (panel.planner.id === this.focus ? 1 : 0.7) },
    });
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

  /** Shows step `time` of every trial (a trial that ended earlier shows its last step). */
  seek(time) {
    this.time = Math.max(0, Math.min(this.live, Math.round(time)));
    this.show();
    this.settle();
  }

  show() {
    for (const panel of this.panels) {
      if (panel.error || panel.records.length === 0) continue;
      panel.snap = panel.records[Math.min(this.time, panel.records.length - 1)];
      panel.subgoals = panel.snap.subgoals;
    }
    this.el.timeline.max = String(this.live);
    this.el.timeline.value = String(this.time);
    this.el.timeLabel.textContent = `step ${this.time} of ${this.live}${this.done ? '' : '…'}`;
    this.render();
  }

  /** Draws every panel at the shown step (layer and view changes redraw without stepping). */
  render() {
    const known = this.byId('known')?.snap?.stats;
    const knownCost = known?.done ? known.costCells : 0;
    const shown = this.panels.filter((p) => p.snap);
    const widths = shown.map((p) => p.canvas.clientWidth); // one layout for all panels
    for (const [i, panel] of shown.entries()) {
      const dpr = this.fitCanvas(panel, widths[i]);
      const step = Math.min(this.time, panel.records.length - 1);
      this.drawMap(panel, step);
      this.drawOverlay(panel, dpr);
      this.drawStats(panel, knownCost);
    }
    this.explainFocus();
  }

  /** The explanation of the focused LSP planner (else LSP-GNN's) at the shown step. */
  explainFocus() {
    const lsp = (p) => p?.planner.id.startsWith('lsp') && !p.error && p.snap;
    const panel = [this.byId(this.focus), this.byId('lsp-gnn')].find(lsp);
    if (!panel) {
      this.el.why.replaceChildren();
      return;
    }
    const step = Math.min(this.time, panel.records.length - 1);
    explain(this.el.why, panel.planner, panel.records[step], step > 0 ? panel.records[step - 1] : null);
  }

  // ---- Time ---------------------------------------------------------------------------------

  /** Asks the worker for `steps` more steps (one request at a time). */
  request(steps) {
    this.inFlight = true;
    this.broadcast({ type: 'step', steps, graph: this.layers.has('graph') });
  }

  /** One step forward: through the kept steps, then new ones. */
  step() {
    if (this.inFlight || this.state === 'loading' || this.state === 'running') return;
    if (this.time < this.live) return this.seek(this.time + 1);
    if (this.done) return;
    this.setState('stepping');
    this.request(1);
  }

  /** One step back in time. */
  back() {
    if (this.state === 'loading') return;
    this.pause();
    this.seek(this.time - 1);
  }

  play() {
    if (this.state === 'running') return this.pause();
    if (this.state !== 'ready' && this.state !== 'paused') return;
    this.setState('running');
    this.runStart = performance.now();
    this.lastTime = 0;
    this.pending = 1;
    this.frameRequest = requestAnimationFrame((t) => this.frame(t));
  }

  pause() {
    if (this.state !== 'running') return;
    this.stop();
    this.state = 'paused';
    this.settle();
  }

  stop() {
    if (this.frameRequest) cancelAnimationFrame(this.frameRequest);
    this.frameRequest = 0;
    if (this.runStart) this.playedMs += performance.now() - this.runStart;
    this.runStart = 0;
  }

  /** Steps per second while playing, since the trials were loaded. */
  rate() {
    return this.playSeconds() > 0 ? this.live / this.playSeconds() : 0;
  }

  /** Seconds spent playing since the trials were loaded. */
  playSeconds() {
    return (this.playedMs + (this.runStart ? performance.now() - this.runStart : 0)) / 1000;
  }

  /** One animation frame while playing: replay kept steps, then ask the worker for new ones at the chosen speed. */
  frame(time) {
    if (this.state !== 'running') return;
    const started = performance.now();
    const elapsed = Math.min(250, time - (this.lastTime || time));
    this.lastTime = time;
    this.pending = Math.min(this.pending + (elapsed / 1000) * this.speed, 4); // no backlog the worker cannot pay
    if (this.time < this.live && this.pending >= 1) {
      const steps = Math.floor(this.pending);
      this.pending -= steps;
      this.time = Math.min(this.live, this.time + steps);
      this.show();
    } else if (this.time === this.live && this.done) {
      return this.finish();
    } else if (!this.inFlight && this.pending >= 1) {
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
      .filter((p) => p.records.length)
      .map((p) => ({ title: p.planner.title, id: p.planner.id, ...p.records[p.records.length - 1].stats }));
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
