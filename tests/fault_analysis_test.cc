// Fault-frequency analysis on synthetic squared envelope spectra whose lines are known: a Rayleigh
// floor (the amplitude distribution of a noise spectrum) with harmonic families placed at chosen
// slips, sidebands and amplitudes. Real records are in diagnose_test.
#include "signal/fault_analysis.h"

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "gtest/gtest.h"

namespace bearingcal {
namespace {

constexpr double kDf = 0.1;       // Hz per bin: a 10 s record
constexpr size_t kBins = 10001;   // 0 … 1000 Hz
constexpr double kFloor = 1e-4;   // Rayleigh scale σ: median = σ√(2 ln 2) ≈ 1.18σ

// SKF 6205 at 1797 rpm (the CWRU multiples of the shaft rate).
FaultFrequencySet Skf6205At1797() {
  FaultFrequencySet f;
  f.shaft_hz = 1797.0 / 60.0;
  f.bpfo_hz = 3.5848 * f.shaft_hz;
  f.bpfi_hz = 5.4152 * f.shaft_hz;
  f.bsf_hz = 0.5 * 4.7135 * f.shaft_hz;
  f.ftf_hz = 0.39828 * f.shaft_hz;
  return f;
}

class Spectrum {
 public:
  explicit Spectrum(unsigned seed) : a_(kBins) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(1e-12, 1.0);
    for (double& v : a_) v = kFloor * std::sqrt(-2.0 * std::log(u(rng)));
    a_[0] = 0.0;
  }
  // A line of the given height at hz, spread over its two nearest bins as a Hann-windowed
  // spectrum would (linear interpolation of the main lobe is enough for a peak finder).
  void AddLine(double hz, double height) {
    const double k = hz / kDf;
    const size_t k0 = static_cast<size_t>(std::floor(k));
    const double frac = k - k0;
    if (k0 + 1 >= a_.size()) return;
    a_[k0] = std::max(a_[k0], height * (1.0 - 0.5 * frac));
    a_[k0 + 1] = std::max(a_[k0 + 1], height * (0.5 + 0.5 * frac));
    if (k0 >= 1) a_[k0 - 1] = std::max(a_[k0 - 1], height * 0.5 * (1.0 - frac));
    if (k0 + 2 < a_.size()) a_[k0 + 2] = std::max(a_[k0 + 2], height * 0.5 * frac);
  }
  void AddFamily(double f, double slip, int orders, double height, double decay = 0.8) {
    for (int n = 1; n <= orders; ++n) AddLine(n * f * (1.0 + slip), height * std::pow(decay, n - 1));
  }
  std::vector<double>& values() { return a_; }
  SpectrumView view() const { return SpectrumView{a_.data(), a_.size(), kDf}; }

