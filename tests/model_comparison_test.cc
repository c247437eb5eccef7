// Model comparison (workflows/model_comparison.h, reports/comparison_report.h): the information
// criteria's closed forms, the ranking rule, the comparison file's refusals, and one real run of
// a converging variant beside an inadequate one.
#include "workflows/model_comparison.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "reports/comparison_report.h"

namespace bearingcal {
namespace {

std::string Calibrations() { return std::string(BEARINGCAL_SOURCE_DIR) + "/configs/calibrations/"; }

TEST(ModelComparisonTest, InformationCriteriaAreTheirClosedForms) {
  double aic = 0, bic = 0;
  InformationCriteria(100.0, 3, 50, &aic, &bic);
  EXPECT_DOUBLE_EQ(aic, 106.0);
  EXPECT_NEAR(bic, 100.0 + 3.0 * std::log(50.0), 1e-12);  // 111.7361
  EXPECT_NEAR(bic, 111.7361, 1e-4);
}

TEST(ModelComparisonTest, RankingPutsTheOutOfSampleGapFirstAndUnfittedLast) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<VariantResult> r(5);
  r[0].name = "a"; r[0].status = "converged"; r[0].validation_gap_rms_db = 2.0; r[0].aic = 1;
  r[1].name = "b"; r[1].status = "not_converged"; r[1].validation_gap_rms_db = 1.0; r[1].aic = 9;
  r[2].name = "c"; r[2].status = "converged"; r[2].validation_gap_rms_db = nan; r[2].aic = 10;
  r[3].name = "d"; r[3].status = "inadequate";
  r[4].name = "e"; r[4].status = "converged"; r[4].validation_gap_rms_db = nan; r[4].aic = 5;
  EXPECT_EQ(RankVariants(r), (std::vector<size_t>{1, 0, 4, 2, 3}));
  Comparison c;
  c.path = "cmp.yaml";
  r[0].residuals = 20;
  r[1].residuals = 21;
  const std::string md = ComparisonMarkdown(c, r);
  EXPECT_NE(md.find("| 1 | b | not_converged |"), std::string::npos) << md;
  EXPECT_NE(md.find("different numbers of residuals"), std::string::npos) << md;
  EXPECT_FALSE(ComparisonJson(c, r).at("same_residuals").get<bool>());
  EXPECT_EQ(ComparisonJson(c, r).at("ranking"),
            (nlohmann::json{"b", "a", "e", "c", "d"}));
  // Steps between neighbours that were both fitted: a -> b and c -> ... (d is not fitted).
  r[0].fitted_gap_rms_db = 5.0;
  r[1].fitted_gap_rms_db = 3.5;
  const nlohmann::json steps = ComparisonJson(c, r).at("steps");
  ASSERT_EQ(steps.size(), 2u);  // a->b, b->c (c->d and d->e skip the inadequate d)
  EXPECT_EQ(steps[0].at("from"), "a");
  EXPECT_DOUBLE_EQ(steps[0].at("fitted_gap_change_db").get<double>(), -1.5);
  EXPECT_DOUBLE_EQ(steps[0].at("validation_gap_change_db").get<double>(), -1.0);
  EXPECT_TRUE(steps[1].at("validation_gap_change_db").is_null());  // c has no validation gap
}

TEST(ModelComparisonTest, BadComparisonFilesAreRefusedWithEveryProblem) {
  const std::string path = ::testing::TempDir() + "/comparison.yaml";
  const auto error = [&](const std::string& text) {
    std::ofstream(path) << text;
    Comparison c;
    std::string e;
    EXPECT_FALSE(LoadComparison(path, &c, &e)) << text;
    return e;
  };
  const std::string good = Calibrations() + "calibrate_131.yaml";
  EXPECT_NE(error("variants:\n  - {name: a, config: " + good + "}\n").find("at least two variants"),
            std::string::npos);
  const std::string e = error("variants:\n  - {name: a, config: " + good + "}\n  - {name: a, config: " +
                              good + "}\n  - {name: 'b c', config: " + good +
                              "}\n  - {name: d, config: /no/such.yaml}\n  - {name: e, confg: x}\n");
  EXPECT_NE(e.find("variant name 'a' is used twice"), std::string::npos) << e;
  EXPECT_NE(e.find("variant name 'b c' must be"), std::string::npos) << e;
  EXPECT_NE(e.find("variant 'd'"), std::string::npos) << e;
  EXPECT_NE(e.find("/no/such.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("confg"), std::string::npos) << e;
  EXPECT_NE(e.find("comparison.yaml:"), std::string::npos) << e;  // file and line
}

TEST(ModelComparisonTest, AConvergingVariantRanksAboveAnInadequateOne) {
  const char* env = std::getenv("BEARINGCAL_DATA_DIR");
  const std::string data = env != nullptr && *env ? env : BEARINGCAL_DEFAULT_DATA_DIR;
  if (!std::filesystem::exists(data + "/131.mat") || !std::filesystem::exists(data + "/198.mat")) {
    GTEST_SKIP() << "no CWRU 131 or 198 in " << data;
  }
  const std::string path = ::testing::TempDir() + "/comparison_run.yaml";
  std::ofstream(path) << "variants:\n  - {name: spall-198, config: " << Calibrations()
                      << "calibrate_198.yaml}\n  - {name: converged-131, config: "
                      << Calibrations() << "calibrate_131_converged.yaml}\n";
  Comparison c;
  std::string error;
  ASSERT_TRUE(LoadComparison(path, &c, &error)) << error;
  std::vector<VariantResult> r;
  std::vector<std::string> heard;
  ASSERT_TRUE(RunComparison(c, [&](const VariantResult& v) { heard.push_back(v.name); }, &r,
                            &error))
      << error;
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(heard, (std::vector<std::string>{"spall-198", "converged-131"}));
  EXPECT_EQ(r[0].status, "inadequate");
  EXPECT_NE(r[0].message.find("inconsistent with the model's defect"), std::string::npos);
  EXPECT_EQ(r[1].status, "converged") << r[1].message;
  EXPECT_EQ(r[1].free_parameters, 2);
  EXPECT_EQ(r[1].residuals, 13);  // 5 lines and 8 band-shape levels
  EXPECT_NEAR(r[1].aic, r[1].chi2 + 4.0, 1e-9);
  EXPECT_NEAR(r[1].chi2, 2.0 * r[1].cost, 1e-6 * r[1].chi2);
  EXPECT_NEAR(r[1].fitted_gap_rms_db, 8.44, 0.05);  // the README's converged fit of 131
  EXPECT_TRUE(std::isnan(r[1].validation_gap_rms_db));
  EXPECT_EQ(RankVariants(r), (std::vector<size_t>{1, 0}));
}

}  // namespace
}  // namespace bearingcal
