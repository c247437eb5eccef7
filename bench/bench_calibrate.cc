// Calibration cost on CWRU 131 (1 s segments at 12 kHz) with the six free parameters of
// configs/calibrations/calibrate_131_six.yaml: one residual evaluation (double simulation and
// features), one Jacobian (Jet simulation, FFTs per derivative channel), and
// the whole fit with uncertainty (multi-start, LM, covariance).
//
//   ./build/bench/bench_calibrate --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//   ./build/bench/bench_calibrate --benchmark_filter=WholeFit --benchmark_repetitions=3
//
// BM_PathJob: the whole calibration job as `bearingcal calibrate` runs it (the cage-speed grid,
// scans, multi-start, refine, covariance, the gap attribution), without reading and writing:
// config:0 calibrate_131_path.yaml (one record), config:1 calibrate_130_133_path.yaml (the joint
// four); memo:0 without SolveOptions::evaluation_memo, replay:0 without replay_bearing (the
// befores of the same run).
// Its stage counters are the seconds of the grid's best point's stages.
//   ./build/bench/bench_calibrate --benchmark_filter=PathJob --benchmark_repetitions=5
//
// BM_FourModeJob: the joint 130-133 job with the four-mode path (calibrate_130_133_path4.yaml:
// 12 free parameters, 32 multi-starts, the 5-point spread grid, each record's own spread);
// continuation:1 as shipped (grid_search: continuation), continuation:0 the whole search at
// every grid point (the before). Counters: the job's fits, model Jacobians and phases.
//   ./build/bench/bench_calibrate --benchmark_filter=FourModeJob --benchmark_repetitions=3
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "workflows/calibration_config.h"
#include "workflows/calibration_job.h"
#include "benchmark/benchmark.h"
#include "calibrate/calibration.h"
#include "model/scalar.h"

