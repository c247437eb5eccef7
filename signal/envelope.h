// Envelope analysis: the band-passed analytic signal, and the (squared) envelope spectrum.
//
// A localised bearing fault strikes once per fault period and each strike rings a structural
// resonance; the resonance band carries the strikes' amplitude modulation, whose spectrum (the
// envelope spectrum) shows the fault frequency and its harmonics. The squared envelope spectrum
// (SES) is the spectrum of |z|², z the analytic signal of the band-passed record (Randall & Antoni,
// "Rolling element bearing diagnostics—A tutorial", MSSP 25 (2011) 485–520, §3.3 and §4; Ho &
// Randall, MSSP 14 (2000) 763–788 for why squared rather than |z|).
//
// Method (one FFT of the record, as in the tutorial's §3.3): for a record x[j], j = 0 … N − 1, at
// fs Hz (T = N/fs):
//   0. Optionally cepstrum pre-whitening, x ← IFFT_N(X/|X|) (spectrum.h).
//   1. M = NextFastFftSize(N) ≥ N; X[k] = FFT_M of x zero-padded to M; bin k at k·δ, δ = fs/M.
//   2. The band: bins k_lo = ⌈lo/δ⌉ … k_hi = ⌊hi/δ⌋ pass with gain g = 1 (a brick wall), and with
//      taper_hz = τ > 0 a raised-cosine roll-off outside each edge,
//        g(f) = ½ (1 + cos(π (lo − f)/τ)) for lo − τ < f < lo,   likewise for hi < f < hi + τ,
//      clipped to [0, fs/2]. The B bins k_a … k_b with g > 0 are kept; everything else is zero.
//   3. Analytic signal, shifted to baseband at a reduced rate: with K = NextFastFftSize(max(2B,
//      2 k_max)) (k_max from max_frequency_hz, below),
//        Z[k − k_a] = (K/M) c_k g_k X[k],   c_k = 2, except 1 at k = 0 and at k = M/2,
//        z[j] = IFFT_K(Z)[j] = x_a(t_j) e^{−2πi k_a δ t_j},   t_j = j/f_z,   f_z = K δ = K fs/M,
//      where x_a is the analytic signal of the band-passed record (x_a = x_bp + i H[x_bp]). The shift
//      leaves |z| unchanged: |z| is the envelope of x_bp and |z|² its squared envelope. K ≥ 2B
//      makes f_z at least twice the kept bandwidth, so |z|² (whose spectrum spans ±B bins) does
//      not alias.
//   4. Only the L = ⌈N K/M⌉ samples with t_j < T belong to the record (the rest of the K are the
//      band-passed zero padding). e[j] = |z[j]|² (squared = true) or |z[j]|, j < L.
//   5. Mean removed and windowed: u[j] = w[j] (e[j] − ē), ē = Σ w e / Σ w (the window-weighted
//      mean, so amplitude[0] = 0 to rounding), w the periodic window of length L; u zero-padded
//      to K.
//   6. U = FFT_K(u); amplitude[k] = c'_k |U[k]| / Σw, c'_k = 2 for 0 < k < K/2 and 1 at k = 0 and
//      K/2, at frequency_hz[k] = k δ, k = 0 … k_max (k_max = ⌊max_frequency_hz/δ⌋, or K/2 when
//      max_frequency_hz = 0).
//
// Resolution and grid. The bins lie at k·δ, δ = fs/M with M = NextFastFftSize(N): exactly 1/T when
// N is 7-smooth (e.g. 120000 samples at 12 kHz: δ = 0.1 Hz), otherwise 1/T_M with T_M = M/fs
// slightly longer than T (e.g. N = 121991 → M = 122472, δ = 0.097982 Hz instead of 0.098368 Hz;
// the envelope of the T-long record then appears zero-padded to T_M, which interpolates its DFT
// and changes no line's frequency). δ depends only on N and fs — not on the band, window or
// taper — so records of equal length and rate (a measured record and its simulation) get
// identical frequency grids, bit for bit; options that change K change only how many bins there
// are. The resolving power (main-lobe width) is set by the record duration T and the window.
//
// Scaling. A component b cos(2π f t + φ) of e(t) at f = k δ reads amplitude[k] = b when it fits the
// record in whole cycles (always when M = N), with any window: the amplitude is coherent-gain
// corrected. Between bins it reads b times the window's scalloping (Hann ≥ 0.85, flattop ≥ 0.998).
// An amplitude-modulated carrier (1 + m cos 2π f_m t) cos 2π f_c t inside the band has
// |z|² = 1 + m²/2 + 2m cos 2π f_m t + (m²/2) cos 4π f_m t, so its SES reads 2m at f_m and m²/2 at
// 2 f_m, and its envelope (|z|) spectrum m at f_m (envelope_test derives and checks both).
// Units: the SES is in unit² of x, the envelope spectrum in unit of x.
//
// Edges. The band-pass is circular over T_M; a brick wall rings (Gibbs) near the record's ends,
// decaying as 1/t; a taper of τ Hz makes the ringing decay as 1/t³ (an off-bin tone's envelope
// is then flat to < 1e-6 a few 1/τ away from the ends). The window suppresses both ends.
//
// Speed. One real FFT of size M, one complex inverse FFT and one real FFT of size K, all on
// cached plans (fft.h) with cached windows (spectrum.h), in the scratch arrays of an
// EnvelopeWorkspace (about 16 (M + 3K) bytes per channel): the caller's, or one that each calling
// thread keeps and reuses: ≈ 1 ms for a 10 s record at 12 kHz and a 2 kHz band. Thread-safe.
//
// Jets (STYLE.md 3, 5). Every function is a template on the sample type T, compiled for double
// and Jet. Steps 0–3, 5 and 6 up to |U| are linear and run on the value and on
// each derivative channel with the same plans; |z|², |z|, |U| and the pre-whitening's X/|X| are
// taken in Jet arithmetic (so d|z|² = 2 Re(conj(z) dz)); branches are on values only (|z| and |U|
// give 0 with zero derivative at exactly 0). The value part of a Jet run equals the double run.
//
// Example:
//   EnvelopeOptions options;
//   options.band_lo_hz = 2000.0;
//   options.band_hi_hz = 4000.0;
//   options.max_frequency_hz = 500.0;
//   EnvelopeSpectrum<double> ses;
//   std::string error;
//   if (!ComputeEnvelopeSpectrum(x, 12000.0, options, &ses, &error)) return Fail(error);
//   // ses.amplitude[k] at ses.frequency_hz[k] = k·ses.resolution_hz; look near BPFO = 107.4 Hz.
#ifndef BEARINGCAL_SIGNAL_ENVELOPE_H_
#define BEARINGCAL_SIGNAL_ENVELOPE_H_

