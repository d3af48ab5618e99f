#!/usr/bin/env bash
# Prepared for a session with a device machine (one GPU, 16 CPU cores); not run on the
# shared CPU box. Per task: record scripted demos with DART noise (CPU, tasks in parallel),
# then train ACT and the BC-MLP baseline on them (GPU), then evaluate both unshielded on
# seeds 0..2 x 10 episodes (episode seed 1000 s + e; the demos use 100000 + attempt).
# Nothing under policy/checkpoints/ is touched: everything goes to $OUT (default runs/gpu).
#
#   scripts/train_all_gpu.sh                  # all 15 tasks
#   TASKS="Pick PourLiquid" DEMOS=200 scripts/train_all_gpu.sh
#
# Budget (device time is scarce): demos ~11 ms per env step per core, 15 tasks x 200 demos
# x ~120 steps on 14 cores ~ 4 min; ACT at 2000 epochs is the expensive part: set EPOCHS
# to what fits (the history JSON/PNG next to each checkpoint shows whether it converged).
set -euo pipefail
cd "$(dirname "$0")/.."
PY="${PY:-.venv/bin/python}"
OUT="${OUT:-runs/gpu}"
DEMOS="${DEMOS:-200}"
EPOCHS="${EPOCHS:-300}"
BC_EPOCHS="${BC_EPOCHS:-500}"
JOBS="${JOBS:-14}"
DEVICE="${DEVICE:-cuda}"
TASKS="${TASKS:-Pick Place Press Open Close Pour Stir Shake PourLiquid HeatLiquid TransportBeaker ShakeBeaker PressOOD HeatLiquidOOD CleanBeaker}"
# DART noise per task: 0.1 where the expert tolerates it, 0.05 on the pours (measured on
# PourLiquid: expert success 89 % at 0, 80 % at 0.05, 44 % at 0.1, 6 % at 0.2).
dart_for() { case "$1" in Pour|PourLiquid|CleanBeaker|ShakeBeaker|TransportBeaker) echo 0.05 ;; *) echo 0.1 ;; esac; }
export PYTHONPATH="$PWD" OMP_NUM_THREADS=1
mkdir -p "$OUT"
LG="$PY -m labguard_cli.main"

record() {  # one task's demos, CPU only
  local t=$1 d; d=$(dart_for "$t")
  $PY - "$t" "$DEMOS" "$d" <<'PYEOF'
import json, sys
from policy.demonstrations import record_with_expert
from policy.training import demo_file
t, n, d = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
print(json.dumps(record_with_expert(t, n, demo_file(t, n, d, 0), seed=0, progress=False, dart_sigma=d,
                                    max_tries=6 * n)))
PYEOF
}
export -f record dart_for; export PY DEMOS
printf '%s\n' $TASKS | xargs -P "$JOBS" -I{} bash -c 'record {} > '"$OUT"'/record_{}.json 2>'"$OUT"'/record_{}.err || echo "record {} failed"'

for t in $TASKS; do
  d=$(dart_for "$t"); f="runs/demos/${t}_n${DEMOS}_dart${d}_s0.hdf5"
  [ -f "$f" ] || { echo "no demos for $t"; continue; }
  $LG train act --task "$t" --demos "$f" --epochs "$EPOCHS" --batch 256 --lr 1e-4 --device "$DEVICE" \
      --out "$OUT/$t" --json > "$OUT/$t.act.json" || echo "train act $t failed"
  $LG train bc --task "$t" --demos "$f" --epochs "$BC_EPOCHS" --batch 256 --lr 1e-3 --device "$DEVICE" \
      --out "$OUT/$t" --json > "$OUT/$t.bc.json" || echo "train bc $t failed"
done

# evaluation on CPU cores, tasks in parallel
printf '%s\n' $TASKS | xargs -P "$JOBS" -I{} bash -c \
  "$LG eval policy --task {} --checkpoint $OUT/{}/act_{}.pt --checkpoint $OUT/{}/bc_{}.pt \
      --seeds 3 --episodes 10 --out $OUT/{}.eval.json --json > /dev/null 2>$OUT/{}.eval.err || echo 'eval {} failed'"
echo "results under $OUT (per task: *.act.json, *.bc.json, *.eval.json; histories next to the checkpoints)"
