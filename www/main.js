// The page: three views over one map. Map (generate, draw, import, export) → Watch (the planners
// side by side, stepped together) and Batch (many seeds in a worker, table and plots).
// Built on the npm package's public API (npm/, aliased as 'lsp-gnn' by vite.config.mjs).
import * as lsp from 'lsp-gnn';
import wasmUrl from '../npm/wasm/lsp_gnn_bg.wasm?url';
import { MapModel } from './map.js';
import { Editor } from './editor.js';
import { importFiles, download, mapPng } from './files.js';
import { Watch, LAYERS } from './watch.js';
import { Batch } from './batch.js';
import { shareLink, sharedTrial } from './share.js';

const $ = (id) => document.getElementById(id);

async function compileWasm(url) {
  const response = fetch(url);
  try {
    return await WebAssembly.compileStreaming(response);
  } catch {
    // A server that sends another content type: compile from the bytes.
    return WebAssembly.compile(await (await fetch(url)).arrayBuffer());
  }
}

// The environment lists and planner check boxes, written once here for every view.
const ENVIRONMENTS = [
  ['jintersection', 'J-Intersection'],
  ['hallway', 'Parallel Hallway'],
  ['university', 'University Building'],
  ['random', 'Random map'],
];
const CHOICES = [
  ['known', 'Known', true],
  ['optimistic', 'Optimistic', true],
  ['lsp-local', 'LSP-Local', true],
  ['lsp-gnn', 'LSP-GNN', true],
  ['lsp-oracle', 'LSP oracle', false],
];
for (const id of ['env', 'like', 'batch-env']) {
  for (const [value, label] of ENVIRONMENTS) $(id).append(new Option(label, value));
}
for (const id of ['planner-toggles', 'batch-planners']) {
  for (const [value, label, checked] of CHOICES) {
    const box = Object.assign(document.createElement('input'), { type: 'checkbox', value, checked });
    const wrap = document.createElement('label');
    wrap.append(box, ` ${label}`);
    $(id).append(wrap);
  }
}
const ui = {
  env: $('env'),
  floor: $('floor'),
  floorChoice: $('floor-choice'),
  seed: $('seed'),
  generate: $('generate'),
  random: $('random'),
  blankWidth: $('blank-width'),
  blankHeight: $('blank-height'),
  blankResolution: $('blank-resolution'),
  blank: $('blank'),
  brush: $('brush'),
  undo: $('undo'),
  redo: $('redo'),
  clear: $('clear'),
  import: $('import'),
  pixelM: $('pixel-m'),
  like: $('like'),
  drop: $('drop'),
  mapInfo: $('map-info'),
  message: $('message'),
  watchThis: $('watch-this'),
  play: $('play'),
  step: $('step'),
  back: $('back'),
  share: $('share'),
  shareUrl: $('share-url'),
  reset: $('reset'),
  speed: $('speed'),
  speedValue: $('speed-value'),
  batchEnv: $('batch-env'),
  batchCount: $('batch-count'),
  batchFirst: $('batch-first'),
  batchRun: $('batch-run'),
  batchCancel: $('batch-cancel'),
};
const app = { map: null, tab: 'map', loadedMap: null, loadedVersion: -1, loadedJson: null };

function showError(error) {
  ui.message.textContent = error instanceof Error ? error.message : String(error);
}
function clearMessage() {
  ui.message.textContent = '';
}

// ---- Map view ---------------------------------------------------------------------------------

const editor = new Editor($('editor'), () => describeMap());

function setMap(map) {
  app.map = map;
  ui.like.value = map.like;
  editor.setMap(map);
  describeMap();
}

