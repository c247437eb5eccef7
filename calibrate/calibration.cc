// The Ceres problem, multi-start and covariance (calibrate/calibration.h).
#include "calibrate/calibration.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <mutex>
#include <set>
#include <numeric>
#include <random>
#include <sstream>

#include "base/error.h"
#include "glog/logging.h"
#include "calibrate/features.h"
#include "calibrate/parallel.h"
#include "ceres/ceres.h"
#include "model/scalar.h"
#include "model/bearing.h"

namespace bearingcal {
namespace {


// The model's fault fundamental of `family` at the setup's speed and mean cage slip.
double ModelFaultHz(const ModelSetup& setup, const std::string& family) {
  const FaultFrequencies f = SlippedFaultFrequencies(setup);
  if (family == "bpfi") return f.bpfi_hz;
  if (family == "bsf2") return 2.0 * f.bsf_hz;
  return f.bpfo_hz;
}

// Failed evaluations of a calibration: how many, and the distinct messages (the first few in
// sort order, so that what is kept does not depend on which thread failed first).
class EvaluationLog {
 public:
  void Add(const std::string& message) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++failures_;
    messages_.insert(message);
    if (messages_.size() > kKept) messages_.erase(std::prev(messages_.end()));
  }
  int failures() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return failures_;
  }
  std::vector<std::string> messages() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return {messages_.begin(), messages_.end()};
  }

 private:
  static constexpr size_t kKept = 5;
  mutable std::mutex mutex_;
  int failures_ = 0;
  std::set<std::string> messages_;
};

// Residuals (and optionally the Jacobian w.r.t. the solver variables z) of one record.
class RecordEvaluator {
 public:
  RecordEvaluator(const CalibrationRecord& record, const std::vector<FreeParameter>& free,
                  const FeatureOptions& features,
                  std::function<bool(const std::vector<double>&)> inject_nan = nullptr,
                  std::shared_ptr<EvaluationLog> log = nullptr, bool replay_bearing = true,
                  bool narrow_jet = true)
      : record_(record), free_(free), features_(features), narrow_jet_(narrow_jet),
        fault_hz_(ModelFaultHz(record.setup, features.family)),
        inject_nan_(std::move(inject_nan)), log_(std::move(log)) {
    for (size_t i = 0; i < free.size(); ++i) {
      if (free[i].id == ParameterId::kPsdBackground) background_ = static_cast<int>(i);
    }
    // Realisations differ only where the model draws random numbers.
    const bool random = record.setup.cage_speed_sd != 0.0 || record.setup.slip_jitter_rad != 0.0;
    realisations_ = random ? std::max(1, features.realisations) : 1;
    if (replay_bearing) RecordBearingForces();
    const MeasuredFeatures& m = record.features;
    measured_ = m.line_db;
    measured_.insert(measured_.end(), m.shape_db.begin(), m.shape_db.end());
    measured_.insert(measured_.end(), m.psd_db.begin(), m.psd_db.end());
    sigma_ = m.line_sigma_db;
    sigma_.insert(sigma_.end(), m.shape_sigma_db.begin(), m.shape_sigma_db.end());
    sigma_.insert(sigma_.end(), m.psd_sigma_db.begin(), m.psd_sigma_db.end());
  }

  int num_residuals() const { return static_cast<int>(measured_.size()); }
  int num_parameters() const { return static_cast<int>(free_.size()); }

  // Simulated features at physical values (double).
  // The simulated segment (m/s², the sensor gain applied) at physical values.
  bool Segment(const double* values, std::vector<double>* acceleration, std::string* error,
               int realisation = 0) const {
    ModelParameters<double> p;
    double gain = 1.0;
    ApplyParameters(free_, values, record_.base, record_.contact_stiffness_base, &p, &gain);
    SimulationResult<double> sim;
    if (!Run(realisation, p, &sim, error)) return false;
    for (double& a : sim.acceleration) a *= gain;
    *acceleration = std::move(sim.acceleration);
    return true;
  }

  bool Features(const double* values, std::vector<double>* f, std::string* error) const {
    const double background = background_ >= 0 ? values[background_] : 0.0;
    f->clear();
    for (int r = 0; r < realisations_; ++r) {
      std::vector<double> x, fr;
      if (!Segment(values, &x, error, r)) return false;
      if (!SimulatedFeatures(x, record_.features, features_, fault_hz_, &fr, error, background)) {
        return false;
      }
      if (f->empty()) f->assign(fr.size(), 0.0);
      for (size_t i = 0; i < fr.size(); ++i) (*f)[i] += fr[i] / realisations_;
    }
    if (inject_nan_ && inject_nan_(std::vector<double>(values, values + free_.size()))) {
      for (double& v : *f) v = std::numeric_limits<double>::quiet_NaN();
    }
    for (double v : *f) {
      if (!std::isfinite(v)) return Fail(error, "a simulated feature is not finite");
    }
    return true;
  }

  // The simulated segment's SES at physical values (for reports).
  bool Ses(const double* values, std::vector<double>* amplitude, std::string* error) const {
    std::vector<double> x;
    if (!Segment(values, &x, error)) return false;
    EnvelopeSpectrum<double> ses;
    if (!ComputeEnvelopeSpectrum(x, record_.features.fs_hz, record_.features.envelope, &ses,
                                 error)) {
      return false;
    }
    *amplitude = std::move(ses.amplitude);
    return true;
  }
  double fault_hz() const { return fault_hz_; }

  // residuals = (measured − simulated)/σ; jacobian row-major (residuals × parameters) in z.
  // A failure is logged (if there is a log) with its message.
  bool Evaluate(const double* z, double* residuals, double* jacobian, std::string* error) const {
    CHECK(z != nullptr);
    CHECK(residuals != nullptr);
    std::string why;
    const bool ok = EvaluateUnlogged(z, residuals, jacobian, &why);
    if (!ok && log_) log_->Add(why);
    if (!ok && error != nullptr) *error = why;
    return ok;
  }

  bool EvaluateUnlogged(const double* z, double* residuals, double* jacobian,
                        std::string* error) const {
    const int n = num_parameters(), m = num_residuals();
    std::vector<double> values(n);
    for (int i = 0; i < n; ++i) values[i] = free_[i].FromSolver(z[i]);
    if (jacobian == nullptr) {
      std::vector<double> f;
      if (!Features(values.data(), &f, error)) return false;
      for (int r = 0; r < m; ++r) residuals[r] = (measured_[r] - f[r]) / sigma_[r];
      return true;
    }
    ++jacobians_computed_;
    // The narrowest Jet that carries every free parameter in one pass, else passes of Jet 8.
    if (narrow_jet_ && n <= kNarrowJetWidth) {
      return JacobianPasses<Jet4>(z, values, residuals, jacobian, error);
    }
    if (narrow_jet_ && n <= kMidJetWidth) {
      return JacobianPasses<Jet6>(z, values, residuals, jacobian, error);
    }
    return JacobianPasses<Jet>(z, values, residuals, jacobian, error);
  }

