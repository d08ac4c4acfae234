// The watched trials, off the main thread: the sessions step here and every step's record goes to
// the page, which keeps them all (the timeline), so a slow planning step never blocks the page.
// The page runs one such worker per planner, so the planners step in parallel; every reply
// carries the `generation` of the load it answers, so the page can drop replies to an old load.
//   in:  { type: 'init', module }           the compiled wasm module (shared with the page)
//        { type: 'load', json, like, planners, graph }
//        { type: 'step', steps, graph }     up to `steps` steps of every running trial
//        { type: 'compare', planner }       from now on, the other learned model predicts the
//                                           subgoals of `planner` too (for the explanation)
//   out: { type: 'loaded', panels: [{ planner, error } | { planner, width, height, truth, goal }] }
//        { type: 'steps', steps: [[record]], trajectories: { planner: Float32Array }, done }
//            after every load (one step: the start) and every step request; a record per
//            running trial per step, see `record`
//        { type: 'error', message }
import { init, Trial, World } from 'lsp-gnn';

let ready = null;
let sessions = [];
let generation = 0;

/** `[{ x, y }, …]` as `[x0, y0, x1, y1, …]`, for transfer. */
const flat = (points) => Float32Array.from(points.flatMap((p) => [p.x, p.y]));

/** What the page needs of one trial after one step; `revealed` lists the cells first seen then. */
function record({ planner, session }, graph) {
  const revealed = session.revealedCells();
  // What drawOverlay draws; the skeleton graph LSP-GNN's model read only when it is drawn.
  const { trajectory, ...overlay } = session.overlay({ graph: graph && planner === 'lsp-gnn' });
  return {
    planner,
    revealed,
    revealedCount: revealed.length,
    frontier: session.frontierCells(),
    subgoals: session.subgoals(),
    explanation: session.explanation(),
    overlay,
    robot: overlay.robot,
    stats: session.stats(),
    trajectoryLength: trajectory.length / 2,
  };
}

function send(steps) {
  const trajectories = Object.fromEntries(sessions.map((s) => [s.planner, flat(s.session.trajectory())]));
  const done = sessions.every((s) => s.session.stats().done);
  const buffers = steps.flatMap((records) =>
    records.flatMap((r) => [
      r.revealed.buffer,
      r.frontier.buffer,
      r.overlay.route.buffer,
      r.overlay.subgoals.buffer,
      r.overlay.graphEdges.buffer,
      r.overlay.graphNodes.buffer,
    ]),
  );
  buffers.push(...Object.values(trajectories).map((t) => t.buffer));
  self.postMessage({ type: 'steps', generation, steps, trajectories, done }, buffers);
}

/** The other learned planner's model predicts the same subgoals, for the explanation panel. */
function compare(planner, session) {
  const other = { 'lsp-gnn': 'lsp-local', 'lsp-local': 'lsp-gnn' }[planner];
  if (!other) return;
  try {
    session.compareWith(other);
  } catch {
    // No embedded model of the other planner for this map: the panel shows one opinion.
  }
}

self.onmessage = async ({ data }) => {
  try {
    if (data.type === 'init') {
      ready = init(data.module);
      return;
    }
    await ready;
    if (data.type === 'load') {
      generation = data.generation;
      for (const s of sessions) s.session.free();
      sessions = [];
      const panels = [];
      for (const planner of data.planners) {
        try {
          const session = new Trial(World.fromJson(data.json, { like: data.like }), { planner });
          // LSP-Local's model is cheap beside LSP-GNN's; the reverse is asked for on demand.
          if (planner === 'lsp-gnn') compare(planner, session);
          sessions.push({ planner, session });
          panels.push({
            planner,
            width: session.width,
            height: session.height,
            truth: session.trueMap(),
            goal: session.goal(),
          });
        } catch (error) {
          panels.push({ planner, error: error.message });
        }
      }
      self.postMessage({ type: 'loaded', generation, panels });
      send([sessions.map((s) => record(s, data.graph))]);
    } else if (data.type === 'compare') {
      const found = sessions.find((s) => s.planner === data.planner);
      if (found) compare(found.planner, found.session);
    } else if (data.type === 'step') {
      const steps = [];
      for (let k = 0; k < data.steps; k++) {
        const running = sessions.filter((s) => !s.session.stats().done);
        if (running.length === 0) break;
        for (const s of running) s.session.step();
        steps.push(running.map((s) => record(s, data.graph)));
      }
      send(steps);
    }
  } catch (error) {
    self.postMessage({ type: 'error', generation, message: error instanceof Error ? error.message : String(error) });
  }
};
