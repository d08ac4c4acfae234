// The page in headless Chromium (needs `npm run build:package` first: the page is built on the npm package): the map editor draws, undoes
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

const wasmFile = fileURLToPath(new URL('../../npm/wasm/lsp_gnn_bg.wasm', import.meta.url));
const screenshots = fileURLToPath(new URL('./screenshots', import.meta.url));
const executablePath = process.env.CHROMIUM_PATH ?? '/usr/bin/chromium';
const WATCHED = ['known', 'optimistic', 'lsp-local', 'lsp-gnn'];
let server, browser, base;

before(async () => {
  assert.ok(existsSync(wasmFile), 'npm/wasm is missing: run `npm run build:package` first');
  assert.ok(
    existsSync(executablePath),
    `no Chromium at ${executablePath}: apt-get install chromium, or set CHROMIUM_PATH`,
  );
  mkdirSync(screenshots, { recursive: true });
  server = await createServer({
    configFile: fileURLToPath(new URL('../../vite.config.mjs', import.meta.url)),
    logLevel: 'error',
    server: { host: '127.0.0.1', port: 0, strictPort: false },
  });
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
    const world = window.__lsp.lib.World.generate('hallway', 3);
    return { rows: world.height, cells: Array.from(world.cells()) };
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
  // The editor's picture comes from the library's renderer: a wall cell in its wall colour, a
  // hallway cell in its hallway colour (src/render.rs, cell_colour).
  const colourAt = (x, y) =>
    page.evaluate(
      ([x, y]) => {
        const canvas = document.querySelector('#editor');
        const s = canvas.width / 30;
        return Array.from(
          canvas
            .getContext('2d')
            .getImageData(Math.floor((x + 0.5) * s), Math.floor((y + 0.5) * s), 1, 1)
            .data.slice(0, 3),
        );
      },
      [x, y],
    );
  assert.deepEqual(await colourAt(10, 10), [60, 60, 70], 'a drawn wall cell');
  assert.deepEqual(await colourAt(10, 14), [236, 236, 228], 'a hallway cell');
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
    return Array.from(window.__lsp.lib.World.onFloor('MIT-10-0', 4).cells());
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
    const { World, Trial } = window.__lsp.lib;
    const s = new Trial(World.generate('hallway', 3), { planner: 'lsp-gnn' });
    const stats = s.run();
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
      graph: { edges: panel.snap.overlay.graphEdges.length / 4, nodes: panel.snap.overlay.graphNodes.length / 2 },
      drawnSubgoals: panel.snap.overlay.subgoals.length / 4,
      frontier: panel.snap.frontier.length,
    };
  });
  assert.ok(info.subgoals.length > 0, 'LSP-GNN has subgoals');
  assert.ok(info.frontier >= info.subgoals.length, 'every subgoal stands for frontier cells');
  assert.ok(info.graph.edges > 0 && info.graph.nodes > 0, `the graph is drawn (${JSON.stringify(info.graph)})`);
  assert.equal(info.drawnSubgoals, info.subgoals.length, 'every subgoal is drawn');
  const s = info.subgoals[0];
  const at = await page.evaluate(({ x, y }) => window.__lsp.watch.clientPoint('lsp-gnn', x, y), s);
  await page.mouse.move(at.x, at.y);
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
  assert.match(await page.locator('#batch-table caption').textContent(), /^J-Intersection, seeds 10\.\.15\s/);
  const table = page.locator('#batch-table > table > tbody > tr');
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
  // Every trial links to Watch at its seed.
  const links = page.locator('#batch-table .batch-trials a.watch-link');
  assert.equal(await links.count(), 5);
  assert.match(
    await links.nth(2).getAttribute('href'),
    /env=jintersection&seed=12&planners=known%2Coptimistic%2Clsp-local%2Clsp-gnn&tab=watch/,
  );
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
  // Following a trial's link opens Watch on that seed.
  await page.locator('#batch-table .batch-trials summary').click();
  await page.locator('#batch-table .batch-trials a.watch-link').first().click();
  await page.waitForFunction(() => document.body.dataset.ready === 'true', null, { timeout: 60_000 });
  await page.waitForFunction(() => document.body.dataset.state === 'ready');
  assert.equal(
    await page.evaluate(() => [document.body.dataset.tab, document.getElementById('seed').value]).then(String),
    'watch,10',
  );
  assert.deepEqual(problems, []);
  await page.close();
});

/** Presses → `n` times, waiting for each step to arrive. */
async function stepForward(page, n) {
  for (let i = 0; i < n; i++) {
    await page.keyboard.press('ArrowRight');
    await page.waitForFunction(() => ['paused', 'finished'].includes(document.body.dataset.state));
  }
}

