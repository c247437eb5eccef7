// The transfer path from the bearing to the accelerometer as a sum of structural modes
// (docs/model.md §12.1): the housing's response to the force the bearing puts into it, by modal
// superposition. Mode k has a natural frequency f_k, a damping ratio ζ_k and an effective modal
// mass m_k at the sensor (kg: the mass that, on a spring of the mode's frequency, would give the
// same acceleration at the sensor per newton at the bearing). Its accelerance is
//
//   A_k(ω) = a/F = (−ω² / m_k) / (ω_k² − ω² + 2 i ζ_k ω_k ω),     A(ω) = Σ_k A_k(ω),
//
// which tends to 1/m_k above the mode (the mass line) and to −ω²/(m_k ω_k²) below it (the
// stiffness line); at ω_k it is i/(2 ζ_k m_k). The sensor reads a(t) = Σ_k s_k a_k(t), where
//
//   ẍ_k + 2 ζ_k ω_k ẋ_k + ω_k² x_k = F(t) / m_k,     a_k = ẍ_k,
//
// and s_k = ±1 is the sign of the mode's modal constant: a point (collocated) FRF has every
// s_k = +1, a transfer FRF, such as the bearing-to-sensor path, may have either, so that the mass
// lines of opposite-sign modes cancel and the response falls above the modes (A(ω) = Σ s_k A_k(ω)).
// The sign is fixed by the run config (sensor.path_modes[k].sign), not calibrated.
//
// The path is one-way: the housing's modes are driven by the bearing force and do not act back on
// the bearing's 5 degrees of freedom (their masses are the housing's, not the pedestal's).
//
// Discretisation. Each mode is advanced exactly over a step h for a force that varies linearly
// within it (first-order hold): with σ = ζω, ω_d = ω√(1 − ζ²) and r = (F_1 − F_0)/h, the
// particular solution is x_p(s) = (F_0 + r s)/ω² − 2σ r/ω⁴, v_p = r/ω², and
//   z(h) = Φ(h) (z(0) − z_p(0)) + z_p(h),   Φ the homogeneous transition matrix.
// The only error is that of the linear interpolation of F between the samples it is given
// (the simulator's filter grid, ≥ 2 samples per output period), O((ω h)²) on the response.
// Any scalar type (double or Jet): the derivatives with respect to f_k, ζ_k and m_k are exact.
#ifndef BEARINGCAL_MODEL_TRANSFER_PATH_H_
#define BEARINGCAL_MODEL_TRANSFER_PATH_H_

#include <array>
#include <cmath>

#include "model/scalar.h"

namespace bearingcal {

// At most this many modes in a path.
inline constexpr int kMaxPathModes = 4;

template <typename T>
struct PathMode {
  T frequency_hz = T(3000.0);
  T damping_ratio = T(0.02);
  T modal_mass_kg = T(1.0);
  // The sign of the modal constant, +1 or −1 (a fixed choice of the model, not a parameter).
  int sign = 1;
};

// The modes of a path, advanced sample by sample.
template <typename T>
class ModalPath {
 public:
  // `modes[0 … count)` with 0 < ζ < 1, f > 0, m > 0 and sign ±1 (checked by the caller);
  // `step_s` is the spacing of the force samples.
  ModalPath(const PathMode<T>* modes, int count, double step_s) : count_(count), h_(step_s) {
    using std::cos;
    using std::exp;
    using std::sin;
    using std::sqrt;
    for (int k = 0; k < count_; ++k) {
      Mode& m = mode_[k];
      const T omega = T(2.0 * M_PI) * modes[k].frequency_hz;
      m.omega2 = omega * omega;
      m.sigma = modes[k].damping_ratio * omega;
      const T omega_d = omega * sqrt(T(1.0) - modes[k].damping_ratio * modes[k].damping_ratio);
      const T e = exp(-m.sigma * T(h_));
      const T c = cos(omega_d * T(h_));
      const T s = sin(omega_d * T(h_));
      m.p11 = e * (c + m.sigma / omega_d * s);
      m.p12 = e * s / omega_d;
      m.p21 = -e * m.omega2 / omega_d * s;
      m.p22 = e * (c - m.sigma / omega_d * s);
      m.inv_mass = T(static_cast<double>(modes[k].sign)) / modes[k].modal_mass_kg;  // s_k/m_k
    }
  }

  // Every mode at rest under the constant force f (x = f/ω², v = 0): no start-up ringing.
  void Reset(const T& f) {
    for (int k = 0; k < count_; ++k) {
      mode_[k].x = f / mode_[k].omega2;
      mode_[k].v = T(0.0);
    }
    force_ = f;
    started_ = true;
  }

  // Advances one step to the force `f` (linear from the previous one) and returns the sensor's
  // acceleration Σ s_k a_k, m/s². The first call starts at rest under `f` (Reset) and returns 0.
  T Push(const T& f) {
    if (!started_) {
      Reset(f);
      return T(0.0);
    }
    const T rate = (f - force_) / T(h_);
    T a(0.0);
    for (int k = 0; k < count_; ++k) {
      Mode& m = mode_[k];
      const T inv_w2 = T(1.0) / m.omega2;
      const T lag = T(2.0) * m.sigma * rate * inv_w2 * inv_w2;  // 2σr/ω⁴
      const T xp0 = force_ * inv_w2 - lag;
      const T xp1 = f * inv_w2 - lag;
      const T vp = rate * inv_w2;
      const T dx = m.x - xp0, dv = m.v - vp;
      m.x = m.p11 * dx + m.p12 * dv + xp1;
      m.v = m.p21 * dx + m.p22 * dv + vp;
      a += (f - T(2.0) * m.sigma * m.v - m.omega2 * m.x) * m.inv_mass;
    }
    force_ = f;
    return a;
  }

 private:
  struct Mode {
    T omega2 = T(0.0), sigma = T(0.0), inv_mass = T(0.0);  // inv_mass carries the sign s_k
    T p11 = T(0.0), p12 = T(0.0), p21 = T(0.0), p22 = T(0.0);
    T x = T(0.0), v = T(0.0);
  };
  int count_ = 0;
  double h_ = 0.0;
  std::array<Mode, kMaxPathModes> mode_{};
  T force_ = T(0.0);
  bool started_ = false;
};

}  // namespace bearingcal

#endif  // BEARINGCAL_MODEL_TRANSFER_PATH_H_
