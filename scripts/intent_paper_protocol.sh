#!/usr/bin/env bash
# [glove-telemanip]'s Table 1 both ways (a benchmark, minutes to hours): our shared networks (one
# network of 20 outputs, early stopping) and the paper's protocol (one network of output width m
# per lookahead m, a fixed number of epochs, assets/configs/intent_paper.toml), for the attention
# encoder and the LSTM, on one telemanip dataset; prints `hrigym eval-intent`'s table.
# Usage: scripts/intent_paper_protocol.sh DATA OUT [STRIDE] [LOOKAHEADS] [EPOCHS]
#   STRIDE      train on every STRIDE-th training window (default 1: all), for every network alike
#   LOOKAHEADS  the per-m networks (default "1 2 3 4 5 6 7 8 9 10 15 20", the paper's)
#   EPOCHS      the per-m networks' fixed epochs (default 200; the paper also lists 500)
# The two network kinds train in parallel, one libtorch thread each.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
DATA="${1:?usage: intent_paper_protocol.sh DATA OUT [STRIDE] [LOOKAHEADS] [EPOCHS]}"
OUT="${2:?usage: intent_paper_protocol.sh DATA OUT [STRIDE] [LOOKAHEADS] [EPOCHS]}"
STRIDE="${3:-1}"
LOOKAHEADS="${4:-1 2 3 4 5 6 7 8 9 10 15 20}"
EPOCHS="${5:-200}"
BIN="${HRIGYM:-target/release/hrigym}"
mkdir -p "$OUT"
printf '[learner]\nstride = %s\n' "$STRIDE" >"$OUT/shared.toml"
sed "s/^epochs = 200$/epochs = $EPOCHS/" assets/configs/intent_paper.toml >"$OUT/paper.toml"
# The stride joins the paper's settings (its [learner] table already exists).
sed -i "s/^batch = 16$/batch = 16\nstride = $STRIDE/" "$OUT/paper.toml"
kind_runs() {
  local kind="$1"
  "$BIN" train intent --model "$kind" --data "$DATA" --config "$OUT/shared.toml" \
    --out "$OUT/shared-$kind" --force >"$OUT/shared-$kind.log" 2>&1
  for m in $LOOKAHEADS; do
    "$BIN" train intent --model "$kind" --data "$DATA" --config "$OUT/paper.toml" \
      --lookahead "$m" --out "$OUT/paper-$kind-m$m" --force >"$OUT/paper-$kind-m$m.log" 2>&1
  done
}
kind_runs attention &
a=$!
kind_runs lstm &
l=$!
wait $a
wait $l
args=(eval-intent --data "$DATA" --run "$OUT/shared-attention" --run "$OUT/shared-lstm")
for kind in attention lstm; do
  for m in $LOOKAHEADS; do
    args+=(--per-m "$OUT/paper-$kind-m$m")
  done
done
"$BIN" "${args[@]}" | tee "$OUT/table1.md"
