// The seed paper's vibration studies (studies/vibration_studies.h) at reduced size (1 s per condition,
// few conditions), checked against what the model's own equations predict:
//
//  * Speed. The resonator rings down after each impact with envelope A e^{−t/τ}, τ = 2 m_r / c_r
//    (0.965 ms for the 3.3 kHz, 5 % resonator). The envelope of impacts repeating at f = BPFO is
//    the periodic sum of these ring-downs, whose Fourier line at k·f has the amplitude
//        a_k = 2 A τ f / √(1 + (2π k f τ)²)                                         (1)
//    (the Fourier transform of one ring-down at k·f, times f, times 2 for a one-sided spectrum).
//    The impact itself (A) barely depends on speed, so between two speeds a_k scales as
//    (f₂/f₁)·√((1 + (2πkf₁τ)²)/(1 + (2πkf₂τ)²)) — rising, ever more slowly, and less for higher
//    k — and at one speed a_k/a_1 = √((1 + (2πfτ)²)/(1 + (2πkfτ)²)). A shorter transit can only
//    sharpen the force drop, so with A held fixed the law is a lower bound (by < 10 %).
//  * Load. Crossing the spall, the most loaded ball (Q, overlap δ = (Q/K)^{2/3}) drops by H_r and
//    loses ΔQ = Q − K·max(0, δ − H_r)^{3/2} (Hertz); the lines are ∝ ΔQ, which grows ≈ Q^{1/3}
//    once δ ≫ H_r: rising, concave.
//  * Friction. F_t = μQ is tangential, horizontal at the defect (270°), the sensor vertical. The
//    load vector tilts by α ≈ μ ΣQ/W, which moves the load centre off the defect and lowers the
//    defect ball's load by O(α²); a first-order term survives only through what is not mirror-
//    symmetric about the vertical (the ball moves one way; the spall's entry is a ramp and its
//    exit a step), and is small for the same reason. So the change is negative, grows faster than
//    linearly (×2 to ×4 when μ doubles: between a linear and a quadratic law), and stays below
//    0.1 dB at μ = 0.05.
#include "studies/vibration_studies.h"

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "workflows/run_config.h"
#include "gtest/gtest.h"
#include "reports/gnuplot.h"

namespace bearingcal {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

std::string SourceDir() {
  const char* env = std::getenv("BEARINGCAL_SOURCE_DIR");
  return env != nullptr && *env != '\0' ? env : BEARINGCAL_SOURCE_DIR;
}

std::string BaseConfig() { return SourceDir() + "/configs/runs/cwru_198_outer_014.yaml"; }

class VibrationStudiesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/vibration_studies_test_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    options_.config = BaseConfig();
    options_.duration_s = 1.0;
    options_.plot = false;
    std::string error;
    ASSERT_TRUE(LoadRunConfig(BaseConfig(), &base_, &error)) << error;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Out() const { return dir_ + "/out"; }

  // The condition at (rpm, load, μ).
  const VibrationCondition& At(double rpm, double load, double mu) const {
    for (const VibrationCondition& c : result_.conditions) {
      if (c.rpm == rpm && c.load_n == load && c.friction_coefficient == mu) return c;
    }
    ADD_FAILURE() << "no condition " << rpm << " rpm, " << load << " N, mu " << mu;
    return result_.conditions.front();
  }

  // τ = 2 m_r / c_r: the decay time of the resonator's ring-down envelope.
  double RingDownS() const {
    return 2.0 * base_.params.resonator_mass_kg / base_.params.resonator_damping_n_s_per_m;
  }

  std::string dir_;
  VibrationStudyOptions options_;
  VibrationStudyResult result_;
  RunConfig base_;
};

// Law (1) of the file comment, without the common factor 2Aτ.
double PulseTrainLine(double f_hz, int k, double tau_s) {
  const double x = 2 * kPi * k * f_hz * tau_s;
  return f_hz / std::sqrt(1 + x * x);
}

