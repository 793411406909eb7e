#!/usr/bin/env bash
# Speed under load (issue #8): ILNET on one OTB sequence alone, beside one and
# beside two busy processes (`yes > /dev/null`), and `ilnet eval --jobs 1` vs
# `--jobs 2` on the dataset. Builds nothing: uses an existing build/ilnet.
# Prints a Markdown table (medians over REPEAT runs) and the machine it ran on.
#
#   bash bench/load_bench.sh [extra options for every ilnet track / eval, e.g. --threads 1]
#
# Environment: ILNET (default build/ilnet), DATA (default ../shared/data/otb),
# SEQ (default Couple), REPEAT (default 3), EVAL_TRACKER (default ilnet),
# SKIP_EVAL=1 to time tracking only.
set -euo pipefail
cd "$(dirname "$0")/.."
ILNET=${ILNET:-build/ilnet}
DATA=${DATA:-../shared/data/otb}
SEQ=${SEQ:-Couple}
REPEAT=${REPEAT:-3}
EVAL_TRACKER=${EVAL_TRACKER:-ilnet}
EXTRA=("$@")

[[ -x $ILNET ]] || { echo "load_bench: $ILNET not found; build first (scripts/setup.sh)" >&2; exit 1; }
[[ -d $DATA/$SEQ ]] || { echo "load_bench: $DATA/$SEQ not found (set DATA)" >&2; exit 1; }

work=$(mktemp -d)
busy=()
child=
# Runs a command in the background and waits for it, so that a signal stops
# the benchmark at once (bash runs traps only between foreground commands).
run_waiting() {
  "$@" &
  child=$!
  local rc=0
  wait "$child" || rc=$?
  child=
  return "$rc"
}
stop_busy() {
  local pid
  for pid in "${busy[@]+"${busy[@]}"}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${busy[@]+"${busy[@]}"}"; do wait "$pid" 2>/dev/null || true; done
  busy=()
}
trap '[[ -n $child ]] && kill "$child" 2>/dev/null; stop_busy; rm -rf "$work"' EXIT
trap 'exit 130' INT TERM

start_busy() {  # n busy processes
  local i
  for ((i = 0; i < $1; i++)); do
    yes > /dev/null &
    busy+=($!)
  done
}

now() { date +%s.%N; }
json_number() {  # first "key": number in a JSON file
  grep -o "\"$1\": *[-0-9.eE+]*" "$2" | head -1 | sed 's/.*: *//'
}
median() { sort -g | awk '{v[NR] = $1} END {if (NR == 0) print "-"; else if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
fmt() { [[ $1 == - ]] && echo - || printf "%.${2}f" "$1"; }

# track_runs LABEL BUSY: REPEAT runs of `ilnet track` beside BUSY busy processes.
rows=()
track_runs() {
  local label=$1 n=$2 r fps=() first=() wall=() mem=() t0 t1
  for ((r = 0; r < REPEAT; r++)); do
    start_busy "$n"
    t0=$(now)
    run_waiting "$ILNET" track "$DATA/$SEQ" --seed 0 --no-progress --out "$work/boxes.txt" --stats "$work/stats.json" \
      "${EXTRA[@]+"${EXTRA[@]}"}" > /dev/null
    t1=$(now)
    stop_busy
    fps+=("$(json_number fps "$work/stats.json")")
    first+=("$(json_number first_frame_s "$work/stats.json")")
    mem+=("$(json_number peak_rss_mb "$work/stats.json")")
    wall+=("$(awk -v a="$t0" -v b="$t1" 'BEGIN {print b - a}')")
  done
  rows+=("| $label | $(fmt "$(printf '%s\n' "${fps[@]}" | median)" 1) | $(fmt "$(printf '%s\n' "${first[@]}" | median)" 2) | $(fmt "$(printf '%s\n' "${wall[@]}" | median)" 1) | $(fmt "$(printf '%s\n' "${mem[@]}" | median)" 0) |")
  echo "load_bench: $label: fps ${fps[*]}, first frame ${first[*]} s" >&2
}

# eval_runs JOBS: REPEAT runs of `ilnet eval --jobs JOBS` on the whole dataset.
eval_runs() {
  local jobs=$1 r wall=() mem=() fps=() t0 t1 m f
  for ((r = 0; r < REPEAT; r++)); do
    rm -rf "$work/eval"
    t0=$(now)
    run_waiting "$ILNET" eval --dataset "$DATA" --trackers "$EVAL_TRACKER" --jobs "$jobs" --out "$work/eval" \
      "${EXTRA[@]+"${EXTRA[@]}"}" > /dev/null 2>&1
    t1=$(now)
    wall+=("$(awk -v a="$t0" -v b="$t1" 'BEGIN {print b - a}')")
    # Every job's stats file holds the process's peak so far: the largest is the run's.
    m=0
    for f in "$work/eval/$EVAL_TRACKER"/*.stats.json; do
      m=$(printf '%s\n%s\n' "$m" "$(json_number peak_rss_mb "$f")" | sort -g | tail -1)
    done
    mem+=("$m")
    fps+=("$(grep -o '"fps": *[-0-9.eE+]*' "$work/eval/summary.json" | head -1 | sed 's/.*: *//')")
  done
  rows+=("| eval --jobs $jobs ($EVAL_TRACKER, all sequences) | $(fmt "$(printf '%s\n' "${fps[@]}" | median)" 1) | - | $(fmt "$(printf '%s\n' "${wall[@]}" | median)" 1) | $(fmt "$(printf '%s\n' "${mem[@]}" | median)" 0) |")
  echo "load_bench: eval --jobs $jobs: wall ${wall[*]} s" >&2
}

echo "machine: $(nproc) CPUs usable ($(grep -c ^processor /proc/cpuinfo) online), $(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //')"
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "ilnet: $ILNET $(git rev-parse --short HEAD 2>/dev/null || true); extra options: ${EXTRA[*]:-none};" \
  "OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-unset} GOMP_SPINCOUNT=${GOMP_SPINCOUNT:-unset}; medians of $REPEAT runs"
echo
track_runs "track $SEQ alone" 0
track_runs "track $SEQ beside 1 busy process" 1
track_runs "track $SEQ beside 2 busy processes" 2
if [[ ${SKIP_EVAL:-0} != 1 ]]; then
  eval_runs 1
  eval_runs 2
fi
echo "| run | fps | first frame s | wall s | peak MB |"
echo "|---|---|---|---|---|"
printf '%s\n' "${rows[@]}"
echo
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
