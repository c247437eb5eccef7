// Discrete Fourier transforms of real and complex sequences, on FFTW 3 plans made once and reused.
//
// Conventions (the same as FFTW's and numpy.fft's), for a sequence of length n:
//   forward  X[k] = Σ_{j=0}^{n−1} x[j] e^{−2πi jk/n}          (unnormalised)
//   inverse  x[j] = (1/n) Σ_{k=0}^{n−1} X[k] e^{+2πi jk/n}     (the 1/n is included here)
// A real x has X[n−k] = conj(X[k]), so RealFft keeps only the bins k = 0 … ⌊n/2⌋ (n/2 + 1 of them).
// Bin k of a record sampled at fs lies at k·fs/n Hz. Parseval, with that one-sided bookkeeping:
//   Σ x[j]² = (1/n) (|X[0]|² + 2 Σ_{0<k<n/2} |X[k]|² + |X[n/2]|² if n is even).
// A tone A cos(2π k₀ j/n) at an exact bin 0 < k₀ < n/2 gives |X[k₀]| = A n/2.
//
// Plans. Each object holds FFTW plans made once with FFTW_ESTIMATE (no timing runs, so the same
// plan, and the same bits out, on every run and machine of one FFTW build), under a process-wide
// mutex (FFTW's planner is not thread-safe; FftwPlannerMutex() is that mutex, for any other code of
// the process that makes FFTW plans). Execution goes through FFTW's new-array interface, so one
// plan serves any arrays: arrays with FFTW's SIMD alignment (anything from fftw_malloc, and in
// practice anything from operator new on x86-64) are transformed in place of the caller's memory;
// others, and overlapping in/out, are copied through aligned scratch first (one scratch pair per
// thread, thread_local in fft.cc, grown to the largest such transform and kept until the thread
// exits). The results are the same bits either way.
//
// Allocation. Execution allocates nothing on the heap once the plan exists (and, for the copy
// path, once the thread's scratch has reached the size): a plan made once and reused is the FFT's
// workspace (tests/allocation_test.cc counts it). Making a plan allocates (FFTW's planner), and
// so does the first CachedRealFft/CachedComplexFft of a size. FFTW's own buffered plans allocate
// inside FFTW on every execution (every c2r plan that preserves its input; the r2c plan of some
// odd sizes); RealFft runs the same arithmetic on its kept scratch instead (fft.cc says how, and
// checks on each new plan that the bits are the same). ComplexFft takes FFTW's plan as it is: a
// size FFTW plans with a buffered or generic solver (e.g. 720000) allocates inside FFTW. Const execution is thread-safe: any number of threads may run one object
// on different arrays at once. Sizes are free (FFTW handles any n ≥ 1), but a 7-smooth n
// (NextFastFftSize) is several times faster than a size with a large prime factor.
//
// Transforms of ceres::Jet signals (STYLE.md 5). A transform is linear, so the transform of a Jet
// sequence is the transform of its value part and of each derivative part, on the same plan.
// ScalarChannels<T> names those parts: one channel for double, 1 + N for ceres::Jet<double, N>
// (channel 0 the value, channel 1 + i the derivative ∂/∂θᵢ).
//
// Source: M. Frigo and S. G. Johnson, "The design and implementation of FFTW3", Proc. IEEE 93
// (2005) 216–231; the FFTW 3.3.10 manual, §4.6 "New-array execute functions" and §5.2 "Thread
// safety".
//
// Example:
//   const RealFft& fft = CachedRealFft(static_cast<int>(x.size()));
//   std::vector<std::complex<double>> spectrum(fft.size() / 2 + 1);
//   fft.Forward(x.data(), spectrum.data());   // spectrum[k] at k·fs/n Hz
//   fft.Inverse(spectrum.data(), x.data());   // x back, to rounding
#ifndef BEARINGCAL_SIGNAL_FFT_H_
#define BEARINGCAL_SIGNAL_FFT_H_

#include <complex>
#include <mutex>