TEST_F(VibrationStudiesTest, SpeedRaisesTheLinesAsThePulseTrainLawSays) {
  options_.speeds_rpm = {1800, 2100, 2400};
  options_.loads_n = {500, 1500};
  std::string error;
  ASSERT_TRUE(RunVibrationStudy("bpfo_vs_speed", options_, Out(), &result_, &error)) << error;
  ASSERT_EQ(result_.conditions.size(), 6u);
  const double tau = RingDownS();
  EXPECT_NEAR(tau, 0.965e-3, 0.005e-3);  // 3.3 kHz, ζ = 0.05: 1/(ζ ω_r)
  for (double load : {500.0, 1500.0}) {
    SCOPED_TRACE(std::to_string(load) + " N");
    // BPFO and 2×BPFO rise at every step (3×BPFO, by (1), by at most 5 % in all: it may not).
    for (int k = 0; k < 2; ++k) {
      EXPECT_GT(At(2100, load, 0).amplitude_m_s2[k], At(1800, load, 0).amplitude_m_s2[k]) << k;
      EXPECT_GT(At(2400, load, 0).amplitude_m_s2[k], At(2100, load, 0).amplitude_m_s2[k]) << k;
    }
    const VibrationCondition& slow = At(1800, load, 0);
    const VibrationCondition& fast = At(2400, load, 0);
    for (int k = 1; k <= 3; ++k) {
      const double predicted = PulseTrainLine(fast.bpfo_hz, k, tau) /
                               PulseTrainLine(slow.bpfo_hz, k, tau);
      const double measured = fast.amplitude_m_s2[k - 1] / slow.amplitude_m_s2[k - 1];
      // The law holds A fixed; a shorter transit sharpens the force drop, so A can only grow
      // (by a few per cent: the entry ramp, 30–40 µs, is already short against 1/f_r).
      EXPECT_GT(measured / predicted, 0.99) << "harmonic " << k << ": measured ×" << measured
                                            << ", law ×" << predicted;
      EXPECT_LT(measured / predicted, 1.10) << "harmonic " << k << ": measured ×" << measured
                                            << ", law ×" << predicted;
      // Roll-off with the order at one speed.
      const double roll = slow.amplitude_m_s2[k - 1] / slow.amplitude_m_s2[0];
      const double roll_law =
          PulseTrainLine(slow.bpfo_hz, k, tau) / PulseTrainLine(slow.bpfo_hz, 1, tau);
      EXPECT_NEAR(roll / roll_law, 1.0, 0.08) << "harmonic " << k;
    }
    // Concave, as (1) is: the second step adds less than the first.
    const double a1 = At(1800, load, 0).amplitude_m_s2[0], a2 = At(2100, load, 0).amplitude_m_s2[0],
                 a3 = At(2400, load, 0).amplitude_m_s2[0];
    EXPECT_LT(a3 - a2, a2 - a1);
  }
  // More load, larger lines at every speed and order (the paper's Fig. 22 vs 20).
  for (double rpm : {1800.0, 2100.0, 2400.0}) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_GT(At(rpm, 1500, 0).amplitude_m_s2[k], 1.2 * At(rpm, 500, 0).amplitude_m_s2[k])
          << rpm << " rpm, harmonic " << k + 1;
    }
  }
  // The found lines sit at the kinematic BPFO, independent of the load.
  for (const VibrationCondition& c : result_.conditions) {
    EXPECT_NEAR(c.harmonic_hz[0], c.bpfo_hz, result_.resolution_hz) << c.rpm;
    EXPECT_NEAR(c.bearing_load_n, c.load_n, 1e-6 * c.load_n);
    EXPECT_EQ(c.friction_coefficient, 0.0);
  }
  EXPECT_NE(result_.output.summary_markdown.find("Figs 20–22"), std::string::npos);
}

