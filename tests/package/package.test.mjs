// The installed package, as a user's project sees it: `import … from 'lsp-gnn'` resolves to the
// packed tarball in node_modules (scripts/test-package.mjs copies this file into a temporary
// project). Expectations come from the maps themselves (hand-made maps, invariants), not from
// recorded outputs.
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import {
  init,
  environments,
  planners,
  universityFloors,
  World,
  Trial,
  MapImage,
  drawCells,
  runBatch,
  CellCode,
  LspGnnError,
} from 'lsp-gnn';

const SHARED_MAPS = process.env.LSP_GNN_SHARED_MAPS;

before(async () => {
  await init();
});

/** A hand-made map: a corridor with a side room; start left, goal right. */
const CORRIDOR = JSON.stringify({
  format: 'lsp-gnn-map',
  version: 1,
  resolution: 0.4,
  start: { x: 2.5, y: 3.5, heading: 0 },
  goal: { x: 37.5, y: 3.5 },
  rows: [
    '#'.repeat(40),
    ...Array.from({ length: 6 }, () => `#${'.'.repeat(38)}#`),
    `#${'#'.repeat(15)}rrrr${'#'.repeat(19)}#`,
    `#${'#'.repeat(15)}rrrr${'#'.repeat(19)}#`,
    '#'.repeat(40),
  ],
});

test('init is idempotent and the names are the documented ones', async () => {
  await init();
  assert.deepEqual(environments(), ['jintersection', 'hallway', 'university', 'random']);
  assert.deepEqual(planners(), ['known', 'optimistic', 'lsp-oracle', 'lsp-gnn', 'lsp-local']);
});

test('every environment and planner reaches the goal, no planner beating Known', () => {
  for (const env of environments()) {
    const world = World.generate(env, 2);
    assert.deepEqual(world.generated, { env, seed: 2 });
    const costs = {};
    for (const planner of ['known', 'optimistic', 'lsp-local', 'lsp-gnn']) {
      const trial = new Trial(world, { planner });
      const stats = trial.run();
      assert.equal(stats.success, true, `${env} ${planner}: ${stats.failure}`);
      assert.equal(stats.estimateFailures, 0, `${env} ${planner}: ${stats.estimateError}`);
      assert.ok(
        stats.budgetCells > 30 * world.shortestPathCells,
        `${env} ${planner}: budget ${stats.budgetCells} ≤ 30 × ${world.shortestPathCells}`,
      );
      const end = trial.trajectory().at(-1);
      assert.ok(Math.hypot(end.x - world.goal.x, end.y - world.goal.y) < 1e-3, `${env} ${planner} ends at the goal`);
      costs[planner] = stats.costCells;
      trial.free();
    }
    // Known plans on the true map: the others can only tie or travel further (2% slack for the
    // discrete motion along different routes).
    for (const planner of ['optimistic', 'lsp-local', 'lsp-gnn']) {
      assert.ok(costs[planner] >= 0.98 * costs.known, `${env}: ${planner} ${costs[planner]} < known ${costs.known}`);
    }
    assert.ok(
      costs.known >= world.shortestPathCells * 0.98,
      `${env}: known ${costs.known} below the shortest path ${world.shortestPathCells}`,
    );
  }
});

test('a generated world is the same on every call (determinism)', () => {
  const a = World.generate('hallway', 11).toJson();
  assert.equal(World.generate('hallway', 11).toJson(), a);
  assert.notEqual(World.generate('hallway', 12).toJson(), a);
  const run = () => {
    const trial = new Trial(World.generate('jintersection', 5), { planner: 'lsp-gnn' });
    const result = [trial.run(), trial.trajectory()];
    trial.free();
    return result;
  };
  assert.deepEqual(run(), run());
});

test('a hand-made JSON map: size, cells, and the known cost is the straight corridor', () => {
  const world = World.fromJson(CORRIDOR);
  assert.equal(world.width, 40);
  assert.equal(world.height, 10);
  assert.equal(world.resolution, 0.4);
  const cells = world.cells();
  assert.equal(cells.length, 400);
  assert.equal(cells[0], CellCode.wall);
  assert.equal(cells[1 * 40 + 1], CellCode.hallway);
  assert.equal(cells[7 * 40 + 16], CellCode.room);
  assert.deepEqual(world.start, { x: 2.5, y: 3.5, heading: 0 });
  assert.deepEqual(World.fromJson(world.toJson()).cells(), cells);
  const trial = new Trial(world, { planner: 'known' });
  const stats = trial.run();
  assert.equal(stats.success, true);
  // Straight along the corridor: 35 cells (the last step snaps onto the goal).
  assert.ok(Math.abs(stats.costCells - 35) < 0.5, `known travelled ${stats.costCells} cells`);
  assert.ok(Math.abs(stats.costM - 0.4 * stats.costCells) < 1e-6 * stats.costM);
  trial.free();
});

