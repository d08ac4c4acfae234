// The page in headless Chromium (needs `npm run build:web` first): the map editor draws, undoes
// and imports; every planner drives to the goal and the summary appears; subgoals show their
// properties on hover; a 5-trial batch fills the table, the plots and the CSV; bad files and
// unrunnable maps give readable messages; keys work; a narrow window still lays out. Screenshots
// go to tests/browser/screenshots/; the console must stay clean throughout.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { existsSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { createServer } from 'vite';
import { chromium } from 'playwright-core';

const root = fileURLToPath(new URL('../../www', import.meta.url));
const screenshots = fileURLToPath(new URL('./screenshots', import.meta.url));
const executablePath = process.env.CHROMIUM_PATH ?? '/usr/bin/chromium';
const WATCHED = ['known', 'optimistic', 'lsp-local', 'lsp-gnn'];
let server, browser, base;

before(async () => {
  assert.ok(existsSync(`${root}/pkg/lsp_gnn.js`), 'www/pkg is missing: run `npm run build:web` first');
  assert.ok(
    existsSync(executablePath),
    `no Chromium at ${executablePath}: apt-get install chromium, or set CHROMIUM_PATH`,
  );
  mkdirSync(screenshots, { recursive: true });
  server = await createServer({ root, logLevel: 'error', server: { host: '127.0.0.1', port: 0, strictPort: false } });
  await server.listen();
  base = server.resolvedUrls.local[0];
  browser = await chromium.launch({
    executablePath,
    headless: true,
    args: [
      '--headless',
      '--no-sandbox',
      '--disable-gpu',
      '--disable-background-networking',
      '--disable-component-update',
      '--no-first-run',
      '--disable-sync',
      '--disable-quic',
    ],
  });
});

after(async () => {
  await browser?.close();
  await server?.close();
});

async function openPage(query = '', viewport = { width: 1280, height: 800 }) {
  const page = await browser.newPage({ viewport, acceptDownloads: true });
  const problems = [];
  const offsite = [];
  // (Chromium's hint about repeated getImageData is about this test's own pixel readbacks.)
  page.on('console', (m) => {
    if ((m.type() === 'error' || m.type() === 'warning') && !m.text().includes('willReadFrequently'))
      problems.push(`${m.type()}: ${m.text()}`);
  });
  page.on('pageerror', (e) => problems.push(`pageerror: ${e.message}`));
  page.on('request', (r) => {
    if (!r.url().startsWith(base) && !r.url().startsWith('data:') && !r.url().startsWith('blob:'))
      offsite.push(r.url());
  });
  await page.goto(`${base}${query}`);
  await page.waitForFunction(() => document.body.dataset.ready === 'true', null, { timeout: 60_000 });
  return { page, problems, offsite };
}

/** The editor's map as the page holds it. */
const mapOf = (page) =>
  page.evaluate(() => {
    const m = window.__lsp.app.map;
    return {
      width: m.width,
      height: m.height,
      walls: m.count(1),
      cells: Array.from(m.cells),
      start: m.start,
      goal: m.goal,
      like: m.like,
    };
  });

/** Page coordinates of the centre of cell (x, y) of the editor canvas. */
async function cellPoint(page, x, y) {
  const box = await page.locator('#editor').boundingBox();
  const { width, height } = await mapOf(page);
  return { x: box.x + ((x + 0.5) / width) * box.width, y: box.y + ((y + 0.5) / height) * box.height };
}

/** Distinct colours and painted pixels of a canvas. */
const canvasSummary = (page, selector) =>
  page.evaluate((selector) => {
    const canvas = document.querySelector(selector);
    const data = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height).data;
    const colours = new Set();
    let drawn = 0;
    for (let i = 0; i < data.length; i += 4) {
      if (data[i + 3] === 0) continue;
      drawn++;
      colours.add((data[i] << 16) | (data[i + 1] << 8) | data[i + 2]);
    }
    return { drawn, colours: colours.size, pixels: data.length / 4 };
  }, selector);

