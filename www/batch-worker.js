// Runs batch trials off the main thread: { module, env, planners, first, count } in (`module`: the
// page's compiled wasm), one message per finished trial out (a seed whose world cannot be built is
// a failed trial, `not run: …`), then { type: 'done' }. Cancelling terminates the worker.
import { init, Trial, World } from 'lsp-gnn';

self.onmessage = async ({ data }) => {
  try {
    await init(data.module);
    const { env, planners, first, count } = data;
    const total = count * planners.length;
    let finished = 0;
    for (let seed = first; seed < first + count; seed++) {
      for (const planner of planners) {
        // A seed whose world cannot be built is that trial's failure; the batch carries on.
        let session;
        try {
          session = new Trial(World.generate(env, seed), { planner });
        } catch (error) {
          finished++;
          self.postMessage({
            type: 'trial',
            finished,
            total,
            trial: {
              seed,
              planner,
              success: false,
              failure: `not run: ${error instanceof Error ? error.message : String(error)}`,
              steps: 0,
              costCells: 0,
              costM: 0,
              shortestPathCells: null,
            },
          });
          continue;
        }
        try {
          const s = session.run();
          finished++;
          self.postMessage({
            type: 'trial',
            finished,
            total,
            trial: {
              seed,
              planner,
              success: s.success,
              failure: s.failure ?? null,
              steps: s.steps,
              costCells: s.costCells,
              costM: s.costM,
              shortestPathCells: s.shortestPathCells,
            },
          });
        } finally {
          session.free();
        }
      }
    }
    self.postMessage({ type: 'done' });
  } catch (error) {
    self.postMessage({ type: 'error', message: error instanceof Error ? error.message : String(error) });
  }
};