#include <complex>
#include <memory>
#include <string>
#include <vector>

#include "ceres/jet_fwd.h"
#include "signal/spectrum.h"
#include "model/scalar.h"

namespace bearingcal {

struct EnvelopeOptions {
  // The band-pass, Hz (required): 0 ≤ band_lo_hz < band_hi_hz ≤ fs/2, at least 2 bins wide.
  double band_lo_hz = 0.0;
  double band_hi_hz = 0.0;
  // Width of the raised-cosine roll-off outside each band edge, Hz (0: a brick wall).
  double taper_hz = 0.0;
  // The squared envelope spectrum (SES) if true, else the spectrum of the envelope |z|.
  bool squared = true;
  // Window applied to the (squared) envelope before its FFT.
  WindowKind window = WindowKind::kHann;
  // Keep the spectrum up to here, Hz, in [0, fs/2] (0: all that the envelope rate f_z allows).
  // The SES has no content beyond the kept bandwidth; asking for more raises K, not information.
  double max_frequency_hz = 0.0;
  // Cepstrum pre-whitening (spectrum.h) before the band-pass.
  bool prewhiten = false;

  // False, with a message naming the field and the fix, unless fs_hz > 0 and the fields above
  // are in range. (The 2-bin minimum width is checked against the record, in the functions.)
  bool IsValid(double fs_hz, std::string* error) const;
};

// The scratch of the envelope functions (the record's padded copy and spectrum, the analytic
// signal, the envelope and its spectrum, per channel; the band's gains; the pre-whitening's).
// Made once and passed to every call (the last argument), it grows to the largest sizes it has
// seen and keeps them: a second call of the same sizes, with the same *out (or *z), allocates
// nothing on the heap (tests/allocation_test.cc). A call without one (nullptr, the default) uses
// a workspace of the calling thread (thread_local, kept until the thread exits), so the free
// functions do not allocate in steady state either. Not for concurrent calls: one per thread.
class EnvelopeWorkspace {
 public:
  EnvelopeWorkspace();
  ~EnvelopeWorkspace();
  EnvelopeWorkspace(EnvelopeWorkspace&&) noexcept;
  EnvelopeWorkspace& operator=(EnvelopeWorkspace&&) noexcept;
  EnvelopeWorkspace(const EnvelopeWorkspace&) = delete;
  EnvelopeWorkspace& operator=(const EnvelopeWorkspace&) = delete;

  struct Buffers;  // defined in envelope.cc
  Buffers& buffers() { return *buffers_; }