  // The residuals and the Jacobian in ⌈n / J::DIMENSION⌉ passes of J, each seeding the
  // derivative channels of the next J::DIMENSION free parameters.
  template <typename J>
  bool JacobianPasses(const double* z, const std::vector<double>& values, double* residuals,
                      double* jacobian, std::string* error) const {
    constexpr int W = J::DIMENSION;
    const int n = num_parameters(), m = num_residuals();
    for (int first = 0; first < n; first += W) {
      std::vector<J> jv(n);
      for (int i = 0; i < n; ++i) {
        jv[i] = J(values[i]);
        if (i >= first && i < first + W) {
          jv[i].v[i - first] = free_[i].Derivative(z[i]);
        }
      }
      ModelParameters<J> p;
      J gain;
      ApplyParameters(free_, jv.data(), record_.base, record_.contact_stiffness_base, &p, &gain);
      const J background = background_ >= 0 ? jv[background_] : J(0.0);
      std::vector<J> f;
      for (int rz = 0; rz < realisations_; ++rz) {
        SimulationResult<J> sim;
        if (!Run(rz, p, &sim, error)) return false;
        for (J& a : sim.acceleration) a *= gain;
        std::vector<J> fr;
        if (!SimulatedFeatures(sim.acceleration, record_.features, features_, fault_hz_, &fr,
                               error, background)) {
          return false;
        }
        if (f.empty()) f.assign(fr.size(), J(0.0));
        for (size_t i = 0; i < fr.size(); ++i) f[i] += fr[i] / double(realisations_);
      }
      if (inject_nan_ && inject_nan_(values)) {
        for (J& v : f) v = J(std::numeric_limits<double>::quiet_NaN());
      }
      for (int r = 0; r < m; ++r) {
        if (!ceres::isfinite(f[r])) return Fail(error, "a simulated feature is not finite");
        if (first == 0) residuals[r] = (measured_[r] - f[r].a) / sigma_[r];
        for (int i = first; i < std::min(n, first + W); ++i) {
          jacobian[r * n + i] = -f[r].v[i - first] / sigma_[r];
        }
      }
    }
    return true;
  }

  const std::vector<double>& sigma() const { return sigma_; }
  const std::vector<double>& measured() const { return measured_; }
  // Jacobians this record's model has computed (every thread, every solve).
  long jacobians_computed() const { return jacobians_computed_.load(); }

 private:
  const CalibrationRecord& record_;
  const std::vector<FreeParameter>& free_;
  const FeatureOptions& features_;
  bool narrow_jet_ = true;
  double fault_hz_;
  std::function<bool(const std::vector<double>&)> inject_nan_;
  std::shared_ptr<EvaluationLog> log_;
  std::vector<double> measured_, sigma_;
  int background_ = -1;  // index of psd_background among the free parameters, if free
  int realisations_ = 1;  // FeatureOptions::realisations where the model is random, else 1
  mutable std::atomic<long> jacobians_computed_{0};

  // Where only the transfer path (and the gain or the spectrum's background) is free, the bearing
  // is the same at every evaluation (the path is one-way: model/transfer_path.h): it is integrated
  // here, once per realisation in double, and each evaluation replays its force through the path
  // (ReplayPath) in its own scalar type. The signals are a full simulation's, to the bit in
  // double; in Jet the value parts differ from a Jet integration of the bearing by its rounding
  // (~1e-12 of the signal) and the derivatives are the path's exact ones (every other parameter
  // is constant, so the bearing's carry none).
  std::vector<SimulationResult<double>> bearing_;  // per realisation; empty: simulate in full

  static bool BearingIndependent(ParameterId id) {
    int mode, quantity;
    return PathModeParameter(id, &mode, &quantity) || id == ParameterId::kSensorGain ||
           id == ParameterId::kPsdBackground;
  }

  void RecordBearingForces() {
    if (record_.setup.sensor != SensorOutput::kTransferPath) return;
    for (const FreeParameter& f : free_) {
      if (!BearingIndependent(f.id)) return;
    }
    std::vector<double> values;
    for (const FreeParameter& f : free_) values.push_back(f.initial);
    ModelParameters<double> p;
    double gain = 1.0;
    ApplyParameters(free_, values.data(), record_.base, record_.contact_stiffness_base, &p, &gain);
    SimulationOptions o = record_.simulation;
    o.record_path_force = true;
    bearing_.resize(realisations_);
    for (int r = 0; r < realisations_; ++r) {
      std::string ignored;
      if (!Simulate(Realisation(r), p, o, &bearing_[r], &ignored)) {
        // Then every evaluation simulates in full and fails with its own message.
        bearing_.clear();
        return;
      }
      bearing_[r].acceleration = {};
    }
  }

  // The model's signal for realisation r: the path replayed on the recorded bearing, or a full
  // simulation.
  template <typename T>
  bool Run(int r, const ModelParameters<T>& p, SimulationResult<T>* sim,
           std::string* error) const {
    if (!bearing_.empty()) {
      return ReplayPath(bearing_[r], Realisation(r), p, record_.simulation, sim, error);
    }
    return Simulate(Realisation(r), p, record_.simulation, sim, error);
  }

  // The record's setup with realisation r's seed (r = 0: the config's).
  ModelSetup Realisation(int r) const {
    ModelSetup s = record_.setup;
    s.seed += static_cast<uint64_t>(r) * 0x9E3779B97F4A7C15ull;
    return s;
  }
};

// Analytic (autodiff) cost of one record, with a one-point memo of its last success.
// With bounds, Ceres' trust-region loop evaluates each accepted point three times: the projected
// line search's first trial (residuals and Jacobian at x + δ), the candidate's cost (residuals at
// the same point) and the accepted step's derivatives (both again). The memo answers the second
// and third from the first: a Jacobian is computed once per point. The model is deterministic in
// z, so the answers are the ones a new evaluation would give, to the bit. One Solve owns its
// RecordCost and Ceres evaluates a residual block on one thread at a time, so the memo needs no
// lock.
class RecordCost final : public ceres::CostFunction {
 public:
  explicit RecordCost(std::shared_ptr<const RecordEvaluator> e, bool memo = true)
      : e_(std::move(e)), memo_(memo) {
    set_num_residuals(e_->num_residuals());
    mutable_parameter_block_sizes()->push_back(e_->num_parameters());
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    if (!memo_) {
      std::string error;
      return e_->Evaluate(parameters[0], residuals,
                          jacobians != nullptr ? jacobians[0] : nullptr, &error);
    }
    const int n = e_->num_parameters(), m = e_->num_residuals();
    const double* z = parameters[0];
    double* jacobian = jacobians != nullptr ? jacobians[0] : nullptr;
    const bool same = memo_ok_ && std::equal(z, z + n, memo_z_.begin());
    if (same && (jacobian == nullptr || memo_has_jacobian_)) {
      std::copy(memo_residuals_.begin(), memo_residuals_.end(), residuals);
      if (jacobian != nullptr) std::copy(memo_jacobian_.begin(), memo_jacobian_.end(), jacobian);
      ++memo_hits_;
      return true;
    }
    std::string error;
    memo_ok_ = false;
    if (!e_->Evaluate(z, residuals, jacobian, &error)) return false;
    memo_z_.assign(z, z + n);
    memo_residuals_.assign(residuals, residuals + m);
    memo_has_jacobian_ = jacobian != nullptr;
    if (memo_has_jacobian_) memo_jacobian_.assign(jacobian, jacobian + static_cast<size_t>(m) * n);
    memo_ok_ = true;
    return true;
  }
  // Evaluations answered from the memo (for tests).
  int memo_hits() const { return memo_hits_; }