/** The colour (r, g, b) of the canvas pixel under a client position. */
const pixelAt = (page, selector, point) =>
  page.evaluate(
    ({ selector, point }) => {
      const canvas = document.querySelector(selector);
      const rect = canvas.getBoundingClientRect();
      const x = Math.floor(((point.x - rect.left) / rect.width) * canvas.width);
      const y = Math.floor(((point.y - rect.top) / rect.height) * canvas.height);
      return Array.from(canvas.getContext('2d').getImageData(x, y, 1, 1).data.slice(0, 3));
    },
    { selector, point },
  );

test('zoom with the wheel and by pinching, pan by dragging, in step across panels; markers stay visible; a click swaps the focus', async () => {
  const { page, problems } = await openPage('?env=university&seed=1&planners=known,optimistic,lsp-local,lsp-gnn', {
    width: 1440,
    height: 900,
  });
  await page.click('#watch-this');
  await page.waitForFunction(() => document.body.dataset.state === 'ready', null, { timeout: 60_000 });
  await stepForward(page, 5);
  const focused = page.locator('.panel.focused');
  assert.equal(await focused.getAttribute('data-planner'), 'lsp-gnn', 'LSP-GNN is the focus by default');
  const big = await focused.locator('canvas').boundingBox();
  const small = await page.locator('.panel[data-planner="known"] canvas').boundingBox();
  assert.ok(big.width > 2.5 * small.width, `the focused panel is large (${big.width} vs ${small.width} px)`);
  // The wheel zooms about the cursor: the cell under it stays under it.
  const robot = await page.evaluate(() => window.__lsp.watch.byId('lsp-gnn').snap.robot);
  const start = await page.evaluate((r) => window.__lsp.watch.clientPoint('lsp-gnn', r.x, r.y), robot);
  const cursor = { x: Math.round(start.x), y: Math.round(start.y) };
  const cellUnder = () =>
    page.evaluate((c) => {
      const w = window.__lsp.watch;
      const { x, y } = w.cellAt(w.byId('lsp-gnn'), c.x, c.y);
      return { x, y };
    }, cursor);
  const under = await cellUnder();
  await page.mouse.move(cursor.x, cursor.y);
  for (let i = 0; i < 6; i++) await page.mouse.wheel(0, -250);
  await page.waitForFunction(() => window.__lsp.watch.view.zoom > 5);
  const underAfter = await cellUnder();
  assert.ok(
    Math.hypot(underAfter.x - under.x, underAfter.y - under.y) < 0.01,
    `the cell under the cursor stays under it (${JSON.stringify(under)} → ${JSON.stringify(underAfter)})`,
  );
  const after = await page.evaluate((r) => window.__lsp.watch.clientPoint('lsp-gnn', r.x, r.y), robot);
  // Markers keep their size on screen: just behind the robot's centre (away from its white
  // heading tick) the pixel is the robot's colour at this zoom.
  const behind = { x: after.x - 3 * Math.cos(robot.heading), y: after.y - 3 * Math.sin(robot.heading) };
  assert.deepEqual(await pixelAt(page, '.panel.focused canvas', behind), [0x0b, 0x5d, 0x2a]);
  // Dragging pans by exactly the distance dragged.
  const view0 = await page.evaluate(() => ({ ...window.__lsp.watch.view }));
  await page.mouse.down();
  await page.mouse.move(cursor.x + 40, cursor.y + 25, { steps: 4 });
  await page.mouse.up();
  const moved = await page.evaluate((r) => window.__lsp.watch.clientPoint('lsp-gnn', r.x, r.y), robot);
  assert.ok(
    Math.abs(moved.x - after.x - 40) < 2 && Math.abs(moved.y - after.y - 25) < 2,
    `the map follows the drag: (${after.x}, ${after.y}) → (${moved.x}, ${moved.y})`,
  );
  const view1 = await page.evaluate(() => ({ ...window.__lsp.watch.view }));
  assert.equal(view1.zoom, view0.zoom, 'a drag does not zoom');
  const knownShift = await page.evaluate(
    ({ r, v0 }) => {
      const w = window.__lsp.watch;
      const now = w.clientPoint('known', r.x, r.y);
      const view = w.view;
      w.view = v0;
      const then = w.clientPoint('known', r.x, r.y);
      w.view = view;
      return { dx: now.x - then.x, dy: now.y - then.y, rect: w.byId('known').canvas.getBoundingClientRect().width };
    },
    { r: robot, v0: view0 },
  );
  const ratio = knownShift.rect / big.width;
  assert.ok(
    Math.abs(knownShift.dx - 40 * ratio) < 2 && Math.abs(knownShift.dy - 25 * ratio) < 2,
    `the small panels pan with it (${knownShift.dx.toFixed(1)}, ${knownShift.dy.toFixed(1)})`,
  );
  // Two touch pointers moving apart zoom in about their midpoint.
  const zoomBefore = view1.zoom;
  await page.evaluate(() => {
    const canvas = document.querySelector('.panel.focused canvas');
    const r = canvas.getBoundingClientRect();
    const cx = r.left + r.width / 2;
    const cy = r.top + r.height / 2;
    const fire = (type, id, x) =>
      canvas.dispatchEvent(
        new PointerEvent(type, { pointerId: id, pointerType: 'touch', clientX: x, clientY: cy, bubbles: true }),
      );
    fire('pointerdown', 11, cx - 20);
    fire('pointerdown', 12, cx + 20);
    for (let d = 20; d <= 60; d += 10) {
      fire('pointermove', 11, cx - d);
      fire('pointermove', 12, cx + d);
    }
    fire('pointerup', 11, cx - 60);
    fire('pointerup', 12, cx + 60);
  });
  const pinched = await page.evaluate(() => window.__lsp.watch.view.zoom);
  assert.ok(Math.abs(pinched / zoomBefore - 3) < 0.05, `pinching 40 → 120 px zooms 3× (${zoomBefore} → ${pinched})`);
  await page.screenshot({ path: `${screenshots}/zoom.png` });
  // Double-click fits the map again; a click on a small panel makes it the focus.
  await page.dblclick('.panel.focused canvas');
  assert.deepEqual(await page.evaluate(() => window.__lsp.watch.view), { zoom: 1, cx: null, cy: null });
  await page.click('.panel[data-planner="optimistic"] canvas');
  assert.equal(await page.locator('.panel.focused').getAttribute('data-planner'), 'optimistic');
  assert.equal(await page.locator('.panel.focused').count(), 1);
  assert.deepEqual(problems, []);
  await page.close();
});

