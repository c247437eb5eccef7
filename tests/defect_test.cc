// Defect geometry (docs/model.md §4 table), profiles and when balls meet the defect.
#include "model/defect.h"

#include <cmath>

#include "gtest/gtest.h"
#include "model/dynamics.h"

namespace bearingcal {
namespace {

DefectSpec Outer(double length_in, bool race_curvature) {
  DefectSpec s;
  s.location = DefectLocation::kOuterRace;
  s.length_m = length_in * kInchToMeter;
  s.race_curvature = race_curvature;
  return s;
}

TEST(DefectGeometry, CwruTable) {
  // docs/model.md §4: L, Δφ, H_r (ball sagitta only / with the race sagitta) for the CWRU pits.
  const BearingGeometry g = Skf6205();
  const DefectGeometry a = ComputeDefectGeometry(Outer(0.007, false), g);
  EXPECT_NEAR(a.window_rad, 7.57e-3, 0.01e-3);
  EXPECT_NEAR(a.effective_depth_m, 0.995e-6, 0.005e-6);
  EXPECT_NEAR(ComputeDefectGeometry(Outer(0.007, true), g).effective_depth_m, 0.827e-6, 0.005e-6);
  EXPECT_NEAR(ComputeDefectGeometry(Outer(0.014, false), g).effective_depth_m, 3.98e-6, 0.01e-6);
  EXPECT_NEAR(ComputeDefectGeometry(Outer(0.014, true), g).effective_depth_m, 3.31e-6, 0.01e-6);
  EXPECT_NEAR(ComputeDefectGeometry(Outer(0.021, false), g).effective_depth_m, 8.97e-6, 0.01e-6);
  EXPECT_NEAR(ComputeDefectGeometry(Outer(0.021, true), g).effective_depth_m, 7.45e-6, 0.01e-6);
  EXPECT_NEAR(ComputeDefectGeometry(Outer(0.014, true), g).window_rad, 1.51e-2, 0.01e-2);
  EXPECT_NEAR(ComputeDefectGeometry(Outer(0.021, true), g).window_rad, 2.27e-2, 0.01e-2);
  // Transit at 1772 rpm: 0.102 ms and 0.205 ms.
  EXPECT_NEAR(DefectTransitTime(Outer(0.007, true), g, 1772.0), 0.102e-3, 0.001e-3);
  EXPECT_NEAR(DefectTransitTime(Outer(0.014, true), g, 1772.0), 0.205e-3, 0.001e-3);
}

TEST(DefectGeometry, DepthCapAndInnerRace) {
  const BearingGeometry g = Skf6205();
  DefectSpec s = Outer(0.014, true);
  s.depth_m = 1e-6;  // a shallow pit: the depth, not the sagitta, limits the drop
  EXPECT_DOUBLE_EQ(ComputeDefectGeometry(s, g).effective_depth_m, 1e-6);
  // An inner-race pit: the convex race adds its sagitta.
  s = Outer(0.007, true);
  s.location = DefectLocation::kInnerRace;
  const double r = 0.5 * g.ball_diameter_m, L = s.length_m, ri = g.InnerRaceRadius();
  const double expected =
      (r - std::sqrt(r * r - L * L / 4.0)) + (ri - std::sqrt(ri * ri - L * L / 4.0));
  EXPECT_NEAR(ComputeDefectGeometry(s, g).effective_depth_m, expected, 1e-15);
  EXPECT_NEAR(ComputeDefectGeometry(s, g).window_rad, 2.0 * std::asin(L / (2.0 * ri)), 1e-15);
}

TEST(DefectProfile, ShapesAreContinuousAndBounded) {
  for (DefectProfile p :
       {DefectProfile::kRectangular, DefectProfile::kHalfSine, DefectProfile::kSineEntryFlatExit}) {
    double prev = DefectProfileValue(p, 0.2, 0.0);
    for (int i = 1; i <= 10000; ++i) {
      const double v = DefectProfileValue(p, 0.2, i / 10000.0);
      EXPECT_GE(v, 0.0);
      EXPECT_LE(v, 1.0);
      if (p != DefectProfile::kRectangular) {
        EXPECT_LT(std::fabs(v - prev), 1e-3);
      }
      prev = v;
    }
  }
  // Sine entry: 0 at the edges, 1 across the flat, continuous at the corners (docs/model.md §4 fix).
  EXPECT_NEAR(DefectProfileValue(DefectProfile::kSineEntryFlatExit, 0.2, 0.0), 0.0, 1e-15);
  EXPECT_NEAR(DefectProfileValue(DefectProfile::kSineEntryFlatExit, 0.2, 0.2), 1.0, 1e-15);
  EXPECT_NEAR(DefectProfileValue(DefectProfile::kSineEntryFlatExit, 0.2, 0.5), 1.0, 1e-15);
  EXPECT_NEAR(DefectProfileValue(DefectProfile::kSineEntryFlatExit, 0.2, 0.8), 1.0, 1e-15);
  EXPECT_NEAR(DefectProfileValue(DefectProfile::kSineEntryFlatExit, 0.2, 1.0), 0.0, 1e-15);
  EXPECT_NEAR(DefectProfileValue(DefectProfile::kHalfSine, 0.2, 0.5), 1.0, 1e-15);
  EXPECT_EQ(DefectProfileValue(DefectProfile::kHalfSine, 0.2, 1.5), 0.0);
}

TEST(DefectSpec, RejectsDefectsLargerThanTheBall) {
  std::string error;
  DefectSpec s = Outer(0.5, true);  // 12.7 mm against a 7.94 mm ball
  EXPECT_FALSE(s.IsValid(Skf6205(), &error));
  EXPECT_NE(error.find("ball diameter"), std::string::npos) << error;
  s = Outer(0.007, true);
  s.entry_fraction = 0.7;
  EXPECT_FALSE(s.IsValid(Skf6205(), &error));
  EXPECT_NE(error.find("entry_fraction"), std::string::npos) << error;
  EXPECT_TRUE(Outer(0.021, true).IsValid(Skf6205(), &error)) << error;
}

// Counts the entries of any ball into the defect window over `seconds`.
int CountDefectEntries(const ModelSetup& setup, double seconds) {
  BallKinematics kin(setup, seconds);
  KinematicFrame f;
  const double dt = 2e-6;
  bool inside = false;
  int entries = 0;
  for (double t = 0.0; t < seconds; t += dt) {
    kin.Evaluate(t, &f);
    bool any = false;
    for (int j = 0; j < f.num_balls; ++j) any = any || f.defect_drop[j] > 0.0;
    if (any && !inside) ++entries;
    inside = any;
  }
  return entries;
}

ModelSetup SetupWith(DefectLocation location) {
  ModelSetup s;
  s.geometry = Skf6205();
  s.shaft_rpm = 1772.0;
  s.defect = Outer(0.007, true);
  s.defect.location = location;
  return s;
}

TEST(BallKinematics, DefectIsMetAtTheFaultFrequency) {
  const FaultFrequencies f = ComputeFaultFrequencies(Skf6205(), 1772.0);
  const double seconds = 0.5;
  EXPECT_NEAR(CountDefectEntries(SetupWith(DefectLocation::kOuterRace), seconds),
              f.bpfo_hz * seconds, 1.0);
  EXPECT_NEAR(CountDefectEntries(SetupWith(DefectLocation::kInnerRace), seconds),
              f.bpfi_hz * seconds, 1.0);
  // A ball defect meets a race twice per spin revolution.
  EXPECT_NEAR(CountDefectEntries(SetupWith(DefectLocation::kBall), seconds),
              2.0 * f.bsf_hz * seconds, 1.0);
  // With slip jitter the outer-race count stays the same on average (±1 per pass at most).
  ModelSetup jittered = SetupWith(DefectLocation::kOuterRace);
  jittered.slip_jitter_rad = 0.02;
  EXPECT_NEAR(CountDefectEntries(jittered, seconds), f.bpfo_hz * seconds, 2.0);
}

TEST(BallKinematics, BreakpointsBracketEveryPass) {
  // Sine-entry profile: 4 corners per pass.
  const ModelSetup s = SetupWith(DefectLocation::kOuterRace);
  BallKinematics kin(s, 0.2);
  const std::vector<double> b = kin.DefectBreakpoints(0.0, 0.2);
  const double passes = ComputeFaultFrequencies(Skf6205(), 1772.0).bpfo_hz * 0.2;
  EXPECT_NEAR(static_cast<double>(b.size()), 4.0 * passes, 4.0);
  // Just inside the first two breakpoints a ball is in the window; just before, none is.
  KinematicFrame f;
  auto any_drop = [&](double t) {
    kin.Evaluate(t, &f);
    double m = 0.0;
    for (int j = 0; j < f.num_balls; ++j) m = std::max(m, f.defect_drop[j]);
    return m;
  };
  EXPECT_GT(any_drop(0.5 * (b[0] + b[1])), 0.0);
  EXPECT_EQ(any_drop(b[0] - 1e-6), 0.0);
  EXPECT_NEAR(any_drop(b[1]), 1.0, 1e-6);  // end of the sine entry
}

TEST(BallKinematics, AnglesFollowTheCage) {
  ModelSetup s = SetupWith(DefectLocation::kNone);
  BallKinematics kin(s, 1.0);
  KinematicFrame f;
  const double t = 0.01234;
  kin.Evaluate(t, &f);
  const double wc = CageAngularSpeed(s.geometry, s.shaft_rpm);
  for (int j = 0; j < f.num_balls; ++j) {
    const double theta = wc * t + 2.0 * 3.14159265358979323846 * j / f.num_balls;
    EXPECT_NEAR(f.cos_theta[j], std::cos(theta), 1e-12);
    EXPECT_NEAR(f.sin_theta[j], std::sin(theta), 1e-12);
  }
  // Jitter moves each ball by at most φ_slip.
  s.slip_jitter_rad = 0.01;
  BallKinematics jittered(s, 1.0);
  KinematicFrame g;
  jittered.Evaluate(t, &g);
  for (int j = 0; j < f.num_balls; ++j) {
    const double dtheta =
        std::atan2(g.sin_theta[j] * f.cos_theta[j] - g.cos_theta[j] * f.sin_theta[j],
                   g.cos_theta[j] * f.cos_theta[j] + g.sin_theta[j] * f.sin_theta[j]);
    EXPECT_LE(std::fabs(dtheta), 0.01 + 1e-12);
  }
}

}  // namespace
}  // namespace bearingcal