/** The map's size and whether the robot of the chosen models can drive from start to goal. */
function describeMap() {
  const map = app.map;
  const size = `${map.width} × ${map.height} cells at ${map.resolution} m`;
  try {
    const info = lsp.World.fromJson(map.toJson(), { like: ui.like.value });
    ui.mapInfo.textContent = `${size}; shortest path start → goal ${(info.shortestPathCells * map.resolution).toFixed(1)} m`;
    ui.mapInfo.className = 'ok';
    return true;
  } catch (error) {
    ui.mapInfo.textContent = `${size}; not ready to run: ${error.message}`;
    ui.mapInfo.className = 'problem';
    return false;
  }
}

function generate() {
  clearMessage();
  const seed = Number(ui.seed.value);
  const university = ui.env.value === 'university';
  ui.floorChoice.hidden = !university;
  try {
    const json =
      university && ui.floor.value
        ? lsp.World.onFloor(ui.floor.value, seed).toJson()
        : lsp.World.generate(ui.env.value, seed).toJson();
    setMap(MapModel.fromJson(json, lsp, ui.env.value));
    ui.batchEnv.value = ui.env.value;
    ui.batchFirst.value = String(seed);
  } catch (error) {
    showError(error);
  }
}

async function load(files) {
  clearMessage();
  try {
    setMap(await importFiles(files, lsp, { seed: Number(ui.seed.value) || 0, pixelM: Number(ui.pixelM.value) }));
  } catch (error) {
    showError(error);
  }
}

ui.generate.addEventListener('click', generate);
ui.env.addEventListener('change', generate);
ui.floor.addEventListener('change', generate);
ui.seed.addEventListener('change', generate);
ui.random.addEventListener('click', () => {
  ui.seed.value = String(Math.floor(Math.random() * 1e6));
  generate();
});
ui.blank.addEventListener('click', () => {
  clearMessage();
  try {
    setMap(
      MapModel.blank(
        Number(ui.blankWidth.value),
        Number(ui.blankHeight.value),
        Number(ui.blankResolution.value),
        ui.like.value,
      ),
    );
  } catch (error) {
    showError(error);
  }
});
for (const radio of document.querySelectorAll('input[name=tool]')) {
  radio.addEventListener('change', () => {
    editor.tool = radio.value;
  });
}
ui.brush.addEventListener('change', () => {
  editor.brush = Number(ui.brush.value);
});
const undo = () => {
  if (app.map.undo()) {
    editor.draw();
    describeMap();
  }
};
const redo = () => {
  if (app.map.redo()) {
    editor.draw();
    describeMap();
  }
};
ui.undo.addEventListener('click', undo);
ui.redo.addEventListener('click', redo);
ui.clear.addEventListener('click', () => {
  app.map.checkpoint();
  app.map.clear();
  editor.draw();
  describeMap();
});
ui.like.addEventListener('change', () => {
  app.map.like = ui.like.value;
  app.map.version++;
  describeMap();
});
ui.import.addEventListener('change', () => {
  if (ui.import.files.length) load(ui.import.files);
  ui.import.value = '';
});
ui.drop.addEventListener('dragover', (e) => {
  e.preventDefault();
  ui.drop.classList.add('over');
});
ui.drop.addEventListener('dragleave', () => ui.drop.classList.remove('over'));
ui.drop.addEventListener('drop', (e) => {
  e.preventDefault();
  ui.drop.classList.remove('over');
  load(e.dataTransfer.files);
});
$('export-json').addEventListener('click', () => download('map.json', app.map.toJson(), 'application/json'));
$('export-png').addEventListener('click', async () => download('map.png', await mapPng(app.map)));
$('export-ros').addEventListener('click', () => {
  const { pgm, yaml } = app.map.toRos('map');
  download('map.pgm', pgm, 'image/x-portable-graymap');
  download('map.yaml', yaml, 'text/yaml');
});

// ---- Watch view -------------------------------------------------------------------------------

// One compile of the wasm module, shared with the workers (instantiating a compiled module is
// quick); compiled while it downloads where the server sends it as application/wasm.
const module = await compileWasm(new URL(wasmUrl, import.meta.url));
await lsp.init(module);
for (const name of lsp.universityFloors()) ui.floor.append(new Option(name, name));