test('the timeline keeps every step: back, scrub and forward show the trials as they were, in lockstep', async () => {
  const { page, problems } = await openPage('?env=hallway&seed=5&planners=known,optimistic,lsp-gnn');
  await page.click('#watch-this');
  await page.waitForFunction(() => document.body.dataset.state === 'ready');
  assert.equal(await page.locator('#back').isDisabled(), true, 'nothing to go back to at the start');
  const atStart = await canvasSummary(page, '[data-planner="lsp-gnn"] canvas');
  await stepForward(page, 12);
  assert.equal(await page.locator('#time-label').textContent(), 'step 12 of 12…');
  const at12 = await canvasSummary(page, '[data-planner="lsp-gnn"] canvas');
  const stats12 = await page.evaluate(() => window.__lsp.watch.byId('lsp-gnn').snap.stats);
  // Three steps back: every panel shows step 9, and LSP-GNN's numbers are those of a fresh
  // trial run for 9 steps.
  for (let i = 0; i < 3; i++) await page.keyboard.press('ArrowLeft');
  assert.equal(await page.evaluate(() => window.__lsp.watch.time), 9);
  for (const planner of ['known', 'optimistic', 'lsp-gnn'])
    assert.equal(await page.locator(`[data-planner="${planner}"] .steps`).textContent(), '9');
  const fresh = await page.evaluate(async () => {
    const { World, Trial } = window.__lsp.lib;
    const s = new Trial(World.generate('hallway', 5), { planner: 'lsp-gnn' });
    s.run({ maxSteps: 9 });
    const out = { stats: s.stats(), robot: s.robot(), explanation: s.explanation(), subgoals: s.subgoals() };
    s.free();
    return out;
  });
  const shown = await page.evaluate(() => {
    const snap = window.__lsp.watch.byId('lsp-gnn').snap;
    return { stats: snap.stats, robot: snap.robot, explanation: snap.explanation, subgoals: snap.subgoals };
  });
  assert.equal(shown.stats.costCells, fresh.stats.costCells);
  assert.deepEqual(shown.robot, fresh.robot);
  assert.deepEqual(shown.explanation, fresh.explanation);
  const opinionless = (subgoals) => subgoals.map(({ second, ...rest }) => rest);
  assert.deepEqual(opinionless(shown.subgoals), opinionless(fresh.subgoals));
  // Scrub to step 2 with the slider, then forward one step without asking the worker.
  await page.locator('#timeline').fill('2');
  assert.equal(await page.locator('[data-planner="lsp-gnn"] .steps').textContent(), '2');
  await page.keyboard.press('ArrowRight');
  assert.equal(await page.locator('[data-planner="lsp-gnn"] .steps').textContent(), '3');
  assert.equal(await page.evaluate(() => window.__lsp.watch.live), 12, 'replaying kept steps runs nothing new');
  // Step 0 looks as it did at the start, and back at 12 as it did then.
  await page.locator('#timeline').fill('0');
  assert.deepEqual(await canvasSummary(page, '[data-planner="lsp-gnn"] canvas'), atStart);
  await page.locator('#timeline').fill('12');
  assert.deepEqual(await canvasSummary(page, '[data-planner="lsp-gnn"] canvas'), at12);
  assert.deepEqual(await page.evaluate(() => window.__lsp.watch.byId('lsp-gnn').snap.stats), stats12);
  // A step from the end of the kept steps runs a new one.
  await stepForward(page, 1);
  assert.equal(await page.evaluate(() => window.__lsp.watch.live), 13);
  assert.deepEqual(problems, []);
  await page.close();
});

