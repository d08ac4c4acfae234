#!/usr/bin/env bash
# The MIT-floor experiment of docs/results.md ("Retraining on the MIT training buildings"): data
# from the MIT training buildings plus the amrl and procedural floors, validation and choice by
# planning cost on the MIT validation buildings: the committed university pair (its GNN an
# ensemble of four runs trained on 6,000 MIT trials, its Local on 2,000). Writes to
# DATA_DIR only (train_all.sh installs the result into models/). Run from the repository root:
#   bash training/train_mit.sh [DATA_DIR]
set -euo pipefail
data=${1:-/tmp/lsp-gnn-mit}
mkdir -p "$data"
cargo build --release
cli=${LSP_GNN_CLI:-./target/release/lsp-gnn}

# Subgoals grouped by side, as the planners group them (the pair was retrained so on 2026-12-24).
$cli gen-data --env university --floor mit-training --seeds 0..2000 --sample 0.2 --out "$data/mit-train.jsonl.gz"
# The GNN's extra MIT trials (seeds 2000..6000; gen-data 0..6000 would write the same lines).
$cli gen-data --env university --floor mit-training --seeds 2000..6000 --sample 0.2 --out "$data/mit-train-more.jsonl.gz"
$cli gen-data --env university --seeds 0..1000 --sample 0.2 --out "$data/amrl-train.jsonl.gz"
$cli gen-data --env university --floor mit-validation --seeds 20000..20100 --sample 0.2 --out "$data/mit-val.jsonl.gz"
# gzip members concatenate into one valid file. The Local keeps the 2,000 MIT trials it was
# chosen with; the GNN gets all of them.
cat "$data/mit-train.jsonl.gz" "$data/amrl-train.jsonl.gz" >"$data/train.jsonl.gz"
cat "$data/mit-train.jsonl.gz" "$data/mit-train-more.jsonl.gz" "$data/amrl-train.jsonl.gz" >"$data/train-gnn.jsonl.gz"

# The GNN: an ensemble of four training runs with the within-graph ranking loss beside the
# cross-entropy (--rank-weight 1, since 2026-12-24 15 UTC) and each node's openness and facing as
# input (--node-features facing, since 2026-12-25 03:33 UTC), each run's cheapest of its last 4
# checkpoints when committed (run 0 step 11,900, run 1 step 12,600, run 2 step 14,000, run 3
# step 13,300).
# The runs are single-threaded and deterministic; two at a time use both cores.
# If one run fails the script stops; the trap stops the other run with it.
trap 'jobs -p | xargs -r kill 2>/dev/null' EXIT
members=()
for pair in "0 1" "2 3"; do
  pids=()
  for seed in $pair; do
    python3 training/train.py --model gnn --train "$data/train-gnn.jsonl.gz" --val "$data/mit-val.jsonl.gz" \
      --steps 14000 --batch 48 --width 32 --node-features facing --rank-weight 1 --threads 1 --seed $seed --checkpoints "$data/gnn-s$seed" \
      --out "$data/gnn-s$seed.onnx" >"$data/gnn-s$seed.log" 2>&1 &
    pids+=($!)
  done
  for _ in "${pids[@]}"; do wait -n; done
  for seed in $pair; do tail -n 1 "$data/gnn-s$seed.log"; done
done
# Each run's planning cost on the MIT validation seeds is reported (select_by_cost.py, its choice
# under today's planner in gnn-s*-choice.onnx), but the committed checkpoints are installed by name
# (training is deterministic on one machine, so there they are the committed weights; another
# machine may give other weights, models/README.md): a later planner change must not swap a
# member silently (docs/results.md).
pinned_gnn=(s0/step-011900 s1/step-012600 s2/step-014000 s3/step-013300)
for seed in 0 1 2 3; do
  python3 training/select_by_cost.py --model gnn --checkpoints "$data/gnn-s$seed" --env university \
    --floor mit-validation --seeds 20000..20100 --last 4 --cli "$cli" --out "$data/gnn-s$seed-choice.onnx"
  members+=("$data/gnn-${pinned_gnn[$seed]}.pt")
done
python3 training/ensemble.py --members "${members[@]}" --out "$data/university-gnn.onnx"
python3 training/train.py --model local --train "$data/train.jsonl.gz" --val "$data/mit-val.jsonl.gz" \
  --steps 16000 --width 32 --threads 1 --seed 0 --checkpoints "$data/local-s0" --out "$data/local-s0.onnx"
python3 training/select_by_cost.py --model local --checkpoints "$data/local-s0" --env university \
  --floor mit-validation --seeds 20000..20100 --last 4 --cli "$cli" --out "$data/local-choice.onnx"
# The Local's committed checkpoint, by name as the GNN's (today's choice is the same, step 14,400).
cp "$data/local-s0/step-014400.pt" "$data/university-local.pt"
python3 training/export.py --model local --weights "$data/university-local.pt" --out "$data/university-local.onnx"
# Then, on seeds no choice looked at:
#   $cli eval --env university --floor mit-validation --planners known,optimistic,lsp-local,lsp-gnn \
#     --gnn-model "$data/university-gnn.onnx" --local-model "$data/university-local.onnx" --seeds 30000..30250 --by-floor
