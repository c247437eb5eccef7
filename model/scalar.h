// The scalar types the model, the signal chain and the calibration features are written for, in
// one place (as Drake's default_scalars.h): double, and the forward-mode automatic-differentiation
// type the calibration evaluates them in, ceres::Jet with kJetWidth derivative channels. The
// templates are instantiated for both in their .cc files (`template ... <Jet>`) and declared
// `extern template` in their headers, so no other file compiles a Jet instantiation.
//
// kJetWidth is the number of free parameters one derivative pass carries; a fit with more free
// parameters takes ceil(free / kJetWidth) passes, one with at most kNarrowJetWidth one pass of
// Jet4 and one with at most kMidJetWidth one pass of Jet6 (calibrate/calibration.cc,
// RecordEvaluator). All three are instantiated. The
// model itself knows nothing of the solver: Jet is only a number type with derivative parts.
//
// ScalarValue: the value part of a double or a Jet, so that branches are taken on values only
// (STYLE.md 6).
#ifndef BEARINGCAL_MODEL_SCALAR_H_
#define BEARINGCAL_MODEL_SCALAR_H_

#include "ceres/jet.h"

namespace bearingcal {

inline constexpr int kJetWidth = 8;
using Jet = ceres::Jet<double, kJetWidth>;
// The narrow Jet, for fits of at most kNarrowJetWidth free parameters: one pass that carries 4
// derivative channels instead of 8 (BM_JacobianRatio: with Jet 8 a Jacobian costs 7.4 residuals
// whether 3, 4 or 6 parameters are free).
inline constexpr int kNarrowJetWidth = 4;
using Jet4 = ceres::Jet<double, kNarrowJetWidth>;
// The middle Jet, for fits of 5 or 6 free parameters (the six-parameter fit of
// calibrate_131_six.yaml): one pass of 6 channels instead of 8.
inline constexpr int kMidJetWidth = 6;
using Jet6 = ceres::Jet<double, kMidJetWidth>;

inline double ScalarValue(double x) { return x; }

template <typename T, int N>
inline double ScalarValue(const ceres::Jet<T, N>& x) {
  return ScalarValue(x.a);
}

}  // namespace bearingcal

#endif  // BEARINGCAL_MODEL_SCALAR_H_