test('a generated map loads into the editor; drawing a wall with the mouse changes it; undo and redo', async () => {
  const { page, problems, offsite } = await openPage();
  await page.selectOption('#env', 'hallway');
  await page.fill('#seed', '3');
  await page.click('#generate');
  const generated = await mapOf(page);
  const expected = await page.evaluate(async () => {
    const wasm = await import('./pkg/lsp_gnn.js');
    const json = wasm.generateMap('hallway', 3);
    return { rows: JSON.parse(json).rows.length, cells: Array.from(wasm.mapCells(json)) };
  });
  assert.equal(generated.height, expected.rows);
  assert.deepEqual(generated.cells, expected.cells, 'the editor holds the generated map cell for cell');
  assert.equal(generated.like, 'hallway');
  assert.match(await page.locator('#map-info').textContent(), /cells at 0\.4 m; shortest path start → goal \d+\.\d m/);

  // A new blank 30 × 20 room, then a wall stroke across row 10 from x = 5 to 15.
  await page.fill('#blank-width', '30');
  await page.fill('#blank-height', '20');
  await page.click('#blank');
  const blank = await mapOf(page);
  assert.equal(blank.walls, 2 * 30 + 2 * 18, 'a blank map is walled round');
  await page.check('input[name=tool][value=wall]');
  await page.locator('#editor').scrollIntoViewIfNeeded();
  const from = await cellPoint(page, 5, 10),
    to = await cellPoint(page, 15, 10);
  await page.mouse.move(from.x, from.y);
  await page.mouse.down();
  await page.mouse.move(to.x, to.y, { steps: 12 });
  await page.mouse.up();
  const drawn = await mapOf(page);
  assert.equal(drawn.walls, blank.walls + 11, 'cells 5..15 of row 10 became walls');
  for (let x = 5; x <= 15; x++) assert.equal(drawn.cells[10 * 30 + x], 1);
  // A wall rectangle from (20, 3) to (24, 7): a 5 × 5 outline of 16 cells.
  await page.check('input[name=tool][value=rect]');
  const a = await cellPoint(page, 20, 3),
    b = await cellPoint(page, 24, 7);
  await page.mouse.move(a.x, a.y);
  await page.mouse.down();
  await page.mouse.move(b.x, b.y, { steps: 5 });
  await page.mouse.up();
  assert.equal((await mapOf(page)).walls, drawn.walls + 16);
  await page.screenshot({ path: `${screenshots}/editor.png`, fullPage: true });
  // Undo twice → the blank map; redo once → the stroke is back. Ctrl+Z works too.
  await page.click('#undo');
  assert.equal((await mapOf(page)).walls, drawn.walls);
  await page.keyboard.press('Control+z');
  assert.equal((await mapOf(page)).walls, blank.walls);
  await page.click('#redo');
  assert.equal((await mapOf(page)).walls, drawn.walls);
  // Dragging the goal marker moves the goal.
  const goal = await cellPoint(page, Math.floor(blank.goal.x), Math.floor(blank.goal.y)),
    there = await cellPoint(page, 26, 12);
  await page.mouse.move(goal.x, goal.y);
  await page.mouse.down();
  await page.mouse.move(there.x, there.y, { steps: 6 });
  await page.mouse.up();
  assert.deepEqual((await mapOf(page)).goal, { x: 26.5, y: 12.5 });
  assert.deepEqual(problems, []);
  assert.deepEqual(offsite, [], 'everything loads from the page itself (no CDN)');
  await page.close();
});

test('the University Building lists the embedded floors; an MIT floor loads with its labels', async () => {
  const { page, problems } = await openPage();
  await page.selectOption('#env', 'hallway');
  assert.equal(
    await page.locator('#floor-choice').isHidden(),
    true,
    'the floor choice is for the University Building only',
  );
  await page.selectOption('#env', 'university');
  assert.equal(await page.locator('#floor-choice').isVisible(), true);
  const options = await page.locator('#floor option').allTextContents();
  assert.equal(options.length, 1 + 21 + 49, 'any training floor, the amrl floors, the MIT floors');
  assert.ok(options.includes('GDC1') && options.includes('MIT-W51-4'));
  await page.fill('#seed', '4');
  await page.selectOption('#floor', 'MIT-10-0');
  const map = await mapOf(page);
  const expected = await page.evaluate(async () => {
    const wasm = await import('./pkg/lsp_gnn.js');
    return Array.from(wasm.mapCells(wasm.floorWorldMap('MIT-10-0', 4)));
  });
  assert.deepEqual(map.cells, expected, 'the editor holds that floor, cell for cell');
  assert.ok(map.cells.includes(6), 'doors keep their class (6)');
  assert.equal(map.like, 'university');
  assert.match(await page.locator('#map-info').textContent(), /cells at 0\.15 m; shortest path start → goal \d+\.\d m/);
  assert.deepEqual(problems, []);
  await page.close();
});