test('the explanation panel shows the chosen order, Eq. 2 costs and both learned predictions, as the planner computed them', async () => {
  const { page, problems } = await openPage('?env=university&seed=1&planners=lsp-local,lsp-gnn', {
    width: 1440,
    height: 900,
  });
  await page.click('#watch-this');
  await page.waitForFunction(() => document.body.dataset.state === 'ready', null, { timeout: 60_000 });
  await stepForward(page, 8);
  const record = await page.evaluate(() => window.__lsp.watch.byId('lsp-gnn').snap);
  const e = record.explanation;
  assert.ok(e && e.order.length >= 2, 'LSP-GNN has an order of several subgoals');
  const why = page.locator('#why');
  assert.equal(await why.getAttribute('data-planner'), 'lsp-gnn');
  assert.match(await why.locator('h3').textContent(), new RegExp(`heads for subgoal ${e.order[0]}$`));
  // The rows follow the chosen order, with the planner's own numbers.
  const rows = why.locator('tbody tr[data-subgoal]');
  for (let k = 0; k < e.order.length; k++) {
    const row = rows.nth(k);
    const s = record.subgoals.find((g) => g.id === e.order[k]);
    assert.equal(await row.getAttribute('data-subgoal'), String(s.id));
    assert.equal(await row.locator('.ps').textContent(), s.ps.toFixed(2));
    assert.equal(await row.locator('.rs').textContent(), s.rs.toFixed(1));
    assert.equal(await row.locator('.re').textContent(), s.re.toFixed(1));
    assert.equal(await row.locator('.distance').textContent(), s.distance.toFixed(1));
    const alt = e.alternatives.find((a) => a.first === s.id);
    assert.equal(await row.locator('.first-cost').textContent(), alt.expectedCost.toFixed(1));
    // LSP-Local's opinion on the same subgoal at the same observation.
    assert.ok(s.second, 'a second opinion for every subgoal');
    assert.equal(await row.locator('.second-ps').textContent(), s.second.ps.toFixed(2));
  }
  // Eq. 2 by hand for the chosen order (the distances between subgoals are the planner's, so
  // check the terms it gives us: the first term of the order from the robot).
  const first = record.subgoals.find((g) => g.id === e.order[0]);
  const firstTerm = first.distance + first.ps * first.rs + (1 - first.ps) * first.re;
  assert.ok(e.expectedCost >= firstTerm - 1e-6 || first.ps === 1, 'the order costs at least its first term');
  if (e.reason === 'cheapest') {
    const best = Math.min(...e.alternatives.map((a) => a.expectedCost ?? Infinity));
    assert.ok(Math.abs(e.expectedCost - best) < 1e-6, 'the chosen order is the cheapest');
  }
  const reason = await why.locator('.why-reason').textContent();
  assert.match(reason, new RegExp(e.expectedCost.toFixed(1)));
  // The same numbers from a session the test makes itself.
  const own = await page.evaluate(async () => {
    const { World, Trial } = window.__lsp.lib;
    const json = window.__lsp.app.loadedJson;
    const s = new Trial(World.fromJson(json, { like: 'university' }), { planner: 'lsp-gnn' });
    s.compareWith('lsp-local');
    s.run({ maxSteps: 8 });
    const out = { explanation: s.explanation(), subgoals: s.subgoals() };
    s.free();
    return out;
  });
  assert.deepEqual(own.explanation, e);
  assert.deepEqual(own.subgoals, record.subgoals);
  // When the target changes, the panel says from which to which and what the robot saw since.
  let change = null;
  for (let k = 0; k < 60 && !change; k++) {
    await stepForward(page, 1);
    change = await page.evaluate(() => {
      const records = window.__lsp.watch.byId('lsp-gnn').records;
      const t = records.length - 1;
      const [now, before] = [records[t].explanation?.order[0], records[t - 1].explanation?.order[0]];
      return now !== undefined && before !== undefined && now !== before
        ? { t, now, before, seen: records[t - 1].revealedCount }
        : null;
    });
  }
  assert.ok(change, 'the target changed within 60 steps');
  assert.equal(
    await why
      .locator('.why-change')
      .textContent()
      .then((t) => t.split(':')[0]),
    `The target changed from subgoal ${change.before} to subgoal ${change.now}`,
  );
  assert.match(
    await why.locator('.why-change').textContent(),
    new RegExp(`: ${change.seen} cells seen since the last plan`),
  );
  // A step earlier there is a change line only if the target changed then too.
  await page.locator('#timeline').fill(String(change.t - 1));
  const changedBefore = await page.evaluate((t) => {
    const r = window.__lsp.watch.byId('lsp-gnn').records;
    const [a, b] = [r[t - 1].explanation?.order[0], r[t - 2]?.explanation?.order[0]];
    return a !== undefined && b !== undefined && a !== b;
  }, change.t);
  assert.equal(await why.locator('.why-change').count(), changedBefore ? 1 : 0);
  await page.locator('#timeline').fill(String(change.t));
  // Focusing LSP-Local explains LSP-Local, with LSP-GNN's opinion beside it from the next step.
  await page.click('.panel[data-planner="lsp-local"] canvas');
  assert.equal(await why.getAttribute('data-planner'), 'lsp-local');
  await stepForward(page, 1);
  assert.match(await why.locator('thead').textContent(), /ps \(LSP-GNN\)/);
  await page.click('.panel[data-planner="lsp-gnn"] canvas');
  await page.locator('.focus-column').screenshot({ path: `${screenshots}/explanation.png` });
  assert.deepEqual(problems, []);
  await page.close();
});

