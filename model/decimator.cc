#include "model/decimator.h"

#include <cmath>

#include "model/scalar.h"

namespace bearingcal {
namespace {
constexpr double kPi = 3.14159265358979323846;

// Modified Bessel function of the first kind, order 0, by its power series.
double BesselI0(double x) {
  double sum = 1.0, term = 1.0;
  const double q = 0.25 * x * x;
  for (int k = 1; k < 200; ++k) {
    term *= q / (static_cast<double>(k) * k);
    sum += term;
    if (term < 1e-17 * sum) break;
  }
  return sum;
}
}  // namespace

std::vector<double> DesignAntiAliasFilter(int factor, double passband_fraction,
                                          double stopband_attenuation_db) {
  if (factor <= 1) return {1.0};
  const double fs_edge = 0.5 / factor;  // output Nyquist in cycles per fine sample
  const double fp_edge = passband_fraction * fs_edge;
  const double fc = 0.5 * (fp_edge + fs_edge);
  const double a = stopband_attenuation_db;
  const double beta =
      a > 50.0 ? 0.1102 * (a - 8.7)
               : (a >= 21.0 ? 0.5842 * std::pow(a - 21.0, 0.4) + 0.07886 * (a - 21.0) : 0.0);
  const double dw = 2.0 * kPi * (fs_edge - fp_edge);
  int n = static_cast<int>(std::ceil((a - 7.95) / (2.285 * dw))) + 1;
  if (n % 2 == 0) ++n;
  const int m = n / 2;
  std::vector<double> taps(n);
  const double i0_beta = BesselI0(beta);
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double k = i - m;
    const double x = 2.0 * fc * k;
    const double sinc = k == 0 ? 1.0 : std::sin(kPi * x) / (kPi * x);
    const double r = static_cast<double>(k) / m;
    const double w = BesselI0(beta * std::sqrt(std::max(0.0, 1.0 - r * r))) / i0_beta;
    taps[i] = 2.0 * fc * sinc * w;
    sum += taps[i];
  }
  for (double& t : taps) t /= sum;
  return taps;
}

template <typename T>
FirDecimator<T>::FirDecimator(std::vector<double> taps, int factor, long first_center)
    : taps_(std::move(taps)),
      ring_(2 * taps_.size(), T(0.0)),
      factor_(factor),
      next_center_(first_center),
      slot_(taps_.size() - 1),
      output_(0.0) {}

template <typename T>
bool FirDecimator<T>::Push(const T& x) {
  ++index_;
  const size_t n = taps_.size();
  slot_ = slot_ + 1 == n ? 0 : slot_ + 1;  // index_ mod n, without a division per sample
  const size_t w = slot_;
  ring_[w] = x;
  ring_[w + n] = x;
  if (index_ != next_center_ + delay()) return false;
  // Samples x[index−n+1 .. index] sit at ring_[w+1 .. w+n]; the taps are symmetric. Four partial
  // sums (taps i ≡ 0, 1, 2, 3 mod 4) break the chain of dependent additions.
  const T* window = ring_.data() + w + 1;
  T acc0(0.0), acc1(0.0), acc2(0.0), acc3(0.0);
  size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    acc0 += taps_[i] * window[i];
    acc1 += taps_[i + 1] * window[i + 1];
    acc2 += taps_[i + 2] * window[i + 2];
    acc3 += taps_[i + 3] * window[i + 3];
  }
  for (; i < n; ++i) acc0 += taps_[i] * window[i];
  output_ = (acc0 + acc1) + (acc2 + acc3);
  next_center_ += factor_;
  return true;
}

template class FirDecimator<double>;
template class FirDecimator<Jet>;
template class FirDecimator<Jet4>;
template class FirDecimator<Jet6>;

}  // namespace bearingcal
