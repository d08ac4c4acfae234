// The watched trials, off the main thread: the sessions step here and each reply carries what the
// page draws, so a slow planning step never blocks the page.
//   in:  { type: 'init', module }           the compiled wasm module (shared with the page)
//        { type: 'load', json, like, planners, graph }
//        { type: 'step', steps, graph }     up to `steps` steps of every running trial
//   out: { type: 'loaded', panels: [{ planner, error } | { planner, width, height, truth }] }
//        { type: 'frame', panels: [snapshot], done }     after every load and step
//        { type: 'error', message }
import init, { Session } from './pkg/lsp_gnn.js';

let ready = null;
let sessions = [];

function snapshot({ planner, session }, graph) {
  const out = {
    planner,
    partial: session.partialMap(),
    frontier: session.frontierCells(),
    subgoals: session.subgoals(),
    path: session.plannedPath(),
    trajectory: session.trajectory(),
    robot: session.robot(),
    goal: session.goal(),
    stats: session.stats(),
  };
  // The skeleton graph is what LSP-GNN reads; it costs a skeletonisation, so only when drawn.
  if (graph && planner === 'lsp-gnn') out.graph = session.graph();
  return out;
}

function frame(graph) {
  const panels = sessions.map((s) => snapshot(s, graph));
  const done = panels.every((p) => p.stats.done);
  self.postMessage(
    { type: 'frame', panels, done },
    panels.flatMap((p) => [p.partial.buffer, p.frontier.buffer, p.path.buffer, p.trajectory.buffer]),
  );
}

self.onmessage = async ({ data }) => {
  try {
    if (data.type === 'init') {
      ready = init({ module_or_path: data.module });
      return;
    }
    await ready;
    if (data.type === 'load') {
      for (const s of sessions) s.session.free();
      sessions = [];
      const panels = [];
      for (const planner of data.planners) {
        try {
          const session = Session.fromMap(data.json, planner, undefined, data.like, undefined);
          sessions.push({ planner, session });
          panels.push({ planner, width: session.width, height: session.height, truth: session.trueMap() });
        } catch (error) {
          panels.push({ planner, error: error.message });
        }
      }
      self.postMessage({ type: 'loaded', panels });
      frame(data.graph);
    } else if (data.type === 'step') {
      for (let k = 0; k < data.steps; k++) {
        let running = false;
        for (const { session } of sessions) if (!session.stats().done) running = session.step() === false || running;
        if (!running) break;
      }
      frame(data.graph);
    }
  } catch (error) {
    self.postMessage({ type: 'error', message: error instanceof Error ? error.message : String(error) });
  }
};