 private:
  std::unique_ptr<Buffers> buffers_;
};

template <typename T>
struct EnvelopeSpectrum {
  std::vector<double> frequency_hz;  // k·δ, k = 0 … k_max: identical for records of equal N, fs
  std::vector<T> amplitude;          // linear (ToDb for dB); amplitude[0] = 0 to rounding
  double resolution_hz = 0.0;        // δ = fs/M (= 1/T when N is 7-smooth)
  double band_lo_hz = 0.0;           // the band as requested
  double band_hi_hz = 0.0;
  double fs_hz = 0.0;           // the record's sampling rate
  double envelope_fs_hz = 0.0;  // f_z = K fs/M, the rate at which the envelope was formed
  int record_fft_size = 0;      // M
  int envelope_fft_size = 0;    // K
  int envelope_samples = 0;     // L, the envelope samples within the record
};

// The (squared) envelope spectrum of x (N samples at fs_hz) per the header comment. False, with a
// message and *out untouched, for invalid options, an empty x, non-finite samples (their count
// and the first index), or a band narrower than 2 bins of the record's spectrum.
// T = double or Jet.
template <typename T>
bool ComputeEnvelopeSpectrum(const std::vector<T>& x, double fs_hz, const EnvelopeOptions& options,
                             EnvelopeSpectrum<T>* out, std::string* error,
                             EnvelopeWorkspace* workspace = nullptr);

// The complex analytic signal of x band-passed to [lo_hz, hi_hz] (a brick wall, no pre-whitening),
// shifted to baseband, steps 1–4: z[j] = x_a(t_j) e^{−2πi k_a δ t_j} at t_j = j/f_z, j = 0 … L − 1
// (the record's span only); *z_fs_hz = f_z = K fs/M ≥ 2× the bandwidth. |z| and |z|² are the
// envelope and squared envelope, for envelope statistics (kurtosis and the like). Same errors as
// ComputeEnvelopeSpectrum.
template <typename T>
bool BandAnalyticSignal(const std::vector<T>& x, double fs_hz, double lo_hz, double hi_hz,
                        std::vector<std::complex<T>>* z, double* z_fs_hz, std::string* error,
                        EnvelopeWorkspace* workspace = nullptr);

// The same with the band, taper, pre-whitening and max_frequency_hz of `options` (the latter only
// through K).
template <typename T>
bool BandAnalyticSignal(const std::vector<T>& x, double fs_hz, const EnvelopeOptions& options,
                        std::vector<std::complex<T>>* z, double* z_fs_hz, std::string* error,
                        EnvelopeWorkspace* workspace = nullptr);

extern template bool ComputeEnvelopeSpectrum<double>(const std::vector<double>&, double,
                                                     const EnvelopeOptions&,
                                                     EnvelopeSpectrum<double>*, std::string*,
                                                     EnvelopeWorkspace*);
extern template bool ComputeEnvelopeSpectrum<Jet>(
    const std::vector<Jet>&, double, const EnvelopeOptions&,
    EnvelopeSpectrum<Jet>*, std::string*, EnvelopeWorkspace*);
extern template bool ComputeEnvelopeSpectrum<Jet4>(
    const std::vector<Jet4>&, double, const EnvelopeOptions&,
    EnvelopeSpectrum<Jet4>*, std::string*, EnvelopeWorkspace*);
extern template bool ComputeEnvelopeSpectrum<Jet6>(
    const std::vector<Jet6>&, double, const EnvelopeOptions&,
    EnvelopeSpectrum<Jet6>*, std::string*, EnvelopeWorkspace*);
extern template bool BandAnalyticSignal<double>(const std::vector<double>&, double, double, double,
                                                std::vector<std::complex<double>>*, double*,
                                                std::string*, EnvelopeWorkspace*);
extern template bool BandAnalyticSignal<Jet>(
    const std::vector<Jet>&, double, double, double,
    std::vector<std::complex<Jet>>*, double*, std::string*, EnvelopeWorkspace*);
extern template bool BandAnalyticSignal<Jet4>(
    const std::vector<Jet4>&, double, double, double,
    std::vector<std::complex<Jet4>>*, double*, std::string*, EnvelopeWorkspace*);
extern template bool BandAnalyticSignal<Jet6>(
    const std::vector<Jet6>&, double, double, double,
    std::vector<std::complex<Jet6>>*, double*, std::string*, EnvelopeWorkspace*);
extern template bool BandAnalyticSignal<double>(const std::vector<double>&, double,
                                                const EnvelopeOptions&,
                                                std::vector<std::complex<double>>*, double*,
                                                std::string*, EnvelopeWorkspace*);
extern template bool BandAnalyticSignal<Jet>(
    const std::vector<Jet>&, double, const EnvelopeOptions&,
    std::vector<std::complex<Jet>>*, double*, std::string*, EnvelopeWorkspace*);
extern template bool BandAnalyticSignal<Jet4>(
    const std::vector<Jet4>&, double, const EnvelopeOptions&,
    std::vector<std::complex<Jet4>>*, double*, std::string*, EnvelopeWorkspace*);
extern template bool BandAnalyticSignal<Jet6>(
    const std::vector<Jet6>&, double, const EnvelopeOptions&,
    std::vector<std::complex<Jet6>>*, double*, std::string*, EnvelopeWorkspace*);

}  // namespace bearingcal

#endif  // BEARINGCAL_SIGNAL_ENVELOPE_H_
