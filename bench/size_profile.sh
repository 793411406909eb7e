#!/usr/bin/env bash
# How the object head ranks sizes at the ground truth (issue #9: the box's
# size is what errs most): `ilnet track --size-profile` on every sequence of
# the development set, seed 0, its first MAX_FRAMES frames (default 31; 0:
# all), two sequences at a time, then bench/size_profile.py's table of them
# in OUT/size_profile.md. Extra options go to `ilnet track` (--param ...,
# -t mdnet).
#
#   bash bench/size_profile.sh [OUT] [extra options for ilnet track]
#
# Environment: ILNET (default build/ilnet), DEV (default ../shared/data/dev),
# MAX_FRAMES (default 31), JOBS (default 2).
set -euo pipefail
cd "$(dirname "$0")/.."
ILNET=${ILNET:-build/ilnet}
DEV=${DEV:-../shared/data/dev}
MAX_FRAMES=${MAX_FRAMES:-31}
JOBS=${JOBS:-2}
OUT=${1:-bench_out/size_profile}
shift || true

[[ -x $ILNET ]] || { echo "size_profile: $ILNET not found; build first (scripts/setup.sh)" >&2; exit 1; }
[[ -d $DEV ]] || { echo "size_profile: $DEV not found (set DEV)" >&2; exit 1; }
mkdir -p "$OUT"
profile() {  # NAME FOLDER
  "$ILNET" track "$2" --seed 0 --max-frames "$MAX_FRAMES" --no-progress -o "$OUT/$1.txt" --size-profile "$OUT/$1.csv" \
    "${extra[@]+"${extra[@]}"}" > "$OUT/$1.log" 2>&1 || { cat "$OUT/$1.log" >&2; return 1; }
}
extra=("$@")
rm -f "$OUT"/*.csv  # the table is of this run's sequences only
trap 'kill $(jobs -p) 2> /dev/null || true' EXIT
pids=()
for entry in "$DEV"/*; do
  name=$(basename "$entry")
  # A sequence may be a file holding its folder's path relative to DEV.
  if [[ -f $entry && $name != *.* ]]; then entry="$DEV/$(head -n1 "$entry" | tr -d '\r')"; fi
  if [[ ! -d $entry ]]; then
    [[ $name == *.* ]] || echo "size_profile: $DEV/$name: no sequence folder at $entry; skipped" >&2
    continue
  fi
  while (( $(jobs -rp | wc -l) >= JOBS )); do sleep 0.2; done
  profile "$name" "$entry" &
  pids+=($!)
done
failed=0
for pid in "${pids[@]}"; do wait "$pid" || failed=1; done
(( failed == 0 )) || { echo "size_profile: a sequence failed (its log is above)" >&2; exit 1; }
python3 bench/size_profile.py "$OUT"/*.csv | tee "$OUT/size_profile.md"
