// Builds and tests the wasm module with cargo and wasm-bindgen alone (what wasm-pack did, without
// installing wasm-pack: a bare machine saves its five-minute build):
//   node scripts/wasm.mjs build --target web|nodejs --out DIR   the library for wasm32, bound for
//                                                                the browser or Node (CommonJS)
//   node scripts/wasm.mjs test                                  the wasm tests (tests/web.rs) in Node
// Every build binds the same cargo artifact (profile wasm-release, whole-program LTO), so the
// package and the Node bindings share one compiled wasm32 library; the tests build with --release.
import { execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { parseArgs } from 'node:util';

const repo = fileURLToPath(new URL('..', import.meta.url));
const WASM_FLAGS = ['--target', 'wasm32-unknown-unknown', '--no-default-features'];

function run(cmd, args, env = {}) {
  console.log(`> ${[cmd, ...args].join(' ')}`);
  try {
    execFileSync(cmd, args, { cwd: repo, stdio: 'inherit', env: { ...process.env, ...env } });
  } catch {
    console.error(`wasm.mjs: \`${cmd} ${args.join(' ')}\` failed`);
    process.exit(1);
  }
}

/** Where cargo puts its artifacts (CARGO_TARGET_DIR, a config file, or ./target). */
function targetDir() {
  const metadata = execFileSync('cargo', ['metadata', '--format-version', '1', '--no-deps'], {
    cwd: repo,
    encoding: 'utf8',
    maxBuffer: 64 << 20,
  });
  return JSON.parse(metadata).target_directory;
}

const [command, ...rest] = process.argv.slice(2);
if (command === 'build') {
  const { values } = parseArgs({ args: rest, options: { target: { type: 'string' }, out: { type: 'string' } } });
  if (!['web', 'nodejs'].includes(values.target) || !values.out) {
    console.error('usage: node scripts/wasm.mjs build --target web|nodejs --out DIR');
    process.exit(2);
  }
  run('cargo', ['build', '--lib', '--profile', 'wasm-release', ...WASM_FLAGS]);
  const artifact = join(targetDir(), 'wasm32-unknown-unknown', 'wasm-release', 'lsp_gnn.wasm');
  const out = resolve(repo, values.out);
  mkdirSync(out, { recursive: true });
  run('wasm-bindgen', ['--target', values.target, '--out-dir', out, '--out-name', 'lsp_gnn', artifact]);
  if (values.target === 'nodejs') {
    // The bindings are CommonJS; the repository's package.json says "type": "module".
    const version = /^version = "([^"]+)"/m.exec(readFileSync(join(repo, 'Cargo.toml'), 'utf8'))[1];
    writeFileSync(
      join(out, 'package.json'),
      `${JSON.stringify({ name: 'lsp-gnn-node', version, type: 'commonjs', main: 'lsp_gnn.js', types: 'lsp_gnn.d.ts' }, null, 2)}\n`,
    );
  }
} else if (command === 'test') {
  // tests/web.rs only: the doc tests' empty result line would otherwise come last.
  run('cargo', ['test', '--release', ...WASM_FLAGS, '--test', 'web'], {
    CARGO_TARGET_WASM32_UNKNOWN_UNKNOWN_RUNNER: 'wasm-bindgen-test-runner',
  });
} else {
  console.error('usage: node scripts/wasm.mjs build --target web|nodejs --out DIR | test');
  process.exit(2);
}
