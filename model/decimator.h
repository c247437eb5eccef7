// Anti-alias filtering and decimation of the integrator's fine-grid signal to the output rate.
//
// A linear-phase FIR low-pass designed by the Kaiser window method (Kaiser, "Nonrecursive digital
// filter design using the I0-sinh window function", Proc. IEEE ISCAS 1974; Oppenheim & Schafer,
// Discrete-Time Signal Processing, 3rd ed., §7.6):
//   passband edge  f_p = passband_fraction · f_out/2,  stopband edge f_s = f_out/2 (output
//   Nyquist), ideal cutoff   f_c = (f_p + f_s)/2,  h[n] = 2 f_c/f_in · sinc(2 f_c/f_in (n − M)) ·
//   w_K[n], β = 0.1102 (A − 8.7) for A > 50 dB,  length N = ⌈(A − 7.95)/(2.285 Δω)⌉ + 1 (odd),
//   normalised to unit DC gain. Everything at or above f_out/2 is attenuated by ≥ A dB, so nothing
//   aliases into [0, f_out/2); [0, f_p] passes flat.
// The filter is applied only at the output instants (polyphase in effect), streaming, with memory
// of one filter length, for any scalar type (double or ceres::Jet).
//
// Example:
//   FirDecimator<double> dec(DesignAntiAliasFilter(20, 0.8, 70.0), 20);
//   for (double x : fine) if (dec.Push(x)) out.push_back(dec.output());
#ifndef BEARINGCAL_MODEL_DECIMATOR_H_
#define BEARINGCAL_MODEL_DECIMATOR_H_

#include <vector>

#include "model/scalar.h"

namespace bearingcal {

// Taps of the low-pass for decimation by `factor`; odd length, symmetric, unit DC gain.
std::vector<double> DesignAntiAliasFilter(int factor, double passband_fraction,
                                          double stopband_attenuation_db);

// Streams fine-grid samples x[0], x[1], ...; output k is the filtered value centred on fine sample
// first_center + k·factor, available once the sample (N−1)/2 later has been pushed.
template <typename T>
class FirDecimator {
 public:
  FirDecimator(std::vector<double> taps, int factor, long first_center = 0);
  // Returns true when a new output sample is ready (then read output()).
  bool Push(const T& x);
  const T& output() const { return output_; }
  // (N − 1)/2: how many fine samples an output lags behind its centre.
  int delay() const { return static_cast<int>(taps_.size() / 2); }

 private:
  std::vector<double> taps_;
  std::vector<T> ring_;  // each sample stored twice, so a window is contiguous
  int factor_;
  long next_center_;
  size_t slot_;  // index_ mod N: where the newest sample sits in ring_
  long index_ = -1;
  T output_;
};

extern template class FirDecimator<double>;
extern template class FirDecimator<Jet>;
extern template class FirDecimator<Jet4>;
extern template class FirDecimator<Jet6>;

}  // namespace bearingcal

#endif  // BEARINGCAL_MODEL_DECIMATOR_H_
