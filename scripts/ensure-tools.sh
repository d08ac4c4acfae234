#!/usr/bin/env bash
# Installs what building and testing need, skipping whatever is already there:
# the wasm32 target, wasm-bindgen-cli (from crates.io, pinned to the crate's wasm-bindgen; with
# cargo it is all scripts/wasm.mjs needs), ruff (PyPI), node packages, and Debian's Chromium
# (tests).
set -euo pipefail
cd "$(dirname "$0")/.."

WASM_BINDGEN_VERSION=0.2.130

if ! rustup target list --installed | grep -q '^wasm32-unknown-unknown$'; then
  rustup target add wasm32-unknown-unknown
fi
if ! command -v wasm-bindgen >/dev/null || [[ "$(wasm-bindgen --version)" != "wasm-bindgen $WASM_BINDGEN_VERSION" ]]; then
  # Not --locked: its lockfile wants a webpki-roots version the registry mirror lacks. Without
  # TLS (the test runner only talks to Node) and at opt-level 1 it builds in about two thirds of
  # the time (docs/testing.md) and writes byte-identical bindings.
  CARGO_PROFILE_RELEASE_OPT_LEVEL=1 CARGO_PROFILE_RELEASE_LTO=false \
    cargo install wasm-bindgen-cli --version "$WASM_BINDGEN_VERSION" --no-default-features --force
fi
if ! python3 -m ruff --version >/dev/null 2>&1; then
  # Python's linter and formatter (a single wheel from PyPI).
  python3 -m pip install --quiet ruff==0.17.5 || python3 -m pip install --quiet --user --break-system-packages ruff==0.17.5
fi
if [[ ! -d node_modules/vite || ! -d node_modules/playwright-core || ! -d node_modules/@biomejs/biome ]]; then
  npm ci
fi
if [[ "${LSP_GNN_SKIP_CHROMIUM:-}" != 1 ]] && ! command -v chromium >/dev/null; then
  if [[ "$(id -u)" == 0 ]]; then
    apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q chromium
  else
    echo "Chromium is needed for the browser tests: sudo apt-get install chromium (or set CHROMIUM_PATH)" >&2
  fi
fi
