// Node entry: `await init()` reads the wasm module from this package's files.
import { readFile } from 'node:fs/promises';
import { initSync } from './wasm/lsp_gnn.js';
import * as wasm from './wasm/lsp_gnn.js';
import { bind } from './lib.js';

export * from './lib.js';

let ready = null;

/** Loads the wasm module (models included). `input`: other wasm bytes or a module, if wanted. */
export function init(input) {
  ready ??= (async () => {
    const module = input ?? (await readFile(new URL('./wasm/lsp_gnn_bg.wasm', import.meta.url)));
    initSync({ module });
    bind(wasm);
  })();
  return ready;
}