namespace bearingcal {
namespace {

// The EDM pit (docs/model.md §12.5): the ball centre's drop over a 0.007 in pit in the 6205's outer
// race, against the exact relative sagitta of ball (r = 3.970 mm) and race (R = D/2 + d/2,
// 23.49 mm) over the chord 2s, s the distance to the nearer edge. Catches: the race's curvature
// added instead of subtracted, the chord taken as s (not 2s), the profile not symmetric, the
// cap (s = L/2) not at the centre, the inner race's sign.
TEST(DefectProfile, EdmPitIsTheBallCentresPathOverTheEdges) {
  const BearingGeometry g = Skf6205();
  DefectSpec spec;
  spec.location = DefectLocation::kOuterRace;
  spec.profile = DefectProfile::kEdmPit;
  spec.length_m = 0.007 * 0.0254;
  const DefectGeometry dg = ComputeDefectGeometry(spec, g);
  const double r = 0.5 * g.ball_diameter_m, R = g.OuterRaceRadius(), L = spec.length_m;
  const auto exact = [&](double s) {
    return (r - std::sqrt(r * r - s * s)) - (R - std::sqrt(R * R - s * s));
  };
  EXPECT_NEAR(dg.effective_depth_m, exact(0.5 * L), 1e-15);
  EXPECT_NEAR(dg.effective_depth_m, 0.829e-6, 0.005e-6);  // docs/model.md §9, claim 11
  for (double xi : {0.0, 0.1, 0.25, 0.4, 0.5, 0.6, 0.75, 0.9, 1.0}) {
    const double s = std::min(xi, 1.0 - xi) * L;
    EXPECT_NEAR(dg.effective_depth_m * DefectProfileValue(spec.profile, 0.2, xi, &dg), exact(s),
                1e-18)
        << xi;
  }
  // To leading order in s/r the drop is parabolic: a quarter of the cap at ξ = 1/4.
  EXPECT_NEAR(DefectProfileValue(spec.profile, 0.2, 0.25, &dg), 0.25, 1e-4);
  // A kink at the cap: rising before, falling after.
  EXPECT_LT(DefectProfileValue(spec.profile, 0.2, 0.499, &dg), 1.0);
  EXPECT_LT(DefectProfileValue(spec.profile, 0.2, 0.501, &dg), 1.0);
  EXPECT_NEAR(DefectProfileValue(spec.profile, 0.2, 0.499, &dg),
              DefectProfileValue(spec.profile, 0.2, 0.501, &dg), 1e-12);
  // The inner race is convex: its curvature adds to the drop.
  spec.location = DefectLocation::kInnerRace;
  const DefectGeometry di = ComputeDefectGeometry(spec, g);
  const double Ri = g.InnerRaceRadius();
  const double s = 0.25 * L;
  EXPECT_NEAR(di.effective_depth_m * DefectProfileValue(spec.profile, 0.2, 0.25, &di),
              (r - std::sqrt(r * r - s * s)) + (Ri - std::sqrt(Ri * Ri - s * s)), 1e-18);
}

}  // namespace
}  // namespace bearingcal
