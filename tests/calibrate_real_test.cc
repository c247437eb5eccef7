// One converged fit of a real record, end to end: configs/calibrations/calibrate_131_converged.yaml
// (CWRU 131, resonator frequency and sensor gain free) through the job of `bearingcal calibrate`
// (workflows/calibration_job.h: read, band selection, features, multi-start-free LM, covariance;
// report.json from reports/calibration_json.h), checked against the README's table "A converged
// fit of a real record".
//
// Twins cannot catch a wrong feature (the "measured" and the simulated side share the code, so a
// symmetric bug cancels); a real record can: its measured features come from the data.
// Catches, e.g.: the features taking harmonic n + 1 for n (calibrate/features.cc; verified: the
// fit then runs to its bounds, f_r 1000 Hz and gain 0.2), or any change of the model, the
// features or the solver that moves the fitted resonance or gain by more than 2 standard errors
// (15 Hz; 2 %), or that stops the fit converging.
//
// Skipped, with the reason, when the CWRU data directory is missing.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "reports/calibration_json.h"
#include "workflows/calibration_config.h"
#include "workflows/calibration_job.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"

namespace bearingcal {
namespace {

std::string DataDir() {
  const char* env = std::getenv("BEARINGCAL_DATA_DIR");
  return env != nullptr && *env != '\0' ? env : BEARINGCAL_DEFAULT_DATA_DIR;
}

// The README's figures (section "A converged fit of a real record"): value and standard error.
struct Expected {
  const char* name;
  double value, std_error;
};
constexpr Expected kReadme[] = {
    {"resonator_frequency_hz", 2687.7, 7.65},
    {"sensor_gain", 2.5158, 0.0256},
};
constexpr double kReadmeGapDb = 8.44;  // gap RMS over the five line levels, calibrated
constexpr int kReadmeIterations = 7;

TEST(CalibrateRealTest, Record131ConvergesToTheReadmeFigures) {
  if (!std::filesystem::exists(DataDir() + "/131.mat")) {
    GTEST_SKIP() << "no CWRU record 131 in " << DataDir()
                 << " (set BEARINGCAL_DATA_DIR to the directory of the CWRU .mat files)";
  }
  // The config names ${BEARINGCAL_DATA_DIR}; the loader falls back to the same default. The job
  // of `bearingcal calibrate` (workflows/calibration_job.h) and its report.json.
  const std::string path =
      std::string(BEARINGCAL_SOURCE_DIR) + "/configs/calibrations/calibrate_131_converged.yaml";
  CalibrationConfig config;
  std::string error;
  ASSERT_TRUE(LoadCalibrationConfig(path, &config, &error)) << error;
  CalibrationJob job;
  JobFailure failure;
  ASSERT_TRUE(PrepareCalibrationJob(config, {}, &job, &failure)) << failure.message;
  ASSERT_TRUE(RunCalibrationJob(&job, nullptr, &failure)) << failure.message;
  const nlohmann::json report = nlohmann::json::parse(CalibrationJobJson(job).dump(2));
  const nlohmann::json& fit = report.at("fit");
  EXPECT_TRUE(fit.at("converged").get<bool>());
  EXPECT_EQ(fit.at("termination").get<std::string>(), "CONVERGENCE");
  EXPECT_EQ(fit.at("failed_evaluations").get<int>(), 0);
  // The same build gives the same fit bit for bit (calibrate_test); another compiler or library
  // version may take an iteration more or less.
  EXPECT_NEAR(fit.at("iterations").get<int>(), kReadmeIterations, 2);

  for (const Expected& e : kReadme) {
    SCOPED_TRACE(e.name);
    const nlohmann::json* p = nullptr;
    for (const nlohmann::json& q : report.at("parameters")) {
      if (q.at("name") == e.name && q.at("free").get<bool>()) p = &q;
    }
    ASSERT_NE(p, nullptr) << "not a free parameter of the report";
    const double value = p->at("value").get<double>();
    const double std_error = p->at("std_error").get<double>();
    // Within the stated uncertainty …
    EXPECT_LE(std::abs(value - e.value), 2.0 * e.std_error) << value;
    // … and, the fit being deterministic, at the README's figure to its rounding (5 digits:
    // 2e-4 relative, 0.07 σ of f_r, 2 % of σ of the gain).
    EXPECT_NEAR(value / e.value, 1.0, 2e-4) << value;
    // The standard error is the data's (the Jacobian at the optimum), the README's to 3 digits.
    EXPECT_NEAR(std_error / e.std_error, 1.0, 0.01) << std_error;
    EXPECT_FALSE(p->at("at_bound").get<bool>());
    EXPECT_TRUE(p->at("flags").empty()) << p->at("flags").dump();
  }
  EXPECT_NEAR(report.at("gap_rms_db").at("calibrated").get<double>(), kReadmeGapDb, 0.01);
}

}  // namespace
}  // namespace bearingcal

