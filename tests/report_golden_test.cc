// report.json stays what it is while the code around it moves: the twin of configs/calibrations/
// twin_131.yaml and the real fit of configs/calibrations/calibrate_131.yaml (CWRU 131, which ends
// NO_CONVERGENCE, exit 5, with its report) against the reports kept in tests/golden/.
//
// What is compared: every key and every value, after two normalisations only:
//   * wall times (any key "wall_s" or ending in "_wall_s") are dropped;
//   * the source folder and the data folder in strings read "${SOURCE}" and "${DATA}", so that a
//     clone elsewhere compares equal.
// Strings, booleans, integers and the key sets must be equal; floating-point numbers within
// 1e-7 relative (1e-300 absolute): the same build gives the same bits (calibrate_test), but
// another CPU may take another FFTW or Eigen kernel and move the last digits of a 25-iteration
// fit. A behaviour change moves them far more.
//
// After a change meant to alter the report (new physics, a new field), regenerate the goldens and
// commit them with the change:
//     BEARINGCAL_UPDATE_GOLDEN=1 build/tests/report_golden_test
// which rewrites tests/golden/*.report.json in the source tree (the test then passes and says so).
//
// Skipped, with the reason, when the CWRU data directory is missing (the twin runs anyway).
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "reports/calibration_json.h"
#include "workflows/calibration_config.h"
#include "workflows/calibration_job.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"

