#include "signal/fft.h"

#include <fftw3.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>

namespace bearingcal {
namespace {

void CheckOrDie(bool condition, const char* what, int n) {
  if (!condition) {
    std::fprintf(stderr, "bearingcal/signal/fft.cc: %s (n = %d)\n", what, n);
    std::abort();
  }
}

// fftw_malloc'd storage, freed on scope exit.
class AlignedBuffer {
 public:
  explicit AlignedBuffer(std::size_t bytes) : data_(fftw_malloc(bytes == 0 ? 1 : bytes)) {
    CheckOrDie(data_ != nullptr, "fftw_malloc failed", static_cast<int>(bytes));
  }
  ~AlignedBuffer() { fftw_free(data_); }
  AlignedBuffer(const AlignedBuffer&) = delete;
  AlignedBuffer& operator=(const AlignedBuffer&) = delete;
  template <typename U>
  U* as() const {
    return static_cast<U*>(data_);
  }

 private:
  void* data_;
};

// Aligned scratch for the copy path (unaligned or overlapping arrays), one per thread, grown to
// the largest transform the thread has copied and kept: a repeated call allocates nothing.
class ThreadScratch {
 public:
  ~ThreadScratch() {
    fftw_free(a_);
    fftw_free(b_);
  }
  // Two buffers of at least a_bytes and b_bytes, valid until the next call on this thread.
  void Get(std::size_t a_bytes, std::size_t b_bytes, void** a, void** b) {
    Grow(a_bytes, &a_, &a_size_);
    Grow(b_bytes, &b_, &b_size_);
    *a = a_;
    *b = b_;
  }

 private:
  static void Grow(std::size_t bytes, void** p, std::size_t* size) {
    if (bytes <= *size && *p != nullptr) return;
    fftw_free(*p);
    *p = fftw_malloc(bytes == 0 ? 1 : bytes);
    CheckOrDie(*p != nullptr, "fftw_malloc failed", static_cast<int>(bytes));
    *size = bytes;
  }
  void* a_ = nullptr;
  void* b_ = nullptr;
  std::size_t a_size_ = 0, b_size_ = 0;
};

ThreadScratch& Scratch() {
  thread_local ThreadScratch scratch;
  return scratch;
}

bool Aligned(const void* p) {
  return fftw_alignment_of(reinterpret_cast<double*>(const_cast<void*>(p))) == 0;
}

bool Overlap(const void* a, std::size_t a_bytes, const void* b, std::size_t b_bytes) {
  const auto a0 = reinterpret_cast<std::uintptr_t>(a);
  const auto b0 = reinterpret_cast<std::uintptr_t>(b);
  return a0 < b0 + b_bytes && b0 < a0 + a_bytes;
}

fftw_complex* AsFftw(std::complex<double>* p) { return reinterpret_cast<fftw_complex*>(p); }

}  // namespace

int NextFastFftSize(int n) {
  if (n <= 1) return 1;
  const std::int64_t target = n;
  std::int64_t best = INT64_MAX;
  for (std::int64_t p7 = 1; p7 < best; p7 *= 7) {
    for (std::int64_t p75 = p7; p75 < best; p75 *= 5) {
      for (std::int64_t p753 = p75; p753 < best; p753 *= 3) {
        std::int64_t m = p753;
        while (m < target) m *= 2;
        if (m < best) best = m;
      }
    }
  }
  CheckOrDie(best <= INT32_MAX, "NextFastFftSize: no 7-smooth size fits in int", n);
  return static_cast<int>(best);
}

std::mutex& FftwPlannerMutex() {
  static std::mutex* mutex = new std::mutex;
  return *mutex;
}

namespace {

// A deterministic test record of n samples in [-0.5, 0.5) (an LCG), for the plan checks below.
void FillTestRecord(int n, double* x) {
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  for (int j = 0; j < n; ++j) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    x[j] = static_cast<double>(state >> 11) * (1.0 / 9007199254740992.0) - 0.5;
  }
}

// The bins k = 0 … n/2 of a halfcomplex array (FFTW's r2hc order: r_0 … r_{n/2}, i_{(n+1)/2−1}
// … i_1): X[k] = (hc[k], hc[n − k]), with imaginary part 0 at k = 0 and k = n/2 (n even).
void HalfcomplexToBins(int n, const double* hc, std::complex<double>* out) {
  out[0] = {hc[0], 0.0};
  for (int k = 1; k < (n + 1) / 2; ++k) out[k] = {hc[k], hc[n - k]};
  if (n % 2 == 0 && n > 1) out[n / 2] = {hc[n / 2], 0.0};
}

}  // namespace

