// Google Benchmark figures for the forward model (the performance goals):
//   one simulated second of the SKF 6205 with a 0.007 in outer-race defect at 1772 rpm, 12 kHz
//   output, default (converged) step, single thread — goal ≤ 20 ms wall per simulated second for
//   double, ≤ 10× that for Jet; steps per second; and the split of a step into
//   contact forces (BearingDynamics::Derivatives), kinematics frames, the RK4 step and decimation.
//
// The setup is configs/runs/cwru_131_outer_007.yaml with configs/rigs/sawalhi_3k3.yaml, built in
// code (the model library does not read YAML). The whole-simulation benchmarks run
// Simulate(duration_s = 1) with the default 0.1 s transient, which is integrated and dropped, plus
// PrepareModel and the step choice; "ms_per_simulated_s" is the wall time of all of that per output
// second, "ms_per_integrated_s" per second actually integrated (transient and filter tail included).
//
// Run (Release build):
//   ./build/bench/bench_model --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "model/scalar.h"
#include "model/bearing.h"
#include "model/contact.h"
#include "model/decimator.h"
#include "model/defect.h"
#include "model/dynamics.h"
#include "model/integrators.h"
#include "model/simulator.h"

namespace bearingcal {
namespace {

constexpr double kPi = 3.14159265358979323846;

// configs/runs/cwru_131_outer_007.yaml.
ModelSetup Cwru131Setup() {
  ModelSetup setup;
  setup.geometry = Skf6205();
  setup.shaft_rpm = 1772.0;
  setup.lubricant = Lubricant();  // η₀ = 0.05 Pa·s, α_p = 2.2e-8 m²/N
  setup.film_model = FilmModel::kReferenceLoad;
  setup.film_formula = FilmFormula::kMinimum;
  setup.entrainment_speed_m_s = 3.0;
  setup.defect.location = DefectLocation::kOuterRace;
  setup.defect.profile = DefectProfile::kSineEntryFlatExit;
  setup.defect.length_m = 0.007 * kInchToMeter;
  setup.defect.depth_m = 0.011 * kInchToMeter;
  setup.defect.angle_rad = 1.5 * kPi;  // 270°
  setup.defect.entry_fraction = 0.2;
  setup.load_mode = LoadMode::kBearingLoad;
  setup.gravity = true;
  setup.slip_jitter_rad = 0.01;
  setup.seed = 1;
  setup.sensor = SensorOutput::kResonatorAcceleration;
  return setup;
}

// The rig of configs/rigs/sawalhi_3k3.yaml (resonator re-tuned to 3.3 kHz, ζ = 0.05), or with
// resonator_15k the published 15 kHz resonator of sawalhi_15k.yaml (the ModelParameters defaults).
ModelParameters<double> Cwru131Parameters(const ModelSetup& setup, bool resonator_15k = false) {
  ModelParameters<double> p;
  p.resonator_mass_kg = 1.0;
  if (resonator_15k) {
    p.resonator_stiffness_n_per_m = 8.8826e9;
    p.resonator_damping_n_s_per_m = 9424.8;
  } else {
    const double k_r = std::pow(2.0 * kPi * 3300.0, 2) * p.resonator_mass_kg;
    p.resonator_stiffness_n_per_m = k_r;
    p.resonator_damping_n_s_per_m = 2.0 * 0.05 * std::sqrt(k_r * p.resonator_mass_kg);
  }
  p.contact_stiffness_n_per_m1_5 = ComputeContactStiffness(setup.geometry).combined_n_per_m1_5;
  p.radial_clearance_m = 5e-6;
  p.contact_loss_factor = 0.05;
  p.friction_coefficient = 0.01;
  p.defect_depth_m = ComputeDefectGeometry(setup.defect, setup.geometry).effective_depth_m;
  p.radial_load_n = 500.0;
  return p;
}

// The parameters as Jets with 8 derivative directions seeded on 8 different parameters (the kind of
// set a calibration differentiates).
ModelParameters<Jet> SeededJetParameters(const ModelParameters<double>& values) {
  ModelParameters<Jet> p = values.Cast<Jet>();
  Jet* seeded[8] = {&p.shaft_stiffness_n_per_m,     &p.pedestal_stiffness_n_per_m,
                     &p.resonator_stiffness_n_per_m, &p.resonator_damping_n_s_per_m,
                     &p.contact_stiffness_n_per_m1_5, &p.radial_clearance_m,
                     &p.contact_loss_factor,         &p.defect_depth_m};
  for (int i = 0; i < 8; ++i) seeded[i]->v[i] = 1.0;
  return p;
}

// ---------------------------------------------------------------------------------------------
// Whole simulations.

template <typename T>
void RunSimulation(benchmark::State& state, const ModelSetup& setup,
                   const ModelParameters<T>& params, const SimulationOptions& options) {
  SimulationResult<T> result;
  std::string error;
  double wall_s = 0.0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const bool ok = Simulate(setup, params, options, &result, &error);
    benchmark::DoNotOptimize(result.acceleration.data());
    benchmark::ClobberMemory();
    wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!ok) {
      state.SkipWithError(error.c_str());
      return;
    }
  }
  const double iterations = static_cast<double>(state.iterations());
  const double t_out = 1.0 / options.output_fs_hz;
  const double transient = std::ceil(options.transient_s / t_out - 1e-9) * t_out;
  // Integrated span, as Simulate lays it out: transient, output, and the anti-alias filter's
  // half length beyond the last output sample.
  const int mc = result.step.coarse_steps_per_sample;
  const long transient_samples = std::lround(transient / t_out);
  const long samples = std::lround(options.duration_s * options.output_fs_hz);
  const long delay = static_cast<long>(DesignAntiAliasFilter(mc, options.antialias_passband_fraction,
                                                             options.antialias_attenuation_db)
                                           .size() /
                                       2);
  const long last_index = transient_samples * mc + (samples - 1) * mc + delay;
  const double integrated = options.integrator == IntegratorKind::kRk4
                                ? (last_index / mc + 1) * t_out
                                : last_index * (t_out / mc);
  auto& c = state.counters;
  c["simulated_s"] = options.duration_s;
  c["integrated_s"] = integrated;
  c["transient_s"] = transient;
  c["integration_steps"] = static_cast<double>(result.integration_steps);
  c["rhs_evaluations"] = static_cast<double>(result.rhs_evaluations);
  c["steps_per_s"] = static_cast<double>(result.integration_steps) * iterations / wall_s;
  c["ms_per_simulated_s"] = 1e3 * wall_s / (iterations * options.duration_s);
  c["ms_per_integrated_s"] = 1e3 * wall_s / (iterations * integrated);
  c["fine_period_fraction"] = result.step.fine_period_fraction;
  c["fine_steps_per_sample"] = result.step.steps_per_sample;
  c["coarse_steps_per_sample"] = mc;
  c["fine_step_us"] = result.step.step_s * 1e6;
  c["samples"] = static_cast<double>(result.acceleration.size());
}

