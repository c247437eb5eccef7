// Static equilibrium and the equations of motion against hand calculations and docs/model.md figures.
#include "model/dynamics.h"

#include <cmath>

#include "gtest/gtest.h"
#include "model/ehl.h"

namespace bearingcal {
namespace {

ModelSetup DrySetup() {
  ModelSetup s;
  s.geometry = Skf6205();
  s.shaft_rpm = 1772.0;
  s.film_model = FilmModel::kOff;
  s.gravity = false;
  // Ball 1 at the bottom of the bearing (θ = 270°), as in the docs/model.md §2 static check.
  s.initial_cage_angle_rad = 1.5 * 3.14159265358979323846;
  return s;
}

ModelParameters<double> DryParams() {
  ModelParameters<double> p;
  p.radial_clearance_m = 0.0;
  p.friction_coefficient = 0.0;
  p.contact_loss_factor = 0.0;
  p.contact_stiffness_n_per_m1_5 = 9.3e9;
  return p;
}

TEST(StaticEquilibrium, LinearCaseWithoutContact) {
  // A clearance the shaft never closes: each mass hangs on its own spring. Hand calculation:
  //   y_s = −(W + m_s g)/k_s,  y_p = −(m_p + m_r) g / k_p,  y_b = y_p − m_r g / k_r.
  ModelSetup s = DrySetup();
  s.gravity = true;
  s.load_mode = LoadMode::kShaftForce;
  ModelParameters<double> p = DryParams();
  p.radial_clearance_m = 1e-3;
  p.radial_load_n = 100.0;
  PreparedModel<double> pm;
  std::string error;
  ASSERT_TRUE(PrepareModel(s, p, 0.0, &pm, &error)) << error;
  const double g = kStandardGravity;
  EXPECT_NEAR(pm.initial_state[kYs], -(100.0 + p.shaft_mass_kg * g) / p.shaft_stiffness_n_per_m,
              1e-15);
  const double yp = -(p.pedestal_mass_kg + p.resonator_mass_kg) * g / p.pedestal_stiffness_n_per_m;
  EXPECT_NEAR(pm.initial_state[kYp], yp, 1e-15);
  EXPECT_NEAR(pm.initial_state[kYb], yp - p.resonator_mass_kg * g / p.resonator_stiffness_n_per_m,
              1e-15);
  EXPECT_EQ(pm.initial_state[kXs], 0.0);
  EXPECT_NEAR(pm.bearing_load_n, 0.0, 1e-12);
  EXPECT_EQ(pm.loaded_balls, 0);
}

TEST(StaticEquilibrium, HertzStaticCheck) {
  // docs/model.md §2: W = 500 N through the bearing, zero clearance, K_b = 9.3e9 N/m^1.5, a ball at the
  // bottom: Q_max = 244 N (Stribeck's 5W/Z = 278 N) and a radial deflection of 8.8 µm.
  PreparedModel<double> pm;
  std::string error;
  ASSERT_TRUE(PrepareModel(DrySetup(), DryParams(), 0.0, &pm, &error)) << error;
  EXPECT_NEAR(pm.bearing_load_n, 500.0, 1e-9);
  EXPECT_NEAR(pm.max_ball_load_n, 244.0, 2.0);
  const double deflection = -(pm.initial_state[kYs] - pm.initial_state[kYp]);
  EXPECT_NEAR(deflection, 8.8e-6, 0.05e-6);
  // Closed form for the bottom ball: Q = K δ^{3/2}.
  EXPECT_NEAR(pm.max_ball_load_n, 9.3e9 * std::pow(deflection, 1.5), 1e-6);
}

TEST(StaticEquilibrium, IsAnEquilibriumOfTheDynamics) {
  // With the film, clearance, friction and gravity on, every acceleration vanishes at the start.
  ModelSetup s = DrySetup();
  s.gravity = true;
  s.film_model = FilmModel::kReferenceLoad;
  s.entrainment_speed_m_s = 3.0;
  ModelParameters<double> p = DryParams();
  p.radial_clearance_m = 5e-6;
  p.friction_coefficient = 0.02;
  p.contact_loss_factor = 0.05;
  for (LoadMode mode : {LoadMode::kBearingLoad, LoadMode::kShaftForce}) {
    s.load_mode = mode;
    p.radial_load_n = mode == LoadMode::kBearingLoad ? 500.0 : 4000.0;
    PreparedModel<double> pm;
    std::string error;
    ASSERT_TRUE(PrepareModel(s, p, 0.0, &pm, &error)) << error;
    BallKinematics kin(s, 0.0);
    KinematicFrame f;
    kin.Evaluate(0.0, &f);
    BearingDynamics<double> dyn(s, p, pm.derived);
    StateVector<double> d;
    ContactForces<double> forces;
    dyn.Derivatives(f, pm.initial_state, &d, &forces);
    for (int i = kVxs; i <= kVyb; ++i) EXPECT_NEAR(d[i], 0.0, 1e-6) << "state " << i;
    if (mode == LoadMode::kBearingLoad) {
      EXPECT_NEAR(-forces.fy, 500.0, 1e-6);
    }
    // The bearing force recomputed here from docs/model.md §5 with the prepared constants: each loaded
    // ball carries Q_j = K δ_j^{3/2}, δ_j = Δx cos θ_j + Δy sin θ_j − c + h_film (velocities are
    // zero, so no contact damping), and the friction μQ_j acts on the pedestal along the shaft's
    // surface motion, the tangent (−sin θ_j, cos θ_j) for θ increasing with the shaft.
    // Catches: friction with the wrong sign (−μQ), applied along the normal, or μ mis-scaled.
    // Tried on a scratch copy: the friction reversed in Derivatives and StaticContact alike
    // (f_x = −3.04 N) fails this, the sign and the level checks; the old |f_x| window passed it.
    const double dx = pm.initial_state[kXs] - pm.initial_state[kXp];
    const double dy = pm.initial_state[kYs] - pm.initial_state[kYp];
    double fx = 0.0, fy = 0.0, friction_x = 0.0, kxx = 0.0;
    for (int j = 0; j < f.num_balls; ++j) {
      const double delta = dx * f.cos_theta[j] + dy * f.sin_theta[j] - p.radial_clearance_m +
                           pm.derived.film_thickness_m;
      if (delta <= 0.0) continue;
      const double q = pm.derived.contact_constant * std::pow(delta, 1.5);
      fx += q * (f.cos_theta[j] - 0.02 * f.sin_theta[j]);
      fy += q * (f.sin_theta[j] + 0.02 * f.cos_theta[j]);
      friction_x -= 0.02 * q * f.sin_theta[j];
      kxx += 1.5 * pm.derived.contact_constant * std::sqrt(delta) * f.cos_theta[j] * f.cos_theta[j];
    }
    EXPECT_NEAR(forces.fx, fx, 1e-9 * std::fabs(fy));
    EXPECT_NEAR(forces.fy, fy, 1e-9 * std::fabs(fy));
    // Sign: the loaded balls sit at the bottom (sin θ < 0), where the shaft surface moves in +x;
    // the friction drags the pedestal that way (f_x > 0) and the shaft the other (x_s < 0).
    EXPECT_GT(forces.fx, 0.0);
    EXPECT_LT(pm.initial_state[kXs], 0.0);
    EXPECT_GT(pm.initial_state[kXp], 0.0);
    // Level, from a linear-response argument: the friction alone, Σ μ Q_j (−sin θ_j) ≈ μ W,
    // pushes the rings apart by Δx = −f_x (1/k_s + 1/k_p), which brings a restoring Hertz force
    // k_xx Δx (k_xx = Σ k_t cos² θ_j, the tangent stiffness in x), so
    //   f_x = F_friction / (1 + k_xx (1/k_s + 1/k_p)).
    // The ball set (ball 1 at 270°) is symmetric about the y axis, so there is no other x force.
    // Measured: F_friction = 9.997 N against μ·W = 10 N (the friction's own y part, μQ cos θ,
    // shifts the loads by 3e-4), f_x = 3.040 N (2.827 N with the shaft force), the formula within
    // 4e-5 (Δx ≈ 0.2 µm against δ of µm: the Hertz law is close to linear over it); 1e-3 allows
    // for both. The old check accepted anything from 0.2 to 2 μW of either sign.
    // Catches: a friction force μQ that the equilibrium solver leaves out (f_x = 0), one that
    // the x stiffness does not resist (f_x = F_friction, 3.3× too large), μ mis-scaled.
    const double compliance_x = 1.0 / p.shaft_stiffness_n_per_m + 1.0 / p.pedestal_stiffness_n_per_m;
    EXPECT_NEAR(friction_x / (0.02 * -forces.fy), 1.0, 1e-3);
    EXPECT_NEAR(forces.fx / (friction_x / (1.0 + kxx * compliance_x)), 1.0, 1e-3);
  }
}

TEST(StaticEquilibrium, LoadPathPitfall) {
  // docs/model.md §5: with k_s = 7.42e7 grounding the shaft, W = 500 N on the shaft puts only ≈ 58 N
  // (12 %) through the bearing at zero clearance, ≈ 9 N at 5 µm and none at 10 µm.
  ModelSetup s = DrySetup();
  s.load_mode = LoadMode::kShaftForce;
  ModelParameters<double> p = DryParams();
  p.radial_load_n = 500.0;
  const double clearances[] = {0.0, 5e-6, 10e-6};
  const double expected[] = {58.0, 9.0, 0.0};
  // The exact figure, solved here independently: no friction, film or gravity, ball 1 at the
  // bottom, so the ball set is symmetric about the y axis and the rings move only in y. With the
  // rings approaching by Δ (shaft down relative to the pedestal), the bearing carries
  //   F(Δ) = Σ_j K max(0, −Δ sin θ_j − c)^{3/2} (−sin θ_j),
  // and the shaft (k_s y_s = F − W) and pedestal (k_p y_p = −F) springs close the loop:
  //   Δ = y_p − y_s = (W − F(Δ))/k_s − F(Δ)/k_p,
  // monotone in Δ, solved by bisection to 1e-18 m. For c = 10 µm the free shaft sag W/k_s =
  // 6.74 µm never reaches the balls, so F = 0 exactly.
  // Catches: a clearance subtracted twice or not at all (0 → 9, 9 → 0 or 58 N), the shaft
  // force put on the pedestal, k_p left out of the load path, K mis-scaled. Tried on a scratch
  // copy: the contact constant 10 % low in PrepareModel gives 56.72 and 8.82 N, inside the old
  // ±3 N, and fails here.
  auto solve = [&](double c) {
    BallKinematics kin(s, 0.0);
    KinematicFrame f;
    kin.Evaluate(0.0, &f);
    auto force = [&](double delta) {
      double total = 0.0;
      for (int j = 0; j < f.num_balls; ++j) {
        const double overlap = -delta * f.sin_theta[j] - c;
        if (overlap > 0.0) total += 9.3e9 * std::pow(overlap, 1.5) * (-f.sin_theta[j]);
      }
      return total;
    };
    double lo = 0.0, hi = 500.0 / p.shaft_stiffness_n_per_m;
    for (int it = 0; it < 200 && hi - lo > 1e-18; ++it) {
      const double mid = 0.5 * (lo + hi);
      const double g = mid - (500.0 - force(mid)) / p.shaft_stiffness_n_per_m +
                       force(mid) / p.pedestal_stiffness_n_per_m;
      (g > 0.0 ? hi : lo) = mid;
    }
    return force(0.5 * (lo + hi));
  };
  for (int i = 0; i < 3; ++i) {
    p.radial_clearance_m = clearances[i];
    PreparedModel<double> pm;
    std::string error;
    ASSERT_TRUE(PrepareModel(s, p, 0.0, &pm, &error)) << error;
    const double exact = solve(clearances[i]);
    // The Newton solver stops at a force residual below 1e-9 N; 1e-6 N leaves room for it.
    EXPECT_NEAR(pm.bearing_load_n, exact, 1e-6) << "clearance " << clearances[i];
    // docs/model.md §5 rounds to whole newtons (exact: 58.172, 9.282 and 0 N).
    EXPECT_NEAR(pm.bearing_load_n, expected[i], 0.5) << "clearance " << clearances[i];
  }
  EXPECT_EQ(solve(10e-6), 0.0);
}

TEST(StaticEquilibrium, FilmConsumesClearance) {
  // docs/model.md §3.4: the film enters δ with a plus sign, so at a given bearing load the rings sit
  // closer by about h_i + h_o; the effective constant is ≈ 0.991 K_b at 500 N (u = 3 m/s).
  ModelSetup s = DrySetup();
  s.entrainment_speed_m_s = 3.0;
  ModelParameters<double> p = DryParams();
  p.radial_clearance_m = 5e-6;
  PreparedModel<double> dry, wet;
  std::string error;
  ASSERT_TRUE(PrepareModel(s, p, 0.0, &dry, &error)) << error;
  s.film_model = FilmModel::kReferenceLoad;
  ASSERT_TRUE(PrepareModel(s, p, 0.0, &wet, &error)) << error;
  const double h = wet.derived.film_thickness_m;
  EXPECT_NEAR(h, 0.79e-6, 0.05e-6);  // h_min,i + h_min,o ≈ 0.79 µm at ≈ 250 N per ball
  const double dy_dry = dry.initial_state[kYs] - dry.initial_state[kYp];
  const double dy_wet = wet.initial_state[kYs] - wet.initial_state[kYp];
  EXPECT_NEAR(dy_wet - dy_dry, h, 0.1e-6);
  // K_eff = K_b (k_ball/k_Hertz)^{3/2} at the reference load (docs/model.md §3.4 (b)); 0.991 at 500 N,
  // a little lower at the ≈ 330 N the largest ball carries here.
  const BallStiffness bs = ComputeBallStiffness(s.geometry, s.lubricant, 3.0, wet.max_ball_load_n,
                                                FilmFormula::kMinimum);
  EXPECT_NEAR(wet.derived.contact_constant / p.contact_stiffness_n_per_m1_5,
              std::pow(bs.comprehensive_n_per_m / bs.hertz_only_n_per_m, 1.5), 2e-3);
  EXPECT_GT(wet.derived.contact_constant / p.contact_stiffness_n_per_m1_5, 0.98);
  // The exact film model: lightly loaded balls have a thicker film (h ∝ Q^−0.073), so they carry
  // a little more and the rings approach ≈ 0.1 µm less than with the reference-load film.
  s.film_model = FilmModel::kExact;
  PreparedModel<double> exact;
  ASSERT_TRUE(PrepareModel(s, p, 0.0, &exact, &error)) << error;
  const double dy_exact = exact.initial_state[kYs] - exact.initial_state[kYp];
  EXPECT_GT(dy_exact, dy_wet);
  EXPECT_LT(dy_exact - dy_wet, 0.2 * h);
}

TEST(StaticEquilibrium, UnreachableLoadIsReported) {
  ModelParameters<double> p = DryParams();
  p.shaft_mass_kg = -1.0;
  PreparedModel<double> pm;
  std::string error;
  EXPECT_FALSE(PrepareModel(DrySetup(), p, 0.0, &pm, &error));
  EXPECT_NE(error.find("shaft mass"), std::string::npos) << error;
}

}  // namespace
}  // namespace bearingcal
