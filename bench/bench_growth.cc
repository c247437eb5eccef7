// How the cost grows (issue 13, "Growth"): diagnose, simulate and calibrate against the record's
// length (1 s to 10 min at 12 kHz), and calibrate against the number of jointly fitted records.
// scripts/growth_table.sh runs this binary (median of 5) and fits cost = a·x^b; docs/growth.md
// holds its table.
//
//   ./build/bench/bench_growth --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//   scripts/growth_table.sh            # BENCH=build/bench/bench_growth OUT=out/growth
//
// Every figure is wall time (UseRealTime); the x value is the counter `seconds` or `records`.
//
// BM_GrowthDiagnose/seconds: DiagnoseRecordingInBlocks (workflows/diagnosis.h), what `bearingcal
//   diagnose` calls after reading: band selection (Protrugram), the SES, the fault families and
//   the verdict, with DiagnoseOptions' defaults. The record is CWRU 130.mat's drive-end channel
//   tiled (repeated) to the length, held in memory; its blocks are handed over as the command's
//   BlockReader hands over what it reads. The defaults block a record at 2^21 samples (174.8 s
//   at 12 kHz) and leave out a last partial block, so 600 s analyses 3 blocks, 524.3 s:
//   counters blocks and analysed_s.
// BM_GrowthSimulate/seconds: Simulate (model/simulator.h) in double of
//   configs/runs/cwru_131_outer_007.yaml (LoadRunConfig) with simulation.duration_s set to the
//   length (the 0.1 s transient on top), its whole signal kept.
// BM_GrowthCalibrate/seconds: the calibration job of configs/calibrations/calibrate_131.yaml,
//   PrepareCalibrationJob (read, band, measured features) and RunCalibrationJob (the fit, its
//   analysis and gap attribution) both timed, with its record replaced by CWRU 131.mat's
//   drive-end channel cut or tiled to the length and written (outside the timing) as a CWRU-layout
//   .mat in /tmp (X131_DE_time, X131RPM, X131_fs_hz). The config's defaults hold: segment_s 1 s
//   (a record needs two segments: 1 s is refused), max_record_s 120 s (only the first 120 s of a
//   longer record is read). Counters prepare_s, run_s, segments, analysed_s.
// BM_GrowthJointRecords/records: the same job with calibrate_131.yaml's settings and its records
//   list set to CWRU 130, 131, 132, 133 (the drive-end 12 kHz 0.007 in outer-race records; the
//   data holds no others) as calibrate_130_133.yaml lists them: 1 = 130; 2 = 130, 131; 4 = all;
//   8 = the four twice.
//   ./build/bench/bench_growth --benchmark_filter=Joint --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

#include "data/mat_io.h"
#include "data/recording.h"
#include "model/bearing.h"
#include "model/simulator.h"
#include "workflows/calibration_config.h"
#include "workflows/calibration_job.h"
#include "workflows/diagnosis.h"
#include "workflows/run_config.h"

namespace bearingcal {
namespace {

std::string DataDir() {
  const char* env = std::getenv("BEARINGCAL_DATA_DIR");
  return env != nullptr && *env != '\0' ? env : BEARINGCAL_DEFAULT_DATA_DIR;
}

std::string SourcePath(const std::string& relative) {
  return std::string(BEARINGCAL_SOURCE_DIR) + "/" + relative;
}

// `samples` repeated (and the last copy cut) to exactly n samples.
std::vector<double> Tile(const std::vector<double>& samples, size_t n) {
  std::vector<double> out;
  out.reserve(n);
  while (out.size() < n) {
    const size_t take = std::min(samples.size(), n - out.size());
    out.insert(out.end(), samples.begin(), samples.begin() + take);
  }
  return out;
}

// The drive-end channel of CWRU record `record` (its rate from the catalogue, speed from the file).
bool ReadCwru(const std::string& record, Recording* rec, std::string* error) {
  return ReadRecording(DataDir() + "/" + record + ".mat", ReadOptions(), rec, error);
}

void BM_GrowthDiagnose(benchmark::State& state) {
  const double seconds = static_cast<double>(state.range(0));
  Recording source;
  std::string error;
  if (!ReadCwru("130", &source, &error)) return state.SkipWithError(error.c_str());
  const DiagnoseOptions options;  // the defaults, as `bearingcal diagnose` without flags
  const size_t n = static_cast<size_t>(seconds * source.fs_hz + 0.5);
  const std::vector<double> whole = Tile(source.samples, n);
  // Block 0 as the command reads it (at most block_samples), the rest through the reader.
  const size_t block = std::min(n, options.block_samples);
  Recording rec = source;
  rec.samples.assign(whole.begin(), whole.begin() + block);
  rec.total_samples = n;
  rec.first_sample = 0;
  const int blocks = n > block ? static_cast<int>(n / block) : 1;
  const BlockReader next = [&](int k, std::vector<double>* samples, std::string*) {
    const size_t first = static_cast<size_t>(k) * block;
    samples->assign(whole.begin() + first, whole.begin() + first + block);
    return true;
  };
  const BearingGeometry bearing = Skf6205();
  DiagnoseResult result;
  for (auto _ : state) {
    if (!DiagnoseRecordingInBlocks(rec, blocks, next, bearing, options, &result, &error)) {
      return state.SkipWithError(error.c_str());
    }
    benchmark::DoNotOptimize(result.ses.amplitude.data());
  }
  state.counters["seconds"] = seconds;
  state.counters["blocks"] = result.blocks;
  state.counters["analysed_s"] = static_cast<double>(result.analysed_samples) / rec.fs_hz;
  state.counters["outer_race"] = result.diagnosis.fault == "outer_race" ? 1 : 0;
}
BENCHMARK(BM_GrowthDiagnose)
    ->ArgName("seconds")
    ->Arg(1)->Arg(2)->Arg(10)->Arg(60)->Arg(600)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void BM_GrowthSimulate(benchmark::State& state) {
  const double seconds = static_cast<double>(state.range(0));
  RunConfig run;
  std::string error;
  if (!LoadRunConfig(SourcePath("configs/runs/cwru_131_outer_007.yaml"), &run, &error)) {
    return state.SkipWithError(error.c_str());
  }
  SimulationOptions options = run.simulation;
  options.duration_s = seconds;
  SimulationResult<double> result;
  for (auto _ : state) {
    result = SimulationResult<double>();
    if (!Simulate(run.setup, run.params, options, &result, &error)) {
      return state.SkipWithError(error.c_str());
    }
    benchmark::DoNotOptimize(result.acceleration.data());
  }
  state.counters["seconds"] = seconds;
  state.counters["samples"] = static_cast<double>(result.acceleration.size());
  state.counters["steps"] = static_cast<double>(result.integration_steps);
}
BENCHMARK(BM_GrowthSimulate)
    ->ArgName("seconds")
    ->Arg(1)->Arg(2)->Arg(10)->Arg(60)->Arg(600)
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);

// calibrate_131.yaml, changed by `edit`, prepared and run once per iteration (both timed); false,
// with the state marked as skipped, if it cannot be. *prepare_s and *run_s: the last iteration's.
template <typename Edit>
bool RunJob(benchmark::State& state, Edit edit, CalibrationJob* job, double* prepare_s,
            double* run_s) {
  CalibrationConfig config;
  std::string error;
  if (!LoadCalibrationConfig(SourcePath("configs/calibrations/calibrate_131.yaml"), &config,
                             &error)) {
    state.SkipWithError(error.c_str());
    return false;
  }
  edit(config);
  JobFailure failure;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    *job = CalibrationJob();
    if (!PrepareCalibrationJob(config, {}, job, &failure)) {
      state.SkipWithError(failure.message.c_str());
      return false;
    }
    const auto t1 = std::chrono::steady_clock::now();
    if (!RunCalibrationJob(job, nullptr, &failure)) {
      state.SkipWithError(failure.message.c_str());
      return false;
    }
    const auto t2 = std::chrono::steady_clock::now();
    *prepare_s = std::chrono::duration<double>(t1 - t0).count();
    *run_s = std::chrono::duration<double>(t2 - t1).count();
  }
  return true;
}

