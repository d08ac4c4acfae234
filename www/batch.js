// Batches: N seeds × the chosen planners in a Web Worker, a progress bar and Cancel, then the
// results table, one scatter plot of LSP-GNN against each baseline per trial (as the paper's
// figures: points under the diagonal are trials LSP-GNN did better) and CSV/JSON downloads.
import { PLANNERS } from './watch.js';
import { download } from './files.js';

const title = (id) => PLANNERS.find((p) => p.id === id)?.title ?? id;

export class Batch {
  /** `el`: { progress, status, table, plots, downloads }. */
  constructor(el) {
    this.el = el;
    this.worker = null;
    this.trials = [];
    this.spec = null;
  }

  get running() {
    return this.worker !== null;
  }

  run(spec) {
    this.cancel();
    this.spec = spec;
    this.trials = [];
    this.el.table.replaceChildren();
    this.el.plots.replaceChildren();
    this.el.downloads.hidden = true;
    this.el.progress.max = spec.count * spec.planners.length;
    this.el.progress.value = 0;
    this.el.status.textContent = 'loading the planners in a worker…';
    return new Promise((resolve) => {
      const worker = new Worker(new URL('./batch-worker.js', import.meta.url), { type: 'module' });
      this.worker = worker;
      this.finished = resolve;
      worker.onmessage = ({ data }) => {
        if (data.type === 'trial') {
          this.trials.push(data.trial);
          this.el.progress.value = data.finished;
          this.el.status.textContent = `${data.finished} of ${data.total} trials`;
        } else if (data.type === 'done') {
          this.stopWorker();
          this.el.status.textContent = `${this.trials.length} trials done`;
          this.show();
          resolve('done');
        } else if (data.type === 'error') {
          this.stopWorker();
          this.el.status.textContent = `the batch stopped: ${data.message}`;
          resolve('error');
        }
      };
      worker.onerror = (event) => {
        this.stopWorker();
        this.el.status.textContent = `the batch worker failed: ${event.message ?? 'unknown error'}`;
        resolve('error');
      };
      worker.postMessage(spec);
    });
  }

  stopWorker() {
    this.worker?.terminate();
    this.worker = null;
  }

  cancel() {
    if (!this.worker) return;
    this.stopWorker();
    this.el.status.textContent = `cancelled after ${this.trials.length} trials`;
    if (this.trials.length) this.show();
    this.finished?.('cancelled');
  }

  /** Per planner: trials, successes, average cost over the seeds every planner finished. */
  summary() {
    const { planners } = this.spec;
    const bySeed = new Map();
    for (const t of this.trials) {
      if (!bySeed.has(t.seed)) bySeed.set(t.seed, {});
      bySeed.get(t.seed)[t.planner] = t;
    }
    const complete = [...bySeed.values()].filter((row) => planners.every((p) => row[p]?.success));
    return planners.map((planner) => {
      const mine = this.trials.filter((t) => t.planner === planner);
      const costs = complete.map((row) => row[planner].costM);
      return {
        planner,
        trials: mine.length,
        successes: mine.filter((t) => t.success).length,
        averageM: costs.length ? costs.reduce((a, b) => a + b, 0) / costs.length : NaN,
      };
    });
  }

  show() {
    const rows = this.summary();
    const known = rows.find((r) => r.planner === 'known');
    const table = document.createElement('table');
    table.innerHTML = `<caption>${this.spec.label ?? this.spec.env}, seeds ${this.spec.first}..${this.spec.first + this.spec.count}
      (averages over the seeds where every planner succeeded)</caption>
      <thead><tr><th>planner</th><th>trials</th><th>successes</th><th>average cost (m)</th><th>/ Known</th></tr></thead>`;
    const body = document.createElement('tbody');
    for (const r of rows) {
      const tr = document.createElement('tr');
      tr.dataset.planner = r.planner;
      const ratio = known && known.averageM > 0 ? (r.averageM / known.averageM).toFixed(3) : '—';
      tr.innerHTML = `<td>${title(r.planner)}</td><td>${r.trials}</td><td class="successes">${r.successes}</td>
        <td class="average">${Number.isNaN(r.averageM) ? '—' : r.averageM.toFixed(2)}</td><td>${ratio}</td>`;
      body.append(tr);
    }
    table.append(body);
    this.el.table.replaceChildren(table, this.trialTable());
    this.plots();
    this.el.downloads.hidden = false;
  }

  /** Every seed's costs, each linked to the Watch view of that seed (same environment and planners). */
  trialTable() {
    const { env, planners } = this.spec;
    const bySeed = new Map();
    for (const t of this.trials) {
      if (!bySeed.has(t.seed)) bySeed.set(t.seed, {});
      bySeed.get(t.seed)[t.planner] = t;
    }
    const details = document.createElement('details');
    details.className = 'batch-trials';
    details.innerHTML = `<summary>Trials (${bySeed.size} seeds): open one in Watch</summary>`;
    const table = document.createElement('table');
    table.innerHTML = `<thead><tr><th>seed</th>${planners.map((p) => `<th>${title(p)} (m)</th>`).join('')}<th></th></tr></thead>`;
    const body = document.createElement('tbody');
    for (const [seed, row] of [...bySeed].sort((a, b) => a[0] - b[0])) {
      const tr = document.createElement('tr');
      tr.dataset.seed = String(seed);
      const link = `?${new URLSearchParams({ env, seed: String(seed), planners: planners.join(','), tab: 'watch' })}`;
      tr.innerHTML = `<td>${seed}</td>${planners
        .map((p) => `<td>${row[p] ? (row[p].success ? row[p].costM.toFixed(2) : 'failed') : '—'}</td>`)
        .join('')}<td><a class="watch-link" href="${link}">Watch →</a></td>`;
      body.append(tr);
    }
    table.append(body);
    details.append(table);
    return details;
  }