test('a learned planner on a drawn map needs `like` or a model; with `like` it reaches the goal', () => {
  assert.throws(() => new Trial(World.fromJson(CORRIDOR), { planner: 'lsp-gnn' }), LspGnnError);
  const trial = new Trial(World.fromJson(CORRIDOR, { like: 'hallway' }), { planner: 'lsp-gnn' });
  assert.equal(trial.run().success, true);
  trial.free();
});

test('steps(), run({ maxSteps, onStep }) and the views agree', () => {
  const trial = new Trial(World.generate('jintersection', 4), { planner: 'lsp-gnn' });
  const seen = [];
  const after5 = trial.run({ maxSteps: 5, onStep: (s) => seen.push(s.steps) });
  assert.deepEqual(seen, [1, 2, 3, 4, 5]);
  assert.equal(after5.steps, 5);
  const trajectory = trial.trajectory();
  assert.deepEqual(trajectory[0], { x: trial.world.start.x, y: trial.world.start.y });
  assert.ok(trajectory.length >= 6, 'a point per step at least');
  const subgoals = trial.subgoals();
  assert.ok(subgoals.length > 0, 'the goal is not in sight after 5 steps: there are frontiers');
  for (const s of subgoals) {
    assert.ok(s.ps >= 0 && s.ps <= 1 && s.rs >= 0 && s.re >= 0, JSON.stringify(s));
  }
  assert.equal(subgoals.filter((s) => s.order === 0).length, 1, 'exactly one current target');
  const graph = trial.graph();
  assert.equal(graph.nodes.filter((n) => n.kind === 'goal').length, 1);
  for (const e of graph.edges) assert.ok(e.a < graph.nodes.length && e.b < graph.nodes.length && e.length > 0);
  const partial = trial.partialMap();
  const truth = trial.trueMap();
  assert.equal(partial.length, trial.width * trial.height);
  for (let i = 0; i < partial.length; i++) {
    if (partial[i] !== CellCode.unknown) assert.equal(partial[i], truth[i], `cell ${i}: seen differs from the truth`);
  }
  let last;
  for (const stats of trial.steps()) last = stats;
  assert.equal(last.done, true);
  assert.equal(last.success, true);
  trial.free();
  assert.throws(() => trial.stats(), /freed/);
});

test('explanation(): Eq. 2 costs consistent with symmetric distances; compareWith adds the other model', () => {
  // At J-Intersection's fork there are two subgoals A and B. Eq. 2 for "A then B" is
  // D_A + ps_A·rs_A + (1 − ps_A)·(re_A + D_AB + ps_B·rs_B + (1 − ps_B)·re_B); solving both
  // alternatives for the distance between the two subgoals must give the same D_AB = D_BA.
  const trial = new Trial(World.generate('jintersection', 0), { planner: 'lsp-gnn' });
  trial.compareWith('lsp-local');
  let e = null;
  for (let i = 0; i < 60 && !trial.stats().done; i++) {
    trial.step();
    const now = trial.explanation();
    if (now?.alternatives.length === 2) {
      e = now;
      break;
    }
  }
  assert.ok(e, 'the fork: two subgoals');
  const byId = new Map(trial.subgoals().map((s) => [s.id, s]));
  const term = (s) => s.ps * s.rs + (1 - s.ps) * s.re;
  const between = ({ first, order, expectedCost }) => {
    const [a, b] = [byId.get(first), byId.get(order[1])];
    return (expectedCost - a.distance - a.ps * a.rs) / (1 - a.ps) - a.re - term(b);
  };
  const [x, y] = e.alternatives;
  assert.ok(Math.abs(between(x) - between(y)) < 1e-3 * Math.max(1, between(x)), `${between(x)} vs ${between(y)}`);
  assert.ok(between(x) > 0, 'the subgoals are apart');
  assert.equal(e.order[0], trial.subgoals().find((s) => s.order === 0).id);
  assert.ok(x.expectedCost <= y.expectedCost);
  for (const s of trial.subgoals()) assert.ok(s.second && s.second.ps >= 0 && s.second.ps <= 1, 'LSP-Local answered');
  assert.ok(trial.revealedCells().every((c) => c < trial.width * trial.height));
  assert.throws(() => trial.compareWith('known'), /learned planner/);
  trial.free();
  const known = new Trial(World.generate('jintersection', 0), { planner: 'known' });
  known.step();
  assert.equal(known.explanation(), null);
  known.free();
});

