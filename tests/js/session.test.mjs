// The built node package (pkg-node, from `npm run build:node`) runs trials from JavaScript and
// reproduces the native results of tests/fixtures/parity.json exactly.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';

const require = createRequire(import.meta.url);
const lsp = require('../../pkg-node/lsp_gnn.js');
const fixture = JSON.parse(readFileSync(new URL('../fixtures/parity.json', import.meta.url), 'utf8'));

/** FNV-1a over the f32 bit patterns (little-endian), as tests/support/fingerprint.rs. */
function fingerprint(points) {
  let hash = 0xcbf29ce484222325n;
  for (const byte of new Uint8Array(Float32Array.from(points).buffer)) {
    hash = ((hash ^ BigInt(byte)) * 0x100000001b3n) & 0xffffffffffffffffn;
  }
  return hash.toString(16).padStart(16, '0');
}

test('a trial runs to the goal with the native cost and trajectory', () => {
  assert.equal(fingerprint([]), 'cbf29ce484222325');
  for (const t of fixture.trials) {
    const session = new lsp.Session(t.env, t.seed, t.planner, undefined);
    const stats = session.run(undefined);
    const what = `${t.env} ${t.seed} ${t.planner}`;
    assert.equal(stats.success, t.success, what);
    assert.equal(stats.steps, t.steps, what);
    assert.equal(stats.costCells, t.cost_cells, what);
    assert.equal(stats.planner, t.planner);
    const trajectory = session.trajectory();
    assert.equal(trajectory.length / 2, t.trajectory_points, what);
    assert.equal(fingerprint(trajectory), t.trajectory_fingerprint, `${what}: the trajectory differs from native`);
    session.free();
  }
});

test('maps, partial maps and trajectories have consistent shapes', () => {
  const session = new lsp.Session('hallway', 4, 'optimistic', undefined);
  const cells = session.width * session.height;
  assert.equal(session.trueMap().length, cells);
  const before = session.partialMap().filter((c) => c !== 0).length;
  assert.ok(before > 0, 'the first scan reveals cells');
  for (let i = 0; i < 20; i++) session.step();
  const after = session.partialMap().filter((c) => c !== 0).length;
  assert.ok(after > before, 'moving reveals more');
  const trajectory = session.trajectory();
  // One point per waypoint passed (at least one per step), the start first.
  assert.ok(trajectory.length >= 2 * 21 && trajectory.length % 2 === 0);
  let length = 0;
  for (let i = 2; i < trajectory.length; i += 2)
    length += Math.hypot(trajectory[i] - trajectory[i - 2], trajectory[i + 1] - trajectory[i - 1]);
  assert.ok(Math.abs(length - session.stats().costCells) < 1e-3, 'the trajectory is as long as the cost');
  const robot = session.robot();
  assert.equal(robot.x, trajectory[trajectory.length - 2]);
  assert.ok(session.plannedPath().length >= 2);
  // Revealed cells agree with the true map.
  const partial = session.partialMap(),
    truth = session.trueMap();
  for (let i = 0; i < cells; i++) if (partial[i] !== 0) assert.equal(partial[i], truth[i]);
  session.free();
});

