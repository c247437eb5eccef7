// Windows, Welch power spectral density, the amplitude spectrum, decibels, and cepstrum
// pre-whitening.
//
// Windows (periodic, "DFT-even": w[j] = Σ_m (−1)^m a_m cos(2π m j/n), j = 0 … n − 1, i.e. the
// symmetric window of length n + 1 without its last point, as scipy.signal.get_window(...,
// fftbins=True) makes them):
//   rectangular  a = {1}
//   hann         a = {0.5, 0.5}
//   hamming      a = {0.54, 0.46}
//   blackman     a = {0.42, 0.5, 0.08}
//   flattop      a = {0.21557895, 0.41663158, 0.277263158, 0.083578947, 0.006947368}
//                (D'Antona & Ferrero 2006, as in scipy.signal.windows.flattop; scalloping loss
//                < 0.02 dB, so an off-bin tone reads its amplitude within 0.5 %).
// Coherent gain CG = Σw/n (hann 0.5, flattop 0.2156); noise power gain Σw²/n.
//
// Welch PSD (Welch, IEEE Trans. Audio Electroacoust. 15 (1967) 70–73): segments of L samples,
// hop L − round(overlap·L), each with its own mean removed (scipy's detrend='constant') and
// windowed; the one-sided estimate in unit²/Hz is
//   P[k] = c_k / (fs Σw²) · mean over segments of |Σ_j w[j] x_s[j] e^{−2πi jk/L}|²,
//   c_k = 1 at k = 0 and at k = L/2 (L even), 2 otherwise;   f_k = k fs/L, k = 0 … L/2,
// so that Σ_k P[k]·fs/L = mean over segments of Σ_j (w x_s)²/Σw² ≈ the variance of x.
//
// Amplitude spectrum: A[k] = c_k |Σ_j w[j] (x[j] − x̄) e^{−2πi jk/M}| / Σw, M ≥ n the FFT size
// (zero-padded), f_k = k fs/M, same c_k: a sinusoid of amplitude A at an exact bin reads A (any
// window), off-bin it reads A times the window's scalloping (Hann at half a bin: 0.849, flattop
// ≥ 0.998).
//
// Cepstrum pre-whitening (Sawalhi & Randall, "Signal pre-whitening using cepstrum editing
// (liftering) to enhance fault detection in rolling element bearings", COMADEM 2011; Borghesani,
// Pennacchi, Randall, Sawalhi, Ricci, MSSP 36 (2013) 370–384; Smith & Randall, "Rolling element
// bearing diagnostics using the Case Western Reserve University data: A benchmark study", MSSP 64–65
// (2015) 100–131, where it is the simplest method that works on most records): setting the whole
// real cepstrum IFFT(ln|X|) to zero sets |X| to 1 and keeps only the phase of the spectrum,
//   x_cpw = IFFT(X / |X|),   X = FFT(x) of length n (no padding),
// which flattens deterministic (discrete-frequency) and resonant colouring alike and leaves the
// impulsive, phase-coherent fault content. Bins with |X| < 1e-150 (in practice exactly zero, where
// the phase is undefined) become 1. The output has |FFT(x_cpw)| = 1 in every bin, so by Parseval
// Σ_j x_cpw[j]² = 1 (an RMS of 1/√n) whatever the input's level: the level carries no meaning.
//
// CepstrumPrewhiten also runs on ceres::Jet signals: the FFTs per channel (fft.h), X/|X| in Jet
// arithmetic, so d(X/|X|) = dX/|X| − X Re(conj(X) dX)/|X|³.
//
// Example:
//   PowerSpectrum psd;
//   std::string error;
//   if (!WelchPsd(x, 12000.0, WelchOptions(), &psd, &error)) LOG(ERROR) << error;
//   std::vector<double> a = AmplitudeSpectrum(x, WindowKind::kFlatTop);  // a[k] at k·fs/n Hz
//   double level_db = ToDb(a[k]);                                       // re 1 unit
//   std::vector<double> white = CepstrumPrewhiten(x);
#ifndef BEARINGCAL_SIGNAL_SPECTRUM_H_
#define BEARINGCAL_SIGNAL_SPECTRUM_H_

#include <complex>
#include <string>
#include <vector>

#include "ceres/jet_fwd.h"
#include "model/scalar.h"