void BM_SimulateDouble(benchmark::State& state) {
  const ModelSetup setup = Cwru131Setup();
  const ModelParameters<double> params = Cwru131Parameters(setup);
  SimulationOptions options;  // 12 kHz, 1 s, 0.1 s transient, chosen step, dual rate, RK4
  RunSimulation(state, setup, params, options);
}
BENCHMARK(BM_SimulateDouble)->Unit(benchmark::kMillisecond)->UseRealTime();

// The fine step throughout (no dual rate), for comparison.
void BM_SimulateDoubleUniform(benchmark::State& state) {
  const ModelSetup setup = Cwru131Setup();
  const ModelParameters<double> params = Cwru131Parameters(setup);
  SimulationOptions options;
  options.dual_rate = false;
  RunSimulation(state, setup, params, options);
}
BENCHMARK(BM_SimulateDoubleUniform)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SimulateJet8(benchmark::State& state) {
  const ModelSetup setup = Cwru131Setup();
  const ModelParameters<Jet> params = SeededJetParameters(Cwru131Parameters(setup));
  SimulationOptions options;
  RunSimulation(state, setup, params, options);
}
BENCHMARK(BM_SimulateJet8)->Unit(benchmark::kMillisecond)->UseRealTime();

// Adaptive Dormand–Prince 5(4) with breakpoints at the defect edges (double only).
void BM_SimulateDormandPrince(benchmark::State& state) {
  const ModelSetup setup = Cwru131Setup();
  const ModelParameters<double> params = Cwru131Parameters(setup);
  SimulationOptions options;
  options.integrator = IntegratorKind::kDormandPrince;
  RunSimulation(state, setup, params, options);
}
BENCHMARK(BM_SimulateDormandPrince)->Unit(benchmark::kMillisecond)->UseRealTime();

