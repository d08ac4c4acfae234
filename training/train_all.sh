#!/usr/bin/env bash
# Data → models → parity fixtures for every environment, as committed in models/.
# Run from the repository root: bash training/train_all.sh [DATA_DIR]
# (needs the Python packages of training/requirements.txt and a release build of the CLI).
set -euo pipefail
data=${1:-/tmp/lsp-gnn-data}
mkdir -p "$data"
cargo build --release
cli=./target/release/lsp-gnn

# name  train seeds  val seeds    sample  gnn steps  batch  local steps  gnn width  local width  run seeds  choose by  gnn
# "choose by": "loss" exports each run's checkpoint of lowest validation loss; a seed range A..B
# keeps every checkpoint of the runs (one per training seed of "run seeds") and exports the one
# of lowest average planning cost on those `lsp-gnn eval` seeds (the last 4 GNN / 3 Local checkpoints of each run;
# select_by_cost.py). "gnn" = ensemble: each run's cheapest GNN checkpoint, averaged
# (ensemble.py); "single": the cheapest of all runs.
plan=(
  "jintersection 0..400   5000..5060   0.25 2000  32 2000  8  8  0 loss         single"
  "hallway       0..2000  20000..20100 0.2  24000 48 16000 8  8  0,1,3,4 20000..20100 ensemble"
  "random        0..8000  60000..60100 0.5  24000 48 -     8  -  0 70000..70500 single"
)
# The checkpoints select_by_cost.py chose when each model was committed (the hallway GNN's on
# 2026-12-24, the others under an earlier planner, with which today's choice differs: a tie;
# docs/results.md). Installed by name (training is deterministic, so they are the committed
# weights) rather than chosen again, so that a later planner change cannot swap them silently.
declare -A pinned=(
  [hallway-gnn]="s0/step-022800 s1/step-024000 s3/step-022800 s4/step-022800"
  [hallway-local]="s0/step-014400"
  [random-gnn]="s0/step-024000"
)
# Every committed model of these rows was trained on data whose subgoals were grouped as before
# 2026-12-24 (`--grouping connected`; the planners group by side since, docs/results.md), so the
# data are written that way here (train_mit.sh's university pair: by side, retrained on 2026-12-24).
# "-" in "local steps": no Local of its own (random maps use the university Local, which planned
# cheaper there than one trained on them; docs/results.md).
# The university pair: training/train_mit.sh (the MIT training buildings plus the amrl and
# procedural floors, chosen by cost on the MIT validation buildings), installed below.
for row in "${plan[@]}"; do
  read -r env train val sample gnn_steps batch local_steps gnn_width local_width run_seeds choose form <<<"$row"
  $cli gen-data --env "$env" --seeds "$train" --sample "$sample" --grouping connected --out "$data/$env-train.jsonl.gz"
  $cli gen-data --env "$env" --seeds "$val" --sample "$sample" --grouping connected --out "$data/$env-val.jsonl.gz"
  for model in gnn local; do
    if [ "$model" = local ] && [ "$local_steps" = - ]; then continue; fi
    if [ "$model" = gnn ]; then args=(--steps "$gnn_steps" --batch "$batch" --width "$gnn_width"); last=4; \
    else args=(--steps "$local_steps" --width "$local_width"); last=3; fi
    if [ "$choose" = loss ]; then
      python3 training/train.py --model $model --train "$data/$env-train.jsonl.gz" --val "$data/$env-val.jsonl.gz" \
        "${args[@]}" --out "models/$env-$model.onnx" | tee "$data/$env-$model.log"
      continue
    fi
    dirs=()
    for seed in ${run_seeds//,/ }; do
      # With pinned checkpoints, only the runs they come from.
      if [ -n "${pinned[$env-$model]:-}" ] && [[ " ${pinned[$env-$model]} " != *" s$seed/"* ]]; then continue; fi
      dirs+=("$data/$env-$model-s$seed")
      python3 training/train.py --model $model --train "$data/$env-train.jsonl.gz" --val "$data/$env-val.jsonl.gz" \
        "${args[@]}" --threads 1 --seed $seed --checkpoints "$data/$env-$model-s$seed" \
        --out "$data/$env-$model-s$seed.onnx" | tee "$data/$env-$model-s$seed.log"
    done
    if [ -n "${pinned[$env-$model]:-}" ]; then
      members=()
      for pin in ${pinned[$env-$model]}; do members+=("$data/$env-$model-$pin.pt"); done
      if [ "$model" = gnn ] && [ "$form" = ensemble ]; then
        python3 training/ensemble.py --members "${members[@]}" --out "models/$env-gnn.onnx"
      else
        cp "${members[0]}" "models/$env-$model.pt"
        python3 training/export.py --model $model --weights "models/$env-$model.pt" --out "models/$env-$model.onnx"
      fi
      continue
    fi
    if [ "$model" = gnn ] && [ "$form" = ensemble ]; then
      members=()
      for dir in "${dirs[@]}"; do
        python3 training/select_by_cost.py --model gnn --checkpoints "$dir" --env "$env" --seeds "$choose" \
          --last $last --cli "$cli" --out "$dir-chosen.onnx" | tee "$dir-choice.log"
        members+=("$dir-chosen.pt")
      done
      python3 training/ensemble.py --members "${members[@]}" --out "models/$env-gnn.onnx"
      continue
    fi
    python3 training/select_by_cost.py --model $model --checkpoints "${dirs[@]}" --env "$env" --seeds "$choose" \
      --last $last --cli "$cli" --out "models/$env-$model.onnx" | tee "$data/$env-$model-choice.log"
  done
  # A borrowed Local is installed below; its fixture waits for it.
  if [ "$local_steps" != - ]; then python3 training/make_fixture.py "$env" "$data/$env-val.jsonl.gz"; fi
done

bash training/train_mit.sh "$data/mit"
for model in gnn local; do
  cp "$data/mit/university-$model.onnx" "models/university-$model.onnx"
  cp "$data/mit/university-$model.pt" "models/university-$model.pt"
done
python3 training/make_fixture.py university "$data/mit/mit-val.jsonl.gz"
python3 training/make_fixture.py random "$data/random-val.jsonl.gz"