test('lsp-oracle exposes its subgoals with properties and the chosen order', () => {
  const session = new lsp.Session('hallway', 5, 'lsp-oracle', undefined);
  for (let i = 0; i < 5; i++) session.step();
  const subgoals = session.subgoals();
  assert.ok(subgoals.length >= 1);
  const targets = subgoals.filter((s) => s.order === 0);
  assert.equal(targets.length, 1, 'exactly one subgoal is the current target');
  for (const s of subgoals) {
    assert.ok(s.ps === 0 || s.ps === 1, 'the oracle knows');
    assert.ok(s.rs >= 0 && s.re >= 0 && s.cells >= 1);
    assert.ok(s.x >= 0 && s.x <= session.width && s.y >= 0 && s.y <= session.height);
  }
  assert.equal(targets[0].ps, 1, 'perfect predictions aim at a subgoal that leads to the goal');
  // The frontier cells are those the subgoals stand for (in the subgoals' order), each a cell of
  // the map.
  const frontier = session.frontierCells();
  assert.equal(
    frontier.length,
    subgoals.reduce((n, s) => n + s.cells, 0),
  );
  // The planned route ends in one of the target subgoal's frontier cells (where the way on to
  // the goal is shortest, not necessarily its representative cell), by octile steps between
  // cell centres.
  const path = session.plannedPath();
  const first = subgoals.indexOf(targets[0]);
  const start = subgoals.slice(0, first).reduce((n, s) => n + s.cells, 0);
  const own = frontier.slice(start, start + targets[0].cells);
  const [ex, ey] = [path[path.length - 2], path[path.length - 1]];
  assert.ok(
    own.some((c) => (c % session.width) + 0.5 === ex && Math.floor(c / session.width) + 0.5 === ey),
    `route ends at (${ex}, ${ey}), outside the target's ${own.length} cells`,
  );
  for (let i = 2; i < path.length; i += 2) {
    const step = Math.hypot(path[i] - path[i - 2], path[i + 1] - path[i - 1]);
    assert.ok(Math.abs(step - 1) < 1e-9 || Math.abs(step - Math.SQRT2) < 1e-9, `step ${step}`);
  }
  assert.ok(frontier.every((c) => c < session.width * session.height));
  assert.deepEqual(new lsp.Session('hallway', 5, 'known', undefined).subgoals(), []);
});

test('the graph of an observation: goal node last and joined to all, edges in range', () => {
  const session = new lsp.Session('jintersection', 0, 'optimistic', undefined);
  for (let i = 0; i < 40; i++) session.step();
  const { nodes, edges } = session.graph();
  const goal = nodes.length - 1;
  assert.equal(nodes[goal].kind, 'goal');
  assert.equal(edges.filter(([a, b]) => a === goal || b === goal).length, goal);
  for (const [a, b, length] of edges) assert.ok(a < nodes.length && b < nodes.length && length >= 0);
  // At the fork: two subgoals (left and right) and the coloured hook end behind.
  assert.equal(nodes.filter((n) => n.kind === 'subgoal').length, 2);
  assert.ok(nodes.some((n) => n.kind === 'structural' && (n.class === 'red' || n.class === 'blue')));
});

test('a map exported as JSON runs again; bad inputs throw readable errors', () => {
  const json = lsp.generateMap('jintersection', 2);
  const session = lsp.Session.fromMap(json, 'known', undefined);
  assert.equal(session.run(undefined).success, true);
  assert.throws(() => new lsp.Session('maze', 0, 'known', undefined), /unknown environment "maze"/);
  assert.throws(() => new lsp.Session('hallway', -3, 'known', undefined), /seed -3/);
  assert.throws(() => new lsp.Session('hallway', 0, 'teleport', undefined), /unknown planner "teleport"/);
  assert.throws(() => lsp.Session.fromMap('{"rows": [', 'known', undefined), /map file/);
  const map = JSON.parse(json);
  map.goal = { x: 0.5, y: 0.5 };
  assert.throws(() => lsp.validateMap(JSON.stringify(map)), /goal \(0.5, 0.5\) is inside a wall/);
  assert.throws(() => new lsp.Session('hallway', 0, 'known', { step_m: -1 }), /step_m/);
  assert.deepEqual(lsp.environments(), ['jintersection', 'hallway', 'university', 'random']);
  assert.deepEqual(lsp.planners(), ['known', 'optimistic', 'lsp-oracle', 'lsp-gnn', 'lsp-local']);
  // A map file has no environment, so no embedded model to pick.
  assert.throws(() => lsp.Session.fromMap(json, 'lsp-gnn', undefined), /lsp-gnn needs a trained model/);
});

