// The JavaScript face of lsp-gnn: option objects with defaults, typed errors, iterators and a
// batch runner over the wasm bindings. Every algorithm runs in Rust; this file only adapts.

/** Every error thrown by this package: the message names the problem. */
export class LspGnnError extends Error {
  constructor(message, options) {
    super(message, options);
    this.name = 'LspGnnError';
  }
}

let bindings = null;

/** Called once by the entry point (index.js or node.js) with the initialised wasm module. */
export function bind(wasm) {
  bindings = wasm;
}

function wasm() {
  if (!bindings) throw new LspGnnError('lsp-gnn is not initialised: call `await init()` first');
  return bindings;
}

/** Runs `fn`, turning whatever the wasm side throws into an LspGnnError with its message. */
function guard(fn) {
  try {
    return fn();
  } catch (error) {
    if (error instanceof LspGnnError) throw error;
    const message = error instanceof Error ? error.message : String(error);
    throw new LspGnnError(message, { cause: error });
  }
}

function checkSeed(seed, what = 'seed') {
  if (!Number.isSafeInteger(seed) || seed < 0)
    throw new LspGnnError(`${what} ${seed} is not an integer between 0 and 2^53`);
  return seed;
}

function checkOneOf(value, allowed, what) {
  if (!allowed.includes(value))
    throw new LspGnnError(`${what} ${JSON.stringify(value)} is not one of ${allowed.join(', ')}`);
  return value;
}

function checkBytes(value, what) {
  if (!(value instanceof Uint8Array))
    throw new LspGnnError(`${what} must be a Uint8Array (got ${value === null ? 'null' : typeof value})`);
  return value;
}

function checkText(value, what) {
  if (typeof value !== 'string')
    throw new LspGnnError(`${what} must be a string (got ${value === null ? 'null' : typeof value})`);
  return value;
}

/** Names of the map generators: `'jintersection'`, `'hallway'`, `'university'`, `'random'`. */
export function environments() {
  return wasm().environments();
}

/** The embedded University Building floors: the amrl floors, then the paper's MIT floors. */
export function universityFloors() {
  return wasm().universityFloors();
}

/** Names of the planners: `'known'`, `'optimistic'`, `'lsp-oracle'`, `'lsp-gnn'`, `'lsp-local'`. */
export function planners() {
  return wasm().planners();
}

/**
 * The cells of a map in the JSON map format, one code per cell row-major (see `CellCode`), without
 * checking that the map can be run (an editor loads maps whose start is still in a wall).
 */
export function mapCells(text) {
  checkText(text, 'map');
  return guard(() => wasm().mapCells(text));
}

/** Cell codes of `World.cells()` and `Trial.partialMap()`. */
export const CellCode = Object.freeze({ unknown: 0, wall: 1, hallway: 2, room: 3, red: 4, blue: 5, door: 6 });

/** Robot of the university floors (the environment imported floor plans are like). */
const FLOOR_ENV = 'university';

/**
 * A true map with a start and a goal: generated from a seed or read from a map file. Worlds are
 * plain data (the JSON map text); they hold no wasm memory.
 */
export class World {
  #json;
  #info;
  #generated;

  /** Use the static constructors. */
  constructor(json, env, generated) {
    this.#json = json;
    this.env = env;
    this.#generated = generated;
    this.#info = guard(() => wasm().mapInfo(json, wasm().robotConfig(env ?? undefined).inflation_m));
  }

  /** The world of generator `env` for `seed` (the same world natively, in Node and in browsers). */
  static generate(env, seed) {
    checkOneOf(env, environments(), 'environment');
    checkSeed(seed);
    const json = guard(() => wasm().generateMap(env, seed));
    return new World(json, env, { env, seed });
  }

