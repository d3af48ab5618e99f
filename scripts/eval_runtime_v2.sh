#!/usr/bin/env bash
# Regenerate results/runtime_act_v2_<T>.json (+ PNG, + decisions) for the v2 ACT checkpoints
# (policy/checkpoints/v2/act_<T>.pt): ACT without and with the full shield, 3 seeds x 10 episodes,
# the decisions of every episode kept (moved to runs/decisions/, not committed) and summarised in
# results/runtime_act_v2_<T>_interventions.json (scripts/intervention_breakdown.py).
# Usage: scripts/eval_runtime_v2.sh [TASK ...]   (default: every task with a v2 checkpoint)
# One task at a time, one worker: the machine is shared. WORKERS=N to use more.
set -euo pipefail
cd "$(dirname "$0")/.."
LABGUARD=${LABGUARD:-labguard}   # a command line, split on spaces (e.g. "python -m labguard_cli"); PYTHON likewise
WORKERS=${WORKERS:-1}
if [ "$#" -eq 0 ]; then
  set -- $(ls policy/checkpoints/v2/act_*.pt | sed 's#.*/act_\(.*\)\.pt#\1#')
fi
for T in "$@"; do
  echo "== $T"
  rm -rf "results/runtime_act_v2_${T}_decisions" "runs/decisions/runtime_act_v2_${T}_decisions"
  $LABGUARD eval runtime --tasks "$T" --checkpoints policy/checkpoints/v2 --config none --config full \
    --seeds 3 --episodes 10 --workers "$WORKERS" --keep-decisions --force \
    --out "results/runtime_act_v2_${T}.json"
  mkdir -p runs/decisions
  mv "results/runtime_act_v2_${T}_decisions" runs/decisions/
  ${PYTHON:-python} scripts/intervention_breakdown.py "runs/decisions/runtime_act_v2_${T}_decisions" \
    --json "results/runtime_act_v2_${T}_interventions.json"
done
