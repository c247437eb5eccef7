#include "calibrate/uncertainty.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "base/error.h"
#include "Eigen/Dense"
#include "glog/logging.h"

namespace bearingcal {
namespace {

std::string Combination(const std::vector<FreeParameter>& free, const Eigen::VectorXd& v) {
  // Sign convention: the largest component positive.
  int lead = 0;
  for (int i = 1; i < v.size(); ++i) {
    if (std::abs(v[i]) > std::abs(v[lead])) lead = i;
  }
  const double sign = v[lead] < 0 ? -1.0 : 1.0;
  std::ostringstream product, sum;
  bool any_log = false, any_linear = false;
  for (int i = 0; i < v.size(); ++i) {
    const double c = sign * v[i];
    if (std::abs(c) < 0.1) continue;
    char buf[64];
    if (free[i].log_scale) {
      std::snprintf(buf, sizeof buf, "%s%s^%.2f", any_log ? " · " : "", free[i].name.c_str(), c);
      product << buf;
      any_log = true;
    } else {
      std::snprintf(buf, sizeof buf, "%s%+.2f·%s", any_linear ? " " : "", c, free[i].name.c_str());
      sum << buf;
      any_linear = true;
    }
  }
  std::string s = product.str();
  if (any_linear) s += (s.empty() ? "" : " with ") + sum.str();
  return s;
}

// The covariance of z, scaled by r->sigma2_scale, and r's covariance state: refused for a
// rank-deficient J (singular values S, right singular vectors V, m rows), else the solver's or
// the SVD inverse.
Eigen::MatrixXd Covariance(const Eigen::VectorXd& S, const Eigen::MatrixXd& V, int m,
                           const UncertaintyOptions& o, const SolverCovariance* solver,
                           UncertaintyReport* r) {
  const int n = static_cast<int>(V.cols());
  const double smax = S.size() > 0 ? S[0] : 0.0;
  const double smin = S.size() == n ? S[n - 1] : 0.0;
  r->covariance_ok = false;
  if (m < n || !(smax > 0) || smin / smax < o.min_reciprocal_condition) {
    std::ostringstream msg;
    msg << "the Jacobian is rank deficient (S_min/S_max = " << (smax > 0 ? smin / smax : 0.0)
        << " < " << o.min_reciprocal_condition
        << "): no covariance; the directions the data cannot determine are listed";
    r->covariance_message = msg.str();
    return Eigen::MatrixXd::Zero(n, n);
  }
  if (solver != nullptr && !solver->ok) {
    r->covariance_message = solver->message;
    return Eigen::MatrixXd::Zero(n, n);
  }
  r->covariance_ok = true;
  if (solver == nullptr) {
    return V * S.cwiseInverse().cwiseAbs2().asDiagonal() * V.transpose() * r->sigma2_scale;
  }
  CHECK_EQ(solver->z_covariance.size(), static_cast<size_t>(n * n))
      << "the solver's covariance is not n × n";
  return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
             solver->z_covariance.data(), n, n) *
         r->sigma2_scale;
}

}  // namespace