// 48 kHz output with the published 15 kHz resonator (same bearing, speed and defect).
void BM_SimulateDouble48k(benchmark::State& state) {
  const ModelSetup setup = Cwru131Setup();
  const ModelParameters<double> params = Cwru131Parameters(setup, /*resonator_15k=*/true);
  SimulationOptions options;
  options.output_fs_hz = 48000.0;
  RunSimulation(state, setup, params, options);
}
BENCHMARK(BM_SimulateDouble48k)->Unit(benchmark::kMillisecond)->UseRealTime();

// ---------------------------------------------------------------------------------------------
// The parts of a step.

// A prepared model of the 12 kHz case, its step choice and kinematics.
template <typename T>
struct PreparedCase {
  ModelSetup setup;
  ModelParameters<T> params;
  PreparedModel<T> prepared;
  StepChoice step;
  std::unique_ptr<BallKinematics> kin;
  double cage_period_s = 0.0;
  double horizon_s = 0.0;
  bool ok = false;
  std::string error;

  PreparedCase() {
    setup = Cwru131Setup();
    const ModelParameters<double> values = Cwru131Parameters(setup);
    if constexpr (std::is_same<T, double>::value) {
      params = values;
    } else {
      params = SeededJetParameters(values);
    }
    PreparedModel<double> prepared_v;
    if (!PrepareModel(setup, values, 0.0, &prepared_v, &error)) return;
    if (!ChooseStep(setup, values, prepared_v, SimulationOptions(), &step, &error)) return;
    if (!PrepareModel(setup, params, 0.0, &prepared, &error)) return;
    horizon_s = 2.0;
    kin = std::make_unique<BallKinematics>(setup, horizon_s);
    cage_period_s = 2.0 * kPi / kin->cage_rad_s();
    ok = true;
  }
};

template <typename T>
const PreparedCase<T>& Case() {
  static const PreparedCase<T> instance;
  return instance;
}

// One simulated second of the 12 kHz case by Simulate's RK4 loop (dual rate: the fine step in the
// output periods next to a defect edge; decimation of ÿ_b), with the kernels of today
// (reference:0, BallKinematics::Evaluate, BearingDynamics::Derivatives, FirDecimator) or the ones
// they replaced (reference:1, EvaluateReference, DerivativesReference and ReferenceDecimator, the
// decimator as it was), side by side in one run:
// the before/after for the step. The loop is Simulate's, written out here so that both
// kernels run in it; BM_SimulateDouble times Simulate itself. "max_rel_diff" is the largest
// |a − b| / max|b| between the two kernels' signals.
// FirDecimator<double>::Push as it was before issue 13 (a division per sample for the ring slot,
// one chain of additions), for the reference kernel.
class ReferenceDecimator {
 public:
  ReferenceDecimator(std::vector<double> taps, int factor, long first_center)
      : taps_(std::move(taps)), ring_(2 * taps_.size(), 0.0), factor_(factor),
        next_center_(first_center) {}
  bool Push(double x) {
    ++index_;
    const size_t n = taps_.size();
    const size_t w = static_cast<size_t>(index_ % static_cast<long>(n));
    ring_[w] = x;
    ring_[w + n] = x;
    if (index_ != next_center_ + static_cast<long>(n / 2)) return false;
    const double* window = ring_.data() + w + 1;
    double acc = 0.0;
    for (size_t i = 0; i < n; ++i) acc += taps_[i] * window[i];
    output_ = acc;
    next_center_ += factor_;
    return true;
  }
  double output() const { return output_; }
  int delay() const { return static_cast<int>(taps_.size() / 2); }

 private:
  std::vector<double> taps_;
  std::vector<double> ring_;
  int factor_;
  long next_center_;
  long index_ = -1;
  double output_ = 0.0;
};

struct KernelRun {
  std::vector<double> signal;
  long steps = 0;
};

