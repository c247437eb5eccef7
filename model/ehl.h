// Isothermal elastohydrodynamic (EHL) oil film at a ball–race contact, its stiffness, and the
// "comprehensive" stiffness of one ball (Hertz and film compliances in series).
//
// Model (docs/model.md §3). With R_x, k and E' from contact.h, η₀ the viscosity at ambient pressure,
// α_p the pressure–viscosity coefficient, u the mean entrainment speed and Q the contact load:
//
//   U = η₀ u / (E' R_x),   G = α_p E',   W = Q / (E' R_x²)                     (dimensionless)
//   h_min = R_x · 3.63 U^0.68 G^0.49 W^−0.073 (1 − e^(−0.68 k))        Hamrock–Dowson minimum film
//   h_c   = R_x · 2.69 U^0.67 G^0.53 W^−0.067 (1 − 0.61 e^(−0.73 k))   Hamrock–Dowson central film
//   k_f   = |dQ/dh| = Q / (e h),  e = 0.073 (h_min) or 0.067 (h_c)      film stiffness [N/m]
//   1/k_ball = 1/k_H,i + 1/k_f,i + 1/k_H,o + 1/k_f,o                    one ball, both races
//
// k_H = 1.5 K_c^(2/3) Q^(1/3) is the Hertz tangent stiffness of each race with its own K_c (exact
// ellipticity). h ∝ u^0.68 η₀^0.68 α_p^0.49 Q^−0.073 (minimum film). The film compliance is a
// few tenths of a percent to 2 % of the Hertz compliance, so k_ball is Hertz-dominated (ratio
// 0.980 at 100 N, 0.998 at 2000 N for the 6205 at 3 m/s; it falls below 0.97 only under ~56 N);
// a film that changes k_ball by tens of percent is a units error.
//
// Units: SI (m, m/s, N, Pa, Pa·s, m²/N). Films in m (the SKF 6205, f = 0.52, u = 3 m/s, η₀ = 0.05
// Pa·s, α_p = 2.2e-8 m²/N, Q = 500 N: h_min,i = 0.360 µm, h_min,o = 0.434 µm).
//
// Sources: Hamrock & Dowson, J. Lubr. Technol. 99 (1977) 264 (film formulas; docs/model.md S7, S8);
// Hamrock, Fundamentals of Fluid Film Lubrication (1994) (dimensionless groups; S5, S9); the
// series "comprehensive" stiffness as described by the seed paper (docs/model.md §3.3).
//
// Example:
//   BearingGeometry g = Skf6205();
//   Lubricant oil;                                  // η₀ = 0.05 Pa·s, α_p = 2.2e-8 m²/N
//   BallStiffness b = ComputeBallStiffness(g, oil, 3.0, 500.0, FilmFormula::kMinimum);
//   // b.film_inner_m ≈ 3.60e-7, b.comprehensive_n_per_m ≈ 5.23e7, b.hertz_only_n_per_m ≈ 5.27e7
#ifndef BEARINGCAL_MODEL_EHL_H_
#define BEARINGCAL_MODEL_EHL_H_

#include <string>

#include "model/bearing.h"
#include "model/contact.h"

namespace bearingcal {

// Newtonian lubricant with the Barus pressure–viscosity coefficient. Defaults: the paper's LGMT3
// base oil.
struct Lubricant {
  double viscosity_pa_s = 0.05;                 // η₀, dynamic viscosity at ambient pressure
  double pressure_viscosity_m2_per_n = 2.2e-8;  // α_p
  // False, with a message naming the field and a typical range, unless both are positive and
  // finite.
  bool IsValid(std::string* error) const;
};

enum class FilmFormula { kMinimum, kCentral };  // Hamrock–Dowson 1977 h_min / h_c

// Dimensionless groups U = η₀ u/(E' R_x), G = α_p E', W = Q/(E' R_x²).
struct FilmGroups {
  double speed = 0, material = 0, load = 0;
};
FilmGroups ComputeFilmGroups(const ContactGeometry& c, double effective_modulus_pa,
                             const Lubricant& lub, double entrainment_speed_m_s, double load_n);

// h_min = R_x 3.63 U^0.68 G^0.49 W^−0.073 (1 − e^(−0.68k)) or
// h_c   = R_x 2.69 U^0.67 G^0.53 W^−0.067 (1 − 0.61 e^(−0.73k)), m.
// ellipticity_k is the k of this contact (the exact one, ComputeEllipticity(c, kExact).k, unless
// one wants the Hamrock–Dowson fit; the difference in h is < 0.5 %). The speed enters by its
// magnitude (reversed rolling builds the same film). An unloaded contact (load ≤ 0) returns 0:
// there is no EHL film to speak of (the formula diverges as Q → 0⁺).
double FilmThickness(const ContactGeometry& c, double ellipticity_k, double effective_modulus_pa,
                     const Lubricant& lub, double entrainment_speed_m_s, double load_n,
                     FilmFormula formula);

// The load exponent of the formula: 0.073 (minimum) or 0.067 (central).
double FilmLoadExponent(FilmFormula formula);

// Film stiffness k_f = |dQ/dh| = Q/(e h), e the load exponent, N/m. 0 for load ≤ 0; +inf for a
// zero film under load (a rigid film adds no compliance).
double FilmStiffness(double load_n, double film_thickness_m, FilmFormula formula);

// One ball between both races at ball load Q (docs/model.md §3.3). Both contacts see the same
// entrainment speed u (true for the kinematic u of bearing.h) and the same load Q.
struct BallStiffness {
  double film_inner_m = 0, film_outer_m = 0;                // h at each race (of `formula`)
  double hertz_inner_n_per_m = 0, hertz_outer_n_per_m = 0;  // k_H,i, k_H,o (tangent)
  double film_stiffness_inner_n_per_m = 0, film_stiffness_outer_n_per_m = 0;
  double hertz_only_n_per_m = 0;     // (1/k_H,i + 1/k_H,o)^−1
  double comprehensive_n_per_m = 0;  // (1/k_H,i + 1/k_f,i + 1/k_H,o + 1/k_f,o)^−1
};
// Exact ellipticity and E' from the geometry's materials. All zero for ball_load_n ≤ 0.
BallStiffness ComputeBallStiffness(const BearingGeometry& g, const Lubricant& lub,
                                   double entrainment_speed_m_s, double ball_load_n,
                                   FilmFormula formula);

}  // namespace bearingcal

#endif  // BEARINGCAL_MODEL_EHL_H_