bool AnalyzeUncertainty(const std::vector<FreeParameter>& free, const std::vector<double>& z,
                        const std::vector<double>& z0, const std::vector<double>& jacobian,
                        const std::vector<double>& residuals, const UncertaintyOptions& o,
                        UncertaintyReport* out, std::string* error,
                        const SolverCovariance* solver) {
  const int n = static_cast<int>(free.size());
  const int m = static_cast<int>(residuals.size());
  if (n == 0 || static_cast<int>(z.size()) != n || static_cast<int>(z0.size()) != n ||
      static_cast<int>(jacobian.size()) != m * n) {
    return Fail(error, "AnalyzeUncertainty: inconsistent sizes");
  }
  UncertaintyReport r;
  r.m = m;
  r.n = n;
  r.dof = m - n;
  for (double v : residuals) r.chi2 += v * v;
  r.reduced_chi2 = r.dof > 0 ? r.chi2 / r.dof : std::numeric_limits<double>::quiet_NaN();
  if (o.scaling == NoiseScaling::kEstimated) {
    if (r.dof <= 0) return Fail(error, "noise estimated from the residuals needs m > n");
    r.sigma2_scale = r.chi2 / r.dof;
    r.scaling = "noise estimated from the fit: covariance scaled by 2·cost/(m − n)";
  } else {
    r.scaling = "whitened residuals with measured noise: covariance (JᵀJ)⁻¹, unscaled";
  }
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(
      jacobian.data(), m, n);
  for (int i = 0; i < m * n; ++i) {
    if (!std::isfinite(jacobian[i])) return Fail(error, "the Jacobian holds a non-finite value");
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd S = svd.singularValues();
  const Eigen::MatrixXd V = svd.matrixV();
  for (int k = 0; k < S.size(); ++k) {
    r.singular_values.push_back(S[k]);
    Direction d;
    d.singular_value = S[k];
    d.half_width = S[k] > 0 ? 1.0 / S[k] : std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i) d.components.push_back(V(i, k));
    d.combination = Combination(free, V.col(k));
    d.determined = d.half_width <= o.weak_direction;
    r.directions.push_back(d);
  }
  if (!r.directions.empty()) r.determined_combination = r.directions.front().combination;
  const Eigen::MatrixXd C = Covariance(S, V, m, o, solver, &r);
  // Column norms for "dead".
  double max_col = 0;
  std::vector<double> col(n);
  for (int i = 0; i < n; ++i) {
    col[i] = J.col(i).norm();
    max_col = std::max(max_col, col[i]);
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < n; ++i) {
    const FreeParameter& f = free[i];
    ParameterUncertainty p;
    p.name = f.name;
    p.unit = f.unit;
    p.value = f.FromSolver(z[i]);
    const double span = f.SolverUpper() - f.SolverLower();
    p.at_bound = z[i] - f.SolverLower() < 1e-6 * span || f.SolverUpper() - z[i] < 1e-6 * span;
    p.not_moved = std::abs(z[i] - z0[i]) < 1e-6 * span;
    p.dead = !(col[i] > 1e-8 * max_col);
    if (r.covariance_ok) {
      const double sz = std::sqrt(std::max(0.0, C(i, i)));
      p.std_error = f.Derivative(z[i]) * sz;
      p.relative_error = p.value != 0 ? p.std_error / std::abs(p.value) : nan;
      p.ci95_low = f.FromSolver(z[i] - kNormal95 * sz);
      p.ci95_high = f.FromSolver(z[i] + kNormal95 * sz);
      p.not_pinned = 3.919928 * sz > span;
      p.std_error_scaled =
          o.scaling == NoiseScaling::kEstimated || !(r.reduced_chi2 > 0)
              ? p.std_error
              : p.std_error * std::sqrt(r.reduced_chi2);
    } else {
      p.std_error = p.relative_error = p.ci95_low = p.ci95_high = p.std_error_scaled = nan;
      p.not_pinned = true;
    }
    r.parameters.push_back(p);
  }
  if (r.covariance_ok) {
    r.correlation.assign(n, std::vector<double>(n, 0.0));
    r.z_covariance.assign(n * n, 0.0);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        r.z_covariance[i * n + j] = C(i, j);
        const double d = std::sqrt(C(i, i) * C(j, j));
        r.correlation[i][j] = d > 0 ? C(i, j) / d : (i == j ? 1.0 : 0.0);
        if (j > i && std::abs(r.correlation[i][j]) > o.strong_correlation) {
          r.strongly_correlated.push_back({i, j});
        }
      }
    }
  }
  if (o.scaling == NoiseScaling::kMeasured && r.reduced_chi2 > 4.0) {
    std::ostringstream w;
    w << "reduced chi2 = " << r.reduced_chi2
      << ": the model misses the measurements by far more than their noise; the standard errors "
         "assume it does not and are lower bounds (std_error_scaled multiplies them by sqrt of "
         "the reduced chi2)";
    r.warnings.push_back(w.str());
  }
  *out = std::move(r);
  return true;
}

}  // namespace bearingcal