 private:
  std::shared_ptr<const RecordEvaluator> e_;
  bool memo_;
  mutable bool memo_ok_ = false, memo_has_jacobian_ = false;
  mutable std::vector<double> memo_z_, memo_residuals_, memo_jacobian_;
  mutable int memo_hits_ = 0;
};

// The priors of the free parameters that have one: residual k is (z_i − z_prior,i)/σ_z,i.
class PriorCost final : public ceres::CostFunction {
 public:
  explicit PriorCost(const std::vector<FreeParameter>& free) : n_(static_cast<int>(free.size())) {
    for (int i = 0; i < n_; ++i) {
      if (!free[i].has_prior) continue;
      CHECK_GT(free[i].prior_z_sd, 0.0) << free[i].name << ": a prior needs a positive spread";
      index_.push_back(i);
      center_.push_back(free[i].PriorZ());
      sd_.push_back(free[i].prior_z_sd);
    }
    set_num_residuals(static_cast<int>(index_.size()));
    mutable_parameter_block_sizes()->push_back(n_);
  }
  bool empty() const { return index_.empty(); }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* z = parameters[0];
    for (size_t k = 0; k < index_.size(); ++k) residuals[k] = (z[index_[k]] - center_[k]) / sd_[k];
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      std::fill(jacobians[0], jacobians[0] + index_.size() * n_, 0.0);
      for (size_t k = 0; k < index_.size(); ++k) jacobians[0][k * n_ + index_[k]] = 1.0 / sd_[k];
    }
    return true;
  }

 private:
  int n_;
  std::vector<int> index_;
  std::vector<double> center_, sd_;
};

// The residual functor for central differences.
struct RecordFunctor {
  std::shared_ptr<const RecordEvaluator> e;
  bool operator()(double const* const* parameters, double* residuals) const {
    std::string error;
    return e->Evaluate(parameters[0], residuals, nullptr, &error);
  }
};

struct Fit {
  std::vector<double> z;
  ceres::Solver::Summary summary;
};

class Problem {
 public:
  Problem(const std::vector<CalibrationRecord>& records, const std::vector<FreeParameter>& free,
          const FeatureOptions& features, const SolveOptions& options)
      : free_(free), options_(options) {
    for (const CalibrationRecord& r : records) {
      evaluators_.push_back(
          std::make_shared<RecordEvaluator>(r, free, features, options.inject_nan, log_,
                                            options.replay_bearing, options.narrow_jet));
    }
  }

  // Solves from z0 with at most `iterations` iterations on `threads` threads.
  // hold ≥ 0: that coordinate stays at z0[hold] (a profile-likelihood point).
  Fit Solve(const std::vector<double>& z0, int iterations, int threads, int hold = -1) const {
    Fit fit;
    fit.z = z0;
    ceres::Problem problem;
    const int n = static_cast<int>(free_.size());
    for (const auto& e : evaluators_) {
      ceres::CostFunction* cost;
      if (options_.autodiff) {
        cost = new RecordCost(e, options_.evaluation_memo);
      } else {
        ceres::NumericDiffOptions nd;
        nd.relative_step_size = 1e-4;
        auto* c = new ceres::DynamicNumericDiffCostFunction<RecordFunctor, ceres::CENTRAL>(
            new RecordFunctor{e}, ceres::TAKE_OWNERSHIP, nd);
        c->AddParameterBlock(n);
        c->SetNumResiduals(e->num_residuals());
        cost = c;
      }
      problem.AddResidualBlock(cost, nullptr, fit.z.data());
    }
    AddPriors(&problem, fit.z.data());
    for (int i = 0; i < n; ++i) {
      problem.SetParameterLowerBound(fit.z.data(), i, free_[i].SolverLower());
      problem.SetParameterUpperBound(fit.z.data(), i, free_[i].SolverUpper());
    }
    if (hold >= 0 && n > 1) problem.SetManifold(fit.z.data(), new ceres::SubsetManifold(n, {hold}));
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_QR;
    so.max_num_iterations = iterations;
    so.num_threads = threads;
    so.function_tolerance = options_.function_tolerance;
    so.parameter_tolerance = options_.parameter_tolerance;
    so.logging_type = ceres::SILENT;
    // With bounds, Ceres improves an infeasible step by a projected Armijo line search whose every
    // trial evaluates the Jacobian; a fit that runs along its bounds spent 3–4 Jacobians per
    // iteration so. line_search_iterations caps it (the projected step stays feasible).
    so.max_num_line_search_step_size_iterations = options_.line_search_iterations;
    ceres::Solve(so, &problem, &fit.summary);
    return fit;
  }

  // 0.5 Σ r² at z; false if an evaluation fails.
  bool Cost(const std::vector<double>& z, double* cost) const {
    double total = 0;
    for (const auto& e : evaluators_) {
      std::vector<double> r(e->num_residuals());
      std::string error;
      if (!e->Evaluate(z.data(), r.data(), nullptr, &error)) return false;
      for (double v : r) total += 0.5 * v * v;
    }
    const PriorCost prior(free_);
    if (!prior.empty()) {
      std::vector<double> r(prior.num_residuals());
      const double* block[] = {z.data()};
      prior.Evaluate(block, r.data(), nullptr);
      for (double v : r) total += 0.5 * v * v;
    }
    *cost = total;
    return true;
  }

  // The priors' residual block on z, if any parameter has a prior.
  void AddPriors(ceres::Problem* problem, double* z) const {
    auto prior = std::make_unique<PriorCost>(free_);
    if (!prior->empty()) problem->AddResidualBlock(prior.release(), nullptr, z);
  }

