#include "signal/spectrum.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <utility>

#include "model/scalar.h"
#include "signal/fft.h"
#include "signal/internal.h"

namespace bearingcal {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Below this |X|, the phase is taken as undefined and the whitened bin is set to 1.
constexpr double kPrewhitenMagnitudeFloor = 1e-150;

using signal_internal::Format;
using signal_internal::SetError;

// Cosine-sum coefficients a_m of each window (see the header).
std::vector<double> CosineSumCoefficients(WindowKind kind) {
  switch (kind) {
    case WindowKind::kRectangular:
      return {1.0};
    case WindowKind::kHann:
      return {0.5, 0.5};
    case WindowKind::kHamming:
      return {0.54, 0.46};
    case WindowKind::kBlackman:
      return {0.42, 0.5, 0.08};
    case WindowKind::kFlatTop:
      return {0.21557895, 0.41663158, 0.277263158, 0.083578947, 0.006947368};
  }
  return {1.0};
}

// Counts the non-finite samples of x; *first is the index of the first one.
int CountNonFinite(const std::vector<double>& x, std::size_t* first) {
  int count = 0;
  for (std::size_t j = 0; j < x.size(); ++j) {
    if (!std::isfinite(x[j])) {
      if (count == 0) *first = j;
      ++count;
    }
  }
  return count;
}

}  // namespace

bool ParseWindowKind(const std::string& name, WindowKind* kind) {
  static const std::pair<const char*, WindowKind> kNames[] = {
      {"rectangular", WindowKind::kRectangular}, {"boxcar", WindowKind::kRectangular},
      {"hann", WindowKind::kHann},               {"hanning", WindowKind::kHann},
      {"hamming", WindowKind::kHamming},         {"blackman", WindowKind::kBlackman},
      {"flattop", WindowKind::kFlatTop},         {"flat_top", WindowKind::kFlatTop},
  };
  for (const auto& entry : kNames) {
    if (name == entry.first) {
      *kind = entry.second;
      return true;
    }
  }
  return false;
}

const char* WindowKindName(WindowKind kind) {
  switch (kind) {
    case WindowKind::kRectangular:
      return "rectangular";
    case WindowKind::kHann:
      return "hann";
    case WindowKind::kHamming:
      return "hamming";
    case WindowKind::kBlackman:
      return "blackman";
    case WindowKind::kFlatTop:
      return "flattop";
  }
  return "unknown";
}

std::vector<double> MakeWindow(WindowKind kind, int n) {
  if (n <= 0) return {};
  if (n == 1) return {1.0};
  const std::vector<double> a = CosineSumCoefficients(kind);
  std::vector<double> w(n);
  for (int j = 0; j < n; ++j) {
    double sum = 0.0;
    double sign = 1.0;
    for (std::size_t m = 0; m < a.size(); ++m) {
      // Reduce m·j modulo n and fold it to [0, n/2], so the argument stays in [0, π] and the
      // window is exactly symmetric, w[j] = w[n − j].
      long phase = (static_cast<long>(m) * j) % n;
      phase = std::min(phase, n - phase);
      sum += sign * a[m] * std::cos(2.0 * kPi * static_cast<double>(phase) / n);
      sign = -sign;
    }
    w[j] = sum;
  }
  return w;
}

const std::vector<double>& CachedWindow(WindowKind kind, int n) {
  static std::mutex* mutex = new std::mutex;
  static auto* cache = new std::map<std::pair<int, int>, std::unique_ptr<std::vector<double>>>;
  std::lock_guard<std::mutex> lock(*mutex);
  auto& slot = (*cache)[{static_cast<int>(kind), n}];
  if (slot == nullptr) slot = std::make_unique<std::vector<double>>(MakeWindow(kind, n));
  return *slot;
}