namespace bearingcal {

enum class WindowKind { kRectangular, kHann, kHamming, kBlackman, kFlatTop };

// "rectangular", "hann", "hamming", "blackman", "flattop" (lower case; "hanning", "boxcar" and
// "flat_top" are accepted too). False, *kind untouched, for any other name.
bool ParseWindowKind(const std::string& name, WindowKind* kind);
// The canonical name above.
const char* WindowKindName(WindowKind kind);

// The periodic window of length n (empty for n ≤ 0; {1} for n = 1).
std::vector<double> MakeWindow(WindowKind kind, int n);
// The same values from a process-wide cache (thread-safe; entries live for the whole process),
// for pipelines that use one length again and again.
const std::vector<double>& CachedWindow(WindowKind kind, int n);

// One-sided power spectral density.
struct PowerSpectrum {
  std::vector<double> frequency_hz;  // k·fs/L, k = 0 … L/2
  std::vector<double> psd;           // unit²/Hz
  double resolution_hz = 0;          // fs/L
  int segments = 0;                  // segments averaged
};

struct WelchOptions {
  int segment_length = 4096;  // L, samples (any L ≥ 2; 7-smooth is fastest)
  double overlap = 0.5;       // fraction of L shared by consecutive segments, in [0, 1)
  WindowKind window = WindowKind::kHann;

  // False, with a message naming the field and the fix, unless 2 ≤ L ≤ n and 0 ≤ overlap < 1.
  bool IsValid(int n, std::string* error) const;
};

// Welch's averaged periodogram of x sampled at fs_hz (> 0). False with a message for invalid
// options, a non-positive rate or non-finite samples (their count and the first index).
bool WelchPsd(const std::vector<double>& x, double fs_hz, const WelchOptions& options,
              PowerSpectrum* out, std::string* error);

// Amplitude spectrum of a real signal: mean removed, windowed, zero-padded to fft_size (0: n =
// x.size(); otherwise fft_size ≥ n), scaled so that a sinusoid of amplitude A reads A at its bin
// (coherent gain corrected; see the header comment). fft_size/2 + 1 values at k·fs/fft_size. Empty
// for an empty x.
std::vector<double> AmplitudeSpectrum(const std::vector<double>& x, WindowKind window,
                                      int fft_size = 0);

// 20 log10(amplitude/reference) dB, floored at −300 dB (so 0 gives −300). reference > 0.
double ToDb(double amplitude, double reference = 1.0);

// Scratch of CepstrumPrewhiten: one real buffer of n and the spectra of every channel. Made once
// and passed to every call, it is sized by the first call of a length and reused, so that a
// second call of the same length (and scalar type) allocates nothing. Its contents between calls
// mean nothing. One workspace per thread: a workspace is not shared by concurrent calls.
struct PrewhitenWorkspace {
  std::vector<double> buffer;
  std::vector<std::vector<std::complex<double>>> spectra;
};

// Cepstrum pre-whitening x_cpw = IFFT(X/|X|) (see the header comment); same length as x.
// T = double or Jet. The first form allocates its result and its scratch on every call; the
// second writes *out (resized to x.size(), its storage reused; out may be &x) with the scratch of
// *workspace. Both give the same bits.
template <typename T>
std::vector<T> CepstrumPrewhiten(const std::vector<T>& x);
template <typename T>
void CepstrumPrewhiten(const std::vector<T>& x, std::vector<T>* out,
                       PrewhitenWorkspace* workspace);

extern template std::vector<double> CepstrumPrewhiten<double>(const std::vector<double>& x);
extern template std::vector<Jet> CepstrumPrewhiten<Jet>(
    const std::vector<Jet>& x);
extern template std::vector<Jet4> CepstrumPrewhiten<Jet4>(
    const std::vector<Jet4>& x);
extern template std::vector<Jet6> CepstrumPrewhiten<Jet6>(
    const std::vector<Jet6>& x);
extern template void CepstrumPrewhiten<double>(const std::vector<double>&, std::vector<double>*,
                                               PrewhitenWorkspace*);
extern template void CepstrumPrewhiten<Jet>(const std::vector<Jet>&, std::vector<Jet>*,
                                            PrewhitenWorkspace*);
extern template void CepstrumPrewhiten<Jet4>(const std::vector<Jet4>&, std::vector<Jet4>*,
                                             PrewhitenWorkspace*);
extern template void CepstrumPrewhiten<Jet6>(const std::vector<Jet6>&, std::vector<Jet6>*,
                                             PrewhitenWorkspace*);

}  // namespace bearingcal

#endif  // BEARINGCAL_SIGNAL_SPECTRUM_H_