test('a seen goal with a shorter way through unknown space is a row of its own in the explanation', async () => {
  // Random map 236: at step 14 LSP-GNN sees the goal, but a way through unknown space is shorter
  // by more than the switch margin, so the known route is weighed beside the subgoals (found by
  // stepping the package's Session over seeds 0..300 and reading its explanation).
  const { page, problems } = await openPage('?env=random&seed=236&planners=lsp-gnn', { width: 1440, height: 900 });
  await page.click('#watch-this');
  await page.waitForFunction(() => document.body.dataset.state === 'ready', null, { timeout: 60_000 });
  await stepForward(page, 14);
  const e = await page.evaluate(() => window.__lsp.watch.byId('lsp-gnn').snap.explanation);
  const GOAL_ID = 4294967295;
  assert.ok(e.order.includes(GOAL_ID), 'the goal is in the order');
  const row = page.locator(`#why tbody tr[data-subgoal="${GOAL_ID}"]`);
  assert.equal(await row.locator('td').nth(1).textContent(), 'goal');
  assert.equal(await row.locator('td').first().textContent(), String(e.order.indexOf(GOAL_ID) + 1));
  assert.equal(await row.locator('.ps').textContent(), '1.00');
  // A sure choice: trying it first costs exactly its distance, the known route's length.
  const alt = e.alternatives.find((a) => a.first === GOAL_ID);
  assert.equal(await row.locator('.first-cost').textContent(), alt.expectedCost.toFixed(1));
  assert.equal(await row.locator('.distance').textContent(), alt.expectedCost.toFixed(1));
  assert.deepEqual(problems, []);
  await page.close();
});

