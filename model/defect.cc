#include "model/defect.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "glog/logging.h"

namespace bearingcal {
namespace {
constexpr double kPi = 3.14159265358979323846;

double Sagitta(double radius, double chord) {
  const double half = 0.5 * chord;
  return radius - std::sqrt(std::max(0.0, radius * radius - half * half));
}

double SurfaceRadius(DefectLocation location, const BearingGeometry& g) {
  switch (location) {
    case DefectLocation::kOuterRace:
      return g.OuterRaceRadius();
    case DefectLocation::kInnerRace:
      return g.InnerRaceRadius();
    case DefectLocation::kBall:
      return 0.5 * g.ball_diameter_m;
    case DefectLocation::kNone:
      break;
  }
  return 0.0;
}
}  // namespace

const char* DefectLocationName(DefectLocation location) {
  switch (location) {
    case DefectLocation::kNone:
      return "none";
    case DefectLocation::kOuterRace:
      return "outer_race";
    case DefectLocation::kInnerRace:
      return "inner_race";
    case DefectLocation::kBall:
      return "ball";
  }
  return "?";
}

const char* DefectProfileName(DefectProfile profile) {
  switch (profile) {
    case DefectProfile::kRectangular:
      return "rectangular";
    case DefectProfile::kHalfSine:
      return "half_sine";
    case DefectProfile::kSineEntryFlatExit:
      return "sine_entry";
    case DefectProfile::kEdmPit:
      return "edm_pit";
  }
  return "?";
}

bool DefectSpec::IsValid(const BearingGeometry& g, std::string* error) const {
  if (location == DefectLocation::kNone) return true;
  std::ostringstream msg;
  const double d = g.ball_diameter_m;
  if (!(length_m > 0.0) || !std::isfinite(length_m)) {
    msg << "defect length must be positive (got " << length_m << " m); give e.g. length_in: 0.007";
  } else if (length_m >= d) {
    msg << "defect length " << length_m * 1e3 << " mm is not smaller than the ball diameter "
        << d * 1e3 << " mm: a ball cannot drop into a defect wider than itself (L < d is required)";
  } else if (location != DefectLocation::kBall &&
             length_m >=
                 2.0 * SurfaceRadius(location, g) * std::sin(0.5 * 2.0 * kPi / g.num_balls)) {
    msg << "defect length " << length_m * 1e3
        << " mm exceeds the ball spacing on the race; this model holds one ball in a defect at a "
           "time";
  } else if (!(depth_m > 0.0) || !std::isfinite(depth_m)) {
    msg << "defect depth must be positive (got " << depth_m << " m)";
  } else if (depth_m > 0.5 * d) {
    msg << "defect depth " << depth_m * 1e3 << " mm is larger than the ball radius";
  } else if (!(entry_fraction > 0.0 && entry_fraction <= 0.5)) {
    msg << "defect entry_fraction must lie in (0, 0.5] (got " << entry_fraction << ")";
  } else if (!std::isfinite(angle_rad)) {
    msg << "defect angle must be finite";
  } else {
    return true;
  }
  if (error != nullptr) *error = msg.str();
  return false;
}

DefectGeometry ComputeDefectGeometry(const DefectSpec& spec, const BearingGeometry& g) {
  DefectGeometry out;
  if (spec.location == DefectLocation::kNone) return out;
  const double L = spec.length_m;
  const double r = 0.5 * g.ball_diameter_m;
  const double ball_drop = Sagitta(r, L);
  const double outer_sag = spec.race_curvature ? Sagitta(g.OuterRaceRadius(), L) : 0.0;
  const double inner_sag = spec.race_curvature ? Sagitta(g.InnerRaceRadius(), L) : 0.0;
  const double radius = SurfaceRadius(spec.location, g);
  out.window_rad = 2.0 * std::asin(std::min(1.0, L / (2.0 * radius)));
  out.pit_length_m = L;
  out.ball_radius_m = r;
  out.race_radius_m = !spec.race_curvature ? 0.0
                      : spec.location == DefectLocation::kOuterRace ? -g.OuterRaceRadius()
                      : spec.location == DefectLocation::kInnerRace ? g.InnerRaceRadius()
                                                                    : -g.OuterRaceRadius();
  switch (spec.location) {
    case DefectLocation::kOuterRace:
      out.effective_depth_m = std::min(spec.depth_m, ball_drop - outer_sag);
      break;
    case DefectLocation::kInnerRace:
      out.effective_depth_m = std::min(spec.depth_m, ball_drop + inner_sag);
      break;
    case DefectLocation::kBall: {
      // A pit on the ball: the race surface reaches into it by the relative-curvature sagitta.
      const double against_outer = std::min(spec.depth_m, ball_drop - outer_sag);
      const double against_inner = std::min(spec.depth_m, ball_drop + inner_sag);
      out.effective_depth_m = against_outer;
      out.inner_to_outer_depth_ratio = against_inner / against_outer;
      break;
    }
    case DefectLocation::kNone:
      break;
  }
  return out;
}

double DefectProfileValue(DefectProfile profile, double entry_fraction, double xi,
                          const DefectGeometry* geometry) {
  if (!(xi >= 0.0 && xi <= 1.0)) return 0.0;
  switch (profile) {
    case DefectProfile::kEdmPit: {
      CHECK(geometry != nullptr) << "the EDM-pit profile needs the defect geometry";
      // The ball's centre at distance s from the nearer edge; the relative sagitta of ball and
      // race over the chord 2s, normalised by its value at s = L/2.
      const double L = geometry->pit_length_m;
      const auto drop = [&](double s) {
        const double race = geometry->race_radius_m;
        const double ball = Sagitta(geometry->ball_radius_m, 2.0 * s);
        if (race == 0.0) return ball;
        return race < 0.0 ? ball - Sagitta(-race, 2.0 * s) : ball + Sagitta(race, 2.0 * s);
      };
      const double peak = drop(0.5 * L);
      if (!(peak > 0.0)) return 0.0;
      return drop(std::min(xi, 1.0 - xi) * L) / peak;
    }
    case DefectProfile::kRectangular:
      return 1.0;
    case DefectProfile::kHalfSine:
      return std::sin(kPi * xi);
    case DefectProfile::kSineEntryFlatExit: {
      const double e = entry_fraction;
      if (xi < e) return std::sin(0.5 * kPi * xi / e);
      if (xi <= 1.0 - e) return 1.0;
      return std::cos(0.5 * kPi * (xi - (1.0 - e)) / e);
    }
  }
  return 0.0;
}

double DefectTransitTime(const DefectSpec& spec, const BearingGeometry& g, double shaft_rpm) {
  const DefectGeometry dg = ComputeDefectGeometry(spec, g);
  const double wc = CageAngularSpeed(g, shaft_rpm);
  const double ws = ShaftAngularSpeed(shaft_rpm);
  switch (spec.location) {
    case DefectLocation::kOuterRace:
      return dg.window_rad / wc;
    case DefectLocation::kInnerRace:
      return dg.window_rad / (ws - wc);
    case DefectLocation::kBall:
      return dg.window_rad / BallSpinAngularSpeed(g, shaft_rpm);
    case DefectLocation::kNone:
      break;
  }
  return 0.0;
}

}  // namespace bearingcal
