// The map being edited: cells (codes as the package's CellCode), start, goal, resolution, and
// an undo history. Parsing and validation are the package's; this file only holds and writes.

/** Cell codes (as `CellCode` of the npm package) and their characters in the JSON map format. */
export const CODES = { unknown: 0, wall: 1, hallway: 2, room: 3, red: 4, blue: 5 };
const CHARS = ['?', '#', '.', 'r', 'R', 'B', 'D'];
const HISTORY = 100;
/** Largest grid the editor creates (the page stays smooth up to about this many cells). */
export const MAX_EDIT_CELLS = 400 * 400;

export class MapModel {
  constructor({ width, height, resolution, cells, start, goal, like }) {
    this.width = width;
    this.height = height;
    this.resolution = resolution;
    this.cells = cells;
    this.start = { x: start.x, y: start.y, heading: start.heading ?? 0 };
    this.goal = { x: goal.x, y: goal.y };
    /** The environment whose models and robot the learned planners use on this map. */
    this.like = like;
    this.undoStack = [];
    this.redoStack = [];
    this.version = 0;
  }

  /** An empty room: walls around free hallway, start and goal in opposite corners. */
  static blank(width, height, resolution, like) {
    if (!Number.isInteger(width) || !Number.isInteger(height) || width < 5 || height < 5) {
      throw new Error(`a grid needs whole sizes of at least 5 × 5 cells (got ${width} × ${height})`);
    }
    if (width * height > MAX_EDIT_CELLS) {
      throw new Error(`a ${width} × ${height} grid has more than the ${MAX_EDIT_CELLS} cells the editor handles`);
    }
    if (!(resolution > 0 && resolution <= 5))
      throw new Error(`resolution ${resolution} m is not between 0 and 5 m per cell`);
    const cells = new Uint8Array(width * height).fill(CODES.hallway);
    for (let x = 0; x < width; x++) {
      cells[x] = CODES.wall;
      cells[(height - 1) * width + x] = CODES.wall;
    }
    for (let y = 0; y < height; y++) {
      cells[y * width] = CODES.wall;
      cells[y * width + width - 1] = CODES.wall;
    }
    return new MapModel({
      width,
      height,
      resolution,
      cells,
      start: { x: 2.5, y: 2.5 },
      goal: { x: width - 2.5, y: height - 2.5 },
      like,
    });
  }

  /** A map in the JSON map format; `lsp` (the package) parses the cells (so every encoding the format allows works). */
  static fromJson(text, lsp, like) {
    let doc;
    try {
      doc = JSON.parse(text);
    } catch (error) {
      throw new Error(`the map file is not JSON: ${error.message}`);
    }
    if (doc === null || typeof doc !== 'object' || !Array.isArray(doc.rows)) {
      throw new Error('the file is not an lsp-gnn map: it has no "rows" list (see docs/formats.md)');
    }
    const cells = lsp.mapCells(text);
    const height = doc.rows.length;
    const width = cells.length / height;
    return new MapModel({
      width,
      height,
      resolution: doc.resolution ?? 0.4,
      cells,
      start: doc.start,
      goal: doc.goal,
      like,
    });
  }

  /** The map in the JSON map format (one character per cell). */
  toJson() {
    const rows = [];
    for (let y = 0; y < this.height; y++) {
      let row = '';
      for (let x = 0; x < this.width; x++) row += CHARS[this.cells[y * this.width + x]];
      rows.push(row);
    }
    return JSON.stringify({
      format: 'lsp-gnn-map',
      version: 1,
      resolution: this.resolution,
      start: this.start,
      goal: this.goal,
      encoding: 'rows',
      rows,
    });
  }