// Two of FFTW's plans allocate on every execution (its buffered solvers: rdft/buffered2.c and
// rdft/rdft2-rdft.c MALLOC their buffer in apply): every c2r plan with FFTW_PRESERVE_INPUT copies
// its input to a fresh buffer and runs a destroy-input plan there, and for some sizes (odd ones
// such as 300125 = 5³·7⁴) the r2c plan is an r2hc transform into a fresh buffer, reordered.
// RealFft does the same with its own kept scratch instead: the inverse copies its input and runs
// the destroy-input c2r plan (the buffered plan's child), and such a forward runs the r2hc plan and
// reorders. Each replacement is used only if it gives the same bits as FFTW's own plan on a test
// record, checked here once per plan, so that no result changes (the FFT is the same arithmetic).
RealFft::RealFft(int n) : n_(n) {
  CheckOrDie(n >= 1, "RealFft needs n >= 1", n);
  const int bins = n / 2 + 1;
  AlignedBuffer real(sizeof(double) * n);
  AlignedBuffer real2(sizeof(double) * n);
  AlignedBuffer complex(sizeof(fftw_complex) * bins);
  AlignedBuffer complex2(sizeof(fftw_complex) * bins);
  std::lock_guard<std::mutex> lock(FftwPlannerMutex());
  forward_plan_ =
      fftw_plan_dft_r2c_1d(n, real.as<double>(), complex.as<fftw_complex>(), FFTW_ESTIMATE);
  fftw_plan preserving = fftw_plan_dft_c2r_1d(n, complex.as<fftw_complex>(), real.as<double>(),
                                              FFTW_ESTIMATE | FFTW_PRESERVE_INPUT);
  CheckOrDie(forward_plan_ != nullptr && preserving != nullptr, "FFTW could not plan", n);

  // The forward: does FFTW reduce it to r2hc (rdft2-rdft)? Then the r2hc plan, if it agrees.
  char* text = fftw_sprint_plan(static_cast<fftw_plan>(forward_plan_));
  const bool reduced = text != nullptr && std::strncmp(text, "(rdft2-rdft", 11) == 0;
  std::free(text);
  if (reduced) {
    fftw_plan r2hc = fftw_plan_r2r_1d(n, real.as<double>(), real2.as<double>(), FFTW_R2HC,
                                      FFTW_ESTIMATE);
    if (r2hc != nullptr) {
      FillTestRecord(n, real.as<double>());
      fftw_execute_dft_r2c(static_cast<fftw_plan>(forward_plan_), real.as<double>(),
                           complex.as<fftw_complex>());
      fftw_execute_r2r(r2hc, real.as<double>(), real2.as<double>());
      HalfcomplexToBins(n, real2.as<double>(), complex2.as<std::complex<double>>());
      if (std::memcmp(complex.as<void>(), complex2.as<void>(), sizeof(fftw_complex) * bins) == 0) {
        r2hc_plan_ = r2hc;
      } else {
        fftw_destroy_plan(r2hc);
      }
    }
  }

  // The inverse: the destroy-input plan on a copy, if it agrees with the preserving plan.
  fftw_plan destroying = fftw_plan_dft_c2r_1d(n, complex2.as<fftw_complex>(), real2.as<double>(),
                                              FFTW_ESTIMATE | FFTW_DESTROY_INPUT);
  bool same = false;
  if (destroying != nullptr) {
    FillTestRecord(n, real.as<double>());
    fftw_execute_dft_r2c(static_cast<fftw_plan>(forward_plan_), real.as<double>(),
                         complex.as<fftw_complex>());
    std::memcpy(complex2.as<void>(), complex.as<void>(), sizeof(fftw_complex) * bins);
    fftw_execute_dft_c2r(preserving, complex.as<fftw_complex>(), real.as<double>());
    fftw_execute_dft_c2r(destroying, complex2.as<fftw_complex>(), real2.as<double>());
    same = std::memcmp(real.as<void>(), real2.as<void>(), sizeof(double) * n) == 0;
  }
  if (same) {
    fftw_destroy_plan(preserving);
    inverse_plan_ = destroying;
    inverse_destroys_input_ = true;
  } else {
    if (destroying != nullptr) fftw_destroy_plan(destroying);
    inverse_plan_ = preserving;
  }
}