test('a map with no way to the goal is refused with a message, not a stuck robot', async () => {
  const { page, problems } = await openPage();
  await page.fill('#blank-width', '30');
  await page.fill('#blank-height', '20');
  await page.click('#blank');
  await page.check('input[name=tool][value=wall]');
  await page.selectOption('#brush', '2');
  await page.locator('#editor').scrollIntoViewIfNeeded();
  const top = await cellPoint(page, 15, 0),
    bottom = await cellPoint(page, 15, 19);
  await page.mouse.move(top.x, top.y);
  await page.mouse.down();
  await page.mouse.move(bottom.x, bottom.y, { steps: 25 });
  await page.mouse.up();
  assert.match(await page.locator('#map-info').textContent(), /not ready to run: start and goal are not connected/);
  await page.click('#watch-this');
  assert.equal(await page.evaluate(() => document.body.dataset.tab), 'map');
  assert.match(await page.locator('#message').textContent(), /cannot be run yet/);
  // The goal in a wall: also refused.
  await page.click('#undo');
  await page.check('input[name=tool][value=goal]');
  const wall = await cellPoint(page, 0, 5);
  await page.mouse.click(wall.x, wall.y);
  assert.match(await page.locator('#map-info').textContent(), /not ready to run: .*goal/i);
  assert.deepEqual(problems, []);
  await page.close();
});

test('importing a bad file shows a readable error; a JSON map and a ROS map import', async () => {
  const { page, problems } = await openPage();
  const dir = join(tmpdir(), `lsp-gnn-page-${process.pid}`);
  mkdirSync(dir, { recursive: true });
  const bad = [
    ['broken.json', '{"rows": ["###", "#.', /broken\.json: not valid JSON/],
    [
      'wrong.json',
      '{"format": "lsp-gnn-map", "rows": ["#####", "#.x.#", "#####"], "start": {"x": 1.5, "y": 1.5}, "goal": {"x": 3.5, "y": 1.5}}',
      /wrong\.json: .*'x'/,
    ],
    ['truncated.pgm', 'P5\n100 100\n255\n\u0000\u0000', /ROS map needs its YAML/],
    ['notes.txt', 'hello', /unsupported file type \.txt/],
    ['empty.png', '', /empty\.png: /],
  ];
  for (const [name, text, message] of bad) {
    writeFileSync(join(dir, name), text);
    await page.setInputFiles('#import', join(dir, name));
    await page.waitForFunction(() => document.getElementById('message').textContent !== '');
    assert.match(await page.locator('#message').textContent(), message, name);
    await page.screenshot({ path: `${screenshots}/bad-file.png` });
    await page.evaluate(() => {
      document.getElementById('message').textContent = '';
    });
  }
  // A truncated PGM with its YAML: the importer's own message.
  writeFileSync(
    join(dir, 'floor.yaml'),
    'image: floor.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n',
  );
  await page.setInputFiles('#import', [join(dir, 'truncated.pgm'), join(dir, 'floor.yaml')]);
  await page.waitForFunction(() => document.getElementById('message').textContent !== '');
  assert.match(await page.locator('#message').textContent(), /truncated\.pgm: ros floor: .*(truncated|short|pixels)/i);
  // A JSON map exported by the page imports back to the same cells.
  const json = await page.evaluate(() => window.__lsp.app.map.toJson());
  const before = await mapOf(page);
  writeFileSync(join(dir, 'map.json'), json);
  await page.click('#blank');
  await page.setInputFiles('#import', join(dir, 'map.json'));
  await page.waitForFunction((n) => window.__lsp.app.map.cells.length === n, before.cells.length);
  assert.deepEqual((await mapOf(page)).cells, before.cells);
  // Dropping a file on the map imports it like the file chooser.
  await page.click('#blank');
  await page.evaluate((text) => {
    const transfer = new DataTransfer();
    transfer.items.add(new File([text], 'dropped.json', { type: 'application/json' }));
    document
      .getElementById('drop')
      .dispatchEvent(new DragEvent('drop', { dataTransfer: transfer, bubbles: true, cancelable: true }));
  }, json);
  await page.waitForFunction((n) => window.__lsp.app.map.cells.length === n, before.cells.length);
  assert.deepEqual((await mapOf(page)).cells, before.cells);
  // The real GDC2 ROS floor (PGM + YAML) dropped together.
  const gdc = fileURLToPath(new URL('../../../shared/maps/ros-gdc2/', import.meta.url));
  if (existsSync(join(gdc, '2.pgm'))) {
    await page.setInputFiles('#import', [join(gdc, '2.pgm'), join(gdc, '2.yaml')]);
    await page.waitForFunction(() => window.__lsp.app.map.like === 'university', null, { timeout: 60_000 });
    const floor = await mapOf(page);
    assert.ok(floor.width > 100 && floor.height > 100, `GDC2 is a large floor (${floor.width} × ${floor.height})`);
    assert.match(await page.locator('#map-info').textContent(), /shortest path start → goal/);
  }
  assert.equal(await page.locator('#message').textContent(), '');
  assert.deepEqual(problems, []);
  await page.close();
});

