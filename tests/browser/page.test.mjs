// The page in headless Chromium: it loads the wasm package, Play drives both robots to the goal,
// both canvases show a map, and the console stays clean. Needs `npm run build:web` first.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, mkdirSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { createServer } from 'vite';
import { chromium } from 'playwright-core';

const root = fileURLToPath(new URL('../../www', import.meta.url));
const screenshots = fileURLToPath(new URL('./screenshots', import.meta.url));
const executablePath = process.env.CHROMIUM_PATH ?? '/usr/bin/chromium';
let server, browser, base;
const ALL = ['known', 'optimistic', 'lsp-local', 'lsp-gnn', 'lsp-oracle'];
// Every environment has its learned models embedded.
const AVAILABLE = { jintersection: ALL, hallway: ALL };

before(async () => {
  assert.ok(existsSync(`${root}/pkg/lsp_gnn.js`), 'www/pkg is missing: run `npm run build:web` first');
  assert.ok(existsSync(executablePath), `no Chromium at ${executablePath}: apt-get install chromium, or set CHROMIUM_PATH`);
  server = await createServer({ root, logLevel: 'error', server: { host: '127.0.0.1', port: 0, strictPort: false } });
  await server.listen();
  base = server.resolvedUrls.local[0];
  browser = await chromium.launch({
    executablePath,
    headless: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
      '--disable-component-update', '--no-first-run', '--disable-sync', '--disable-quic'],
  });
});

after(async () => {
  await browser?.close();
  await server?.close();
});

async function openPage(query) {
  const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
  const problems = [];
  page.on('console', (m) => { if (m.type() === 'error' || m.type() === 'warning') problems.push(`${m.type()}: ${m.text()}`); });
  page.on('pageerror', (e) => problems.push(`pageerror: ${e.message}`));
  await page.goto(`${base}${query}`);
  await page.waitForFunction(() => document.body.dataset.state === 'ready', null, { timeout: 30_000 });
  return { page, problems };
}

/** Distinct colours and non-background pixels of a canvas. */
async function canvasSummary(page, planner) {
  return page.evaluate((planner) => {
    const canvas = document.querySelector(`[data-planner="${planner}"] canvas`);
    const data = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height).data;
    const colours = new Set();
    let drawn = 0;
    for (let i = 0; i < data.length; i += 4) {
      if (data[i + 3] === 0) continue;
      drawn++;
      colours.add((data[i] << 16) | (data[i + 1] << 8) | data[i + 2]);
    }
    return { drawn, colours: colours.size, pixels: data.length / 4 };
  }, planner);
}

for (const env of ['jintersection', 'hallway']) {
  test(`Play drives both robots to the goal on ${env}`, async () => {
    const { page, problems } = await openPage(`?env=${env}&seed=3&speed=60`);
    const PLANNERS = AVAILABLE[env];
    for (const planner of ALL.filter((p) => !PLANNERS.includes(p))) {
      const panel = page.locator(`[data-planner="${planner}"]`);
      assert.equal(await panel.getAttribute('data-status'), 'unavailable');
      assert.match(await panel.locator('.relative').textContent(), /no .* model for hallway/);
    }
    for (const planner of PLANNERS) {
      const c = await canvasSummary(page, planner);
      assert.equal(c.drawn, c.pixels, `${planner} canvas is fully painted`);
      assert.ok(c.colours >= 4, `${planner} canvas shows map classes (${c.colours} colours)`);
    }
    const before = await page.locator('[data-planner="optimistic"] .steps').textContent();
    await page.click('#play');
    await page.waitForFunction(() => document.body.dataset.state === 'finished', null, { timeout: 120_000 });
    for (const planner of PLANNERS) {
      const panel = page.locator(`[data-planner="${planner}"]`);
      assert.equal(await panel.getAttribute('data-status'), 'succeeded', `${planner} reached the goal`);
      const steps = Number(await panel.locator('.steps').textContent());
      assert.ok(steps > Number(before), `${planner} moved (${steps} steps)`);
      assert.ok(Number(await panel.locator('.cost').textContent()) > 50);
    }
    const known = Number(await page.locator('[data-planner="known"] .cost').textContent());
    const optimistic = Number(await page.locator('[data-planner="optimistic"] .cost').textContent());
    assert.ok(optimistic >= known, `Optimistic ${optimistic} is not cheaper than Known ${known}`);
    const lsp = Number(await page.locator('[data-planner="lsp-oracle"] .cost').textContent());
    assert.ok(lsp <= 1.05 * known + 1, `LSP with perfect predictions ${lsp} is within 5% of Known ${known}`);
    if (env === 'jintersection') {
      const gnn = Number(await page.locator('[data-planner="lsp-gnn"] .cost').textContent());
      assert.ok(gnn <= 1.05 * known + 1, `LSP-GNN ${gnn} is within 5% of Known ${known}`);
    }
    mkdirSync(screenshots, { recursive: true });
    await page.screenshot({ path: `${screenshots}/${env}.png`, fullPage: true });
    assert.deepEqual(problems, [], 'console has no errors or warnings');
    await page.close();
  });
}

test('subgoals are drawn and their properties appear on hover', async () => {
  const { page, problems } = await openPage('?env=hallway&seed=2');
  for (let i = 0; i < 3; i++) await page.click('#step');
  const target = await page.evaluate(() => {
    const panel = document.querySelector('[data-planner="lsp-oracle"] canvas');
    const rect = panel.getBoundingClientRect();
    return { rect: { x: rect.x, y: rect.y, w: rect.width, h: rect.height }, cw: panel.width, ch: panel.height };
  });
  const subgoals = await page.evaluate(() => window.__lspSubgoals?.() ?? null);
  assert.ok(Array.isArray(subgoals) && subgoals.length > 0, 'the LSP panel has subgoals');
  const s = subgoals[0];
  const px = target.rect.x + (s.x * 4 / target.cw) * target.rect.w;
  const py = target.rect.y + (s.y * 4 / target.ch) * target.rect.h;
  await page.mouse.move(px, py);
  const title = await page.locator('[data-planner="lsp-oracle"] canvas').getAttribute('title');
  assert.match(title, new RegExp(`subgoal ${s.id}: ps ${s.ps.toFixed(2)}`));
  const graph = await page.evaluate(() => window.__lspGraph?.());
  assert.ok(graph && graph.nodes.length >= 3, 'the LSP panel draws a graph');
  assert.equal(graph.nodes[graph.nodes.length - 1].kind, 'goal');
  assert.ok(graph.nodes.some((n) => n.kind === 'subgoal'));
  assert.deepEqual(problems, []);
  await page.close();
});

test('Step and Reset move through the states; a bad seed shows a message', async () => {
  const { page, problems } = await openPage('?env=jintersection&seed=1');
  await page.click('#step');
  assert.equal(await page.evaluate(() => document.body.dataset.state), 'paused');
  assert.equal(await page.locator('[data-planner="known"] .steps').textContent(), '1');
  await page.click('#reset');
  assert.equal(await page.evaluate(() => document.body.dataset.state), 'ready');
  assert.equal(await page.locator('[data-planner="known"] .steps').textContent(), '0');
  await page.fill('#seed', '-4');
  await page.dispatchEvent('#seed', 'change');
  assert.match(await page.locator('#message').textContent(), /seed -4 is not an integer/);
  assert.deepEqual(problems, []);
  await page.close();
});