namespace bearingcal {
namespace {

using nlohmann::json;

std::string DataDir() {
  const char* env = std::getenv("BEARINGCAL_DATA_DIR");
  return env != nullptr && *env != '\0' ? env : BEARINGCAL_DEFAULT_DATA_DIR;
}

std::string Canonical(const std::string& path) {
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::weakly_canonical(path, ec);
  return ec ? path : p.string();
}

void ReplaceAll(std::string* s, const std::string& from, const std::string& to) {
  if (from.empty()) return;
  for (size_t at = s->find(from); at != std::string::npos; at = s->find(from, at + to.size())) {
    s->replace(at, from.size(), to);
  }
}

bool IsWallTime(const std::string& key) {
  return key == "wall_s" ||
         (key.size() > 7 && key.compare(key.size() - 7, 7, "_wall_s") == 0);
}

json Normalised(const json& j, const std::vector<std::pair<std::string, std::string>>& dirs) {
  if (j.is_object()) {
    json out = json::object();
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (!IsWallTime(it.key())) out[it.key()] = Normalised(it.value(), dirs);
    }
    return out;
  }
  if (j.is_array()) {
    json out = json::array();
    for (const json& v : j) out.push_back(Normalised(v, dirs));
    return out;
  }
  if (j.is_string()) {
    std::string s = j.get<std::string>();
    for (const auto& [from, to] : dirs) ReplaceAll(&s, from, to);
    return s;
  }
  return j;
}

// Differences of `got` from `want`, as "PATH: want X, got Y" (at most `limit`).
void Compare(const json& want, const json& got, const std::string& path,
             std::vector<std::string>* diffs, size_t limit = 25) {
  if (diffs->size() >= limit) return;
  const auto differ = [&](const std::string& what) {
    diffs->push_back((path.empty() ? "/" : path) + ": " + what + ": want " +
                     want.dump().substr(0, 120) + ", got " + got.dump().substr(0, 120));
  };
  if (want.is_number_float() || got.is_number_float()) {
    if (!want.is_number() || !got.is_number()) return differ("type");
    const double a = want.get<double>(), b = got.get<double>();
    if (std::isnan(a) && std::isnan(b)) return;
    if (std::abs(a - b) > 1e-7 * std::max(std::abs(a), std::abs(b)) + 1e-300) differ("value");
    return;
  }
  if (want.type() != got.type()) return differ("type");
  if (want.is_object()) {
    for (auto it = want.begin(); it != want.end(); ++it) {
      if (!got.contains(it.key())) {
        diffs->push_back(path + "/" + it.key() + ": missing");
        continue;
      }
      Compare(it.value(), got.at(it.key()), path + "/" + it.key(), diffs, limit);
    }
    for (auto it = got.begin(); it != got.end(); ++it) {
      if (!want.contains(it.key())) diffs->push_back(path + "/" + it.key() + ": new key");
    }
    return;
  }
  if (want.is_array()) {
    if (want.size() != got.size()) return differ("length");
    for (size_t i = 0; i < want.size(); ++i) {
      Compare(want[i], got[i], path + "/" + std::to_string(i), diffs, limit);
    }
    return;
  }
  if (want != got) differ("value");
}

// Runs the job of `bearingcal calibrate` or `twin` (workflows/calibration_job.h) and builds its
// report.json (reports/calibration_json.h), as the command does, and compares it with the
// golden one (app/calibrate_command.cc writes exactly this JSON, dumped with 2 spaces).
void CheckAgainstGolden(const std::string& name, bool twin, bool expect_converged) {
  const std::string source = BEARINGCAL_SOURCE_DIR;
  const std::string config_path = source + "/configs/calibrations/" + name + ".yaml";
  CalibrationConfig config;
  std::string error;
  ASSERT_TRUE(LoadCalibrationConfig(config_path, &config, &error)) << error;
  JobFailure failure;
  json report;
  if (twin) {
    TwinJob job;
    ASSERT_TRUE(PrepareTwinJob(config, config_path, &job, &failure)) << failure.message;
    ASSERT_TRUE(RunTwinJob(&job, &failure)) << failure.message;
    EXPECT_EQ(job.result.converged, expect_converged) << job.result.termination;
    report = TwinJobJson(job);
  } else {
    CalibrationJob job;
    ASSERT_TRUE(PrepareCalibrationJob(config, {}, &job, &failure)) << failure.message;
    ASSERT_TRUE(RunCalibrationJob(&job, nullptr, &failure)) << failure.message;
    EXPECT_EQ(job.result.converged, expect_converged) << job.result.termination;
    report = CalibrationJobJson(job);
  }
  // Through text, as the command writes it (doubles round-trip exactly).
  std::istringstream in(report.dump(2));
  const std::vector<std::pair<std::string, std::string>> dirs = {
      {Canonical(DataDir()), "${DATA}"}, {DataDir(), "${DATA}"},
      {Canonical(source), "${SOURCE}"}, {source, "${SOURCE}"}};
  const json got = Normalised(json::parse(in), dirs);

  const std::string golden = source + "/tests/golden/" + name + ".report.json";
  const char* update = std::getenv("BEARINGCAL_UPDATE_GOLDEN");
  if (update != nullptr && std::string(update) == "1") {
    std::ofstream(golden) << got.dump(1) << "\n";
    std::printf("report_golden_test: rewrote %s\n", golden.c_str());
    return;
  }
  std::ifstream want_in(golden);
  ASSERT_TRUE(want_in.good()) << "no golden report " << golden
                              << " (BEARINGCAL_UPDATE_GOLDEN=1 writes it)";
  const json want = json::parse(want_in);
  std::vector<std::string> diffs;
  Compare(want, got, "", &diffs);
  std::string listed;
  for (const std::string& d : diffs) listed += "  " + d + "\n";
  EXPECT_TRUE(diffs.empty()) << name << ": report.json differs from " << golden << " in "
                             << diffs.size() << (diffs.size() >= 25 ? "+" : "")
                             << " places:\n"
                             << listed
                             << "If the change is meant, rerun with BEARINGCAL_UPDATE_GOLDEN=1.";
}

TEST(ReportGoldenTest, TwinOfRecord131) { CheckAgainstGolden("twin_131", true, true); }

TEST(ReportGoldenTest, CalibrationOfRecord131) {
  if (!std::filesystem::exists(DataDir() + "/131.mat")) {
    GTEST_SKIP() << "no CWRU record 131 in " << DataDir()
                 << " (set BEARINGCAL_DATA_DIR to the directory of the CWRU .mat files)";
  }
  CheckAgainstGolden("calibrate_131", false, false);  // NO_CONVERGENCE: exit 5 in the CLI
}

// The comparison itself: a moved number, a changed string, a key gone or new, and a wall time
// (which alone may differ) are each seen or ignored as documented.
TEST(ReportGoldenTest, ComparisonSeesEachKindOfDifference) {
  const json base = json::parse(
      R"({"a": 1.0, "b": "x/src/y", "c": [1, 2], "fit": {"wall_s": 3.0, "n": 4}})");
  const auto diffs_of = [&](const json& other) {
    std::vector<std::string> d;
    Compare(Normalised(base, {{"x/src", "${SOURCE}"}}), Normalised(other, {{"x/src", "${SOURCE}"}}),
            "", &d);
    return d;
  };
  json same = base;
  same["fit"]["wall_s"] = 9.0;
  same["a"] = 1.0 + 1e-9;
  EXPECT_TRUE(diffs_of(same).empty());
  json moved = base;
  moved["a"] = 1.0 + 1e-6;
  EXPECT_EQ(diffs_of(moved).size(), 1u);
  json renamed = base;
  renamed["b"] = "x/src/z";
  EXPECT_EQ(diffs_of(renamed).size(), 1u);
  json gone = base;
  gone.erase("c");
  gone["d"] = 1;
  EXPECT_EQ(diffs_of(gone).size(), 2u);
  json count = base;
  count["fit"]["n"] = 5;
  EXPECT_EQ(diffs_of(count).size(), 1u);
}

}  // namespace
}  // namespace bearingcal
