#!/usr/bin/env bash
# Fuzzes the .mat reader, the CSV reader (with its sidecar) and the YAML config loaders with
# libFuzzer, in the sanitizer build of scripts/sanitize.sh (which calls this).
#   1. Seed corpora, made here from the real files and never committed: cuts of every CWRU record
#      (512 samples, CWRU layout, written by fuzz/make_fuzz_seeds), the first 4 KiB of every real
#      .mat file (a truncated real file), CSV cuts with their sidecars, every shipped YAML config.
#   2. The regression inputs of tests/fuzz_regressions/<target>/ (inputs that once crashed a
#      target, leaked or were slow) are run first, under the limits below: each must pass.
#   3. Each target runs FUZZ_SECONDS (default 60), or FUZZ_RUNS inputs from seed FUZZ_SEED (what CI
#      does: repeatable), under ASan + UBSan + LeakSanitizer; a crash, a leak, an escaped
#      exception, a slow input or one that needs too much memory fails the script, and the input
#      is kept in FUZZ_BUILD_DIR/fuzz-artifacts/ to become a regression input.
#      Limits, near the readers' budget (docs/errors.md: a file under 1 MiB read or refused within
#      0.2 s and 64 MB in the Release build), not libFuzzer's 1200 s / 2 GiB defaults:
#        FUZZ_TIMEOUT=2     seconds for one input (the sanitizers make code 2-10x slower; the
#                           slowest seed takes well under 0.1 s, a budget-breaking .mat input 13 s)
#        FUZZ_MALLOC_MB=64  the largest single allocation (the whole Release budget)
#        FUZZ_RSS_MB=1024   the process's resident memory: ASan's own baseline (its 256 MB
#                           quarantine, shadow and libFuzzer's tables) reaches ~500 MB in
#                           fuzz_yaml after 10^4 inputs, so this is that plus 512 MB
#   4. A table of executions per second and coverage (libFuzzer's edge "cov" and feature "ft"
#      counts, the corpus size) goes to FUZZ_BUILD_DIR/fuzz-report.md and stdout.
#   FUZZ_TARGETS="fuzz_mat fuzz_csv fuzz_yaml" picks the targets (default all three).
#
# Campaign mode, by hand and not in CI (about an hour per target, one target at a time on a shared
# machine):
#     FUZZ_CAMPAIGN=3600 FUZZ_TARGETS=fuzz_mat FUZZ_BUILD_DIR=build-sanitize scripts/fuzz.sh
#   * runs each target for FUZZ_CAMPAIGN seconds in libFuzzer's fork mode (-fork=1
#     -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1): a finding ends only the child process
#     that hit it, and fuzzing goes on, under the same limits as CI (step 3) and nice'd (FUZZ_NICE,
#     default 10); inputs slower than FUZZ_SLOW (default 1) seconds are kept too (slow-unit-*);
#   * works in FUZZ_CAMPAIGN_DIR (default FUZZ_BUILD_DIR/campaign; give each of several campaigns
#     run side by side its own, and FUZZ_CAMPAIGN_REPORT a shared report): <target>/corpus starts from the
#     seeds, the regression inputs and the previous campaign's minimised corpus;
#   * collects every finding in FUZZ_CAMPAIGN_DIR/findings/ (<target>-crash-*, -leak-*,
#     -timeout-*, -oom-*, -slow-unit-*) and reruns each on its own to say what it does;
#   * minimises the corpus at the end (-merge=1 into a fresh <target>/corpus-min);
#   * appends to FUZZ_BUILD_DIR/campaign-report.md a row per target (inputs executed, exec/s,
#     coverage cov/ft, corpus before and after minimising, findings, wall time, command) and a
#     table of the findings (kind, target, file, bytes, what the rerun says).
#   It exits 0 when no target found anything, 1 otherwise.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bd="${FUZZ_BUILD_DIR:-$root/build-sanitize}"
seconds="${FUZZ_SECONDS:-60}"
data="${BEARINGCAL_DATA_DIR:-$root/../shared/data/cwru}"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
read -r -a targets <<<"${FUZZ_TARGETS:-fuzz_mat fuzz_csv fuzz_yaml}"
for t in "${targets[@]}" make_fuzz_seeds; do
  [[ -x "$bd/fuzz/$t" ]] || { echo "fuzz: $bd/fuzz/$t is missing; run scripts/sanitize.sh" >&2; exit 1; }
