// Hertz point contact between a ball and its races: curvature, ellipticity, load–deflection law.
//
// Model (docs/model.md §2). A ball of diameter d rolls in grooves of radius f·d (f = conformity) on
// pitch diameter D, contact angle α, γ = (d/D) cos α. For each ball–race contact:
//
//   R_x = d(1 − γ)/2 (inner, convex race)   R_x = d(1 + γ)/2 (outer, concave race)   rolling dir.
//         (α = 0: d(D − d)/(2D) and d(D + d)/(2D))
//   R_y = f d/(2f − 1)                                           transverse (groove) direction
//   R   = (1/R_x + 1/R_y)⁻¹,   α_r = R_y/R_x,   Fρ = R (1/R_x − 1/R_y)
//   E'  = 2 / [(1 − ν₁²)/E₁ + (1 − ν₂²)/E₂]      (= E/(1 − ν²) for two equal steels, not E'/2)
//
// Ellipticity k = a/b and the complete elliptic integrals F = K(e), ε = E(e), e² = 1 − 1/k²:
//   exact           k = {[2F − ε(1 + Fρ)] / [ε(1 − Fρ)]}^½, solved by fixed-point iteration
//   Brewe–Hamrock   k ≈ 1.0339 α_r^0.6360, ε ≈ 1.0003 + 0.5968/α_r, F ≈ 1.5277 + 0.6023 ln α_r
//   Hamrock simpl.  k = α_r^(2/π), ε = 1 + q_a/α_r, F = π/2 + q_a ln α_r, q_a = π/2 − 1
// K(m) and E(m) (parameter m = e²) come from the arithmetic–geometric mean.
//
// Load–deflection: δ = F [(9/(2εR)) (Q/(π k E'))²]^⅓, i.e. Q = K_c δ^1.5 with
//   K_c = π k E' √(2εR / (9F³))                                            [N/m^1.5]
// Ball between both races (two contacts in series, same Q):
//   K_b = [K_i^(−2/3) + K_o^(−2/3)]^(−3/2)
// Tangent stiffness of one contact at load Q: k_H = dQ/dδ = 1.5 K_c^(2/3) Q^(1/3)      [N/m]
//
// Units: SI throughout (m, Pa, N). For the SKF 6205 with f = 0.52 and steel (208 GPa, 0.3):
// k_i = 9.34, k_o = 7.27, K_i = 2.56e10, K_o = 2.71e10, K_b = 9.30e9 N/m^1.5.
//
// Sources: Hamrock, Fundamentals of Fluid Film Lubrication (1994) ch. 3 (curvature, E', K_c,
// simplified ellipticity; docs/model.md S5); Brewe & Hamrock, J. Lubr. Technol. 99 (1977) 485 (curve
// fits); the exact fixed-point form as in docs/model.md S6; Harris, Rolling Bearing Analysis (K_b, and
// the cross-check K = 2.15e5 Σρ^−½ δ*^−3/2 N/mm^1.5); Abramowitz & Stegun 17.6 (AGM).
//
// Example:
//   BearingGeometry g = Skf6205();
//   BearingContactStiffness s = ComputeContactStiffness(g);   // s.combined_n_per_m1_5 ≈ 9.30e9
//   double delta = HertzDeflection(s.inner_n_per_m1_5, 244.0); // inner-race compression, m
//   double k_h = HertzTangentStiffness(s.inner_n_per_m1_5, 244.0);  // N/m
#ifndef BEARINGCAL_MODEL_CONTACT_H_
#define BEARINGCAL_MODEL_CONTACT_H_

#include "model/bearing.h"

