#include "signal/envelope.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <tuple>

#include "model/scalar.h"
#include "signal/fft.h"
#include "signal/internal.h"
#include "signal/spectrum.h"

namespace bearingcal {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Band edges within this many bins of a bin count as on it (absorbs rounding of lo·M/fs).
constexpr double kBinTolerance = 1e-9;

using ComplexChannels = std::vector<std::vector<std::complex<double>>>;

using signal_internal::Format;
using signal_internal::SetError;

// Everything about the transforms that depends only on N, fs and the options (header steps 1–6).
struct BandPlan {
  int n = 0;          // N, record samples
  int m = 0;          // M = NextFastFftSize(N)
  int first_bin = 0;  // k_a, the lowest kept bin of the record's spectrum
  int k = 0;          // K, envelope FFT size
  int length = 0;     // L = ⌈N K/M⌉, envelope samples within the record
  int k_max = 0;      // highest output bin
  double fs_hz = 0.0;
  double resolution_hz = 0.0;             // δ = fs/M
  std::vector<double> gain;               // (K/M) c_k g_k for k = k_a … k_b
};

bool MakeBandPlan(int n, double fs_hz, const EnvelopeOptions& options, BandPlan* plan,
                  std::string* error) {
  const int m = NextFastFftSize(n);
  const int half = m / 2;
  const double delta = fs_hz / m;
  const double lo = options.band_lo_hz;
  const double hi = options.band_hi_hz;
  const int k_lo = std::max(0, static_cast<int>(std::ceil(lo / delta - kBinTolerance)));
  const int k_hi = std::min(half, static_cast<int>(std::floor(hi / delta + kBinTolerance)));
  if (k_hi - k_lo + 1 < 2) {
    SetError(Format("the band [%g, %g] Hz holds %d bin(s) of the record's spectrum (bin spacing "
                    "fs/M = %g Hz: %d samples padded to M = %d); widen it to at least 2 bins "
                    "(band_hi_hz - band_lo_hz >= %g Hz) or use a longer record",
                    lo, hi, std::max(0, k_hi - k_lo + 1), delta, n, m, 2.0 * delta),
             error);
    return false;
  }
  int k_a = k_lo;
  int k_b = k_hi;
  const double taper = options.taper_hz;
  if (taper > 0.0) {
    // Bins strictly inside (lo − τ, lo) and (hi, hi + τ), where g > 0.
    k_a = std::min(k_lo, std::max(0, static_cast<int>(std::floor((lo - taper) / delta)) + 1));
    k_b = std::max(k_hi, std::min(half, static_cast<int>(std::ceil((hi + taper) / delta)) - 1));
  }
  const int bins = k_b - k_a + 1;
  const int requested_max =
      options.max_frequency_hz > 0.0
          ? static_cast<int>(std::floor(options.max_frequency_hz / delta + kBinTolerance))
          : 0;
  const int k = NextFastFftSize(std::max(2 * bins, 2 * requested_max));

  plan->n = n;
  plan->m = m;
  plan->first_bin = k_a;
  plan->k = k;
  plan->length = static_cast<int>((static_cast<std::int64_t>(n) * k + m - 1) / m);
  plan->k_max = options.max_frequency_hz > 0.0 ? requested_max : k / 2;
  plan->fs_hz = fs_hz;
  plan->resolution_hz = delta;
  plan->gain.resize(bins);
  for (int i = 0; i < bins; ++i) {
    const int bin = k_a + i;
    double g = 1.0;
    if (bin < k_lo) {
      g = 0.5 * (1.0 + std::cos(kPi * (lo - bin * delta) / taper));
    } else if (bin > k_hi) {
      g = 0.5 * (1.0 + std::cos(kPi * (bin * delta - hi) / taper));
    }
    const double analytic = (bin == 0 || (m % 2 == 0 && bin == half)) ? 1.0 : 2.0;
    plan->gain[i] = static_cast<double>(k) / m * analytic * g;
  }
  return true;
}

template <typename T>
bool CheckRecord(const std::vector<T>& x, std::string* error) {
  using Channels = ScalarChannels<T>;
  if (x.empty()) {
    SetError("x is empty; the envelope needs a record of at least a few samples", error);
    return false;
  }
  int bad = 0;
  std::size_t first = 0;
  for (std::size_t j = 0; j < x.size(); ++j) {
    bool finite = true;
    for (int c = 0; c < Channels::kCount; ++c) finite = finite && std::isfinite(Channels::Get(x[j], c));
    if (!finite) {
      if (bad == 0) first = j;
      ++bad;
    }
  }
  if (bad > 0) {
    SetError(Format("x has %d non-finite samples (NaN or Inf%s); the first is at index %zu", bad,
                    Channels::kCount > 1 ? ", in the value or a derivative" : "", first),
             error);
    return false;
  }
  return true;
}

}  // namespace

