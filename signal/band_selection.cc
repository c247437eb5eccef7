#include "signal/band_selection.h"

#include <fftw3.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <utility>

#include "base/error.h"

namespace bearingcal {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string Num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// Checks the record and the rate shared by both selectors.
bool CheckSignal(const std::vector<double>& x, double fs_hz, std::string* error) {
  if (!std::isfinite(fs_hz) || fs_hz <= 0.0) {
    return Fail(error, "fs_hz must be a positive finite sampling rate (got " + Num(fs_hz) + ")");
  }
  if (x.empty()) return Fail(error, "the signal x is empty");
  for (size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i])) {
      return Fail(error, "the signal x holds a non-finite value (" + Num(x[i]) + ") at sample " +
                             std::to_string(i));
    }
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Fast kurtogram.

// MATLAB fir1(order, cutoff): Hamming-windowed ideal low-pass, cutoff as a fraction of Nyquist,
// scaled to unit gain at DC.
std::vector<double> Fir1Hamming(int order, double cutoff) {
  std::vector<double> h(order + 1);
  const double mid = 0.5 * order;
  double sum = 0.0;
  for (int i = 0; i <= order; ++i) {
    const double t = i - mid;
    const double sinc = t == 0.0 ? 1.0 : std::sin(kPi * cutoff * t) / (kPi * cutoff * t);
    const double w = 0.54 - 0.46 * std::cos(2.0 * kPi * i / order);
    h[i] = cutoff * sinc * w;
    sum += h[i];
  }
  for (double& v : h) v /= sum;
  return h;
}

// The tree runs in single precision (see the header); moments are accumulated in double.
// Vectors of four floats (GCC/Clang vector extension: SSE on x86-64, NEON on ARM, scalar code
// elsewhere), so that the filter loops are vectorised at any optimisation level.
using Sample = float;
typedef float Vec4 __attribute__((vector_size(16)));
constexpr int kLanes = 4;

