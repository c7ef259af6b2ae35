#!/bin/bash
# SLURM end-to-end test: starts munge and a single-node slurmctld + slurmd from
# a generated slurm.conf in a temporary directory, runs scripts/slurm-sweep.sh with a
# 2-shard array and the dependent merge, and compares the merged table with an
# unsharded run. Exits 77 (ctest SKIP_RETURN_CODE) with the reason printed when SLURM
# cannot start here (not installed, no root, a sandbox without the needed syscalls, no
# resolvable hostname, no cgroup file system): a daemon that exits is noticed at once and
# its log lines printed, and the cluster gets 60 s in all to come up (each sinfo at most
# 5 s: against a controller that is not there it waits ~9 s per call).
#
#   tests/slurm_test.sh [path/to/roeopt]
#   ROEOPT_SLURM_TEST_HOST=name   node and controller name instead of `hostname -s`
#                                 (e.g. an unresolvable one, to test the skip)
set -uo pipefail

here=$(cd "$(dirname "$0")/.." && pwd)
roeopt=$(realpath "${1:-$here/build/roeopt}")
skip() { echo "SKIP slurm test: $*"; exit 77; }
fail() { echo "FAIL slurm test: $*"; exit 1; }

[[ -x $roeopt ]] || fail "no roeopt binary at $roeopt"
for tool in munged slurmctld slurmd sbatch squeue sinfo; do
  command -v "$tool" > /dev/null || skip "$tool not found (apt-get install slurm-wlm munge)"
done
[[ $(id -u) -eq 0 ]] || skip "slurmd must run as root for a single-node test cluster"

work=$(mktemp -d /tmp/roeopt-slurm.XXXXXX)
chmod 755 "$work"
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2> /dev/null; done
  for pid in "${pids[@]}"; do wait "$pid" 2> /dev/null; done
  [[ ${KEEP_SLURM_TEST_DIR:-0} == 1 ]] || rm -rf "$work"
}
trap cleanup EXIT

# munge with its own key, socket and state.
mkdir -p "$work/munge"
chmod 700 "$work/munge"
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge/munge.key"
socket=$work/munge/munge.socket
munged --force --foreground --key-file="$work/munge/munge.key" --socket="$socket" \
  --pid-file="$work/munge/munged.pid" --log-file="$work/munge/munged.log" \
  --seed-file="$work/munge/munge.seed" > /dev/null 2>&1 &
pids+=($!)
for _ in $(seq 50); do [[ -S $socket ]] && break; sleep 0.1; done
[[ -S $socket ]] || skip "munged did not start: $(tail -3 "$work/munge/munged.log" 2> /dev/null)"

host=${ROEOPT_SLURM_TEST_HOST:-$(hostname -s)}
port=$((20000 + RANDOM % 20000))
cpus=$(nproc)
mkdir -p "$work/state" "$work/spool" "$work/out"
cat > "$work/slurm.conf" << CONF
ClusterName=roeopttest
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
SlurmctldPort=$port
SlurmdPort=$((port + 1))
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
SchedulerType=sched/backfill
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
SlurmctldTimeout=30
SlurmdTimeout=30
MinJobAge=300
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$work/slurm.conf

slurmctld -D -i -f "$SLURM_CONF" > "$work/slurmctld.out" 2>&1 &
ctld_pid=$!
pids+=($ctld_pid)
slurmd -D -f "$SLURM_CONF" > "$work/slurmd.out" 2>&1 &
slurmd_pid=$!
pids+=($slurmd_pid)
daemon_logs() {
  echo "--- slurmctld log"; tail -n 8 "$work/slurmctld.log" "$work/slurmctld.out" 2> /dev/null
  echo "--- slurmd log"; tail -n 8 "$work/slurmd.log" "$work/slurmd.out" 2> /dev/null
}
ready=0
state=
deadline=$((SECONDS + 60))
while ((SECONDS < deadline)); do
  for daemon in slurmctld:$ctld_pid slurmd:$slurmd_pid; do
    if ! kill -0 "${daemon#*:}" 2> /dev/null; then
      wait "${daemon#*:}"
      code=$?
      daemon_logs
      skip "${daemon%%:*} exited (status $code) before the cluster came up (host '$host'; see its log above)"
    fi
  done
  state=$(timeout 5 sinfo -h -n "$host" -o %T 2> /dev/null)
  [[ $state == idle* ]] && { ready=1; break; }
  sleep 0.5
done
if [[ $ready != 1 ]]; then
  daemon_logs
  skip "the single-node cluster did not come up within 60 s (node state '${state:-none}')"
fi

# A small rephasing map: 5 x 9 points.
cp "$here/configs/rephasing-750km.yaml" "$work/base.yaml"
cat > "$work/map.yaml" << 'SWEEP'
base: base.yaml
axes:
  - name: delta_a_m
    linspace: {start: -100, stop: 100, num: 5}
  - name: delta_dlambda_m
    linspace: {start: -12000, stop: 12000, num: 9}
output: out/map.h5
SWEEP

read -r array_job merge_job < <("$here/scripts/slurm-sweep.sh" "$work/map.yaml" 2 --max-running 2 \
  --roeopt "$roeopt" --threads 1) || fail "slurm-sweep.sh failed"
echo "submitted array job $array_job, merge job $merge_job"
done_jobs=0
for _ in $(seq 600); do
  if [[ -z $(squeue -h -j "$array_job,$merge_job" 2> /dev/null) ]]; then done_jobs=1; break; fi
  sleep 0.5
done
[[ $done_jobs == 1 ]] || { squeue; fail "jobs did not finish within 5 minutes"; }
for log in "$work"/out/slurm-logs/*.log; do echo "--- $log"; tail -3 "$log"; done
[[ -f $work/out/map.h5 ]] || fail "the merge job wrote no $work/out/map.h5"
grep -q "merged 2 shard files" "$work/out/slurm-logs/merge.log" || fail "merge log does not report 2 shards"

"$roeopt" sweep "$work/map.yaml" --threads 2 --progress none --out "$work/unsharded.h5" > /dev/null
[[ -f $work/unsharded.h5 ]] || fail "the unsharded run wrote nothing"
/usr/bin/python3 - "$work/out/map.h5" "$work/unsharded.h5" << 'PY' || fail "merged table differs from the unsharded one"
import sys
import h5py
import numpy as np
a, b = (h5py.File(p, "r") for p in sys.argv[1:3])
names = sorted(set(a["points"]) | set(b["points"]))
for name in names:
    if name == "solve_time_s":
        continue  # wall time is not reproducible
    x, y = a["points"][name][()], b["points"][name][()]
    same = np.array_equal(x, y) if x.dtype.kind in "OSU" else np.array_equal(x, y, equal_nan=True)
    if not same:
        sys.exit(f"column {name} differs")
print(f"merged == unsharded over {len(names) - 1} columns, {len(a['points/point_id'])} points")
PY
echo "PASS slurm test"
