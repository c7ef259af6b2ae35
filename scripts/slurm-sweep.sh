#!/bin/bash
# Run a roeopt sweep as a SLURM job array of N shards plus a merge job that starts only
# when every shard succeeded (afterok).
#
#   scripts/slurm-sweep.sh SWEEP.yaml N [--max-running M] [--out OUT.h5] [--roeopt BIN]
#                          [--threads T] [-- extra sbatch options]
#
# Shard K of N (K = SLURM_ARRAY_TASK_ID + 1) writes OUT.shard-K-of-N.h5; the merge job
# writes OUT (default: the sweep file's `output:`). N is passed to every task with
# --shard K/N and never taken from SLURM_ARRAY_TASK_COUNT, which changes when only some
# indices are resubmitted (e.g. `sbatch --array=3,7 ...` after two shards failed).
# Each task runs with --resume, so a resubmitted or requeued task continues its journal.
# Prints the two job ids (array, merge).
set -euo pipefail

usage() { sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
[[ $# -ge 2 ]] || usage
sweep=$(realpath "$1"); shards=$2; shift 2
[[ $shards =~ ^[1-9][0-9]*$ ]] || { echo "slurm-sweep: N must be a positive integer" >&2; exit 2; }
max_running=$shards
out=""
roeopt=$(command -v roeopt || true)
here=$(cd "$(dirname "$0")/.." && pwd)
[[ -n $roeopt ]] || roeopt=$here/build/roeopt
threads=${SLURM_CPUS_PER_TASK:-1}
extra=()
while [[ $# -gt 0 ]]; do
  case $1 in
    --max-running) max_running=$2; shift 2 ;;
    --out) out=$(realpath -m "$2"); shift 2 ;;
    --roeopt) roeopt=$(realpath "$2"); shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --) shift; extra=("$@"); break ;;
    *) usage ;;
  esac
done
[[ -x $roeopt ]] || { echo "slurm-sweep: roeopt binary '$roeopt' not found (use --roeopt)" >&2; exit 2; }
if [[ -z $out ]]; then
  # The sweep file's output, as roeopt resolves it (relative to the sweep file).
  out=$("$roeopt" sweep "$sweep" --dry-run | sed -n 's/^output: \(.*\) (journal .*/\1/p')
  [[ -n $out ]] || { echo "slurm-sweep: cannot find the sweep's output path; pass --out" >&2; exit 65; }
  out=$(realpath -m "$out")
else
  # Fail here, not in N tasks, if the sweep file is bad.
  "$roeopt" sweep "$sweep" --dry-run > /dev/null
fi
mkdir -p "$(dirname "$out")"
stem=${out%.h5}
logs=$(dirname "$out")/slurm-logs
mkdir -p "$logs"

shard_files=()
for ((k = 1; k <= shards; k++)); do shard_files+=("$stem.shard-$k-of-$shards.h5"); done

array_job=$(sbatch --parsable --job-name=roeopt-sweep --array="0-$((shards - 1))%$max_running" \
  --cpus-per-task="$threads" --output="$logs/shard-%a.log" "${extra[@]}" \
  --wrap="exec '$roeopt' sweep '$sweep' --shard \$((SLURM_ARRAY_TASK_ID + 1))/$shards --threads $threads --resume --progress log --out '$stem'.shard-\$((SLURM_ARRAY_TASK_ID + 1))-of-$shards.h5")
array_job=${array_job%%;*}
merge_job=$(sbatch --parsable --job-name=roeopt-merge --dependency="afterok:$array_job" \
  --output="$logs/merge.log" "${extra[@]}" \
  --wrap="exec '$roeopt' merge '$out' $(printf "'%s' " "${shard_files[@]}")")
merge_job=${merge_job%%;*}
echo "$array_job $merge_job"
