// No heap allocation in the hot paths (issue 13): once a kernel has run once on inputs of a size
// (its plan made, its workspace grown), a second call of the same size allocates nothing.
//
// This binary replaces the global operator new/delete (every form: sized, array, aligned,
// nothrow) and the C allocator (malloc, calloc, realloc, memalign, posix_memalign,
// aligned_alloc, valloc, free), forwarding to glibc's __libc_* functions, and counts the calls
// made while counting is on. FFTW's fftw_malloc calls memalign (or malloc), not operator new, so
// both are counted. The replacement lives in this executable alone: it changes no other test.
//
// Each case warms the kernel up once, then counts three steady-state calls and expects zero.
// AllocationCounter.SeesEveryKind checks that the counter sees each kind of allocation here (a
// counter that silently saw nothing would pass every other case).
#include <malloc.h>

#include <atomic>
#include <cmath>
#include <complex>
#include <cstddef>
#include <cstdlib>
#include <new>
#include <random>
#include <string>
#include <vector>

#include <fftw3.h>

#include "gtest/gtest.h"
#include "model/dynamics.h"
#include "model/integrators.h"
#include "model/scalar.h"
#include "signal/band_selection.h"
#include "signal/envelope.h"
#include "signal/fft.h"
#include "signal/spectrum.h"

// ---------------------------------------------------------------------------------------------
// The counting allocator.

extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t count, size_t size);
void* __libc_realloc(void* p, size_t size);
void* __libc_memalign(size_t alignment, size_t size);
void* __libc_valloc(size_t size);
void* __libc_pvalloc(size_t size);
void __libc_free(void* p);
}

namespace {

std::atomic<bool> g_counting{false};
std::atomic<long> g_new_calls{0};      // operator new, every form
std::atomic<long> g_malloc_calls{0};   // the C allocator (FFTW's fftw_malloc among its callers)
std::atomic<size_t> g_first_size{0};   // the size of the first counted allocation, for messages

inline void CountNew(size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) {
    if (g_new_calls.fetch_add(1) + g_malloc_calls.load() == 0) g_first_size = size;
  }
}
inline void CountMalloc(size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) {
    if (g_malloc_calls.fetch_add(1) + g_new_calls.load() == 0) g_first_size = size;
  }
}

void* NewOrThrow(size_t size) {
  CountNew(size);
  void* p = __libc_malloc(size == 0 ? 1 : size);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* AlignedNewOrThrow(size_t size, std::align_val_t alignment) {
  CountNew(size);
  void* p = __libc_memalign(static_cast<size_t>(alignment), size == 0 ? 1 : size);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}

}  // namespace