inline Vec4 Load4(const Sample* p) {
  Vec4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void Store4(Sample* p, Vec4 v) { std::memcpy(p, &v, sizeof v); }
inline Vec4 Splat4(Sample s) { return Vec4{s, s, s, s}; }

// A quasi-analytic FIR h[k] = taps[k]·e^{i2π·num·k/den} followed by decimation by `factor`,
// applied as: demodulation u[q] = x[q]·e^{−i2π·num·q/den}, the real prototype `taps`, and
// decimation at positions factor − 1 + factor·m (MATLAB's y(factor:factor:end)). Both give the
// same samples up to the factor e^{i2π·num·(factor−1 + factor·m)/den}; the caller restores the
// part of it that matters (see Kurtogram::Process).
struct DecimatingFir {
  // One convolution term, coef·(u[factor·m + s_a] (+ u[factor·m + s_b] if folded)); s = factor −
  // 1 − k for tap k, i.e. phase stream r = s mod factor at index m + floor(s/factor).
  struct Term {
    Sample coef;
    int r_a, off_a, r_b, off_b;
  };
  DecimatingFir(const std::vector<double>& prototype, int num_, int den_, int factor_)
      : num(num_), den(den_), factor(factor_) {
    // The demodulating sequence of phase stream r, e^{−i2π·num·(factor·j + r)/den}, has period
    // den/gcd(factor, den) in j; 4 for every filter here, so one vector of it per stream.
    for (int r = 0; r < factor; ++r) {
      Vec4 c, s;
      for (int j = 0; j < kLanes; ++j) {
        const double arg = 2.0 * kPi * num * static_cast<double>(factor * j + r) / den;
        c[j] = static_cast<Sample>(std::cos(arg));
        s[j] = static_cast<Sample>(std::sin(arg));
      }
      demod_cos.push_back(c);
      demod_sin.push_back(s);
    }
    // Fold taps with equal coefficients (the prototypes are symmetric).
    const int n = static_cast<int>(prototype.size());
    std::vector<bool> used(n, false);
    auto place = [this](int k, int* r, int* off) {
      const int s = factor - 1 - k;
      *r = ((s % factor) + factor) % factor;
      *off = (s - *r) / factor;
    };
    for (int k = 0; k < n; ++k) {
      if (used[k]) continue;
      used[k] = true;
      Term t{static_cast<Sample>(prototype[k]), 0, 0, 0, 0};
      place(k, &t.r_a, &t.off_a);
      int partner = -1;
      for (int k2 = k + 1; k2 < n && partner < 0; ++k2) {
        if (!used[k2] && prototype[k2] == prototype[k]) partner = k2;
      }
      if (partner >= 0) {
        used[partner] = true;
        place(partner, &t.r_b, &t.off_b);
        folded.push_back(t);
      } else {
        single.push_back(t);
      }
    }
    pad = (n + factor - 1) / factor + 1;
    pad = (pad + kLanes - 1) / kLanes * kLanes;
  }
  int num, den, factor;
  int pad;  // leading zeros of each phase stream (zero initial state), a multiple of kLanes
  std::vector<Vec4> demod_cos, demod_sin;
  std::vector<Term> folded, single;
};

constexpr int kChunk = 4 * kLanes;  // outputs accumulated together in registers
constexpr size_t kMaxTerms = 32;    // convolution terms of a DecimatingFir (13 for the longest)

// Samples per phase stream: leading zeros, the data, trailing zeros for the last chunk.
size_t StreamLength(const DecimatingFir& f, size_t length) {
  const size_t data = (length + f.factor - 1) / f.factor;
  return f.pad + (data + kChunk - 1) / kChunk * kChunk + kChunk;
}
size_t StreamSpace(const DecimatingFir& f, size_t length) {
  return f.factor * StreamLength(f, length);
}

// Demodulates x and splits it into f.factor phase streams: stream r holds u[factor·j + r] at
// pad + j, zeros before and after the data.
void DemodSplit(const Sample* x_re, const Sample* x_im, size_t length, const DecimatingFir& f,
                size_t stream_len, Sample* sr, Sample* si) {
  const int d = f.factor;
  for (int r = 0; r < d; ++r) {
    Sample* dr = sr + r * stream_len;
    Sample* di = si + r * stream_len;
    std::fill(dr, dr + f.pad, Sample(0));
    std::fill(di, di + f.pad, Sample(0));
    const size_t cnt = length > static_cast<size_t>(r) ? (length - r + d - 1) / d : 0;
    const Vec4 c = f.demod_cos[r], s = f.demod_sin[r];
    size_t j = 0;
    for (; j + kLanes <= cnt; j += kLanes) {
      const size_t q = j * d + r;
      const Vec4 xr = {x_re[q], x_re[q + d], x_re[q + 2 * d], x_re[q + 3 * d]};
      if (x_im) {
        const Vec4 xi = {x_im[q], x_im[q + d], x_im[q + 2 * d], x_im[q + 3 * d]};
        Store4(dr + f.pad + j, xr * c + xi * s);  // (xr + i·xi)(c − i·s)
        Store4(di + f.pad + j, xi * c - xr * s);
      } else {
        Store4(dr + f.pad + j, xr * c);
        Store4(di + f.pad + j, -(xr * s));
      }
    }
    for (; j < cnt; ++j) {
      const size_t q = j * d + r;
      const int l = static_cast<int>(j % kLanes);
      const Sample xr = x_re[q], xi = x_im ? x_im[q] : Sample(0);
      dr[f.pad + j] = xr * c[l] + xi * s[l];
      di[f.pad + j] = xi * c[l] - xr * s[l];
    }
    std::fill(dr + f.pad + cnt, dr + stream_len, Sample(0));
    std::fill(di + f.pad + cnt, di + stream_len, Sample(0));
  }
}

// Partial moments of a node, accumulated as the node is produced: Σc, Σ|c|², Σ|c|⁴ and the
// cross terms that remove the mean exactly afterwards (see Moments::Sk).
struct Moments {
  double s1r = 0, s1i = 0, s2 = 0, s4 = 0, s3r = 0, s3i = 0, srr = 0, sii = 0, sri = 0;
  size_t n = 0;
  // ⟨|c − c̄|⁴⟩/⟨|c − c̄|²⟩² − 2 (0 if degenerate). With A = |c|², B = Re(c·conj μ), C = |μ|²:
  // |c − μ|² = A − 2B + C, so ⟨|c − μ|²⟩ = ⟨A⟩ − C and
  // ⟨|c − μ|⁴⟩ = ⟨A²⟩ + 4⟨B²⟩ + C² − 4⟨AB⟩ + 2C⟨A⟩ − 4C·⟨B⟩, ⟨B⟩ = C.
  double Sk() const {
    if (n < 2) return 0.0;
    const double inv = 1.0 / n;
    const double mr = s1r * inv, mi = s1i * inv, c = mr * mr + mi * mi;
    const double ea = s2 * inv, ea2 = s4 * inv;
    const double eb2 = (mr * mr * srr + 2.0 * mr * mi * sri + mi * mi * sii) * inv;
    const double eab = (mr * s3r + mi * s3i) * inv;
    const double m2 = ea - c;
    const double m4 = ea2 + 4.0 * eb2 + c * c - 4.0 * eab + 2.0 * c * ea - 4.0 * c * c;
    if (!(m2 > 0.0) || !std::isfinite(m4)) return 0.0;
    return m4 / (m2 * m2) - 2.0;
  }
};

// Adds outputs [begin, end) of a chunk (indices within the chunk) to the moments.
void AccumulateMoments(const Sample* yr, const Sample* yi, int begin, int end, Moments* mo) {
  // Sums over one chunk in single precision (≤ 16 terms), then into double.
  Sample s1r = 0, s1i = 0, s2 = 0, s4 = 0, s3r = 0, s3i = 0, srr = 0, sii = 0, sri = 0;
  for (int i = begin; i < end; ++i) {
    const Sample a = yr[i], b = yi[i], p = a * a + b * b;
    s1r += a;
    s1i += b;
    s2 += p;
    s4 += p * p;
    s3r += p * a;
    s3i += p * b;
    srr += a * a;
    sii += b * b;
    sri += a * b;
  }
  mo->s1r += s1r;
  mo->s1i += s1i;
  mo->s2 += s2;
  mo->s4 += s4;
  mo->s3r += s3r;
  mo->s3i += s3i;
  mo->srr += srr;
  mo->sii += sii;
  mo->sri += sri;
  mo->n += end > begin ? end - begin : 0;
}

// y[m] = rot(m)·Σ_k taps[k]·u[factor·m + factor − 1 − k], m < floor(length/factor), u the
// demodulated input (zero before q = 0), rot(m) = i^m if `rotate`, else 1. x_im may be null (real
// input). `sr`/`si` are scratch of at least StreamSpace(f, length) samples each; y may be null
// (only the moments wanted). The moments of y[skip …] are returned.
Moments DemodFilterDecimate(const Sample* x_re, const Sample* x_im, size_t length,
                            const DecimatingFir& f, bool rotate, size_t skip, Sample* sr,
                            Sample* si, Sample* y_re, Sample* y_im) {
  Moments mo;
  const size_t out_n = length / f.factor;
  if (out_n == 0) return mo;
  const size_t stream_len = StreamLength(f, length);
  DemodSplit(x_re, x_im, length, f, stream_len, sr, si);
  // Per term its stream offsets (two for a folded pair of equal taps, one otherwise).
  // Fixed arrays, not vectors: this runs once per node of the tree, and must not allocate.
  const size_t nf = f.folded.size(), ns = f.single.size();
  if (nf + ns > kMaxTerms) {
    std::fprintf(stderr, "bearingcal/signal/band_selection.cc: %zu FIR terms > %zu\n", nf + ns,
                 kMaxTerms);
    std::abort();
  }
  size_t oa[kMaxTerms], ob[kMaxTerms];
  Vec4 cf[kMaxTerms];
  for (size_t t = 0; t < nf + ns; ++t) {
    const DecimatingFir::Term& term = t < nf ? f.folded[t] : f.single[t - nf];
    cf[t] = Splat4(term.coef);
    oa[t] = term.r_a * stream_len + f.pad + term.off_a;
    ob[t] = term.r_b * stream_len + f.pad + term.off_b;
  }
  alignas(16) Sample vr[kChunk], vi[kChunk];
  for (size_t m0 = 0; m0 < out_n; m0 += kChunk) {
    Vec4 r0 = {}, r1 = {}, r2 = {}, r3 = {}, i0 = {}, i1 = {}, i2 = {}, i3 = {};
    for (size_t t = 0; t < nf; ++t) {
      const Vec4 c = cf[t];
      const Sample* ar = sr + oa[t] + m0;
      const Sample* br = sr + ob[t] + m0;
      const Sample* ai = si + oa[t] + m0;
      const Sample* bi = si + ob[t] + m0;
      r0 += c * (Load4(ar) + Load4(br));
      r1 += c * (Load4(ar + 4) + Load4(br + 4));
      r2 += c * (Load4(ar + 8) + Load4(br + 8));
      r3 += c * (Load4(ar + 12) + Load4(br + 12));
      i0 += c * (Load4(ai) + Load4(bi));
      i1 += c * (Load4(ai + 4) + Load4(bi + 4));
      i2 += c * (Load4(ai + 8) + Load4(bi + 8));
      i3 += c * (Load4(ai + 12) + Load4(bi + 12));
    }
    for (size_t t = nf; t < nf + ns; ++t) {
      const Vec4 c = cf[t];
      const Sample* ar = sr + oa[t] + m0;
      const Sample* ai = si + oa[t] + m0;
      r0 += c * Load4(ar);
      r1 += c * Load4(ar + 4);
      r2 += c * Load4(ar + 8);
      r3 += c * Load4(ar + 12);
      i0 += c * Load4(ai);
      i1 += c * Load4(ai + 4);
      i2 += c * Load4(ai + 8);
      i3 += c * Load4(ai + 12);
    }
    if (rotate) {  // multiply by i^m; m0 is a multiple of 4, so lane l gets i^l = 1, i, −1, −i
      const Vec4 rot_re = {1, 0, -1, 0}, rot_im = {0, 1, 0, -1};
      const Vec4 r[4] = {r0, r1, r2, r3}, im[4] = {i0, i1, i2, i3};
      for (int q = 0; q < 4; ++q) {
        Store4(vr + 4 * q, rot_re * r[q] - rot_im * im[q]);
        Store4(vi + 4 * q, rot_re * im[q] + rot_im * r[q]);
      }
    } else {
      Store4(vr, r0);
      Store4(vr + 4, r1);
      Store4(vr + 8, r2);
      Store4(vr + 12, r3);
      Store4(vi, i0);
      Store4(vi + 4, i1);
      Store4(vi + 8, i2);
      Store4(vi + 12, i3);
    }
    const int len = static_cast<int>(std::min<size_t>(kChunk, out_n - m0));
    if (y_re) {
      std::copy(vr, vr + len, y_re + m0);
      std::copy(vi, vi + len, y_im + m0);
    }
    const int begin = m0 >= skip ? 0 : static_cast<int>(std::min<size_t>(skip - m0, len));
    AccumulateMoments(vr, vi, begin, len, &mo);
  }
  return mo;
}

// Excess kurtosis of a real signal (level 0 of the kurtogram).
double RealExcessKurtosis(const std::vector<double>& x) {
  double m = 0.0;
  for (double v : x) m += v;
  m /= x.size();
  double s2 = 0.0, s4 = 0.0;
  for (double v : x) {
    const double p = (v - m) * (v - m);
    s2 += p;
    s4 += p * p;
  }
  s2 /= x.size();
  s4 /= x.size();
  if (!(s2 > 0.0)) return 0.0;
  return s4 / (s2 * s2) - 3.0;
}

// Uninitialised storage of at least n elements, grown (never shrunk) and kept.
template <typename V>
V* Grow(std::unique_ptr<V[]>* buffer, size_t* capacity, size_t n) {
  if (*buffer == nullptr || *capacity < n) {
    buffer->reset(new V[n]);
    *capacity = n;
  }
  return buffer->get();
}

// The 1/3-binary tree, depth first; fills map->score. Made once (the filters), then Reset for
// each record: its buffers grow to the largest record seen and are kept, so a record of a size
// seen before allocates nothing.
class Kurtogram {
 public:
  Kurtogram()
      : // h0 = b·e^{iπk/4}: demodulate by 1/8 cycle per sample.
        h0_(Fir1Hamming(16, 0.4), 1, 8, 2),
        // h1[k] = (−1)^{k+1} h0[15 − k] = −e^{−iπ/4}·b[k+1]·e^{i3πk/4} (b symmetric): the
        // prototype advanced by one tap, b[1..16], demodulated by 3/8.
        h1_(Advanced(Fir1Hamming(16, 0.4)), 3, 8, 2),
        // g_j = b3·e^{i2π(1/12 + j/6)k} = b3·e^{i2π(2j+1)k/12}.
        g_{DecimatingFir(Fir1Hamming(24, 0.8 / 3.0), 1, 12, 3),
           DecimatingFir(Fir1Hamming(24, 0.8 / 3.0), 3, 12, 3),
           DecimatingFir(Fir1Hamming(24, 0.8 / 3.0), 5, 12, 3)} {}

  // Sizes map->score (its storage reused) and the buffers for a record of n samples.
  void Reset(int levels, size_t n, BandScoreMap* map) {
    levels_ = levels;
    map_ = map;
    map->score.resize(2 * levels);
    map->score[0].assign(1, 0.0);
    for (int k = 1; k <= levels; ++k) map->score[2 * k - 1].assign(size_t{1} << k, 0.0);
    for (int k = 0; k <= levels - 2; ++k) map->score[2 * k + 2].assign(3 * (size_t{1} << k), 0.0);
    // One child buffer per depth (the two children of a node are made one after the other), and
    // the phase streams. Uninitialised: every sample is written before it is read.
    offset_.assign(levels + 2, 0);
    size_t len = n, total = 0;
    for (int k = 1; k <= levels; ++k) {
      len /= 2;
      offset_[k] = total;
      total += len;
    }
    Grow(&child_re_, &child_capacity_, total + 1);
    Grow(&child_im_, &child_capacity_im_, total + 1);
    const size_t space = std::max(StreamSpace(g_[0], n), StreamSpace(h0_, n));
    Grow(&stream_re_, &stream_capacity_, space);
    Grow(&stream_im_, &stream_capacity_im_, space);
  }

  // Node of depth `depth` and index `index` (depth 0 is the real signal: x_im null).
  void Process(const Sample* x_re, const Sample* x_im, size_t n, int depth, size_t index) {
    if (depth >= levels_) return;
    if (depth == 0 && levels_ >= 2) Ternary(x_re, x_im, n, 0, 0);
    // a[m] = (h0 ∗ x)[2m+1] = e^{iπ/4}·i^m·(b ∗ u)[2m+1]; d[m] = (−1)^{m+1}(h1 ∗ x)[2m+1] =
    // i·i^m·(b[1..] ∗ v)[2m+1]. The constant phases are dropped: no statistic of |c| and no later
    // (linear) filtering sees them; the rotation i^m moves each half band back to [0, rate/2].
    Sample* c_re = child_re_.get() + offset_[depth + 1];
    Sample* c_im = child_im_.get() + offset_[depth + 1];
    const size_t half = n / 2;
    const int row = 2 * (depth + 1) - 1;
    for (int branch = 0; branch < 2; ++branch) {
      const size_t child = 2 * index + branch;
      const Moments mo = DemodFilterDecimate(x_re, x_im, n, branch == 0 ? h0_ : h1_, true, kSkip,
                                             stream_re_.get(), stream_im_.get(), c_re, c_im);
      map_->score[row][child] = mo.Sk();
      if (depth + 1 <= levels_ - 2) Ternary(c_re, c_im, half, depth + 1, child);
      Process(c_re, c_im, half, depth + 1, child);
    }
  }

 private:
  static constexpr size_t kSkip = 16;  // first samples of each node left out (filter start-up)

  static std::vector<double> Advanced(std::vector<double> b) {
    b.erase(b.begin());
    return b;
  }
  // The three 1/3-band leaves of a node (no output rotation: only |c| is used).
  void Ternary(const Sample* x_re, const Sample* x_im, size_t n, int depth, size_t index) {
    const int row = 2 * depth + 2;
    for (int j = 0; j < 3; ++j) {
      const Moments mo = DemodFilterDecimate(x_re, x_im, n, g_[j], false, kSkip,
                                             stream_re_.get(), stream_im_.get(), nullptr, nullptr);
      map_->score[row][3 * index + j] = mo.Sk();
    }
  }

  int levels_ = 0;
  BandScoreMap* map_ = nullptr;
  DecimatingFir h0_, h1_;
  DecimatingFir g_[3];
  std::vector<size_t> offset_;
  std::unique_ptr<Sample[]> child_re_, child_im_, stream_re_, stream_im_;
  size_t child_capacity_ = 0, child_capacity_im_ = 0, stream_capacity_ = 0,
         stream_capacity_im_ = 0;
};

int DefaultKurtogramLevels(size_t n) {
  if (n < 2) return 0;
  const int l = static_cast<int>(std::floor(std::log2(static_cast<double>(n)))) - 7;
  return std::min(8, l);
}

// ---------------------------------------------------------------------------------------------
// Protrugram.

// Smallest 2^a·3^b·5^c·7^d ≥ n.
size_t NextSmooth(size_t n) {
  if (n <= 1) return 1;
  for (size_t m = n;; ++m) {
    size_t r = m;
    for (size_t p : {2, 3, 5, 7}) {
      while (r % p == 0) r /= p;
    }
    if (r == 1) return m;
  }
}

// Largest 2^a·3^b·5^c·7^d ≤ n (n ≥ 1).
size_t PrevSmooth(size_t n) {
  for (size_t m = n; m > 1; --m) {
    size_t r = m;
    for (size_t p : {2, 3, 5, 7}) {
      while (r % p == 0) r /= p;
    }
    if (r == 1) return m;
  }
  return 1;
}

// FFTW buffers.
struct FftwFree {
  void operator()(void* p) const { fftw_free(p); }
};
using RealBuf = std::unique_ptr<double[], FftwFree>;
using CxBuf = std::unique_ptr<fftw_complex[], FftwFree>;
RealBuf AllocReal(size_t n) { return RealBuf(fftw_alloc_real(std::max<size_t>(n, 1))); }
CxBuf AllocCx(size_t n) { return CxBuf(fftw_alloc_complex(std::max<size_t>(n, 1))); }

// Plans made once per size, for the process (FFTW's planner is not thread-safe, so planning is
// serialised; executing a plan on new arrays is).
// TODO(signal): share signal/fft.h's plan cache once it exists.
class PlanCache {
 public:
  static PlanCache& Get() {
    static PlanCache* cache = new PlanCache();
    return *cache;
  }
  fftw_plan RealForward(int n) { return Plan(&r2c_, n, true); }
  fftw_plan ComplexBackward(int n) { return Plan(&c2c_, n, false); }

 private:
  fftw_plan Plan(std::map<int, fftw_plan>* cache, int n, bool r2c) {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = cache->find(n);
    if (it != cache->end()) return it->second;
    fftw_plan p;
    if (r2c) {
      RealBuf in = AllocReal(n);
      CxBuf out = AllocCx(n / 2 + 1);
      p = fftw_plan_dft_r2c_1d(n, in.get(), out.get(), kFlags);
    } else {
      CxBuf in = AllocCx(n), out = AllocCx(n);
      p = fftw_plan_dft_1d(n, in.get(), out.get(), FFTW_BACKWARD, kFlags);
    }
    (*cache)[n] = p;
    return p;
  }
  static constexpr unsigned kFlags = FFTW_ESTIMATE;
  std::mutex mu_;
  std::map<int, fftw_plan> r2c_, c2c_;
};

// Pearson kurtosis m4/m2² of values v[0..n).
double PearsonKurtosis(const double* v, size_t n) {
  double m = 0.0;
  for (size_t i = 0; i < n; ++i) m += v[i];
  m /= n;
  double s2 = 0.0, s4 = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double p = (v[i] - m) * (v[i] - m);
    s2 += p;
    s4 += p * p;
  }
  s2 /= n;
  s4 /= n;
  if (!(s2 > 0.0)) return 0.0;
  return s4 / (s2 * s2);
}

