#!/usr/bin/env bash
# Fuzzes every parser for SECONDS (default 60) each, outside CI: bash fuzz/run-all.sh [SECONDS]
# Needs a nightly toolchain and `cargo install cargo-fuzz --locked`. The growing corpora live in
# $FUZZ_CORPUS (default /tmp/lsp-gnn-fuzz-corpus), seeded from fuzz/corpus; crashes land in
# fuzz/artifacts/TARGET/ and become regression tests (tests/fixtures/fuzz/).
set -uo pipefail
seconds=${1:-60}
corpus=${FUZZ_CORPUS:-/tmp/lsp-gnn-fuzz-corpus}
cd "$(dirname "$0")"
cargo +nightly fuzz build --release || exit 1
status=0
for target in map_json png ros vector_map onnx; do
  mkdir -p "$corpus/$target" && cp corpus/"$target"/* "$corpus/$target/"
  # The committed models seed the ONNX target too (real graphs, every operator the runtime has).
  [ "$target" = onnx ] && cp ../models/*.onnx ../tests/fixtures/*.onnx "$corpus/$target/"
  if cargo +nightly fuzz run --release "$target" "$corpus/$target" -- -max_total_time="$seconds" -rss_limit_mb=4096 \
      > "$corpus/$target.log" 2>&1; then
    echo "$target: no crash in ${seconds} s ($(grep -E '^#[0-9]+' "$corpus/$target.log" | tail -1 | awk '{print $1}') runs)"
  else
    echo "$target: CRASH, see $corpus/$target.log and fuzz/artifacts/$target/"
    status=1
  fi
done
exit $status