test('Copy link puts the drawn map, start, goal and planners in the URL; the link opens the same trial', async () => {
  const { page, problems } = await openPage();
  await page.fill('#blank-width', '40');
  await page.fill('#blank-height', '24');
  await page.click('#blank');
  // A wall drawn by touch (pointer events of a finger), with a gap at the bottom.
  await page.evaluate(() => {
    const canvas = document.getElementById('editor');
    const m = window.__lsp.app.map;
    const r = canvas.getBoundingClientRect();
    const at = (x, y) => ({
      clientX: r.left + ((x + 0.5) / m.width) * r.width,
      clientY: r.top + ((y + 0.5) / m.height) * r.height,
    });
    const fire = (type, x, y) =>
      canvas.dispatchEvent(
        new PointerEvent(type, { pointerId: 7, pointerType: 'touch', button: 0, bubbles: true, ...at(x, y) }),
      );
    fire('pointerdown', 20, 0);
    for (let y = 1; y <= 18; y++) fire('pointermove', 20, y);
    fire('pointerup', 20, 18);
  });
  const drawn = await mapOf(page);
  assert.ok(drawn.walls > 2 * 40 + 2 * 22 + 15, `the touch stroke drew a wall (${drawn.walls} wall cells)`);
  await page.click('#watch-this');
  await page.waitForFunction(() => document.body.dataset.state === 'ready');
  for (const box of await page.locator('#planner-toggles input').all()) await box.uncheck();
  await page.check('#planner-toggles input[value=optimistic]');
  await page.check('#planner-toggles input[value=lsp-gnn]');
  await page.waitForFunction(
    () => document.body.dataset.state === 'ready' && document.querySelectorAll('.panel').length === 2,
  );
  await stepForward(page, 3);
  await page.click('#share');
  await page.waitForFunction(() => document.getElementById('share-url').value !== '');
  const link = await page.locator('#share-url').inputValue();
  assert.match(link, /#share=[A-Za-z0-9_-]+$/);
  const cost = await page.locator('[data-planner="lsp-gnn"] .cost').textContent();
  await page.close();
  // Another visitor opens the link: same map, same planners, the same trial.
  const other = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  const errors = [];
  other.on('pageerror', (e) => errors.push(e.message));
  await other.goto(link);
  await other.waitForFunction(() => document.body.dataset.ready === 'true', null, { timeout: 60_000 });
  await other.waitForFunction(() => document.body.dataset.state === 'ready');
  assert.equal(await other.evaluate(() => document.body.dataset.tab), 'watch');
  assert.deepEqual(await mapOf(other), drawn);
  const panels = await other.evaluate(() =>
    [...document.querySelectorAll('.panel')].map((p) => p.dataset.planner).sort(),
  );
  assert.deepEqual(panels, ['lsp-gnn', 'optimistic']);
  await stepForward(other, 3);
  assert.equal(await other.locator('[data-planner="lsp-gnn"] .cost').textContent(), cost);
  // A link cut short says so.
  await other.goto(`${link.slice(0, link.length - 40)}`);
  await other.reload();
  await other.waitForFunction(() => document.body.dataset.ready === 'true', null, { timeout: 60_000 });
  assert.match(await other.locator('#message').textContent(), /the link is damaged/);
  assert.deepEqual(errors, []);
  assert.deepEqual(problems, []);
  await other.close();
});

test('speed on the largest floor: four planners playing, steps per second and drawing time (reported)', async () => {
  const { page, problems } = await openPage('?env=university&floor=GHC2&seed=2&speed=60', { width: 1440, height: 900 });
  await page.click('#watch-this');
  await page.waitForFunction(() => document.body.dataset.state === 'ready', null, { timeout: 60_000 });
  const size = await page.evaluate(() => {
    const p = window.__lsp.watch.byId('lsp-gnn');
    return `${p.width} × ${p.height}`;
  });
  await page.keyboard.press('Space');
  await page
    .waitForFunction(() => document.body.dataset.state === 'finished', null, { timeout: 15_000 })
    .catch(() => page.keyboard.press('Space'));
  const t = await page.evaluate(() => ({
    draws: window.__lsp.watch.drawTimes,
    seconds: window.__lsp.watch.playSeconds(),
    steps: window.__lsp.watch.live,
  }));
  assert.ok(t.steps > 0 && t.draws.length > 0, 'the trials advanced while playing');
  const sorted = [...t.draws].sort((a, b) => a - b);
  console.log(
    `GHC2 (${size} cells), 4 planners, 60 steps/s asked: ${t.steps} steps in ${t.seconds.toFixed(1)} s (${(t.steps / t.seconds).toFixed(1)} steps/s of all four); drawing per update median ${sorted[sorted.length >> 1].toFixed(2)} / p90 ${sorted[Math.floor(0.9 * sorted.length)].toFixed(2)} ms over ${sorted.length} updates`,
  );
  assert.deepEqual(problems, []);
  await page.close();
});

test('the page loads compressed: wasm sent gzip; time to interactive locally and on a throttled 20 Mbit/s, 40 ms link (reported)', async () => {
  const times = {};
  // The server compresses a file once per version: the first request pays that, not the page.
  await (await fetch(`${base}@fs${wasmFile}`, { headers: { 'accept-encoding': 'gzip' } })).arrayBuffer();
  // And Vite transforms each page module on its first request: load the page once first.
  const warm = await browser.newPage();
  await warm.goto(base);
  await warm.waitForFunction(() => document.body.dataset.ready === 'true', null, { timeout: 120_000 });
  await warm.close();
  for (const [name, throttle] of [
    ['local', null],
    ['20 Mbit/s, 40 ms', { latency: 40, downloadThroughput: 20e6 / 8, uploadThroughput: 20e6 / 8 }],
  ]) {
    const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
    const cdp = await page.context().newCDPSession(page);
    await cdp.send('Network.enable');
    await cdp.send('Network.setCacheDisabled', { cacheDisabled: true });
    if (throttle) await cdp.send('Network.emulateNetworkConditions', { offline: false, ...throttle });
    let wasm = null;
    const sizes = new Map();
    cdp.on('Network.responseReceived', ({ requestId, response }) => {
      if (response.url.endsWith('/npm/wasm/lsp_gnn_bg.wasm'))
        wasm = { requestId, encoding: response.headers['Content-Encoding'] };
    });
    cdp.on('Network.loadingFinished', ({ requestId, encodedDataLength }) => sizes.set(requestId, encodedDataLength));
    const started = Date.now();
    await page.goto(base);
    await page.waitForFunction(() => document.body.dataset.ready === 'true', null, { timeout: 120_000 });
    times[name] = (Date.now() - started) / 1000;
    assert.ok(wasm, 'the wasm module was fetched');
    assert.equal(wasm.encoding, 'gzip', 'the wasm module is sent compressed');
    const transferred = sizes.get(wasm.requestId);
    const raw = readFileSync(wasmFile).length;
    assert.ok(transferred < raw / 2, `compressed on the wire: ${transferred} of ${raw} bytes`);
    times[`${name} wasm bytes`] = transferred;
    await page.close();
  }
  console.log(
    `time to interactive: local ${times.local.toFixed(2)} s, throttled to 20 Mbit/s and 40 ms ${times['20 Mbit/s, 40 ms'].toFixed(2)} s; wasm ${(times['local wasm bytes'] / 1e6).toFixed(2)} MB on the wire`,
  );
});

test('trial.draw puts the library picture into a canvas and an OffscreenCanvas, pixel for pixel', async () => {
  const { page, problems } = await openPage();
  const out = await page.evaluate(async () => {
    const { World, Trial } = window.__lsp.lib;
    const s = new Trial(World.generate('hallway', 3), { planner: 'lsp-gnn' });
    s.run({ maxSteps: 10 });
    const scale = 2;
    const [w, h] = [s.width * scale, s.height * scale];
    const expected = s.render({ scale });
    const same = (canvas) => {
      const context = canvas.getContext('2d', { willReadFrequently: true });
      s.draw(canvas, { scale });
      const got = context.getImageData(0, 0, w, h).data;
      let differ = 0;
      for (let i = 0; i < got.length; i++) if (got[i] !== expected[i]) differ++;
      return differ;
    };
    const onCanvas = same(Object.assign(document.createElement('canvas'), { width: w, height: h }));
    const onOffscreen = same(new OffscreenCanvas(w, h));
    const refusal = (canvas) => {
      try {
        s.draw(canvas, { scale });
      } catch (e) {
        return `${e.name}: ${e.message}`;
      }
      return 'drawn';
    };
    const gl = document.createElement('canvas');
    gl.getContext('bitmaprenderer');
    const refused = [refusal({}), refusal(gl)];
    s.free();
    return { onCanvas, onOffscreen, refused, bytes: expected.length, pixels: w * h };
  });
  assert.equal(out.bytes, 4 * out.pixels);
  assert.equal(out.onCanvas, 0, 'canvas pixels equal render()');
  assert.equal(out.onOffscreen, 0, 'OffscreenCanvas pixels equal render()');
  assert.match(out.refused[0], /^LspGnnError: draw needs a canvas or an OffscreenCanvas/);
  assert.match(out.refused[1], /^LspGnnError: draw: the canvas has no 2D context/);
  assert.deepEqual(problems, []);
  await page.close();
});

test('drawOverlay draws the layers where the view puts them, at any scale, and refuses bad scenes', async () => {
  const { page, problems } = await openPage();
  const out = await page.evaluate(() => {
    const { drawOverlay } = window.__lsp.lib;
    const canvas = new OffscreenCanvas(200, 120);
    const context = canvas.getContext('2d', { willReadFrequently: true });
    const pixel = (x, y) => Array.from(context.getImageData(x, y, 1, 1).data.slice(0, 3));
    const scene = (layers, view) => ({
      layers,
      subgoals: [6, 6, 1, 1],
      graphEdges: [1, 1, 12, 1],
      graphNodes: [1, 1, 12, 1],
      robot: { x: 2, y: 8, heading: 0 },
      goal: { x: 15, y: 9 },
      route: [1, 5, 14, 5],
      view,
    });
    const white = () => {
      context.fillStyle = '#fff';
      context.fillRect(0, 0, 200, 120);
    };
    white();
    // 10 pixels per cell, offset (5, 0), one unit per pixel.
    drawOverlay(canvas, scene(['subgoals', 'route'], { scale: 10, x: 5, y: 0, unit: 1 }));
    const at10 = {
      goal: pixel(155, 90),
      subgoal: pixel(65, 60),
      ring: pixel(73, 59),
      route: pixel(18, 50),
      graphOff: pixel(60, 10),
    };
    white();
    // The same scene zoomed out (4 pixels per cell): markers keep their size in pixels.
    drawOverlay(context, scene(['graph'], { scale: 4, x: 0, y: 0, unit: 1 }));
    const at4 = { goalEdge: pixel(60 + 5, 36), goalOutside: pixel(60 + 8, 36), graph: pixel(24, 4) };
    const refusal = (target, s) => {
      try {
        drawOverlay(target, s);
      } catch (e) {
        return `${e.name}: ${e.message}`;
      }
      return 'drawn';
    };
    const refused = [
      refusal({}, scene([], { scale: 1, x: 0, y: 0, unit: 1 })),
      refusal(canvas, { ...scene([], { scale: 1, x: 0, y: 0, unit: 1 }), view: undefined }),
      refusal(canvas, scene(['fog'], { scale: 1, x: 0, y: 0, unit: 1 })),
      refusal(canvas, scene([], { scale: 0, x: 0, y: 0, unit: 1 })),
      refusal(canvas, { ...scene([], { scale: 1, x: 0, y: 0, unit: 1 }), route: [1, 2, 3] }),
    ];
    // trial.overlay() holds what the trial's own views say.
    const { World, Trial } = window.__lsp.lib;
    const trial = new Trial(World.generate('hallway', 3), { planner: 'lsp-gnn' });
    trial.run({ maxSteps: 20 });
    const o = trial.overlay({ graph: true });
    const views = trial.subgoals();
    const g = trial.graph();
    const goalNode = g.nodes.length - 1;
    const consistent = {
      subgoals: o.subgoals.length === 4 * views.length,
      values: views.every(
        (v, i) =>
          Math.abs(o.subgoals[4 * i] - v.x) < 1e-4 &&
          Math.abs(o.subgoals[4 * i + 1] - v.y) < 1e-4 &&
          Math.abs(o.subgoals[4 * i + 2] - v.ps) < 1e-6 &&
          o.subgoals[4 * i + 3] === (v.order === 0 ? 1 : 0),
      ),
      edges: o.graphEdges.length / 4 === g.edges.filter((e) => e.a !== goalNode && e.b !== goalNode).length,
      nodes: o.graphNodes.length / 2 === g.nodes.filter((n) => n.kind === 'structural').length,
      trajectory: o.trajectory.length === 2 * trial.trajectory().length,
      noGraph: trial.overlay().graphEdges.length === 0,
    };
    trial.free();
    return { at10, at4, refused, consistent };
  });
  assert.deepEqual(out.at10.goal, [200, 40, 200], 'the goal at (15, 9) · 10 + (5, 0)');
  assert.deepEqual(out.at10.subgoal, [0, 200, 60], 'a subgoal of ps 1 is green');
  assert.deepEqual(out.at10.ring, [17, 17, 17], "the target's ring, 9 px out");
  assert.deepEqual(out.at10.route, [208, 122, 0], 'the dashed route starts solid');
  assert.deepEqual(out.at10.graphOff, [255, 255, 255], 'no graph with its layer off');
  assert.deepEqual(out.at4.goalEdge, [200, 40, 200], 'the goal keeps its 7 px radius at 4 px per cell');
  assert.deepEqual(out.at4.goalOutside, [255, 255, 255]);
  assert.notDeepEqual(out.at4.graph, [255, 255, 255], 'the graph edge with its layer on');
  assert.match(out.refused[0], /^LspGnnError: drawOverlay needs a canvas/);
  assert.match(out.refused[1], /^LspGnnError: drawOverlay: the scene has no view/);
  assert.match(out.refused[2], /^LspGnnError: unknown layer "fog"/);
  assert.match(out.refused[3], /^LspGnnError: drawOverlay: view needs finite scale > 0/);
  assert.match(out.refused[4], /^LspGnnError: drawOverlay: route has 3 numbers, not a multiple of 2/);
  assert.deepEqual(out.consistent, {
    subgoals: true,
    values: true,
    edges: true,
    nodes: true,
    trajectory: true,
    noGraph: true,
  });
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