  // The priors' residuals and their Jacobian rows (row-major, n columns) at z, appended.
  void AppendPriorRows(const std::vector<double>& z, std::vector<double>* residuals,
                       std::vector<double>* jacobian) const {
    const PriorCost prior(free_);
    if (prior.empty()) return;
    const int n = static_cast<int>(free_.size()), k = prior.num_residuals();
    std::vector<double> r(k), j(static_cast<size_t>(k) * n);
    const double* block[] = {z.data()};
    double* jac[] = {j.data()};
    prior.Evaluate(block, r.data(), jac);
    residuals->insert(residuals->end(), r.begin(), r.end());
    jacobian->insert(jacobian->end(), j.begin(), j.end());
  }

  // Covariance of z (whitened residuals: (JᵀJ)⁻¹) by Ceres with DENSE_SVD.
  bool Covariance(const std::vector<double>& z_fit, std::vector<double>* cov,
                  std::string* message) const {
    std::vector<double> z = z_fit;
    ceres::Problem::Options po;
    ceres::Problem problem(po);
    const int n = static_cast<int>(free_.size());
    for (const auto& e : evaluators_) problem.AddResidualBlock(new RecordCost(e), nullptr, z.data());
    AddPriors(&problem, z.data());
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.null_space_rank = 0;  // a rank-deficient fit fails loudly (AnalyzeUncertainty says why)
    co.min_reciprocal_condition_number = 1e-14;
    co.num_threads = options_.num_threads;
    ceres::Covariance covariance(co);
    std::vector<std::pair<const double*, const double*>> blocks = {{z.data(), z.data()}};
    if (!covariance.Compute(blocks, &problem)) {
      *message = "the covariance could not be computed (the Jacobian is rank deficient or an "
                 "evaluation failed at the optimum)";
      return false;
    }
    cov->assign(n * n, 0.0);
    covariance.GetCovarianceBlock(z.data(), z.data(), cov->data());
    return true;
  }

  const std::vector<std::shared_ptr<RecordEvaluator>>& evaluators() const { return evaluators_; }
  const EvaluationLog& log() const { return *log_; }

 private:
  std::shared_ptr<EvaluationLog> log_ = std::make_shared<EvaluationLog>();
  const std::vector<FreeParameter>& free_;
  const SolveOptions& options_;
  std::vector<std::shared_ptr<RecordEvaluator>> evaluators_;
};

double Rms(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return a.empty() ? 0.0 : std::sqrt(s / a.size());
}

}  // namespace

bool PrepareRecord(const Recording& recording, const ModelSetup& setup,
                   const ModelParameters<double>& base, const SimulationOptions& simulation,
                   const FeatureOptions& features, CalibrationRecord* out, std::string* error) {
  if (!(recording.rpm > 0)) {
    return Fail(error, "record " + recording.record + " (" + recording.source +
                    "): the shaft speed is unknown; give it (option rpm or the record's rpm)");
  }
  CalibrationRecord r;
  r.name = recording.record;
  r.setup = setup;
  r.setup.shaft_rpm = recording.rpm;
  r.base = base;
  r.contact_stiffness_base = base.contact_stiffness_n_per_m1_5;
  r.simulation = simulation;
  r.simulation.output_fs_hz = recording.fs_hz;
  r.simulation.record_contact_force = false;
  r.simulation.integrator = IntegratorKind::kRk4;
  if (!MeasureFeatures(recording, ModelFaultHz(r.setup, features.family), features, &r.features,
                       error)) {
    return false;
  }
  r.simulation.duration_s = r.features.segment_samples / recording.fs_hz;
  *out = std::move(r);
  return true;
}

bool EvaluateRecord(const CalibrationRecord& record, const std::vector<FreeParameter>& free,
                    const FeatureOptions& features, const std::vector<double>& values,
                    std::vector<double>* residuals, std::vector<double>* jacobian,
                    std::string* error) {
  const RecordEvaluator e(record, free, features);
  std::vector<double> z(free.size());
  for (size_t i = 0; i < free.size(); ++i) z[i] = free[i].ToSolver(values[i]);
  residuals->assign(e.num_residuals(), 0.0);
  if (jacobian != nullptr) jacobian->assign(e.num_residuals() * free.size(), 0.0);
  return e.Evaluate(z.data(), residuals->data(),
                    jacobian != nullptr ? jacobian->data() : nullptr, error);
}

RecordFit EvaluateFit(const CalibrationRecord& record, const std::vector<FreeParameter>& free,
                      const FeatureOptions& features, const std::vector<double>& fitted) {
  const int n = static_cast<int>(free.size()), K = features.harmonics;
  const RecordEvaluator e(record, free, features);
  RecordFit fit;
  fit.name = record.name;
  const MeasuredFeatures& m = record.features;
  fit.measured_db = m.line_db;
  fit.sigma_db = m.line_sigma_db;
  fit.shape_measured_db = m.shape_db;
  fit.psd_measured_db = m.psd_db;
  const size_t J = m.shape_db.size();
  std::vector<double> f, nominal(n);
  for (int i = 0; i < n; ++i) {
    nominal[i] = CurrentValue(free[i].id, record.base, record.contact_stiffness_base);
  }
  std::string why;
  if (e.Features(nominal.data(), &f, &why)) {
    fit.nominal_db.assign(f.begin(), f.begin() + K);
    fit.shape_nominal_db.assign(f.begin() + K, f.begin() + K + J);
    fit.psd_nominal_db.assign(f.begin() + K + J, f.end());
  }
  if (e.Features(fitted.data(), &f, &why)) {
    fit.calibrated_db.assign(f.begin(), f.begin() + K);
    fit.shape_calibrated_db.assign(f.begin() + K, f.begin() + K + J);
    fit.psd_calibrated_db.assign(f.begin() + K + J, f.end());
  }
  if (!fit.nominal_db.empty() && !fit.calibrated_db.empty()) {
    std::vector<double> sum(K, 0.0);
    for (int j = 0; j < n; ++j) {
      std::vector<double> v = nominal;
      v[j] = fitted[j];
      std::vector<double> row(K, std::numeric_limits<double>::quiet_NaN());
      if (e.Features(v.data(), &f, &why)) {
        for (int k = 0; k < K; ++k) {
          row[k] = f[k] - fit.nominal_db[k];
          sum[k] += row[k];
        }
      }
      fit.attribution_db.push_back(row);
    }
    for (int k = 0; k < K; ++k) {
      fit.interaction_db.push_back(fit.calibrated_db[k] - fit.nominal_db[k] - sum[k]);
    }
  }
  fit.ses_frequency_hz = m.ses_frequency_hz;
  fit.ses_measured = m.ses_mean;
  fit.fault_hz_measured = m.tracked_fault_hz;
  fit.fault_hz_model = e.fault_hz();
  if (!e.Ses(nominal.data(), &fit.ses_nominal, &why)) fit.ses_nominal.clear();
  if (!e.Ses(fitted.data(), &fit.ses_calibrated, &why)) fit.ses_calibrated.clear();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  fit.gap_rms_nominal_db = fit.nominal_db.empty() ? nan : Rms(fit.measured_db, fit.nominal_db);
  fit.gap_rms_calibrated_db =
      fit.calibrated_db.empty() ? nan : Rms(fit.measured_db, fit.calibrated_db);
  return fit;
}

