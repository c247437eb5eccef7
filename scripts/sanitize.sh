#!/usr/bin/env bash
# The hardening run that CI does after the tests (scripts/test.sh calls it when CI is set, or
# run it by hand):
#   1. builds bearingcal with clang, AddressSanitizer and UndefinedBehaviorSanitizer (-O1 -g,
#      every UB check fatal) plus libFuzzer's coverage instrumentation, into build-sanitize/;
#   2. runs the sanitizer test subset: every reader and config loader (whole test binaries), the
#      signal chain, the calibration path (a twin fit, autodiff against central differences,
#      fault injection), reports, batch manifests and the command line;
#   3. runs scripts/fuzz.sh (seed corpora from the real records, FUZZ_SECONDS or FUZZ_RUNS per
#      target, under per-input limits near the readers' budget: 2 s, 64 MB in one allocation;
#      FUZZ_TIMEOUT, FUZZ_MALLOC_MB, FUZZ_RSS_MB). Its campaign mode is run by hand, not here.
# Environment: SANITIZE_BUILD_DIR (default build-sanitize), FUZZ_SECONDS (default 60; 0 skips the
# fuzzing), JOBS, BEARINGCAL_DATA_DIR.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bd="${SANITIZE_BUILD_DIR:-$root/build-sanitize}"
jobs="${JOBS:-$(nproc)}"
export BEARINGCAL_DATA_DIR="${BEARINGCAL_DATA_DIR:-$root/../shared/data/cwru}"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

bash "$root/scripts/install_deps.sh"
start=$(date +%s)
flags="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
CC=clang CXX=clang++ cmake -S "$root" -B "$bd" -DCMAKE_BUILD_TYPE=Debug \
  -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" \
  -DCMAKE_CXX_FLAGS="$flags -fsanitize=fuzzer-no-link" \
  -DCMAKE_EXE_LINKER_FLAGS="$flags" \
  -DBEARINGCAL_BUILD_BENCHMARKS=OFF -DBEARINGCAL_FUZZ=ON >/dev/null
targets=(mat_io_test csv_io_test recording_test yaml_config_test config_loader_test sha256_test
         fft_test envelope_test quality_test fault_analysis_test band_selection_test
         calibrate_test uncertainty_test calibration_report_test batch_manifest_test cli_test
         features_test parallel_test hostile_paths_test transfer_path_test bearingcal fuzz_mat fuzz_csv
         fuzz_yaml make_fuzz_seeds)
cmake --build "$bd" -j "$jobs" --target "${targets[@]}"
built=$(date +%s)
echo "sanitize: built in $((built - start)) s"

# name [gtest filter]: whole binaries for the readers, loaders and signal chain; the calibration
# tests that exercise every path once — features, autodiff Jacobian, a failing model, a whole fit
# with failed evaluations (NaN), dropout and clipped segments, the path replay — and the command
# line without its long twin fit (the long fits run in the normal build).
runs=(
  "mat_io_test" "csv_io_test" "recording_test" "yaml_config_test" "config_loader_test"
  "sha256_test" "fft_test" "envelope_test" "quality_test" "fault_analysis_test"
  "band_selection_test" "uncertainty_test" "calibration_report_test" "batch_manifest_test"
  "features_test" "parallel_test" "hostile_paths_test"
  "calibrate_test ParametersTest.*:TwinFixture.Features*:TwinFixture.AutodiffJacobian*:TwinFixture.AFailingSimulation*:TwinFixture.NaN*:TwinFixture.Dropout*:CalibrationConfigTest.BadConfigs*:PathReplayTest.*"
  "transfer_path_test TransferPathTest.ReplayedPath*"
  "cli_test CliTest.Help*:CliTest.Frequencies*:CliTest.Simulate*:CliTest.Diagnose*:CliTest.Envelope*:CliTest.Check*:CliTest.CalibrateBad*:CliTest.MatVersions*:CliTest.IncludeCycles*:CliTest.OutputFolder*"
)
failed=()
for entry in "${runs[@]}"; do
  read -r name filter <<<"$entry"
  t0=$(date +%s)
  if [[ -n "${filter:-}" ]]; then
    args=(--gtest_filter="$filter")
  else
    args=()
  fi
  if (cd "$bd/tests" && BEARINGCAL_SOURCE_DIR="$root" "./$name" "${args[@]}" >"$bd/$name.sanitize.log" 2>&1); then
    echo "sanitize: $name ok ($(( $(date +%s) - t0 )) s, $(grep -c '^\[       OK' "$bd/$name.sanitize.log") tests)"
  else
    echo "sanitize: $name FAILED; the end of $bd/$name.sanitize.log:" >&2
    tail -40 "$bd/$name.sanitize.log" >&2
    failed+=("$name")
  fi
done
echo "sanitize: tests in $(( $(date +%s) - built )) s"
if [[ ${#failed[@]} -gt 0 ]]; then
  echo "sanitize: FAILED: ${failed[*]}" >&2
  exit 1
fi
if [[ "${FUZZ_SECONDS:-60}" != "0" || -n "${FUZZ_RUNS:-}" ]]; then
  FUZZ_BUILD_DIR="$bd" bash "$root/scripts/fuzz.sh"
fi
echo "sanitize: all clean in $(( $(date +%s) - start )) s"
