#include "calibrate/gap_attribution.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "Eigen/Dense"
#include "base/error.h"
#include "calibrate/parallel.h"

namespace bearingcal {

std::string MechanismOf(ParameterId id) {
  int mode = 0, quantity = 0;
  if (PathModeParameter(id, &mode, &quantity)) {
    return quantity == 0 ? "stiffness" : quantity == 1 ? "damping" : "effective mass";
  }
  switch (id) {
    case ParameterId::kResonatorFrequency:
    case ParameterId::kResonatorStiffness:
    case ParameterId::kShaftStiffness:
    case ParameterId::kPedestalStiffness:
      return "stiffness";
    case ParameterId::kResonatorDampingRatio:
    case ParameterId::kResonatorDamping:
    case ParameterId::kShaftDamping:
    case ParameterId::kPedestalDamping:
    case ParameterId::kContactLossFactor:
      return "damping";
    case ParameterId::kResonatorMass:
    case ParameterId::kPedestalMass:
      return "effective mass";
    case ParameterId::kContactStiffness:
    case ParameterId::kContactStiffnessScale:
    case ParameterId::kRadialClearance:
      return "contact";
    case ParameterId::kFrictionCoefficient:
      return "friction";
    case ParameterId::kDefectDepth:
      return "defect geometry";
    case ParameterId::kRadialLoad:
      return "load";
    case ParameterId::kSensorGain:
      return "sensor gain (not physics)";
    case ParameterId::kPsdBackground:
      return "measurement background (not physics)";
    default:
      return "other";
  }
}

const std::vector<std::string>& MechanismNames() {
  static const std::vector<std::string> kNames = {
      "stiffness", "damping",         "effective mass", "contact",
      "friction",  "defect geometry", "load",           "sensor gain (not physics)",
      "measurement background (not physics)"};
  return kNames;
}

namespace {

// The mechanisms of `free` in order of first appearance, and each parameter's mechanism index.
std::vector<MechanismShare> Mechanisms(const std::vector<FreeParameter>& free,
                                       std::vector<int>* group_of) {
  std::vector<MechanismShare> shares;
  group_of->assign(free.size(), 0);
  for (size_t i = 0; i < free.size(); ++i) {
    const std::string m = free[i].mechanism.empty() ? MechanismOf(free[i].id) : free[i].mechanism;
    size_t g = 0;
    while (g < shares.size() && shares[g].mechanism != m) ++g;
    if (g == shares.size()) shares.push_back(MechanismShare{m, {}, 0.0});
    shares[g].parameters.push_back(free[i].name);
    (*group_of)[i] = static_cast<int>(g);
  }
  return shares;
}

// The shares of `on` (physical values of the switched-on mechanisms) against `nominal`, whose gap
// is `nominal_gap` (the same for every draw: evaluated once), and the gap with every mechanism
// on; false with the failing point's message.
bool Shares(const GapFunction& gap, const std::vector<int>& group_of, int G, bool shapley,
            const std::vector<double>& nominal, double nominal_gap, const std::vector<double>& on,
            std::vector<double>* shares, double* full_gap, std::string* error) {
  const auto value = [&](unsigned mask, double* g) {
    std::vector<double> v = nominal;
    for (size_t i = 0; i < v.size(); ++i) {
      if (mask & (1u << group_of[i])) v[i] = on[i];
    }
    return gap(v, g);
  };
  shares->assign(G, 0.0);
  if (!shapley) {
    double before = nominal_gap;
    unsigned mask = 0;
    for (int g = 0; g < G; ++g) {
      mask |= 1u << g;
      double after = 0;
      if (!value(mask, &after)) return Fail(error, "the gap failed with the first mechanisms on");
      (*shares)[g] = after - before;
      before = after;
    }
    *full_gap = before;
    return true;
  }
  const unsigned subsets = 1u << G;
  std::vector<double> v(subsets);
  v[0] = nominal_gap;
  for (unsigned mask = 1; mask < subsets; ++mask) {
    if (!value(mask, &v[mask])) {
      return Fail(error, "the gap failed with a subset of the mechanisms at their fitted values");
    }
  }
  // Weight |S|! (G − |S| − 1)! / G! of a subset S not holding i.
  std::vector<double> factorial(G + 1, 1.0);
  for (int k = 1; k <= G; ++k) factorial[k] = factorial[k - 1] * k;
  for (int i = 0; i < G; ++i) {
    for (unsigned mask = 0; mask < subsets; ++mask) {
      if (mask & (1u << i)) continue;
      const int size = __builtin_popcount(mask);
      const double w = factorial[size] * factorial[G - size - 1] / factorial[G];
      (*shares)[i] += w * (v[mask | (1u << i)] - v[mask]);
    }
  }
  *full_gap = v[subsets - 1];
  return true;
}

}  // namespace

bool AttributeGap(const GapFunction& gap, const std::vector<FreeParameter>& free,
                  const std::vector<double>& nominal, const std::vector<double>& fitted,
                  const std::vector<double>& z_covariance, const AttributionOptions& options,
                  GapAttribution* out, std::string* error) {
  const int n = static_cast<int>(free.size());
  if (n == 0 || static_cast<int>(nominal.size()) != n || static_cast<int>(fitted.size()) != n ||
      !(z_covariance.empty() || static_cast<int>(z_covariance.size()) == n * n)) {
    return Fail(error, "gap attribution: inconsistent sizes");
  }
  GapAttribution a;
  std::vector<int> group_of;
  a.shares = Mechanisms(free, &group_of);
  const int G = static_cast<int>(a.shares.size());
  const bool shapley = G <= kMaxShapleyMechanisms;
  a.method = shapley ? "order-averaged (Shapley) over the mechanisms"
                     : "ordered (mechanisms switched on in the parameters' order)";
  if (!gap(nominal, &a.nominal_gap_db)) return Fail(error, "the gap at the nominal values failed");
  std::vector<double> shares;
  if (!Shares(gap, group_of, G, shapley, nominal, a.nominal_gap_db, fitted, &shares,
              &a.calibrated_gap_db, error)) {
    return false;
  }
  for (int g = 0; g < G; ++g) a.shares[g].share_db = shares[g];

  if (options.draws > 0 && !z_covariance.empty()) {
    // z = ẑ + L ξ with L L' = C (from the eigen-decomposition: C may be singular). The draws use
    // C itself, not k·C: near the optimum the spread is linear in the covariance's scale, and
    // draws √k times wider (k in the hundreds on the CWRU fits) leave the region where the
    // linearisation that k·C stands for holds. The standard deviations are scaled by √k below.
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>
        C(z_covariance.data(), n, n);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(C);
    const Eigen::MatrixXd L =
        eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
    std::mt19937_64 rng(options.seed);
    std::normal_distribution<double> normal(0.0, 1.0);
    std::vector<std::vector<double>> points(options.draws, std::vector<double>(n));
    for (auto& p : points) {
      Eigen::VectorXd xi(n);
      for (int i = 0; i < n; ++i) xi[i] = normal(rng);
      const Eigen::VectorXd dz = L * xi;
      for (int i = 0; i < n; ++i) {
        const double z = std::clamp(free[i].ToSolver(fitted[i]) + dz[i], free[i].SolverLower(),
                                    free[i].SolverUpper());
        p[i] = free[i].FromSolver(z);
      }
    }
    std::vector<std::vector<double>> draw_shares(options.draws);
    std::vector<double> draw_gap(options.draws, 0.0);
    std::vector<char> ok(options.draws, 0);
    ParallelFor(points.size(), options.threads, [&](size_t d) {
      std::string why;
      ok[d] = Shares(gap, group_of, G, shapley, nominal, a.nominal_gap_db, points[d],
                     &draw_shares[d], &draw_gap[d], &why);
    });
    std::vector<double> sum(G + 1, 0.0), sum2(G + 1, 0.0);
    for (int d = 0; d < options.draws; ++d) {
      if (!ok[d]) {
        ++a.draws_failed;
        continue;
      }
      ++a.draws;
      for (int g = 0; g <= G; ++g) {
        const double x = g < G ? draw_shares[d][g] : draw_gap[d];
        sum[g] += x;
        sum2[g] += x * x;
      }
    }
    if (a.draws >= 2) {
      const double scale = std::sqrt(std::max(0.0, options.covariance_inflation));
      a.sd_scale = scale;
      const auto sd = [&](int g) {
        const double mean = sum[g] / a.draws;
        return scale * std::sqrt(std::max(0.0, (sum2[g] - a.draws * mean * mean) / (a.draws - 1)));
      };
      for (int g = 0; g < G; ++g) a.shares[g].share_sd_db = sd(g);
      a.calibrated_gap_sd_db = sd(G);
    }
  }
  *out = std::move(a);
  return true;
}

}  // namespace bearingcal