// Scratch arrays, reused from call to call: fresh multi-megabyte buffers on every call would cost
// more in page faults than the FFTs themselves.
struct EnvelopeWorkspace::Buffers {
  BandPlan plan;                               // this call's plan (its gain array reused)
  std::vector<double> padded;                  // M
  std::vector<std::complex<double>> spectrum;  // M/2 + 1
  std::vector<std::complex<double>> band;      // K
  ComplexChannels z;                           // channels × K
  std::vector<std::vector<double>> envelope;   // channels × K
  ComplexChannels envelope_spectra;            // channels × (K/2 + 1)
  PrewhitenWorkspace prewhiten;                // the pre-whitening's scratch
  // The pre-whitened record, one per sample type.
  std::tuple<std::vector<double>, std::vector<Jet>, std::vector<Jet4>, std::vector<Jet6>> whitened;
};

EnvelopeWorkspace::EnvelopeWorkspace() : buffers_(new Buffers) {}
EnvelopeWorkspace::~EnvelopeWorkspace() = default;
EnvelopeWorkspace::EnvelopeWorkspace(EnvelopeWorkspace&&) noexcept = default;
EnvelopeWorkspace& EnvelopeWorkspace::operator=(EnvelopeWorkspace&&) noexcept = default;

namespace {

using Workspace = EnvelopeWorkspace::Buffers;

// The workspace of a call: the caller's, or else this thread's own (kept until the thread exits).
Workspace& WorkspaceOf(EnvelopeWorkspace* workspace) {
  if (workspace != nullptr) return workspace->buffers();
  thread_local EnvelopeWorkspace own;
  return own.buffers();
}

template <typename V>
void Shape(int channels, int n, std::vector<V>* arrays) {
  arrays->resize(channels);
  for (V& array : *arrays) array.resize(n);
}

// Steps 0–3 on every channel: ws->z[c] holds the K samples of channel c of z.
template <typename T>
void AnalyticChannels(const std::vector<T>& x, const BandPlan& plan, bool prewhiten,
                      Workspace* ws) {
  using Channels = ScalarChannels<T>;
  std::vector<T>& whitened = std::get<std::vector<T>>(ws->whitened);
  if (prewhiten) CepstrumPrewhiten(x, &whitened, &ws->prewhiten);
  const std::vector<T>& source = prewhiten ? whitened : x;
  const RealFft& forward = CachedRealFft(plan.m);
  const ComplexFft& inverse = CachedComplexFft(plan.k);
  ws->padded.resize(plan.m);
  std::fill(ws->padded.begin() + plan.n, ws->padded.end(), 0.0);
  ws->spectrum.resize(plan.m / 2 + 1);
  ws->band.resize(plan.k);
  const int bins = static_cast<int>(plan.gain.size());
  std::fill(ws->band.begin() + bins, ws->band.end(), std::complex<double>(0.0, 0.0));
  Shape(Channels::kCount, plan.k, &ws->z);
  for (int c = 0; c < Channels::kCount; ++c) {
    for (int j = 0; j < plan.n; ++j) ws->padded[j] = Channels::Get(source[j], c);
    forward.Forward(ws->padded.data(), ws->spectrum.data());
    for (int i = 0; i < bins; ++i) ws->band[i] = plan.gain[i] * ws->spectrum[plan.first_bin + i];
    inverse.Inverse(ws->band.data(), ws->z[c].data());
  }
}

template <typename T>
std::complex<T> Gather(const ComplexChannels& z, int j) {
  using Channels = ScalarChannels<T>;
  T re(0.0);
  T im(0.0);
  for (int c = 0; c < Channels::kCount; ++c) {
    Channels::Set(c, z[c][j].real(), &re);
    Channels::Set(c, z[c][j].imag(), &im);
  }
  return {re, im};
}

// |re + i im|, 0 (with zero derivative) where the value is exactly 0.
template <typename T>
T Magnitude(const T& re, const T& im) {
  using std::sqrt;
  const T squared = re * re + im * im;
  return ScalarChannels<T>::Get(squared, 0) > 0.0 ? sqrt(squared) : T(0.0);
}

// Steps 4–6, from ws->z.
template <typename T>
void SpectrumOfEnvelope(const BandPlan& plan, const EnvelopeOptions& options, Workspace* ws,
                        std::vector<T>* amplitude) {
  using Channels = ScalarChannels<T>;
  const int length = plan.length;
  Shape(Channels::kCount, plan.k, &ws->envelope);
  for (int j = 0; j < length; ++j) {
    const std::complex<T> zj = Gather<T>(ws->z, j);
    const T e = options.squared ? zj.real() * zj.real() + zj.imag() * zj.imag()
                                : Magnitude(zj.real(), zj.imag());
    for (int c = 0; c < Channels::kCount; ++c) ws->envelope[c][j] = Channels::Get(e, c);
  }
  const std::vector<double>& w = CachedWindow(options.window, length);
  double sum_w = 0.0;
  for (int j = 0; j < length; ++j) sum_w += w[j];
  const RealFft& fft = CachedRealFft(plan.k);
  const int bins = plan.k / 2 + 1;
  Shape(Channels::kCount, bins, &ws->envelope_spectra);
  for (int c = 0; c < Channels::kCount; ++c) {
    std::vector<double>& u = ws->envelope[c];
    double weighted = 0.0;
    for (int j = 0; j < length; ++j) weighted += w[j] * u[j];
    const double mean = weighted / sum_w;
    for (int j = 0; j < length; ++j) u[j] = w[j] * (u[j] - mean);
    std::fill(u.begin() + length, u.end(), 0.0);
    fft.Forward(u.data(), ws->envelope_spectra[c].data());
  }
  amplitude->resize(plan.k_max + 1);
  for (int k = 0; k <= plan.k_max; ++k) {
    const std::complex<T> uk = Gather<T>(ws->envelope_spectra, k);
    const double single = (k == 0 || (plan.k % 2 == 0 && k == plan.k / 2)) ? 1.0 : 2.0;
    (*amplitude)[k] = (single / sum_w) * Magnitude(uk.real(), uk.imag());
  }
}

}  // namespace