bool WelchOptions::IsValid(int n, std::string* error) const {
  if (segment_length < 2) {
    SetError(Format("segment_length is %d samples; it must be at least 2", segment_length), error);
    return false;
  }
  if (segment_length > n) {
    SetError(Format("segment_length (%d samples) exceeds the record length (%d samples); set "
                    "segment_length <= the record length",
                    segment_length, n),
             error);
    return false;
  }
  if (!(overlap >= 0.0 && overlap < 1.0)) {
    SetError(Format("overlap is %g; it must lie in [0, 1) (0.5 is usual for the Hann window)",
                    overlap),
             error);
    return false;
  }
  return true;
}

bool WelchPsd(const std::vector<double>& x, double fs_hz, const WelchOptions& options,
              PowerSpectrum* out, std::string* error) {
  if (!(fs_hz > 0.0 && std::isfinite(fs_hz))) {
    SetError(Format("fs_hz is %g; the sampling rate must be positive and finite", fs_hz), error);
    return false;
  }
  if (x.empty()) {
    SetError("x is empty; a power spectrum needs at least segment_length samples", error);
    return false;
  }
  std::size_t first = 0;
  if (const int bad = CountNonFinite(x, &first); bad > 0) {
    SetError(Format("x has %d non-finite samples (NaN or Inf); the first is at index %zu", bad,
                    first),
             error);
    return false;
  }
  const int n = static_cast<int>(x.size());
  if (!options.IsValid(n, error)) return false;

  const int length = options.segment_length;
  const int hop = std::max(1, length - static_cast<int>(std::lround(options.overlap * length)));
  const int segments = 1 + (n - length) / hop;
  const std::vector<double>& w = CachedWindow(options.window, length);
  double sum_w2 = 0.0;
  for (double v : w) sum_w2 += v * v;

  const RealFft& fft = CachedRealFft(length);
  const int bins = length / 2 + 1;
  std::vector<double> segment(length);
  std::vector<std::complex<double>> spectrum(bins);
  std::vector<double> accumulated(bins, 0.0);
  for (int s = 0; s < segments; ++s) {
    const double* start = x.data() + static_cast<std::size_t>(s) * hop;
    double mean = 0.0;
    for (int j = 0; j < length; ++j) mean += start[j];
    mean /= length;
    for (int j = 0; j < length; ++j) segment[j] = (start[j] - mean) * w[j];
    fft.Forward(segment.data(), spectrum.data());
    for (int k = 0; k < bins; ++k) accumulated[k] += std::norm(spectrum[k]);
  }

  out->frequency_hz.resize(bins);
  out->psd.resize(bins);
  out->resolution_hz = fs_hz / length;
  out->segments = segments;
  const double scale = 1.0 / (fs_hz * sum_w2 * segments);
  for (int k = 0; k < bins; ++k) {
    const bool single = k == 0 || (length % 2 == 0 && k == length / 2);
    out->frequency_hz[k] = k * fs_hz / length;
    out->psd[k] = (single ? 1.0 : 2.0) * scale * accumulated[k];
  }
  return true;
}

std::vector<double> AmplitudeSpectrum(const std::vector<double>& x, WindowKind window,
                                      int fft_size) {
  const int n = static_cast<int>(x.size());
  if (n == 0) return {};
  const int m = fft_size == 0 ? n : fft_size;
  if (m < n) {
    std::fprintf(stderr, "AmplitudeSpectrum: fft_size %d is below the signal length %d\n", m, n);
    std::abort();
  }
  const std::vector<double>& w = CachedWindow(window, n);
  double mean = 0.0;
  double sum_w = 0.0;
  for (int j = 0; j < n; ++j) {
    mean += x[j];
    sum_w += w[j];
  }
  mean /= n;
  std::vector<double> buffer(m, 0.0);
  for (int j = 0; j < n; ++j) buffer[j] = (x[j] - mean) * w[j];
  const int bins = m / 2 + 1;
  std::vector<std::complex<double>> spectrum(bins);
  CachedRealFft(m).Forward(buffer.data(), spectrum.data());
  std::vector<double> amplitude(bins);
  for (int k = 0; k < bins; ++k) {
    const bool single = k == 0 || (m % 2 == 0 && k == m / 2);
    amplitude[k] = (single ? 1.0 : 2.0) * std::abs(spectrum[k]) / sum_w;
  }
  return amplitude;
}