  /** The map as a ROS map_server pair: a binary PGM (walls 0, free 254, unknown 205) and its YAML. */
  toRos(name) {
    const header = new TextEncoder().encode(`P5\n${this.width} ${this.height}\n255\n`);
    const pgm = new Uint8Array(header.length + this.cells.length);
    pgm.set(header);
    for (let i = 0; i < this.cells.length; i++) {
      const c = this.cells[i];
      pgm[header.length + i] = c === CODES.wall ? 0 : c === CODES.unknown ? 205 : 254;
    }
    const yaml = `image: ${name}.pgm\nresolution: ${this.resolution}\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n`;
    return { pgm, yaml };
  }

  index(x, y) {
    return x >= 0 && y >= 0 && x < this.width && y < this.height ? y * this.width + x : -1;
  }

  /** Call before a change the user may undo (one stroke, one rectangle, one drag). */
  checkpoint() {
    this.undoStack.push(this.snapshot());
    if (this.undoStack.length > HISTORY) this.undoStack.shift();
    this.redoStack.length = 0;
  }

  snapshot() {
    return { cells: this.cells.slice(), start: { ...this.start }, goal: { ...this.goal } };
  }

  restore(s) {
    this.cells = s.cells;
    this.start = s.start;
    this.goal = s.goal;
    this.version++;
  }

  undo() {
    const s = this.undoStack.pop();
    if (!s) return false;
    this.redoStack.push(this.snapshot());
    this.restore(s);
    return true;
  }

  redo() {
    const s = this.redoStack.pop();
    if (!s) return false;
    this.undoStack.push(this.snapshot());
    this.restore(s);
    return true;
  }

  /** Paints a square brush of `size` cells centred on (x, y). */
  paint(x, y, code, size = 1) {
    const r0 = -Math.floor((size - 1) / 2);
    for (let dy = r0; dy < r0 + size; dy++) {
      for (let dx = r0; dx < r0 + size; dx++) {
        const i = this.index(x + dx, y + dy);
        if (i >= 0) this.cells[i] = code;
      }
    }
    this.version++;
  }

  /** Paints the cells of the segment (x0, y0)–(x1, y1) (Bresenham) with the brush. */
  line(x0, y0, x1, y1, code, size = 1) {
    const dx = Math.abs(x1 - x0),
      dy = -Math.abs(y1 - y0);
    const sx = x0 < x1 ? 1 : -1,
      sy = y0 < y1 ? 1 : -1;
    let err = dx + dy;
    for (;;) {
      this.paint(x0, y0, code, size);
      if (x0 === x1 && y0 === y1) break;
      const e2 = 2 * err;
      if (e2 >= dy) {
        err += dy;
        x0 += sx;
      }
      if (e2 <= dx) {
        err += dx;
        y0 += sy;
      }
    }
  }

  /** Paints the outline of the rectangle with corners (x0, y0) and (x1, y1). */
  rectangle(x0, y0, x1, y1, code, size = 1) {
    this.line(x0, y0, x1, y0, code, size);
    this.line(x1, y0, x1, y1, code, size);
    this.line(x1, y1, x0, y1, code, size);
    this.line(x0, y1, x0, y0, code, size);
  }

  clear() {
    this.cells.fill(CODES.hallway);
    for (let x = 0; x < this.width; x++) {
      this.cells[x] = CODES.wall;
      this.cells[(this.height - 1) * this.width + x] = CODES.wall;
    }
    for (let y = 0; y < this.height; y++) {
      this.cells[y * this.width] = CODES.wall;
      this.cells[y * this.width + this.width - 1] = CODES.wall;
    }
    this.version++;
  }

  /** Moves the start or the goal to the centre of cell (x, y). */
  place(which, x, y) {
    if (this.index(x, y) < 0) return;
    if (which === 'start') this.start = { x: x + 0.5, y: y + 0.5, heading: this.start.heading };
    else this.goal = { x: x + 0.5, y: y + 0.5 };
    this.version++;
  }

  count(code) {
    let n = 0;
    for (const c of this.cells) n += c === code ? 1 : 0;
    return n;
  }
}
