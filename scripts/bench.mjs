// Native vs wasm on the same seeds: `npm run bench -- [--env E] [--planner P] [--seeds A..B]`.
// Runs `lsp-gnn bench --json` (release build) and the wasm `bench` under Node (pkg-node), then
// prints both per-stage medians / p90s and the wasm / native ratio. With `--floor F` (names or
// any `--floor` selection, e.g. `all`): one row per university floor, per-step totals. With
// `--rounds K`: K alternating native / wasm runs (a machine whose speed drifts moves both alike),
// each round's per-step medians and ratio, and the median ratio. With `--floor F --svg FILE`: the
// hallway too, and a plot of every row's native and wasm per-step median and p90 against cells.
import { execFileSync } from 'node:child_process';
import { writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { parseArgs } from 'node:util';

const { values } = parseArgs({
  options: {
    env: { type: 'string', default: 'hallway' },
    planner: { type: 'string', default: 'lsp-gnn' },
    seeds: { type: 'string', default: '0..5' },
    floor: { type: 'string' },
    json: { type: 'boolean', default: false },
    rounds: { type: 'string', default: '1' },
    svg: { type: 'string' },
  },
});
const match = /^(\d+)\.\.(\d+)$/.exec(values.seeds);
if (!match) throw new Error(`--seeds ${values.seeds}: expected A..B`);
const [a, b] = [Number(match[1]), Number(match[2])];

const lsp = createRequire(import.meta.url)('../pkg-node/lsp_gnn.js');
const nativeBench = (...args) =>
  JSON.parse(
    execFileSync(
      'cargo',
      [
        'run',
        '--release',
        '--quiet',
        '--',
        'bench',
        '--planner',
        values.planner,
        '--seeds',
        values.seeds,
        '--json',
        ...args,
      ],
      { encoding: 'utf8', stdio: ['ignore', 'pipe', 'inherit'] },
    ),
  );

if (values.floor) {
  const rows = nativeBench('--env', 'university', '--floor', values.floor, '--per-floor').floors.map((native) => {
    const wasm = lsp.bench('university', values.planner, a, b, native.env);
    if (native.steps !== wasm.steps)
      throw new Error(`${native.env}: native took ${native.steps} steps, wasm ${wasm.steps}: the runs differ`);
    return {
      floor: native.env,
      grid_cells: native.grid_cells,
      steps: native.steps,
      native: native.stages.total,
      wasm: wasm.stages.total,
    };
  });
  if (values.svg) {
    const native = nativeBench('--env', 'hallway');
    const wasm = lsp.bench('hallway', values.planner, a, b);
    if (native.steps !== wasm.steps)
      throw new Error(`hallway: native took ${native.steps} steps, wasm ${wasm.steps}: the runs differ`);
    rows.unshift({
      floor: 'hallway',
      grid_cells: native.grid_cells,
      steps: native.steps,
      native: native.stages.total,
      wasm: wasm.stages.total,
    });
    writeFileSync(values.svg, scalingSvg(rows));
  }
  if (values.json) {
    console.log(JSON.stringify({ planner: values.planner, seeds: [a, b], floors: rows }));
  } else {
    console.log(`${values.planner}, seeds ${values.seeds} per floor; per-step total, ms`);
    console.log('floor            cells  steps   native med/p90    wasm med/p90   wasm/native');
    for (const r of rows) {
      const ratio = (r.wasm.median_ms / r.native.median_ms).toFixed(2);
      console.log(
        `${r.floor.padEnd(12)} ${r.grid_cells.toFixed(0).padStart(9)} ${String(r.steps).padStart(6)} ${r.native.median_ms.toFixed(2).padStart(8)} / ${r.native.p90_ms.toFixed(2).padStart(6)} ${r.wasm.median_ms.toFixed(2).padStart(7)} / ${r.wasm.p90_ms.toFixed(2).padStart(6)}   ${ratio}`,
      );
    }
  }
  process.exit(0);
}

const rounds = Number(values.rounds);
if (!Number.isSafeInteger(rounds) || rounds < 1)
  throw new Error(`--rounds ${values.rounds}: expected a whole number ≥ 1`);
if (rounds > 1) {
  const ratios = [];
  for (let k = 0; k < rounds; k++) {
    const n = nativeBench('--env', values.env).stages.total.median_ms;
    const w = lsp.bench(values.env, values.planner, a, b).stages.total.median_ms;
    ratios.push(w / n);
    console.log(
      `round ${k + 1}: native ${n.toFixed(3)} ms, wasm ${w.toFixed(3)} ms per step (median), wasm/native ${(w / n).toFixed(2)}`,
    );
  }
  const sorted = [...ratios].sort((x, y) => x - y);
  console.log(`median wasm/native over ${rounds} rounds: ${sorted[Math.floor(rounds / 2)].toFixed(2)}`);
  process.exit(0);
}
const native = nativeBench('--env', values.env);
const wasm = lsp.bench(values.env, values.planner, a, b);
wasm.memory_bytes = lsp.memoryBytes();

if (values.json) {
  console.log(JSON.stringify({ native, wasm }));
} else {
  console.log(
    `${values.env}, ${values.planner}, seeds ${values.seeds}: ${native.steps} steps native, ${wasm.steps} in wasm`,
  );
  console.log('stage       native med/p90 ms    wasm med/p90 ms   wasm/native (median)');
  for (const stage of [...Object.keys(native.stages).filter((s) => s !== 'total'), 'total']) {
    const n = native.stages[stage],
      w = wasm.stages[stage];
    const ratio = n.median_ms > 0 ? (w.median_ms / n.median_ms).toFixed(2) : '-';
    console.log(
      `${stage.padEnd(10)} ${n.median_ms.toFixed(3).padStart(8)} / ${n.p90_ms.toFixed(3).padStart(7)} ${w.median_ms.toFixed(3).padStart(9)} / ${w.p90_ms.toFixed(3).padStart(7)}   ${ratio}`,
    );
  }
  console.log(`trials/s: native ${native.trials_per_s.toFixed(2)}, wasm ${wasm.trials_per_s.toFixed(2)}`);
  console.log(`wasm linear memory after the run (its peak): ${(wasm.memory_bytes / 2 ** 20).toFixed(1)} MiB`);
}
if (native.steps !== wasm.steps)
  throw new Error(`native took ${native.steps} steps, wasm ${wasm.steps}: the runs differ`);

/** Per-step median (filled) and p90 (open) against grid cells, native in blue, wasm in orange. */
function scalingSvg(rows) {
  const [w, h, left, bottom, top, right] = [640, 400, 60, 50, 20, 20];
  const maxCells = Math.max(1, ...rows.map((r) => r.grid_cells));
  const maxMs = Math.max(1e-3, ...rows.flatMap((r) => [r.native.p90_ms, r.wasm.p90_ms]));
  const x = (cells) => left + (cells / maxCells) * (w - left - right);
  const y = (ms) => h - bottom - (ms / maxMs) * (h - bottom - top);
  const parts = [
    `<svg xmlns="http://www.w3.org/2000/svg" width="${w}" height="${h}" font-family="sans-serif" font-size="12">`,
    `<rect width="${w}" height="${h}" fill="white"/>`,
    `<path d="M${left} ${top} V${h - bottom} H${w - right}" stroke="black" fill="none"/>`,
  ];
  for (let k = 0; k <= 4; k++) {
    const f = k / 4;
    parts.push(
      `<text x="${x(f * maxCells).toFixed(1)}" y="${h - bottom + 16}" text-anchor="middle">${((f * maxCells) / 1000).toFixed(0)}k</text>`,
      `<text x="${left - 6}" y="${(y(f * maxMs) + 4).toFixed(1)}" text-anchor="end">${(f * maxMs).toFixed(1)}</text>`,
    );
  }
  for (const r of rows) {
    const cx = x(r.grid_cells).toFixed(1);
    for (const [run, colour] of [
      ['native', '#1f77b4'],
      ['wasm', '#ff7f0e'],
    ]) {
      const t = r[run];
      parts.push(
        `<g><title>${r.floor} (${run}): ${r.grid_cells} cells, median ${t.median_ms.toFixed(2)} ms, p90 ${t.p90_ms.toFixed(2)} ms</title>` +
          `<circle cx="${cx}" cy="${y(t.median_ms).toFixed(1)}" r="3.5" fill="${colour}"/>` +
          `<circle cx="${cx}" cy="${y(t.p90_ms).toFixed(1)}" r="3.5" fill="none" stroke="${colour}"/></g>`,
      );
    }
  }
  parts.push(
    `<text x="${(left + w - right) / 2}" y="${h - 12}" text-anchor="middle">grid cells (width × height)</text>`,
    `<text transform="translate(16 ${(top + h - bottom) / 2}) rotate(-90)" text-anchor="middle">ms per step (● median, ○ p90; native blue, wasm orange)</text>`,
    '</svg>',
    '',
  );
  return parts.join('\n');
}
