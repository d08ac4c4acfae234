import { init, World, Trial, runBatch } from 'lsp-gnn';

await init();
const world = World.generate('hallway', 7);
const trial = new Trial(world, { planner: 'lsp-gnn' });
for (const stats of trial.steps()) {
  const best = trial.subgoals().find((s) => s.order === 0);
  if (best && stats.steps % 25 === 0)
    console.log(`step ${stats.steps}: heading for (${best.x}, ${best.y}), ps = ${best.ps.toFixed(2)}`);
}
const { success, costM } = trial.stats();
console.log(`lsp-gnn ${success ? 'reached the goal' : 'failed'} after ${costM.toFixed(1)} m`);
trial.free();

const batch = await runBatch({
  env: 'jintersection',
  seeds: [0, 3],
  onProgress: (p) => console.log(`trial ${p.done}/${p.total}`),
});
for (const [planner, s] of Object.entries(batch.summary))
  console.log(`${planner}: ${s.successes}/${s.trials} reached, ${s.averageCostM?.toFixed(1)} m on average`);