bool EnvelopeOptions::IsValid(double fs_hz, std::string* error) const {
  if (!(fs_hz > 0.0 && std::isfinite(fs_hz))) {
    SetError(Format("fs_hz is %g; the sampling rate must be positive and finite", fs_hz), error);
    return false;
  }
  const double nyquist = 0.5 * fs_hz;
  if (!(std::isfinite(band_lo_hz) && band_lo_hz >= 0.0)) {
    SetError(Format("band_lo_hz is %g Hz; set it to a value in [0, band_hi_hz)", band_lo_hz),
             error);
    return false;
  }
  if (!(std::isfinite(band_hi_hz) && band_hi_hz <= nyquist)) {
    SetError(Format("band_hi_hz (%g Hz) lies beyond the Nyquist frequency fs/2 = %g Hz; set "
                    "band_hi_hz <= %g",
                    band_hi_hz, nyquist, nyquist),
             error);
    return false;
  }
  if (!(band_lo_hz < band_hi_hz)) {
    SetError(Format("band_lo_hz (%g Hz) must be below band_hi_hz (%g Hz); set the band to the "
                    "resonance to demodulate, 0 <= band_lo_hz < band_hi_hz <= %g",
                    band_lo_hz, band_hi_hz, nyquist),
             error);
    return false;
  }
  if (!(std::isfinite(taper_hz) && taper_hz >= 0.0 && taper_hz <= nyquist)) {
    SetError(Format("taper_hz is %g Hz; set it in [0, fs/2 = %g] (0 for a brick-wall band)",
                    taper_hz, nyquist),
             error);
    return false;
  }
  if (!(std::isfinite(max_frequency_hz) && max_frequency_hz >= 0.0 &&
        max_frequency_hz <= nyquist)) {
    SetError(Format("max_frequency_hz is %g Hz; set it in [0, fs/2 = %g] (0 keeps all the "
                    "envelope rate allows)",
                    max_frequency_hz, nyquist),
             error);
    return false;
  }
  return true;
}

template <typename T>
bool ComputeEnvelopeSpectrum(const std::vector<T>& x, double fs_hz, const EnvelopeOptions& options,
                             EnvelopeSpectrum<T>* out, std::string* error,
                             EnvelopeWorkspace* workspace) {
  if (!options.IsValid(fs_hz, error) || !CheckRecord(x, error)) return false;
  Workspace* ws = &WorkspaceOf(workspace);
  BandPlan& plan = ws->plan;
  if (!MakeBandPlan(static_cast<int>(x.size()), fs_hz, options, &plan, error)) return false;
  // Every failure is caught above, so *out is written only on success. Its vectors are reused.
  AnalyticChannels(x, plan, options.prewhiten, ws);
  SpectrumOfEnvelope(plan, options, ws, &out->amplitude);
  out->frequency_hz.resize(plan.k_max + 1);
  for (int k = 0; k <= plan.k_max; ++k) {
    out->frequency_hz[k] = static_cast<double>(k) * fs_hz / plan.m;
  }
  out->resolution_hz = plan.resolution_hz;
  out->band_lo_hz = options.band_lo_hz;
  out->band_hi_hz = options.band_hi_hz;
  out->fs_hz = fs_hz;
  out->envelope_fs_hz = static_cast<double>(plan.k) * fs_hz / plan.m;
  out->record_fft_size = plan.m;
  out->envelope_fft_size = plan.k;
  out->envelope_samples = plan.length;
  return true;
}

