#!/usr/bin/env bash
# Evaluation at scale on this machine (issue #11's benchmark, not a test):
# wall time of one `ilnet eval` process against 2 shards run at once and
# merged, and the cost of a kill at half time followed by --resume; then
# frames per second per core and what LaSOT's test set would cost.
#   bench/shard_bench.sh [DATA] [OUT]    (default ../shared/data/dev, /tmp/ilnet_shard_bench)
set -euo pipefail
cd "$(dirname "$0")/.."
data="${1:-../shared/data/dev}" out="${2:-/tmp/ilnet_shard_bench}"
ilnet="${ILNET:-build/ilnet}"
tracker="${TRACKER:-ilnet}"
cores="$(nproc)"
rm -rf "$out"
mkdir -p "$out"
now() { date +%s.%N; }
since() { python3 -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.1f}')" "$1" "$(now)"; }

t0=$(now)
"$ilnet" eval -d "$data" --trackers "$tracker" --jobs "$cores" --threads "$cores" --out "$out/one" >"$out/one.log" 2>&1
one=$(since "$t0")

t0=$(now)
for k in 1 2; do
  "$ilnet" eval -d "$data" --trackers "$tracker" --threads $((cores / 2 > 0 ? cores / 2 : 1)) --shard "$k/2" \
    --out "$out/shard$k" >"$out/shard$k.log" 2>&1 &
done
wait
shards=$(since "$t0")
t0=$(now)
"$ilnet" eval --merge "$out/shard1" --merge "$out/shard2" --out "$out/merged" >"$out/merge.log" 2>&1
merge=$(since "$t0")

# A kill (SIGKILL, as a node lost) at half of one process's time, then --resume.
t0=$(now)
"$ilnet" eval -d "$data" --trackers "$tracker" --jobs "$cores" --threads "$cores" --out "$out/killed" >"$out/killed.log" 2>&1 &
pid=$!
sleep "$(python3 -c "print(float('$one') / 2)")"
kill -KILL "$pid" 2>/dev/null || true
pkill -KILL -f "ilnet-core eval -d $data" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
kept_before=$(ls "$out/killed/$tracker"/*.stats.json 2>/dev/null | wc -l)
"$ilnet" eval -d "$data" --trackers "$tracker" --jobs "$cores" --threads "$cores" --resume --out "$out/killed" \
  >"$out/resumed.log" 2>&1
killed=$(since "$t0")

python3 - "$out" "$one" "$shards" "$merge" "$killed" "$kept_before" "$cores" "$tracker" <<'PY'
import json, sys
out, one, shards, merge, killed, kept, cores, tracker = sys.argv[1:]
one, shards, merge, killed, cores = float(one), float(shards), float(merge), float(killed), int(cores)
def scores(path):
    def strip(j):
        if isinstance(j, dict): return {k: strip(v) for k, v in j.items() if k not in ("fps", "stage_s")}
        if isinstance(j, list): return [strip(v) for v in j]
        return j
    return strip(json.load(open(path)))
s = json.load(open(f"{out}/one/summary.json"))
frames = sum(v["frames"] for v in s["trackers"][tracker]["sequences"].values())
same_merge = scores(f"{out}/merged/summary.json") == scores(f"{out}/one/summary.json")
same_resume = scores(f"{out}/killed/summary.json") == scores(f"{out}/one/summary.json")
fpc = frames / one / cores
print(f"| {tracker}, {len(s['sequences'])} sequences, {frames} frames, {cores} cores | wall s |")
print("|---|---|")
print(f"| one process (--jobs {cores}) | {one:.1f} |")
print(f"| 2 shards at once, {max(cores // 2, 1)} thread(s) each | {shards:.1f} (merge {merge:.1f} s more) |")
print(f"| killed at {one / 2:.0f} s ({kept} runs written), then --resume | {killed:.1f} in all |")
print()
print(f"merged summary = one process's: {same_merge}; resumed summary = one process's: {same_resume}")
print(f"throughput: {frames / one:.1f} frames/s on {cores} cores = {fpc:.1f} frames/s per core")
lasot = 690000
for n in (2, 16, 64, 256):
    print(f"LaSOT test set (~{lasot} frames), one seed, {n} cores: {lasot / (fpc * n) / 3600:.2f} h")
PY