template <bool kReference>
bool RunKernelSecond(const PreparedCase<double>& pc, KernelRun* run) {
  const SimulationOptions options;
  const int mc = pc.step.coarse_steps_per_sample;
  const int mf = pc.step.steps_per_sample;
  const int stride = mf / mc;
  const double t_out = 1.0 / options.output_fs_hz;
  const long transient_samples = static_cast<long>(std::ceil(options.transient_s / t_out - 1e-9));
  const long samples = std::lround(options.duration_s * options.output_fs_hz);
  std::conditional_t<kReference, ReferenceDecimator, FirDecimator<double>> decimator(
      DesignAntiAliasFilter(mc, options.antialias_passband_fraction,
                            options.antialias_attenuation_db),
      mc, transient_samples * mc);
  const long last_index = transient_samples * mc + (samples - 1) * mc + decimator.delay();
  const long periods = last_index / mc + 1;
  BallKinematics kin(pc.setup, (periods + 1) * t_out);
  std::vector<char> fine(periods, stride > 1 ? 0 : 1);
  for (double b : kin.DefectBreakpoints(0.0, (periods + 1) * t_out)) {
    const long k = static_cast<long>(std::floor(b / t_out));
    for (long q = k - 1; q <= k + 1; ++q) {
      if (q >= 0 && q < periods) fine[q] = 1;
    }
  }
  BearingDynamics<double> dyn(pc.setup, pc.params, pc.prepared.derived);
  KinematicFrame frames[3];
  KinematicFrame* frame_a = &frames[0];
  KinematicFrame* frame_mid = &frames[1];
  KinematicFrame* frame_b = &frames[2];
  const auto evaluate = [&](double tt, KinematicFrame* fr) {
    if constexpr (kReference) {
      kin.EvaluateReference(tt, fr);
    } else {
      kin.Evaluate(tt, fr);
    }
  };
  evaluate(0.0, frame_a);
  double t = 0.0, h = t_out / mc;
  auto system = [&](double tt, const StateVector<double>& xs, StateVector<double>* d) {
    const double rel = tt - t;
    const KinematicFrame* fr = rel < 0.25 * h ? frame_a : (rel < 0.75 * h ? frame_mid : frame_b);
    if constexpr (kReference) {
      dyn.DerivativesReference(*fr, xs, d);
    } else {
      dyn.Derivatives(*fr, xs, d);
    }
  };
  StateVector<double> x = pc.prepared.initial_state;
  StateVector<double> k1;
  run->signal.clear();
  run->signal.reserve(samples);
  run->steps = 0;
  for (long k = 0; k < periods; ++k) {
    const int n_steps = fine[k] ? mf : mc;
    const int push_every = fine[k] ? stride : 1;
    h = t_out / n_steps;
    for (int s = 0; s < n_steps; ++s) {
      t = k * t_out + s * h;
      evaluate(t + 0.5 * h, frame_mid);
      evaluate(t + h, frame_b);
      Rk4Step(system, t, h, &x, &k1);
      ++run->steps;
      if (s % push_every == 0 && decimator.Push(dyn.SensorAcceleration(k1))) {
        run->signal.push_back(decimator.output());
      }
      std::swap(frame_a, frame_b);
    }
  }
  return std::isfinite(x.sum());
}

void BM_SimulateKernel(benchmark::State& state) {
  const PreparedCase<double>& pc = Case<double>();
  if (!pc.ok) {
    state.SkipWithError(pc.error.c_str());
    return;
  }
  const bool reference = state.range(0) == 1;
  KernelRun run, other;
  for (auto _ : state) {
    const bool ok = reference ? RunKernelSecond<true>(pc, &run) : RunKernelSecond<false>(pc, &run);
    benchmark::DoNotOptimize(run.signal.data());
    benchmark::ClobberMemory();
    if (!ok) {
      state.SkipWithError("the kernel run diverged");
      return;
    }
  }
  if (reference) {
    RunKernelSecond<false>(pc, &other);
  } else {
    RunKernelSecond<true>(pc, &other);
  }
  double diff = 0.0, scale = 0.0;
  for (size_t i = 0; i < run.signal.size() && i < other.signal.size(); ++i) {
    diff = std::max(diff, std::fabs(run.signal[i] - other.signal[i]));
    scale = std::max(scale, std::fabs(other.signal[i]));
  }
  state.counters["integration_steps"] = static_cast<double>(run.steps);
  state.counters["samples"] = static_cast<double>(run.signal.size());
  state.counters["max_rel_diff"] = scale > 0.0 ? diff / scale : 0.0;
}
BENCHMARK(BM_SimulateKernel)->Arg(0)->Arg(1)->ArgName("reference")->Unit(benchmark::kMillisecond)
    ->UseRealTime();


