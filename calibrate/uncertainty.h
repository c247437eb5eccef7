// What the data determine: uncertainty of a least-squares fit from its whitened Jacobian.
//
// Input: the Jacobian J (m residuals × n parameters, w.r.t. the solver variables z of
// calibrate/parameters.h) and the residuals r at the optimum, both whitened (each residual divided
// by its measured σ), so that 2·cost = χ² = Σ r². Then:
//   * Covariance of z: C = (JᵀJ)⁻¹ (the scaling policy "whitened residuals with measured noise";
//     with policy kEstimated it is multiplied by σ̂² = 2·cost/(m − n), for residuals whose σ is
//     not known). Computed from the SVD J = U S Vᵀ as C = V S⁻² Vᵀ, refused (ok = false) when
//     S_min/S_max < min_reciprocal_condition (the fit is rank deficient: the null directions below
//     say which parameters it cannot separate). This is what Ceres' Covariance with DENSE_SVD and
//     null_space_rank = 0 computes; doing it here keeps the SVD for the directions.
//   * Per parameter, in physical units by the delta method (value v = v(z)): σ_v = |dv/dz| σ_z,
//     the 95 % interval v(z ± 1.96 σ_z) (asymmetric for log-scaled parameters), the relative error
//     σ_v/|v|, and flags: at_bound (within 1e-6 of the solver range of a bound), not_moved (|z −
//     z₀| < 1e-6 of the range), not_pinned (the 95 % interval is wider than the bounds), dead (the
//     column of J has norm < 1e-8 of the largest: the residuals do not depend on it).
//   * Correlations ρ_ij = C_ij/√(C_ii C_jj); the pairs with |ρ| > 0.9.
//   * Identifiability: the singular values S_k of J and their right singular vectors V_k. Moving
//     the parameters by t·V_k changes χ² by t² S_k², so the data pin the combination V_k to
//     ±1/S_k (in z, i.e. relative for log-scaled parameters). Directions with 1/S_k > the
//     `weak_direction` threshold (default 0.25: a 25 % change costs less than one σ) are "not
//     determined", written as the product Π p_j^{V_kj} of the parameters with |V_kj| > 0.1 (for
//     log-scaled ones; linear ones as a sum), e.g. k_r^0.71·m_r^0.71 when only k_r/m_r matters.
//     The best-determined direction (largest S) is the combination the data do determine.
#ifndef BEARINGCAL_CALIBRATE_UNCERTAINTY_H_
#define BEARINGCAL_CALIBRATE_UNCERTAINTY_H_

#include <string>
#include <vector>

#include "calibrate/parameters.h"

namespace bearingcal {

// Two-sided 95 % quantile of the standard normal: the half-width of a 95 % interval in standard
// errors.
inline constexpr double kNormal95 = 1.959964;
// Half of χ²₁'s 95 % quantile (3.841): a 95 % profile-likelihood interval is where the cost
// (0.5 Σ r², whitened) stays within this of its minimum.
inline constexpr double kProfileDeltaCost95 = 1.92;

enum class NoiseScaling { kMeasured, kEstimated };

struct UncertaintyOptions {
  NoiseScaling scaling = NoiseScaling::kMeasured;
  double min_reciprocal_condition = 1e-14;  // of S_min/S_max (i.e. 1e-28 of JᵀJ's eigenvalues)
  double weak_direction = 0.25;             // 1/S above which a direction is "not determined"
  double strong_correlation = 0.9;
};

struct ParameterUncertainty {
  std::string name, unit;
  double value = 0, std_error = 0, relative_error = 0, ci95_low = 0, ci95_high = 0;
  double std_error_scaled = 0;  // std_error·√(reduced χ²) (= std_error with kEstimated)
  bool at_bound = false, not_moved = false, not_pinned = false, dead = false;
};

struct Direction {
  double singular_value = 0;
  double half_width = 0;              // 1/S: what the data allow along it, in z units
  std::vector<double> components;     // V_k, one per parameter
  std::string combination;            // "resonator_stiffness^0.71 · resonator_mass^0.71"
  bool determined = true;
};

struct UncertaintyReport {
  int m = 0, n = 0, dof = 0;
  double chi2 = 0, reduced_chi2 = 0, sigma2_scale = 1.0;
  std::string scaling;  // "whitened residuals with measured noise" or "noise estimated: σ̂²=2·cost/(m−n)"
  bool covariance_ok = false;
  std::string covariance_message;
  std::vector<ParameterUncertainty> parameters;
  std::vector<std::vector<double>> correlation;
  // The covariance of the solver variables z (n × n row-major, σ²-scaled as the errors are);
  // empty without a covariance.
  std::vector<double> z_covariance;
  std::vector<std::pair<int, int>> strongly_correlated;  // i < j
  std::vector<double> singular_values;                   // descending
  std::vector<Direction> directions;                     // one per singular value, descending
  std::string determined_combination;                    // of the largest singular value
  // Reduced χ² far above 1 (> 4): the model does not reach the measured noise, so errors that
  // assume it does are too small; they are then also given scaled by √(reduced χ²).
  std::vector<std::string> warnings;
};

// The covariance of z that the solver (Ceres, DENSE_SVD) computed at the optimum: (JᵀJ)⁻¹ of the
// whitened residuals, n × n row-major, before any σ² scaling; or its refusal and why.
struct SolverCovariance {
  bool ok = false;
  std::string message;
  std::vector<double> z_covariance;
};

// J row-major (m × n), residuals (m), the solver variables at the optimum z and at the start z0.
// The report's covariance (covariance_ok, covariance_message, the errors, the correlations) is
// the one state of the calibration: it is `solver`'s when given (Calibrate gives Ceres'), refused
// when J is rank deficient by options.min_reciprocal_condition either way; without `solver` it is
// the inverse from the SVD of J.
bool AnalyzeUncertainty(const std::vector<FreeParameter>& free, const std::vector<double>& z,
                        const std::vector<double>& z0, const std::vector<double>& jacobian,
                        const std::vector<double>& residuals, const UncertaintyOptions& options,
                        UncertaintyReport* out, std::string* error,
                        const SolverCovariance* solver = nullptr);

}  // namespace bearingcal

#endif  // BEARINGCAL_CALIBRATE_UNCERTAINTY_H_
