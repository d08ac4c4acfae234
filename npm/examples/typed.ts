// Type-checked against the package's declarations (scripts/test-package.mjs runs tsc on it).
import {
  init,
  World,
  Trial,
  runBatch,
  CellCode,
  LspGnnError,
  type BatchResult,
  type Subgoal,
  type TrialStats,
} from 'lsp-gnn';

await init();
const world: World = World.generate('university', 3);
const trial = new Trial(world, { planner: 'lsp-local', robot: { rangeM: 10 } });
const stats: TrialStats = trial.run({ maxSteps: 10, onStep: (s) => console.log(s.steps, s.costM) });
const target: Subgoal | undefined = trial.subgoals().find((s) => s.order === 0);
const unknown: number = trial.partialMap().filter((c) => c === CellCode.unknown).length;
const rooms: number = trial.graph().nodes.filter((n) => n.class === 'room').length;
console.log(stats.success, target?.ps, unknown, rooms, trial.robot().heading);
trial.free();
try {
  World.fromJson('not json');
} catch (error) {
  if (error instanceof LspGnnError) console.log(error.message);
}
const batch: BatchResult = await runBatch({
  env: 'hallway',
  seeds: [0, 2],
  planners: ['optimistic'],
  signal: AbortSignal.timeout(60_000),
});
console.log(batch.summary.optimistic?.averageCostM);
