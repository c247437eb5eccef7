// The calibration features (calibrate/features.h) on their own, against closed forms. A twin fit
// builds its "measured" and its simulated features with the same code, so a symmetric bug (the
// wrong harmonic, a wrong bin, a factor in the level) cancels there; here every number is known
// beforehand.
//
// The signal used throughout: a carrier c_0 cos 2π f_c t with upper sidebands c_i cos 2π(f_c +
// i f_0)t, i = 1 … 5, all on bins (fs = 12 kHz, 1 s segments: δ = 1 Hz; f_0 = 100 Hz, f_c =
// 3 kHz) and inside the band. Its analytic signal is z = Σ c_i e^{2πi(f_c + i f_0)t}, so the
// squared envelope |z|² = Σ c_i² + Σ_{i<j} 2 c_i c_j cos 2π (j − i) f_0 t is a sum of cosines
// at the harmonics h f_0 of amplitudes A_h = 2 Σ_{j − i = h} c_i c_j: the SES reads A_h at bin
// h f_0 (signal/envelope.h, "Scaling"), and with the Hann window A_h/2 at each neighbour, zero
// elsewhere, so the line power of harmonic h (a 2-bin half-width window) is exactly
// 1.5·A_h² (Hann's equivalent noise bandwidth, 1.5 bins).
//
// Each "Catches" below names one-line mutations of calibrate/features.cc that were applied (to a
// copy compiled with the library's flags and linked in its place) and fail the test: harmonic
// n + 1, the window a bin up, bin 0 counted, a for a², 20 log10, the floor's factor 2w, guard,
// reach, centre and a for a², the shape's mean over all features or over J − 1, σ without
// √(1 + 1/S), without floor_db, or with the variance over S, the sub-band line at 2 f, its SES
// cut at f, its centres over J, its width 2 f, the simulated side without the measured floor, a
// tracking step of δ.
#include "calibrate/features.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "calibrate/calibration.h"
#include "ceres/jet.h"
#include "data/recording.h"
#include "gtest/gtest.h"
#include "signal/envelope.h"

