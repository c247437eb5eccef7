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
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "reports/calibration_json.h"
#include "reports/calibration_report.h"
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

namespace bearingcal {
namespace {

// Priors (docs/model.md §12.4) against the linear-Gaussian closed form: a prior of standard
// deviation σ_p centred at c on a parameter that the data put at z with standard deviation σ_d
// (solver variable) moves the estimate to z + σ_d²/(σ_d² + σ_p²)·(c − z) and gives it the
// posterior standard deviation (1/σ_d² + 1/σ_p²)^−½. With σ_p = σ_d and c one σ_d above z: half a
// σ_d up, σ_d/√2. The twin of 131 (three parameters, the load correlated with the others) is
// near enough to linear for 10 %. Catches: the prior's residual with the wrong sign or scale
// (factor for its log), the prior left out of the covariance or of the cost, a linear prior on
// a log-scaled parameter; report.json's verdict and ratios.
TEST(PriorTest, ALogNormalPriorCombinesWithTheDataAsGaussiansDo) {
  const std::string path =
      std::string(BEARINGCAL_SOURCE_DIR) + "/configs/calibrations/twin_131.yaml";
  CalibrationConfig config;
  std::string error;
  ASSERT_TRUE(LoadCalibrationConfig(path, &config, &error)) << error;
  const auto load_estimate = [&](const CalibrationConfig& c, double* z, double* sz,
                                 nlohmann::json* report) {
    TwinJob job;
    JobFailure failure;
    ASSERT_TRUE(PrepareTwinJob(c, path, &job, &failure)) << failure.message;
    ASSERT_TRUE(RunTwinJob(&job, &failure)) << failure.message;
    const ParameterEstimate& e = job.result.parameters.at(2);
    ASSERT_EQ(e.spec.name, "radial_load");
    *z = std::log(e.value);
    *sz = e.std_error / e.value;
    *report = TwinJobJson(job);
  };
  double z0 = 0, s0 = 0, z1 = 0, s1 = 0;
  nlohmann::json r0, r1;
  load_estimate(config, &z0, &s0, &r0);
  ASSERT_GT(s0, 0.0);
  EXPECT_FALSE(r0.at("parameters").at(2).contains("prior"));
  ParameterSpec& spec = config.parameters.at(2);
  spec.prior_kind = "lognormal";
  spec.prior_center = std::exp(z0 + s0);
  spec.prior_spread = std::exp(s0);
  spec.prior_source = "test";
  load_estimate(config, &z1, &s1, &r1);
  EXPECT_NEAR((z1 - z0) / s0, 0.5, 0.1);
  EXPECT_NEAR(s1 / s0, 1.0 / std::sqrt(2.0), 0.1);
  const nlohmann::json& prior = r1.at("parameters").at(2).at("prior");
  EXPECT_EQ(prior.at("kind"), "lognormal");
  EXPECT_NEAR(prior.at("posterior_to_prior_sd").get<double>(), 1.0 / std::sqrt(2.0), 0.1);
  EXPECT_NEAR(prior.at("moved_prior_sds").get<double>(), -0.5, 0.1);
  EXPECT_EQ(prior.at("verdict"), "shared by the prior and the data");
  EXPECT_EQ(prior.at("source"), "test");
}

// The path's twin (twin_131_path.yaml) starts 10 % off the truth, which for sharp modes
// (ζ = 0.005 and 0.009) puts both frequencies at their shared 3100 Hz bound, hundreds of
// half-power bandwidths from the truth. The start's scan of each mode frequency over its bounds
// must bring it back into the truth's valley before any LM step (multi-start off, to see the
// scan alone). Catches: the scan skipped for path modes, its best point not written into the
// start, a mode scanned with the other mode's index, the start's own cost not compared.
TEST(PathScanTest, TheFrequencyScanBringsAStartOneHumpOffBack) {
  const std::string path =
      std::string(BEARINGCAL_SOURCE_DIR) + "/configs/calibrations/twin_131_path.yaml";
  CalibrationConfig config;
  std::string error;
  ASSERT_TRUE(LoadCalibrationConfig(path, &config, &error)) << error;
  config.solve.starts = 0;
  config.solve.attribution_draws = 0;
  TwinJob job;
  JobFailure failure;
  ASSERT_TRUE(PrepareTwinJob(config, path, &job, &failure)) << failure.message;
  EXPECT_DOUBLE_EQ(job.free[0].initial, 3100.0);  // 2856 · 1.1, at its upper bound
  EXPECT_DOUBLE_EQ(job.free[3].initial, 3100.0);  // 3345 · 0.9, at its lower bound
  ASSERT_TRUE(RunTwinJob(&job, &failure)) << failure.message;
  const std::vector<FrequencyScan>& scans = job.result.frequency_scans;
  ASSERT_EQ(scans.size(), 2u);
  EXPECT_EQ(scans[0].parameter, "path_mode1_frequency_hz");
  EXPECT_EQ(scans[1].parameter, "path_mode2_frequency_hz");
  EXPECT_EQ(scans[0].points.size(), static_cast<size_t>(config.solve.resonator_scan_points));
  // 24 log-spaced points over 2400–3100 Hz are 1.1 % apart, over 3100–4000 Hz 1.1 %.
  EXPECT_NEAR(scans[0].best_hz, 2856.0, 0.02 * 2856.0);
  EXPECT_NEAR(scans[1].best_hz, 3345.0, 0.02 * 3345.0);
  // LM from there: both frequencies recovered to 0.5 %.
  EXPECT_NEAR(job.result.parameters[0].value, 2856.0, 0.005 * 2856.0);
  EXPECT_NEAR(job.result.parameters[3].value, 3345.0, 0.005 * 3345.0);
}

// calibrate_130_132_predict_path4.yaml as the spread tests below measured it: no validation
// records, the spectrum over 2-4.4 kHz in 16 bands (the shipped config now starts at 1.5 kHz), 6
// multi-starts, 2 full runs of at most 30 iterations, no attribution draws.
CalibrationConfig Path4On130And132() {
  const std::string path = std::string(BEARINGCAL_SOURCE_DIR) +
                           "/configs/calibrations/calibrate_130_132_predict_path4.yaml";
  CalibrationConfig config;
  std::string error;
  EXPECT_TRUE(LoadCalibrationConfig(path, &config, &error)) << error;
  config.validation_records.clear();
  config.features.psd_bands = 16;
  config.features.psd_lo_hz = 2000;
  config.features.psd_hi_hz = 4400;
  config.solve.starts = 6;
  config.solve.refine = 2;
  config.solve.max_iterations = 30;
  config.solve.attribution_draws = 0;
  return config;
}

// calibration.cage_speed_sd_per_record on real records: 130 (0 hp) and 132 (2 hp) with the
// drive end's four-mode path (its spectrum over 2-4.4 kHz), the shared grid 0.1 and 1 %, then each record's own spread. 132's
// harmonics fall faster than 130's (H1 − H5: 29.6 against 24.7 dB in the common band), and the
// joint fit at the shared 0.1 % leaves 132 too high in H3–H5: 132 takes 1 %, 130 keeps 0.1 %
// (measured). Catches: a refit that is kept although it does not lower the joint cost, a spread
// kept in the profile but not set on the record (the report's and the job's disagree), a record
// whose own value is refitted again, and the warm refits' initial values leaking into the report.
TEST(SpreadPerRecordTest, EachRecordKeepsTheSpreadThatLowersTheJointCost) {
  for (const char* r : {"130", "132"}) {
    if (!std::filesystem::exists(DataDir() + "/" + r + ".mat")) {
      GTEST_SKIP() << "no CWRU record " << r << " in " << DataDir();
    }
  }
  CalibrationConfig config = Path4On130And132();
  config.cage_speed_sd_grid = {0.001, 0.01};
  config.cage_speed_sd_per_record = true;
  CalibrationJob job;
  JobFailure failure;
  ASSERT_TRUE(PrepareCalibrationJob(config, {}, &job, &failure)) << failure.message;
  ASSERT_TRUE(RunCalibrationJob(&job, nullptr, &failure)) << failure.message;
  ASSERT_EQ(job.jitter_profile.size(), 2u);
  const double shared = std::min(job.jitter_profile[0].cost_final, job.jitter_profile[1].cost_final);
  // One refit per record (the other grid value), in record order.
  ASSERT_EQ(job.spread_profile.size(), 2u);
  EXPECT_EQ(job.spread_profile[0].record, "130");
  EXPECT_EQ(job.spread_profile[1].record, "132");
  double cost = shared;
  for (const RecordSpreadPoint& p : job.spread_profile) {
    EXPECT_NE(p.cage_speed_sd, job.jitter_profile[0].cost_final <= job.jitter_profile[1].cost_final
                                   ? 0.001 : 0.01)
        << p.record << " refitted at the shared value";
    EXPECT_EQ(p.kept, p.cost_final < cost) << p.record;
    if (p.kept) cost = p.cost_final;
  }
  EXPECT_DOUBLE_EQ(job.result.cost_final, cost);
  EXPECT_LE(job.result.cost_final, shared);
  EXPECT_DOUBLE_EQ(job.records[0].setup.cage_speed_sd, 0.001);
  EXPECT_DOUBLE_EQ(job.records[1].setup.cage_speed_sd, 0.01);
  // The report says the same, and the configured starts.
  const nlohmann::json report = CalibrationJobJson(job);
  EXPECT_DOUBLE_EQ(report["records"][0]["cage_speed_sd"].get<double>(), 0.001);
  EXPECT_DOUBLE_EQ(report["records"][1]["cage_speed_sd"].get<double>(), 0.01);
  ASSERT_EQ(report["cage_speed_sd_per_record_profile"].size(), 2u);
  for (size_t i = 0; i < job.free.size(); ++i) {
    EXPECT_DOUBLE_EQ(job.result.parameters[i].spec.initial, job.free[i].initial);
  }
  EXPECT_FALSE(job.result.starts.empty());  // the original search's multi-start, kept
  // The job's cost: 2 grid fits and 2 refits; the phases add up to the job's wall time, the
  // kept fit's own time is a part of it, and the stages sum over all four fits.
  EXPECT_EQ(job.timing.fits, 4);
  EXPECT_GE(job.timing.model_jacobians, job.result.model_jacobians);
  double phases = 0;
  std::vector<std::string> names;
  for (const auto& [name, s] : job.timing.phase_wall_s) {
    phases += s;
    names.push_back(name);
  }
  EXPECT_EQ(names, (std::vector<std::string>{"spread_grid", "spread_per_record"}));
  EXPECT_LE(phases, job.timing.wall_s);
  EXPECT_GE(phases, 0.95 * job.timing.wall_s);
  EXPECT_LT(job.result.wall_s, job.timing.wall_s);
  double refine = 0;
  for (const auto& [name, s] : job.timing.stage_wall_s) {
    if (name == "refine") refine = s;
  }
  for (const auto& [name, s] : job.result.stage_wall_s) {
    if (name == "refine") {
      EXPECT_GT(refine, s) << "refine summed over one fit only";
    }
  }
  EXPECT_EQ(report["job"]["fits"].get<int>(), 4);
  const std::string md = CalibrationMarkdown(report, {});
  EXPECT_NE(md.find("The job ran 4 fits in "), std::string::npos);
  EXPECT_NE(md.find("spread_grid "), std::string::npos);
  EXPECT_NE(md.find("spread_per_record "), std::string::npos);
}

// calibration.grid_search: continuation on real records (130 + 132, the four-mode path, the
// spread grid 1 % then 0.1 %, the spectrum over 2-4.4 kHz): the first point's fit is the whole search, bit for bit the same as
// with grid_search: full; the second is one run from it, which costs fewer model Jacobians than
// a second search and ends no higher than that search did (measured: 1.6 % lower). Catches: a
// later point that starts from the configured values instead of the best fit (it ends higher), a
// continuation that searches again (as many Jacobians), and a kept warm fit without the search's
// starts or with the warm start as its initial values.
TEST(GridContinuationTest, LaterPointsStartFromTheBestFitSoFar) {
  for (const char* r : {"130", "132"}) {
    if (!std::filesystem::exists(DataDir() + "/" + r + ".mat")) {
      GTEST_SKIP() << "no CWRU record " << r << " in " << DataDir();
    }
  }
  CalibrationConfig config = Path4On130And132();
  config.cage_speed_sd_grid = {0.01, 0.001};
  config.cage_speed_sd_per_record = false;
  CalibrationJob full, cont;
  JobFailure failure;
  config.grid_continuation = false;
  ASSERT_TRUE(PrepareCalibrationJob(config, {}, &full, &failure)) << failure.message;
  ASSERT_TRUE(RunCalibrationJob(&full, nullptr, &failure)) << failure.message;
  config.grid_continuation = true;
  ASSERT_TRUE(PrepareCalibrationJob(config, {}, &cont, &failure)) << failure.message;
  ASSERT_TRUE(RunCalibrationJob(&cont, nullptr, &failure)) << failure.message;
  ASSERT_EQ(full.jitter_profile.size(), 2u);
  ASSERT_EQ(cont.jitter_profile.size(), 2u);
  EXPECT_EQ(cont.jitter_profile[0].cost_final, full.jitter_profile[0].cost_final);
  EXPECT_LE(cont.jitter_profile[1].cost_final, full.jitter_profile[1].cost_final * (1 + 1e-9));
  std::printf("grid continuation: second point %.6g from %.6g (full search %.6g from %.6g); model "
              "Jacobians %ld (%ld)\n",
              cont.jitter_profile[1].cost_final, cont.jitter_profile[1].cost_start,
              full.jitter_profile[1].cost_final, full.jitter_profile[1].cost_start,
              cont.timing.model_jacobians, full.timing.model_jacobians);
  // The second run starts where the first ended (its cost there at 0.1 %), not at the configured
  // values as the full search's does.
  EXPECT_FALSE(cont.jitter_profile[0].continued);
  EXPECT_TRUE(cont.jitter_profile[1].continued);
  EXPECT_LT(cont.jitter_profile[1].cost_start, 0.5 * full.jitter_profile[1].cost_start);
  EXPECT_LT(cont.jitter_profile[1].cost_start, 2.0 * cont.jitter_profile[0].cost_final);
  EXPECT_EQ(cont.timing.fits, 2);
  EXPECT_LT(cont.timing.model_jacobians, 0.8 * full.timing.model_jacobians);
  EXPECT_FALSE(cont.result.starts.empty());
  for (size_t i = 0; i < cont.free.size(); ++i) {
    EXPECT_DOUBLE_EQ(cont.result.parameters[i].spec.initial, cont.free[i].initial);
  }
}

TEST(PriorTest, PriorsOutsideTheBoundsOrOfTheWrongKindAreRefused) {
  const std::string dir = ::testing::TempDir();
  const std::string path = dir + "/prior_cal.yaml";
  const auto load = [&](const std::string& parameter) {
    std::ofstream(path) << "model: " << BEARINGCAL_SOURCE_DIR
                        << "/configs/runs/cwru_131_outer_007.yaml\ncalibration:\n  parameters:\n"
                        << parameter;
    CalibrationConfig c;
    std::string error;
    EXPECT_FALSE(LoadCalibrationConfig(path, &c, &error));
    return error;
  };
  std::string e = load("    - {name: radial_load, initial: 500, lower: 100, upper: 3000, "
                       "prior: {median: 5000, factor: 1.5}}\n");
  EXPECT_NE(e.find("prior median 5000.000000 lies outside the bounds"), std::string::npos) << e;
  e = load("    - {name: radial_load, initial: 500, lower: 100, upper: 3000, "
           "prior: {mean: 500, sd: 100}}\n");
  EXPECT_NE(e.find("is solved on a log scale: give {median, factor}"), std::string::npos) << e;
  e = load("    - {name: radial_load, initial: 500, lower: 100, upper: 3000, "
           "prior: {median: 500, factor: 0.5}}\n");
  EXPECT_NE(e.find("factor"), std::string::npos) << e;
  e = load("    - {name: radial_load, initial: 500, lower: 100, upper: 3000, "
           "prior: {median: 500, factr: 1.5}}\n");
  EXPECT_NE(e.find("factr"), std::string::npos) << e;
}

}  // namespace
}  // namespace bearingcal