RealFft::~RealFft() {
  std::lock_guard<std::mutex> lock(FftwPlannerMutex());
  fftw_destroy_plan(static_cast<fftw_plan>(forward_plan_));
  fftw_destroy_plan(static_cast<fftw_plan>(inverse_plan_));
  if (r2hc_plan_ != nullptr) fftw_destroy_plan(static_cast<fftw_plan>(r2hc_plan_));
}

void RealFft::Forward(const double* in, std::complex<double>* out) const {
  const std::size_t in_bytes = sizeof(double) * n_;
  const std::size_t out_bytes = sizeof(fftw_complex) * (n_ / 2 + 1);
  if (r2hc_plan_ != nullptr) {
    // r2hc into the scratch (FFTW does not write to the input of an out-of-place r2r), reordered.
    void* copy;
    void* hc;
    Scratch().Get(Aligned(in) ? 0 : in_bytes, in_bytes, &copy, &hc);
    const double* source = in;
    if (!Aligned(in)) {
      std::memcpy(copy, in, in_bytes);
      source = static_cast<const double*>(copy);
    }
    fftw_execute_r2r(static_cast<fftw_plan>(r2hc_plan_), const_cast<double*>(source),
                     static_cast<double*>(hc));
    HalfcomplexToBins(n_, static_cast<const double*>(hc), out);
    return;
  }
  auto plan = static_cast<fftw_plan>(forward_plan_);
  if (Aligned(in) && Aligned(out) && !Overlap(in, in_bytes, out, out_bytes)) {
    // FFTW does not write to the input of an out-of-place r2c transform.
    fftw_execute_dft_r2c(plan, const_cast<double*>(in), AsFftw(out));
    return;
  }
  void* real;
  void* complex;
  Scratch().Get(in_bytes, out_bytes, &real, &complex);
  std::memcpy(real, in, in_bytes);
  fftw_execute_dft_r2c(plan, static_cast<double*>(real), static_cast<fftw_complex*>(complex));
  std::memcpy(static_cast<void*>(out), complex, out_bytes);
}

void RealFft::Inverse(const std::complex<double>* in, double* out) const {
  const std::size_t in_bytes = sizeof(fftw_complex) * (n_ / 2 + 1);
  const std::size_t out_bytes = sizeof(double) * n_;
  auto plan = static_cast<fftw_plan>(inverse_plan_);
  const double scale = 1.0 / n_;
  if (!inverse_destroys_input_ && Aligned(in) && Aligned(out) &&
      !Overlap(in, in_bytes, out, out_bytes)) {
    // Planned with FFTW_PRESERVE_INPUT, so `in` is only read.
    fftw_execute_dft_c2r(plan, AsFftw(const_cast<std::complex<double>*>(in)), out);
  } else {
    // The destroy-input plan (or an unaligned or overlapping call) works on a copy of `in`.
    void* complex;
    void* real;
    const bool direct = inverse_destroys_input_ && Aligned(out);
    Scratch().Get(in_bytes, direct ? 0 : out_bytes, &complex, &real);
    std::memcpy(complex, static_cast<const void*>(in), in_bytes);
    if (direct) {
      fftw_execute_dft_c2r(plan, static_cast<fftw_complex*>(complex), out);
    } else {
      fftw_execute_dft_c2r(plan, static_cast<fftw_complex*>(complex), static_cast<double*>(real));
      std::memcpy(out, real, out_bytes);
    }
  }
  for (int j = 0; j < n_; ++j) out[j] *= scale;
}

