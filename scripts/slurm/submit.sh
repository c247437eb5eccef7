#!/usr/bin/env bash
# Submits a bearingcal batch to Slurm as an N-task job array plus a merge job that runs when every
# task has ended (whatever its state) and writes OUT/summary.csv and OUT/summary.md.
#   scripts/slurm/submit.sh MANIFEST OUT N [extra sbatch options...]
# Resubmitting the same command after a timeout or a node failure redoes only what did not finish.
set -euo pipefail
if [[ $# -lt 3 ]]; then
  echo "usage: $0 MANIFEST OUT N [sbatch options...]" >&2
  exit 2
fi
manifest="$(realpath "$1")"
out="$(realpath -m "$2")"
n="$3"
shift 3
here="$(cd "$(dirname "$0")" && pwd)"
bearingcal="${BEARINGCAL:-$(command -v bearingcal || true)}"
[[ -x "$bearingcal" ]] || { echo "$0: set BEARINGCAL to the bearingcal binary" >&2; exit 2; }
"$bearingcal" check --config="$manifest"   # refuse a bad manifest before queueing anything
mkdir -p "$out"
array=$(sbatch --parsable --array=1-"$n" "$@" \
  --export=ALL,MANIFEST="$manifest",OUT="$out",BEARINGCAL="$bearingcal" \
  "$here/batch_array.sbatch")
sbatch --parsable --dependency=afterany:"$array" --job-name=bearingcal-summary \
  --output="$out/summary-job-%j.log" \
  --wrap="'$bearingcal' summary --manifest='$manifest' --out_dir='$out'"
echo "array job $array (shards 1-$n), summary queued after it: $out/summary.csv"