 private:
  std::vector<double> a_;
};

FaultDiagnosis Analyze(const Spectrum& s, AnalysisOptions options = AnalysisOptions()) {
  FaultDiagnosis d;
  std::string error;
  EXPECT_TRUE(AnalyzeFaultFrequencies(s.view(), Skf6205At1797(), options, &d, &error)) << error;
  return d;
}

const PeakFinding* Find(const FaultDiagnosis& d, const std::string& family, int order) {
  for (const PeakFinding& p : d.peaks) {
    if (p.family == family && p.order == order) return &p;
  }
  return nullptr;
}

const FamilyEvidence& Evidence(const FaultDiagnosis& d, const std::string& family) {
  for (const FamilyEvidence& e : d.evidence) {
    if (e.family == family) return e;
  }
  static const FamilyEvidence none;
  ADD_FAILURE() << "no evidence for " << family;
  return none;
}

TEST(FaultAnalysisTest, OuterRaceFamilyWithSlipIsFoundAndItsSlipMeasured) {
  const FaultFrequencySet f = Skf6205At1797();
  Spectrum s(1);
  s.AddFamily(f.bpfo_hz, -0.01, 6, 40 * kFloor);  // 32 dB down to 22 dB above the floor
  const FaultDiagnosis d = Analyze(s);
  EXPECT_EQ(d.fault, "outer_race") << d.explanation;
  EXPECT_GT(d.confidence, 0.9) << d.explanation;
  const FamilyEvidence& e = Evidence(d, "bpfo");
  EXPECT_TRUE(e.tracked);
  EXPECT_NEAR(e.slip, -0.01, 2e-4);  // the track's slip, from the refined peaks
  for (int n = 1; n <= 5; ++n) {
    const PeakFinding* p = Find(d, "bpfo", n);
    ASSERT_NE(p, nullptr);
    EXPECT_TRUE(p->found) << n << " " << p->note;
    EXPECT_NEAR(p->found_hz, n * f.bpfo_hz * 0.99, 0.6 * kDf) << n;
    EXPECT_GT(p->snr_db, 20.0) << n;
  }
}

// A line's SNR is 20·log10(height / floor) with the floor the MEDIAN of the bins around it (rule
// 5), which tall spurs in the floor window do not move. On a flat floor with a line 1000× above it
// exactly on a bin, the SNR is 60 dB; eight spurs of 50× the floor 10–24 Hz away (inside the
// floor window, outside the search window) leave it there. Catches the floor taken as a mean (it
// would read 54.9 dB), 10·log10 for 20·log10 (30 dB), or the search window counted in the floor.
TEST(FaultAnalysisTest, SnrIsTheLineOverTheMedianFloorWhateverTheSpurs) {
  Spectrum s(1);
  std::vector<double>& a = s.values();
  for (size_t k = 1; k < a.size(); ++k) a[k] = kFloor;
  const FaultFrequencySet f = Skf6205At1797();
  const size_t line = static_cast<size_t>(std::lround(f.bpfo_hz / kDf));
  a[line] = 1000.0 * kFloor;
  for (int j = 0; j < 4; ++j) {
    a[line + 100 + 40 * j] = 50.0 * kFloor;
    a[line - 100 - 40 * j] = 50.0 * kFloor;
  }
  const FaultDiagnosis d = Analyze(s);
  const PeakFinding* p = Find(d, "bpfo", 1);
  ASSERT_NE(p, nullptr);
  EXPECT_NEAR(p->found_hz, line * kDf, 1e-9);
  EXPECT_NEAR(p->amplitude, 1000.0 * kFloor, 1e-12);
  EXPECT_NEAR(p->snr_db, 60.0, 1e-9);
}

TEST(FaultAnalysisTest, InnerRaceWithShaftSidebandsIsDiagnosed) {
  const FaultFrequencySet f = Skf6205At1797();
  Spectrum s(2);
  const double slip = -0.004;
  for (int n = 1; n <= 5; ++n) {
    const double c = n * f.bpfi_hz * (1.0 + slip);
    s.AddLine(c, 30 * kFloor);
    s.AddLine(c - f.shaft_hz, 12 * kFloor);
    s.AddLine(c + f.shaft_hz, 12 * kFloor);
  }
  const FaultDiagnosis d = Analyze(s);
  EXPECT_EQ(d.fault, "inner_race") << d.explanation;
  EXPECT_GT(d.confidence, 0.8) << d.explanation;
  const FamilyEvidence& e = Evidence(d, "bpfi");
  EXPECT_GE(e.sidebands_found, 5) << d.explanation;
  EXPECT_GT(e.support, 0.9);
  int found_first_order = 0;
  for (const SidebandFinding& sb : d.sidebands) {
    if (sb.family == "bpfi" && std::abs(sb.offset) == 1 && sb.found) ++found_first_order;
  }
  EXPECT_GE(found_first_order, 5);
}

TEST(FaultAnalysisTest, InnerRaceWithoutSidebandsEarnsLessAndSaysSo) {
  const FaultFrequencySet f = Skf6205At1797();
  Spectrum with(3), without(3);
  for (int n = 1; n <= 5; ++n) {
    const double c = n * f.bpfi_hz;
    with.AddLine(c, 30 * kFloor);
    with.AddLine(c - f.shaft_hz, 12 * kFloor);
    with.AddLine(c + f.shaft_hz, 12 * kFloor);
    without.AddLine(c, 30 * kFloor);
  }
  const FaultDiagnosis a = Analyze(with), b = Analyze(without);
  EXPECT_EQ(b.fault, "inner_race") << b.explanation;
  const double ratio = Evidence(b, "bpfi").score / Evidence(a, "bpfi").score;
  EXPECT_NEAR(ratio, AnalysisOptions().unsupported_factor, 0.05);
  EXPECT_LE(Evidence(b, "bpfi").sidebands_found, 1);  // a false alarm of the floor at most
  if (Evidence(b, "bpfi").sidebands_found == 0) {
    EXPECT_NE(b.explanation.find("no shaft-rate sidebands"), std::string::npos) << b.explanation;
  }
}

TEST(FaultAnalysisTest, BallFaultWithCageSidebandsIsDiagnosed) {
  const FaultFrequencySet f = Skf6205At1797();
  Spectrum s(4);
  for (int n = 1; n <= 4; ++n) {
    const double c = n * 2.0 * f.bsf_hz * 1.005;
    s.AddLine(c, 25 * kFloor);
    s.AddLine(c - f.ftf_hz, 10 * kFloor);
    s.AddLine(c + f.ftf_hz, 10 * kFloor);
  }
  s.AddLine(f.ftf_hz, 15 * kFloor);
  const FaultDiagnosis d = Analyze(s);
  EXPECT_EQ(d.fault, "ball") << d.explanation;
  EXPECT_GT(Evidence(d, "bsf2").sidebands_found, 3) << d.explanation;
}

TEST(FaultAnalysisTest, NoiseAloneIsNoneWithLowConfidence) {
  for (unsigned seed = 10; seed < 30; ++seed) {
    Spectrum s(seed);
    const FaultDiagnosis d = Analyze(s);
    EXPECT_EQ(d.fault, "none") << seed << ": " << d.explanation;
    EXPECT_LT(d.confidence, 0.5) << seed;
  }
}

TEST(FaultAnalysisTest, OneLineAloneIsNotAFault) {
  const FaultFrequencySet f = Skf6205At1797();
  Spectrum s(5);
  s.AddLine(f.bpfo_hz, 100 * kFloor);  // 40 dB, but alone
  const FaultDiagnosis d = Analyze(s);
  EXPECT_EQ(d.fault, "none") << d.explanation;
  EXPECT_TRUE(Find(d, "bpfo", 1)->found);
  EXPECT_DOUBLE_EQ(Evidence(d, "bpfo").score, AnalysisOptions().isolated_harmonic_factor);
}

TEST(FaultAnalysisTest, ShaftHarmonicsAreMaskedAndNeverAFault) {
  const FaultFrequencySet f = Skf6205At1797();
  Spectrum s(6);
  for (int k = 1; k <= 33; ++k) s.AddLine(k * f.shaft_hz, 100 * kFloor);
  for (int k = 0; k <= 32; ++k) s.AddLine((k + 0.5) * f.shaft_hz, 30 * kFloor);  // ½-orders
  const FaultDiagnosis d = Analyze(s);
  EXPECT_EQ(d.fault, "none") << d.explanation;
}

TEST(FaultAnalysisTest, RationalMultiplesOfTheLeaderAreExplainedAway) {
  // A clean outer-race SES (CWRU 130–133) also shows lines at (m/2)·BPFO and (m/3)·BPFO, which
  // fall into the BPFI (1.5·BPFO = 0.993·BPFI) and 2×BSF (4/3·BPFO = 1.014·2BSF) windows.
  const FaultFrequencySet f = Skf6205At1797();
  const double bpfo = f.bpfo_hz * 1.0035;
  Spectrum s(7);
  s.AddFamily(bpfo, 0.0, 6, 300 * kFloor);
  for (int m = 1; m <= 18; ++m) {
    if (m % 2 == 1) s.AddLine(m * bpfo / 2.0, 20 * kFloor);
    if (m % 3 != 0) s.AddLine(m * bpfo / 3.0, 15 * kFloor);
  }
  const FaultDiagnosis d = Analyze(s);
  EXPECT_EQ(d.fault, "outer_race") << d.explanation;
  EXPECT_GT(d.confidence, 0.9) << d.explanation;
  // What stays of BPFI and 2×BSF is the noise floor's false alarms: no family.
  EXPECT_LT(Evidence(d, "bpfi").score, 0.5 * AnalysisOptions().min_evidence) << d.explanation;
  EXPECT_LT(Evidence(d, "bsf2").score, 0.5 * AnalysisOptions().min_evidence) << d.explanation;
  const PeakFinding* p = Find(d, "bpfi", 1);
  ASSERT_NE(p, nullptr);
  EXPECT_FALSE(p->found);
  EXPECT_NE(p->note.find("bpfo 3/2×, explained away"), std::string::npos) << p->note;
  EXPECT_NE(d.explanation.find("attributed to it"), std::string::npos) << d.explanation;
}

TEST(FaultAnalysisTest, TwoEqualFamiliesGiveNoConfidentVerdict) {
  const FaultFrequencySet f = Skf6205At1797();
  Spectrum s(8);
  s.AddFamily(f.bpfo_hz, 0.0, 4, 30 * kFloor);
  s.AddFamily(2.0 * f.bsf_hz, 0.0, 4, 30 * kFloor);
  const FaultDiagnosis d = Analyze(s);
  EXPECT_LT(d.confidence, 0.3) << d.explanation;
}

TEST(FaultAnalysisTest, ConfidenceGrowsWithTheEvidence) {
  const FaultFrequencySet f = Skf6205At1797();
  double last = -1.0;
  for (double height : {8.0, 12.0, 20.0, 60.0}) {
    Spectrum s(9);
    s.AddFamily(f.bpfo_hz, 0.0, 4, height * kFloor, 1.0);
    const FaultDiagnosis d = Analyze(s);
    EXPECT_GE(d.confidence, last) << height << ": " << d.explanation;
    last = d.confidence;
  }
  EXPECT_GT(last, 0.9);
}

TEST(FaultAnalysisTest, BadInputIsRefusedWithTheField) {
  const FaultFrequencySet f = Skf6205At1797();
  Spectrum s(11);
  FaultDiagnosis d;
  std::string error;
  s.values()[17] = std::nan("");
  EXPECT_FALSE(AnalyzeFaultFrequencies(s.view(), f, AnalysisOptions(), &d, &error));
  EXPECT_NE(error.find("ses.amplitude[17]"), std::string::npos) << error;
  s.values()[17] = -1.0;
  EXPECT_FALSE(AnalyzeFaultFrequencies(s.view(), f, AnalysisOptions(), &d, &error));
  EXPECT_NE(error.find("negative"), std::string::npos) << error;
  s.values()[17] = 0.0;

  SpectrumView coarse = s.view();
  coarse.resolution_hz = 5.0;  // > FTF/4
  EXPECT_FALSE(AnalyzeFaultFrequencies(coarse, f, AnalysisOptions(), &d, &error));
  EXPECT_NE(error.find("ses.resolution_hz"), std::string::npos) << error;

  SpectrumView short_view = s.view();
  short_view.size = 1000;  // ends at 99.9 Hz < BPFO
  EXPECT_FALSE(AnalyzeFaultFrequencies(short_view, f, AnalysisOptions(), &d, &error));
  EXPECT_NE(error.find("f.bpfo_hz"), std::string::npos) << error;

  FaultFrequencySet bad = f;
  bad.bpfi_hz = -1.0;
  EXPECT_FALSE(AnalyzeFaultFrequencies(s.view(), bad, AnalysisOptions(), &d, &error));
  EXPECT_NE(error.find("f.bpfi_hz"), std::string::npos) << error;

  AnalysisOptions o;
  o.slip_tolerance = 0.7;
  EXPECT_FALSE(AnalyzeFaultFrequencies(s.view(), f, o, &d, &error));
  EXPECT_NE(error.find("options.slip_tolerance"), std::string::npos) << error;
  o = AnalysisOptions();
  o.tracked_snr_threshold_db = 20.0;  // above snr_threshold_db
  EXPECT_FALSE(AnalyzeFaultFrequencies(s.view(), f, o, &d, &error));
  EXPECT_NE(error.find("options.tracked_snr_threshold_db"), std::string::npos) << error;
  EXPECT_FALSE(AnalyzeFaultFrequencies(s.view(), f, AnalysisOptions(), nullptr, &error));
}

}  // namespace
}  // namespace bearingcal