test('render(): the library picture, layer by layer; bad options are errors', () => {
  const trial = new Trial(World.generate('hallway', 3), { planner: 'lsp-gnn' });
  trial.run({ maxSteps: 10 });
  const scale = 2;
  const all = trial.render({ scale });
  assert.equal(all.length, 4 * trial.width * scale * trial.height * scale);
  const at = (image, cell) => {
    const [x, y] = [cell % trial.width, Math.floor(cell / trial.width)];
    const i = 4 * (y * scale * trial.width * scale + x * scale);
    return Array.from(image.slice(i, i + 3));
  };
  const frontier = trial.subgoals().length ? trial.render({ scale, layers: ['partial', 'frontiers'] }) : null;
  const plain = trial.render({ scale, layers: ['partial'] });
  assert.ok(frontier, 'frontiers after 10 steps');
  let orange = 0;
  for (let c = 0; c < trial.width * trial.height; c++) {
    const a = at(frontier, c);
    if (a.join() === '255,150,0') {
      orange++;
      assert.notDeepEqual(at(plain, c), [255, 150, 0], 'the orange comes from the frontier layer');
    }
  }
  assert.ok(orange > 0, 'frontier cells are painted');
  assert.throws(() => trial.render({ scale: 0 }), /scale 0/);
  assert.throws(() => trial.render({ layers: ['fog'] }), /unknown layer "fog"/);
  trial.free();
});

test("MapImage: the kept map at every step, back and forth, is the renderer's map; bad input is an error", () => {
  const trial = new Trial(World.generate('hallway', 4), { planner: 'lsp-gnn' });
  const layers = ['truth', 'partial', 'frontiers'];
  const image = new MapImage(trial.trueMap(), trial.width);
  const renders = [];
  const markers = [];
  const frontiers = [];
  const keep = () => {
    image.record(trial.revealedCells());
    frontiers.push(trial.frontierCells());
    renders.push(trial.render({ scale: 1, layers }));
    markers.push([trial.robot(), trial.goal()]);
  };
  keep();
  for (let k = 0; k < 30; k++) {
    trial.step();
    keep();
  }
  assert.equal(image.steps, 31);
  const compare = (step) => {
    image.paint(step, { layers, frontier: frontiers[step] });
    const got = image.rgba();
    let compared = 0;
    for (let c = 0; c < trial.width * trial.height; c++) {
      const [x, y] = [(c % trial.width) + 0.5, Math.floor(c / trial.width) + 0.5];
      // The renderer draws the robot and the goal on top; MapImage holds the map layers only.
      if (markers[step].some((p) => Math.hypot(p.x - x, p.y - y) < 3)) continue;
      for (let b = 0; b < 4; b++) assert.equal(got[4 * c + b], renders[step][4 * c + b], `step ${step}, cell ${c}`);
      compared++;
    }
    assert.ok(compared > 0.9 * trial.width * trial.height);
  };
  for (const step of [0, 1, 2, 10, 30, 7, 0, 29, 15]) compare(step);
  assert.equal(image.paint(15, { layers, frontier: frontiers[15] }), false, 'nothing changes on a repaint');
  assert.throws(() => image.paint(31, { layers }), /step 31 is not recorded/);
  assert.throws(() => image.paint(0, { layers: ['fog'] }), /unknown layer "fog"/);
  assert.throws(() => image.record([trial.width * trial.height]), /outside/);
  assert.throws(() => image.record([-1]), /-1 is not a cell index/);
  assert.throws(() => image.put({}), /canvas/);
  assert.throws(() => new MapImage(new Uint8Array(10), 3), /do not make rows of 3/);
  assert.throws(() => new MapImage(Uint8Array.of(9), 1), /cell code 9/);
  assert.throws(() => drawCells({}, trial.trueMap(), trial.width), /drawCells needs a canvas/);
  assert.throws(() => drawCells(null, new Uint8Array(5), 0), /width 0/);
  image.free();
  assert.throws(() => image.steps, /freed/);
  trial.free();
});