test('all four planners drive to the goal side by side and the summary appears', async () => {
  const { page, problems } = await openPage('?env=hallway&seed=3&speed=60');
  await page.click('#watch-this');
  await page.waitForFunction(() => document.body.dataset.state === 'ready');
  for (const planner of WATCHED) {
    const c = await canvasSummary(page, `[data-planner="${planner}"] canvas`);
    assert.equal(c.drawn, c.pixels, `${planner} canvas is fully painted`);
    assert.ok(c.colours >= 4, `${planner} canvas shows map classes (${c.colours} colours)`);
  }
  assert.equal(await page.locator('[data-planner="lsp-oracle"]').count(), 0, 'the oracle is off by default');
  await page.keyboard.press('Space');
  assert.equal(await page.evaluate(() => document.body.dataset.state), 'running');
  await page.waitForFunction(() => document.body.dataset.state === 'finished', null, { timeout: 180_000 });
  // Main-thread work while playing (the trials step in a worker): per animation frame, and per
  // redraw of the four panels when a step arrives. Reported, not asserted (timings vary).
  const t = await page.evaluate(() => ({
    frames: window.__lsp.watch.frameTimes,
    draws: window.__lsp.watch.drawTimes,
    seconds: window.__lsp.watch.playSeconds(),
    steps: Math.max(...window.__lsp.watch.panels.map((p) => p.snap.stats.steps)),
  }));
  const stat = (xs) => {
    const v = [...xs].sort((a, b) => a - b);
    return `median ${v[v.length >> 1].toFixed(2)} / p90 ${v[Math.floor(0.9 * v.length)].toFixed(2)} / max ${v[v.length - 1].toFixed(1)} ms`;
  };
  console.log(
    `hallway seed 3, 4 planners, 60 steps/s asked: ${t.steps} steps in ${t.seconds.toFixed(1)} s (${(t.steps / t.seconds).toFixed(1)} steps/s of all four); main thread per frame ${stat(t.frames)} over ${t.frames.length} frames; redraw per step ${stat(t.draws)} over ${t.draws.length} redraws`,
  );
  const rows = page.locator('#summary tbody tr');
  assert.equal(await rows.count(), 4);
  const costs = {};
  for (const planner of WATCHED) {
    const row = page.locator(`#summary tr[data-planner="${planner}"]`);
    assert.match(await row.textContent(), /reached the goal/);
    assert.equal(await page.locator(`.panel[data-planner="${planner}"]`).getAttribute('data-status'), 'succeeded');
    costs[planner] = Number(await page.locator(`.panel[data-planner="${planner}"] .cost`).textContent());
  }
  assert.equal(await page.locator('#summary tr[data-planner="known"] .ratio').textContent(), '1.00');
  for (const planner of WATCHED)
    assert.ok(
      costs[planner] >= costs.known - 1e-9,
      `${planner} ${costs[planner]} is not cheaper than Known ${costs.known}`,
    );
  // The page's costs are the wasm trials' own (same map, same planner).
  const direct = await page.evaluate(async () => {
    const wasm = await import('./pkg/lsp_gnn.js');
    const s = new wasm.Session('hallway', 3, 'lsp-gnn', undefined);
    const stats = s.run(undefined);
    s.free();
    return stats.costCells;
  });
  assert.equal(costs['lsp-gnn'], Number(direct.toFixed(1)));
  await page.screenshot({ path: `${screenshots}/hallway.png`, fullPage: true });
  assert.deepEqual(problems, []);
  await page.close();
});