// An FFTW buffer of at least n elements, grown (never shrunk) and kept.
template <typename Buf>
auto GrowFftw(Buf* buffer, size_t* capacity, size_t n, Buf (*alloc)(size_t))
    -> decltype(buffer->get()) {
  if (*buffer == nullptr || *capacity < n) {
    buffer->reset();
    *buffer = alloc(n);
    *capacity = n;
  }
  return buffer->get();
}

// The parts of *out a selector writes in full are left to it, so that their storage is reused.
void ResetScalars(BandSelection* out) {
  out->lo_hz = out->hi_hz = out->score = 0.0;
  out->level = 0;
}

}  // namespace

struct BandSelectionWorkspace::Buffers {
  // Fast kurtogram: the tree (filters and node buffers) and the record's single-precision copy.
  std::unique_ptr<Kurtogram> kurtogram;
  std::unique_ptr<Sample[]> samples;
  size_t samples_capacity = 0;
  // Protrugram: the record and its spectrum, and one band's arrays.
  RealBuf record, envelope;
  CxBuf spectrum, band, analytic, envelope_spectrum;
  size_t record_capacity = 0, envelope_capacity = 0, spectrum_capacity = 0, band_capacity = 0,
         analytic_capacity = 0, envelope_spectrum_capacity = 0;
  std::vector<double> window, amplitude;
};

