// Bearing kinematics against the published CWRU fault multiples and docs/model.md §1 figures.
#include "model/bearing.h"

#include <cmath>
#include <string>

#include "workflows/run_config.h"
#include "gtest/gtest.h"

namespace bearingcal {
namespace {

// Relative tolerance 0.05 % (the figure for the CWRU multiples).
void ExpectWithin(double value, double expected, double rel) {
  EXPECT_NEAR(value, expected, rel * std::fabs(expected)) << "expected " << expected;
}

TEST(FaultFrequencies, Skf6205MatchesCwruMultiples) {
  // CWRU Bearing Data Center, drive end: BPFI 5.4152, BPFO 3.5848, FTF 0.39828, (2·)BSF 4.7135.
  const FaultFrequencies f = ComputeFaultFrequencies(Skf6205(), 60.0);  // 1 Hz shaft
  ExpectWithin(f.bpfo_hz, 3.5848, 5e-4);
  ExpectWithin(f.bpfi_hz, 5.4152, 5e-4);
  ExpectWithin(f.ftf_hz, 0.39828, 5e-4);
  ExpectWithin(2.0 * f.bsf_hz, 4.7135, 5e-4);
}

TEST(FaultFrequencies, Skf6203MatchesCwruMultiples) {
  // CWRU fan end: BPFI 4.9469, BPFO 3.0530, FTF 0.3817, (2·)BSF 3.9874.
  const FaultFrequencies f = ComputeFaultFrequencies(Skf6203(), 60.0);
  ExpectWithin(f.bpfo_hz, 3.0530, 5e-4);
  ExpectWithin(f.bpfi_hz, 4.9469, 5e-4);
  ExpectWithin(f.ftf_hz, 0.3817, 5e-4);
  ExpectWithin(2.0 * f.bsf_hz, 3.9874, 5e-4);
}

TEST(FaultFrequencies, PaperOperatingPoints) {
  // docs/model.md §1: 6205 at 1772 rpm gives BPFO 105.87 Hz; ER-16K at 1500 rpm gives 89.31 Hz.
  const FaultFrequencies f = ComputeFaultFrequencies(Skf6205(), 1772.0);
  EXPECT_NEAR(f.bpfo_hz, 105.87, 0.005);
  EXPECT_NEAR(f.bpfi_hz, 159.93, 0.005);
  EXPECT_NEAR(f.ftf_hz, 11.763, 0.001);
  EXPECT_NEAR(f.bsf_hz, 69.60, 0.005);
  EXPECT_NEAR(ComputeFaultFrequencies(Er16k(), 1500.0).bpfo_hz, 89.31, 0.01);
  // The identities that tie the four together.
  EXPECT_NEAR(f.bpfo_hz, Skf6205().num_balls * f.ftf_hz, 1e-12);
  EXPECT_NEAR(f.bpfo_hz + f.bpfi_hz, Skf6205().num_balls * 1772.0 / 60.0, 1e-10);
}

TEST(Kinematics, PureRollingHasNoSliding) {
  // docs/model.md §7: with no slip both contacts roll without sliding.
  const BearingGeometry g = Skf6205();
  const double ws = ShaftAngularSpeed(1772.0);
  const double wc = CageAngularSpeed(g, 1772.0);
  const double wb = BallSpinAngularSpeed(g, 1772.0);
  const double d = g.ball_diameter_m;
  EXPECT_NEAR((ws - wc) * g.InnerRaceRadius() - wb * d / 2.0, 0.0, 1e-12);
  EXPECT_NEAR(wc * g.OuterRaceRadius() - wb * d / 2.0, 0.0, 1e-12);
  EXPECT_NEAR(wc, 73.91, 0.01);  // docs/model.md §1
}

TEST(Kinematics, EntrainmentSpeed) {
  // docs/model.md §3.1: u = ω_s (D² − d²)/(4D) = 1.736 m/s for the 6205 at 1772 rpm.
  EXPECT_NEAR(KinematicEntrainmentSpeed(Skf6205(), 1772.0), 1.736, 0.001);
}

// A 7205-like angular-contact bearing, α = 40°: 13 balls of 5/16 in (7.9375 mm) on a 38.5 mm
// pitch circle (configs/bearings/ac7205_40deg.yaml; illustrative geometry, not a catalogue
// bearing). The expected multiples of shaft speed are the closed forms evaluated outside the
// project (Python, math.cos(math.radians(40))): γ = (d/D) cos α = 0.157934487,
//   BPFO = (Z/2)(1 − γ) = 5.473426,  BPFI = (Z/2)(1 + γ) = 7.526574,
//   BSF = (D/2d)(1 − γ²) = 2.364704,  FTF = (1 − γ)/2 = 0.421033.
// Mutations they catch ([tried] = applied to a scratch copy, both or the file test failed):
//   cos α dropped in DiameterRatio [tried]   -> BPFO 5.159903, BPFI 7.840097, FTF 0.396916
//   degrees converted to radians twice, in the loader or in DiameterRatio [tried both]
//                                            -> BPFO 5.160002
//   cos(40) taken in radians (no deg->rad)  -> BPFO 7.393762, BPFI 5.606238, FTF 0.568751
//                                              (in the loader IsValid refuses 40 rad anyway)
//   cos² α instead of cos α                  -> BPFO 5.713599
// Every one is off by more than 0.5 %, so a 1e-6 relative tolerance (the printed digits) is ample.
BearingGeometry AngularContact7205Like() {
  BearingGeometry g;
  g.name = "7205-like angular contact, 40 deg";
  g.num_balls = 13;
  g.ball_diameter_m = 0.3125 * kInchToMeter;
  g.pitch_diameter_m = 38.5e-3;
  g.contact_angle_rad = 40.0 * 3.14159265358979323846 / 180.0;
  return g;
}

void ExpectAngularContactMultiples(const BearingGeometry& g) {
  const FaultFrequencies f = ComputeFaultFrequencies(g, 60.0);  // 1 Hz shaft
  ExpectWithin(f.bpfo_hz, 5.473426, 1e-6);
  ExpectWithin(f.bpfi_hz, 7.526574, 1e-6);
  ExpectWithin(f.bsf_hz, 2.364704, 1e-6);
  ExpectWithin(f.ftf_hz, 0.421033, 2e-6);
  // At 1800 rpm (30 Hz) the same multiples scale linearly.
  const FaultFrequencies f30 = ComputeFaultFrequencies(g, 1800.0);
  ExpectWithin(f30.bpfo_hz, 30.0 * 5.473426, 1e-6);
  ExpectWithin(f30.bpfi_hz, 30.0 * 7.526574, 1e-6);
  ExpectWithin(f30.bsf_hz, 30.0 * 2.364704, 1e-6);
  ExpectWithin(f30.ftf_hz, 30.0 * 0.421033, 2e-6);
  // The cage turns at 2π·FTF, the ball spins at 2π·BSF, and the entrainment speed is
  // u = ω_s (D/4)(1 − γ²) (Hamrock–Dowson mean of the ball and race speeds along the contact
  // line); at 1800 rpm 2π·30·0.0385/4·(1 − 0.157934²) = 1.769016 m/s.
  ExpectWithin(CageAngularSpeed(g, 1800.0), 2.0 * 3.14159265358979323846 * 30.0 * 0.421033, 2e-6);
  ExpectWithin(BallSpinAngularSpeed(g, 1800.0),
               2.0 * 3.14159265358979323846 * 30.0 * 2.364704, 1e-6);
  ExpectWithin(KinematicEntrainmentSpeed(g, 1800.0), 1.769016, 1e-6);
}

TEST(FaultFrequencies, AngularContact40DegreesMatchesClosedForms) {
  const BearingGeometry g = AngularContact7205Like();
  std::string error;
  ASSERT_TRUE(g.IsValid(&error)) << error;
  ExpectWithin(g.DiameterRatio(), 0.157934487, 1e-8);
  ExpectAngularContactMultiples(g);
  // The same bearing at α = 0 is a different bearing: the contact angle must matter.
  BearingGeometry radial = g;
  radial.contact_angle_rad = 0.0;
  EXPECT_GT(ComputeFaultFrequencies(radial, 60.0).bpfi_hz, 7.8);
}

TEST(FaultFrequencies, AngularContactBearingFileIsReadInDegrees) {
  // configs/bearings/ac7205_40deg.yaml says contact_angle_deg: 40. The loader must convert it to
  // radians once: a missing or doubled conversion gives the BPFO 7.3938 or 5.1600 listed above.
  BearingGeometry g;
  std::string error;
  ASSERT_TRUE(LoadBearingFile(std::string(BEARINGCAL_SOURCE_DIR) +
                                  "/configs/bearings/ac7205_40deg.yaml",
                              &g, &error))
      << error;
  EXPECT_NEAR(g.contact_angle_rad, 0.69813170079773180, 1e-15);
  EXPECT_EQ(g.num_balls, 13);
  EXPECT_NEAR(g.ball_diameter_m, 7.9375e-3, 1e-15);
  EXPECT_NEAR(g.pitch_diameter_m, 38.5e-3, 1e-15);
  ExpectAngularContactMultiples(g);
}

TEST(BearingGeometry, RejectsUnphysicalGeometry) {
  std::string error;
  EXPECT_TRUE(Skf6205().IsValid(&error)) << error;
  BearingGeometry g = Skf6205();
  g.pitch_diameter_m = 0.5 * g.ball_diameter_m;
  EXPECT_FALSE(g.IsValid(&error));
  EXPECT_NE(error.find("pitch diameter"), std::string::npos) << error;
  g = Skf6205();
  g.num_balls = 20;  // 20 balls of 7.94 mm do not fit on a 39 mm pitch circle
  EXPECT_FALSE(g.IsValid(&error));
  EXPECT_NE(error.find("do not fit"), std::string::npos) << error;
  g = Skf6205();
  g.inner_conformity = 0.49;
  EXPECT_FALSE(g.IsValid(&error));
  EXPECT_NE(error.find("conformity"), std::string::npos) << error;
}

}  // namespace
}  // namespace bearingcal