test('bench times every planning step in wasm, stage by stage', () => {
  const report = lsp.bench('jintersection', 'known', 0, 2);
  assert.equal(report.env, 'jintersection');
  assert.equal(report.planner, 'known');
  // Every step but the last move onto the goal plans; the fixture has the native step counts.
  let steps = 0;
  let cells = 0;
  for (const seed of [0, 1]) {
    const s = new lsp.Session('jintersection', seed, 'known', undefined);
    cells += (s.width * s.height) / 2;
    steps += s.run(undefined).steps - 1;
    s.free();
  }
  assert.equal(report.steps, steps);
  assert.equal(report.grid_cells, cells);
  assert.deepEqual(Object.keys(report.stages).sort(), [
    'frontiers',
    'graph',
    'inference',
    'motion',
    'observe',
    'ordering',
    'total',
  ]);
  for (const [name, s] of Object.entries(report.stages)) {
    assert.ok(s.median_ms >= 0 && s.median_ms <= s.p90_ms && s.p90_ms <= s.max_ms, name);
  }
  assert.ok(report.stages.total.max_ms > 0 && report.trials_per_s > 0);
  assert.throws(() => lsp.bench('jintersection', 'known', 3, 3), /empty/);
  assert.throws(() => lsp.bench('maze', 'known', 0, 1), /unknown environment/);
});

test('bench on one named floor times trials on that floor only', () => {
  const report = lsp.bench('university', 'known', 0, 2, 'mit-54-16');
  assert.equal(report.env, 'MIT-54-16');
  // Every seed draws its start and goal on the named floor, so every trial has that grid.
  const robot = lsp.robotConfig('university');
  const info = lsp.mapInfo(lsp.floorWorldMap('MIT-54-16', 0), robot.inflation_m);
  assert.ok(report.steps > 0);
  assert.equal(report.grid_cells, info.width * info.height);
  assert.throws(() => lsp.bench('university', 'known', 0, 1, 'NOPE-1'), /no floor named "NOPE-1"/);
  assert.throws(() => lsp.bench('hallway', 'known', 0, 1, 'MIT-54-16'), /university floor/);
});

test('university floors run in wasm with their own robot', () => {
  const session = new lsp.Session('university', 2, 'known', undefined);
  assert.ok(Math.abs(session.resolution - 0.15) < 1e-6);
  const stats = session.run(undefined);
  assert.ok(stats.success, 'Known reaches the goal');
  // Start and goal are at least 40 m apart along the known shortest path.
  assert.ok(stats.costM >= 40 - 0.2, `${stats.costM} m`);
  session.free();
});

test('a learned planner runs a model given as bytes, and bad bytes are an error', () => {
  const bytes = readFileSync(new URL('../../models/jintersection-gnn.onnx', import.meta.url));
  const given = lsp.Session.withModel('jintersection', 3, 'lsp-gnn', bytes, undefined);
  const embedded = new lsp.Session('jintersection', 3, 'lsp-gnn', undefined);
  // The same model as the embedded one: the same trial.
  assert.deepEqual(given.run(undefined), embedded.run(undefined));
  given.free();
  embedded.free();
  assert.throws(
    () => lsp.Session.withModel('jintersection', 3, 'lsp-gnn', bytes.subarray(0, 100), undefined),
    /lsp-gnn model/,
  );
  assert.throws(() => lsp.Session.withModel('jintersection', 3, 'known', bytes, undefined), /takes no model/);
  // The model the fuzzer found (a graph output no node produces) made tract panic: now an Error,
  // and the module still runs trials.
  const dangling = readFileSync(new URL('../fixtures/fuzz/onnx-dangling-output.onnx', import.meta.url));
  assert.throws(
    () => lsp.Session.withModel('jintersection', 3, 'lsp-gnn', dangling, undefined),
    /graph output "y" is not produced/,
  );
  const after = new lsp.Session('jintersection', 3, 'known', undefined);
  assert.equal(after.run(undefined).success, true);
  after.free();
});

