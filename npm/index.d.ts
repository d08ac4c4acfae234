// Types of the lsp-gnn package: the same API from `import … from 'lsp-gnn'` in browsers and Node.

/**
 * A map generator: J-Intersection, Parallel Hallway, University Building, or random user-like maps
 * (rooms, corridors, narrow gaps, open areas, unreachable pockets; they use the hallway models).
 */
export type Environment = 'jintersection' | 'hallway' | 'university' | 'random';

/**
 * A planner: `known` sees the whole map (the lower bound), `optimistic` treats unknown space as
 * free, `lsp-oracle` is LSP with exact subgoal properties from the true map, `lsp-local` and
 * `lsp-gnn` are LSP with learned properties (local image features / graph neural network).
 */
export type Planner = 'known' | 'optimistic' | 'lsp-oracle' | 'lsp-gnn' | 'lsp-local';

/** The semantic class of a free cell. */
export type SemanticClass = 'hallway' | 'room' | 'red' | 'blue' | 'door';

/** Cell codes in `World.cells()`, `Trial.partialMap()` and `Trial.trueMap()`. */
export declare const CellCode: Readonly<{ unknown: 0; wall: 1; hallway: 2; room: 3; red: 4; blue: 5; door: 6 }>;

/** Every error this package throws; `message` names the problem. */
export declare class LspGnnError extends Error {
  readonly name: 'LspGnnError';
}

/** What `init` accepts instead of the packaged wasm file. */
export type WasmSource = string | URL | Request | Response | BufferSource | WebAssembly.Module;

/**
 * Loads and compiles the wasm module (the models are inside it). Call once and await it before
 * anything else; later calls return the same promise.
 */
export declare function init(input?: WasmSource): Promise<void>;

/** Names of the map generators. */
export declare function environments(): Environment[];
/** The embedded University Building floors: the 21 amrl floors, then the paper's 49 MIT floors (`MIT-<building>-<floor>`). */
export declare function universityFloors(): string[];
/** Names of the planners. */
export declare function planners(): Planner[];
/** The cells of a JSON map, row-major codes, without checking that it can be run (for editors). */
export declare function mapCells(text: string): Uint8Array;

/** A position in cell units (x right, y down). */
export interface Point {
  x: number;
  y: number;
}

/** A position in cell units and a heading in radians. */
export interface Pose extends Point {
  heading: number;
}

/** The robot: every field optional when overriding; the defaults are the environment's. */
export interface RobotOptions {
  /** Laser beams over 360°. */
  beams?: number;
  /** Laser range, metres. */
  rangeM?: number;
  /** Distance driven per step, metres. */
  stepM?: number;
  /** Robot radius: walls are inflated by it, metres. */
  inflationM?: number;
  /** A trial fails after travelling this many times the known shortest path. */
  budgetFactor?: number;
}

/** Options of `World.fromJson`. */
export interface JsonMapOptions {
  /** The environment the map resembles: its robot and trained models are used. */
  like?: Environment;
}

/** Options of the floor plan importers. */
export interface FloorOptions {
  /** Picks the clutter and the start/goal pair (default 0). */
  seed?: number;
}

/** Options of `World.fromPng`. */
export interface PngOptions extends FloorOptions {
  /** Metres per pixel of the image (default 0.05). */
  pixelM?: number;
}

/** How a world was generated. */
export interface Generated {
  env: Environment;
  seed: number;
}

/**
 * A true map with a start and a goal, generated from a seed or read from a map file. Plain data:
 * it holds no wasm memory.
 */
export declare class World {
  private constructor();
  /** The world of generator `env` for `seed`: the same natively, in Node and in browsers. */
  static generate(env: Environment, seed: number): World;
  /** A world in the JSON map format (see the project README). */
  static fromJson(text: string, options?: JsonMapOptions): World;
  /** The world of `seed` on an embedded University Building floor (see `universityFloors`). */
  static onFloor(name: string, seed: number): World;
  /**
   * A floor plan image (PNG bytes): a semantic floor plan (the MIT floors' palette) keeps its
   * classes and 0.1 m pixels; otherwise dark pixels are walls, light pixels free.
   */
  static fromPng(bytes: Uint8Array, options?: PngOptions): World;
  /** A ROS map_server map: the PGM image (P2 or P5) and its YAML text. */
  static fromRos(pgm: Uint8Array, yaml: string, options?: FloorOptions): World;
  /** An amrl vector map: JSON text, an array of wall segments in metres. */
  static fromVectorMap(text: string, options?: FloorOptions): World;