void JobCounters(benchmark::State& state, const CalibrationJob& job, double prepare_s,
                 double run_s) {
  state.counters["prepare_s"] = prepare_s;
  state.counters["run_s"] = run_s;
  state.counters["fits"] = job.timing.fits;
  state.counters["model_jacobians"] = static_cast<double>(job.timing.model_jacobians);
  state.counters["cost"] = job.result.cost_final;
  double segments = 0;
  for (const CalibrationRecord& r : job.records) segments += r.features.segments;
  state.counters["segments"] = segments;
}

void BM_GrowthCalibrate(benchmark::State& state) {
  const double seconds = static_cast<double>(state.range(0));
  Recording source;
  std::string error;
  if (!ReadCwru("131", &source, &error)) return state.SkipWithError(error.c_str());
  const size_t n = static_cast<size_t>(seconds * source.fs_hz + 0.5);
  const std::string dir = "/tmp/bearingcal_bench_growth_" + std::to_string(getpid());
  mkdir(dir.c_str(), 0755);
  const std::string path = dir + "/131_" + std::to_string(state.range(0)) + "s.mat";
  if (!WriteCwruStyleMat(path, "131", Tile(source.samples, n), {}, source.rpm, source.fs_hz,
                         &error)) {
    return state.SkipWithError(error.c_str());
  }
  CalibrationJob job;
  double prepare_s = 0, run_s = 0;
  double max_record_s = 0;
  const bool ok = RunJob(state, [&](CalibrationConfig& c) {
    c.records.resize(1);
    c.records[0].path = path;
    max_record_s = c.max_record_s;
  }, &job, &prepare_s, &run_s);
  std::remove(path.c_str());
  rmdir(dir.c_str());
  if (!ok) return;
  JobCounters(state, job, prepare_s, run_s);
  state.counters["seconds"] = seconds;
  state.counters["analysed_s"] = std::min(seconds, max_record_s);
}
BENCHMARK(BM_GrowthCalibrate)
    ->ArgName("seconds")
    ->Arg(1)->Arg(2)->Arg(10)->Arg(60)->Arg(600)
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);

void BM_GrowthJointRecords(benchmark::State& state) {
  const int records = static_cast<int>(state.range(0));
  static const char* kRecords[] = {"130", "131", "132", "133"};
  CalibrationJob job;
  double prepare_s = 0, run_s = 0;
  if (!RunJob(state, [&](CalibrationConfig& c) {
        c.records.clear();
        for (int i = 0; i < records; ++i) {
          RecordSpec spec;
          spec.path = DataDir() + "/" + kRecords[i % 4] + ".mat";
          spec.channel = "DE";
          c.records.push_back(spec);
        }
      }, &job, &prepare_s, &run_s)) {
    return;
  }
  JobCounters(state, job, prepare_s, run_s);
  state.counters["records"] = static_cast<double>(job.records.size());
}
BENCHMARK(BM_GrowthJointRecords)
    ->ArgName("records")
    ->Arg(1)->Arg(2)->Arg(4)->Arg(8)
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);

}  // namespace
}  // namespace bearingcal

BENCHMARK_MAIN();
