#include "model/contact.h"

#include <cmath>
#include <limits>

namespace bearingcal {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kMaxEllipticityIterations = 100;
constexpr double kEllipticityTolerance = 1e-12;

// Brewe–Hamrock (1977) curve fits, docs/model.md §2.
Ellipticity BreweHamrock(double radius_ratio) {
  Ellipticity e;
  e.k = 1.0339 * std::pow(radius_ratio, 0.6360);
  e.second_kind = 1.0003 + 0.5968 / radius_ratio;
  e.first_kind = 1.5277 + 0.6023 * std::log(radius_ratio);
  return e;
}

// Hamrock (1994) simplified formulas, docs/model.md §2 (S5).
Ellipticity HamrockSimplified(double radius_ratio) {
  constexpr double kQa = 0.5 * kPi - 1.0;
  Ellipticity e;
  e.k = std::pow(radius_ratio, 2.0 / kPi);
  e.second_kind = 1.0 + kQa / radius_ratio;
  e.first_kind = 0.5 * kPi + kQa * std::log(radius_ratio);
  return e;
}

// e² = 1 − 1/k².
double EccentricitySquared(double k) { return 1.0 - 1.0 / (k * k); }

}  // namespace

double EffectiveModulus(const ElasticMaterial& a, const ElasticMaterial& b) {
  const double ca = (1.0 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus_pa;
  const double cb = (1.0 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus_pa;
  return 2.0 / (ca + cb);
}

ContactGeometry RaceContactGeometry(const BearingGeometry& g, RaceSide side) {
  const double d = g.ball_diameter_m;
  const double gamma = g.DiameterRatio();  // (d/D) cos α; α = 0 gives d(D ∓ d)/(2D) below.
  const double f = side == RaceSide::kInner ? g.inner_conformity : g.outer_conformity;
  ContactGeometry c;
  c.rx_m = side == RaceSide::kInner ? 0.5 * d * (1.0 - gamma) : 0.5 * d * (1.0 + gamma);
  c.ry_m = f * d / (2.0 * f - 1.0);
  const double sum = 1.0 / c.rx_m + 1.0 / c.ry_m;
  c.effective_radius_m = 1.0 / sum;
  c.radius_ratio = c.ry_m / c.rx_m;
  c.curvature_difference = c.effective_radius_m * (1.0 / c.rx_m - 1.0 / c.ry_m);
  return c;
}

CompleteEllipticIntegrals ComputeCompleteEllipticIntegrals(double m) {
  CompleteEllipticIntegrals out;
  if (!(m < 1.0)) {
    out.first_kind = std::numeric_limits<double>::infinity();
    out.second_kind = 1.0;
    return out;
  }
  // a₀ = 1, b₀ = √(1 − m), c₀² = m; K = π/(2 a_N), E = K (1 − Σ 2^(n−1) c_n²).
  double a = 1.0;
  double b = std::sqrt(1.0 - m);
  double sum = 0.5 * m;
  double weight = 0.5;
  // Quadratic convergence: once c_n < 1e-8 a_n the next c is below 1e-16 a, so a_n is the AGM to
  // rounding and the remaining terms of the sum are negligible. (Iterating further only adds
  // rounding noise c ~ 1 ulp multiplied by a growing 2^n.)
  for (int n = 0; n < 32; ++n) {
    const double c = 0.5 * (a - b);
    const double a_next = 0.5 * (a + b);
    b = std::sqrt(a * b);
    a = a_next;
    weight *= 2.0;
    sum += weight * c * c;
    if (std::fabs(c) < 1e-8 * a) break;
  }
  out.first_kind = kPi / (2.0 * a);
  out.second_kind = out.first_kind * (1.0 - sum);
  return out;
}

double EllipticityFixedPointMap(const ContactGeometry& c, double k) {
  const CompleteEllipticIntegrals ke = ComputeCompleteEllipticIntegrals(EccentricitySquared(k));
  const double f_rho = c.curvature_difference;
  return std::sqrt((2.0 * ke.first_kind - ke.second_kind * (1.0 + f_rho)) /
                   (ke.second_kind * (1.0 - f_rho)));
}

Ellipticity ComputeEllipticity(const ContactGeometry& c, EllipticityMethod method) {
  switch (method) {
    case EllipticityMethod::kBreweHamrock:
      return BreweHamrock(c.radius_ratio);
    case EllipticityMethod::kHamrockSimplified:
      return HamrockSimplified(c.radius_ratio);
    case EllipticityMethod::kExact:
      break;
  }
  Ellipticity e;
  if (c.curvature_difference == 0.0) {
    // R_x = R_y: a circle, k = 1, e = 0, K = E = π/2. The map has slope 1 at k = 1, so the
    // iteration would creep towards it (see the header); answer exactly instead.
    e.k = 1.0;
    e.first_kind = e.second_kind = 0.5 * kPi;
    return e;
  }
  double k = BreweHamrock(c.radius_ratio).k;
  int iterations = 0;
  while (iterations < kMaxEllipticityIterations) {
    const double next = EllipticityFixedPointMap(c, k);
    ++iterations;
    if (!std::isfinite(next) || !(next > 0.0)) break;  // Degenerate geometry: keep the last k.
    const bool converged = std::fabs(next - k) <= kEllipticityTolerance * next;
    k = next;
    if (converged) break;
  }
  const CompleteEllipticIntegrals ke = ComputeCompleteEllipticIntegrals(EccentricitySquared(k));
  e.k = k;
  e.first_kind = ke.first_kind;
  e.second_kind = ke.second_kind;
  e.iterations = iterations;
  return e;
}

double HertzConstant(const ContactGeometry& c, const Ellipticity& e, double effective_modulus_pa) {
  const double f = e.first_kind;
  return kPi * e.k * effective_modulus_pa *
         std::sqrt(2.0 * e.second_kind * c.effective_radius_m / (9.0 * f * f * f));
}

BearingContactStiffness ComputeContactStiffness(const BearingGeometry& g,
                                                EllipticityMethod method) {
  const double e_prime = EffectiveModulus(g.ball_material, g.race_material);
  const ContactGeometry ci = RaceContactGeometry(g, RaceSide::kInner);
  const ContactGeometry co = RaceContactGeometry(g, RaceSide::kOuter);
  BearingContactStiffness s;
  s.inner = ComputeEllipticity(ci, method);
  s.outer = ComputeEllipticity(co, method);
  s.inner_n_per_m1_5 = HertzConstant(ci, s.inner, e_prime);
  s.outer_n_per_m1_5 = HertzConstant(co, s.outer, e_prime);
  s.combined_n_per_m1_5 = std::pow(
      std::pow(s.inner_n_per_m1_5, -2.0 / 3.0) + std::pow(s.outer_n_per_m1_5, -2.0 / 3.0), -1.5);
  return s;
}

double HertzTangentStiffness(double hertz_constant_n_per_m1_5, double load_n) {
  if (!(load_n > 0.0)) return 0.0;
  return 1.5 * std::cbrt(hertz_constant_n_per_m1_5 * hertz_constant_n_per_m1_5 * load_n);
}

double HertzDeflection(double hertz_constant_n_per_m1_5, double load_n) {
  if (!(load_n > 0.0)) return 0.0;
  const double ratio = load_n / hertz_constant_n_per_m1_5;
  return std::cbrt(ratio * ratio);
}

}  // namespace bearingcal
