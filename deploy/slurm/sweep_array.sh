#!/usr/bin/env bash
# A sweep's runs as a Slurm job array (docs/cluster/README.md "Slurm"): the same tasks as the
# Dask cluster's, read from the sweep directory's task file, each record written as a run-store
# line, so `auvsim sweep ... --out DIR --resume` then makes the tables from them.
#
#   auvsim sweep SCENARIO ... --out DIR --export-tasks     # DIR/tasks.jsonl, DIR/runs.jsonl
#   n=$(( $(wc -l < DIR/tasks.jsonl) - 1 ))                # the runs (the first line is a header)
#   sbatch --array=0-$(( (n + 49) / 50 - 1 )) deploy/slurm/sweep_array.sh DIR 50
#   # when the array is done (or: sbatch --dependency=afterok:JOBID ...):
#   cat DIR/records/*.jsonl >> DIR/runs.jsonl && auvsim sweep SCENARIO ... --out DIR --resume
#
# Arguments: DIR (on a file system the nodes share) and RUNS_PER_JOB (default 50): array task
# k runs the runs k*RUNS_PER_JOB .. (k+1)*RUNS_PER_JOB-1. `auvsim` is taken from the PATH (or
# $AUVSIM); it must be the build that wrote the task file (it refuses another). A job killed
# midway leaves no record file (it is written to a temporary name and renamed): resubmit the
# array, or finish with --resume, which runs what is missing.
#SBATCH --job-name=auvsim-sweep
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail
dir="${1:?usage: sweep_array.sh DIR [RUNS_PER_JOB]}"
per="${2:-50}"
k="${SLURM_ARRAY_TASK_ID:?not in a Slurm array job (set SLURM_ARRAY_TASK_ID to try one by hand)}"
auvsim="${AUVSIM:-auvsim}"
[[ "$per" =~ ^[1-9][0-9]*$ ]] || { echo "sweep_array.sh: RUNS_PER_JOB must be >= 1" >&2; exit 2; }
runs=$(($(wc -l <"$dir/tasks.jsonl") - 1))
first=$((k * per))
last=$(((k + 1) * per - 1))
((last < runs)) || last=$((runs - 1))
((first <= last)) || exit 0  # past the end: nothing to do
mkdir -p "$dir/records"
out="$dir/records/$(printf '%06d' "$k").jsonl"
"$auvsim" task --tasks "$dir/tasks.jsonl" --index "$first-$last" >"$out.tmp"
mv "$out.tmp" "$out"