  /** The environment whose robot and models apply, if any. */
  readonly env: Environment | undefined;
  /** Grid columns. */
  readonly width: number;
  /** Grid rows. */
  readonly height: number;
  /** Metres per cell. */
  readonly resolution: number;
  readonly start: Pose;
  readonly goal: Point;
  /** Length of the shortest start-to-goal path in the true map, cells. */
  readonly shortestPathCells: number;
  /** The generator and seed, for generated worlds; null otherwise. */
  readonly generated: Generated | null;
  /** One code per cell, row-major (see `CellCode`). */
  cells(): Uint8Array;
  /** The world in the JSON map format. */
  toJson(): string;
}

/** Options of `new Trial`. */
export interface TrialOptions {
  /** Default `'lsp-gnn'`. */
  planner?: Planner;
  /** ONNX model bytes for `lsp-gnn` or `lsp-local`, instead of the embedded model. */
  model?: Uint8Array;
  /** Robot overrides. */
  robot?: RobotOptions;
}

/** Where a trial stands. */
export interface TrialStats {
  planner: Planner;
  steps: number;
  /** Distance travelled, cells. */
  costCells: number;
  /** Distance travelled, metres. */
  costM: number;
  done: boolean;
  /** Reached the goal. */
  success: boolean;
  /** Why the trial failed, when it did. */
  failure: string | null;
  shortestPathCells: number;
  /** The travel budget, cells: budget_factor × the shortest path plus two tours of the floor; past it the trial fails. */
  budgetCells: number;
  /** Steps whose predictions were unusable (NaN, a failed model) and explored without them. */
  estimateFailures: number;
  /** Why, for the latest such step. */
  estimateError: string | null;
}

/** A frontier subgoal of the last plan and its predicted properties (paper §III). */
export interface Subgoal extends Point {
  id: number;
  /** Probability that the goal is reachable through it. */
  ps: number;
  /** Expected cost of reaching the goal beyond it when it leads there, cells. */
  rs: number;
  /** Expected cost of exploring it and coming back when it does not, cells. */
  re: number;
  /** Place in the chosen visiting order (0 = the current target), or null. */
  order: number | null;
  /** Frontier cells it stands for. */
  cells: number;
  /** Travel distance from the robot through known space, cells. */
  distance: number;
  /** The other learned model's `{ ps, rs, re }` at the same observation, after `compareWith`. */
  second: { ps: number; rs: number; re: number } | null;
}

/** The best visiting order that starts with one subgoal. */
export interface Alternative {
  /** The subgoal id tried first (4294967295: the goal through known space). */
  first: number;
  /** Paper Eq. 2, cells; null when infinite. */
  expectedCost: number | null;
  /** Subgoal ids in visiting order. */
  order: number[];
}

/** A picture's layers and pixels per cell (1–32, default 2). */
export interface DrawOptions {
  scale?: number;
  /** Default: all. */
  layers?: Array<'truth' | 'partial' | 'frontiers' | 'subgoals' | 'graph' | 'route' | 'trajectory'>;
}

/** Why an LSP planner heads for its target (paper Eq. 2). */
export interface Explanation {
  /**
   * The chosen visiting order, subgoal ids; the first is the target. 4294967295 stands for the
   * goal itself: with the goal in known space but a way through unknown space shorter by
   * more than the switch margin, the known route is a sure choice weighed beside the subgoals.
   */
  order: number[];
  /** Eq. 2 for that order, cells; null when infinite. */
  expectedCost: number | null;
  reason: 'cheapest' | 'kept-nothing-new' | 'kept-within-margin' | 'optimistic-within-margin' | 'nearest-fallback';
  /** How much expected cost a switch of target must save, cells. */
  switchMargin: number;
  /** How much more expected cost (a fraction of the cheapest) keeping to Optimistic's way may cost. */
  optimisticMargin: number;
  /** One per searched subgoal, cheapest first. */
  alternatives: Alternative[];
}

