// signal/quality.h: dropouts and clipping found where they were put, with their exact extent;
// nothing found on clean synthetic signals or on any channel of the shared CWRU records.
#include "signal/quality.h"

#include <cmath>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "data/recording.h"
#include "gtest/gtest.h"

namespace bearingcal {
namespace {

constexpr double kFs = 12000.0;

// A 3 kHz resonance ringing at the 107 Hz fault rate plus white noise: a bearing-like signal.
std::vector<double> Signal(size_t n, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::vector<double> x(n);
  const double period = kFs / 107.0;
  for (size_t i = 0; i < n; ++i) {
    const double t_in = std::fmod(static_cast<double>(i), period) / kFs;
    x[i] = std::exp(-300.0 * t_in) * std::sin(2 * M_PI * 3000.0 * i / kFs) + noise(rng);
  }
  return x;
}

TEST(QualityTest, CleanSignalHasNoIssues) {
  EXPECT_TRUE(FindSignalIssues(Signal(120000), kFs, QualityOptions()).empty());
  EXPECT_TRUE(FindSignalIssues({}, kFs, QualityOptions()).empty());
}

TEST(QualityTest, DropoutFoundWithItsExtent) {
  std::vector<double> x = Signal(24000);
  for (size_t i = 5000; i < 5000 + 600; ++i) x[i] = 0.0;  // 50 ms of zeros
  const std::vector<SignalIssue> issues = FindSignalIssues(x, kFs, QualityOptions());
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].kind, "dropout");
  EXPECT_EQ(issues[0].begin, 5000u);
  EXPECT_EQ(issues[0].end, 5600u);
}

TEST(QualityTest, DropoutThresholdIsTwoMilliseconds) {
  // ⌈0.002 · 12000⌉ = 24 samples: 24 held values are a dropout, 23 are not.
  for (size_t run : {23u, 24u}) {
    std::vector<double> x = Signal(24000);
    for (size_t i = 1000; i < 1000 + run; ++i) x[i] = 0.25;
    EXPECT_EQ(FindSignalIssues(x, kFs, QualityOptions()).size(), run == 24 ? 1u : 0u) << run;
  }
  // At 48 kHz the same 2 ms is 96 samples.
  std::vector<double> x = Signal(48000);
  for (size_t i = 1000; i < 1000 + 95; ++i) x[i] = 0.0;
  EXPECT_TRUE(FindSignalIssues(x, 48000.0, QualityOptions()).empty());
}

TEST(QualityTest, ClippingFoundAtEachFlatTop) {
  // A 100 Hz sine clipped at 0.8 of its amplitude: every half period has a flat top of
  // 2·asin(0.6)/(2π·100) s·12000 ≈ 24 samples at ±0.8 (the record's own max).
  std::vector<double> x(12000);
  for (size_t i = 0; i < x.size(); ++i) {
    x[i] = std::clamp(std::sin(2 * M_PI * 100.0 * i / kFs), -0.8, 0.8);
  }
  QualityOptions o;
  o.dropout_min_s = 1.0;  // the flat tops are held values too; look at clipping alone
  const std::vector<SignalIssue> issues = FindSignalIssues(x, kFs, o);
  ASSERT_EQ(issues.size(), 200u);  // 100 positive and 100 negative tops in 1 s
  for (const SignalIssue& s : issues) {
    EXPECT_EQ(s.kind, "clipping");
    EXPECT_NEAR(static_cast<double>(s.end - s.begin), 2 * std::asin(0.6) / (2 * M_PI * 100) * kFs, 2.0);
  }
  // Unclipped, the same sine touches its peak at single samples only.
  std::vector<double> y(12000);
  for (size_t i = 0; i < y.size(); ++i) y[i] = std::sin(2 * M_PI * 107.3 * i / kFs);
  EXPECT_TRUE(FindSignalIssues(y, kFs, o).empty());
}

TEST(QualityTest, SharedCwruRecordsAreClean) {
  const char* env = std::getenv("BEARINGCAL_DATA_DIR");
  const std::string dir = env != nullptr && *env != '\0' ? env : BEARINGCAL_DEFAULT_DATA_DIR;
  int channels = 0;
  for (const char* record : {"97", "105", "106", "118", "119", "130", "131", "132", "133", "135",
                             "198", "234"}) {
    for (const char* channel : {"DE", "FE"}) {
      Recording rec;
      ReadOptions ro;
      ro.channel = channel;
      std::string error;
      ASSERT_TRUE(ReadRecording(dir + "/" + record + ".mat", ro, &rec, &error)) << error;
      const std::vector<SignalIssue> issues = FindSignalIssues(rec.samples, rec.fs_hz, QualityOptions());
      EXPECT_TRUE(issues.empty()) << record << " " << channel << ": " << issues.size()
                                  << " issues, first " << (issues.empty() ? "" : issues[0].kind)
                                  << " at sample " << (issues.empty() ? 0 : issues[0].begin);
      ++channels;
    }
  }
  EXPECT_EQ(channels, 24);
}

}  // namespace
}  // namespace bearingcal
