#!/usr/bin/env bash
# Accuracy on the development set (issue #9): `ilnet eval` over
# ../shared/data/dev with 3 seeds of the randomised trackers, OpenCV's CSRT,
# and the published MDNet / SiamFC results as externals (they lack
# uav_wakeboard7: scored on the sequences they have, and compared on the
# common ones). Writes OUT/summary.md (what eval writes: mean AUC, P@20,
# seed std, frames lost, where each run first lost the target, confidence
# ROC AUC, per sequence and per attribute) and OUT/benchmark.md: that summary
# with the machine, commit, command and wall time above it.
#
#   bash bench/accuracy_bench.sh [OUT] [extra options for ilnet eval]
#
# Environment: ILNET (default build/ilnet), DEV (default ../shared/data/dev),
# RESULTS (default ../shared/data/results/OTB100), TRACKERS (default
# ilnet,csrt; add mdnet for MDNet_N: ~80 minutes a seed on 2 CPUs), SEEDS
# (default 3), JOBS (default 2).
set -euo pipefail
cd "$(dirname "$0")/.."
ILNET=${ILNET:-build/ilnet}
DEV=${DEV:-../shared/data/dev}
RESULTS=${RESULTS:-../shared/data/results/OTB100}
TRACKERS=${TRACKERS:-ilnet,csrt}
SEEDS=${SEEDS:-3}
JOBS=${JOBS:-2}
OUT=${1:-bench_out/accuracy}
shift || true

[[ -x $ILNET ]] || { echo "accuracy_bench: $ILNET not found; build first (scripts/setup.sh)" >&2; exit 1; }
[[ -d $DEV ]] || { echo "accuracy_bench: $DEV not found (set DEV)" >&2; exit 1; }
externals=()
for name in MDNet SiamFC; do
  if [[ -d $RESULTS/$name ]]; then externals+=(--external "$name=$RESULTS/$name")
  else echo "accuracy_bench: no $RESULTS/$name; running without it" >&2; fi
done

command=("$ILNET" eval --dataset "$DEV" --trackers "$TRACKERS" --seeds "$SEEDS" --jobs "$JOBS" --out "$OUT"
         "${externals[@]+"${externals[@]}"}" "$@")
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
start=$(date +%s)
"${command[@]}"
wall=$(( $(date +%s) - start ))
{
  echo "# Accuracy benchmark: the development set"
  echo
  echo "- machine: $(nproc) CPUs usable, $(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //'); load average" \
       "before $load_before, after $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "- commit: $(git rev-parse --short HEAD 2>/dev/null || echo unknown)$(git diff --quiet 2>/dev/null || echo ' (with local changes)'); $(date -u '+%Y-%m-%d %H:%M UTC')"
  echo "- command: \`${command[*]}\` ($wall s)"
  echo "- fps are only comparable between runs on a quiet machine; the scores do not depend on load or thread count"
  echo
  sed '1d' "$OUT/summary.md"
} > "$OUT/benchmark.md"
echo "accuracy_bench: wrote $OUT/benchmark.md ($wall s)"