// The per-run setup Simulate does before integrating: PrepareModel (static equilibrium, film) for
// T, and for Jets once more on the values, then ChooseStep (linearisation and its eigenvalues).
template <typename T>
void PrepareBenchmark(benchmark::State& state) {
  const ModelSetup setup = Cwru131Setup();
  const ModelParameters<double> values = Cwru131Parameters(setup);
  ModelParameters<T> params;
  if constexpr (std::is_same<T, double>::value) {
    params = values;
  } else {
    params = SeededJetParameters(values);
  }
  const SimulationOptions options;
  std::string error;
  for (auto _ : state) {
    PreparedModel<T> prepared;
    bool ok = PrepareModel(setup, params, 0.0, &prepared, &error);
    PreparedModel<double> prepared_v;
    if constexpr (!std::is_same<T, double>::value) {
      ok = ok && PrepareModel(setup, values, 0.0, &prepared_v, &error);
    } else {
      prepared_v = prepared;
    }
    StepChoice step;
    ok = ok && ChooseStep(setup, values, prepared_v, options, &step, &error);
    benchmark::DoNotOptimize(&prepared);
    benchmark::DoNotOptimize(&step);
    benchmark::ClobberMemory();
    if (!ok) {
      state.SkipWithError(error.c_str());
      return;
    }
  }
}

void BM_PrepareAndChooseStep(benchmark::State& state) { PrepareBenchmark<double>(state); }
BENCHMARK(BM_PrepareAndChooseStep)->Unit(benchmark::kMicrosecond);

void BM_PrepareAndChooseStepJet8(benchmark::State& state) { PrepareBenchmark<Jet>(state); }
BENCHMARK(BM_PrepareAndChooseStepJet8)->Unit(benchmark::kMicrosecond);

// Frames sampled uniformly along one cage revolution.
std::vector<KinematicFrame> CageRevolutionFrames(const PreparedCase<double>& pc, int n) {
  std::vector<KinematicFrame> frames(n);
  for (int i = 0; i < n; ++i) pc.kin->Evaluate(pc.cage_period_s * i / n, &frames[i]);
  return frames;
}

constexpr int kFrames = 1024;  // power of two

template <typename T>
void ContactForcesBenchmark(benchmark::State& state) {
  const PreparedCase<T>& pc = Case<T>();
  if (!pc.ok) {
    state.SkipWithError(pc.error.c_str());
    return;
  }
  const std::vector<KinematicFrame> frames = CageRevolutionFrames(Case<double>(), kFrames);
  BearingDynamics<T> dyn(pc.setup, pc.params, pc.prepared.derived);
  const StateVector<T> x = pc.prepared.initial_state;
  StateVector<T> dxdt;
  int i = 0;
  for (auto _ : state) {
    dyn.Derivatives(frames[i], x, &dxdt);
    benchmark::DoNotOptimize(dxdt.data());
    benchmark::ClobberMemory();
    i = (i + 1) & (kFrames - 1);
  }
  state.counters["loaded_balls_at_eq"] = pc.prepared.loaded_balls;
}

// BearingDynamics<double>::Derivatives at the static equilibrium, frames along a cage revolution.
void BM_ContactForces(benchmark::State& state) { ContactForcesBenchmark<double>(state); }
BENCHMARK(BM_ContactForces)->Unit(benchmark::kNanosecond);

void BM_ContactForcesJet8(benchmark::State& state) { ContactForcesBenchmark<Jet>(state); }
BENCHMARK(BM_ContactForcesJet8)->Unit(benchmark::kNanosecond);

// BallKinematics::Evaluate at times along a cage revolution (9 balls, defect drop, jitter table);
// reference:1 the direct per-ball formula it replaced (EvaluateReference), in the same run.
void BM_KinematicsFrame(benchmark::State& state) {
  const bool reference = state.range(0) == 1;
  const PreparedCase<double>& pc = Case<double>();
  if (!pc.ok) {
    state.SkipWithError(pc.error.c_str());
    return;
  }
  std::vector<double> times(kFrames);
  for (int k = 0; k < kFrames; ++k) times[k] = pc.cage_period_s * k / kFrames;
  KinematicFrame frame;
  int i = 0;
  for (auto _ : state) {
    if (reference) {
      pc.kin->EvaluateReference(times[i], &frame);
    } else {
      pc.kin->Evaluate(times[i], &frame);
    }
    benchmark::DoNotOptimize(&frame);
    benchmark::ClobberMemory();
    i = (i + 1) & (kFrames - 1);
  }
}
BENCHMARK(BM_KinematicsFrame)->Arg(0)->Arg(1)->ArgName("reference")->Unit(benchmark::kNanosecond);