bool AttributeRecordGap(const CalibrationRecord& record, const std::vector<FreeParameter>& free,
                        const FeatureOptions& features, const std::vector<double>& fitted,
                        const UncertaintyReport& uncertainty, AttributionOptions options,
                        GapAttribution* out, std::string* error) {
  const int n = static_cast<int>(free.size()), K = features.harmonics;
  const RecordEvaluator e(record, free, features);
  const std::vector<double>& measured = record.features.line_db;
  const GapFunction gap = [&](const std::vector<double>& values, double* g) {
    std::vector<double> f;
    std::string why;
    if (!e.Features(values.data(), &f, &why) || static_cast<int>(f.size()) < K) return false;
    *g = Rms(measured, std::vector<double>(f.begin(), f.begin() + K));
    return std::isfinite(*g);
  };
  std::vector<double> nominal(n);
  for (int i = 0; i < n; ++i) {
    nominal[i] = CurrentValue(free[i].id, record.base, record.contact_stiffness_base);
  }
  const double scale = uncertainty.sigma2_scale > 0 ? uncertainty.sigma2_scale : 1.0;
  options.covariance_inflation = std::max(1.0, uncertainty.reduced_chi2 / scale);
  if (!std::isfinite(options.covariance_inflation)) options.covariance_inflation = 1.0;
  const std::vector<double> none;
  return AttributeGap(gap, free, nominal, fitted,
                      uncertainty.covariance_ok ? uncertainty.z_covariance : none, options, out,
                      error);
}

namespace {
// Owns its evaluator (MakeRecordCost's callers keep the record alive).
class OwningRecordCost final : public ceres::CostFunction {
 public:
  OwningRecordCost(const CalibrationRecord& record, const std::vector<FreeParameter>& free,
                   const FeatureOptions& features)
      : e_(record, free, features) {
    set_num_residuals(e_.num_residuals());
    mutable_parameter_block_sizes()->push_back(e_.num_parameters());
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    std::string error;
    return e_.Evaluate(parameters[0], residuals, jacobians != nullptr ? jacobians[0] : nullptr,
                       &error);
  }

 private:
  RecordEvaluator e_;
};
}  // namespace

std::unique_ptr<ceres::CostFunction> MakeRecordCost(const CalibrationRecord& record,
                                                    const std::vector<FreeParameter>& free,
                                                    const FeatureOptions& features) {
  return std::make_unique<OwningRecordCost>(record, free, features);
}

namespace {

// A profile spans ± this many standard errors around the optimum (the bounds when unknown).
constexpr double kProfileHalfWidthSigmas = 4.0;
// A parameter closer to a bound than this fraction of its (solver-space) span is "at bound".
constexpr double kAtBoundFraction = 1e-6;
// The resonator-frequency scan covers the measured band widened by these factors.
constexpr double kScanBandLow = 0.7;
constexpr double kScanBandHigh = 1.3;

// Stage 1. The configured start (z0, solver space) must evaluate on every record; its cost.
bool CheckStart(const Problem& problem, const std::vector<CalibrationRecord>& records,
                const std::vector<double>& z0, double* cost, std::string* error) {
  for (size_t r = 0; r < records.size(); ++r) {
    std::vector<double> res(problem.evaluators()[r]->num_residuals());
    std::string why;
    if (!problem.evaluators()[r]->Evaluate(z0.data(), res.data(), nullptr, &why)) {
      return Fail(error, "calibration: the model cannot be evaluated at the initial values on record " +
                      records[r].name + ": " + why);
    }
  }
  problem.Cost(z0, cost);
  return true;
}

// Stage 2. The frequencies' starts: a scan of the cost over the resonator frequency around the
// measured band, and over each path mode's frequency (the other parameters at their starts), the
// best point replacing the configured value.
// A resonance sweeping through the band makes the cost multimodal in f_r; the scan puts the start
// in the right basin.
void ScanFrequencyStarts(const Problem& problem, const std::vector<CalibrationRecord>& records,
                         const std::vector<FreeParameter>& free, const SolveOptions& options,
                         std::vector<double>* z0, CalibrationResult* out) {
  const int n = static_cast<int>(free.size());
  for (int i = 0; i < n && options.resonator_scan_points > 1; ++i) {
    if (free[i].id != ParameterId::kResonatorFrequency) continue;
    const BandSelection& band = records.front().features.band;
    const double lo = std::max(free[i].lower, kScanBandLow * band.lo_hz);
    const double hi = std::min(free[i].upper, kScanBandHigh * band.hi_hz);
    double best_cost = out->cost_initial;
    for (int k = 0; k < options.resonator_scan_points && lo < hi; ++k) {
      std::vector<double> z = *z0;
      const double f = lo * std::pow(hi / lo, k / (options.resonator_scan_points - 1.0));
      z[i] = free[i].ToSolver(f);
      double c;
      const bool ok = problem.Cost(z, &c);
      out->resonator_scan.push_back({f, ok ? c : std::numeric_limits<double>::infinity()});
      if (ok && c < best_cost) {
        best_cost = c;
        (*z0)[i] = z[i];
      }
    }
    out->resonator_scan_best_hz = free[i].FromSolver((*z0)[i]);
  }
  // The transfer path's mode frequencies, one after the other over their bounds (log-spaced; the
  // points of one mode in parallel), each from the best of the modes before it: the modes are
  // sharp (ζ ≈ 0.005–0.01 on CWRU), so the cost in a mode's frequency has a narrow valley per
  // hump of the spectrum, and a start that lies one hump off stays there.
  for (int i = 0; i < n && options.resonator_scan_points > 1; ++i) {
    int mode = 0, quantity = 0;
    if (!PathModeParameter(free[i].id, &mode, &quantity) || quantity != 0) continue;
    const int P = options.resonator_scan_points;
    std::vector<double> f(P), c(P, std::numeric_limits<double>::infinity());
    for (int k = 0; k < P; ++k) {
      f[k] = free[i].lower * std::pow(free[i].upper / free[i].lower, k / (P - 1.0));
    }
    ParallelFor(P, options.num_threads, [&](size_t k) {
      std::vector<double> z = *z0;
      z[i] = free[i].ToSolver(f[k]);
      double cost;
      if (problem.Cost(z, &cost)) c[k] = cost;
    });
    FrequencyScan scan;
    scan.parameter = free[i].name;
    scan.start_hz = scan.best_hz = free[i].FromSolver((*z0)[i]);
    double best_cost;
    if (!problem.Cost(*z0, &best_cost)) best_cost = std::numeric_limits<double>::infinity();
    for (int k = 0; k < P; ++k) {
      scan.points.push_back({f[k], c[k]});
      if (c[k] < best_cost) {
        best_cost = c[k];
        scan.best_hz = f[k];
      }
    }
    (*z0)[i] = free[i].ToSolver(scan.best_hz);
    out->frequency_scans.push_back(scan);
  }
}

// Stage 3. options.starts Latin-hypercube points in solver space, seeded by options.seed.
std::vector<std::vector<double>> LatinHypercubeStarts(const std::vector<FreeParameter>& free,
                                                      const SolveOptions& options) {
  const int n = static_cast<int>(free.size());
  std::vector<std::vector<double>> starts;
  std::mt19937 rng(options.seed);
  if (options.starts <= 0) return starts;
  const int N = options.starts;
  std::vector<std::vector<double>> columns(n);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < n; ++i) {
    std::vector<int> perm(N);
    std::iota(perm.begin(), perm.end(), 0);
    std::shuffle(perm.begin(), perm.end(), rng);
    for (int s = 0; s < N; ++s) {
      const double q = (perm[s] + u(rng)) / N;
      columns[i].push_back(free[i].SolverLower() +
                           q * (free[i].SolverUpper() - free[i].SolverLower()));
    }
  }
  for (int s = 0; s < N; ++s) {
    std::vector<double> z(n);
    for (int i = 0; i < n; ++i) z[i] = columns[i][s];
    starts.push_back(z);
  }
  return starts;
}

