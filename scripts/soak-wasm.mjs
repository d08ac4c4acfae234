// The soak in wasm: `npm run soak:wasm -- [--env E] [--planners a,b] [--seeds A..B]` runs every
// seed with every planner through the Node build (pkg-node) and reports failures, thrown errors
// (a wasm panic surfaces as one), the worst cost ratio to Known and the longest trial; exit 1 on
// any failure. The same figures as `lsp-gnn soak` natively.
import { createRequire } from 'node:module';
import { parseArgs } from 'node:util';

const { values } = parseArgs({
  options: {
    env: { type: 'string', default: 'random' },
    planners: { type: 'string', default: 'optimistic,lsp-oracle,lsp-local,lsp-gnn' },
    seeds: { type: 'string', default: '0..100' },
  },
});
const match = /^(\d+)\.\.(\d+)$/.exec(values.seeds);
if (!match) throw new Error(`--seeds ${values.seeds}: expected A..B`);
const [a, b] = [Number(match[1]), Number(match[2])];
const lsp = createRequire(import.meta.url)('../pkg-node/lsp_gnn.js');
const planners = ['known', ...values.planners.split(',').filter((p) => p !== 'known')];
const rows = Object.fromEntries(
  planners.map((p) => [p, { trials: 0, failures: [], worst: [0, -1], longest: [0, -1] }]),
);
const started = performance.now();
for (let seed = a; seed < b; seed++) {
  let known = null;
  for (const planner of planners) {
    const row = rows[planner];
    row.trials++;
    let stats;
    try {
      const session = new lsp.Session(values.env, seed, planner, undefined);
      stats = session.run(undefined);
      session.free();
    } catch (error) {
      row.failures.push(`seed ${seed}: threw ${error.message}`);
      continue;
    }
    if (!stats.success) row.failures.push(`seed ${seed}: ${stats.failure}`);
    if (stats.estimateFailures > 0)
      row.failures.push(`seed ${seed}: ${stats.estimateFailures} unusable estimates (${stats.estimateError})`);
    if (planner === 'known') known = stats.costCells;
    const ratio = known ? stats.costCells / known : 0;
    if (ratio > row.worst[0]) row.worst = [ratio, seed];
    if (stats.steps > row.longest[0]) row.longest = [stats.steps, seed];
  }
}
const seconds = (performance.now() - started) / 1000;
console.log(
  `wasm (node ${process.version}), ${values.env}, seeds ${a}..${b}: ${(b - a) * planners.length} trials in ${seconds.toFixed(1)} s`,
);
console.log('planner        trials  failures   worst cost / Known      longest trial');
let failed = 0;
for (const [planner, r] of Object.entries(rows)) {
  console.log(
    `${`${planner.padEnd(14)} ${String(r.trials).padStart(6)} ${String(r.failures.length).padStart(9)}   ${r.worst[0].toFixed(2)}× (seed ${r.worst[1]})`.padEnd(
      60,
    )}${r.longest[0]} steps (seed ${r.longest[1]})`,
  );
  for (const f of r.failures.slice(0, 5)) console.log(`  ${f}`);
  failed += r.failures.length;
}
process.exit(failed ? 1 : 0);