#include "ceres/jet_fwd.h"

namespace bearingcal {

// The smallest n' ≥ n of the form 2^a 3^b 5^c 7^d (1 for n ≤ 1). FFTW's fastest sizes; 7-smooth
// numbers are dense (within 1 % above n for n ≥ 10⁴), so padding to one costs little.
// NextFastFftSize(121991) = 122472 = 2³·3⁷·7 (121991 = 43·2837 itself transforms ten times slower).
int NextFastFftSize(int n);

// The mutex held while FFTW plans are made or destroyed in this process.
std::mutex& FftwPlannerMutex();

// Transforms of real sequences of length n: n real samples ⇄ n/2 + 1 complex bins.
class RealFft {
 public:
  // n ≥ 1 (aborts otherwise: a programmer error).
  explicit RealFft(int n);
  ~RealFft();
  RealFft(const RealFft&) = delete;
  RealFft& operator=(const RealFft&) = delete;

  int size() const { return n_; }

  // out[k] = X[k], k = 0 … n/2 (n/2 + 1 bins), unnormalised. `in` is not modified.
  void Forward(const double* in, std::complex<double>* out) const;
  // out[j] = x[j], j = 0 … n − 1, including the 1/n. Only the bins k = 0 … n/2 are read; the
  // imaginary parts of bin 0 (and of bin n/2 for even n) are ignored. `in` is not modified.
  void Inverse(const std::complex<double>* in, double* out) const;

 private:
  int n_;
  void* forward_plan_;  // fftw_plan
  void* inverse_plan_;  // fftw_plan: destroy-input (run on a copy) or FFTW_PRESERVE_INPUT
  void* r2hc_plan_ = nullptr;  // fftw_plan: the forward as r2hc + reorder, when FFTW's is that
  bool inverse_destroys_input_ = false;
};

// Transforms of complex sequences of length n.
class ComplexFft {
 public:
  // n ≥ 1 (aborts otherwise).
  explicit ComplexFft(int n);
  ~ComplexFft();
  ComplexFft(const ComplexFft&) = delete;
  ComplexFft& operator=(const ComplexFft&) = delete;

  int size() const { return n_; }

  // out[k] = X[k], unnormalised. `in` may equal `out`; `in` is otherwise not modified.
  void Forward(const std::complex<double>* in, std::complex<double>* out) const;
  // out[j] = x[j], including the 1/n. `in` may equal `out`.
  void Inverse(const std::complex<double>* in, std::complex<double>* out) const;

 private:
  int n_;
  void* forward_plan_;  // fftw_plan
  void* inverse_plan_;  // fftw_plan
};

// Process-wide caches of plans by size: the first call for a size plans it, every later call
// returns the same object (never destroyed, so the reference stays valid for the whole process).
// Thread-safe. The envelope pipeline uses these, so repeated calls (a calibration's thousands of
// evaluations on records of one length) never replan.
const RealFft& CachedRealFft(int n);
const ComplexFft& CachedComplexFft(int n);

// The real channels of a scalar, for running one plan on each (see the header comment).
template <typename T>
struct ScalarChannels;

template <>
struct ScalarChannels<double> {
  static constexpr int kCount = 1;
  static double Get(const double& x, int /*channel*/) { return x; }
  static void Set(int /*channel*/, double value, double* x) { *x = value; }
};

template <int N>
struct ScalarChannels<ceres::Jet<double, N>> {
  static constexpr int kCount = 1 + N;
  // Channel 0 is the value x.a, channel 1 + i the derivative x.v[i].
  static double Get(const ceres::Jet<double, N>& x, int channel) {
    return channel == 0 ? x.a : x.v[channel - 1];
  }
  static void Set(int channel, double value, ceres::Jet<double, N>* x) {
    if (channel == 0) {
      x->a = value;
    } else {
      x->v[channel - 1] = value;
    }
  }
};

}  // namespace bearingcal

#endif  // BEARINGCAL_SIGNAL_FFT_H_