TEST_F(VibrationStudiesTest, LoadRaisesTheLinesLikeTheHertzLoadLoss) {
  options_.loads_n = {500, 1400, 3000};
  std::string error;
  ASSERT_TRUE(RunVibrationStudy("bpfo_vs_load", options_, Out(), &result_, &error)) << error;
  ASSERT_EQ(result_.conditions.size(), 3u);
  const double drop_m = base_.params.defect_depth_m;
  EXPECT_NEAR(drop_m, 3.31e-6, 0.01e-6);
  auto load_loss = [&](const VibrationCondition& c) {
    const double k = c.contact_constant_n_per_m1_5, q = c.max_ball_load_n;
    const double delta = std::pow(q / k, 2.0 / 3.0);
    return q - k * std::pow(std::max(0.0, delta - drop_m), 1.5);
  };
  const VibrationCondition& light = At(1772, 500, 0);
  const VibrationCondition& knee = At(1772, 1400, 0);
  const VibrationCondition& heavy = At(1772, 3000, 0);
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(knee.amplitude_m_s2[k], light.amplitude_m_s2[k]) << k;
    EXPECT_GT(heavy.amplitude_m_s2[k], knee.amplitude_m_s2[k]) << k;
    // Concave: the mean slope below 1400 N exceeds the one above.
    EXPECT_GT((knee.amplitude_m_s2[k] - light.amplitude_m_s2[k]) / 900.0,
              (heavy.amplitude_m_s2[k] - knee.amplitude_m_s2[k]) / 1600.0)
        << k;
    // Proportional to the Hertz load loss of the ball over the defect.
    for (const VibrationCondition* c : {&knee, &heavy}) {
      const double measured = c->amplitude_m_s2[k] / light.amplitude_m_s2[k];
      const double predicted = load_loss(*c) / load_loss(light);
      EXPECT_NEAR(measured / predicted, 1.0, 0.1)
          << c->load_n << " N, harmonic " << k + 1 << ": measured ×" << measured
          << ", ΔQ ×" << predicted;
    }
  }
}

TEST_F(VibrationStudiesTest, FrictionLowersTheLinesByANegligibleSuperlinearAmount) {
  options_.speeds_rpm = {1800, 2400};
  options_.loads_n = {1500};
  std::string error;
  std::map<double, std::vector<double>> change_db;  // μ → Δ dB per (speed, harmonic)
  for (double mu : {0.05, 0.1}) {
    options_.friction_coefficient = mu;
    ASSERT_TRUE(RunVibrationStudy("friction_vs_speed", options_, Out(), &result_, &error))
        << error;
    ASSERT_EQ(result_.conditions.size(), 4u);
    for (double rpm : {1800.0, 2400.0}) {
      for (int k = 0; k < 3; ++k) {
        change_db[mu].push_back(At(rpm, 1500, mu).amplitude_db[k] -
                                At(rpm, 1500, 0).amplitude_db[k]);
      }
    }
  }
  for (size_t i = 0; i < change_db[0.05].size(); ++i) {
    const double small = change_db[0.05][i], large = change_db[0.1][i];
    EXPECT_LT(small, 0.0) << i;                 // lower, not higher
    EXPECT_GT(small, -0.1) << i;                // negligible at the top of the EHL range
    EXPECT_GT(large / small, 2.2) << i;  // more than linear: the O(μ²) tilt is there
    EXPECT_LE(large / small, 4.0) << i;  // no more than quadratic
  }
  EXPECT_NE(result_.output.summary_markdown.find("contradicted"), std::string::npos);
}

TEST_F(VibrationStudiesTest, FrictionAgainstLoadStaysNegligibleBeyond3000N) {
  options_.loads_n = {500, 3000, 4000};
  std::string error;
  ASSERT_TRUE(RunVibrationStudy("friction_vs_load", options_, Out(), &result_, &error)) << error;
  ASSERT_EQ(result_.conditions.size(), 6u);
  const double mu = options_.friction_coefficient;
  for (double mu_i : {0.0, mu}) {
    EXPECT_GT(At(1772, 3000, mu_i).amplitude_m_s2[0], At(1772, 500, mu_i).amplitude_m_s2[0]);
    EXPECT_GT(At(1772, 4000, mu_i).amplitude_m_s2[0], At(1772, 3000, mu_i).amplitude_m_s2[0]);
  }
  for (double load : {500.0, 3000.0, 4000.0}) {
    const double d = At(1772, load, mu).amplitude_db[0] - At(1772, load, 0).amplitude_db[0];
    EXPECT_LT(std::fabs(d), 0.1) << load << " N";
  }
  // The gap with − without friction does not open beyond 3000 N (Fig. 26 says it does).
  const double gap_3000 = At(1772, 3000, mu).amplitude_db[0] - At(1772, 3000, 0).amplitude_db[0];
  const double gap_4000 = At(1772, 4000, mu).amplitude_db[0] - At(1772, 4000, 0).amplitude_db[0];
  EXPECT_LT(std::fabs(gap_4000 - gap_3000), 0.05);
}

