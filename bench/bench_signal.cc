// Envelope-analysis benchmarks on a 10 s, 12 kHz record (and on other lengths, to show how the
// cost grows): squared envelope spectrum of a given band, Protrugram and fast kurtogram band
// selection, and the whole diagnosis of a real CWRU record (read + band + SES + verdict).
//
//   ./build/bench/bench_signal --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// The kernels reuse their workspaces (docs/architecture.md, "Workspaces"), so BM_FastKurtogram and
// BM_SquaredEnvelopeSpectrum take the same time under glibc's default allocator as under a large
// mmap threshold: scripts/bench_allocator.sh runs this binary both ways and prints the ratio.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "workflows/diagnosis.h"
#include "data/recording.h"
#include "signal/band_selection.h"
#include "signal/envelope.h"

namespace bearingcal {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kFs = 12000.0;

// Impulses at 107 Hz ringing a 3.3 kHz, 5 % resonance, a 60 Hz line and white noise.
std::vector<double> SyntheticRecord(double seconds) {
  const size_t n = static_cast<size_t>(seconds * kFs);
  std::vector<double> x(n, 0.0);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.3);
  const double wn = 2.0 * kPi * 3300.0, zeta = 0.05;
  for (double t0 = 0.001; t0 < seconds; t0 += 1.0 / 107.0) {
    const size_t i0 = static_cast<size_t>(t0 * kFs);
    for (size_t i = i0; i < std::min(n, i0 + 240); ++i) {
      const double t = (i - i0) / kFs;
      x[i] += std::exp(-zeta * wn * t) * std::sin(wn * t);
    }
  }
  for (size_t i = 0; i < n; ++i) x[i] += 2.0 * std::sin(2.0 * kPi * 60.0 * i / kFs) + noise(rng);
  return x;
}

void BM_SquaredEnvelopeSpectrum(benchmark::State& state) {
  const std::vector<double> x = SyntheticRecord(static_cast<double>(state.range(0)));
  EnvelopeOptions options;
  options.band_lo_hz = 2000.0;
  options.band_hi_hz = 4500.0;
  options.max_frequency_hz = 1000.0;
  EnvelopeSpectrum<double> out;
  std::string error;
  for (auto _ : state) {
    if (!ComputeEnvelopeSpectrum(x, kFs, options, &out, &error)) state.SkipWithError(error.c_str());
    benchmark::DoNotOptimize(out.amplitude.data());
  }
  state.counters["record_s"] = static_cast<double>(state.range(0));
}
BENCHMARK(BM_SquaredEnvelopeSpectrum)->Arg(1)->Arg(10)->Arg(60)->Unit(benchmark::kMillisecond);

void BM_Protrugram(benchmark::State& state) {
  const std::vector<double> x = SyntheticRecord(static_cast<double>(state.range(0)));
  ProtrugramOptions options;
  options.envelope_max_hz = 1000.0;
  BandSelection out;
  std::string error;
  for (auto _ : state) {
    if (!SelectBandProtrugram(x, kFs, options, &out, &error)) state.SkipWithError(error.c_str());
    benchmark::DoNotOptimize(out.lo_hz);
  }
  state.counters["record_s"] = static_cast<double>(state.range(0));
}
BENCHMARK(BM_Protrugram)->Arg(1)->Arg(10)->Arg(60)->Unit(benchmark::kMillisecond);

void BM_FastKurtogram(benchmark::State& state) {
  const std::vector<double> x = SyntheticRecord(static_cast<double>(state.range(0)));
  BandSelection out;
  std::string error;
  for (auto _ : state) {
    if (!SelectBandKurtogram(x, kFs, KurtogramOptions(), &out, &error)) {
      state.SkipWithError(error.c_str());
    }
    benchmark::DoNotOptimize(out.lo_hz);
  }
  state.counters["record_s"] = static_cast<double>(state.range(0));
  state.counters["levels"] = out.map.bandwidth_hz.size();
}
BENCHMARK(BM_FastKurtogram)->Arg(1)->Arg(10)->Arg(60)->Unit(benchmark::kMillisecond);

std::string DataDir() {
  const char* env = std::getenv("BEARINGCAL_DATA_DIR");
  return env != nullptr && *env != '\0' ? env : BEARINGCAL_DEFAULT_DATA_DIR;
}

// Read record 130 (10.2 s, 12 kHz) and diagnose it: what `bearingcal diagnose` does in-process.
void BM_DiagnoseCwru130(benchmark::State& state) {
  const std::string path = DataDir() + "/130.mat";
  std::string error;
  for (auto _ : state) {
    Recording rec;
    if (!ReadRecording(path, ReadOptions(), &rec, &error)) {
      state.SkipWithError(error.c_str());
      break;
    }
    DiagnoseResult result;
    if (!DiagnoseRecording(rec, Skf6205(), DiagnoseOptions(), &result, &error)) {
      state.SkipWithError(error.c_str());
      break;
    }
    benchmark::DoNotOptimize(result.diagnosis.confidence);
  }
}
BENCHMARK(BM_DiagnoseCwru130)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace bearingcal

BENCHMARK_MAIN();