double ToDb(double amplitude, double reference) {
  if (amplitude <= 0.0) return -300.0;
  return std::max(20.0 * std::log10(amplitude / reference), -300.0);
}

template <typename T>
void CepstrumPrewhiten(const std::vector<T>& x, std::vector<T>* out,
                       PrewhitenWorkspace* workspace) {
  using Channels = ScalarChannels<T>;
  using std::sqrt;
  const int n = static_cast<int>(x.size());
  if (n == 0) {
    out->clear();
    return;
  }
  const RealFft& fft = CachedRealFft(n);
  const int bins = n / 2 + 1;
  std::vector<double>& buffer = workspace->buffer;
  std::vector<std::vector<std::complex<double>>>& spectra = workspace->spectra;
  buffer.resize(n);
  spectra.resize(Channels::kCount);
  for (auto& spectrum : spectra) spectrum.resize(bins);
  for (int c = 0; c < Channels::kCount; ++c) {
    for (int j = 0; j < n; ++j) buffer[j] = Channels::Get(x[j], c);
    fft.Forward(buffer.data(), spectra[c].data());
  }
  for (int k = 0; k < bins; ++k) {
    T re(0.0);
    T im(0.0);
    for (int c = 0; c < Channels::kCount; ++c) {
      Channels::Set(c, spectra[c][k].real(), &re);
      Channels::Set(c, spectra[c][k].imag(), &im);
    }
    const double re0 = Channels::Get(re, 0);
    const double im0 = Channels::Get(im, 0);
    if (std::hypot(re0, im0) < kPrewhitenMagnitudeFloor) {
      re = T(1.0);
      im = T(0.0);
    } else {
      const T magnitude = sqrt(re * re + im * im);
      re /= magnitude;
      im /= magnitude;
    }
    for (int c = 0; c < Channels::kCount; ++c) {
      spectra[c][k] = {Channels::Get(re, c), Channels::Get(im, c)};
    }
  }
  out->assign(n, T(0.0));
  for (int c = 0; c < Channels::kCount; ++c) {
    fft.Inverse(spectra[c].data(), buffer.data());
    for (int j = 0; j < n; ++j) Channels::Set(c, buffer[j], &(*out)[j]);
  }
}

template <typename T>
std::vector<T> CepstrumPrewhiten(const std::vector<T>& x) {
  PrewhitenWorkspace workspace;
  std::vector<T> out;
  CepstrumPrewhiten(x, &out, &workspace);
  return out;
}

template std::vector<double> CepstrumPrewhiten<double>(const std::vector<double>& x);
template std::vector<Jet> CepstrumPrewhiten<Jet>(
    const std::vector<Jet>& x);
template std::vector<Jet4> CepstrumPrewhiten<Jet4>(
    const std::vector<Jet4>& x);
template std::vector<Jet6> CepstrumPrewhiten<Jet6>(
    const std::vector<Jet6>& x);

template void CepstrumPrewhiten<double>(const std::vector<double>&, std::vector<double>*,
                                        PrewhitenWorkspace*);
template void CepstrumPrewhiten<Jet>(const std::vector<Jet>&, std::vector<Jet>*,
                                     PrewhitenWorkspace*);
template void CepstrumPrewhiten<Jet4>(const std::vector<Jet4>&, std::vector<Jet4>*,
                                      PrewhitenWorkspace*);
template void CepstrumPrewhiten<Jet6>(const std::vector<Jet6>&, std::vector<Jet6>*,
                                      PrewhitenWorkspace*);

}  // namespace bearingcal