// --- Files ---------------------------------------------------------------------------------------

// Parses the CSV back: header names → column, rows of strings.
std::vector<std::map<std::string, std::string>> ReadCsv(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
  auto split = [](const std::string& s) {
    std::vector<std::string> out;
    std::string cell;
    bool quoted = false;
    for (char c : s) {
      if (c == '"') {
        quoted = !quoted;
      } else if (c == ',' && !quoted) {
        out.push_back(cell);
        cell.clear();
      } else {
        cell += c;
      }
    }
    out.push_back(cell);
    return out;
  };
  if (std::getline(in, line)) header = split(line);
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = split(line);
    std::map<std::string, std::string> row;
    for (size_t i = 0; i < header.size() && i < cells.size(); ++i) row[header[i]] = cells[i];
    EXPECT_EQ(cells.size(), header.size()) << line;
    rows.push_back(row);
  }
  return rows;
}

TEST_F(VibrationStudiesTest, WritesCsvSummaryAndPlotAtomically) {
  options_.speeds_rpm = {1800, 2400};
  options_.loads_n = {500};
  options_.plot = GnuplotAvailable(nullptr);
  std::string error;
  ASSERT_TRUE(RunVibrationStudy("bpfo_vs_speed", options_, Out(), &result_, &error)) << error;
  const std::string base = Out() + "/bpfo_vs_speed";
  std::vector<std::string> expected = {base + ".csv"};
  if (options_.plot) expected.push_back(base + ".svg");
  expected.push_back(base + ".md");
  EXPECT_EQ(result_.output.files_written, expected);
  const auto rows = ReadCsv(base + ".csv");
  ASSERT_EQ(rows.size(), 2u);
  for (size_t i = 0; i < rows.size(); ++i) {
    const VibrationCondition& c = result_.conditions[i];
    EXPECT_EQ(rows[i].at("study"), "bpfo_vs_speed");
    EXPECT_EQ(rows[i].at("series"), "500 N");
    EXPECT_DOUBLE_EQ(std::stod(rows[i].at("rpm")), c.rpm);
    EXPECT_NEAR(std::stod(rows[i].at("h1_amplitude_m_s2")), c.amplitude_m_s2[0],
                1e-6 * c.amplitude_m_s2[0]);
    EXPECT_NEAR(std::stod(rows[i].at("h3_db")), c.amplitude_db[2], 1e-4);
    EXPECT_NEAR(std::stod(rows[i].at("band_lo_hz")), 2310.0, 1.0);  // 3.3 kHz − 30 %
    EXPECT_NEAR(std::stod(rows[i].at("band_hi_hz")), 4290.0, 1.0);
    EXPECT_GT(std::stod(rows[i].at("rms_m_s2")), 0.0);
    EXPECT_NEAR(std::stod(rows[i].at("resolution_hz")), 1.0, 1e-9);  // 1 s records
  }
  std::ifstream md(base + ".md");
  std::stringstream text;
  text << md.rdbuf();
  EXPECT_EQ(text.str(), result_.output.summary_markdown);
  EXPECT_NE(text.str().find("## Paper claims"), std::string::npos);
  EXPECT_NE(text.str().find("not squared"), std::string::npos);
  if (options_.plot) {
    std::ifstream svg(base + ".svg");
    std::stringstream s;
    s << svg.rdbuf();
    EXPECT_NE(s.str().find("</svg>"), std::string::npos);
  }
  for (const auto& entry : fs::directory_iterator(Out())) {
    EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << entry.path();
  }
}

// --- Bad input -----------------------------------------------------------------------------------