// One RK4 step as Simulate takes it: two kinematics frames (mid, end; the start frame is the
// previous end), four Derivatives and the RK4 arithmetic. Arg 0: the coarse step, 1: the fine one.
template <typename T>
void Rk4StepBenchmark(benchmark::State& state) {
  const PreparedCase<T>& pc = Case<T>();
  if (!pc.ok) {
    state.SkipWithError(pc.error.c_str());
    return;
  }
  const double h = state.range(0) == 0 ? pc.step.coarse_step_s : pc.step.step_s;
  BearingDynamics<T> dyn(pc.setup, pc.params, pc.prepared.derived);
  KinematicFrame frames[3];
  KinematicFrame* frame_a = &frames[0];
  KinematicFrame* frame_mid = &frames[1];
  KinematicFrame* frame_b = &frames[2];
  double t = 0.0;
  pc.kin->Evaluate(t, frame_a);
  auto system = [&](double tt, const StateVector<T>& xs, StateVector<T>* d) {
    const double rel = tt - t;
    const KinematicFrame* fr = rel < 0.25 * h ? frame_a : (rel < 0.75 * h ? frame_mid : frame_b);
    dyn.Derivatives(*fr, xs, d);
  };
  StateVector<T> x = pc.prepared.initial_state;
  StateVector<T> k1;
  const double t_reset = pc.horizon_s - 10.0 * h;
  for (auto _ : state) {
    pc.kin->Evaluate(t + 0.5 * h, frame_mid);
    pc.kin->Evaluate(t + h, frame_b);
    Rk4Step(system, t, h, &x, &k1);
    benchmark::DoNotOptimize(x.data());
    benchmark::DoNotOptimize(k1.data());
    benchmark::ClobberMemory();
    std::swap(frame_a, frame_b);
    t += h;
    if (t > t_reset) {  // start over within the kinematics horizon
      state.PauseTiming();
      t = 0.0;
      x = pc.prepared.initial_state;
      pc.kin->Evaluate(t, frame_a);
      state.ResumeTiming();
    }
  }
  state.counters["step_us"] = h * 1e6;
}

void BM_Rk4Step(benchmark::State& state) { Rk4StepBenchmark<double>(state); }
BENCHMARK(BM_Rk4Step)->Arg(0)->Arg(1)->ArgName("fine")->Unit(benchmark::kNanosecond);

void BM_Rk4StepJet8(benchmark::State& state) { Rk4StepBenchmark<Jet>(state); }
BENCHMARK(BM_Rk4StepJet8)->Arg(0)->ArgName("fine")->Unit(benchmark::kNanosecond);

// FirDecimator::Push per fine-grid sample, with DesignAntiAliasFilter(factor, 0.8, 70).
template <typename T>
void DecimatorBenchmark(benchmark::State& state) {
  const int factor = static_cast<int>(state.range(0));
  const std::vector<double> taps = DesignAntiAliasFilter(factor, 0.8, 70.0);
  FirDecimator<T> decimator(taps, factor);
  constexpr int kSamples = 4096;  // power of two
  std::vector<T> input(kSamples);
  for (int n = 0; n < kSamples; ++n) {
    input[n] = T(std::sin(0.05 * n) + 0.3 * std::sin(1.3 * n));
    if constexpr (!std::is_same<T, double>::value) input[n].v.setConstant(0.1 * (n % 7));
  }
  int i = 0;
  for (auto _ : state) {
    if (decimator.Push(input[i])) benchmark::DoNotOptimize(decimator.output());
    benchmark::ClobberMemory();
    i = (i + 1) & (kSamples - 1);
  }
  state.counters["taps"] = static_cast<double>(taps.size());
}

void BM_DecimatorPush(benchmark::State& state) { DecimatorBenchmark<double>(state); }
BENCHMARK(BM_DecimatorPush)->Arg(4)->Arg(20)->ArgName("factor")->Unit(benchmark::kNanosecond);

void BM_DecimatorPushJet8(benchmark::State& state) { DecimatorBenchmark<Jet>(state); }
BENCHMARK(BM_DecimatorPushJet8)->Arg(4)->Arg(20)->ArgName("factor")->Unit(benchmark::kNanosecond);

}  // namespace
}  // namespace bearingcal

BENCHMARK_MAIN();