BandSelectionWorkspace::BandSelectionWorkspace() : buffers_(new Buffers) {}
BandSelectionWorkspace::~BandSelectionWorkspace() = default;
BandSelectionWorkspace::BandSelectionWorkspace(BandSelectionWorkspace&&) noexcept = default;
BandSelectionWorkspace& BandSelectionWorkspace::operator=(BandSelectionWorkspace&&) noexcept =
    default;

namespace {

// The workspace of a call: the caller's, or else this thread's own (kept until the thread exits).
BandSelectionWorkspace::Buffers& WorkspaceOf(BandSelectionWorkspace* workspace) {
  if (workspace != nullptr) return workspace->buffers();
  thread_local BandSelectionWorkspace own;
  return own.buffers();
}

}  // namespace

// ---------------------------------------------------------------------------------------------

bool ProtrugramOptions::IsValid(double fs_hz, std::string* error) const {
  if (!std::isfinite(fs_hz) || fs_hz <= 0.0) {
    return Fail(error, "fs_hz must be a positive finite sampling rate (got " + Num(fs_hz) + ")");
  }
  const double nyq = 0.5 * fs_hz;
  const std::pair<const char*, double> fields[] = {
      {"bandwidth_hz", bandwidth_hz},       {"step_hz", step_hz}, {"envelope_max_hz", envelope_max_hz},
      {"envelope_min_hz", envelope_min_hz}, {"min_hz", min_hz},   {"max_hz", max_hz}};
  for (const auto& f : fields) {
    if (!std::isfinite(f.second) || f.second < 0.0) {
      return Fail(error, std::string("ProtrugramOptions.") + f.first +
                             " must be finite and >= 0 (got " + Num(f.second) + ")");
    }
  }
  if (bandwidth_hz > nyq) {
    return Fail(error, "ProtrugramOptions.bandwidth_hz = " + Num(bandwidth_hz) +
                           " Hz exceeds the Nyquist frequency " + Num(nyq) + " Hz (fs_hz/2)");
  }
  if (max_hz > nyq) {
    return Fail(error, "ProtrugramOptions.max_hz = " + Num(max_hz) +
                           " Hz exceeds the Nyquist frequency " + Num(nyq) + " Hz (fs_hz/2)");
  }
  const bool whole = min_hz == 0.0 && max_hz == 0.0;
  const double lo = whole ? 0.0 : min_hz, hi = whole ? nyq : max_hz;
  if (!(hi > lo)) {
    return Fail(error, "ProtrugramOptions.min_hz = " + Num(min_hz) +
                           " must be below max_hz = " + Num(max_hz) + " (or both 0 for [0, fs/2])");
  }
  if (!(envelope_max_hz > 0.0)) {
    return Fail(error, "ProtrugramOptions.envelope_max_hz must be > 0 (several times the highest "
                       "fault frequency of interest)");
  }
  const double bw = bandwidth_hz > 0.0 ? bandwidth_hz : std::max(envelope_max_hz, fs_hz / 40.0);
  if (bw > hi - lo) {
    return Fail(error, "ProtrugramOptions.bandwidth_hz = " + Num(bw) + " Hz" +
                           (bandwidth_hz > 0.0 ? "" : " (the default max(envelope_max_hz, fs/40))") +
                           " does not fit the search range [" + Num(lo) + ", " + Num(hi) + "] Hz");
  }
  if (!(envelope_min_hz < std::min(envelope_max_hz, bw))) {
    return Fail(error, "ProtrugramOptions.envelope_min_hz = " + Num(envelope_min_hz) +
                           " must be below min(envelope_max_hz, bandwidth) = " +
                           Num(std::min(envelope_max_hz, bw)) + " Hz");
  }
  const double step = step_hz > 0.0 ? step_hz : 0.25 * bw;
  if ((hi - lo - bw) / step > 100000.0) {
    return Fail(error, "ProtrugramOptions.step_hz = " + Num(step) +
                           " Hz gives more than 100000 bands; use a larger step");
  }
  return true;
}