const watch = new Watch(
  module,
  {
    panels: $('panels'),
    summary: $('summary'),
    tooltip: $('tooltip'),
    frameTime: $('frame-time'),
    timeline: $('timeline'),
    timeLabel: $('time-label'),
    why: $('why'),
  },
  (state) => {
    document.body.dataset.state = state;
    ui.play.textContent = state === 'running' ? '⏸ Pause' : '▶ Play';
    ui.play.disabled = state === 'finished' || state === 'loading';
    ui.step.disabled = state === 'finished' || state === 'loading' || state === 'running';
    ui.back.disabled = state === 'loading' || state === 'ready';
  },
);
watch.onError = showError;

const chosenPlanners = (container) => [...container.querySelectorAll('input:checked')].map((i) => i.value);

/** Sessions for the current map; false (with the reason shown) when the map cannot be run. */
async function loadWatch() {
  clearMessage();
  if (!describeMap()) {
    showError(`This map cannot be run yet — ${ui.mapInfo.textContent.split('not ready to run: ')[1]}`);
    return false;
  }
  app.loadedJson = app.map.toJson();
  app.loadedVersion = app.map.version;
  app.loadedMap = app.map;
  const error = await watch.load(app.loadedJson, app.map.like, chosenPlanners($('planner-toggles')));
  if (error) showError(`Some planners cannot run on this map: ${error.message}`);
  return true;
}

ui.play.addEventListener('click', () => watch.play());
ui.step.addEventListener('click', () => watch.step());
ui.back.addEventListener('click', () => watch.back());
ui.share.addEventListener('click', async () => {
  const link = await shareLink(location.href, {
    map: app.loadedJson ?? app.map.toJson(),
    like: app.map.like,
    planners: chosenPlanners($('planner-toggles')),
  });
  ui.shareUrl.value = link;
  ui.shareUrl.hidden = false;
  ui.shareUrl.select();
  try {
    await navigator.clipboard.writeText(link);
    ui.share.textContent = 'Link copied';
  } catch {
    ui.share.textContent = 'Copy the link beside';
  }
  setTimeout(() => {
    ui.share.textContent = 'Copy link';
  }, 2000);
});
ui.reset.addEventListener('click', () => loadWatch());
ui.speed.addEventListener('input', () => {
  ui.speedValue.textContent = ui.speed.value;
  watch.speed = Number(ui.speed.value);
});
for (const box of $('planner-toggles').querySelectorAll('input')) box.addEventListener('change', () => loadWatch());
for (const box of $('layer-toggles').querySelectorAll('input')) {
  box.addEventListener('change', () => {
    if (box.checked) watch.layers.add(box.value);
    else watch.layers.delete(box.value);
    watch.render();
  });
}

// ---- Batch view -------------------------------------------------------------------------------

const batch = new Batch({
  progress: $('batch-progress'),
  status: $('batch-status'),
  table: $('batch-table'),
  plots: $('batch-plots'),
  downloads: $('batch-downloads'),
});
ui.batchRun.addEventListener('click', async () => {
  clearMessage();
  const count = Number(ui.batchCount.value),
    first = Number(ui.batchFirst.value);
  const planners = chosenPlanners($('batch-planners'));
  if (!Number.isInteger(count) || count < 1 || count > 1000)
    return showError(`trials ${ui.batchCount.value} is not a whole number from 1 to 1000`);
  if (!Number.isSafeInteger(first) || first < 0)
    return showError(`seed ${ui.batchFirst.value} is not a whole number ≥ 0`);
  if (planners.length === 0) return showError('choose at least one planner for the batch');
  ui.batchRun.disabled = true;
  ui.batchCancel.disabled = false;
  const label = ui.batchEnv.selectedOptions[0].text;
  await batch.run({ env: ui.batchEnv.value, label, planners, first, count, module });
  ui.batchRun.disabled = false;
  ui.batchCancel.disabled = true;
});
ui.batchCancel.addEventListener('click', () => batch.cancel());
$('batch-csv').addEventListener('click', () => batch.downloadCsv());
$('batch-json').addEventListener('click', () => batch.downloadJson());