namespace bearingcal {

// E' = 2 / [(1 − ν₁²)/E₁ + (1 − ν₂²)/E₂], Pa. Two steels at 208 GPa, ν = 0.3: 2.2857e11 Pa.
double EffectiveModulus(const ElasticMaterial& a, const ElasticMaterial& b);

enum class RaceSide { kInner, kOuter };

// Curvature of one ball–race contact (x = rolling direction, y = across the groove).
struct ContactGeometry {
  double rx_m = 0;                // R_x: inner d(1−γ)/2, outer d(1+γ)/2 (α = 0: d(D∓d)/(2D))
  double ry_m = 0;                // R_y = f d/(2f − 1)
  double effective_radius_m = 0;  // R = (1/R_x + 1/R_y)⁻¹
  double radius_ratio = 0;        // α_r = R_y/R_x (> 1 for a ball bearing)
  double curvature_difference = 0;  // Fρ = R (1/R_x − 1/R_y), in [0, 1)
};

// The contact of a ball with the inner or the outer race of `g`, using that race's conformity.
ContactGeometry RaceContactGeometry(const BearingGeometry& g, RaceSide side);

enum class EllipticityMethod { kExact, kBreweHamrock, kHamrockSimplified };

struct Ellipticity {
  double k = 0;            // a/b, semi-axis across the groove over semi-axis along rolling
  double first_kind = 0;   // complete elliptic integral K(e) ("F" in docs/model.md)
  double second_kind = 0;  // complete elliptic integral E(e) ("ε")
  int iterations = 0;      // fixed-point iterations used (exact method; 0 for the curve fits)
};

// Complete elliptic integrals of the first and second kind, K(m) and E(m), of parameter
// m = e² (m < 1; m ≤ 0 is accepted as the analytic continuation), by the arithmetic–geometric
// mean to full double precision. K(0) = E(0) = π/2; K(0.5) = 1.854074677, E(0.5) = 1.350643881.
// m ≥ 1 gives K = +inf, E = 1.
struct CompleteEllipticIntegrals {
  double first_kind = 0;   // K(m)
  double second_kind = 0;  // E(m)
};
CompleteEllipticIntegrals ComputeCompleteEllipticIntegrals(double m);

// One step of the exact fixed-point map: k ↦ {[2F − ε(1 + Fρ)] / [ε(1 − Fρ)]}^½ with F, ε at
// e² = 1 − 1/k². Its fixed point is the exact ellipticity.
double EllipticityFixedPointMap(const ContactGeometry& c, double k);

// Exact: fixed-point iteration of EllipticityFixedPointMap, started from Brewe–Hamrock, stopped
// at a relative change below 1e-12; if that takes more than 100 iterations the last iterate is
// returned with iterations = 100. For ball-bearing contacts (α_r ≥ 10) it converges in at most
// about 21 iterations (6205: 15–16). The map has slope → 1 as α_r → 1, so nearly circular contacts
// (α_r ≲ 1.5) converge slowly and may stop at the cap with k off by up to ~1 %; an exactly
// circular one (Fρ = 0) returns k = 1, F = ε = π/2 at once (iterations = 0).
// The curve fits return their own k, F and ε (iterations = 0).
Ellipticity ComputeEllipticity(const ContactGeometry& c, EllipticityMethod method);

// K_c = π k E' √(2εR / (9F³)), N/m^1.5, so that Q = K_c δ^1.5 for this contact.
double HertzConstant(const ContactGeometry& c, const Ellipticity& e, double effective_modulus_pa);

// Hertz constants of the inner and outer contacts of one ball and of the two in series.
struct BearingContactStiffness {
  double inner_n_per_m1_5 = 0;
  double outer_n_per_m1_5 = 0;
  double combined_n_per_m1_5 = 0;  // K_b = [K_i^(−2/3) + K_o^(−2/3)]^(−3/2)
  Ellipticity inner, outer;
};
// E' from g.ball_material and g.race_material.
BearingContactStiffness ComputeContactStiffness(
    const BearingGeometry& g, EllipticityMethod method = EllipticityMethod::kExact);

// Tangent stiffness dQ/dδ of Q = K δ^1.5 at load Q: 1.5 K^(2/3) Q^(1/3), N/m (0 for Q ≤ 0).
double HertzTangentStiffness(double hertz_constant_n_per_m1_5, double load_n);

// Deflection δ = (Q/K)^(2/3), m (0 for Q ≤ 0).
double HertzDeflection(double hertz_constant_n_per_m1_5, double load_n);

}  // namespace bearingcal

#endif  // BEARINGCAL_MODEL_CONTACT_H_