  /**
   * A world from the JSON map format (text). `like` names the environment the map resembles: its
   * robot and its trained models are used (default: no models; a learned planner then needs one).
   */
  static fromJson(text, options = {}) {
    checkText(text, 'map');
    const like = options.like === undefined ? undefined : checkOneOf(options.like, environments(), 'like');
    return new World(text, like, null);
  }

  /** The world of `seed` on the embedded University Building floor `name` (`universityFloors()`). */
  static onFloor(name, seed) {
    checkText(name, 'floor name');
    checkSeed(seed);
    const json = guard(() => wasm().floorWorldMap(name, seed));
    return new World(json, FLOOR_ENV, null);
  }

  /**
   * A floor plan image: a semantic floor plan (the MIT floors' palette) keeps its classes and
   * 0.1 m pixels; any other PNG is dark = wall, `pixelM` metres per pixel (default 0.05).
   */
  static fromPng(bytes, options = {}) {
    checkBytes(bytes, 'png');
    return World.#floor('png', bytes, undefined, options);
  }

  /** A ROS map_server map: the PGM image bytes and its YAML text. */
  static fromRos(pgm, yaml, options = {}) {
    checkBytes(pgm, 'pgm');
    checkText(yaml, 'yaml');
    return World.#floor('ros', pgm, yaml, options);
  }

  /** An amrl vector map (JSON text: an array of wall segments in metres). */
  static fromVectorMap(text, options = {}) {
    checkText(text, 'vector map');
    return World.#floor('vectormap', new TextEncoder().encode(text), undefined, options);
  }

