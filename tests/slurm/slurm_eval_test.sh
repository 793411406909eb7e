#!/usr/bin/env bash
# A real single-node Slurm on this machine (munged, slurmctld and slurmd on
# localhost, private config, ports and state under WORK; stopped on exit)
# runs scripts/slurm/eval.sbatch as a 2-task array over DATA, then its merge
# job; the merged summary must equal a single-process `ilnet eval`'s (scores:
# everything but wall times). Exit 77 (ctest: skipped) with the reason when
# the daemons are not installed or cannot start here.
#   tests/slurm/slurm_eval_test.sh ILNET SOURCE_DIR DATA WORK
set -uo pipefail
ilnet="$1" src="$2" data="$3" work="$4"
skip() { echo "SKIPPED: $*" >&2; exit 77; }
for tool in munged slurmctld slurmd sbatch squeue scontrol python3; do
  command -v "$tool" >/dev/null || skip "$tool not installed (Debian: slurm-wlm, munge; scripts/apt-packages.txt)"
done
[ -d "$data" ] || skip "no dataset at $data (../shared)"
rm -rf "$work"
mkdir -p "$work"/{state,spool,log,out}
work="$(cd "$work" && pwd)"
host="$(hostname -s)"
port=$((17000 + RANDOM % 2000))

# munge: its own key, socket and files, so the system's (if any) is untouched.
dd if=/dev/urandom of="$work/munge.key" bs=1024 count=1 status=none
chmod 600 "$work/munge.key"
munged --force --key-file="$work/munge.key" --socket="$work/munge.socket" --pid-file="$work/munged.pid" \
  --log-file="$work/log/munged.log" --seed-file="$work/munge.seed" 2>"$work/log/munged.err" ||
  skip "munged cannot start: $(tail -1 "$work/log/munged.err")"

cat >"$work/slurm.conf" <<CONF
ClusterName=ilnettest
SlurmctldHost=$host
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$work/munge.socket
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"

stop_all() {
  scancel --full --quiet -u "$(id -un)" >/dev/null 2>&1
  scontrol shutdown >/dev/null 2>&1
  for pidfile in "$work/slurmd.pid" "$work/slurmctld.pid" "$work/munged.pid"; do
    [ -f "$pidfile" ] || continue
    pid="$(cat "$pidfile")"
    kill "$pid" 2>/dev/null
    for _ in $(seq 20); do kill -0 "$pid" 2>/dev/null || break; sleep 0.25; done
    kill -KILL "$pid" 2>/dev/null
  done
}
trap stop_all EXIT

slurmctld -i 2>"$work/log/slurmctld.err" || skip "slurmctld cannot start: $(tail -1 "$work/log/slurmctld.err")"
slurmd 2>"$work/log/slurmd.err" || skip "slurmd cannot start: $(tail -1 "$work/log/slurmd.err")"
for _ in $(seq 60); do
  state="$(sinfo -h -n "$host" -o %t 2>/dev/null | head -1)"
  case "$state" in idle*|mix*) break ;; esac
  sleep 1
done
case "${state:-}" in idle*|mix*) ;; *) skip "the node did not come up (state '${state:-none}'): $(tail -2 "$work/log/slurmctld.log" | tr '\n' ' ')" ;; esac

# The array and its merge, as a user submits them.
ILNET="$ilnet" bash "$src/scripts/slurm/eval.sbatch" --shards 2 --cpus 1 --out "$work/out" -- \
  -d "$data" --trackers csrt,kcf || { echo "FAILED: submitting" >&2; exit 1; }
for _ in $(seq 400); do
  [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
  sleep 1
done
[ -z "$(squeue -h -o %i)" ] || { echo "FAILED: jobs still queued after 400 s" >&2; squeue >&2; exit 1; }
[ -f "$work/out/summary.json" ] || {
  echo "FAILED: no merged summary" >&2
  tail -n 5 "$work"/out/logs/*.log >&2
  exit 1
}
for k in 1 2; do
  [ -f "$work/out/shard-$k/shard-$k-of-2.json" ] || { echo "FAILED: shard $k wrote no manifest" >&2; exit 1; }
done

"$ilnet" eval -d "$data" --trackers csrt,kcf --out "$work/single" >"$work/log/single.log" 2>&1 ||
  { echo "FAILED: the single-process eval" >&2; exit 1; }
python3 - "$work/out/summary.json" "$work/single/summary.json" <<'PY'
import json, sys
def scores(path):
    def strip(j):
        if isinstance(j, dict):
            return {k: strip(v) for k, v in j.items() if k not in ("fps", "stage_s")}
        if isinstance(j, list):
            return [strip(v) for v in j]
        return j
    return strip(json.load(open(path)))
merged, single = scores(sys.argv[1]), scores(sys.argv[2])
if merged != single:
    print("FAILED: the merged summary differs from the single-process one", file=sys.stderr)
    sys.exit(1)
print("the 2-task Slurm array's merged summary equals the single-process summary (%d trackers, %d sequences)"
      % (len(merged["trackers"]), len(merged["sequences"])))
PY
