#!/usr/bin/env bash
# Fuzzes the .mat reader, the CSV reader (with its sidecar) and the YAML config loaders with
# libFuzzer, in the sanitizer build of scripts/sanitize.sh (which calls this).
#   1. Seed corpora, made here from the real files and never committed: cuts of every CWRU record
#      (512 samples, CWRU layout, written by fuzz/make_fuzz_seeds), the first 4 KiB of every real
#      .mat file (a truncated real file), CSV cuts with their sidecars, every shipped YAML config.
#   2. The regression inputs of tests/fuzz_regressions/<target>/ (inputs that once crashed a
#      target or leaked) are run first: each must pass.
#   3. Each target runs FUZZ_SECONDS (default 60), or FUZZ_RUNS inputs from seed FUZZ_SEED (what CI
#      does: repeatable), under ASan + UBSan + LeakSanitizer; a crash, a
#      leak, a timeout (> 10 s for one input) or an out-of-memory (> 2 GiB) fails the script, and
#      the input is kept in FUZZ_BUILD_DIR/fuzz-artifacts/ to become a regression input.
#   4. A table of executions per second and coverage (libFuzzer's edge "cov" and feature "ft"
#      counts, the corpus size) goes to FUZZ_BUILD_DIR/fuzz-report.md and stdout.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bd="${FUZZ_BUILD_DIR:-$root/build-sanitize}"
seconds="${FUZZ_SECONDS:-60}"
data="${BEARINGCAL_DATA_DIR:-$root/../shared/data/cwru}"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
for t in fuzz_mat fuzz_csv fuzz_yaml make_fuzz_seeds; do
  [[ -x "$bd/fuzz/$t" ]] || { echo "fuzz: $bd/fuzz/$t is missing; run scripts/sanitize.sh" >&2; exit 1; }
done

corpus="$bd/fuzz-corpus"
artifacts="$bd/fuzz-artifacts"
rm -rf "$corpus"  # the same seeds every time: with FUZZ_SEED and FUZZ_RUNS a run is repeatable
mkdir -p "$corpus/mat" "$corpus/csv" "$corpus/yaml" "$artifacts"
"$bd/fuzz/make_fuzz_seeds" "$data" "$corpus/seeds" >/dev/null
cp "$corpus/seeds/mat/"*.mat "$corpus/mat/"
cp "$corpus/seeds/csv/"* "$corpus/csv/"
for f in "$data"/*.mat; do head -c 4096 "$f" >"$corpus/mat/head4k-$(basename "$f")"; done
i=0
while IFS= read -r f; do cp "$f" "$corpus/yaml/$i-$(basename "$f")"; i=$((i + 1)); done \
  < <(find "$root/configs" -name '*.yaml' | sort)

report="$bd/fuzz-report.md"
{
  echo "| target | seconds | runs | exec/s | coverage (edges) | features | corpus | regressions |"
  echo "|---|---|---|---|---|---|---|---|"
} >"$report"
status=0
for target in fuzz_mat fuzz_csv fuzz_yaml; do
  kind="${target#fuzz_}"
  regress=("$root/tests/fuzz_regressions/$target"/*)
  nreg=0
  if [[ -e "${regress[0]}" ]]; then
    nreg=${#regress[@]}
    if ! (cd "$artifacts" && "$bd/fuzz/$target" "${regress[@]}" >"$bd/$target.regress.log" 2>&1); then
      echo "fuzz: $target fails a regression input; see $bd/$target.regress.log" >&2
      tail -30 "$bd/$target.regress.log" >&2
      status=1
      continue
    fi
  fi
  log="$bd/$target.log"
  # FUZZ_RUNS (with FUZZ_SEED) runs a fixed number of inputs: the same inputs on every machine
  # with the same build, which is what CI does; otherwise FUZZ_SECONDS of whatever comes.
  if [[ -n "${FUZZ_RUNS:-}" ]]; then
    limit=(-runs="$FUZZ_RUNS" -seed="${FUZZ_SEED:-1}")
  else
    limit=(-max_total_time="$seconds" ${FUZZ_SEED:+-seed="$FUZZ_SEED"})
  fi
  t0=$(date +%s)
  if ! (cd "$artifacts" && "$bd/fuzz/$target" "${limit[@]}" -print_final_stats=1 \
          -timeout=10 -rss_limit_mb=2048 -max_len=65536 -artifact_prefix="$artifacts/$target-" \
          "$corpus/$kind" >"$log" 2>&1); then
    echo "fuzz: $target found a failure; the input is in $artifacts, the end of $log:" >&2
    tail -40 "$log" >&2
    status=1
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  eps=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  last=$(grep -E '^#[0-9]+' "$log" | tail -1)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
  corp=$(sed -n 's/.* corp: \([0-9]*\).*/\1/p' <<<"$last")
  echo "| $target | $(( $(date +%s) - t0 )) | ${runs:-?} | ${eps:-?} | ${cov:-?} | ${ft:-?} | ${corp:-?} | $nreg |" >>"$report"
done
cat "$report"
exit "$status"
