// The step's fast kernels (issue 13) against the direct formulas they replaced, kept in the
// library as BallKinematics::EvaluateReference and BearingDynamics::DerivativesReference, and the
// decimator against a direct convolution:
//   - every value Evaluate writes but the ball angles' cos and sin is the reference's to the bit,
//     and those are within a few ulp of the cage angle (rotated from the frame's anchor);
//   - a frame without an anchor gets the reference's cos and sin to the bit;
//   - Derivatives (reciprocal masses) is within a few ulp of the reference (the quotients by the
//     masses; the two share the rest of their body);
//   - FirDecimator's output is the convolution of the taps with the last N samples, across many
//     wraps of its ring.
#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "gtest/gtest.h"
#include "model/bearing.h"
#include "model/decimator.h"
#include "model/defect.h"
#include "model/dynamics.h"

namespace bearingcal {
namespace {

constexpr double kPi = 3.14159265358979323846;

ModelSetup BaseSetup(DefectLocation location) {
  ModelSetup s;
  s.geometry = Skf6205();
  s.shaft_rpm = 1772.0;
  s.defect.location = location;
  s.defect.profile = DefectProfile::kSineEntryFlatExit;
  s.defect.length_m = 0.021 * kInchToMeter;
  s.defect.depth_m = 0.011 * kInchToMeter;
  s.defect.angle_rad = 1.5 * kPi;
  s.defect.entry_fraction = 0.2;
  s.initial_cage_angle_rad = 0.3;
  return s;
}

struct KinematicsCase {
  const char* name;
  ModelSetup setup;
};

std::vector<KinematicsCase> KinematicsCases() {
  std::vector<KinematicsCase> cases;
  cases.push_back({"outer race, no jitter", BaseSetup(DefectLocation::kOuterRace)});
  ModelSetup jitter = BaseSetup(DefectLocation::kOuterRace);
  jitter.slip_jitter_rad = 0.02;
  cases.push_back({"outer race, jitter", jitter});
  ModelSetup inner = BaseSetup(DefectLocation::kInnerRace);
  inner.slip_jitter_rad = 0.015;
  inner.load_zone_mask = true;
  cases.push_back({"inner race, jitter, load-zone mask", inner});
  ModelSetup ball = BaseSetup(DefectLocation::kBall);
  ball.slip_jitter_rad = 0.01;
  cases.push_back({"ball", ball});
  ModelSetup process = BaseSetup(DefectLocation::kOuterRace);
  process.slip_jitter_rad = 0.01;
  process.cage_slip = 0.01;
  process.cage_speed_sd = 0.02;
  process.cage_speed_correlation_s = 0.05;
  cases.push_back({"outer race, jitter, cage-speed process", process});
  cases.push_back({"healthy", BaseSetup(DefectLocation::kNone)});
  return cases;
}

// trig_tol: how far cos and sin of the ball angles may be from the reference's. The cage angle
// φ itself carries a rounding of an ulp of φ, which the reference's cos φ inherits and the
// rotated one does not share, so the bound is a few ulp of φ.
double TrigTolerance(const BallKinematics& kin, const ModelSetup& setup, double t) {
  const double angle = std::fabs(setup.initial_cage_angle_rad + kin.CagePhase(t));
  return 4.5e-16 * (1.0 + angle);
}

void ExpectSameFrame(const KinematicFrame& fast, const KinematicFrame& ref, double trig_tol,
                     const std::string& where) {
  ASSERT_EQ(fast.num_balls, ref.num_balls) << where;
  EXPECT_EQ(fast.time_s, ref.time_s) << where;
  for (int j = 0; j < ref.num_balls; ++j) {
    EXPECT_NEAR(fast.cos_theta[j], ref.cos_theta[j], trig_tol) << where << " ball " << j;
    EXPECT_NEAR(fast.sin_theta[j], ref.sin_theta[j], trig_tol) << where << " ball " << j;
    EXPECT_EQ(fast.defect_drop[j], ref.defect_drop[j]) << where << " ball " << j;
    EXPECT_EQ(fast.may_load[j], ref.may_load[j]) << where << " ball " << j;
  }
}

// The simulator's pattern (frames at t + h/2 and t + h, swapped each step, with coarse and fine
// steps) over 2 s, then random jumps into one frame: the anchors are used and renewed.
TEST(KernelTest, EvaluateIsTheReferenceFormula) {
  for (const KinematicsCase& c : KinematicsCases()) {
    const BallKinematics kin(c.setup, 3.0);
    KinematicFrame frames[2], ref;
    KinematicFrame* a = &frames[0];
    KinematicFrame* b = &frames[1];
    long drops = 0;
    double t = 0.0;
    for (long k = 0; t < 2.0; ++k) {
      const double h = (k / 97) % 5 == 0 ? 1.0 / 240000.0 : 1.0 / 48000.0;
      kin.Evaluate(t + 0.5 * h, a);
      kin.EvaluateReference(t + 0.5 * h, &ref);
      ExpectSameFrame(*a, ref, TrigTolerance(kin, c.setup, t + 0.5 * h),
                      std::string(c.name) + " at " + std::to_string(t));
      kin.Evaluate(t + h, b);
      kin.EvaluateReference(t + h, &ref);
      ExpectSameFrame(*b, ref, TrigTolerance(kin, c.setup, t + h),
                      std::string(c.name) + " at " + std::to_string(t + h));
      for (int j = 0; j < ref.num_balls; ++j) drops += ref.defect_drop[j] > 0.0;
      std::swap(a, b);
      t += h;
      if (HasFailure()) return;
    }
    if (c.setup.defect.location != DefectLocation::kNone) {
      EXPECT_GT(drops, 100) << c.name << ": the walk must cross the defect";
    }
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> when(0.0, 2.9);
    for (int i = 0; i < 2000; ++i) {
      const double tt = when(rng);
      kin.Evaluate(tt, a);
      kin.EvaluateReference(tt, &ref);
      ExpectSameFrame(*a, ref, TrigTolerance(kin, c.setup, tt),
                      std::string(c.name) + " jump to " + std::to_string(tt));
      KinematicFrame fresh;  // no anchor: cos and sin taken directly, the reference's bits
      kin.Evaluate(tt, &fresh);
      ExpectSameFrame(fresh, ref, 0.0, std::string(c.name) + " fresh at " + std::to_string(tt));
      if (HasFailure()) return;
    }
  }
}

TEST(KernelTest, DerivativesAreTheReferenceWithinAFewUlp) {
  ModelSetup setup = BaseSetup(DefectLocation::kOuterRace);
  setup.slip_jitter_rad = 0.01;
  for (FilmModel film : {FilmModel::kReferenceLoad, FilmModel::kExact, FilmModel::kOff}) {
    setup.film_model = film;
    ModelParameters<double> p;
    p.defect_depth_m = 2e-5;
    PreparedModel<double> prepared;
    std::string error;
    ASSERT_TRUE(PrepareModel(setup, p, 0.0, &prepared, &error)) << error;
    const BearingDynamics<double> dyn(setup, p, prepared.derived);
    const BallKinematics kin(setup, 1.0);
    std::mt19937_64 rng(11);
    std::normal_distribution<double> jiggle(0.0, 1.0);
    int touching = 0;
    for (int i = 0; i < 3000; ++i) {
      KinematicFrame frame;
      kin.Evaluate(1e-4 * i, &frame);
      StateVector<double> x = prepared.initial_state;
      for (int s = 0; s < 5; ++s) x[s] += 2e-6 * jiggle(rng);
      for (int s = 5; s < kNumStates; ++s) x[s] += 1e-2 * jiggle(rng);
      StateVector<double> fast, ref;
      ContactForces<double> ff, rf;
      dyn.Derivatives(frame, x, &fast, &ff);
      dyn.DerivativesReference(frame, x, &ref, &rf);
      for (int s = 0; s < kNumStates; ++s) {
        // One rounding of the product a·(1/m) against a/m: an ulp of the acceleration before
        // g is taken off it.
        EXPECT_NEAR(fast[s], ref[s], 4.5e-16 * (std::fabs(ref[s]) + kStandardGravity))
            << "state " << s;
      }
      EXPECT_EQ(ff.fx, rf.fx);
      EXPECT_EQ(ff.fy, rf.fy);
      EXPECT_EQ(ff.loaded_balls, rf.loaded_balls);
      EXPECT_EQ(ff.max_ball_load, rf.max_ball_load);
      touching += rf.loaded_balls > 0;
      if (HasFailure()) return;
    }
    EXPECT_GT(touching, 2500);
  }
}

TEST(KernelTest, DecimatorIsTheConvolutionOfItsLastSamples) {
  const int factor = 4;
  const std::vector<double> taps = DesignAntiAliasFilter(factor, 0.8, 70.0);
  const long n = static_cast<long>(taps.size());
  const long first = 3 * n;
  FirDecimator<double> dec(taps, factor, first);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> x;
  long outputs = 0;
  for (long i = 0; i < 40 * n; ++i) {
    x.push_back(noise(rng));
    if (!dec.Push(x.back())) continue;
    // Output k is centred on first + k·factor; its window ends at the sample just pushed.
    const long centre = first + outputs * factor;
    ASSERT_EQ(i, centre + dec.delay());
    long double direct = 0.0L, magnitude = 0.0L;
    for (long m = 0; m < n; ++m) {
      direct += static_cast<long double>(taps[m]) * x[i - n + 1 + m];
      magnitude += std::fabs(static_cast<long double>(taps[m]) * x[i - n + 1 + m]);
    }
    EXPECT_NEAR(dec.output(), static_cast<double>(direct),
                4e-16 * static_cast<double>(magnitude))
        << "output " << outputs;
    ++outputs;
  }
  EXPECT_EQ(outputs, (40 * n - 1 - dec.delay() - first) / factor + 1);
}

}  // namespace
}  // namespace bearingcal