done
limits=(-timeout="${FUZZ_TIMEOUT:-2}" -rss_limit_mb="${FUZZ_RSS_MB:-1024}"
        -malloc_limit_mb="${FUZZ_MALLOC_MB:-64}" -max_len=65536)
campaign_dir="${FUZZ_CAMPAIGN_DIR:-$bd/campaign}"

# The seed corpora (a campaign makes its own, so that a CI run in the same build folder may go on).
if [[ -n "${FUZZ_CAMPAIGN:-}" ]]; then
  corpus="$campaign_dir/seeds"
else
  corpus="$bd/fuzz-corpus"
fi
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

# Figures from a libFuzzer log: a plain run's final stats and status lines ("#N DONE cov: ..."), or
# fork mode's status lines ("#N: cov: C ft: F corp: K exec/s: E oom/timeout/crash: O/T/X ...").
log_figures() {
  local log=$1 last
  last=$(grep -E '^#[0-9]+:?[[:space:]]' "$log" | grep ' cov: ' | tail -1 || true)
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  eps=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  [[ -n "$runs" ]] || runs=$(sed -n 's/^#\([0-9]*\).*/\1/p' <<<"$last")
  [[ -n "$eps" ]] || eps=$(sed -n 's/.* exec\/s:\{0,1\} \([0-9]*\).*/\1/p' <<<"$last")
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
  corp=$(sed -n 's/.* corp: \([0-9]*\).*/\1/p' <<<"$last")
}