bool KurtogramOptions::IsValid(int n, std::string* error) const {
  if (levels < 0) {
    return Fail(error, "KurtogramOptions.levels must be >= 0 (0: the default floor(log2 N) - 7, "
                       "at most 8); got " + std::to_string(levels));
  }
  if (n < 256) {
    return Fail(error, "the fast kurtogram needs at least 256 samples (got " + std::to_string(n) +
                           ")");
  }
  const double max_levels = std::log2(static_cast<double>(n)) - 7.0;
  if (levels > 0 && levels > max_levels + 1e-12) {
    return Fail(error, "KurtogramOptions.levels = " + std::to_string(levels) + " is too deep for " +
                           std::to_string(n) + " samples: at most log2(N) - 7 = " +
                           Num(std::floor(max_levels)) +
                           " (>= 128 samples in the deepest band)");
  }
  return true;
}

bool SelectBandKurtogram(const std::vector<double>& x, double fs_hz,
                         const KurtogramOptions& options, BandSelection* out, std::string* error,
                         BandSelectionWorkspace* workspace) {
  if (!CheckSignal(x, fs_hz, error)) return false;
  if (x.size() > static_cast<size_t>(1) << 30) return Fail(error, "the signal x is too long");
  if (!options.IsValid(static_cast<int>(x.size()), error)) return false;
  const int levels = options.levels > 0 ? options.levels : DefaultKurtogramLevels(x.size());

  BandSelectionWorkspace::Buffers& ws = WorkspaceOf(workspace);
  ResetScalars(out);
  out->method = "kurtogram";
  BandScoreMap& map = out->map;
  map.score_name = "spectral kurtosis";

  // Mean removed; the tree runs on a single-precision copy.
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= x.size();
  Sample* xs = Grow(&ws.samples, &ws.samples_capacity, x.size());
  for (size_t i = 0; i < x.size(); ++i) xs[i] = static_cast<Sample>(x[i] - mean);
  if (ws.kurtogram == nullptr) ws.kurtogram = std::make_unique<Kurtogram>();
  Kurtogram& tree = *ws.kurtogram;
  tree.Reset(levels, x.size(), &map);  // sizes map.score
  map.score[0][0] = RealExcessKurtosis(x);
  tree.Process(xs, nullptr, x.size(), 0, 0);

  // Row geometry.
  const size_t rows = map.score.size();
  map.bandwidth_hz.resize(rows);
  map.level.resize(rows);
  map.center_hz.resize(rows);
  const double log3 = std::log2(3.0) - 1.0;
  for (size_t r = 0; r < rows; ++r) {
    double level = 0.0, bw = 0.5 * fs_hz;
    if (r > 0 && r % 2 == 1) {  // binary depth (r + 1)/2
      const int k2 = static_cast<int>((r + 1) / 2);
      level = k2;
      bw = fs_hz / std::ldexp(1.0, k2 + 1);
    } else if (r > 0) {  // ternary from depth (r − 2)/2
      const int k3 = static_cast<int>((r - 2) / 2);
      level = k3 + 1 + log3;
      bw = fs_hz / (3.0 * std::ldexp(1.0, k3 + 1));
    }
    map.level[r] = level;
    map.bandwidth_hz[r] = bw;
    map.center_hz[r].resize(map.score[r].size());
    for (size_t i = 0; i < map.score[r].size(); ++i) map.center_hz[r][i] = (i + 0.5) * bw;
  }
  // The maximum; ties go to the lower level (rows are in increasing level), then lower frequency.
  size_t best_r = 0, best_i = 0;
  double best = map.score[0][0];
  for (size_t r = 0; r < rows; ++r) {
    for (size_t i = 0; i < map.score[r].size(); ++i) {
      if (map.score[r][i] > best) {
        best = map.score[r][i];
        best_r = r;
        best_i = i;
      }
    }
  }
  const double bw = map.bandwidth_hz[best_r];
  const double fc = map.center_hz[best_r][best_i];
  out->lo_hz = std::max(0.0, fc - 0.5 * bw);
  out->hi_hz = std::min(0.5 * fs_hz, fc + 0.5 * bw);
  out->score = best;
  out->level = static_cast<int>(best_r);
  return true;
}

