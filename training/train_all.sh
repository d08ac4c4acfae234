#!/usr/bin/env bash
# Data → models → parity fixtures for every environment, as committed in models/.
# Run from the repository root: bash training/train_all.sh [DATA_DIR]
# (needs the Python packages of training/requirements.txt and a release build of the CLI).
set -euo pipefail
data=${1:-/tmp/lsp-gnn-data}
mkdir -p "$data"
cargo build --release
cli=./target/release/lsp-gnn

# name  train seeds  val seeds    sample  gnn steps  batch  local steps  gnn width  local width
plan=(
  "jintersection 0..400   5000..5060   0.25 2000  32 2000  8  8"
  "hallway       0..2000  20000..20100 0.2  24000 48 16000 8  8"
  "university    0..2000  20000..20080 0.2  12000 48 16000 32 32"
)
for row in "${plan[@]}"; do
  read -r env train val sample gnn_steps batch local_steps gnn_width local_width <<<"$row"
  $cli gen-data --env "$env" --seeds "$train" --sample "$sample" --out "$data/$env-train.jsonl.gz"
  $cli gen-data --env "$env" --seeds "$val" --sample "$sample" --out "$data/$env-val.jsonl.gz"
  python3 training/train.py --model gnn --train "$data/$env-train.jsonl.gz" --val "$data/$env-val.jsonl.gz" \
    --steps "$gnn_steps" --batch "$batch" --width "$gnn_width" --out "models/$env-gnn.onnx" | tee "$data/$env-gnn.log"
  python3 training/train.py --model local --train "$data/$env-train.jsonl.gz" --val "$data/$env-val.jsonl.gz" \
    --steps "$local_steps" --width "$local_width" --out "models/$env-local.onnx" | tee "$data/$env-local.log"
  python3 training/make_fixture.py "$env" "$data/$env-val.jsonl.gz"
done