test('subgoals, frontiers and the graph are drawn; hovering a subgoal shows ps, rs, re and its expected cost', async () => {
  const { page, problems } = await openPage('?env=hallway&seed=2&planners=known,lsp-gnn,lsp-oracle');
  await page.click('#watch-this');
  await page.waitForFunction(() => document.body.dataset.state === 'ready');
  for (let i = 0; i < 4; i++) {
    await page.keyboard.press('ArrowRight');
    await page.waitForFunction(() => document.body.dataset.state === 'paused');
  }
  assert.equal(await page.evaluate(() => document.body.dataset.state), 'paused');
  assert.equal(await page.locator('[data-planner="known"] .steps').textContent(), '4');
  const info = await page.evaluate(() => {
    const panel = window.__lsp.watch.panels.find((p) => p.planner.id === 'lsp-gnn');
    const rect = panel.canvas.getBoundingClientRect();
    return {
      rect: { x: rect.x, y: rect.y, w: rect.width, h: rect.height },
      width: panel.width,
      height: panel.height,
      subgoals: panel.subgoals,
      graph: panel.graph,
      frontier: panel.snap.frontier.length,
    };
  });
  assert.ok(info.subgoals.length > 0, 'LSP-GNN has subgoals');
  assert.ok(info.frontier >= info.subgoals.length, 'every subgoal stands for frontier cells');
  assert.equal(info.graph.nodes[info.graph.nodes.length - 1].kind, 'goal');
  assert.ok(info.graph.nodes.some((n) => n.kind === 'subgoal'));
  const s = info.subgoals[0];
  await page.mouse.move(
    info.rect.x + (s.x / info.width) * info.rect.w,
    info.rect.y + (s.y / info.height) * info.rect.h,
  );
  const tip = page.locator('#tooltip');
  assert.equal(await tip.isVisible(), true);
  const text = await tip.textContent();
  assert.match(text, new RegExp(`subgoal ${s.id}`));
  assert.match(text, new RegExp(`ps ${s.ps.toFixed(2)} · rs ${s.rs.toFixed(1)} · re ${s.re.toFixed(1)}`));
  const expected = s.distance + s.ps * s.rs + (1 - s.ps) * s.re;
  assert.match(text, new RegExp(`expected cost if tried first: ${expected.toFixed(1)} cells`));
  // Turning a layer off changes the picture; turning it on restores it.
  const withLayers = await canvasSummary(page, '[data-planner="lsp-gnn"] canvas');
  await page.uncheck('#layer-toggles input[value=frontiers]');
  await page.uncheck('#layer-toggles input[value=graph]');
  const without = await canvasSummary(page, '[data-planner="lsp-gnn"] canvas');
  assert.ok(
    without.colours < withLayers.colours,
    `fewer colours without frontiers and graph (${without.colours} vs ${withLayers.colours})`,
  );
  await page.check('#layer-toggles input[value=frontiers]');
  await page.check('#layer-toggles input[value=graph]');
  // Without the partial map layer the panel shows only the faint true map: fewer colours again.
  await page.uncheck('#layer-toggles input[value=partial]');
  const truthOnly = await canvasSummary(page, '[data-planner="lsp-gnn"] canvas');
  assert.ok(
    truthOnly.colours < withLayers.colours,
    `the partial map layer adds colours (${truthOnly.colours} vs ${withLayers.colours})`,
  );
  await page.check('#layer-toggles input[value=partial]');
  await page.screenshot({ path: `${screenshots}/subgoals.png`, fullPage: true });
  // R resets to step 0.
  await page.keyboard.press('r');
  await page.waitForFunction(() => document.body.dataset.state === 'ready');
  assert.equal(await page.locator('[data-planner="known"] .steps').textContent(), '0');
  assert.deepEqual(problems, []);
  await page.close();
});