test('Symbol.dispose frees a trial', () => {
  const trial = new Trial(World.generate('jintersection', 1), { planner: 'optimistic' });
  trial[Symbol.dispose]();
  assert.throws(() => trial.step(), /freed/);
});

test('robot overrides: a shorter laser sees less after the first step', () => {
  const world = World.generate('hallway', 3);
  const seen = (robot) => {
    const trial = new Trial(world, { planner: 'optimistic', robot });
    trial.step();
    const known = trial.partialMap().filter((c) => c !== CellCode.unknown).length;
    trial.free();
    return known;
  };
  assert.ok(seen({ rangeM: 4 }) < seen({ rangeM: 12 }));
  assert.throws(() => new Trial(world, { robot: { rangeM: -1 } }), /range/);
  assert.throws(() => new Trial(world, { robot: { speed: 2 } }), /speed/);
});

test('a user-supplied model: a corrupt one is refused with a message', () => {
  const world = World.generate('jintersection', 0);
  assert.throws(() => new Trial(world, { planner: 'lsp-gnn', model: new Uint8Array([1, 2, 3, 4]) }), LspGnnError);
  assert.throws(() => new Trial(world, { planner: 'optimistic', model: new Uint8Array(8) }), /takes no model/);
});

test('a ROS map made by hand: a 6 m room, walls all round', () => {
  // 60 × 20 pixels at 0.1 m: black border 1 px, white inside.
  const [w, h] = [60, 20];
  const pixels = new Uint8Array(w * h).map((_, i) => {
    const [x, y] = [i % w, Math.floor(i / w)];
    return x === 0 || y === 0 || x === w - 1 || y === h - 1 ? 0 : 254;
  });
  const header = new TextEncoder().encode(`P5\n${w} ${h}\n255\n`);
  const pgm = new Uint8Array([...header, ...pixels]);
  const yaml =
    'image: corridor.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n';
  // Too small for a start and goal 40 m apart: they are the farthest pair found instead.
  const world = World.fromRos(pgm, yaml);
  assert.equal(world.width, 40);
  assert.ok(world.shortestPathCells * world.resolution > 4, `start-goal ${world.shortestPathCells} cells`);
  const trial = new Trial(world, { planner: 'lsp-gnn' });
  assert.equal(trial.run().success, true);
  trial.free();
  assert.throws(() => World.fromRos(pgm.subarray(0, 30), yaml), /pgm|PGM|truncated|short/i);
  assert.throws(() => World.fromRos(pgm, yaml.replace('resolution: 0.1', 'resolution: -1')), /resolution/);
  assert.throws(() => World.fromRos(pgm, 'resolution: 0.1\n'), /image/);
});

test('real floors: the ROS GDC2 map and an amrl vector map give walkable worlds', () => {
  assert.ok(SHARED_MAPS, 'LSP_GNN_SHARED_MAPS names the directory of ../shared/maps');
  const pgm = new Uint8Array(readFileSync(`${SHARED_MAPS}/ros-gdc2/2.pgm`));
  const yaml = readFileSync(`${SHARED_MAPS}/ros-gdc2/2.yaml`, 'utf8');
  const vectorMap = readFileSync(`${SHARED_MAPS}/amrl-vectormaps/AHG1.vectormap.json`, 'utf8');
  for (const world of [World.fromRos(pgm, yaml, { seed: 1 }), World.fromVectorMap(vectorMap, { seed: 1 })]) {
    assert.equal(world.env, 'university');
    assert.equal(world.resolution, 0.15);
    assert.ok(world.shortestPathCells * world.resolution >= 40, `start-goal ${world.shortestPathCells} cells`);
    const cells = world.cells();
    assert.ok(cells.includes(CellCode.hallway) && cells.includes(CellCode.room), 'labelled hallway and room');
    const trial = new Trial(world, { planner: 'known' });
    assert.equal(trial.run().success, true);
    trial.free();
  }
  assert.notEqual(
    World.fromVectorMap(vectorMap, { seed: 1 }).toJson(),
    World.fromVectorMap(vectorMap, { seed: 2 }).toJson(),
  );
});