# What a finding does: its kind from the artifact's name, and the rerun's first error line.
finding_row() {
  local target=$1 f=$2 name kind what
  name=$(basename "$f")
  kind=${name#"$target"-}
  kind=${kind%-*}
  # The targets record no allocation stacks while fuzzing (fuzz/fuzz_yaml.cc says why); the rerun
  # does, so that the report says where a leaked or freed block came from.
  what=$( (cd "$campaign_dir" && ASAN_OPTIONS="$ASAN_OPTIONS:malloc_context_size=30" \
             timeout 300 "$bd/fuzz/$target" "${limits[@]}" "$f" 2>&1) \
          | grep -m1 -E '^(SUMMARY|==[0-9]+== ?ERROR|.*runtime error|.*exception)' \
          | sed 's/^==[0-9]*== *//; s/|/\\|/g' | cut -c1-200 || true)
  echo "| $kind | $target | $f | $(stat -c %s "$f") | ${what:-passes when rerun alone} |"
}

if [[ -n "${FUZZ_CAMPAIGN:-}" ]]; then
  findings="$campaign_dir/findings"
  report="${FUZZ_CAMPAIGN_REPORT:-$bd/campaign-report.md}"
  mkdir -p "$findings"
  if [[ ! -s "$report" ]]; then
    {
      echo "| date | target | seconds | inputs executed | exec/s | cov | ft | corpus | minimised | findings (oom/timeout/crash) | wall | command |"
      echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
    } >"$report"
  fi
  status=0
  rows=()
  for target in "${targets[@]}"; do
    kind="${target#fuzz_}"
    dir="$campaign_dir/$target"
    work="$dir/corpus"
    minimised="$dir/corpus-min"
    export BEARINGCAL_FUZZ_SCRATCH="$dir/scratch"
    mkdir -p "$work" "$BEARINGCAL_FUZZ_SCRATCH"
    cp "$corpus/$kind/"* "$work/"
    for f in "$root/tests/fuzz_regressions/$target"/* "$minimised"/*; do
      [[ -f "$f" ]] && cp "$f" "$work/"
    done
    find "$findings" -name "$target-*" | sort >"$dir/findings.before"
    log="$dir/campaign.log"
    cmd=(nice -n "${FUZZ_NICE:-10}" "$bd/fuzz/$target" -fork=1 -ignore_crashes=1
         -ignore_timeouts=1 -ignore_ooms=1 -max_total_time="$FUZZ_CAMPAIGN" "${limits[@]}"
         -report_slow_units="${FUZZ_SLOW:-1}" -print_final_stats=1
         ${FUZZ_SEED:+-seed="$FUZZ_SEED"} -artifact_prefix="$findings/$target-" "$work")
    echo "fuzz: campaign of $target for $FUZZ_CAMPAIGN s; log $log"
    t0=$(date +%s)
    (cd "$dir" && "${cmd[@]}" >"$log" 2>&1) || true
    wall=$(( $(date +%s) - t0 ))
    log_figures "$log"
    counts=$(grep -E '^#[0-9]+: cov: ' "$log" | tail -1 | sed -n 's/.* oom\/timeout\/crash: \([0-9/]*\).*/\1/p')
    # Minimise: every input that adds coverage, into a fresh folder.
    rm -rf "$minimised.new"
    mkdir -p "$minimised.new"
    if (cd "$dir" && "$bd/fuzz/$target" -merge=1 "${limits[@]}" "$minimised.new" "$work" \
          >"$dir/merge.log" 2>&1); then
      rm -rf "$minimised"
      mv "$minimised.new" "$minimised"
    else
      echo "fuzz: minimising the $target corpus failed; see $dir/merge.log" >&2
    fi
    found=()
    while IFS= read -r f; do found+=("$f"); done \
      < <(find "$findings" -name "$target-*" | sort | comm -13 "$dir/findings.before" -)
    [[ ${#found[@]} -gt 0 || "${counts:-0/0/0}" != "0/0/0" ]] && status=1
    echo "| $(date -u +%FT%RZ) | $target | $FUZZ_CAMPAIGN | ${runs:-?} | ${eps:-?} | ${cov:-?} | ${ft:-?} | $(find "$work" -type f | wc -l) | $(find "$minimised" -type f 2>/dev/null | wc -l) | ${#found[@]} (${counts:-?}) | ${wall} s | \`FUZZ_CAMPAIGN=$FUZZ_CAMPAIGN FUZZ_TARGETS=$target scripts/fuzz.sh\` |" >>"$report"
    for f in "${found[@]}"; do rows+=("$(finding_row "$target" "$f")"); done
  done
  if [[ ${#rows[@]} -gt 0 ]]; then
    {
      echo
      echo "| kind | target | file | bytes | what it does (rerun alone, same limits) |"
      echo "|---|---|---|---|---|"
      printf '%s\n' "${rows[@]}"
      echo
    } >>"$report"
  fi
  cat "$report"
  exit "$status"
fi

export BEARINGCAL_FUZZ_SCRATCH="$bd/fuzz-scratch"
mkdir -p "$BEARINGCAL_FUZZ_SCRATCH"
report="$bd/fuzz-report.md"
{
  echo "| target | seconds | runs | exec/s | coverage (edges) | features | corpus | regressions |"
  echo "|---|---|---|---|---|---|---|---|"
} >"$report"
status=0
for target in "${targets[@]}"; do
  kind="${target#fuzz_}"
  regress=("$root/tests/fuzz_regressions/$target"/*)
  nreg=0
  if [[ -e "${regress[0]}" ]]; then
    nreg=${#regress[@]}
    if ! (cd "$artifacts" && "$bd/fuzz/$target" "${limits[@]}" "${regress[@]}" \
            >"$bd/$target.regress.log" 2>&1); then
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
          "${limits[@]}" -artifact_prefix="$artifacts/$target-" \
          "$corpus/$kind" >"$log" 2>&1); then
    echo "fuzz: $target found a failure; the input is in $artifacts, the end of $log:" >&2
    tail -40 "$log" >&2
    status=1
  fi
  log_figures "$log"
  echo "| $target | $(( $(date +%s) - t0 )) | ${runs:-?} | ${eps:-?} | ${cov:-?} | ${ft:-?} | ${corp:-?} | $nreg |" >>"$report"
done
cat "$report"
exit "$status"