// Stage 4. Short runs from every start, in parallel (each on one thread); their outcomes go to
// out->starts. Returns the seeds of the full runs: the configured start z0 and the best
// options.refine − 1 short-run results that evaluated.
std::vector<std::vector<double>> MultiStart(const Problem& problem,
                                            const std::vector<FreeParameter>& free,
                                            const std::vector<std::vector<double>>& starts,
                                            const std::vector<double>& z0,
                                            const SolveOptions& options, CalibrationResult* out) {
  const int n = static_cast<int>(free.size());
  std::vector<Fit> short_fits(starts.size());
  std::vector<bool> short_ok(starts.size(), false);
  ParallelFor(starts.size(), options.num_threads, [&](size_t s) {
    double c;
    if (!problem.Cost(starts[s], &c)) return;
    short_fits[s] = problem.Solve(starts[s], options.start_iterations, 1);
    short_ok[s] = true;
  });
  for (size_t s = 0; s < starts.size(); ++s) {
    StartOutcome o;
    for (int i = 0; i < n; ++i) o.start.push_back(free[i].FromSolver(starts[s][i]));
    o.ok = short_ok[s];
    if (o.ok) {
      for (int i = 0; i < n; ++i) o.final.push_back(free[i].FromSolver(short_fits[s].z[i]));
      o.cost = short_fits[s].summary.final_cost;
      o.termination = ceres::TerminationTypeToString(short_fits[s].summary.termination_type);
      o.iterations = static_cast<int>(short_fits[s].summary.iterations.size()) - 1;
    } else {
      o.cost = std::numeric_limits<double>::infinity();
      o.termination = "the model failed at this start";
    }
    out->starts.push_back(o);
  }
  std::vector<std::vector<double>> seeds = {z0};
  std::vector<size_t> order(starts.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return out->starts[a].cost < out->starts[b].cost; });
  for (size_t k = 0; k < order.size() && static_cast<int>(seeds.size()) < options.refine; ++k) {
    if (short_ok[order[k]]) seeds.push_back(short_fits[order[k]].z);
  }
  return seeds;
}

// Stage 5. The full runs from the seeds in parallel, one thread each (with one seed, the run
// gets every thread for its residual blocks); the best final cost wins, ties to the earlier seed
// (deterministic). The winner's summary goes to *out.
Fit Refine(const Problem& problem, const std::vector<std::vector<double>>& seeds,
           const SolveOptions& options, CalibrationResult* out) {
  std::vector<Fit> fits(seeds.size());
  const int workers = std::max(1, std::min<int>(options.num_threads, seeds.size()));
  const int threads_each = std::max(1, options.num_threads / workers);
  ParallelFor(seeds.size(), workers, [&](size_t k) {
    fits[k] = problem.Solve(seeds[k], options.max_iterations, threads_each);
  });
  size_t best_k = 0;
  for (size_t k = 1; k < fits.size(); ++k) {
    if (fits[k].summary.final_cost < fits[best_k].summary.final_cost) best_k = k;
  }
  Fit best = std::move(fits[best_k]);
  const ceres::Solver::Summary& s = best.summary;
  out->termination = ceres::TerminationTypeToString(s.termination_type);
  out->converged = s.termination_type == ceres::CONVERGENCE;
  out->iterations = static_cast<int>(s.iterations.size()) - 1;
  out->residual_evaluations = s.num_residual_evaluations;
  out->jacobian_evaluations = s.num_jacobian_evaluations;
  out->cost_final = s.final_cost;
  out->num_residuals = s.num_residuals;
  // The cost at the iterate (an unsuccessful iteration reports its rejected candidate's cost).
  for (const ceres::IterationSummary& it : s.iterations) {
    out->trace.push_back(it.step_is_successful || out->trace.empty() ? it.cost : out->trace.back());
  }
  return best;
}

// Stage 6. What the data determine at the optimum: Ceres' covariance and the stacked whitened
// Jacobian's analysis (out->uncertainty, the one covariance state), and from them the estimates
// in physical units with their standard errors and 95 % intervals.
void AnalyzeOptimum(const Problem& problem, const std::vector<FreeParameter>& free,
                    const std::vector<double>& z_best, const std::vector<double>& z0,
                    const SolveOptions& options, CalibrationResult* out) {
  const int n = static_cast<int>(free.size());
  SolverCovariance covariance;
  covariance.ok = problem.Covariance(z_best, &covariance.z_covariance, &covariance.message);
  std::vector<double> jac_all, res_all;
  bool evaluated = true;
  for (const auto& e : problem.evaluators()) {
    std::vector<double> rr(e->num_residuals()), jj(e->num_residuals() * n);
    std::string why;
    if (!e->Evaluate(z_best.data(), rr.data(), jj.data(), &why)) {
      evaluated = false;
      out->uncertainty.covariance_message = "the Jacobian cannot be evaluated at the optimum: " + why;
      break;
    }
    jac_all.insert(jac_all.end(), jj.begin(), jj.end());
    res_all.insert(res_all.end(), rr.begin(), rr.end());
  }
  // The priors are data about the parameters: their rows enter the analysis (a posterior).
  if (evaluated) problem.AppendPriorRows(z_best, &res_all, &jac_all);
  std::string why;
  UncertaintyOptions uo;
  uo.scaling = options.noise_scaling;
  if (evaluated && !AnalyzeUncertainty(free, z_best, z0, jac_all, res_all, uo, &out->uncertainty,
                                       &why, &covariance)) {
    out->uncertainty.covariance_message = why;
  }
  const UncertaintyReport& u = out->uncertainty;
  for (int i = 0; i < n; ++i) {
    ParameterEstimate e;
    e.spec = free[i];
    e.value = free[i].FromSolver(z_best[i]);
    const double span = free[i].SolverUpper() - free[i].SolverLower();
    e.at_bound = z_best[i] - free[i].SolverLower() < kAtBoundFraction * span ||
                 free[i].SolverUpper() - z_best[i] < kAtBoundFraction * span;
    if (u.covariance_ok) {
      CHECK_EQ(u.parameters.size(), free.size()) << "an uncertainty row per free parameter";
      e.std_error = u.parameters[i].std_error;
      e.ci95_low = u.parameters[i].ci95_low;
      e.ci95_high = u.parameters[i].ci95_high;
    } else {
      e.std_error = e.ci95_low = e.ci95_high = std::numeric_limits<double>::quiet_NaN();
    }
    out->parameters.push_back(e);
  }
}