test('the MIT floors: embedded, and a semantic PNG keeps its classes (doors included)', () => {
  const floors = universityFloors();
  assert.equal(floors.length, 21 + 49);
  assert.ok(floors.includes('GDC1') && floors.includes('MIT-10-0') && floors.includes('MIT-W51-4'));
  const world = World.onFloor('MIT-10-0', 4);
  assert.equal(world.resolution, 0.15);
  const metres = world.shortestPathCells * world.resolution;
  assert.ok(metres >= 20 && metres <= 45, `start-goal ${metres} m on a semantic floor (20 to 45 m)`);
  assert.ok(world.cells().includes(CellCode.door), 'doors labelled');
  assert.throws(
    () => World.onFloor('MIT-99-9', 0),
    (e) => e instanceof LspGnnError && /unknown floor "MIT-99-9"/.test(e.message),
  );
  assert.ok(SHARED_MAPS, 'LSP_GNN_SHARED_MAPS names the directory of ../shared/maps');
  const png = new Uint8Array(readFileSync(`${SHARED_MAPS}/mit-floorplans/10-0.png`));
  const imported = World.fromPng(png, { seed: 4, pixelM: 0.05 });
  assert.equal(imported.toJson(), world.toJson(), 'the file reads as the embedded floor, whatever pixelM says');
  const trial = new Trial(imported, { planner: 'lsp-gnn' });
  assert.equal(trial.run().success, true);
  trial.free();
});

test('bad input is an LspGnnError naming the problem', () => {
  const cases = [
    [() => World.generate('mars', 1), /environment "mars"/],
    [() => World.generate('hallway', -1), /seed -1/],
    [() => World.generate('hallway', 1.5), /seed 1.5/],
    [() => World.fromJson('{"format": "lsp-gnn-map"'), /JSON|EOF|line/i],
    [() => World.fromJson(CORRIDOR.replace('"x":37.5', '"x":0.5')), /goal/],
    [() => World.fromJson(CORRIDOR, { like: 'moon' }), /like "moon"/],
    [() => World.fromJson(42), /map must be a string/],
    [() => World.fromPng(new Uint8Array([137, 80, 78, 71])), /png/i],
    [() => World.fromPng(new Uint8Array(10), { pixelM: 0 }), /pixelM 0/],
    [() => World.fromVectorMap('[{"p0": 1}]'), /vectormap/i],
    [() => new Trial({}, {}), /World/],
    [() => new Trial(World.generate('hallway', 1), { planner: 'dijkstra' }), /planner "dijkstra"/],
    [() => new Trial(World.generate('hallway', 1), { model: 'file.onnx' }), /model must be a Uint8Array/],
  ];
  for (const [run, message] of cases) {
    assert.throws(run, (error) => error instanceof LspGnnError && message.test(error.message), String(run));
  }
  // And the module still works afterwards.
  assert.equal(new Trial(World.generate('jintersection', 0), { planner: 'known' }).run().success, true);
});

test('runBatch: progress, summary from the trials, and cancellation', async () => {
  const progress = [];
  const batch = await runBatch({
    env: 'jintersection',
    seeds: [0, 3],
    planners: ['known', 'lsp-gnn'],
    onProgress: (p) => progress.push(p.done),
  });
  assert.deepEqual(progress, [1, 2, 3, 4, 5, 6]);
  assert.equal(batch.trials.length, 6);
  for (const planner of ['known', 'lsp-gnn']) {
    const mine = batch.trials.filter((t) => t.planner === planner);
    assert.equal(batch.summary[planner].successes, 3);
    const mean = mine.reduce((s, t) => s + t.costM, 0) / 3;
    assert.ok(Math.abs(batch.summary[planner].averageCostM - mean) < 1e-9);
  }
  // Each batch trial is the trial run on its own.
  const alone = new Trial(World.generate('jintersection', 1), { planner: 'lsp-gnn' });
  assert.equal(alone.run().costCells, batch.trials.find((t) => t.seed === 1 && t.planner === 'lsp-gnn').costCells);
  alone.free();
  const controller = new AbortController();
  const cancelled = runBatch({
    env: 'jintersection',
    seeds: [0, 50],
    planners: ['known'],
    signal: controller.signal,
    onProgress: () => controller.abort(),
  });
  await assert.rejects(cancelled, /cancelled/);
  await assert.rejects(runBatch({ env: 'jintersection', seeds: [5, 5] }), /empty/);
});
