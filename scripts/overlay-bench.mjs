// The cost of one `drawOverlay` call on the page's LSP-GNN panel, in headless Chromium:
// `node scripts/overlay-bench.mjs [--seed S] [--calls N]` (after `npm run build:package`).
// Opens the page on a Parallel Hallway seed, plays for a few seconds, pauses, then times N calls
// with the panel's own scene, and with parts of it left out (what each part costs).
import { fileURLToPath } from 'node:url';
import { parseArgs } from 'node:util';
import { chromium } from 'playwright-core';
import { createServer } from 'vite';

const { values } = parseArgs({
  options: { seed: { type: 'string', default: '3' }, calls: { type: 'string', default: '300' } },
});
const server = await createServer({
  configFile: fileURLToPath(new URL('../vite.config.mjs', import.meta.url)),
  logLevel: 'error',
  server: { host: '127.0.0.1', port: 0 },
});
await server.listen();
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM_PATH ?? '/usr/bin/chromium',
  headless: true,
  args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update'],
});
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  await page.goto(`${server.resolvedUrls.local[0]}?env=hallway&seed=${values.seed}&tab=watch`);
  await page.waitForFunction(() => document.body.dataset.state === 'ready', null, { timeout: 60_000 });
  await page.click('#play');
  await page.waitForTimeout(5000);
  await page.click('#play');
  const out = await page.evaluate((calls) => {
    const { drawOverlay } = window.__lsp.lib;
    const watch = window.__lsp.watch;
    const panel = watch.byId('lsp-gnn');
    const snap = panel.snap;
    const { k, ox, oy } = watch.transform(panel);
    const scene = {
      ...snap.overlay,
      trajectory: panel.trajectory,
      trajectoryLength: snap.trajectoryLength,
      layers: [...watch.layers],
      view: { scale: k, x: ox, y: oy, unit: 1 },
    };
    const none = new Float32Array(0);
    const ms = (s) => {
      const t0 = performance.now();
      for (let i = 0; i < calls; i++) drawOverlay(panel.canvas, s);
      return Number(((performance.now() - t0) / calls).toFixed(3));
    };
    return {
      step: snap.stats.steps,
      subgoals: snap.overlay.subgoals.length / 4,
      graphEdges: snap.overlay.graphEdges.length / 4,
      trajectoryPoints: snap.trajectoryLength,
      'ms per call': ms(scene),
      'without the graph': ms({ ...scene, graphEdges: none, graphNodes: none }),
      'without the subgoals': ms({ ...scene, subgoals: none }),
      'without the trajectory': ms({ ...scene, trajectory: none }),
      'goal and robot only': ms({
        ...scene,
        graphEdges: none,
        graphNodes: none,
        subgoals: none,
        trajectory: none,
        route: none,
      }),
    };
  }, Number(values.calls));
  console.log(out);
} finally {
  await browser.close();
  await server.close();
}
