// The package README's browser example, as written, in headless Chromium: served as static files
// from the temporary project that installed the tarball (LSP_GNN_PACKAGE_PROJECT, set by
// scripts/test-package.mjs). It must load, run LSP-GNN to the goal, draw, and log no errors.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { mkdirSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { preview } from 'vite';
import { chromium } from 'playwright-core';

const project = process.env.LSP_GNN_PACKAGE_PROJECT;
const screenshots = fileURLToPath(new URL('../browser/screenshots', import.meta.url));

test('the browser example runs as written', { skip: project ? false : 'LSP_GNN_PACKAGE_PROJECT not set' }, async () => {
  const server = await preview({
    root: project,
    logLevel: 'error',
    build: { outDir: project },
    preview: { host: '127.0.0.1', port: 0 },
  });
  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM_PATH ?? '/usr/bin/chromium',
    headless: true,
    args: ['--no-sandbox', '--disable-gpu'],
  });
  try {
    const page = await browser.newPage({ viewport: { width: 800, height: 600 } });
    const problems = [];
    // Chromium asks for /favicon.ico, which the example (rightly) does not have.
    const favicon = (m) => new URL(m.location().url || 'about:blank').pathname === '/favicon.ico';
    page.on('console', (m) => {
      if ((m.type() === 'error' || m.type() === 'warning') && !favicon(m)) problems.push(`${m.type()}: ${m.text()}`);
    });
    page.on('pageerror', (e) => problems.push(`pageerror: ${e.message}`));
    const missing = [];
    page.on('response', (r) => {
      if (r.status() >= 400) missing.push(new URL(r.url()).pathname);
    });
    await page.goto(`${server.resolvedUrls.local[0]}browser.html`);
    await page.waitForFunction(() => /reached the goal|failed/.test(document.title), null, { timeout: 60_000 });
    assert.match(await page.title(), /^reached the goal after \d+\.\d m$/);
    const drawn = await page.evaluate(() => {
      const canvas = document.getElementById('map');
      const data = canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height).data;
      const colours = new Set();
      for (let i = 0; i < data.length; i += 4) colours.add((data[i] << 16) | (data[i + 1] << 8) | data[i + 2]);
      return { width: canvas.width, colours: [...colours].length };
    });
    assert.ok(drawn.width > 10, 'the canvas has the map size');
    assert.equal(drawn.colours, 4, 'unknown, wall, free and the trajectory are drawn');
    mkdirSync(screenshots, { recursive: true });
    await page.screenshot({ path: `${screenshots}/package-browser-example.png` });
    assert.deepEqual(missing, []);
    assert.deepEqual(problems, []);
  } finally {
    await browser.close();
    await new Promise((resolve) => server.httpServer.close(resolve));
  }
});