namespace bearingcal {
namespace {

struct Setup {
  CalibrationConfig config;
  std::vector<CalibrationRecord> records;
  std::vector<FreeParameter> free;
  std::vector<double> at;
  bool ok = false;
};

const Setup& GetSetup() {
  static const Setup* setup = [] {
    auto* s = new Setup;
    std::string error;
    const std::string path =
        std::string(BEARINGCAL_SOURCE_DIR) + "/configs/calibrations/calibrate_131_six.yaml";
    if (!LoadCalibrationConfig(path, &s->config, &error)) {
      std::fprintf(stderr, "%s\n", error.c_str());
      return s;
    }
    ReadOptions ro;
    Recording rec;
    if (!ReadRecording(s->config.records[0].path, ro, &rec, &error)) {
      std::fprintf(stderr, "%s\n", error.c_str());
      return s;
    }
    CalibrationRecord r;
    if (!PrepareRecord(rec, s->config.model.setup, s->config.model.params,
                       s->config.model.simulation, s->config.features, &r, &error)) {
      std::fprintf(stderr, "%s\n", error.c_str());
      return s;
    }
    s->records.push_back(r);
    const BandSelection& band = r.features.band;
    for (const ParameterSpec& p : s->config.parameters) {
      FreeParameter fp;
      const double initial = p.has_initial ? p.initial : 0.5 * (band.lo_hz + band.hi_hz);
      MakeFreeParameter(p.name, initial, p.lower, p.upper, p.where, &fp, &error);
      s->free.push_back(fp);
      s->at.push_back(fp.initial);
    }
    s->ok = true;
    return s;
  }();
  return *setup;
}

void BM_Residual(benchmark::State& state) {
  const Setup& s = GetSetup();
  if (!s.ok) return state.SkipWithError("setup failed (CWRU records in BEARINGCAL_DATA_DIR?)");
  std::vector<double> r;
  std::string error;
  for (auto _ : state) {
    if (!EvaluateRecord(s.records[0], s.free, s.config.features, s.at, &r, nullptr, &error)) {
      return state.SkipWithError(error.c_str());
    }
    benchmark::DoNotOptimize(r.data());
  }
  state.counters["residuals"] = static_cast<double>(r.size());
  state.counters["free"] = static_cast<double>(s.free.size());
}
BENCHMARK(BM_Residual)->Unit(benchmark::kMillisecond);

void BM_Jacobian(benchmark::State& state) {
  const Setup& s = GetSetup();
  if (!s.ok) return state.SkipWithError("setup failed (CWRU records in BEARINGCAL_DATA_DIR?)");
  std::vector<double> r, j;
  std::string error;
  for (auto _ : state) {
    if (!EvaluateRecord(s.records[0], s.free, s.config.features, s.at, &r, &j, &error)) {
      return state.SkipWithError(error.c_str());
    }
    benchmark::DoNotOptimize(j.data());
  }
}
BENCHMARK(BM_Jacobian)->Unit(benchmark::kMillisecond);

// The Jacobian's cost over the residual's with the first k of calibrate_131_six.yaml's free
// parameters (k = 3, 4, 6): one residual and one Jacobian evaluation per iteration, each timed;
// the counter `ratio` is their quotient. A fit of at most 4 takes one pass of Jet4, of 5 or 6 one
// of Jet6 (the counter `jet_width`); the speed issue's goal is ≤ 3 for 4 free parameters and ≤ 4
// for 6.
//   ./build/bench/bench_calibrate --benchmark_filter=JacobianRatio --benchmark_repetitions=5
void BM_JacobianRatio(benchmark::State& state) {
  const Setup& s = GetSetup();
  if (!s.ok) return state.SkipWithError("setup failed (CWRU records in BEARINGCAL_DATA_DIR?)");
  const size_t k = std::min<size_t>(state.range(0), s.free.size());
  const std::vector<FreeParameter> free(s.free.begin(), s.free.begin() + k);
  const std::vector<double> at(s.at.begin(), s.at.begin() + k);
  std::vector<double> r, j;
  std::string error;
  double residual_s = 0, jacobian_s = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    if (!EvaluateRecord(s.records[0], free, s.config.features, at, &r, nullptr, &error)) {
      return state.SkipWithError(error.c_str());
    }
    const auto t1 = std::chrono::steady_clock::now();
    if (!EvaluateRecord(s.records[0], free, s.config.features, at, &r, &j, &error)) {
      return state.SkipWithError(error.c_str());
    }
    const auto t2 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(j.data());
    residual_s += std::chrono::duration<double>(t1 - t0).count();
    jacobian_s += std::chrono::duration<double>(t2 - t1).count();
  }
  state.counters["free"] = static_cast<double>(k);
  state.counters["jet_width"] = k <= static_cast<size_t>(kNarrowJetWidth) ? kNarrowJetWidth
                                : k <= static_cast<size_t>(kMidJetWidth)  ? kMidJetWidth
                                                                          : kJetWidth;
  state.counters["residual_ms"] = 1e3 * residual_s / state.iterations();
  state.counters["jacobian_ms"] = 1e3 * jacobian_s / state.iterations();
  state.counters["ratio"] = jacobian_s / residual_s;
}
BENCHMARK(BM_JacobianRatio)->ArgName("free")->Arg(3)->Arg(4)->Arg(6)->Unit(benchmark::kMillisecond);

// The six-parameter fit (calibrate_131_six.yaml's Calibrate: multi-start, LM, covariance), its
// Jacobians in one pass of Jet6 (narrow:1, as shipped) or of Jet 8 (narrow:0, the before).
//   ./build/bench/bench_calibrate --benchmark_filter=WholeFit --benchmark_repetitions=5
void BM_WholeFit(benchmark::State& state) {
  const Setup& s = GetSetup();
  if (!s.ok) return state.SkipWithError("setup failed (CWRU records in BEARINGCAL_DATA_DIR?)");
  SolveOptions solve = s.config.solve;
  solve.narrow_jet = state.range(0) != 0;
  CalibrationResult result;
  std::string error;
  for (auto _ : state) {
    if (!Calibrate(s.records, s.free, s.config.features, solve, &result, &error)) {
      return state.SkipWithError(error.c_str());
    }
  }
  state.counters["free"] = static_cast<double>(s.free.size());
  state.counters["iterations"] = result.iterations;
  state.counters["jacobians"] = result.jacobian_evaluations;
  state.counters["cost"] = result.cost_final;
  state.counters["gap_db"] = result.records.empty() ? 0.0 : result.records[0].gap_rms_calibrated_db;
}
BENCHMARK(BM_WholeFit)->ArgName("narrow")->Arg(1)->Arg(0)->Iterations(1)->Unit(benchmark::kSecond);

// The shipped calibration config `name` (configs/calibrations/), loaded and changed by `edit`,
// run as `bearingcal calibrate` runs it (without reading and writing reports) once per
// iteration of `state`; false, with the state marked as skipped, if it cannot be.
template <typename Edit>
bool RunShippedJob(benchmark::State& state, const std::string& name, Edit edit,
                   CalibrationJob* job) {
  const std::string path = std::string(BEARINGCAL_SOURCE_DIR) + "/configs/calibrations/" + name;
  CalibrationConfig config;
  std::string error;
  if (!LoadCalibrationConfig(path, &config, &error)) {
    state.SkipWithError(error.c_str());
    return false;
  }
  edit(config);
  JobFailure failure;
  CalibrationJob prepared;
  if (!PrepareCalibrationJob(config, {}, &prepared, &failure)) {
    state.SkipWithError(failure.message.c_str());
    return false;
  }
  for (auto _ : state) {
    *job = prepared;
    if (!RunCalibrationJob(job, nullptr, &failure)) {
      state.SkipWithError(failure.message.c_str());
      return false;
    }
  }
  return true;
}

void BM_PathJob(benchmark::State& state) {
  static const char* kConfigs[] = {"calibrate_131_path.yaml", "calibrate_130_133_path.yaml"};
  const bool memo = state.range(1) != 0;
  const bool replay = state.range(2) != 0;
  CalibrationJob job;
  if (!RunShippedJob(state, kConfigs[state.range(0)], [&](CalibrationConfig& c) {
        c.solve.evaluation_memo = memo;
        c.solve.replay_bearing = replay;
      }, &job)) {
    return;
  }
  state.counters["records"] = static_cast<double>(job.records.size());
  state.counters["grid_points"] = static_cast<double>(job.jitter_profile.size());
  state.counters["jacobians"] = job.result.jacobian_evaluations;
  for (const auto& [name, s] : job.result.stage_wall_s) state.counters[name + "_s"] = s;
  double gap = 0;
  for (const RecordFit& f : job.result.records) gap = std::max(gap, f.gap_rms_calibrated_db);
  state.counters["max_gap_db"] = gap;
}
BENCHMARK(BM_PathJob)
    ->ArgNames({"config", "memo", "replay"})
    ->ArgsProduct({{0, 1}, {1, 0}, {1, 0}})
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

void BM_FourModeJob(benchmark::State& state) {
  const bool continuation = state.range(0) != 0;
  CalibrationJob job;
  if (!RunShippedJob(state, "calibrate_130_133_path4.yaml",
                     [&](CalibrationConfig& c) { c.grid_continuation = continuation; }, &job)) {
    return;
  }
  state.counters["fits"] = job.timing.fits;
  state.counters["model_jacobians"] = static_cast<double>(job.timing.model_jacobians);
  for (const auto& [name, s] : job.timing.phase_wall_s) state.counters[name + "_s"] = s;
  state.counters["cost"] = job.result.cost_final;
  double gap = 0;
  for (const RecordFit& f : job.result.records) gap = std::max(gap, f.gap_rms_calibrated_db);
  state.counters["max_gap_db"] = gap;
}
BENCHMARK(BM_FourModeJob)->ArgName("continuation")->Arg(1)->Arg(0)->Iterations(1)->Unit(benchmark::kSecond);

// The paper's own case as `bearingcal calibrate` runs it (calibrate_131.yaml: the resonator's
// f_r, ζ_r, the load and the loss factor free, 4 parameters), its Jacobians in one pass of Jet4
// (narrow:1, as shipped) or of Jet 8 (narrow:0, the before). The results are the same bit for bit.
//   ./build/bench/bench_calibrate --benchmark_filter=NarrowJetJob --benchmark_repetitions=5
void BM_NarrowJetJob(benchmark::State& state) {
  const bool narrow = state.range(0) != 0;
  CalibrationJob job;
  if (!RunShippedJob(state, "calibrate_131.yaml",
                     [&](CalibrationConfig& c) { c.solve.narrow_jet = narrow; }, &job)) {
    return;
  }
  state.counters["free"] = static_cast<double>(job.free.size());
  state.counters["model_jacobians"] = static_cast<double>(job.timing.model_jacobians);
  for (const auto& [name, s] : job.timing.stage_wall_s) state.counters[name + "_s"] = s;
  state.counters["cost"] = job.result.cost_final;
}
BENCHMARK(BM_NarrowJetJob)->ArgName("narrow")->Arg(1)->Arg(0)->Iterations(1)->Unit(benchmark::kSecond);

// The joint 130-133 fit of the resonator (calibrate_130_133.yaml, as `bearingcal calibrate` runs
// it), narrow:1 as shipped (the Jet that carries its free parameters in one pass), narrow:0 Jet 8.
//   ./build/bench/bench_calibrate --benchmark_filter=JointJob --benchmark_repetitions=5
void BM_JointJob(benchmark::State& state) {
  const bool narrow = state.range(0) != 0;
  CalibrationJob job;
  if (!RunShippedJob(state, "calibrate_130_133.yaml",
                     [&](CalibrationConfig& c) { c.solve.narrow_jet = narrow; }, &job)) {
    return;
  }
  state.counters["records"] = static_cast<double>(job.records.size());
  state.counters["free"] = static_cast<double>(job.free.size());
  state.counters["model_jacobians"] = static_cast<double>(job.timing.model_jacobians);
  for (const auto& [name, s] : job.timing.stage_wall_s) state.counters[name + "_s"] = s;
  state.counters["cost"] = job.result.cost_final;
}
BENCHMARK(BM_JointJob)->ArgName("narrow")->Arg(1)->Arg(0)->Iterations(1)->Unit(benchmark::kSecond);

// `bearingcal batch` of 8 single-record calibrations (calibrate_131.yaml on 130-133, each twice),
// the process a user runs, into a fresh folder each time: jobs:1 and jobs:2 with each item on its
// config's 2 threads (threads:0, as shipped), and jobs:2 with each item on 1 thread (threads:1,
// the cores shared out among the jobs).
//   ./build/bench/bench_calibrate --benchmark_filter=Batch8 --benchmark_repetitions=5
void BM_Batch8(benchmark::State& state) {
  const int jobs = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const char* env = std::getenv("BEARINGCAL_DATA_DIR");
  const std::string data = env != nullptr && *env != '\0'
                               ? std::string(env)
                               : std::string(BEARINGCAL_SOURCE_DIR) + "/../shared/data/cwru";
  const std::string dir = "/tmp/bearingcal_bench_batch8_" + std::to_string(getpid());
  const std::string manifest = dir + "/manifest.yaml";
  std::string yaml = "defaults:\n  kind: calibrate\n  config: " +
                     std::string(BEARINGCAL_SOURCE_DIR) +
                     "/configs/calibrations/calibrate_131.yaml\nitems:\n";
  for (int copy = 0; copy < 2; ++copy) {
    for (int record = 130; record <= 133; ++record) {
      yaml += "  - {name: c" + std::to_string(record) + "-" + std::to_string(copy) +
              ", record: \"" + data + "/" + std::to_string(record) + ".mat\"}\n";
    }
  }
  if (std::system(("rm -rf '" + dir + "' && mkdir -p '" + dir + "'").c_str()) != 0) {
    state.SkipWithError("cannot make the batch folder");
    return;
  }
  std::FILE* f = std::fopen(manifest.c_str(), "w");
  if (f == nullptr || std::fputs(yaml.c_str(), f) < 0 || std::fclose(f) != 0) {
    state.SkipWithError("cannot write the manifest");
    return;
  }
  const std::string run = std::string(BEARINGCAL_EXE) + " batch --manifest='" + manifest +
                          "' --out_dir='" + dir + "/out' --quiet --jobs=" + std::to_string(jobs) +
                          " --threads=" + std::to_string(threads) + " > '" + dir +
                          "/batch.log' 2>&1";
  for (auto _ : state) {
    state.PauseTiming();
    if (std::system(("rm -rf '" + dir + "/out'").c_str()) != 0) {
      state.SkipWithError("cannot clear the batch's out folder");
      return;
    }
    state.ResumeTiming();
    // Exit 6: some items did not end ok; calibrate_131.yaml's 10 iterations end not converged
    // (exit 5), which is a result. Any item that failed outright is an error.
    const int rc = std::system(run.c_str());
    const int code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    if (code != 0 && code != 6) {
      state.SkipWithError(("the batch failed; see " + dir + "/batch.log").c_str());
      return;
    }
    std::ifstream summary(dir + "/out/summary.csv");
    std::string line;
    int failed = 0, rows = 0;
    while (std::getline(summary, line)) {
      if (line.rfind("c13", 0) != 0) continue;
      ++rows;
      failed += line.find(",failed,") != std::string::npos;
    }
    if (rows != 8 || failed > 0) {
      state.SkipWithError(("items failed; see " + dir + "/out/summary.csv").c_str());
      return;
    }
  }
  state.counters["items"] = 8;  // calibrate_131.yaml ends not converged (its 10 iterations)
  std::system(("rm -rf '" + dir + "'").c_str());
}
BENCHMARK(BM_Batch8)
    ->ArgNames({"jobs", "threads"})
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({2, 1})
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);

}  // namespace
}  // namespace bearingcal

BENCHMARK_MAIN();
