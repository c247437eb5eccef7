// Envelope diagnosis on the real CWRU records (../shared/data/cwru, or $BEARINGCAL_DATA_DIR):
// the issue's acceptance cases, through the same pipeline the command uses.
#include "app/diagnose.h"

#include <cmath>
#include <cstdlib>
#include <string>

#include "gtest/gtest.h"

namespace bearingcal {
namespace {

std::string DataDir() {
  const char* env = std::getenv("BEARINGCAL_DATA_DIR");
  return env != nullptr && *env != '\0' ? env : BEARINGCAL_DEFAULT_DATA_DIR;
}

DiagnoseResult Diagnose(const std::string& record, const std::string& band = "protrugram") {
  Recording rec;
  std::string error;
  ReadOptions ro;
  EXPECT_TRUE(ReadRecording(DataDir() + "/" + record + ".mat", ro, &rec, &error)) << error;
  DiagnoseOptions options;
  options.band = band;
  DiagnoseResult result;
  EXPECT_TRUE(DiagnoseRecording(rec, Skf6205(), options, &result, &error)) << error;
  return result;
}

const PeakFinding* Peak(const DiagnoseResult& r, const std::string& family, int order) {
  for (const PeakFinding& p : r.diagnosis.peaks) {
    if (p.family == family && p.order == order) return &p;
  }
  return nullptr;
}

std::string Describe(const DiagnoseResult& r) {
  return "record " + r.record + ": " + r.diagnosis.fault + " (" +
         std::to_string(r.diagnosis.confidence) + "), band " + std::to_string(r.band.lo_hz) +
         "-" + std::to_string(r.band.hi_hz) + " Hz; " + r.diagnosis.explanation;
}

class OuterRace : public ::testing::TestWithParam<const char*> {};

TEST_P(OuterRace, DiagnosedWithTheFirstBpfoPeakWithinOnePercent) {
  // Smith & Randall grade these Y (clearly diagnosable); the paper reports 106.3 Hz measured at
  // 1772 rpm for 131 against 105.87 Hz from the geometry.
  const DiagnoseResult r = Diagnose(GetParam());
  EXPECT_EQ(r.diagnosis.fault, "outer_race") << Describe(r);
  const PeakFinding* p = Peak(r, "bpfo", 1);
  ASSERT_NE(p, nullptr);
  EXPECT_TRUE(p->found) << Describe(r);
  EXPECT_NEAR(p->found_hz / r.frequencies.bpfo_hz, 1.0, 0.01) << Describe(r);
  EXPECT_GT(r.diagnosis.confidence, 0.8) << Describe(r);  // measured: 0.93–0.96
}

INSTANTIATE_TEST_SUITE_P(Cwru, OuterRace,
                         ::testing::Values("130", "131", "132", "133", "234", "135"));

class InnerRace : public ::testing::TestWithParam<const char*> {};

TEST_P(InnerRace, DiagnosedWithBpfiAndShaftSidebands) {
  const DiagnoseResult r = Diagnose(GetParam());
  EXPECT_EQ(r.diagnosis.fault, "inner_race") << Describe(r);
  const PeakFinding* p = Peak(r, "bpfi", 1);
  ASSERT_NE(p, nullptr);
  EXPECT_TRUE(p->found) << Describe(r);
  EXPECT_NEAR(p->found_hz / r.frequencies.bpfi_hz, 1.0, 0.01);
  int shaft_sidebands = 0;
  for (const SidebandFinding& s : r.diagnosis.sidebands) {
    if (s.family == "bpfi" && s.spacing == "shaft" && s.found) ++shaft_sidebands;
  }
  EXPECT_GE(shaft_sidebands, 2) << Describe(r);
  EXPECT_GT(r.diagnosis.confidence, 0.8) << Describe(r);  // measured: 0.93
}

INSTANTIATE_TEST_SUITE_P(Cwru, InnerRace, ::testing::Values("105", "106"));

// A long record is diagnosed block by block (bounded memory): 130 cut into 3 blocks of 40000
// samples gives the same verdict, its BPFO line on the blocks' coarser grid, and says so.
TEST(LongRecord, BlocksAveragedGiveTheSameVerdict) {
  Recording rec;
  std::string error;
  ASSERT_TRUE(ReadRecording(DataDir() + "/130.mat", ReadOptions(), &rec, &error)) << error;
  const std::vector<double> all = rec.samples;
  const size_t block = 40000;
  rec.samples.resize(block);
  rec.total_samples = all.size();
  const BlockReader next = [&](int k, std::vector<double>* x, std::string*) {
    x->assign(all.begin() + k * block, all.begin() + (k + 1) * block);
    return true;
  };
  DiagnoseResult r;
  ASSERT_TRUE(DiagnoseRecordingInBlocks(rec, 3, next, Skf6205(), DiagnoseOptions(), &r, &error))
      << error;
  EXPECT_EQ(r.diagnosis.fault, "outer_race");
  EXPECT_GT(r.diagnosis.confidence, 0.8);
  EXPECT_EQ(r.blocks, 3);
  EXPECT_EQ(r.analysed_samples, 3 * block);
  EXPECT_NEAR(r.ses.resolution_hz, 12000.0 / 40000.0, 1e-12);
  EXPECT_NEAR(r.duration_s, all.size() / 12000.0, 1e-9);
  EXPECT_NE(DiagnosisTable(r).find("the SES is the mean of 3 blocks"), std::string::npos);
  // A block of the wrong length is an error naming it.
  const BlockReader short_block = [&](int, std::vector<double>* x, std::string*) {
    x->assign(10, 0.0);
    return true;
  };
  EXPECT_FALSE(DiagnoseRecordingInBlocks(rec, 2, short_block, Skf6205(), DiagnoseOptions(), &r,
                                         &error));
  EXPECT_NE(error.find("block 1 has 10 samples, not 40000"), std::string::npos) << error;
}

TEST(Normal, Record97IsNone) {
  const DiagnoseResult r = Diagnose("97");
  EXPECT_EQ(r.diagnosis.fault, "none") << Describe(r);
  EXPECT_LT(r.diagnosis.confidence, 0.5) << Describe(r);
}

class BallFault : public ::testing::TestWithParam<const char*> {};

TEST_P(BallFault, NotClaimedAsARaceFaultWithConfidence) {
  // Benchmark grade N: envelope analysis does not diagnose these ball faults.
  const DiagnoseResult r = Diagnose(GetParam());
  if (r.diagnosis.fault == "outer_race" || r.diagnosis.fault == "inner_race") {
    EXPECT_LT(r.diagnosis.confidence, 0.5) << Describe(r);
  }
}

INSTANTIATE_TEST_SUITE_P(Cwru, BallFault, ::testing::Values("118", "119"));

TEST(PartlyDiagnosable, Record198IsReportedWithItsEvidence) {
  // Graded P2: no clear BPFO line in a plain band-passed envelope. Whatever the verdict, the
  // report carries the BPFO family's evidence and an explanation.
  const DiagnoseResult r = Diagnose("198");
  ASSERT_NE(Peak(r, "bpfo", 1), nullptr);
  EXPECT_FALSE(r.diagnosis.explanation.empty());
  std::printf("198: %s\n", Describe(r).c_str());
}

TEST(Kurtogram, AlsoFindsTheOuterRaceFaultOf130) {
  const DiagnoseResult r = Diagnose("130", "kurtogram");
  EXPECT_EQ(r.band.method, "kurtogram");
  EXPECT_FALSE(r.band.map.score.empty());
  EXPECT_EQ(r.diagnosis.fault, "outer_race") << Describe(r);
}

TEST(FixedBand, UsesTheGivenBand) {
  const DiagnoseResult r = Diagnose("131", "2000:4000");
  EXPECT_EQ(r.band.lo_hz, 2000.0);
  EXPECT_EQ(r.band.hi_hz, 4000.0);
  EXPECT_EQ(r.diagnosis.fault, "outer_race") << Describe(r);
}

TEST(Json, HasTheFieldsTheIssueNames) {
  const nlohmann::json j = DiagnosisJson(Diagnose("130"));
  for (const char* key : {"record", "fs_hz", "rpm", "band_hz", "band_method", "fault",
                          "confidence", "fault_frequencies_hz", "peaks"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["record"], "130");
  EXPECT_EQ(j["fs_hz"], 12000.0);
  EXPECT_EQ(j["rpm"], 1796.0);
  EXPECT_EQ(j["band_hz"].size(), 2u);
  for (const char* key : {"bpfo", "bpfi", "bsf", "ftf"}) {
    EXPECT_TRUE(j["fault_frequencies_hz"].contains(key)) << key;
  }
  ASSERT_FALSE(j["peaks"].empty());
  for (const char* key : {"family", "order", "expected_hz", "found_hz", "amplitude", "snr_db"}) {
    EXPECT_TRUE(j["peaks"][0].contains(key)) << key;
  }
}

}  // namespace
}  // namespace bearingcal
