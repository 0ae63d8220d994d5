#!/bin/sh
# Data-parallel training throughput (issue 17): `imapsim train` on one process and on two ranks
# over loopback, one torch thread each, the same global batch; prints the training windows per
# second that each run's epoch line reports (validation excluded) and their ratio.
#   bench/train_scaling.sh [DATA_DIR] [STEPS]      (default $IMAPSIM_DATA/womd/train, 60 steps)
set -eu
BIN=${IMAPSIM_BIN:-build/release/apps/imapsim}
DATA=${1:-${IMAPSIM_DATA:-../shared/data}/womd/train}
VAL=${IMAPSIM_DATA:-../shared/data}/womd/val
STEPS=${2:-60}
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
export OPENBLAS_NUM_THREADS=1
ARGS="train --model imap --variant map --data $DATA --val $VAL --val-stride 50 --seed 1 --epochs 1 --steps-per-epoch $STEPS --batch-size 32 --threads 1"
rate() { sed -n 's/.* \([0-9.]*\) windows\/s.*/\1/p' "$1" | tail -n 1; }
"$BIN" $ARGS --out "$OUT/one.pt" > "$OUT/one.log" 2>&1
PORT=$((20000 + $$ % 20000))
"$BIN" $ARGS --out "$OUT/two.pt" --world-size 2 --rank 1 --master 127.0.0.1:$PORT > "$OUT/rank1.log" 2>&1 &
"$BIN" $ARGS --out "$OUT/two.pt" --world-size 2 --rank 0 --master 127.0.0.1:$PORT > "$OUT/rank0.log" 2>&1
wait
ONE=$(rate "$OUT/one.log")
TWO=$(rate "$OUT/rank0.log")
echo "training windows/s, global batch 32, $STEPS steps, one torch thread per process ($(nproc) cores):"
echo "  1 process: $ONE"
echo "  2 ranks:   $TWO"
awk -v a="$ONE" -v b="$TWO" 'BEGIN { printf "  speed-up:  %.2fx\n", b / a }'