// Linear interpolation of the sorted values v at quantile p (0 ≤ p ≤ 1).
double Quantile(const std::vector<double>& v, double p) {
  const int B = static_cast<int>(v.size());
  const double at = p * (B - 1);
  const int lo = static_cast<int>(std::floor(at));
  const int hi = std::min(B - 1, lo + 1);
  return v[lo] + (at - lo) * (v[hi] - v[lo]);
}

// Stage 7. Segment bootstrap: each resample's records carry the mean features of the drawn
// segments, refitted from the optimum; the spread and 2.5–97.5 % quantiles per parameter.
void SegmentBootstrap(const std::vector<CalibrationRecord>& records,
                      const std::vector<FreeParameter>& free, const FeatureOptions& features,
                      const SolveOptions& options, const std::vector<double>& z_best,
                      CalibrationResult* out) {
  const int n = static_cast<int>(free.size());
  const int B = options.bootstrap;
  std::vector<std::vector<double>> values(B);
  ParallelFor(static_cast<size_t>(B), options.num_threads, [&](size_t b) {
    std::mt19937 rng(options.seed * 1000003u + static_cast<unsigned>(b));
    std::vector<CalibrationRecord> resampled = records;
    for (CalibrationRecord& r : resampled) {
      MeasuredFeatures& m = r.features;
      const int S = static_cast<int>(m.segment_features.size());
      if (S < 2) continue;
      std::uniform_int_distribution<int> pick(0, S - 1);
      std::vector<double> mean(m.segment_features[0].size(), 0.0);
      for (int k = 0; k < S; ++k) {
        const std::vector<double>& f = m.segment_features[pick(rng)];
        for (size_t i = 0; i < mean.size(); ++i) mean[i] += f[i] / S;
      }
      const size_t K = m.line_db.size(), J = m.shape_db.size();
      for (size_t i = 0; i < mean.size(); ++i) {
        (i < K ? m.line_db[i] : i < K + J ? m.shape_db[i - K] : m.psd_db[i - K - J]) = mean[i];
      }
    }
    const Problem p(resampled, free, features, options);
    const Fit f = p.Solve(z_best, options.bootstrap_iterations, 1);
    for (int i = 0; i < n; ++i) values[b].push_back(free[i].FromSolver(f.z[i]));
  });
  out->bootstrap_values = values;
  for (int i = 0; i < n; ++i) {
    std::vector<double> v;
    for (int b = 0; b < B; ++b) v.push_back(values[b][i]);
    double mean = 0, var = 0;
    for (double x : v) mean += x / B;
    for (double x : v) var += (x - mean) * (x - mean) / std::max(1, B - 1);
    std::sort(v.begin(), v.end());
    out->parameters[i].bootstrap_std = std::sqrt(var);
    out->parameters[i].bootstrap_low = Quantile(v, 0.025);
    out->parameters[i].bootstrap_high = Quantile(v, 0.975);
  }
}

// Stage 8. Profile likelihood of free parameter i: the cost minimised over the others with it
// held at each point of a grid; the 95 % interval is where the cost stays within
// kProfileDeltaCost95 (Δχ² = 3.84) of the minimum.
ProfileLikelihood Profile(const Problem& problem, const std::vector<FreeParameter>& free, int i,
                          const std::vector<double>& z_best, const SolveOptions& options,
                          const CalibrationResult& out) {
  const int n = static_cast<int>(free.size());
  ProfileLikelihood pl;
  pl.name = free[i].name;
  const double zlo = free[i].SolverLower(), zhi = free[i].SolverUpper();
  const double sz =
      out.uncertainty.covariance_ok
          ? out.parameters[i].std_error / free[i].Derivative(z_best[i])
          : NAN;
  double a = zlo, b = zhi;
  if (std::isfinite(sz) && sz > 0) {
    a = std::max(zlo, z_best[i] - kProfileHalfWidthSigmas * sz);
    b = std::min(zhi, z_best[i] + kProfileHalfWidthSigmas * sz);
  }
  const int P = std::max(3, options.profile_points);
  std::vector<double> grid(P);
  for (int k = 0; k < P; ++k) grid[k] = a + (b - a) * k / (P - 1);
  std::vector<double> costs(P, std::numeric_limits<double>::infinity());
  ParallelFor(static_cast<size_t>(P), options.num_threads, [&](size_t k) {
    std::vector<double> z = z_best;
    z[i] = grid[k];
    double c;
    if (!problem.Cost(z, &c)) return;
    costs[k] = n > 1 ? problem.Solve(z, options.profile_iterations, 1, i).summary.final_cost : c;
  });
  double cmin = out.cost_final;
  for (double c : costs) cmin = std::min(cmin, c);
  for (int k = 0; k < P; ++k) {
    pl.values.push_back(free[i].FromSolver(grid[k]));
    pl.costs.push_back(costs[k]);
  }
  // The interval: the crossings of cmin + kProfileDeltaCost95 on either side of the best point.
  const double level = cmin + kProfileDeltaCost95;
  int kbest = 0;
  for (int k = 1; k < P; ++k) {
    if (costs[k] < costs[kbest]) kbest = k;
  }
  pl.low = pl.values.front();
  pl.high = pl.values.back();
  pl.low_open = pl.high_open = true;
  for (int k = kbest; k > 0; --k) {
    if (costs[k - 1] > level) {
      const double t = (level - costs[k]) / (costs[k - 1] - costs[k]);
      pl.low = free[i].FromSolver(grid[k] + t * (grid[k - 1] - grid[k]));
      pl.low_open = false;
      break;
    }
  }
  for (int k = kbest; k + 1 < P; ++k) {
    if (costs[k + 1] > level) {
      const double t = (level - costs[k]) / (costs[k + 1] - costs[k]);
      pl.high = free[i].FromSolver(grid[k] + t * (grid[k + 1] - grid[k]));
      pl.high_open = false;
      break;
    }
  }
  return pl;
}