/** A node of the skeleton graph. */
export interface GraphNode extends Point {
  kind: 'structural' | 'subgoal' | 'goal';
  /** Semantic class under the node, if it is on free space. */
  class: SemanticClass | null;
  degree: number;
  /** The subgoal it stands for (subgoal nodes). */
  subgoalId: number | null;
  /** Distance to the goal through the partial map, cells. */
  goalDistance: number;
}

/** An edge of the skeleton graph between node indices, with its length in cells. */
export interface GraphEdge {
  a: number;
  b: number;
  length: number;
}

/** The skeleton graph LSP-GNN reads. */
export interface Graph {
  nodes: GraphNode[];
  edges: GraphEdge[];
}

/** Options of `Trial.run`. */
export interface RunOptions {
  /** Stop after this many more steps (default: run to the end). */
  maxSteps?: number;
  /** Called after every step. */
  onStep?: (stats: TrialStats) => void;
}

/**
 * One robot driving one planner through one world. Holds wasm memory: call `free()`, or declare
 * it with `using`.
 */
export declare class Trial {
  constructor(world: World, options?: TrialOptions);
  readonly world: World;
  readonly planner: Planner;
  /** One step: plan, move, observe. */
  step(): TrialStats;
  /** Steps until the trial ends or `maxSteps` more steps have run. */
  run(options?: RunOptions): TrialStats;
  /** The steps one by one until the trial ends. */
  steps(): Generator<TrialStats, void, undefined>;
  stats(): TrialStats;
  readonly width: number;
  readonly height: number;
  /** Metres per cell. */
  readonly resolution: number;
  /** What the robot has seen, one code per cell (see `CellCode`). */
  partialMap(): Uint8Array;
  /** The true map, one code per cell. */
  trueMap(): Uint8Array;
  robot(): Pose;
  goal(): Point;
  /** Positions passed so far, start first. */
  trajectory(): Point[];
  /** Cell centres of the last plan's route, from the robot. */
  plannedPath(): Point[];
  /** Subgoals of the last plan. */
  subgoals(): Subgoal[];
  /** The skeleton graph: for LSP-GNN the one its model read at the last plan, else the current observation's. */
  graph(): Graph;
  /** What `drawOverlay` draws at the current step; the graph only with `{ graph: true }`. */
  overlay(options?: { graph?: boolean }): OverlayGeometry;
  /** Why the LSP planner chose its current target; null for the other planners and without subgoals. */
  explanation(): Explanation | null;
  /** From the next step on, the embedded model of `planner` also predicts this planner's subgoals (`Subgoal.second`). */
  compareWith(planner: 'lsp-gnn' | 'lsp-local'): void;
  /** Row-major indices of the cells the last observation revealed. */
  revealedCells(): Uint32Array;
  /** Row-major indices of the frontier cells behind the last plan's subgoals. */
  frontierCells(): Uint32Array;
  /** The trial drawn by the library's renderer: RGBA bytes, `width · scale` × `height · scale` pixels. */
  render(options?: DrawOptions): Uint8Array;
  /** Draws the trial into a canvas or OffscreenCanvas, sizing it to fit. */
  draw(canvas: HTMLCanvasElement | OffscreenCanvas, options?: DrawOptions): void;
  /** Frees the wasm memory; the trial cannot be used afterwards. */
  free(): void;
  [Symbol.dispose](): void;
}

/** Draws map cells (codes as `mapCells` gives them, `width` a row) in the library's colours, one pixel per cell. */
export declare function drawCells(
  target: HTMLCanvasElement | OffscreenCanvas | CanvasRenderingContext2D | OffscreenCanvasRenderingContext2D,
  cells: Uint8Array,
  width: number,
): void;

/** One step's line and marker layers, as `trial.overlay()` gives them: flat cell coordinates. */
export interface OverlayGeometry {
  /** The planned route, `[x0, y0, x1, y1, …]`. */
  route: Float32Array;
  /** Where the robot has been, `[x0, y0, …]`. */
  trajectory: Float32Array;
  /** `[x, y, ps, target (1 or 0)]` per subgoal. */
  subgoals: Float32Array;
  /** `[x0, y0, x1, y1]` per graph edge (goal edges left out). */
  graphEdges: Float32Array;
  /** `[x, y]` per structural graph node. */
  graphNodes: Float32Array;
  robot: Pose;
  goal: Point;
}

