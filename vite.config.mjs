// The dev server for the page (`npm start`, and the browser tests): www/ as the root, and the
// wasm module, scripts and styles sent gzip-compressed to browsers that accept it (the wasm file
// is ~18 MB raw, ~4 MB compressed), compressed once per file version.
import { readFileSync, statSync } from 'node:fs';
import { extname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { gzipSync } from 'node:zlib';

const root = fileURLToPath(new URL('./www', import.meta.url));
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
        const path = decodeURIComponent((req.url ?? '').split('?')[0]);
        const type = TYPES[extname(path)];
        const accepts = /\bgzip\b/.test(req.headers['accept-encoding'] ?? '');
        // Only the built package: page modules go through Vite's own transforms.
        if (!type || !accepts || !path.startsWith('/pkg/')) return next();
        const file = join(root, path);
        if (!file.startsWith(root)) return next();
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
  server: { host: '127.0.0.1' },
};