template <typename T>
bool BandAnalyticSignal(const std::vector<T>& x, double fs_hz, const EnvelopeOptions& options,
                        std::vector<std::complex<T>>* z, double* z_fs_hz, std::string* error,
                        EnvelopeWorkspace* workspace) {
  if (!options.IsValid(fs_hz, error) || !CheckRecord(x, error)) return false;
  Workspace* ws = &WorkspaceOf(workspace);
  BandPlan& plan = ws->plan;
  if (!MakeBandPlan(static_cast<int>(x.size()), fs_hz, options, &plan, error)) return false;
  AnalyticChannels(x, plan, options.prewhiten, ws);
  z->resize(plan.length);
  for (int j = 0; j < plan.length; ++j) (*z)[j] = Gather<T>(ws->z, j);
  *z_fs_hz = static_cast<double>(plan.k) * fs_hz / plan.m;
  return true;
}

template <typename T>
bool BandAnalyticSignal(const std::vector<T>& x, double fs_hz, double lo_hz, double hi_hz,
                        std::vector<std::complex<T>>* z, double* z_fs_hz, std::string* error,
                        EnvelopeWorkspace* workspace) {
  EnvelopeOptions options;
  options.band_lo_hz = lo_hz;
  options.band_hi_hz = hi_hz;
  return BandAnalyticSignal(x, fs_hz, options, z, z_fs_hz, error, workspace);
}

template bool ComputeEnvelopeSpectrum<double>(const std::vector<double>&, double,
                                              const EnvelopeOptions&, EnvelopeSpectrum<double>*,
                                              std::string*, EnvelopeWorkspace*);
template bool ComputeEnvelopeSpectrum<Jet>(const std::vector<Jet>&, double,
                                            const EnvelopeOptions&, EnvelopeSpectrum<Jet>*,
                                            std::string*, EnvelopeWorkspace*);
template bool ComputeEnvelopeSpectrum<Jet4>(const std::vector<Jet4>&, double,
                                            const EnvelopeOptions&, EnvelopeSpectrum<Jet4>*,
                                            std::string*, EnvelopeWorkspace*);
template bool ComputeEnvelopeSpectrum<Jet6>(const std::vector<Jet6>&, double,
                                            const EnvelopeOptions&, EnvelopeSpectrum<Jet6>*,
                                            std::string*, EnvelopeWorkspace*);
template bool BandAnalyticSignal<double>(const std::vector<double>&, double, double, double,
                                         std::vector<std::complex<double>>*, double*,
                                         std::string*, EnvelopeWorkspace*);
template bool BandAnalyticSignal<Jet>(const std::vector<Jet>&, double, double, double,
                                       std::vector<std::complex<Jet>>*, double*, std::string*,
                                       EnvelopeWorkspace*);
template bool BandAnalyticSignal<Jet4>(const std::vector<Jet4>&, double, double, double,
                                       std::vector<std::complex<Jet4>>*, double*, std::string*,
                                       EnvelopeWorkspace*);
template bool BandAnalyticSignal<Jet6>(const std::vector<Jet6>&, double, double, double,
                                       std::vector<std::complex<Jet6>>*, double*, std::string*,
                                       EnvelopeWorkspace*);
template bool BandAnalyticSignal<double>(const std::vector<double>&, double,
                                         const EnvelopeOptions&,
                                         std::vector<std::complex<double>>*, double*,
                                         std::string*, EnvelopeWorkspace*);
template bool BandAnalyticSignal<Jet>(const std::vector<Jet>&, double, const EnvelopeOptions&,
                                       std::vector<std::complex<Jet>>*, double*, std::string*,
                                       EnvelopeWorkspace*);
template bool BandAnalyticSignal<Jet4>(const std::vector<Jet4>&, double, const EnvelopeOptions&,
                                       std::vector<std::complex<Jet4>>*, double*, std::string*,
                                       EnvelopeWorkspace*);
template bool BandAnalyticSignal<Jet6>(const std::vector<Jet6>&, double, const EnvelopeOptions&,
                                       std::vector<std::complex<Jet6>>*, double*, std::string*,
                                       EnvelopeWorkspace*);

}  // namespace bearingcal