ComplexFft::ComplexFft(int n) : n_(n) {
  CheckOrDie(n >= 1, "ComplexFft needs n >= 1", n);
  AlignedBuffer a(sizeof(fftw_complex) * n);
  AlignedBuffer b(sizeof(fftw_complex) * n);
  std::lock_guard<std::mutex> lock(FftwPlannerMutex());
  forward_plan_ = fftw_plan_dft_1d(n, a.as<fftw_complex>(), b.as<fftw_complex>(), FFTW_FORWARD,
                                   FFTW_ESTIMATE);
  inverse_plan_ = fftw_plan_dft_1d(n, a.as<fftw_complex>(), b.as<fftw_complex>(), FFTW_BACKWARD,
                                   FFTW_ESTIMATE);
  CheckOrDie(forward_plan_ != nullptr && inverse_plan_ != nullptr, "FFTW could not plan", n);
}

ComplexFft::~ComplexFft() {
  std::lock_guard<std::mutex> lock(FftwPlannerMutex());
  fftw_destroy_plan(static_cast<fftw_plan>(forward_plan_));
  fftw_destroy_plan(static_cast<fftw_plan>(inverse_plan_));
}

namespace {

void ExecuteComplex(fftw_plan plan, int n, const std::complex<double>* in,
                    std::complex<double>* out) {
  const std::size_t bytes = sizeof(fftw_complex) * n;
  if (Aligned(in) && Aligned(out) && !Overlap(in, bytes, out, bytes)) {
    // FFTW does not write to the input of an out-of-place c2c transform.
    fftw_execute_dft(plan, AsFftw(const_cast<std::complex<double>*>(in)), AsFftw(out));
    return;
  }
  void* a;
  void* b;
  Scratch().Get(bytes, bytes, &a, &b);
  std::memcpy(a, static_cast<const void*>(in), bytes);
  fftw_execute_dft(plan, static_cast<fftw_complex*>(a), static_cast<fftw_complex*>(b));
  std::memcpy(static_cast<void*>(out), b, bytes);
}

}  // namespace

void ComplexFft::Forward(const std::complex<double>* in, std::complex<double>* out) const {
  ExecuteComplex(static_cast<fftw_plan>(forward_plan_), n_, in, out);
}

void ComplexFft::Inverse(const std::complex<double>* in, std::complex<double>* out) const {
  ExecuteComplex(static_cast<fftw_plan>(inverse_plan_), n_, in, out);
  const double scale = 1.0 / n_;
  for (int j = 0; j < n_; ++j) out[j] *= scale;
}

namespace {

template <typename Fft>
const Fft& Cached(int n) {
  static std::mutex* mutex = new std::mutex;
  static auto* cache = new std::map<int, std::unique_ptr<Fft>>;
  std::lock_guard<std::mutex> lock(*mutex);
  std::unique_ptr<Fft>& slot = (*cache)[n];
  if (slot == nullptr) slot = std::make_unique<Fft>(n);
  return *slot;
}

}  // namespace

const RealFft& CachedRealFft(int n) { return Cached<RealFft>(n); }
const ComplexFft& CachedComplexFft(int n) { return Cached<ComplexFft>(n); }

}  // namespace bearingcal
