#include "model/ehl.h"

#include <cmath>
#include <limits>
#include <sstream>

namespace bearingcal {
namespace {

// Hamrock–Dowson (1977) coefficients and exponents, docs/model.md §3.1.
struct FilmCoefficients {
  double factor, speed_exp, material_exp, load_exp, ellipticity_weight, ellipticity_exp;
};

FilmCoefficients Coefficients(FilmFormula formula) {
  if (formula == FilmFormula::kCentral) return {2.69, 0.67, 0.53, 0.067, 0.61, 0.73};
  return {3.63, 0.68, 0.49, 0.073, 1.0, 0.68};
}

// Film compliance e h / Q (= 1/k_f), m/N; 0 when the film is zero.
double FilmCompliance(double load_n, double film_thickness_m, FilmFormula formula) {
  return FilmLoadExponent(formula) * film_thickness_m / load_n;
}

}  // namespace

bool Lubricant::IsValid(std::string* error) const {
  std::ostringstream msg;
  if (!(viscosity_pa_s > 0.0) || !std::isfinite(viscosity_pa_s)) {
    msg << "lubricant viscosity (eta0) must be positive and finite (got " << viscosity_pa_s
        << " Pa·s); typical base oils are 0.005–1 Pa·s (the paper's LGMT3 oil: 0.05)";
  } else if (!(pressure_viscosity_m2_per_n > 0.0) || !std::isfinite(pressure_viscosity_m2_per_n)) {
    msg << "lubricant pressure-viscosity coefficient (alpha_p) must be positive and finite (got "
        << pressure_viscosity_m2_per_n
        << " m²/N); typical mineral oils are 1e-8–3e-8 m²/N (the paper's: 2.2e-8)";
  } else {
    return true;
  }
  if (error != nullptr) *error = msg.str();
  return false;
}

FilmGroups ComputeFilmGroups(const ContactGeometry& c, double effective_modulus_pa,
                             const Lubricant& lub, double entrainment_speed_m_s, double load_n) {
  FilmGroups groups;
  groups.speed = lub.viscosity_pa_s * entrainment_speed_m_s / (effective_modulus_pa * c.rx_m);
  groups.material = lub.pressure_viscosity_m2_per_n * effective_modulus_pa;
  groups.load = load_n / (effective_modulus_pa * c.rx_m * c.rx_m);
  return groups;
}

double FilmThickness(const ContactGeometry& c, double ellipticity_k, double effective_modulus_pa,
                     const Lubricant& lub, double entrainment_speed_m_s, double load_n,
                     FilmFormula formula) {
  if (!(load_n > 0.0)) return 0.0;
  const FilmGroups groups =
      ComputeFilmGroups(c, effective_modulus_pa, lub, std::fabs(entrainment_speed_m_s), load_n);
  const FilmCoefficients p = Coefficients(formula);
  return c.rx_m * p.factor * std::pow(groups.speed, p.speed_exp) *
         std::pow(groups.material, p.material_exp) * std::pow(groups.load, -p.load_exp) *
         (1.0 - p.ellipticity_weight * std::exp(-p.ellipticity_exp * ellipticity_k));
}

double FilmLoadExponent(FilmFormula formula) { return Coefficients(formula).load_exp; }

double FilmStiffness(double load_n, double film_thickness_m, FilmFormula formula) {
  if (!(load_n > 0.0)) return 0.0;
  if (!(film_thickness_m > 0.0)) return std::numeric_limits<double>::infinity();
  return 1.0 / FilmCompliance(load_n, film_thickness_m, formula);
}

BallStiffness ComputeBallStiffness(const BearingGeometry& g, const Lubricant& lub,
                                   double entrainment_speed_m_s, double ball_load_n,
                                   FilmFormula formula) {
  BallStiffness b;
  if (!(ball_load_n > 0.0)) return b;
  const double e_prime = EffectiveModulus(g.ball_material, g.race_material);
  const ContactGeometry ci = RaceContactGeometry(g, RaceSide::kInner);
  const ContactGeometry co = RaceContactGeometry(g, RaceSide::kOuter);
  const Ellipticity ei = ComputeEllipticity(ci, EllipticityMethod::kExact);
  const Ellipticity eo = ComputeEllipticity(co, EllipticityMethod::kExact);

  b.film_inner_m =
      FilmThickness(ci, ei.k, e_prime, lub, entrainment_speed_m_s, ball_load_n, formula);
  b.film_outer_m =
      FilmThickness(co, eo.k, e_prime, lub, entrainment_speed_m_s, ball_load_n, formula);
  b.hertz_inner_n_per_m = HertzTangentStiffness(HertzConstant(ci, ei, e_prime), ball_load_n);
  b.hertz_outer_n_per_m = HertzTangentStiffness(HertzConstant(co, eo, e_prime), ball_load_n);
  b.film_stiffness_inner_n_per_m = FilmStiffness(ball_load_n, b.film_inner_m, formula);
  b.film_stiffness_outer_n_per_m = FilmStiffness(ball_load_n, b.film_outer_m, formula);

  // Sum compliances rather than inverting stiffnesses, so a zero film (k_f = inf) is harmless.
  const double hertz_compliance = 1.0 / b.hertz_inner_n_per_m + 1.0 / b.hertz_outer_n_per_m;
  const double film_compliance = FilmCompliance(ball_load_n, b.film_inner_m, formula) +
                                 FilmCompliance(ball_load_n, b.film_outer_m, formula);
  b.hertz_only_n_per_m = 1.0 / hertz_compliance;
  b.comprehensive_n_per_m = 1.0 / (hertz_compliance + film_compliance);
  return b;
}

}  // namespace bearingcal