bool SelectBandProtrugram(const std::vector<double>& x, double fs_hz,
                          const ProtrugramOptions& options, BandSelection* out, std::string* error,
                          BandSelectionWorkspace* workspace) {
  if (!CheckSignal(x, fs_hz, error)) return false;
  if (!options.IsValid(fs_hz, error)) return false;
  const double nyq = 0.5 * fs_hz;
  const bool whole = options.min_hz == 0.0 && options.max_hz == 0.0;
  const double range_lo = whole ? 0.0 : options.min_hz;
  const double range_hi = whole ? nyq : options.max_hz;
  const double bw = options.bandwidth_hz > 0.0 ? options.bandwidth_hz
                                               : std::max(options.envelope_max_hz, fs_hz / 40.0);
  const double step = options.step_hz > 0.0 ? options.step_hz : 0.25 * bw;
  const double env_lo = options.envelope_min_hz;
  const double env_hi = std::min(options.envelope_max_hz, bw);

  // One real FFT of the (mean-removed, 7-smooth-truncated) record.
  const size_t n = PrevSmooth(x.size());
  const double df = fs_hz / n;
  const long band_bins = static_cast<long>(std::floor(bw / df));
  if (band_bins < 16) {
    return Fail(error, "the record is too short for ProtrugramOptions.bandwidth_hz = " + Num(bw) +
                           " Hz: " + std::to_string(x.size()) + " samples give a resolution of " +
                           Num(df) + " Hz, so a band holds " + std::to_string(band_bins) +
                           " bins (need >= 16)");
  }
  const long env_j_lo = std::max<long>(2, static_cast<long>(std::ceil(env_lo / df - 1e-9)));
  const long env_j_hi = static_cast<long>(std::floor(env_hi / df + 1e-9));
  if (env_j_hi - env_j_lo + 1 < 8) {
    return Fail(error, "the record is too short for the envelope range [" + Num(env_lo) + ", " +
                           Num(env_hi) + "] Hz (ProtrugramOptions.envelope_min_hz/max_hz): " +
                           "at the resolution " + Num(df) + " Hz it holds fewer than 8 bins");
  }
  BandSelectionWorkspace::Buffers& ws = WorkspaceOf(workspace);
  PlanCache& plans = PlanCache::Get();
  fftw_complex* spec = GrowFftw(&ws.spectrum, &ws.spectrum_capacity, n / 2 + 1, AllocCx);
  {
    double* xin = GrowFftw(&ws.record, &ws.record_capacity, n, AllocReal);
    double mean = 0.0;
    for (size_t i = 0; i < n; ++i) mean += x[i];
    mean /= n;
    for (size_t i = 0; i < n; ++i) xin[i] = x[i] - mean;
    fftw_execute_dft_r2c(plans.RealForward(static_cast<int>(n)), xin, spec);
  }
  const long nbins = static_cast<long>(n / 2);

  ResetScalars(out);
  out->method = "protrugram";
  BandScoreMap& map = out->map;
  map.score_name = "kurtosis of envelope-spectrum amplitudes";
  map.bandwidth_hz.assign(1, bw);
  map.level.assign(1, 0.0);
  map.center_hz.resize(1);
  map.score.resize(1);
  std::vector<double>& centers = map.center_hz[0];
  std::vector<double>& scores = map.score[0];
  centers.clear();
  scores.clear();

  // Per band: its bins at base band in M ≥ 2K points, inverse FFT, |z|², mean off, Hann, FFT.
  // A band holds at most band_bins + 1 bins; one M serves every band.
  const size_t m = NextSmooth(static_cast<size_t>(2 * std::max(band_bins + 1, env_j_hi + 1)));
  fftw_complex* zf = GrowFftw(&ws.band, &ws.band_capacity, m, AllocCx);
  fftw_complex* zt = GrowFftw(&ws.analytic, &ws.analytic_capacity, m, AllocCx);
  fftw_complex* ef =
      GrowFftw(&ws.envelope_spectrum, &ws.envelope_spectrum_capacity, m / 2 + 1, AllocCx);
  double* e = GrowFftw(&ws.envelope, &ws.envelope_capacity, m, AllocReal);
  std::vector<double>& window = ws.window;
  std::vector<double>& amp = ws.amplitude;
  window.resize(m);
  amp.resize(env_j_hi - env_j_lo + 1);
  for (size_t j = 0; j < m; ++j) window[j] = 0.5 - 0.5 * std::cos(2.0 * kPi * j / m);
  const fftw_plan backward = plans.ComplexBackward(static_cast<int>(m));
  const fftw_plan forward = plans.RealForward(static_cast<int>(m));
  const long count = static_cast<long>(std::floor((range_hi - range_lo - bw) / step + 1e-9)) + 1;
  for (long b = 0; b < count; ++b) {
    const double lo = range_lo + b * step, hi = lo + bw;
    const long k_lo = std::max<long>(0, static_cast<long>(std::ceil(lo / df - 1e-9)));
    const long k_hi = std::min(nbins, static_cast<long>(std::floor(hi / df + 1e-9)));
    const long kk = k_hi - k_lo + 1;
    for (long j = 0; j < kk; ++j) {
      zf[j][0] = spec[k_lo + j][0];
      zf[j][1] = spec[k_lo + j][1];
    }
    for (size_t j = kk; j < m; ++j) zf[j][0] = zf[j][1] = 0.0;
    fftw_execute_dft(backward, zf, zt);
    double mean = 0.0;
    for (size_t j = 0; j < m; ++j) {
      const double p = zt[j][0] * zt[j][0] + zt[j][1] * zt[j][1];
      e[j] = p;
      mean += p;
    }
    mean /= m;
    for (size_t j = 0; j < m; ++j) e[j] = (e[j] - mean) * window[j];
    fftw_execute_dft_r2c(forward, e, ef);
    for (long j = env_j_lo; j <= env_j_hi; ++j) {
      amp[j - env_j_lo] = std::hypot(ef[j][0], ef[j][1]);
    }
    centers.push_back(lo + 0.5 * bw);
    scores.push_back(PearsonKurtosis(amp.data(), amp.size()));
  }
  size_t best = 0;
  for (size_t i = 1; i < scores.size(); ++i) {
    if (scores[i] > scores[best]) best = i;
  }
  out->lo_hz = centers[best] - 0.5 * bw;
  out->hi_hz = centers[best] + 0.5 * bw;
  out->score = scores[best];
  out->level = 0;
  return true;
}