extern "C" {
void* malloc(size_t size) {
  CountMalloc(size);
  return __libc_malloc(size);
}
void* calloc(size_t count, size_t size) {
  CountMalloc(count * size);
  return __libc_calloc(count, size);
}
void* realloc(void* p, size_t size) {
  CountMalloc(size);
  return __libc_realloc(p, size);
}
void* memalign(size_t alignment, size_t size) {
  CountMalloc(size);
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(size_t alignment, size_t size) {
  CountMalloc(size);
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, size_t alignment, size_t size) {
  CountMalloc(size);
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return 22;  // EINVAL
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}
void* valloc(size_t size) {
  CountMalloc(size);
  return __libc_valloc(size);
}
void* pvalloc(size_t size) {
  CountMalloc(size);
  return __libc_pvalloc(size);
}
void free(void* p) { __libc_free(p); }
}

void* operator new(size_t size) { return NewOrThrow(size); }
void* operator new[](size_t size) { return NewOrThrow(size); }
void* operator new(size_t size, const std::nothrow_t&) noexcept {
  CountNew(size);
  return __libc_malloc(size == 0 ? 1 : size);
}
void* operator new[](size_t size, const std::nothrow_t&) noexcept {
  CountNew(size);
  return __libc_malloc(size == 0 ? 1 : size);
}
void* operator new(size_t size, std::align_val_t alignment) {
  return AlignedNewOrThrow(size, alignment);
}
void* operator new[](size_t size, std::align_val_t alignment) {
  return AlignedNewOrThrow(size, alignment);
}
void* operator new(size_t size, std::align_val_t alignment, const std::nothrow_t&) noexcept {
  CountNew(size);
  return __libc_memalign(static_cast<size_t>(alignment), size == 0 ? 1 : size);
}
void* operator new[](size_t size, std::align_val_t alignment, const std::nothrow_t&) noexcept {
  CountNew(size);
  return __libc_memalign(static_cast<size_t>(alignment), size == 0 ? 1 : size);
}
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, size_t) noexcept { __libc_free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { __libc_free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  __libc_free(p);
}

namespace bearingcal {
namespace {

struct Counts {
  long news = 0;
  long mallocs = 0;
  size_t first_size = 0;
  long total() const { return news + mallocs; }
};

std::ostream& operator<<(std::ostream& os, const Counts& c) {
  return os << c.news << " operator new and " << c.mallocs
            << " malloc-family calls (the first of " << c.first_size << " bytes)";
}

// The allocations of `body` while counting is on.
template <typename Body>
Counts Count(const Body& body) {
  g_new_calls = 0;
  g_malloc_calls = 0;
  g_first_size = 0;
  g_counting = true;
  body();
  g_counting = false;
  return {g_new_calls.load(), g_malloc_calls.load(), g_first_size.load()};
}

// One warm-up call, then the allocations of three more.
template <typename Body>
Counts SteadyState(const Body& body) {
  body();
  return Count([&] {
    for (int i = 0; i < 3; ++i) body();
  });
}

constexpr double kPi = 3.14159265358979323846;
constexpr double kFs = 12000.0;

// Impulses at 107 Hz ringing a 3.3 kHz resonance, a 60 Hz line and white noise (as bench_signal).
std::vector<double> Record(double seconds) {
  const size_t n = static_cast<size_t>(seconds * kFs);
  std::vector<double> x(n, 0.0);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.3);
  const double wn = 2.0 * kPi * 3300.0, zeta = 0.05;
  for (double t0 = 0.001; t0 < seconds; t0 += 1.0 / 107.0) {
    const size_t i0 = static_cast<size_t>(t0 * kFs);
    for (size_t i = i0; i < std::min(n, i0 + 240); ++i) {
      const double t = (i - i0) / kFs;
      x[i] += std::exp(-zeta * wn * t) * std::sin(wn * t);
    }
  }
  for (size_t i = 0; i < n; ++i) x[i] += 2.0 * std::sin(2.0 * kPi * 60.0 * i / kFs) + noise(rng);
  return x;
}

template <typename J>
std::vector<J> JetRecord(const std::vector<double>& x) {
  std::vector<J> out(x.size());
  for (size_t j = 0; j < x.size(); ++j) {
    out[j] = J(x[j]);
    out[j].v[0] = std::sin(0.01 * j);  // a derivative channel with content
  }
  return out;
}

EnvelopeOptions SesOptions() {
  EnvelopeOptions o;
  o.band_lo_hz = 2000.0;
  o.band_hi_hz = 4500.0;
  o.max_frequency_hz = 1000.0;
  return o;
}

TEST(AllocationCounter, SeesEveryKind) {
  // Through opaque pointers, so that the compiler cannot elide the allocations.
  void* (*volatile c_malloc)(size_t) = &malloc;
  void (*volatile c_free)(void*) = &free;
  const Counts vector = Count([] {
    std::vector<double> v(1000, 1.0);
    EXPECT_EQ(v[999], 1.0);
  });
  EXPECT_EQ(vector.news, 1) << vector;
  const Counts c = Count([&] { c_free(c_malloc(1 << 20)); });
  EXPECT_EQ(c.mallocs, 1) << c;
  const Counts fftw = Count([] { fftw_free(fftw_malloc(1 << 20)); });
  EXPECT_GE(fftw.total(), 1) << "fftw_malloc was not seen: " << fftw;
  // A kernel's first call of a new size allocates, and is seen to.
  const std::vector<double> x = Record(0.37);
  EnvelopeSpectrum<double> ses;
  std::string error;
  const Counts first = Count([&] { ComputeEnvelopeSpectrum(x, kFs, SesOptions(), &ses, &error); });
  EXPECT_GT(first.total(), 0) << first;
}

TEST(NoAllocation, RealFftThroughThePlan) {
  const int n = 120000;
  const RealFft& fft = CachedRealFft(n);
  std::vector<double> x = Record(10.0);
  std::vector<std::complex<double>> spectrum(n / 2 + 1);
  const Counts aligned = SteadyState([&] {
    fft.Forward(x.data(), spectrum.data());
    fft.Inverse(spectrum.data(), x.data());
  });
  EXPECT_EQ(aligned.total(), 0) << aligned;
  // Arrays FFTW cannot use in place go through the thread's scratch, grown once.
  std::vector<double> shifted(n + 1);
  std::vector<std::complex<double>> shifted_spectrum(n / 2 + 2);
  double* in = shifted.data() + 1;
  auto* out = reinterpret_cast<std::complex<double>*>(reinterpret_cast<double*>(
                                                            shifted_spectrum.data()) + 1);
  const Counts unaligned = SteadyState([&] {
    fft.Forward(in, out);
    fft.Inverse(out, in);
  });
  EXPECT_EQ(unaligned.total(), 0) << unaligned;
}

TEST(NoAllocation, ComplexFftThroughThePlan) {
  const int n = 30000;
  const ComplexFft& fft = CachedComplexFft(n);
  std::vector<std::complex<double>> a(n), b(n);
  for (int j = 0; j < n; ++j) a[j] = {std::cos(0.1 * j), std::sin(0.3 * j)};
  const Counts out_of_place = SteadyState([&] {
    fft.Forward(a.data(), b.data());
    fft.Inverse(b.data(), a.data());
  });
  EXPECT_EQ(out_of_place.total(), 0) << out_of_place;
  const Counts in_place = SteadyState([&] {
    fft.Forward(a.data(), a.data());
    fft.Inverse(a.data(), a.data());
  });
  EXPECT_EQ(in_place.total(), 0) << in_place;
}

TEST(NoAllocation, HilbertEnvelope) {
  const std::vector<double> x = Record(10.0);
  std::vector<std::complex<double>> z;
  double z_fs = 0.0;
  std::string error;
  const Counts free_function = SteadyState([&] {
    ASSERT_TRUE(BandAnalyticSignal(x, kFs, 2000.0, 4500.0, &z, &z_fs, &error)) << error;
  });
  EXPECT_EQ(free_function.total(), 0) << free_function;
  EnvelopeWorkspace workspace;
  const Counts explicit_workspace = SteadyState([&] {
    BandAnalyticSignal(x, kFs, 2000.0, 4500.0, &z, &z_fs, &error, &workspace);
  });
  EXPECT_EQ(explicit_workspace.total(), 0) << explicit_workspace;
}

TEST(NoAllocation, SquaredEnvelopeSpectrum) {
  for (double seconds : {10.0, 60.0}) {
    const std::vector<double> x = Record(seconds);
    EnvelopeSpectrum<double> ses;
    std::string error;
    const Counts free_function = SteadyState([&] {
      ASSERT_TRUE(ComputeEnvelopeSpectrum(x, kFs, SesOptions(), &ses, &error)) << error;
    });
    EXPECT_EQ(free_function.total(), 0) << seconds << " s: " << free_function;
    EnvelopeWorkspace workspace;
    const Counts explicit_workspace = SteadyState(
        [&] { ComputeEnvelopeSpectrum(x, kFs, SesOptions(), &ses, &error, &workspace); });
    EXPECT_EQ(explicit_workspace.total(), 0) << seconds << " s: " << explicit_workspace;
  }
}

TEST(NoAllocation, SquaredEnvelopeSpectrumPrewhitened) {
  const std::vector<double> x = Record(10.0);
  EnvelopeOptions o = SesOptions();
  o.prewhiten = true;
  o.taper_hz = 100.0;
  EnvelopeSpectrum<double> ses;
  std::string error;
  const Counts counts = SteadyState([&] {
    ASSERT_TRUE(ComputeEnvelopeSpectrum(x, kFs, o, &ses, &error)) << error;
  });
  EXPECT_EQ(counts.total(), 0) << counts;
  std::vector<double> white;
  PrewhitenWorkspace workspace;
  const Counts prewhiten = SteadyState([&] { CepstrumPrewhiten(x, &white, &workspace); });
  EXPECT_EQ(prewhiten.total(), 0) << prewhiten;
}

TEST(NoAllocation, SquaredEnvelopeSpectrumOfJets) {
  // The calibration's Jacobians: one segment of 1 s in Jet (8 channels) and Jet4.
  const std::vector<double> x = Record(1.0);
  const std::vector<Jet> xj = JetRecord<Jet>(x);
  const std::vector<Jet4> xj4 = JetRecord<Jet4>(x);
  EnvelopeOptions o = SesOptions();
  o.max_frequency_hz = 600.0;
  EnvelopeSpectrum<Jet> ses;
  EnvelopeSpectrum<Jet4> ses4;
  std::string error;
  const Counts jet = SteadyState([&] {
    ASSERT_TRUE(ComputeEnvelopeSpectrum(xj, kFs, o, &ses, &error)) << error;
  });
  EXPECT_EQ(jet.total(), 0) << jet;
  const Counts jet4 = SteadyState([&] {
    ASSERT_TRUE(ComputeEnvelopeSpectrum(xj4, kFs, o, &ses4, &error)) << error;
  });
  EXPECT_EQ(jet4.total(), 0) << jet4;
}

TEST(NoAllocation, FastKurtogram) {
  for (double seconds : {10.0, 60.0}) {
    const std::vector<double> x = Record(seconds);
    BandSelection band;
    std::string error;
    const Counts free_function = SteadyState([&] {
      ASSERT_TRUE(SelectBandKurtogram(x, kFs, KurtogramOptions(), &band, &error)) << error;
    });
    EXPECT_EQ(free_function.total(), 0) << seconds << " s: " << free_function;
    BandSelectionWorkspace workspace;
    const Counts explicit_workspace = SteadyState([&] {
      SelectBandKurtogram(x, kFs, KurtogramOptions(), &band, &error, &workspace);
    });
    EXPECT_EQ(explicit_workspace.total(), 0) << seconds << " s: " << explicit_workspace;
  }
}

TEST(NoAllocation, Protrugram) {
  const std::vector<double> x = Record(10.0);
  ProtrugramOptions o;
  o.envelope_max_hz = 1000.0;
  BandSelection band;
  std::string error;
  const Counts counts = SteadyState([&] {
    ASSERT_TRUE(SelectBandProtrugram(x, kFs, o, &band, &error)) << error;
  });
  EXPECT_EQ(counts.total(), 0) << counts;
}

TEST(NoAllocation, WorkspacesGiveTheSameBits) {
  // A workspace reused across sizes gives what a fresh one gives.
  const std::vector<double> big = Record(10.0), small = Record(3.0);
  BandSelectionWorkspace reused;
  BandSelection a, b;
  std::string error;
  ASSERT_TRUE(SelectBandKurtogram(big, kFs, KurtogramOptions(), &a, &error, &reused)) << error;
  ASSERT_TRUE(SelectBandKurtogram(small, kFs, KurtogramOptions(), &a, &error, &reused)) << error;
  BandSelectionWorkspace fresh;
  ASSERT_TRUE(SelectBandKurtogram(small, kFs, KurtogramOptions(), &b, &error, &fresh)) << error;
  EXPECT_EQ(a.lo_hz, b.lo_hz);
  EXPECT_EQ(a.score, b.score);
  EXPECT_EQ(a.map.score, b.map.score);
  EXPECT_EQ(a.map.center_hz, b.map.center_hz);
  EnvelopeWorkspace ew;
  EnvelopeSpectrum<double> sa, sb;
  ASSERT_TRUE(ComputeEnvelopeSpectrum(big, kFs, SesOptions(), &sa, &error, &ew)) << error;
  ASSERT_TRUE(ComputeEnvelopeSpectrum(small, kFs, SesOptions(), &sa, &error, &ew)) << error;
  EnvelopeWorkspace fresh_envelope;
  ASSERT_TRUE(ComputeEnvelopeSpectrum(small, kFs, SesOptions(), &sb, &error, &fresh_envelope));
  EXPECT_EQ(sa.amplitude, sb.amplitude);
}

// The model's right-hand side and one RK4 step (model/dynamics.h, model/integrators.h), through
// the public API, on a state near the static equilibrium.
template <typename T>
void ExpectRk4StepAllocatesNothing() {
  ModelSetup s;
  s.geometry = Skf6205();
  s.shaft_rpm = 1772.0;
  ModelParameters<T> p;
  PreparedModel<T> pm;
  std::string error;
  ASSERT_TRUE(PrepareModel(s, p, 0.0, &pm, &error)) << error;
  const BallKinematics kinematics(s, 1.0);
  const BearingDynamics<T> dynamics(s, p, pm.derived);
  auto system = [&](double t, const StateVector<T>& x, StateVector<T>* dxdt) {
    KinematicFrame frame;
    kinematics.Evaluate(t, &frame);
    dynamics.Derivatives(frame, x, dxdt);
  };
  StateVector<T> x = pm.initial_state;
  StateVector<T> d;
  double t = 0.0;
  const double h = 1.0 / (8.0 * kFs);
  const Counts rhs = SteadyState([&] { system(t, x, &d); });
  EXPECT_EQ(rhs.total(), 0) << "the right-hand side: " << rhs;
  const Counts step = SteadyState([&] {
    Rk4Step(system, t, h, &x);
    t += h;
  });
  EXPECT_EQ(step.total(), 0) << "one RK4 step: " << step;
}

TEST(NoAllocation, ModelRightHandSideAndRk4Step) {
  ExpectRk4StepAllocatesNothing<double>();
  ExpectRk4StepAllocatesNothing<Jet>();
}

}  // namespace
}  // namespace bearingcal