test('every export given wrong types or values throws an Error with a message; the module lives on', () => {
  const map = lsp.generateMap('jintersection', 1);
  const calls = {
    'Session(number env)': () => new lsp.Session(7, 0, 'known', undefined),
    'Session(NaN seed)': () => new lsp.Session('hallway', NaN, 'known', undefined),
    'Session(config number)': () => new lsp.Session('hallway', 0, 'known', 5),
    'Session(huge seed)': () => new lsp.Session('hallway', 2 ** 60, 'known', undefined),
    'Session(config array)': () => new lsp.Session('hallway', 0, 'known', [1, 2]),
    'Session(config unknown key)': () => new lsp.Session('hallway', 0, 'known', { speed: 3 }),
    'Session(config NaN)': () => new lsp.Session('hallway', 0, 'known', { range_m: NaN }),
    'Session(config string field)': () => new lsp.Session('hallway', 0, 'known', { beams: 'many' }),
    'fromMap(object map)': () => lsp.Session.fromMap({ rows: [] }, 'known', undefined),
    'fromMap(unknown env)': () => lsp.Session.fromMap(map, 'known', undefined, 'mars'),
    'fromMap(model for known)': () => lsp.Session.fromMap(map, 'known', undefined, 'jintersection', new Uint8Array(4)),
    'fromMap(corrupt model)': () => lsp.Session.fromMap(map, 'lsp-gnn', undefined, 'jintersection', new Uint8Array(4)),
    'withModel(string model)': () => lsp.Session.withModel('jintersection', 1, 'lsp-gnn', 'model.onnx', undefined),
    'generateMap(NaN seed)': () => lsp.generateMap('hallway', NaN),
    'generateMap(negative seed)': () => lsp.generateMap('hallway', -1),
    'floorMap(unknown format)': () => lsp.floorMap('bmp', new Uint8Array(4), undefined, undefined, 0),
    'floorMap(empty png)': () => lsp.floorMap('png', new Uint8Array(0), undefined, undefined, 0),
    'floorMap(png, negative pixel)': () => lsp.floorMap('png', new Uint8Array(8), undefined, -1, 0),
    'floorMap(ros without yaml)': () => lsp.floorMap('ros', new Uint8Array(8), undefined, undefined, 0),
    'floorMap(vectormap not utf8)': () =>
      lsp.floorMap('vectormap', new Uint8Array([0xff, 0xfe]), undefined, undefined, 0),
    'mapInfo(NaN inflation)': () => lsp.mapInfo(map, NaN),
    'mapInfo(negative inflation)': () => lsp.mapInfo(map, -1),
    'mapInfo(garbage)': () => lsp.mapInfo('][', undefined),
    'mapCells(garbage)': () => lsp.mapCells('{}'),
    'validateMap(garbage)': () => lsp.validateMap('null'),
    'robotConfig(unknown env)': () => lsp.robotConfig('mars'),
    'bench(NaN range)': () => lsp.bench('jintersection', 'known', NaN, 2),
  };
  for (const [name, call] of Object.entries(calls)) {
    let thrown = null;
    try {
      const result = call();
      result?.free?.();
    } catch (error) {
      thrown = error;
    }
    assert.ok(
      thrown instanceof Error,
      `${name}: expected an Error, got ${thrown === null ? 'a result' : String(thrown)}`,
    );
    assert.ok(!(thrown instanceof WebAssembly.RuntimeError), `${name}: a wasm trap (${thrown.message})`);
    assert.ok(thrown.message.length > 10, `${name}: the message "${thrown.message}" says nothing`);
  }
  // After all that the module still runs trials.
  const session = new lsp.Session('jintersection', 1, 'known', undefined);
  assert.equal(session.run(undefined).success, true);
  session.free();
});
