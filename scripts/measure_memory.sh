#!/usr/bin/env bash
# Peak memory (maximum resident set size, GNU time) and wall time of `bearingcal diagnose` and
# `bearingcal calibrate` on the shared CWRU records, and of both on a 10-minute 48 kHz record
# simulated here (230 MB, in OUT; never committed); and, each the median of 5 runs, of
# `bearingcal simulate` of that record to .mat and to CSV (streamed) and of `diagnose` of the
# CSV (1 GB, in OUT, read in blocks). Prints a markdown table and writes it to OUT/memory.md.
# Reported, not asserted: the machines are shared.
#   scripts/measure_memory.sh [OUT]     (default out/memory; needs build/app/bearingcal, or
#                                        BEARINGCAL=path/to/bearingcal)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$root/out/memory}"
B="${BEARINGCAL:-$root/build/app/bearingcal}"
data="${BEARINGCAL_DATA_DIR:-$root/../shared/data/cwru}"
export BEARINGCAL_DATA_DIR="$data"
bearing="$root/configs/bearings/skf6205.yaml"
mkdir -p "$out"
[[ -x "$B" ]] || { echo "measure_memory: build first (scripts/build.sh)" >&2; exit 1; }
[[ -x /usr/bin/time ]] || { echo "measure_memory: needs GNU time (apt-get install time)" >&2; exit 1; }

long="$out/long48k.mat"
if [[ ! -f "$long" ]]; then
  echo "measure_memory: simulating 600 s at 48 kHz into $long" >&2
  "$B" simulate --config="$root/configs/runs/cwru_48k_outer_007.yaml" --duration_s=600 \
    --out="$long" --mat_name=long >/dev/null
fi
cat >"$out/calibrate_long.yaml" <<YAML
# calibrate_131's settings on the 10-minute record (its first calibration.max_record_s = 120 s)
model: $root/configs/runs/cwru_48k_outer_007.yaml
records:
  - path: $long
calibration:
  starts: 4
  start_iterations: 3
  refine: 2
  max_iterations: 10
  parameters:
    - {name: resonator_damping_ratio, initial: 0.05, lower: 0.005, upper: 0.5}
    - {name: radial_load, initial: 500, lower: 100, upper: 3000}
YAML

table="$out/memory.md"
{
  echo "| command | record | peak RSS (MB) | wall (s) | exit |"
  echo "|---|---|---|---|---|"
} >"$table"
measure() {  # label record command...
  local label="$1" record="$2"
  shift 2
  local rc=0
  /usr/bin/time -f "%M %e" -o "$out/time.txt" "$@" >/dev/null 2>"$out/stderr.txt" || rc=$?
  read -r kb wall < <(tail -1 "$out/time.txt")  # GNU time puts "Command exited ..." first
  echo "| $label | $record | $((kb / 1024)) | $wall | $rc |" >>"$table"
}
measure_median() {  # label record command... : the median of 5 runs (peak RSS and wall apart)
  local label="$1" record="$2"
  shift 2
  local rc=0 kbs=() walls=()
  for _ in 1 2 3 4 5; do
    /usr/bin/time -f "%M %e" -o "$out/time.txt" "$@" >/dev/null 2>"$out/stderr.txt" || rc=$?
    read -r kb wall < <(tail -1 "$out/time.txt")
    kbs+=("$kb")
    walls+=("$wall")
  done
  local kb_median wall_median
  kb_median="$(printf '%s\n' "${kbs[@]}" | sort -n | sed -n 3p)"
  wall_median="$(printf '%s\n' "${walls[@]}" | sort -n | sed -n 3p)"
  echo "| $label (median of 5) | $record | $((kb_median / 1024)) | $wall_median | $rc |" >>"$table"
}
cfg48="$root/configs/runs/cwru_48k_outer_007.yaml"
measure_median "simulate to .mat" "600 s, 48 kHz" "$B" simulate --config="$cfg48" \
  --duration_s=600 --out="$out/sim600.mat" --mat_name=long
measure_median "simulate to CSV" "600 s, 48 kHz" "$B" simulate --config="$cfg48" \
  --duration_s=600 --out="$out/long48k.csv"
measure_median diagnose "long48k.csv (600 s, 48 kHz)" "$B" diagnose --record="$out/long48k.csv" \
  --bearing="$bearing" --rpm=1796
for f in "$data"/*.mat; do
  measure diagnose "$(basename "$f")" "$B" diagnose --record="$f" --bearing="$bearing"
done
measure diagnose "long48k.mat (600 s, 48 kHz)" "$B" diagnose --record="$long" --bearing="$bearing"
measure "calibrate (calibrate_131.yaml)" 131.mat "$B" calibrate \
  --config="$root/configs/calibrations/calibrate_131.yaml" --out_dir="$out/cal131" --quiet
measure "calibrate (calibrate_130_133.yaml)" "130-133.mat" "$B" calibrate \
  --config="$root/configs/calibrations/calibrate_130_133.yaml" --out_dir="$out/cal130_133" --quiet
measure "calibrate" "long48k.mat (600 s, 48 kHz)" "$B" calibrate \
  --config="$out/calibrate_long.yaml" --out_dir="$out/callong" --quiet
cat "$table"