TEST_F(VibrationStudiesTest, UnknownNameListsTheValidNames) {
  std::string error;
  StudyFailure failure = StudyFailure::kNone;
  EXPECT_FALSE(RunVibrationStudy("bpfo_vs_temperature", options_, Out(), &result_, &error,
                                 &failure));
  EXPECT_EQ(failure, StudyFailure::kBadInput);
  EXPECT_NE(error.find("bpfo_vs_temperature"), std::string::npos) << error;
  for (const std::string& name : VibrationStudyNames()) {
    EXPECT_NE(error.find(name), std::string::npos) << error;
  }
  EXPECT_FALSE(fs::exists(Out()));
}

TEST_F(VibrationStudiesTest, InvalidOptionsNameTheOption) {
  struct Case {
    const char* option;
    void (*apply)(VibrationStudyOptions*);
  };
  const Case cases[] = {
      {"friction_coefficient", [](VibrationStudyOptions* o) { o->friction_coefficient = 0; }},
      {"duration_s", [](VibrationStudyOptions* o) { o->duration_s = -1; }},
      {"harmonics", [](VibrationStudyOptions* o) { o->harmonics = 0; }},
      {"slip_tolerance", [](VibrationStudyOptions* o) { o->slip_tolerance = 0.5; }},
      {"band", [](VibrationStudyOptions* o) { o->band_lo_hz = 2000; }},
      {"speeds_rpm", [](VibrationStudyOptions* o) { o->speeds_rpm = {1800, -5}; }},
      {"loads_n", [](VibrationStudyOptions* o) { o->loads_n = {500, NAN}; }},
      {"given twice", [](VibrationStudyOptions* o) { o->speeds_rpm = {1800, 1800}; }},
      {"threads", [](VibrationStudyOptions* o) { o->threads = -1; }},
  };
  for (const Case& c : cases) {
    VibrationStudyOptions o = options_;
    c.apply(&o);
    std::string error;
    StudyFailure failure = StudyFailure::kNone;
    EXPECT_FALSE(o.IsValid(nullptr)) << c.option;
    EXPECT_FALSE(RunVibrationStudy("bpfo_vs_speed", o, Out(), &result_, &error, &failure))
        << c.option;
    EXPECT_EQ(failure, StudyFailure::kBadInput) << c.option;
    EXPECT_NE(error.find(c.option), std::string::npos) << error;
  }
  // One point is no trend; a band beyond Nyquist; a missing config.
  std::string error;
  VibrationStudyOptions o = options_;
  o.speeds_rpm = {1800};
  EXPECT_FALSE(RunVibrationStudy("bpfo_vs_speed", o, Out(), &result_, &error));
  EXPECT_NE(error.find("at least two speeds"), std::string::npos) << error;
  o = options_;
  o.band_lo_hz = 3000;
  o.band_hi_hz = 7000;
  EXPECT_FALSE(RunVibrationStudy("bpfo_vs_speed", o, Out(), &result_, &error));
  EXPECT_NE(error.find("band_hi_hz"), std::string::npos) << error;
  o = options_;
  o.config = dir_ + "/missing.yaml";
  StudyFailure failure = StudyFailure::kNone;
  EXPECT_FALSE(RunVibrationStudy("bpfo_vs_speed", o, Out(), &result_, &error, &failure));
  EXPECT_EQ(failure, StudyFailure::kBadInput);
  EXPECT_NE(error.find("missing.yaml"), std::string::npos) << error;
  EXPECT_FALSE(fs::exists(Out())) << "nothing is written for bad input";
  EXPECT_TRUE(VibrationStudyOptions().IsValid(nullptr));
}

TEST_F(VibrationStudiesTest, UnwritableDirectoryIsAWriteFailure) {
  options_.speeds_rpm = {1800, 2400};
  options_.loads_n = {500};
  std::string error;
  StudyFailure failure = StudyFailure::kNone;
  EXPECT_FALSE(RunVibrationStudy("bpfo_vs_speed", options_, "/proc/x", &result_, &error,
                                 &failure));
  EXPECT_EQ(failure, StudyFailure::kWriteFailure);
  EXPECT_NE(error.find("/proc/x"), std::string::npos) << error;
}

}  // namespace
}  // namespace bearingcal
