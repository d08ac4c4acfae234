// Browser (and bundler) entry: `await init()` fetches and compiles the wasm module once.
import initWasm, * as wasm from './wasm/lsp_gnn.js';
import { bind } from './lib.js';

export * from './lib.js';

let ready = null;

/**
 * Loads the wasm module (about 1.1 MB gzip, models included). `input`: where to get it, when the
 * default (next to this file) does not suit — a URL, a Response, bytes or a WebAssembly.Module.
 */
export function init(input) {
  ready ??= initWasm(input === undefined ? undefined : { module_or_path: input }).then(() => bind(wasm));
  return ready;
}