// Stage 8b. Each record's gap change by mechanism, with its spread over draws from the covariance.
void AttributeGaps(const std::vector<CalibrationRecord>& records,
                   const std::vector<FreeParameter>& free, const FeatureOptions& features,
                   const SolveOptions& options, const std::vector<double>& fitted,
                   CalibrationResult* out) {
  AttributionOptions ao;
  ao.draws = options.attribution_draws;
  ao.seed = options.seed;
  ao.threads = options.num_threads;
  for (size_t r = 0; r < records.size(); ++r) {
    std::string why;
    if (!AttributeRecordGap(records[r], free, features, fitted, out->uncertainty, ao,
                            &out->records[r].gap_attribution, &why)) {
      out->records[r].gap_attribution = GapAttribution();
      out->uncertainty.warnings.push_back("record " + records[r].name +
                                          ": no attribution of the gap by mechanism: " + why);
    }
  }
}

// Stage 9. What the solver had to step around (failed evaluations) and what the data lost
// (segments left out), as warnings.
void CollectWarnings(const Problem& problem, const std::vector<CalibrationRecord>& records,
                     CalibrationResult* out) {
  out->failed_evaluations = problem.log().failures();
  out->failure_messages = problem.log().messages();
  if (out->failed_evaluations > 0) {
    out->uncertainty.warnings.push_back(
        std::to_string(out->failed_evaluations) + " model evaluations failed and were rejected "
        "by the solver (e.g. '" + out->failure_messages.front() + "'); the result stands on the "
        "evaluations that succeeded; if the fit ended at a bound, narrow that bound");
  }
  for (const CalibrationRecord& record : records) {
    const MeasuredFeatures& m = record.features;
    if (m.rejected_segments.empty()) continue;
    std::string w = "record " + record.name + ": " + std::to_string(m.rejected_segments.size()) +
                    " of " + std::to_string(m.segments_total) +
                    " segments left out (dropout or clipping): ";
    for (size_t k = 0; k < m.rejected_segments.size() && k < 3; ++k) {
      w += (k ? "; " : "") + std::string("segment ") +
           std::to_string(m.rejected_segments[k].index) + " (" + m.rejected_segments[k].reason + ")";
    }
    if (m.rejected_segments.size() > 3) w += "; …";
    out->uncertainty.warnings.push_back(w);
  }
}

}  // namespace

std::vector<std::string> PathModeRangeWarnings(const std::vector<FreeParameter>& free,
                                               const FeatureOptions& features,
                                               const std::vector<double>& fitted) {
  std::vector<std::string> warnings;
  if (features.psd_bands <= 0) return warnings;
  for (size_t i = 0; i < free.size() && i < fitted.size(); ++i) {
    int mode = 0, quantity = 0;
    if (!PathModeParameter(free[i].id, &mode, &quantity) || quantity != 0) continue;
    if (fitted[i] >= features.psd_lo_hz && fitted[i] <= features.psd_hi_hz) continue;
    char line[400];
    std::snprintf(line, sizeof line,
                  "%s = %.5g Hz lies outside the spectrum's range [%.5g, %.5g] Hz "
                  "(calibration.psd_range_hz): only the SES lines and the band shape see that mode, "
                  "so its frequency and damping are weakly pinned; widen psd_range_hz to cover it",
                  free[i].name.c_str(), fitted[i], features.psd_lo_hz, features.psd_hi_hz);
    warnings.push_back(line);
  }
  return warnings;
}

namespace {

}  // namespace

bool Calibrate(const std::vector<CalibrationRecord>& records,
               const std::vector<FreeParameter>& free, const FeatureOptions& features,
               const SolveOptions& options, CalibrationResult* result, std::string* error) {
  const auto t0 = std::chrono::steady_clock::now();
  if (records.empty()) return Fail(error, "calibration: no records to fit");
  if (free.empty()) return Fail(error, "calibration: no free parameters");
  if (!CheckParameterSet(free, error)) return false;
  const int n = static_cast<int>(free.size());
  auto lap = t0;
  const Problem problem(records, free, features, options);
  CalibrationResult out;

  auto stage = [&](const char* name) {
    const auto now = std::chrono::steady_clock::now();
    out.stage_wall_s.emplace_back(name, std::chrono::duration<double>(now - lap).count());
    lap = now;
  };
  stage("prepare");  // the evaluators: a path-only fit integrates each record's bearing here
  std::vector<double> z0(n);
  for (int i = 0; i < n; ++i) z0[i] = free[i].ToSolver(free[i].initial);
  CHECK_EQ(problem.evaluators().size(), records.size());
  if (!CheckStart(problem, records, z0, &out.cost_initial, error)) return false;
  stage("start");
  ScanFrequencyStarts(problem, records, free, options, &z0, &out);
  stage("frequency_scan");
  const std::vector<std::vector<double>> starts = LatinHypercubeStarts(free, options);
  const std::vector<std::vector<double>> seeds =
      MultiStart(problem, free, starts, z0, options, &out);
  CHECK(!seeds.empty());  // z0 is always the first seed
  stage("multi_start");
  const Fit best = Refine(problem, seeds, options, &out);
  CHECK_EQ(best.z.size(), free.size());
  stage("refine");
  AnalyzeOptimum(problem, free, best.z, z0, options, &out);
  stage("covariance");
  if (options.bootstrap > 0) {
    SegmentBootstrap(records, free, features, options, best.z, &out);
    stage("bootstrap");
  }
  for (const std::string& name : options.profile) {
    for (int i = 0; i < n; ++i) {
      if (free[i].name == name) {
        out.profiles.push_back(Profile(problem, free, i, best.z, options, out));
        break;
      }
    }
  }
  if (!options.profile.empty()) stage("profiles");
  // The amplitude gap per record, before (config values) and after.
  std::vector<double> fitted(n);
  for (int i = 0; i < n; ++i) fitted[i] = out.parameters[i].value;
  for (const CalibrationRecord& record : records) {
    out.records.push_back(EvaluateFit(record, free, features, fitted));
  }
  stage("record_fits");
  AttributeGaps(records, free, features, options, fitted, &out);
  stage("gap_attribution");
  CollectWarnings(problem, records, &out);
  for (std::string& w : PathModeRangeWarnings(free, features, fitted)) {
    out.uncertainty.warnings.push_back(std::move(w));
  }
  for (const auto& e : problem.evaluators()) out.model_jacobians += e->jacobians_computed();
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  *result = std::move(out);
  return true;
}

}  // namespace bearingcal
