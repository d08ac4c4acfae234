// The dev server for the page (`npm start`, and the browser tests): www/ as the root, and the
// wasm module, scripts and styles sent gzip-compressed to browsers that accept it (the wasm file
// is ~18 MB raw, ~4 MB compressed), compressed once per file version.
import { readFileSync, statSync } from 'node:fs';
import { extname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { gzipSync } from 'node:zlib';

const repo = fileURLToPath(new URL('.', import.meta.url));
const root = fileURLToPath(new URL('./www', import.meta.url));
// The page is built on the npm package (npm/, its wasm in npm/wasm from `npm run build:package`).
const wasmDir = fileURLToPath(new URL('./npm/wasm/', import.meta.url));
const TYPES = { '.wasm': 'application/wasm', '.js': 'text/javascript', '.css': 'text/css' };
const compressed = new Map();

/** The gzip bytes of a file under www/, kept until the file changes. */
function gzipped(file) {
  const { mtimeMs, size } = statSync(file);
  const kept = compressed.get(file);
  if (kept && kept.mtimeMs === mtimeMs && kept.size === size) return kept.bytes;
  const bytes = gzipSync(readFileSync(file), { level: 6 });
  compressed.set(file, { mtimeMs, size, bytes });
  return bytes;
}

function compressStatic() {
  return {
    name: 'lsp-gnn-compress-static',
    configureServer(server) {
      server.middlewares.use((req, res, next) => {
        // `…wasm?url` and other queries are Vite's module requests, not the file.
        if ((req.url ?? '').includes('?')) return next();
        const path = decodeURIComponent(req.url ?? '');
        const type = TYPES[extname(path)];
        const accepts = /\bgzip\b/.test(req.headers['accept-encoding'] ?? '');
        // Only the built wasm package (served from outside the root as /@fs/…): page modules
        // go through Vite's own transforms.
        const file = path.startsWith('/@fs/') ? path.slice('/@fs'.length) : join(root, path);
        if (!type || !accepts || !file.startsWith(wasmDir)) return next();
        let bytes;
        try {
          bytes = gzipped(file);
        } catch {
          return next();
        }
        res.setHeader('Content-Type', type);
        res.setHeader('Content-Encoding', 'gzip');
        res.setHeader('Vary', 'Accept-Encoding');
        res.setHeader('Cache-Control', 'no-cache');
        res.end(bytes);
      });
    },
  };
}

export default {
  root,
  plugins: [compressStatic()],
  resolve: { alias: { 'lsp-gnn': join(repo, 'npm/index.js') } },
  server: { host: '127.0.0.1', fs: { allow: [repo] } },
  worker: { format: 'es' },
};
