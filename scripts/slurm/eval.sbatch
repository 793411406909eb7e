#!/usr/bin/env bash
# An `ilnet eval` as a Slurm job array, one shard per array task, then a
# merge job that runs once every task has ended well.
#
# Submit (from a login node; the options after -- are ilnet eval's):
#   bash scripts/slurm/eval.sbatch --shards 8 --out /scratch/eval -- \
#        -d /data/OTB100 --trackers ilnet,mdnet --seeds 3
#   (also --cpus N per task, default 2; --partition P; ILNET=/path/to/ilnet)
#
# It submits itself as an array of 8 tasks (sbatch --array=0-7). Task i runs
#   ilnet eval ... --shard (i+1)/8 --threads $SLURM_CPUS_PER_TASK --resume --out OUT/shard-(i+1)
# (--resume: a requeued or restarted task does only what its shard lacks),
# and a job with --dependency=afterany on the array (a shard whose runs
# failed still has a summary to give) runs
#   ilnet eval --merge OUT/shard-1 ... OUT/shard-N --out OUT
# which writes OUT/summary.json, summary.md and plots/, or says which shard
# did not finish. Logs: OUT/logs/.
set -euo pipefail
ilnet="${ILNET:-ilnet}"

if [ "${1:-}" = --task ]; then
  # An array task: shard K of N from Slurm's environment.
  out="$2"
  shift 2
  k=$((${SLURM_ARRAY_TASK_ID:?not an array task} + 1))
  n="${SLURM_ARRAY_TASK_COUNT:?not an array task}"
  exec "$ilnet" eval "$@" --shard "$k/$n" --threads "${SLURM_CPUS_PER_TASK:-1}" --resume \
    --out "$out/shard-$k"
fi
if [ "${1:-}" = --merge-task ]; then
  # The merge job: every shard's folder into one summary.
  out="$2"
  n="$3"
  merge=()
  for k in $(seq 1 "$n"); do merge+=(--merge "$out/shard-$k"); done
  exec "$ilnet" eval "${merge[@]}" --out "$out"
fi

shards="" out="" cpus=2 partition=()
while [ $# -gt 0 ]; do
  case "$1" in
    --shards) shards="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --cpus) cpus="$2"; shift 2 ;;
    --partition) partition=(--partition "$2"); shift 2 ;;
    --) shift; break ;;
    *) echo "eval.sbatch: unknown option $1 (see the header of $0)" >&2; exit 2 ;;
  esac
done
if [ -z "$shards" ] || [ -z "$out" ] || ! [ "$shards" -ge 1 ] 2>/dev/null; then
  echo "eval.sbatch: give --shards N (N >= 1) and --out DIR, then -- and ilnet eval's options" >&2
  exit 2
fi
mkdir -p "$out/logs"
out="$(cd "$out" && pwd)"
array=$(sbatch --parsable "${partition[@]}" --job-name=ilnet-eval --array="0-$((shards - 1))" \
  --cpus-per-task="$cpus" --output="$out/logs/task-%a.log" "$0" --task "$out" "$@")
array="${array%%;*}"
merge=$(sbatch --parsable "${partition[@]}" --job-name=ilnet-eval-merge --dependency="afterany:$array" \
  --cpus-per-task=1 --output="$out/logs/merge.log" "$0" --merge-task "$out" "$shards")
echo "submitted array $array ($shards shards) and merge job ${merge%%;*}; summary: $out/summary.json"