  /** LSP-GNN's cost (y) against each other planner's (x), per seed. */
  plots() {
    const { planners } = this.spec;
    this.el.plots.replaceChildren();
    if (!planners.includes('lsp-gnn')) {
      this.el.plots.textContent = 'Add LSP-GNN to the planners to see it compared trial by trial.';
      return;
    }
    const cost = new Map(this.trials.filter((t) => t.success).map((t) => [`${t.planner}/${t.seed}`, t.costM]));
    for (const baseline of planners.filter((p) => p !== 'lsp-gnn')) {
      const points = [];
      for (const t of this.trials) {
        if (t.planner !== 'lsp-gnn' || !t.success) continue;
        const x = cost.get(`${baseline}/${t.seed}`);
        if (x !== undefined) points.push([x, t.costM]);
      }
      this.el.plots.append(scatter(points, title(baseline)));
    }
  }

  csv() {
    const header = 'seed,planner,success,steps,cost_cells,cost_m,shortest_path_cells,failure';
    const quote = (s) => (s === null ? '' : `"${String(s).replaceAll('"', '""')}"`);
    return `${[
      header,
      ...this.trials.map((t) =>
        [
          t.seed,
          t.planner,
          t.success,
          t.steps,
          t.costCells.toFixed(3),
          t.costM.toFixed(3),
          t.shortestPathCells === null ? '' : t.shortestPathCells.toFixed(3),
          quote(t.failure),
        ].join(','),
      ),
    ].join('\n')}\n`;
  }

  downloadCsv() {
    download(`lsp-gnn-${this.spec.env}-batch.csv`, this.csv(), 'text/csv');
  }

  downloadJson() {
    const doc = {
      env: this.spec.env,
      planners: this.spec.planners,
      seeds: [this.spec.first, this.spec.first + this.spec.count],
      summary: this.summary(),
      trials: this.trials,
    };
    download(`lsp-gnn-${this.spec.env}-batch.json`, JSON.stringify(doc, null, 2), 'application/json');
  }
}

/** A square scatter plot with the diagonal; `points`: [baseline cost, LSP-GNN cost] in metres. */
function scatter(points, baseline) {
  const figure = document.createElement('figure');
  figure.className = 'plot';
  const canvas = document.createElement('canvas');
  const size = 260,
    pad = 38;
  canvas.width = size;
  canvas.height = size;
  const ctx = canvas.getContext('2d');
  ctx.fillStyle = '#fff';
  ctx.fillRect(0, 0, size, size);
  const max = Math.max(1, ...points.flat()) * 1.05;
  const px = (v) => pad + (v / max) * (size - pad - 10);
  const py = (v) => size - pad - (v / max) * (size - pad - 10);
  ctx.strokeStyle = '#888';
  ctx.lineWidth = 1;
  ctx.beginPath();
  ctx.moveTo(px(0), py(0));
  ctx.lineTo(px(max), py(0));
  ctx.moveTo(px(0), py(0));
  ctx.lineTo(px(0), py(max));
  ctx.stroke();
  ctx.setLineDash([4, 4]);
  ctx.beginPath();
  ctx.moveTo(px(0), py(0));
  ctx.lineTo(px(max), py(max));
  ctx.stroke();
  ctx.setLineDash([]);
  ctx.fillStyle = '#333';
  ctx.font = '11px system-ui, sans-serif';
  ctx.textAlign = 'center';
  ctx.fillText(`${baseline} cost (m)`, size / 2 + pad / 2, size - 8);
  ctx.fillText(`0`, px(0), py(0) + 14);
  ctx.fillText(`${max.toFixed(0)}`, px(max) - 8, py(0) + 14);
  ctx.save();
  ctx.translate(12, size / 2 - pad / 2);
  ctx.rotate(-Math.PI / 2);
  ctx.fillText('LSP-GNN cost (m)', 0, 0);
  ctx.restore();
  // Costs are sums of f32 steps: two routes that differ only in float rounding (1e-6 cells on a
  // 200-cell path) are a tie, not a win.
  const compare = (x, y) => (Math.abs(x - y) <= 1e-6 * Math.max(x, y) ? 0 : Math.sign(y - x));
  let better = 0;
  for (const [x, y] of points) {
    better += compare(x, y) < 0 ? 1 : 0;
    ctx.fillStyle = ['rgba(20, 120, 60, 0.8)', 'rgba(60, 60, 60, 0.8)', 'rgba(200, 50, 50, 0.8)'][compare(x, y) + 1];
    ctx.beginPath();
    ctx.arc(px(x), py(y), 3.5, 0, 2 * Math.PI);
    ctx.fill();
  }
  const caption = document.createElement('figcaption');
  caption.textContent = `LSP-GNN vs ${baseline}: cheaper in ${better} of ${points.length} trials (points below the diagonal)`;
  figure.dataset.points = String(points.length);
  figure.append(canvas, caption);
  return figure;
}