  static #floor(format, bytes, yaml, options) {
    const seed = checkSeed(options.seed ?? 0);
    const pixelM = options.pixelM;
    if (pixelM !== undefined && !(typeof pixelM === 'number' && Number.isFinite(pixelM) && pixelM > 0)) {
      throw new LspGnnError(`pixelM ${pixelM} is not a positive number of metres`);
    }
    const json = guard(() => wasm().floorMap(format, bytes, yaml, pixelM, seed));
    return new World(json, FLOOR_ENV, null);
  }

  get width() {
    return this.#info.width;
  }
  get height() {
    return this.#info.height;
  }
  /** Metres per cell. */
  get resolution() {
    return this.#info.resolution;
  }
  /** `{ x, y, heading }`, cell units. */
  get start() {
    return { ...this.#info.start };
  }
  /** `{ x, y }`, cell units. */
  get goal() {
    return { x: this.#info.goal.x, y: this.#info.goal.y };
  }
  /** Length of the shortest start→goal path in the true map, cells. */
  get shortestPathCells() {
    return this.#info.shortestPathCells;
  }
  /** The seed and generator, for generated worlds. */
  get generated() {
    return this.#generated ? { ...this.#generated } : null;
  }

  /** One code per cell, row-major (see `CellCode`). */
  cells() {
    return guard(() => wasm().mapCells(this.#json));
  }

  /** The world in the JSON map format. */
  toJson() {
    return this.#json;
  }
}

function flatPoints(values) {
  const points = [];
  for (let i = 0; i + 1 < values.length; i += 2) points.push({ x: values[i], y: values[i + 1] });
  return points;
}

function configOf(robot) {
  if (robot === undefined) return undefined;
  if (robot === null || typeof robot !== 'object')
    throw new LspGnnError('robot must be an object like { rangeM, stepM }');
  const keys = {
    beams: 'beams',
    rangeM: 'range_m',
    stepM: 'step_m',
    inflationM: 'inflation_m',
    budgetFactor: 'budget_factor',
  };
  for (const key of Object.keys(robot)) {
    if (!(key in keys))
      throw new LspGnnError(`robot option ${JSON.stringify(key)} is not one of ${Object.keys(keys).join(', ')}`);
  }
  const config = {};
  for (const [key, name] of Object.entries(keys)) if (robot[key] !== undefined) config[name] = robot[key];
  return config;
}

/**
 * One robot driving one planner through one world. Holds wasm memory: call `free()` (or use
 * `using trial = new Trial(...)`) when done.
 */
export class Trial {
  #session;

  /**
   * @param world a World
   * @param options `{ planner = 'lsp-gnn', model, robot }`: `model` the bytes of an ONNX model for
   *   a learned planner (instead of the embedded one); `robot` overrides the robot (all fields
   *   optional; the defaults are the environment's).
   */
  constructor(world, options = {}) {
    if (!(world instanceof World))
      throw new LspGnnError('the first argument must be a World (World.generate, World.fromJson, …)');
    const { planner = 'lsp-gnn', model, robot } = options;
    checkOneOf(planner, planners(), 'planner');
    if (model !== undefined) checkBytes(model, 'model');
    const partial = configOf(robot);
    const session = guard(() => {
      const w = wasm();
      const generated = world.generated;
      // A robot override starts from the environment's robot.
      let config;
      if (partial !== undefined) {
        config = { ...w.robotConfig(world.env ?? undefined), ...partial };
      }
      if (generated) {
        return model === undefined
          ? new w.Session(generated.env, generated.seed, planner, config)
          : w.Session.withModel(generated.env, generated.seed, planner, model, config);
      }
      return w.Session.fromMap(world.toJson(), planner, config, world.env, model);
    });
    this.#session = session;
    this.world = world;
    this.planner = planner;
  }

  #live() {
    if (!this.#session) throw new LspGnnError('this trial was freed');
    return this.#session;
  }

  /** One step: plan, move, observe. Returns the stats after it. */
  step() {
    const s = this.#live();
    return guard(() => {
      s.step();
      return s.stats();
    });
  }

  /** Steps until the trial ends (or `maxSteps` more steps); `onStep(stats)` after each step. */
  run(options = {}) {
    const { maxSteps = Infinity, onStep } = options;
    if (!(typeof maxSteps === 'number' && maxSteps >= 0))
      throw new LspGnnError(`maxSteps ${maxSteps} is not a number ≥ 0`);
    if (onStep !== undefined && typeof onStep !== 'function') throw new LspGnnError('onStep must be a function');
    const s = this.#live();
    if (!onStep && maxSteps === Infinity) return guard(() => s.run(undefined));
    let stats = this.stats();
    for (let i = 0; i < maxSteps && !stats.done; i++) {
      stats = this.step();
      if (onStep) onStep(stats);
    }
    return stats;
  }

  /** Iterates the steps: `for (const stats of trial.steps()) …` until the trial ends. */
  *steps() {
    while (!this.stats().done) yield this.step();
  }

  /** `{ planner, steps, costCells, costM, done, success, failure, shortestPathCells, budgetCells, estimateFailures, estimateError }`. */
  stats() {
    const s = this.#live();
    return guard(() => s.stats());
  }
  /** Grid columns. */
  get width() {
    return this.#live().width;
  }
  /** Grid rows. */
  get height() {
    return this.#live().height;
  }
  /** Metres per cell. */
  get resolution() {
    return this.#live().resolution;
  }
  /** What the robot has seen, one code per cell (see `CellCode`). */
  partialMap() {
    const s = this.#live();
    return guard(() => s.partialMap());
  }
  /** The true map, one code per cell. */
  trueMap() {
    const s = this.#live();
    return guard(() => s.trueMap());
  }
  /** `{ x, y, heading }` (cell units, radians). */
  robot() {
    const s = this.#live();
    return guard(() => s.robot());
  }
  /** `{ x, y }`. */
  goal() {
    const s = this.#live();
    const g = guard(() => s.goal());
    return { x: g.x, y: g.y };
  }
  /** The positions passed so far, start first. */
  trajectory() {
    const s = this.#live();
    return flatPoints(guard(() => s.trajectory()));
  }
  /** The cells of the last plan's route, from the robot. */
  plannedPath() {
    const s = this.#live();
    return flatPoints(guard(() => s.plannedPath()));
  }
  /** The frontier subgoals of the last plan with their predicted properties. */
  subgoals() {
    const s = this.#live();
    return guard(() => s.subgoals());
  }
  /** The skeleton graph: for LSP-GNN the one its model read at the last plan, else the current observation's. */
  graph() {
    const s = this.#live();
    const g = guard(() => s.graph());
    return { nodes: g.nodes, edges: g.edges.map(([a, b, length]) => ({ a, b, length })) };
  }

  /**
   * What `drawOverlay` draws at the current step, as flat Float32Arrays of cell coordinates:
   * `{ route, trajectory, subgoals, graphEdges, graphNodes, robot, goal }`; the graph only with
   * `{ graph: true }` (LSP-GNN's own, else computed from the current observation).
   */
  overlay({ graph = false } = {}) {
    const s = this.#live();
    return guard(() => s.overlayScene(Boolean(graph)));
  }

  /** Why the LSP planner chose its current target (paper Eq. 2); null for the other planners. */
  explanation() {
    const s = this.#live();
    return guard(() => s.explanation());
  }
  /** From the next step on, the embedded model of `planner` also predicts this planner's subgoals. */
  compareWith(planner) {
    const s = this.#live();
    guard(() => s.compareWith(planner));
  }
  /**
   * The trial drawn by the library's own renderer (the CLI's pictures): RGBA bytes of
   * `width · scale` × `height · scale` pixels. `layers`: names among truth, partial, frontiers,
   * subgoals, graph, route, trajectory (default: all).
   */
  render({ scale = 2, layers } = {}) {
    const s = this.#live();
    return guard(() => s.render(scale, layers));
  }
  /** Draws the trial into a canvas or OffscreenCanvas (sized to fit), as `render` pictures it. */
  draw(canvas, { scale = 2, layers } = {}) {
    const s = this.#live();
    if (typeof canvas?.getContext !== 'function')
      throw new LspGnnError('draw needs a canvas or an OffscreenCanvas (got something without getContext)');
    const [width, height] = [this.width * scale, this.height * scale];
    if (canvas.width !== width) canvas.width = width;
    if (canvas.height !== height) canvas.height = height;
    const context = canvas.getContext('2d');
    if (!context) throw new LspGnnError('draw: the canvas has no 2D context');
    guard(() => s.draw(context, scale, layers));
  }
  /** Row-major indices of the frontier cells behind the last plan's subgoals. */
  frontierCells() {
    const s = this.#live();
    return guard(() => s.frontierCells());
  }
  /** Row-major indices of the cells the last observation revealed. */
  revealedCells() {
    const s = this.#live();
    return guard(() => s.revealedCells());
  }

  /** Frees the wasm memory; the trial cannot be used afterwards. */
  free() {
    if (this.#session) {
      this.#session.free();
      this.#session = null;
    }
  }

  [Symbol.dispose]() {
    this.free();
  }
}

/** Cell indices as a Float64Array: each must be a whole number ≥ 0 (the wasm side checks). */
function cellList(value, what) {
  if (!(Array.isArray(value) || ArrayBuffer.isView(value)))
    throw new LspGnnError(`${what} must be an array of cell indices (got ${value === null ? 'null' : typeof value})`);
  return Float64Array.from(value);
}

/** The 2D context of a canvas or OffscreenCanvas (resized to `width × height`), or a context itself. */
function contextOf(target, width, height, what) {
  let context = target;
  if (typeof target?.getContext === 'function') {
    if (target.width !== width) target.width = width;
    if (target.height !== height) target.height = height;
    context = target.getContext('2d');
  }
  if (!context || typeof context.putImageData !== 'function')
    throw new LspGnnError(`${what} needs a canvas, an OffscreenCanvas or a 2D context`);
  return context;
}

/**
 * Draws map cells (codes as `mapCells` gives them, `width` a row) in the library's colours, one
 * pixel per cell, into a canvas (resized to the map) or a 2D context.
 */
export function drawCells(target, cells, width) {
  checkBytes(cells, 'cells');
  if (!Number.isSafeInteger(width) || width <= 0) throw new LspGnnError(`width ${width} is not a whole number > 0`);
  const context = contextOf(target, width, Math.ceil(cells.length / width), 'drawCells');
  guard(() => wasm().drawCells(context, cells, width));
}

/** Flat numbers (coordinates) as a Float32Array; none when absent. */
function floatList(value, what) {
  if (value === undefined || value === null) return new Float32Array(0);
  if (!(Array.isArray(value) || ArrayBuffer.isView(value)))
    throw new LspGnnError(`${what} must be a flat array of numbers (got ${typeof value})`);
  return value instanceof Float32Array ? value : Float32Array.from(value);
}

/**
 * Draws the line and marker layers of one step (graph, route, subgoals, trajectory, goal, robot),
 * as the library's renderer defines them, over what a canvas (or its 2D context) already shows,
 * at the canvas's resolution so they keep their size at any zoom. `scene`: what
 * `trial.overlay()` gives — `{ route, trajectory, subgoals, graphEdges, graphNodes, robot, goal }`,
 * flat cell coordinates (subgoals as `[x, y, ps, target]` fours, graph edges as `[x0, y0, x1, y1]`)
 * — plus `view: { scale, x, y, unit }` (a cell point p drawn at `p · scale + (x, y)` pixels, one
 * unit `unit` pixels; markers are 5–9 units), and optionally `layers` and `trajectoryLength`.
 */
export function drawOverlay(target, scene) {
  const context = typeof target?.getContext === 'function' ? target.getContext('2d') : target;
  if (!context || typeof context.arc !== 'function')
    throw new LspGnnError('drawOverlay needs a canvas, an OffscreenCanvas or a 2D context');
  if (typeof scene !== 'object' || scene === null) throw new LspGnnError('drawOverlay needs a scene object');
  const { route, trajectory, subgoals, graphEdges, graphNodes, layers, robot, goal, trajectoryLength, view } = scene;
  const arrays = [
    floatList(route, 'route'),
    floatList(trajectory, 'trajectory'),
    floatList(subgoals, 'subgoals'),
    floatList(graphEdges, 'graphEdges'),
    floatList(graphNodes, 'graphNodes'),
  ];
  guard(() => wasm().drawOverlay(context, ...arrays, { layers, robot, goal, trajectoryLength, view }));
}

/**
 * The map layers (truth, partial, frontiers) of one trial at any step, one pixel per cell, drawn
 * by the library's renderer and kept between paints: moving to another step repaints only the
 * cells seen in between and the two frontiers. What the page's panels and timeline draw with.
 */
export class MapImage {
  #image;

  /** `cells`: the true map's cell codes (`trial.trueMap()`), `width` cells a row. */
  constructor(cells, width) {
    checkBytes(cells, 'cells');
    if (!Number.isSafeInteger(width) || width <= 0) throw new LspGnnError(`width ${width} is not a whole number > 0`);
    this.#image = guard(() => new (wasm().MapImage)(cells, width));
    this.width = width;
    this.height = cells.length / width;
  }

  #live() {
    if (!this.#image) throw new LspGnnError('this map image was freed');
    return this.#image;
  }

  /** Records the next step (step 0 first): the cells its observation revealed. */
  record(revealed) {
    const image = this.#live();
    const cells = cellList(revealed, 'revealed');
    guard(() => image.record(cells));
  }

  /** Steps recorded. */
  get steps() {
    return this.#live().steps;
  }

  /** Paints recorded `step` with `layers` and that step's `frontier` cells; true if a pixel changed. */
  paint(step, { layers, frontier = [] } = {}) {
    const image = this.#live();
    if (!Number.isSafeInteger(step) || step < 0) throw new LspGnnError(`step ${step} is not a whole number ≥ 0`);
    const cells = cellList(frontier, 'frontier');
    return guard(() => image.paint(step, layers, cells));
  }

  /** Puts the pixels changed since the last `put` into a canvas (sized to the map) or its 2D context. */
  put(target) {
    const image = this.#live();
    const context = contextOf(target, this.width, this.height, 'put');
    guard(() => image.put(context));
  }

  /** RGBA bytes of the whole image. */
  rgba() {
    return guard(() => this.#live().rgba());
  }

  /** Frees the wasm memory; the image cannot be used afterwards. */
  free() {
    if (this.#image) {
      this.#image.free();
      this.#image = null;
    }
  }

  [Symbol.dispose]() {
    this.free();
  }
}

/**
 * Runs every planner on the worlds of seeds `[from, to)` of an environment, one trial at a time,
 * yielding to the event loop between trials so pages stay responsive.
 * @returns `{ env, seeds, trials: [{ seed, planner, success, steps, costCells, costM }], summary }`
 */
export async function runBatch(options) {
  if (options === null || typeof options !== 'object')
    throw new LspGnnError('runBatch needs an options object { env, seeds, planners }');
  const {
    env,
    seeds,
    planners: names = ['known', 'optimistic', 'lsp-local', 'lsp-gnn'],
    robot,
    onProgress,
    signal,
  } = options;
  checkOneOf(env, environments(), 'environment');
  if (!Array.isArray(seeds) || seeds.length !== 2) throw new LspGnnError('seeds must be [from, to)');
  const [from, to] = [checkSeed(seeds[0], 'seeds[0]'), checkSeed(seeds[1], 'seeds[1]')];
  if (to <= from) throw new LspGnnError(`the seed range [${from}, ${to}) is empty`);
  if (!Array.isArray(names) || names.length === 0) throw new LspGnnError('planners must be a non-empty array');
  for (const name of names) checkOneOf(name, planners(), 'planner');
  if (onProgress !== undefined && typeof onProgress !== 'function')
    throw new LspGnnError('onProgress must be a function');
  const total = (to - from) * names.length;
  const trials = [];
  for (let seed = from; seed < to; seed++) {
    // A seed whose world or trial cannot be built is that seed's failure; the batch carries on.
    let world = null;
    let notBuilt = null;
    try {
      world = World.generate(env, seed);
    } catch (error) {
      if (!(error instanceof LspGnnError)) throw error;
      notBuilt = `not run: ${error.message}`;
    }
    for (const planner of names) {
      if (signal?.aborted) throw new LspGnnError('the batch was cancelled', { cause: signal.reason });
      let stats = null;
      let failure = notBuilt;
      if (world) {
        try {
          const trial = new Trial(world, { planner, robot });
          try {
            stats = trial.run();
          } finally {
            trial.free();
          }
        } catch (error) {
          if (!(error instanceof LspGnnError)) throw error;
          failure = `not run: ${error.message}`;
        }
      }
      const record = stats
        ? {
            seed,
            planner,
            success: stats.success,
            failure: stats.failure,
            steps: stats.steps,
            costCells: stats.costCells,
            costM: stats.costM,
          }
        : { seed, planner, success: false, failure, steps: 0, costCells: 0, costM: 0 };
      trials.push(record);
      if (onProgress) onProgress({ done: trials.length, total, trial: record });
      await new Promise((resolve) => setTimeout(resolve, 0));
    }
  }
  const summary = {};
  for (const planner of names) {
    const mine = trials.filter((t) => t.planner === planner);
    const ok = mine.filter((t) => t.success);
    summary[planner] = {
      trials: mine.length,
      successes: ok.length,
      averageCostM: ok.length ? ok.reduce((sum, t) => sum + t.costM, 0) / ok.length : null,
    };
  }
  return { env, seeds: [from, to], trials, summary };
}
