// The map editor: one canvas, a tool, the mouse. Brush tools paint cells while the button is
// down; line and rectangle draw walls from press to release; start and goal follow the mouse.
// Pressing on the start or the goal marker drags it whatever the tool.
import { drawCells } from 'lsp-gnn';
import { CODES } from './map.js';

const BRUSHES = {
  wall: CODES.wall,
  hallway: CODES.hallway,
  room: CODES.room,
  red: CODES.red,
  blue: CODES.blue,
  erase: CODES.unknown,
};

export class Editor {
  /** `onChange(map)` runs after every finished edit. */
  constructor(canvas, onChange) {
    this.canvas = canvas;
    this.onChange = onChange;
    this.map = null;
    this.tool = 'wall';
    this.brush = 1;
    this.drag = null;
    this.pixels = document.createElement('canvas');
    canvas.addEventListener('pointerdown', (e) => this.down(e));
    canvas.addEventListener('pointermove', (e) => this.move(e));
    canvas.addEventListener('pointerup', (e) => this.up(e));
    canvas.addEventListener('pointercancel', (e) => this.up(e));
  }

  setMap(map) {
    this.map = map;
    this.scale = Math.max(1, Math.min(24, Math.floor(1240 / map.width)));
    this.canvas.width = map.width * this.scale;
    this.canvas.height = map.height * this.scale;
    this.pixels.width = map.width;
    this.pixels.height = map.height;
    this.draw();
  }

  cellAt(event) {
    const rect = this.canvas.getBoundingClientRect();
    const x = Math.floor(((event.clientX - rect.left) / rect.width) * this.map.width);
    const y = Math.floor(((event.clientY - rect.top) / rect.height) * this.map.height);
    return { x: Math.max(0, Math.min(this.map.width - 1, x)), y: Math.max(0, Math.min(this.map.height - 1, y)) };
  }

  near(cell, point) {
    return Math.hypot(cell.x + 0.5 - point.x, cell.y + 0.5 - point.y) <= Math.max(1.5, 6 / this.scale);
  }

  down(event) {
    if (!this.map || event.button !== 0) return;
    try {
      this.canvas.setPointerCapture(event.pointerId);
    } catch {
      // A synthetic pointer cannot be captured; drawing still follows it over the canvas.
    }
    const cell = this.cellAt(event);
    this.map.checkpoint();
    let tool = this.tool;
    if (this.near(cell, this.map.start)) tool = 'start';
    else if (this.near(cell, this.map.goal)) tool = 'goal';
    this.drag = { tool, from: cell, last: cell };
    this.apply(cell);
  }

  move(event) {
    if (!this.drag) return;
    const cell = this.cellAt(event);
    if (cell.x === this.drag.last.x && cell.y === this.drag.last.y) return;
    this.apply(cell);
  }

  up() {
    if (!this.drag) return;
    const { tool, from, last } = this.drag;
    if (tool === 'line') this.map.line(from.x, from.y, last.x, last.y, CODES.wall, this.brush);
    if (tool === 'rect') this.map.rectangle(from.x, from.y, last.x, last.y, CODES.wall, this.brush);
    this.drag = null;
    this.draw();
    this.onChange(this.map);
  }

  apply(cell) {
    const { tool, last } = this.drag;
    if (tool in BRUSHES) this.map.line(last.x, last.y, cell.x, cell.y, BRUSHES[tool], this.brush);
    else if (tool === 'start' || tool === 'goal') this.map.place(tool, cell.x, cell.y);
    this.drag.last = cell;
    this.draw();
  }

  draw() {
    const map = this.map;
    if (!map) return;
    drawCells(this.pixels, map.cells, map.width);
    const ctx = this.canvas.getContext('2d');
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(this.pixels, 0, 0, this.canvas.width, this.canvas.height);
    const s = this.scale;
    if (this.drag && (this.drag.tool === 'line' || this.drag.tool === 'rect')) {
      const { from, last } = this.drag;
      ctx.strokeStyle = '#e0a000';
      ctx.lineWidth = 2;
      ctx.setLineDash([4, 3]);
      ctx.beginPath();
      if (this.drag.tool === 'line') {
        ctx.moveTo((from.x + 0.5) * s, (from.y + 0.5) * s);
        ctx.lineTo((last.x + 0.5) * s, (last.y + 0.5) * s);
      } else {
        ctx.rect(
          Math.min(from.x, last.x) * s,
          Math.min(from.y, last.y) * s,
          (Math.abs(last.x - from.x) + 1) * s,
          (Math.abs(last.y - from.y) + 1) * s,
        );
      }
      ctx.stroke();
      ctx.setLineDash([]);
    }
    marker(ctx, map.start, s, '#0b5d2a', 'S');
    marker(ctx, map.goal, s, '#c828c8', 'G');
  }
}

function marker(ctx, p, scale, colour, letter) {
  const r = Math.max(5, Math.min(0.9 * scale, 14));
  ctx.fillStyle = colour;
  ctx.beginPath();
  ctx.arc(p.x * scale, p.y * scale, r, 0, 2 * Math.PI);
  ctx.fill();
  ctx.fillStyle = '#fff';
  ctx.font = `bold ${Math.round(r * 1.3)}px system-ui, sans-serif`;
  ctx.textAlign = 'center';
  ctx.textBaseline = 'middle';
  ctx.fillText(letter, p.x * scale, p.y * scale + 0.5);
}