bool FixedBand(double lo_hz, double hi_hz, double fs_hz, BandSelection* out, std::string* error) {
  if (!std::isfinite(fs_hz) || fs_hz <= 0.0) {
    return Fail(error, "fs_hz must be a positive finite sampling rate (got " + Num(fs_hz) + ")");
  }
  if (!std::isfinite(lo_hz) || lo_hz < 0.0) {
    return Fail(error, "band LO must be finite and >= 0 Hz (got " + Num(lo_hz) + ")");
  }
  if (!std::isfinite(hi_hz) || !(hi_hz > lo_hz)) {
    return Fail(error, "band HI must be finite and above LO = " + Num(lo_hz) + " Hz (got " +
                           Num(hi_hz) + ")");
  }
  if (hi_hz > 0.5 * fs_hz) {
    return Fail(error, "band HI = " + Num(hi_hz) + " Hz exceeds the Nyquist frequency " +
                           Num(0.5 * fs_hz) + " Hz of a " + Num(fs_hz) + " Hz record");
  }
  *out = BandSelection();
  out->lo_hz = lo_hz;
  out->hi_hz = hi_hz;
  out->method = "fixed";
  return true;
}

bool ParseBandSpec(const std::string& spec, std::string* method, double* lo_hz, double* hi_hz,
                   std::string* error) {
  const std::string usage =
      "expected \"protrugram\", \"kurtogram\" or LO:HI in Hz (e.g. \"2000:4000\")";
  size_t b = 0, e = spec.size();
  while (b < e && std::isspace(static_cast<unsigned char>(spec[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(spec[e - 1]))) --e;
  std::string s = spec.substr(b, e - b);
  std::string lower = s;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (lower == "protrugram" || lower == "kurtogram") {
    if (method) *method = lower;
    if (lo_hz) *lo_hz = 0.0;
    if (hi_hz) *hi_hz = 0.0;
    return true;
  }
  const size_t colon = s.find(':');
  if (s.empty() || colon == std::string::npos || s.find(':', colon + 1) != std::string::npos) {
    return Fail(error, "band \"" + spec + "\": " + usage);
  }
  auto parse = [](const std::string& t, double* v) {
    if (t.empty() || std::isspace(static_cast<unsigned char>(t.front())) ||
        std::isspace(static_cast<unsigned char>(t.back()))) {
      return false;
    }
    char* end = nullptr;
    errno = 0;
    *v = std::strtod(t.c_str(), &end);
    return errno == 0 && end == t.c_str() + t.size() && std::isfinite(*v);
  };
  double lo = 0.0, hi = 0.0;
  if (!parse(s.substr(0, colon), &lo)) {
    return Fail(error, "band \"" + spec + "\": LO \"" + s.substr(0, colon) +
                           "\" is not a finite number; " + usage);
  }
  if (!parse(s.substr(colon + 1), &hi)) {
    return Fail(error, "band \"" + spec + "\": HI \"" + s.substr(colon + 1) +
                           "\" is not a finite number; " + usage);
  }
  if (lo < 0.0) return Fail(error, "band \"" + spec + "\": LO must be >= 0 Hz");
  if (!(hi > lo)) return Fail(error, "band \"" + spec + "\": HI must be above LO");
  if (method) *method = "fixed";
  if (lo_hz) *lo_hz = lo;
  if (hi_hz) *hi_hz = hi;
  return true;
}

}  // namespace bearingcal