namespace bearingcal {
namespace {

// The adequacy rule on the shared records (calibrate/features.h, CheckAdequacy): CWRU 198's BPFO
// fundamental stands a few dB above its SES floor (the benchmark grades it "partly diagnosable"),
// 130-133's stand 27-31 dB clear; 198 is refused as inconsistent with the model's defect, with
// the reason in report.json, and nothing is fitted. Catches: the threshold compared with the line
// level instead of its prominence, the floor of harmonic 1 taken from another feature, the rule
// skipped in the job.
TEST(AdequacyTest, Record198IsInconsistentWithTheModelsDefectAnd131IsNot) {
  for (const char* r : {"131", "198"}) {
    if (!std::filesystem::exists(DataDir() + "/" + r + ".mat")) {
      GTEST_SKIP() << "no CWRU record " << r << " in " << DataDir();
    }
  }
  const std::string dir = std::string(BEARINGCAL_SOURCE_DIR) + "/configs/calibrations/";
  CalibrationConfig config;
  std::string error;
  ASSERT_TRUE(LoadCalibrationConfig(dir + "calibrate_198.yaml", &config, &error)) << error;
  CalibrationJob job;
  JobFailure failure;
  EXPECT_FALSE(PrepareCalibrationJob(config, {}, &job, &failure));
  EXPECT_EQ(failure.kind, JobFailure::Kind::kInadequate);
  ASSERT_EQ(job.adequacy.size(), 1u);
  EXPECT_FALSE(job.adequacy[0].adequate);
  EXPECT_GT(job.adequacy[0].prominence_db, 0.0);
  EXPECT_LT(job.adequacy[0].prominence_db, 8.0);
  EXPECT_NE(failure.message.find("record 198 is inconsistent with the model's defect"),
            std::string::npos)
      << failure.message;
  const nlohmann::json j = InadequacyJson(job);
  EXPECT_EQ(j.at("status"), "inadequate");
  EXPECT_EQ(j.at("records").at(0).at("name"), "198");
  EXPECT_FALSE(j.at("records").at(0).at("adequate").get<bool>());
  EXPECT_EQ(j.at("records").at(0).at("min_prominence_db").get<double>(), 10.0);

  ASSERT_TRUE(LoadCalibrationConfig(dir + "calibrate_131.yaml", &config, &error)) << error;
  ASSERT_TRUE(PrepareCalibrationJob(config, {}, &job, &failure)) << failure.message;
  ASSERT_EQ(job.adequacy.size(), 1u);
  EXPECT_TRUE(job.adequacy[0].adequate);
  EXPECT_GT(job.adequacy[0].prominence_db, 25.0);
  // The same record with the rule off for 198: the job prepares.
  ASSERT_TRUE(LoadCalibrationConfig(dir + "calibrate_198.yaml", &config, &error)) << error;
  config.features.min_line_prominence_db = 0.0;
  EXPECT_TRUE(PrepareCalibrationJob(config, {}, &job, &failure)) << failure.message;
}

}  // namespace
}  // namespace bearingcal