// ---- Tabs, keys, start ------------------------------------------------------------------------

function showTab(tab) {
  const stale = app.loadedMap !== app.map || app.loadedVersion !== app.map.version;
  if (tab === 'watch' && stale && !describeMap()) {
    showError(`This map cannot be run yet — ${ui.mapInfo.textContent.split('not ready to run: ')[1]}`);
    tab = 'map';
  } else if (tab === 'watch' && stale) {
    loadWatch();
  }
  if (tab !== 'watch' && watch.state === 'running') {
    watch.stop();
    watch.setState('paused');
  }
  app.tab = tab;
  document.body.dataset.tab = tab;
  for (const button of document.querySelectorAll('[role=tab]'))
    button.setAttribute('aria-selected', String(button.dataset.tab === tab));
  for (const view of ['map', 'watch', 'batch']) $(`view-${view}`).hidden = view !== tab;
}
for (const button of document.querySelectorAll('[role=tab]'))
  button.addEventListener('click', () => showTab(button.dataset.tab));
ui.watchThis.addEventListener('click', () => {
  app.loadedVersion = -1;
  showTab('watch');
});

document.addEventListener('keydown', (event) => {
  const target = event.target;
  if (
    target instanceof HTMLSelectElement ||
    (target instanceof HTMLInputElement && !['checkbox', 'radio', 'range'].includes(target.type))
  )
    return;
  const ctrl = event.ctrlKey || event.metaKey;
  if (app.tab === 'map' && ctrl && event.key.toLowerCase() === 'z') {
    event.preventDefault();
    if (event.shiftKey) redo();
    else undo();
  } else if (app.tab === 'map' && ctrl && event.key.toLowerCase() === 'y') {
    event.preventDefault();
    redo();
  } else if (app.tab === 'watch' && !ctrl && event.key === ' ') {
    event.preventDefault();
    watch.play();
  } else if (app.tab === 'watch' && !ctrl && (event.key === 'ArrowRight' || event.key === 's')) {
    event.preventDefault();
    watch.step();
  } else if (app.tab === 'watch' && !ctrl && (event.key === 'ArrowLeft' || event.key === 'b')) {
    event.preventDefault();
    watch.back();
  } else if (app.tab === 'watch' && !ctrl && event.key === 'r') {
    event.preventDefault();
    loadWatch();
  }
});

const params = new URLSearchParams(location.search);
if (params.has('env')) ui.env.value = params.get('env');
if (params.has('seed')) ui.seed.value = params.get('seed');
if (params.has('floor')) ui.floor.value = params.get('floor');
if (params.has('speed')) {
  ui.speed.value = params.get('speed');
  ui.speedValue.textContent = ui.speed.value;
  watch.speed = Number(ui.speed.value);
}
if (params.has('planners')) {
  const wanted = params.get('planners').split(',');
  for (const box of $('planner-toggles').querySelectorAll('input')) box.checked = wanted.includes(box.value);
}
for (const layer of LAYERS) watch.layers.add(layer);

generate();
if (!app.map) setMap(MapModel.blank(60, 40, 0.4, 'hallway'));
let startTab = params.get('tab') ?? 'map';
try {
  const shared = await sharedTrial(location.hash);
  if (shared) {
    setMap(MapModel.fromJson(shared.map, lsp, shared.like));
    for (const box of $('planner-toggles').querySelectorAll('input')) box.checked = shared.planners.includes(box.value);
    startTab = 'watch';
  }
} catch (error) {
  showError(error);
}
showTab(startTab);
document.body.dataset.ready = 'true';
// For tests and the console.
window.__lsp = { app, watch, batch, editor, lib: lsp };
