// Tests the npm package as users get it: packs npm/ (after `npm run build:package`), installs the
// tarball into a fresh temporary project, runs the README's Node example and the node:test suite
// there, type-checks the examples with tsc, runs the browser example in Chromium, and prints the
// tarball and wasm sizes.
import { execFileSync } from 'node:child_process';
import { copyFileSync, existsSync, mkdtempSync, readFileSync, readdirSync, statSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { gzipSync } from 'node:zlib';

const repo = fileURLToPath(new URL('..', import.meta.url));
const npmDir = join(repo, 'npm');
const fail = (message) => {
  console.error(`test-package: ${message}`);
  process.exit(1);
};
const run = (cmd, args, options = {}) => {
  try {
    execFileSync(cmd, args, { stdio: 'inherit', ...options });
  } catch {
    fail(`\`${[cmd, ...args].join(' ')}\` failed (in ${options.cwd ?? repo})`);
  }
};

if (!existsSync(join(npmDir, 'wasm/lsp_gnn_bg.wasm'))) fail('npm/wasm is missing: run `npm run build:package` first');

// The README shows the examples verbatim.
const readme = readFileSync(join(npmDir, 'README.md'), 'utf8');
for (const example of ['examples/node.mjs', 'examples/browser.html']) {
  if (!readme.includes(readFileSync(join(npmDir, example), 'utf8').trimEnd()))
    fail(`npm/README.md does not show ${example} as it is`);
}

const project = mkdtempSync(join(tmpdir(), 'lsp-gnn-package-'));
const packed = JSON.parse(
  execFileSync('npm', ['pack', npmDir, '--pack-destination', project, '--json'], { encoding: 'utf8' }),
);
const tarball = join(project, packed[0].filename);
writeFileSync(
  join(project, 'package.json'),
  JSON.stringify({ name: 'lsp-gnn-user', private: true, type: 'module' }, null, 2),
);
run('npm', ['install', '--no-audit', '--no-fund', '--offline', tarball], { cwd: project });
for (const example of ['node.mjs', 'browser.html', 'typed.ts'])
  copyFileSync(join(npmDir, 'examples', example), join(project, example));
copyFileSync(join(repo, 'tests/package/package.test.mjs'), join(project, 'package.test.mjs'));

console.log(`# the Node example (${project})`);
const output = execFileSync('node', ['node.mjs'], { cwd: project, encoding: 'utf8' });
process.stdout.write(output);
if (!/lsp-gnn reached the goal after \d/.test(output) || !/lsp-gnn: 3\/3 reached/.test(output))
  fail('the Node example did not report reaching the goal');

console.log('# tsc: the examples against the installed declarations');
writeFileSync(
  join(project, 'tsconfig.json'),
  JSON.stringify(
    {
      compilerOptions: {
        target: 'es2022',
        module: 'nodenext',
        moduleResolution: 'nodenext',
        strict: true,
        noEmit: true,
        allowJs: true,
        checkJs: true,
        lib: ['es2022', 'dom', 'esnext.disposable'],
        typeRoots: [join(repo, 'node_modules/@types')],
        types: ['node'],
        skipLibCheck: false,
      },
      files: ['node.mjs', 'typed.ts'],
    },
    null,
    2,
  ),
);
run(process.execPath, [join(repo, 'node_modules/typescript/bin/tsc'), '-p', 'tsconfig.json'], { cwd: project });

console.log('# node:test against the installed package');
run('node', ['--test', 'package.test.mjs'], {
  cwd: project,
  env: { ...process.env, LSP_GNN_SHARED_MAPS: join(repo, '../shared/maps') },
});

console.log('# the browser example in Chromium');
run('node', ['--test', join(repo, 'tests/package/browser.test.mjs')], {
  env: { ...process.env, LSP_GNN_PACKAGE_PROJECT: project },
});

const installed = join(project, 'node_modules/lsp-gnn');
const wasm = readFileSync(join(installed, 'wasm/lsp_gnn_bg.wasm'));
const files = readdirSync(installed, { recursive: true }).filter((f) => statSync(join(installed, f)).isFile());
const mb = (n) => `${(n / 1e6).toFixed(2)} MB`;
console.log(
  `# sizes: tarball ${mb(statSync(tarball).size)} (${packed[0].entryCount} files); unpacked ${mb(packed[0].unpackedSize)}; ` +
    `wasm ${mb(wasm.length)} raw, ${mb(gzipSync(wasm, { level: 9 }).length)} gzip; installed files: ${files.sort().join(', ')}`,
);
