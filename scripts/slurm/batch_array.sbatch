#!/usr/bin/env bash
# One task of a Slurm job array that runs a bearingcal batch manifest across nodes: task I of N
# runs shard I/N of the manifest into a shared out_dir (each item has its own folder, so tasks
# never write the same file). Submit with scripts/slurm/submit.sh, which also queues the merge.
# docs/cluster.md explains the whole recipe.
#
# Environment: MANIFEST (the manifest YAML), OUT (the shared out_dir), BEARINGCAL (the binary;
# default: bearingcal on PATH), JOBS (items at a time within a task; default 1, since every
# calibration already uses its config's `threads`). Set --array=1-N and --cpus-per-task to the
# calibration's threads × JOBS.
#SBATCH --job-name=bearingcal-batch
#SBATCH --cpus-per-task=2
#SBATCH --mem=4G
#SBATCH --time=04:00:00
#SBATCH --output=bearingcal-batch-%A_%a.log
set -euo pipefail
: "${MANIFEST:?set MANIFEST to the batch manifest}"
: "${OUT:?set OUT to the shared output folder}"
: "${SLURM_ARRAY_TASK_ID:?run this as a job array (sbatch --array=1-N)}"
BEARINGCAL="${BEARINGCAL:-bearingcal}"
# Task ids 1..N; SLURM_ARRAY_TASK_COUNT is N when the array is --array=1-N.
count="${SLURM_ARRAY_TASK_COUNT:-${SLURM_ARRAY_TASK_MAX:?}}"
set +e
"$BEARINGCAL" batch --manifest="$MANIFEST" --out_dir="$OUT" --jobs="${JOBS:-1}" \
  --shard="${SLURM_ARRAY_TASK_ID}/${count}"
rc=$?
set -e
# 6: the shard ran and some item failed; its error is in the summary. The task still succeeded
# as a task (the merge and a resubmission see the failure in the item's folder).
if [[ $rc -eq 6 ]]; then exit 0; fi
exit "$rc"