/** What `drawOverlay` draws: the geometry (any part may be left out) and how it lands on the canvas. */
export interface OverlayScene extends Partial<Omit<OverlayGeometry, 'robot' | 'goal'>> {
  robot: Pose;
  goal: Point;
  /** Points of `trajectory` to draw (all when absent). */
  trajectoryLength?: number;
  /** Layers to draw (all when absent); the map layers are ignored here. */
  layers?: DrawOptions['layers'];
  /** A cell point p lands at `p · scale + (x, y)` canvas pixels; one unit (markers are 5–9) is `unit` pixels. */
  view: { scale: number; x: number; y: number; unit: number };
}

/** Draws the graph, route, subgoals, trajectory, goal and robot over what the canvas shows, as the library's renderer defines them. */
export declare function drawOverlay(
  target: HTMLCanvasElement | OffscreenCanvas | CanvasRenderingContext2D | OffscreenCanvasRenderingContext2D,
  scene: OverlayScene,
): void;

/**
 * The map layers (truth, partial, frontiers) of one trial at any step, one pixel per cell, drawn by
 * the library's renderer and kept between paints (the page's panels and timeline draw with it).
 */
export declare class MapImage {
  /** `cells`: the true map's cell codes (`trial.trueMap()`), `width` cells a row. */
  constructor(cells: Uint8Array, width: number);
  readonly width: number;
  readonly height: number;
  /** Steps recorded. */
  readonly steps: number;
  /** Records the next step (step 0 first): the cells its observation revealed. */
  record(revealed: ArrayLike<number>): void;
  /** Paints recorded `step`; true if a pixel changed. Layers other than truth, partial and frontiers are ignored. */
  paint(step: number, options?: { layers?: DrawOptions['layers']; frontier?: ArrayLike<number> }): boolean;
  /** Puts the pixels changed since the last `put` into a canvas (sized to the map) or its 2D context. */
  put(target: HTMLCanvasElement | OffscreenCanvas | CanvasRenderingContext2D | OffscreenCanvasRenderingContext2D): void;
  /** RGBA bytes of the whole image. */
  rgba(): Uint8Array;
  free(): void;
  [Symbol.dispose](): void;
}

/** One finished trial of a batch. */
export interface BatchTrial {
  seed: number;
  planner: Planner;
  success: boolean;
  /** Why the trial failed; `not run: …` when its world or trial could not be built. */
  failure: string | null;
  steps: number;
  costCells: number;
  costM: number;
}

/** Per planner results of a batch. */
export interface BatchSummary {
  trials: number;
  successes: number;
  /** Mean cost of the successful trials, metres; null if none succeeded. */
  averageCostM: number | null;
}

/** Progress of a batch. */
export interface BatchProgress {
  done: number;
  total: number;
  trial: BatchTrial;
}

/** Options of `runBatch`. */
export interface BatchOptions {
  env: Environment;
  /** Seeds `[from, to)`. */
  seeds: [number, number];
  /** Default: known, optimistic, lsp-local, lsp-gnn. */
  planners?: Planner[];
  robot?: RobotOptions;
  onProgress?: (progress: BatchProgress) => void;
  /** Cancels the batch: the promise rejects with an LspGnnError. */
  signal?: AbortSignal;
}

/** The results of a batch. */
export interface BatchResult {
  env: Environment;
  seeds: [number, number];
  trials: BatchTrial[];
  /** Keyed by the planners run. */
  summary: { [planner: string]: BatchSummary };
}

/**
 * Runs each planner on the worlds of seeds `[from, to)`, one trial at a time, yielding to the
 * event loop between trials. A seed whose world cannot be built is a failed trial of every
 * planner (`failure: 'not run: …'`) and the batch carries on.
 */
export declare function runBatch(options: BatchOptions): Promise<BatchResult>;

/** Used by the entry points; not for applications. */
export declare function bind(wasm: unknown): void;
