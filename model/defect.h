// Local defects: where they are, how wide their angular window is, how deep a ball drops into them,
// and the shape of that drop (docs/model.md §4, decision 5).
//
// A defect of circumferential length L on a surface of radius R_s spans the angle
//   Δφ = 2 arcsin(L / (2 R_s)),   R_s = (D+d)/2 (outer race), (D−d)/2 (inner race), d/2 (ball).
// The ball centre drops by at most the chord sagitta of the ball, corrected by the sagitta of the
// mating surface (concave outer race: minus; convex inner race: plus), and never more than the
// depth:
//   H_r = min{ H, [r − √(r² − L²/4)] ∓ [R − √(R² − L²/4)] },  r = d/2.
// Within the window the drop follows a profile λ(u) = H_r·s(u/Δφ), u ∈ [0, Δφ] measured from the
// edge the ball meets first:
//   rectangular       s = 1
//   half-sine         s = sin(π ξ)
//   sine entry–flat–sine exit (entry fraction λ_e, default 0.2; S2's exit branch made continuous)
//                     s = sin(π ξ / (2λ_e)) for ξ < λ_e, 1 up to 1 − λ_e, cos(π(ξ − 1 +
//                     λ_e)/(2λ_e)) after.
// An outer-race defect is fixed in space; an inner-race defect turns with the shaft (struck at BPFI
// and carried through the load zone once per revolution); a ball defect spins with its ball and
// strikes the outer and the inner race alternately (2·BSF), carried round at the cage speed.
//
// Sources: Sawalhi & Randall MSSP 22 (2008); public Modelica bench S2 of docs/model.md (depth cap,
// window).
//
// Example:
//   DefectSpec spec;  spec.location = DefectLocation::kOuterRace;  spec.length_m = 0.007 *
//   kInchToMeter; DefectGeometry dg = ComputeDefectGeometry(spec, Skf6205());  //
//   dg.effective_depth_m ≈ 0.83 µm
#ifndef BEARINGCAL_MODEL_DEFECT_H_
#define BEARINGCAL_MODEL_DEFECT_H_

#include <string>

#include "model/bearing.h"

namespace bearingcal {

enum class DefectLocation { kNone, kOuterRace, kInnerRace, kBall };
// kEdmPit: the path of the ball's centre over a rectangular pit of length L (docs/model.md
// §12.5): a ball of radius r pivots on the entry edge, its centre dropping by
// (r − √(r² − s²)) ∓ (R − √(R² − s²)) at a distance s from the edge (R the race's radius, − for
// the concave outer race, + for the inner), until it touches the exit edge too at s = L/2 (the
// geometric cap, a slope discontinuity), then rises over the exit edge the same way.
enum class DefectProfile { kRectangular, kHalfSine, kSineEntryFlatExit, kEdmPit };

const char* DefectLocationName(DefectLocation location);
const char* DefectProfileName(DefectProfile profile);

struct DefectSpec {
  DefectLocation location = DefectLocation::kNone;
  DefectProfile profile = DefectProfile::kSineEntryFlatExit;
  // Circumferential length L of the spall (the EDM pit diameter for CWRU faults).
  double length_m = 0.0;
  // Depth H of the pit; CWRU EDM pits are 0.011 in deep, which never limits H_r for them.
  double depth_m = 0.011 * kInchToMeter;
  // Angular position: outer race, fixed angle (3π/2 = bottom of the load zone, y up); inner race,
  // angle at t = 0; ball, the spin phase at t = 0 (0 = facing the outer race).
  double angle_rad = 4.71238898038468985769;
  // λ_e of the sine-entry profile, in (0, 0.5].
  double entry_fraction = 0.2;
  // Subtract (outer) / add (inner) the sagitta of the mating race in the depth cap.
  bool race_curvature = true;

  bool IsValid(const BearingGeometry& geometry, std::string* error) const;
};

struct DefectGeometry {
  double window_rad = 0.0;         // Δφ on the defective surface
  double effective_depth_m = 0.0;  // H_r against the outer race (the race of an outer defect)
  // Ball defects only: H_r against the inner race over H_r against the outer race.
  double inner_to_outer_depth_ratio = 1.0;
  // kEdmPit: the pit length, the ball's radius and the defective race's signed radius (negative
  // for the concave outer race: its surface bends towards the ball), m.
  double pit_length_m = 0.0, ball_radius_m = 0.0, race_radius_m = 0.0;
};

DefectGeometry ComputeDefectGeometry(const DefectSpec& spec, const BearingGeometry& geometry);

// Normalised drop s(ξ) ∈ [0, 1] for ξ = u/Δφ ∈ [0, 1]; 0 outside. kEdmPit needs `geometry`
// (ComputeDefectGeometry's); the other profiles ignore it.
double DefectProfileValue(DefectProfile profile, double entry_fraction, double xi,
                          const DefectGeometry* geometry = nullptr);

// How long one ball takes to cross the defect window at this speed, seconds.
double DefectTransitTime(const DefectSpec& spec, const BearingGeometry& geometry, double shaft_rpm);

}  // namespace bearingcal

#endif  // BEARINGCAL_MODEL_DEFECT_H_
