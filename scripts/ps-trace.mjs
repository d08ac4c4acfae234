// Where a learned planner changed its mind: `node scripts/ps-trace.mjs [--env E] [--seed S]
// [--planner P] [--drop D] [--from A --to B]` (after `npm run build:node`). Runs one trial and
// prints every step at which a subgoal kept its id but its ps fell by more than D (0.5), and,
// for steps A..B, the planner's target and its four most promising subgoals.
import { createRequire } from 'node:module';
import { parseArgs } from 'node:util';

const { values } = parseArgs({
  options: {
    env: { type: 'string', default: 'hallway' },
    seed: { type: 'string', default: '0' },
    planner: { type: 'string', default: 'lsp-gnn' },
    drop: { type: 'string', default: '0.5' },
    from: { type: 'string', default: '0' },
    to: { type: 'string', default: '-1' },
  },
});
const lsp = createRequire(import.meta.url)('../pkg-node/lsp_gnn.js');
const session = new lsp.Session(values.env, Number(values.seed), values.planner);
const [drop, from, to] = [Number(values.drop), Number(values.from), Number(values.to)];
const describe = (s) =>
  `${s.id}@(${s.x.toFixed(0)},${s.y.toFixed(0)}) ps ${s.ps.toFixed(2)} rs ${s.rs.toFixed(0)} re ${s.re.toFixed(0)}`;
let before = new Map();
let step = 0;
while (!session.stats().done) {
  session.step();
  step += 1;
  const subgoals = session.subgoals();
  for (const s of subgoals) {
    const last = before.get(s.id);
    if (last && last.ps - s.ps > drop) {
      console.log(`step ${step}: ${describe(last)} → ps ${s.ps.toFixed(2)} re ${s.re.toFixed(0)}`);
    }
  }
  if (step >= from && step <= to) {
    const target = subgoals.find((s) => s.order === 0);
    const best = [...subgoals].sort((a, b) => b.ps - a.ps).slice(0, 4);
    console.log(`  step ${step} target ${target ? describe(target) : '-'} | ${best.map(describe).join('; ')}`);
  }
  before = new Map(subgoals.map((s) => [s.id, s]));
}
const stats = session.stats();
console.log(
  `${values.env} seed ${values.seed}, ${values.planner}: ${stats.steps} steps, ${stats.costCells.toFixed(1)} cells`,
);
session.free();