namespace bearingcal {
namespace {

using Jet = ceres::Jet<double, 8>;

constexpr double kFs = 12000.0;
constexpr double kF0 = 100.0;   // the fault fundamental, Hz
constexpr double kFc = 3000.0;  // the carrier, Hz
// Sideband amplitudes c_0 … c_5 (c_0 the carrier): the harmonics' A_h differ from each other by
// more than 3 dB, so reading harmonic h + 1 for h, or a level 2× off, is far outside tolerance.
const std::vector<double> kC = {1.0, 0.3, 0.12, 0.05, 0.02, 0.008};

// A_h = 2 Σ_{j − i = h} c_i c_j over the sidebands i, j in [first, last].
double EnvelopeAmplitude(int h, int first = 0, int last = 5) {
  double a = 0;
  for (int i = first; i + h <= last; ++i) a += 2.0 * kC[i] * kC[i + h];
  return a;
}

double Db10(double p) { return 10.0 * std::log10(p); }

// `seconds` of the carrier and its sidebands, segment s scaled by gain[s] (1 s segments).
std::vector<double> Signal(double seconds, const std::vector<double>& gain = {}) {
  const size_t n = static_cast<size_t>(std::lround(seconds * kFs));
  std::vector<double> x(n, 0.0);
  for (size_t j = 0; j < n; ++j) {
    const double t = j / kFs;
    double v = 0;
    for (int i = 0; i <= 5; ++i) v += kC[i] * std::cos(2 * M_PI * (kFc + i * kF0) * t);
    const size_t s = j / static_cast<size_t>(kFs);
    x[j] = (gain.empty() ? 1.0 : gain[s]) * v;
  }
  return x;
}

EnvelopeOptions Band(double lo, double hi, double max_hz) {
  EnvelopeOptions e;
  e.band_lo_hz = lo;
  e.band_hi_hz = hi;
  e.max_frequency_hz = max_hz;
  e.window = WindowKind::kHann;
  e.squared = true;
  return e;
}

EnvelopeSpectrum<double> Spectrum(double resolution_hz, std::vector<double> amplitude) {
  EnvelopeSpectrum<double> s;
  s.resolution_hz = resolution_hz;
  for (size_t k = 0; k < amplitude.size(); ++k) s.frequency_hz.push_back(k * resolution_hz);
  s.amplitude = std::move(amplitude);
  return s;
}

// Catches: a line window one bin off (⌈hz/δ − w⌉ ± 1, ⌊hz/δ + w⌋ ± 1), amplitudes summed instead
// of their squares, bin 0 (the mean) counted.
TEST(LinePowerTest, SumsTheSquaredAmplitudesWithinTheWindowAndNothingElse) {
  std::vector<double> a(400, 0.0);
  a[199] = 0.5, a[200] = 1.0, a[201] = 0.5;  // a Hann main lobe at bin 200 (100 Hz at δ = 0.5)
  a[198] = 0.1, a[202] = 0.2;                 // inside the window (|k − 200| ≤ 2)
  a[197] = 10.0, a[203] = 20.0;               // just outside it
  const EnvelopeSpectrum<double> s = Spectrum(0.5, a);
  EXPECT_NEAR(features::LinePower(s, 100.0, 2.0), 1.5 + 0.01 + 0.04, 1e-12);
  // Between bins (200.5): bins 199 … 202.
  EXPECT_NEAR(features::LinePower(s, 100.25, 2.0), 0.25 + 1.0 + 0.25 + 0.04, 1e-12);
  // A half width of 1 bin: 199 … 201.
  EXPECT_NEAR(features::LinePower(s, 100.0, 1.0), 1.5, 1e-12);
  // Bin 0 never counts; the window is clipped to the spectrum at both ends.
  std::vector<double> b(10, 1.0);
  b[0] = 100.0;
  EXPECT_NEAR(features::LinePower(Spectrum(1.0, b), 1.0, 2.0), 3.0, 1e-12);  // bins 1 … 3
  EXPECT_NEAR(features::LinePower(Spectrum(1.0, b), 9.0, 2.0), 3.0, 1e-12);  // bins 7 … 9
  // The Jet path: the same value, and d(Σ a²) = Σ 2 a da.
  EnvelopeSpectrum<Jet> sj;
  sj.resolution_hz = 0.5;
  for (size_t k = 0; k < a.size(); ++k) sj.amplitude.push_back(Jet(a[k], 0));  // da_k/dp = 1
  const Jet pj = features::LinePower(sj, 100.0, 2.0);
  EXPECT_NEAR(pj.a, 1.55, 1e-12);
  EXPECT_NEAR(pj.v[0], 2.0 * (0.1 + 0.5 + 1.0 + 0.5 + 0.2), 1e-12);
}

// The floor's neighbourhood: reach max(8, ⌈10 Hz/δ⌉) = 20 bins at δ = 0.5, guard ⌈w⌉ + 1 = 3.
// a_k² = 1 + 0.1 |d| (d = k − 200) for 4 ≤ |d| ≤ 20: 34 values, two of each; the upper median
// (index 17 of the sorted) is the pair at |d| = 12: 2.2; times 2⌊w⌋ + 1 = 5 → 11.
// Catches: the guard one bin narrower (the ±3 bins, 1e6, enter: the median moves to |d| = 13),
// the reach changed (10 Hz → 5 Hz: 8 bins), the window factor 2w instead of 2w + 1, a² → a, the
// line window not left out.
TEST(FloorPowerTest, IsTheMedianOfTheNeighbourhoodOutsideTheGuardTimesTheWindowBins) {
  std::vector<double> a(400, 0.0);
  for (int d = -20; d <= 20; ++d) {
    const int k = 200 + d;
    a[k] = std::abs(d) <= 3 ? 1e3 : std::sqrt(1.0 + 0.1 * std::abs(d));
  }
  a[150] = a[250] = 1e3;  // beyond the reach
  const EnvelopeSpectrum<double> s = Spectrum(0.5, a);
  EXPECT_NEAR(features::FloorPower(s, 100.0, 2.0), 5.0 * 2.2, 1e-12);
  // The same at 100.2 Hz (bin 200.4: lround → 200).
  EXPECT_NEAR(features::FloorPower(s, 100.2, 2.0), 5.0 * 2.2, 1e-12);
  // A half width of 2.5 bins: guard ⌈2.5⌉ + 1 = 4 (|d| = 4 leaves too: 32 values, index 16 is
  // the pair at |d| = 13, 2.3), factor 2⌊2.5⌋ + 1 = 5.
  EXPECT_NEAR(features::FloorPower(s, 100.0, 2.5), 5.0 * 2.3, 1e-12);
  // Nothing left: 0.
  EXPECT_EQ(features::FloorPower(Spectrum(0.5, {0.0, 1.0, 1.0}), 0.5, 2.0), 0.0);
}

// Catches: 20 log10 for 10 log10 (powers, not amplitudes), the floor not added, the shape's mean
// taken over the line levels too or not removed, the mean over J − 1.
TEST(PowersToFeaturesTest, LineLevelsInDbPlusTheFloorShapeLevelsAboutTheirMean) {
  const std::vector<double> p = {1.0, 0.1, 1.0, 10.0, 100.0};
  const std::vector<double> floor = {0.0, 0.9, 0.0, 0.0, 0.0};
  const std::vector<double> f = features::PowersToFeatures(p, floor, 2);
  ASSERT_EQ(f.size(), 5u);
  EXPECT_NEAR(f[0], 0.0, 1e-12);
  EXPECT_NEAR(f[1], 0.0, 1e-12);  // 10 log10(0.1 + 0.9)
  EXPECT_NEAR(f[2], -10.0, 1e-12);
  EXPECT_NEAR(f[3], 0.0, 1e-12);
  EXPECT_NEAR(f[4], 10.0, 1e-12);
  EXPECT_NEAR(features::Db(1e-3), -30.0, 1e-9);
  EXPECT_TRUE(std::isfinite(features::Db(0.0)));  // kTinyPower: −300 dB, not −inf
  EXPECT_NEAR(features::Db(0.0), -300.0, 1e-9);
  // Jets: d(10 log10 p)/dp = 10/(p ln 10); the shape's derivative is about its mean too.
  const std::vector<Jet> pj = {Jet(2.0, 0), Jet(1.0, 1), Jet(4.0)};
  const std::vector<Jet> fj = features::PowersToFeatures(pj, {0.0, 0.0, 0.0}, 1);
  EXPECT_NEAR(fj[0].a, Db10(2.0), 1e-12);
  EXPECT_NEAR(fj[0].v[0], 10.0 / (2.0 * std::log(10.0)), 1e-12);
  EXPECT_NEAR(fj[1].a, 0.5 * (Db10(1.0) - Db10(4.0)), 1e-12);
  EXPECT_NEAR(fj[1].v[1], 0.5 * 10.0 / std::log(10.0), 1e-12);
  EXPECT_NEAR(fj[2].v[1], -0.5 * 10.0 / std::log(10.0), 1e-12);
}

// Catches: the Hann window left out or taken as its power (not amplitude) gain, a band's upper
// edge bin counted, amplitudes for powers, the shape's mean not removed, Jet derivative parts
// transformed with the value's plan but not gathered.
TEST(SpectrumBandPowersTest, TonesOnBinsReadTheirHannPowers) {
  // Tones A cos(2π k₀ j/n) on exact bins: with the Hann window |X_k₀| = A n/4 and |X_k₀±1| = A n/8,
  // so a band holding k₀ − 1 … k₀ + 1 reads (A n)² (1/16 + 2/64) = 3/32 (A n)².
  const int n = 12000;
  const double fs = 12000.0;
  std::vector<double> x(n);
  for (int j = 0; j < n; ++j) {
    x[j] = 2.0 * std::cos(2 * M_PI * 3000.0 * j / n) + 0.5 * std::cos(2 * M_PI * 3500.0 * j / n);
  }
  const std::vector<double> edges = {2950.0, 3050.0, 3450.0, 3550.0, 4000.0, 4100.0};
  const std::vector<double> p = features::SpectrumBandPowers(x, fs, edges);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_NEAR(p[0], 3.0 / 32.0 * std::pow(2.0 * n, 2), 1e-6 * p[0]);
  EXPECT_NEAR(p[1], 3.0 / 32.0 * std::pow(0.5 * n, 2), 1e-6 * p[1]);
  EXPECT_LT(p[2], 1e-12 * p[0]);  // nothing at 4 kHz
  // The upper edge is open: a band [2999, 3000) holds bin 2999 only: (A n/8)².
  const std::vector<double> edge = features::SpectrumBandPowers(x, fs, {2999.0, 3000.0});
  EXPECT_NEAR(edge[0], std::pow(2.0 * n / 8.0, 2), 1e-6 * edge[0]);
  // The shape: 10 log10 of each power about their mean; the first two differ by 20 log10(4).
  const std::vector<double> two(p.begin(), p.begin() + 2);
  const std::vector<double> c = features::CenteredDb(two);
  EXPECT_NEAR(c[0], 10.0 * std::log10(16.0) / 2.0, 1e-9);
  EXPECT_NEAR(c[1], -10.0 * std::log10(16.0) / 2.0, 1e-9);
  // Jets: d p₀ / dA₀ = 3/16 n² A₀ with A₀ = 2 the first derivative part.
  std::vector<Jet> xj(n);
  for (int j = 0; j < n; ++j) {
    xj[j] = Jet(2.0, 0) * std::cos(2 * M_PI * 3000.0 * j / n) +
            Jet(0.5, 1) * std::cos(2 * M_PI * 3500.0 * j / n);
  }
  const std::vector<Jet> pj = features::SpectrumBandPowers(xj, fs, edges);
  EXPECT_NEAR(pj[0].a, p[0], 1e-9 * p[0]);
  EXPECT_NEAR(pj[0].v[0], 3.0 / 16.0 * n * n * 2.0, 1e-6 * pj[0].v[0]);
  EXPECT_NEAR(pj[0].v[1], 0.0, 1e-6 * pj[0].v[0]);
  EXPECT_NEAR(pj[1].v[1], 3.0 / 16.0 * n * n * 0.5, 1e-6 * pj[1].v[1]);
}

FeatureOptions Options(int shape_bands) {
  FeatureOptions o;
  o.family = "bpfo";
  o.harmonics = 5;
  o.band = "2500:4000";
  o.segment_s = 1.0;
  o.shape_bands = shape_bands;
  return o;
}

// Catches: harmonic n + 1 (or n − 1) measured for n, the SES line power read off by a factor
// (a instead of a², a missing Hann bin), the sub-band powers taken at 2 f_0 or in the wrong
// sub-band, the sub-band SES not limited to 2 f_0.
TEST(SegmentPowersTest, LinePowersOfAKnownEnvelopeAreOneAndAHalfTimesItsSquaredAmplitudes) {
  const std::vector<double> x = Signal(1.0);
  const FeatureOptions o = Options(2);
  // Sub-band 1 holds the carrier and sidebands 1, 2; sub-band 2 sidebands 3, 4, 5.
  const std::vector<double> edges = {2500.0, 3250.0, 3250.0, 4000.0};
  std::vector<double> p, floors;
  std::string error;
  ASSERT_TRUE(features::SegmentPowers(x, kFs, Band(2500.0, 4000.0, 612.0), edges, o, kF0, &p,
                                      &floors, &error))
      << error;
  ASSERT_EQ(p.size(), 7u);
  ASSERT_EQ(floors.size(), 7u);
  for (int h = 1; h <= 5; ++h) {
    const double want = 1.5 * std::pow(EnvelopeAmplitude(h), 2);
    EXPECT_NEAR(Db10(p[h - 1]), Db10(want), 0.01) << "harmonic " << h;
    // Pure lines: the floor between them is rounding only, ≥ 100 dB down.
    EXPECT_LT(floors[h - 1], 1e-10 * want) << "harmonic " << h;
  }
  const double a1 = EnvelopeAmplitude(1, 0, 2), a2 = EnvelopeAmplitude(1, 3, 5);
  EXPECT_NEAR(Db10(p[5]), Db10(1.5 * a1 * a1), 0.01);
  EXPECT_NEAR(Db10(p[6]), Db10(1.5 * a2 * a2), 0.01);
  // The features: the shape levels about their mean, ±10 log10(P_1/P_2)/2.
  const std::vector<double> f = features::PowersToFeatures(p, std::vector<double>(7, 0.0), 5);
  EXPECT_NEAR(f[5] - f[6], 20.0 * std::log10(a1 / a2), 0.01);
  EXPECT_NEAR(f[5] + f[6], 0.0, 1e-9);
  // The same segment in Jets with x = g·s, g = 1 (∂x/∂g = s): the values equal the double path,
  // and P ∝ g⁴ (the SES is quadratic in x, the power quadratic in the SES): ∂P/∂g = 4 P.
  std::vector<Jet> xj(x.size());
  for (size_t j = 0; j < x.size(); ++j) {
    xj[j] = Jet(x[j]);
    xj[j].v[0] = x[j];
  }
  std::vector<Jet> pj;
  ASSERT_TRUE(features::SegmentPowers<Jet>(xj, kFs, Band(2500.0, 4000.0, 612.0), edges, o, kF0,
                                           &pj, nullptr, &error))
      << error;
  ASSERT_EQ(pj.size(), 7u);
  for (size_t i = 0; i < 7; ++i) {
    EXPECT_NEAR(pj[i].a, p[i], 1e-9 * p[i]) << i;
    EXPECT_NEAR(pj[i].v[0], 4.0 * p[i], 1e-6 * p[i]) << i;
  }
}

// Catches: the tracking window not centred on the nominal (slip), a step too coarse to resolve
// δ/(4K), interpolation off by a bin.
TEST(TrackFundamentalTest, FindsTheTrueFundamentalWithinTheSlipWindow) {
  const std::vector<double> x = Signal(4.0);  // δ = 0.25 Hz
  EnvelopeSpectrum<double> ses;
  std::string error;
  ASSERT_TRUE(ComputeEnvelopeSpectrum(x, kFs, Band(2500.0, 4000.0, 612.0), &ses, &error)) << error;
  // Nominal 1.5 % low; the true 100 Hz is inside a 2 % window: within one step (δ/20).
  EXPECT_NEAR(features::TrackFundamental(ses, 98.5, 5, 0.02), kF0, 0.25 / 20);
  EXPECT_NEAR(features::TrackFundamental(ses, 101.5, 5, 0.02), kF0, 0.25 / 20);
  // A 1 % window around 98.5 Hz ends at 99.485 Hz, outside every main lobe (±0.5 Hz): what it
  // returns is wherever the rounding noise peaks, but inside the window, never the true line.
  const double narrow = features::TrackFundamental(ses, 98.5, 5, 0.01);
  EXPECT_GE(narrow, 98.5 * 0.99);
  EXPECT_LE(narrow, 98.5 * 1.01);
}

Recording Record(const std::vector<double>& gain) {
  Recording r;
  r.record = "am";
  r.source = "features_test";
  r.unit = SignalUnit::kMetersPerSecondSquared;
  r.fs_hz = kFs;
  r.rpm = 1797;
  r.samples = Signal(static_cast<double>(gain.size()), gain);
  return r;
}

// The whole measured side. Segment s of the record is scaled by g_s, so its line levels are the
// closed form's + 40 log10 g_s (the SES is quadratic in x, its power quartic) and its shape
// levels unchanged.
// Catches: any of the above through MeasureFeatures; the sub-band edges (W = max(B/J, 3 f), the
// centres spread over B − W); σ without the simulated segment's share √(1 + 1/S), or the
// floor_db floor not applied; the spread divided by S instead of S − 1.
TEST(MeasureFeaturesTest, LineLevelsShapeAndSpreadOfAKnownRecord) {
  const std::vector<double> g = {1.0, 1.1, 0.9, 1.05};
  const FeatureOptions o = Options(2);
  MeasuredFeatures m;
  std::string error;
  ASSERT_TRUE(MeasureFeatures(Record(g), 101.0, o, &m, &error)) << error;
  EXPECT_EQ(m.segments, 4);
  EXPECT_EQ(m.segment_samples, 12000);
  EXPECT_NEAR(m.tracked_fault_hz, kF0, 0.25 / 20);
  ASSERT_EQ(m.shape_edges_hz.size(), 4u);
  EXPECT_DOUBLE_EQ(m.shape_edges_hz[0], 2500.0);
  EXPECT_DOUBLE_EQ(m.shape_edges_hz[1], 3250.0);
  EXPECT_DOUBLE_EQ(m.shape_edges_hz[2], 3250.0);
  EXPECT_DOUBLE_EQ(m.shape_edges_hz[3], 4000.0);
  ASSERT_EQ(m.line_db.size(), 5u);
  ASSERT_EQ(m.shape_db.size(), 2u);
  ASSERT_EQ(m.floor_power.size(), 7u);
  ASSERT_EQ(m.segment_features.size(), 4u);
  // Mean and sample spread of 40 log10 g_s.
  double mean = 0, var = 0;
  for (double v : g) mean += 40.0 * std::log10(v) / g.size();
  for (double v : g) var += std::pow(40.0 * std::log10(v) - mean, 2) / (g.size() - 1);
  const double sigma = std::sqrt(var * (1.0 + 1.0 / g.size()));  // 1.80 dB
  ASSERT_GT(sigma, 4 * o.floor_db);
  for (int h = 1; h <= 5; ++h) {
    const double want = Db10(1.5 * std::pow(EnvelopeAmplitude(h), 2)) + mean;
    EXPECT_NEAR(m.line_db[h - 1], want, 0.01) << "harmonic " << h;
    EXPECT_NEAR(m.line_sigma_db[h - 1], sigma, 0.01) << "harmonic " << h;
    for (int s = 0; s < 4; ++s) {
      EXPECT_NEAR(m.segment_features[s][h - 1], want - mean + 40.0 * std::log10(g[s]), 0.01)
          << "harmonic " << h << " segment " << s;
    }
  }
  const double a1 = EnvelopeAmplitude(1, 0, 2), a2 = EnvelopeAmplitude(1, 3, 5);
  EXPECT_NEAR(m.shape_db[0], 10.0 * std::log10(a1 / a2), 0.01);
  EXPECT_NEAR(m.shape_db[1], -10.0 * std::log10(a1 / a2), 0.01);
  // The shape does not move with the gain: its spread is nil and σ is the floor_db floor.
  EXPECT_DOUBLE_EQ(m.shape_sigma_db[0], o.floor_db);
  EXPECT_DOUBLE_EQ(m.shape_sigma_db[1], o.floor_db);

  // Eight sub-bands of B/J = 187.5 Hz would be narrower than 3 f (303 Hz at the nominal 101 Hz):
  // each is 3 f wide, overlapping, their low edges spread evenly over B − 3 f.
  MeasuredFeatures m8;
  ASSERT_TRUE(MeasureFeatures(Record({1.0, 1.0}), 101.0, Options(8), &m8, &error)) << error;
  ASSERT_EQ(m8.shape_edges_hz.size(), 16u);
  for (int j = 0; j < 8; ++j) {
    const double lo = 2500.0 + (1500.0 - 303.0) * j / 7.0;
    EXPECT_NEAR(m8.shape_edges_hz[2 * j], lo, 1e-9) << j;
    EXPECT_NEAR(m8.shape_edges_hz[2 * j + 1], lo + 303.0, 1e-9) << j;
  }
}

// The simulated side on the same segment, with a chosen floor F_i = P_i (the measured floor that
// is added to a simulated, noise-free power): L = 10 log10(g⁴ P + F) = 10 log10(2P) at g = 1,
// ∂L/∂g = (10/ln 10)·4 P/(P + F) = 20/ln 10; the shape, with F = 0, has ∂S/∂g = 0.
// Catches: the measured floor not added to the simulated power (or added twice), the Jet path
// taking a different harmonic or sub-band than the double path, a segment-length check that lets
// a wrong length through.
TEST(SimulatedFeaturesTest, DoubleAndJetPathsAgreeWithTheClosedFormAndItsDerivative) {
  const FeatureOptions o = Options(2);
  MeasuredFeatures m;
  std::string error;
  ASSERT_TRUE(MeasureFeatures(Record({1.0, 1.0, 1.0}), 100.0, o, &m, &error)) << error;
  const std::vector<double> x = Signal(1.0);
  m.floor_power.assign(7, 0.0);
  for (int h = 1; h <= 5; ++h) m.floor_power[h - 1] = 1.5 * std::pow(EnvelopeAmplitude(h), 2);
  std::vector<double> f;
  ASSERT_TRUE(SimulatedFeatures(x, m, o, kF0, &f, &error)) << error;
  ASSERT_EQ(f.size(), 7u);
  std::vector<Jet> xj(x.size());
  for (size_t j = 0; j < x.size(); ++j) {
    xj[j] = Jet(x[j]);
    xj[j].v[0] = x[j];  // x = g·s at g = 1
  }
  std::vector<Jet> fj;
  ASSERT_TRUE(SimulatedFeatures<Jet>(xj, m, o, kF0, &fj, &error)) << error;
  ASSERT_EQ(fj.size(), 7u);
  for (int h = 1; h <= 5; ++h) {
    const double want = Db10(2.0 * 1.5 * std::pow(EnvelopeAmplitude(h), 2));
    EXPECT_NEAR(f[h - 1], want, 0.01) << "harmonic " << h;
    EXPECT_NEAR(fj[h - 1].a, f[h - 1], 1e-9) << "harmonic " << h;
    EXPECT_NEAR(fj[h - 1].v[0], 20.0 / std::log(10.0), 1e-4) << "harmonic " << h;
  }
  const double a1 = EnvelopeAmplitude(1, 0, 2), a2 = EnvelopeAmplitude(1, 3, 5);
  EXPECT_NEAR(f[5], 10.0 * std::log10(a1 / a2), 0.01);
  for (int i = 5; i < 7; ++i) {
    EXPECT_NEAR(fj[i].a, f[i], 1e-9);
    EXPECT_NEAR(fj[i].v[0], 0.0, 1e-6);
  }
  // A segment of the wrong length is refused.
  std::vector<double> short_x(x.begin(), x.end() - 1);
  EXPECT_FALSE(SimulatedFeatures(short_x, m, o, kF0, &f, &error));
  EXPECT_NE(error.find("11999 samples, the measured 12000"), std::string::npos) << error;
}

// σ of a feature with R model realisations: s·√(1/S + 1/R) against s·√(1 + 1/S) for one, S the
// measured segments. Catches: R ignored, or the measured mean's share s²/S dropped.
TEST(MeasureFeaturesTest, SigmaCountsTheModelsRealisations) {
  FeatureOptions o = Options(0);
  MeasuredFeatures m1, m4;
  std::string error;
  ASSERT_TRUE(MeasureFeatures(Record({1.0, 1.2, 0.9}), 100.0, o, &m1, &error)) << error;
  o.realisations = 4;
  ASSERT_TRUE(MeasureFeatures(Record({1.0, 1.2, 0.9}), 100.0, o, &m4, &error)) << error;
  ASSERT_GT(m1.line_sigma_db[0], 1.0);  // the gains spread the lines by dB, above the floor
  EXPECT_NEAR(m4.line_sigma_db[0] / m1.line_sigma_db[0],
              std::sqrt((1.0 / 3 + 1.0 / 4) / (1.0 + 1.0 / 3)), 1e-12);
  EXPECT_EQ(m4.line_db, m1.line_db);
  o.realisations = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("model_realisations"), std::string::npos) << error;
}

// The spectrum feature's background (psd_background): with two bands over the carrier's
// components (2650–3250 Hz: c_0, c_1, c_2; 3250–3850 Hz: c_3 … c_5) and band powers B_j, the
// levels are 10 log10(B_j + b M) about their mean, M the measured segments' mean band power. So
// at b = 0 they are the noise-free levels, a background far above both bands flattens them to 0,
// and ∂/∂b at 0 is (10/ln 10)·M·(1/B_j − mean_k 1/B_k).
// Catches: the background added after the levels are taken (or in dB), scaled by the simulated
// instead of the measured mean power, M not the mean over the bands and segments, the Jet path
// dropping the background's derivative.
TEST(SimulatedFeaturesTest, SpectrumBackgroundIsAddedToTheBandsBeforeTheirLevels) {
  FeatureOptions o = Options(0);
  o.psd_bands = 2;
  o.psd_lo_hz = 2650;
  o.psd_hi_hz = 3850;
  MeasuredFeatures m;
  std::string error;
  ASSERT_TRUE(MeasureFeatures(Record({1.0, 1.0, 1.0}), 100.0, o, &m, &error)) << error;
  const std::vector<double> x = Signal(1.0);
  const std::vector<double> B = features::SpectrumBandPowers(x, kFs, m.psd_edges_hz);
  ASSERT_EQ(B.size(), 2u);
  EXPECT_NEAR(m.psd_mean_power, 0.5 * (B[0] + B[1]), 1e-9 * B[0]);  // three equal segments
  // The bands' power ratio is the components': (1 + 0.09 + 0.0144) / (0.0025 + 0.0004 + 0.000064).
  EXPECT_NEAR(B[0] / B[1], 1.1044 / 0.002964, 0.02 * 1.1044 / 0.002964);
  std::vector<double> f0, fb;
  ASSERT_TRUE(SimulatedFeatures(x, m, o, kF0, &f0, &error, 0.0)) << error;
  const size_t k = f0.size() - 2;
  EXPECT_NEAR(f0[k] - f0[k + 1], Db10(B[0] / B[1]), 1e-9);
  EXPECT_NEAR(f0[k] + f0[k + 1], 0.0, 1e-9);
  ASSERT_TRUE(SimulatedFeatures(x, m, o, kF0, &fb, &error, 1e6)) << error;
  EXPECT_NEAR(fb[k], 0.0, 1e-3);
  EXPECT_NEAR(fb[k + 1], 0.0, 1e-3);
  // b = 0.01: the closed form.
  ASSERT_TRUE(SimulatedFeatures(x, m, o, kF0, &fb, &error, 0.01)) << error;
  const double M = m.psd_mean_power;
  const double l0 = Db10(B[0] + 0.01 * M), l1 = Db10(B[1] + 0.01 * M);
  EXPECT_NEAR(fb[k], l0 - 0.5 * (l0 + l1), 1e-9);
  // The derivative in b through the Jet path.
  std::vector<Jet> xj(x.begin(), x.end()), fj;
  Jet b(0.0);
  b.v[0] = 1.0;
  ASSERT_TRUE(SimulatedFeatures<Jet>(xj, m, o, kF0, &fj, &error, b)) << error;
  const double c = 10.0 / std::log(10.0) * M;
  const double mean_inv = 0.5 * (1.0 / B[0] + 1.0 / B[1]);
  EXPECT_NEAR(fj[k].v[0], c * (1.0 / B[0] - mean_inv), 1e-6 * std::abs(c * mean_inv));
  EXPECT_NEAR(fj[k + 1].v[0], c * (1.0 / B[1] - mean_inv), 1e-6 * std::abs(c * mean_inv));
  for (size_t i = 0; i < k; ++i) EXPECT_EQ(fj[i].v[0], 0.0) << i;  // the lines do not see it
}

}  // namespace
}  // namespace bearingcal
