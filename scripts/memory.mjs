// Peak wasm memory of one trial: `node scripts/memory.mjs [--env E] [--planner P] [--seed S]`
// (after `npm run build:node`). Wasm linear memory only grows, so its size after the run is the
// run's peak; university seed 18 draws the largest floor (GHC2, 699 × 768 cells).
import { createRequire } from 'node:module';
import { parseArgs } from 'node:util';

const { values } = parseArgs({
  options: {
    env: { type: 'string', default: 'university' },
    planner: { type: 'string', default: 'lsp-gnn' },
    seed: { type: 'string', default: '18' },
  },
});
const lsp = createRequire(import.meta.url)('../pkg-node/lsp_gnn.js');
const mib = (bytes) => (bytes / 2 ** 20).toFixed(1);
const before = lsp.memoryBytes();
const session = new lsp.Session(values.env, Number(values.seed), values.planner);
const stats = session.run();
console.log(
  `${values.env} seed ${values.seed}, ${values.planner}, ${session.width} × ${session.height} cells: ` +
    `success ${stats.success}, ${stats.steps} steps; wasm linear memory ${mib(before)} MiB before, ` +
    `${mib(lsp.memoryBytes())} MiB after (the peak); Node RSS ${mib(process.memoryUsage().rss)} MiB`,
);
