// The amplitude gap explained by mechanism (docs/model.md §12.6): how much of the change of a
// record's gap, from the nominal model to the calibrated one, each physical mechanism makes, and
// how sure that share is.
//
// Mechanisms. Each free parameter belongs to one mechanism, named in the words of the question the
// paper leaves open (MechanismOf, unless FreeParameter::mechanism names another): the path's stiffness (mode and resonator frequencies, shaft and
// pedestal stiffness), damping (damping ratios and coefficients, the contact loss factor), the
// effective mass (modal masses at the sensor, pedestal and resonator mass), the Hertz contact
// (stiffness, clearance), friction, the defect's geometry, the load, and the sensor gain (not
// physics: a diagnostic).
//
// Shares. The value of a set S of mechanisms is the gap g(S) (RMS over the line levels, dB) with
// the parameters of S at their fitted values and the others nominal. The share of mechanism i is
// its Shapley value, the change it makes averaged over every order of switching the mechanisms on:
//
//   φ_i = Σ_{S ⊆ M∖{i}} |S|! (G − |S| − 1)! / G! · [g(S ∪ {i}) − g(S)],   Σ_i φ_i = g(M) − g(∅),
//
// so the shares add up to calibrated minus nominal gap exactly, whatever the interactions, and do
// not depend on an order (2^G gap evaluations). Above kMaxShapleyMechanisms the shares are
// ordered instead (switched on in the order of the parameters; G + 1 evaluations) and say so.
//
// Uncertainty. The fitted solver variables are drawn D times from N(ẑ, C), C the fit's covariance
// of z (calibrate/uncertainty.h), each draw clamped to the bounds; the shares and the calibrated
// gap are recomputed for each draw, and their standard deviation over the draws, times
// √covariance_inflation, is reported. The calibration gives inflation k = max(1, reduced χ²): a
// misfit far above the noise widens the spread as std_error_scaled widens the errors. The draws
// are taken at C, not k·C, because near the optimum the spread is linear in the scale and draws
// √k wider leave the region where that holds (a Monte-Carlo delta method). The nominal model has
// no uncertainty here; the measured levels' own noise is in the fit's σ, not in these figures.
#ifndef BEARINGCAL_CALIBRATE_GAP_ATTRIBUTION_H_
#define BEARINGCAL_CALIBRATE_GAP_ATTRIBUTION_H_

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "calibrate/parameters.h"

namespace bearingcal {

// Above this many mechanisms the attribution is ordered, not order-averaged.
inline constexpr int kMaxShapleyMechanisms = 6;

// "stiffness", "damping", "effective mass", "contact", "friction", "defect geometry", "load",
// "sensor gain (not physics)", "measurement background (not physics)": the default mechanism of
// a parameter.
std::string MechanismOf(ParameterId id);
// Every mechanism name, in the order above: what FreeParameter::mechanism may say.
const std::vector<std::string>& MechanismNames();

struct MechanismShare {
  std::string mechanism;
  std::vector<std::string> parameters;  // the free parameters it holds, in the config's order
  double share_db = 0;                  // change of the RMS gap it makes (negative: it closes it)
  double share_sd_db = std::numeric_limits<double>::quiet_NaN();  // over the draws
};

struct GapAttribution {
  std::string method;  // "order-averaged (Shapley)" or "ordered (parameter order)"
  double nominal_gap_db = std::numeric_limits<double>::quiet_NaN();
  double calibrated_gap_db = std::numeric_limits<double>::quiet_NaN();
  double calibrated_gap_sd_db = std::numeric_limits<double>::quiet_NaN();
  std::vector<MechanismShare> shares;  // in the order mechanisms first appear among the parameters
  int draws = 0;                       // draws that succeeded (0: no uncertainty)
  int draws_failed = 0;                // draws whose model evaluation failed (left out)
  double sd_scale = 1.0;               // √covariance_inflation, applied to the draws' spreads
};

struct AttributionOptions {
  int draws = 16;  // 0: shares only
  unsigned seed = 1;
  double covariance_inflation = 1.0;  // k: the spreads are √k times those of the draws at C
  int threads = 1;
};

// The gap (dB) at physical values of the free parameters; false if the model fails there.
using GapFunction = std::function<bool(const std::vector<double>& values, double* gap_db)>;

// Attribution of g(fitted) − g(nominal) (physical values of `free`) to the mechanisms.
// z_covariance: n × n row-major covariance of the solver variables, or empty (no draws). False
// with a message if the gap cannot be evaluated at the nominal, the fitted or an intermediate
// point, or the sizes disagree.
bool AttributeGap(const GapFunction& gap, const std::vector<FreeParameter>& free,
                  const std::vector<double>& nominal, const std::vector<double>& fitted,
                  const std::vector<double>& z_covariance, const AttributionOptions& options,
                  GapAttribution* out, std::string* error);

}  // namespace bearingcal

#endif  // BEARINGCAL_CALIBRATE_GAP_ATTRIBUTION_H_