test('a batch of 5 trials runs in a worker: progress, table, scatter plots, CSV', async () => {
  const { page, problems } = await openPage();
  await page.click('#tab-batch');
  await page.selectOption('#batch-env', 'jintersection');
  await page.fill('#batch-count', '5');
  await page.fill('#batch-first', '10');
  await page.click('#batch-run');
  await page.waitForFunction(() => document.getElementById('batch-status').textContent.includes('trials done'), null, {
    timeout: 120_000,
  });
  assert.equal(await page.locator('#batch-progress').getAttribute('value'), '20');
  const table = page.locator('#batch-table tbody tr');
  assert.equal(await table.count(), 4);
  for (const planner of WATCHED)
    assert.equal(await page.locator(`#batch-table tr[data-planner="${planner}"] .successes`).textContent(), '5');
  const plots = page.locator('#batch-plots figure');
  assert.equal(await plots.count(), 3, 'LSP-GNN against Known, Optimistic and LSP-Local');
  for (let i = 0; i < 3; i++) assert.equal(await plots.nth(i).getAttribute('data-points'), '5');
  // Known is optimal: on seed 10 LSP-GNN's route differs from it by float rounding only (1e-6
  // cells), which must count as a tie, not a win.
  assert.match(await plots.nth(0).locator('figcaption').textContent(), /^LSP-GNN vs Known.*: cheaper in 0 of 5 trials/);
  const plot = await canvasSummary(page, '#batch-plots canvas');
  assert.ok(plot.colours > 3, 'the plot is drawn');
  const [csv] = await Promise.all([page.waitForEvent('download'), page.click('#batch-csv')]);
  const text = readFileSync(await csv.path(), 'utf8')
    .trim()
    .split('\n');
  assert.equal(text[0], 'seed,planner,success,steps,cost_cells,cost_m,shortest_path_cells,failure');
  assert.equal(text.length, 21);
  // The table's averages are the CSV's.
  const gnn = text
    .slice(1)
    .map((l) => l.split(','))
    .filter((f) => f[1] === 'lsp-gnn')
    .map((f) => Number(f[5]));
  const mean = gnn.reduce((a, b) => a + b, 0) / gnn.length;
  assert.equal(await page.locator('#batch-table tr[data-planner="lsp-gnn"] .average').textContent(), mean.toFixed(2));
  await page.screenshot({ path: `${screenshots}/batch.png`, fullPage: true });
  // A long batch can be cancelled.
  await page.fill('#batch-count', '500');
  await page.click('#batch-run');
  await page.waitForFunction(() => Number(document.getElementById('batch-progress').value) >= 2, null, {
    timeout: 60_000,
  });
  await page.click('#batch-cancel');
  assert.match(await page.locator('#batch-status').textContent(), /cancelled after \d+ trials/);
  assert.equal(await page.locator('#batch-run').isEnabled(), true);
  assert.deepEqual(problems, []);
  await page.close();
});

test('a narrow window still shows the controls and the panels one above the other', async () => {
  const { page, problems } = await openPage('?env=jintersection&seed=1', { width: 420, height: 800 });
  await page.click('#watch-this');
  await page.waitForFunction(() => document.body.dataset.state === 'ready');
  const boxes = await page.evaluate(() =>
    [...document.querySelectorAll('.panel')].map((p) => p.getBoundingClientRect().toJSON()),
  );
  assert.equal(boxes.length, 4);
  for (const b of boxes) assert.ok(b.right <= 421, `a panel fits the width (${b.right})`);
  assert.ok(boxes[1].top > boxes[0].top, 'panels stack');
  const scroll = await page.evaluate(() => document.documentElement.scrollWidth);
  assert.ok(scroll <= 421, `no horizontal scrolling (${scroll})`);
  await page.screenshot({ path: `${screenshots}/narrow.png`, fullPage: true });
  assert.deepEqual(problems, []);
  await page.close();
});
