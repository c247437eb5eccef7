// Deep-groove ball bearing geometry and rolling kinematics.
//
// Notation (docs/model.md §1): Z balls of diameter d on pitch diameter D, contact angle α, shaft speed
// f_r = rpm/60, γ = (d/D) cos α. The inner race turns with the shaft, the outer race is fixed.
//
//   FTF  = ½ f_r (1 − γ)            cage (fundamental train) frequency
//   BPFO = ½ Z f_r (1 − γ)          ball pass frequency, outer race
//   BPFI = ½ Z f_r (1 + γ)          ball pass frequency, inner race
//   BSF  = (D / 2d) f_r (1 − γ²)    ball spin frequency (a ball defect strikes at 2·BSF)
//   u    = ω_s (D² − d²) / (4D)     Hamrock–Dowson mean entrainment speed (α = 0)
//
// Sources: Randall & Antoni, MSSP 25 (2011) 485–520 (frequencies); Hamrock, Fundamentals of
// Fluid Film Lubrication (1994) (entrainment speed).
//
// Example:
//   BearingGeometry g = Skf6205();
//   FaultFrequencies f = ComputeFaultFrequencies(g, 1772.0);  // f.bpfo_hz ≈ 105.87
#ifndef BEARINGCAL_MODEL_BEARING_H_
#define BEARINGCAL_MODEL_BEARING_H_

#include <string>

namespace bearingcal {

// Elastic constants of one body (ball or ring). Steel by default.
struct ElasticMaterial {
  double youngs_modulus_pa = 2.08e11;
  double poisson_ratio = 0.3;
};

// Everything about a bearing that does not change while it runs.
struct BearingGeometry {
  std::string name;
  int num_balls = 0;
  double ball_diameter_m = 0.0;
  double pitch_diameter_m = 0.0;
  double contact_angle_rad = 0.0;
  // Groove radius over ball diameter, f = r_groove / d (0.5 < f, typically 0.515–0.53).
  double inner_conformity = 0.52;
  double outer_conformity = 0.52;
  ElasticMaterial ball_material;
  ElasticMaterial race_material;

  // Inner- and outer-race contact radii measured from the bearing axis, (D ∓ d)/2.
  double InnerRaceRadius() const { return 0.5 * (pitch_diameter_m - ball_diameter_m); }
  double OuterRaceRadius() const { return 0.5 * (pitch_diameter_m + ball_diameter_m); }
  // γ = (d/D) cos α.
  double DiameterRatio() const;

  // False, with a message naming the field and the accepted range, if the geometry is unphysical.
  bool IsValid(std::string* error) const;
};

// The four characteristic defect frequencies, in Hz.
struct FaultFrequencies {
  double bpfo_hz = 0.0;
  double bpfi_hz = 0.0;
  double bsf_hz = 0.0;
  double ftf_hz = 0.0;
};

FaultFrequencies ComputeFaultFrequencies(const BearingGeometry& geometry, double shaft_rpm);

// Cage angular speed ω_c = ½ ω_s (1 − γ), rad/s.
double CageAngularSpeed(const BearingGeometry& geometry, double shaft_rpm);
// Ball spin speed relative to the cage, ω_b = ω_s (D² − d²)/(2 d D) for α = 0 (= 2π·BSF), rad/s.
double BallSpinAngularSpeed(const BearingGeometry& geometry, double shaft_rpm);
// Hamrock–Dowson mean entrainment speed from rolling kinematics, m/s.
double KinematicEntrainmentSpeed(const BearingGeometry& geometry, double shaft_rpm);
// Shaft angular speed 2π rpm/60, rad/s.
double ShaftAngularSpeed(double shaft_rpm);

// The bearings the project ships definitions of (configs/bearings/*.yaml hold the same values).
// SKF 6205-2RS JEM: the CWRU drive-end bearing.
BearingGeometry Skf6205();
// SKF 6203-2RS JEM: the CWRU fan-end bearing.
BearingGeometry Skf6203();
// Rexnord ER-16K: the SpectraQuest machine-fault-simulator bearing of the paper's second rig.
BearingGeometry Er16k();

constexpr double kInchToMeter = 0.0254;
constexpr double kStandardGravity = 9.80665;  // m/s², 1 g

}  // namespace bearingcal

#endif  // BEARINGCAL_MODEL_BEARING_H_
