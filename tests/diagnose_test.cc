// Envelope diagnosis on the real CWRU records (../shared/data/cwru, or $BEARINGCAL_DATA_DIR):
// the issue's acceptance cases, through the same pipeline the command uses.
#include "workflows/diagnosis.h"

#include "reports/diagnosis_report.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "gtest/gtest.h"

namespace bearingcal {
namespace {

std::string DataDir() {
  const char* env = std::getenv("BEARINGCAL_DATA_DIR");
  return env != nullptr && *env != '\0' ? env : BEARINGCAL_DEFAULT_DATA_DIR;
}

DiagnoseResult Diagnose(const std::string& record, const std::string& band = "protrugram",
                        const std::string& channel = "DE",
                        const BearingGeometry& bearing = Skf6205()) {
  Recording rec;
  std::string error;
  ReadOptions ro;
  ro.channel = channel;
  EXPECT_TRUE(ReadRecording(DataDir() + "/" + record + ".mat", ro, &rec, &error)) << error;
  DiagnoseOptions options;
  options.band = band;
  DiagnoseResult result;
  EXPECT_TRUE(DiagnoseRecording(rec, bearing, options, &result, &error)) << error;
  return result;
}

const FamilyEvidence* Evidence(const DiagnoseResult& r, const std::string& family) {
  for (const FamilyEvidence& e : r.diagnosis.evidence) {
    if (e.family == family) return &e;
  }
  return nullptr;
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

// 294 and 295: the 0.007 in outer-race fault on the FAN-END bearing (SKF 6203, 8 balls), the fan-
// end counterpart of 130 and 131 (records.tsv). Read the FE channel and use the 6203 geometry: its
// BPFO is 3.0530 × the shaft rate (the CWRU fan-end multiple; 91.44 Hz at 1797 rpm, 90.37 Hz at
// 1776 rpm), against 3.5848 for the drive-end 6205.
class FanEndOuterRace : public ::testing::TestWithParam<const char*> {};

TEST_P(FanEndOuterRace, DiagnosedOnTheFeChannelWithThe6203Geometry) {
  // Measured (protrugram band): 294 (1797 rpm) outer_race, confidence 0.95, BPFO×1 at 91.81 Hz
  // against 91.44 Hz, all 5 harmonics at 29–42 dB; 295 (1776 rpm) outer_race, confidence 0.68
  // (2×BSF lines 7.7 dB weaker), BPFO×1 at 90.73 Hz against 90.37 Hz, 5 of 5 at 29–36 dB. Both
  // lines sit +0.40 % above the nominal multiple, inside the 1 % the drive-end records get.
  // Catches: the 6205 geometry (BPFO 107.4 Hz, 17 % off), a wrong speed, a verdict mapped to the
  // wrong fault (tried: bpfo -> "ball" fails both). It does not tell the channels apart: the fan-
  // end fault shows on the DE sensor too (DE data with the 6203 geometry: 5 of 5 BPFO harmonics,
  // 31 dB; confidence 0.49 for 294, passing for 295), so recording_test checks that FE reads
  // X<rec>_FE_time.
  const DiagnoseResult r = Diagnose(GetParam(), "protrugram", "FE", Skf6203());
  EXPECT_EQ(r.channel, "FE");
  EXPECT_EQ(r.rpm_source, "file");
  EXPECT_NEAR(r.frequencies.bpfo_hz / (r.rpm / 60.0), 3.0530, 5e-4);
  EXPECT_EQ(r.diagnosis.fault, "outer_race") << Describe(r);
  const PeakFinding* p = Peak(r, "bpfo", 1);
  ASSERT_NE(p, nullptr);
  EXPECT_TRUE(p->found) << Describe(r);
  EXPECT_NEAR(p->found_hz / (3.0530 * r.rpm / 60.0), 1.0, 0.01) << Describe(r);
  const FamilyEvidence* e = Evidence(r, "bpfo");
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->harmonics_found, 5) << Describe(r);
  EXPECT_GT(r.diagnosis.confidence, 0.5) << Describe(r);  // measured 0.95 and 0.68
}

INSTANTIATE_TEST_SUITE_P(Cwru, FanEndOuterRace, ::testing::Values("294", "295"));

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
  // Benchmark grade N: envelope analysis does not diagnose these ball faults. What the SES holds
  // (measured): lines of every family, none dominant. 118: BPFO 4 of 5 harmonics (score 2.89),
  // BPFI 3 (1.87), 2×BSF 2 (1.74), called outer_race at confidence 0.30; 119: BPFI 3 with 8
  // shaft sidebands (2.41), BPFO 3 (1.94), called inner_race at 0.02. So:
  const DiagnoseResult r = Diagnose(GetParam());
  // No verdict, whichever it is (ball and none included), may be confident: the leader's lines
  // are within the clear ratio (3×) of the runner-up's, and the table says so. Catches a
  // confidence that ignores the runner-up (tried: 118 gets 0.85, 119 0.80) and a "ball" or
  // "none" verdict reported as certain, which the old check let through.
  EXPECT_LT(r.diagnosis.confidence, 0.5) << Describe(r);
  EXPECT_NE(r.diagnosis.explanation.find("uncertain"), std::string::npos) << Describe(r);
  // The verdict follows the family whose found lines carry the most amplitude (rule 9a), or is
  // "none" when the evidence conflicts. Catches a family-to-fault mix-up (bpfo reported as
  // "ball", the benchmark's truth here, would pass any check of the verdict alone; tried: 118
  // fails).
  const FamilyEvidence* leader = nullptr;
  for (const FamilyEvidence& e : r.diagnosis.evidence) {
    if (e.family == "ftf" || e.score < 1.0) continue;
    if (leader == nullptr || e.amplitude_sum > leader->amplitude_sum) leader = &e;
  }
  ASSERT_NE(leader, nullptr) << Describe(r);  // both records have candidates (scores > 1)
  // The mapping written out here, not FaultForFamily's, so a mix-up there cannot cancel.
  const std::string expected = leader->family == "bpfo"   ? "outer_race"
                               : leader->family == "bpfi" ? "inner_race"
                                                          : "ball";
  EXPECT_TRUE(r.diagnosis.fault == expected || r.diagnosis.fault == "none")
      << Describe(r) << " leader " << leader->family;
  int candidates = 0;
  for (const FamilyEvidence& e : r.diagnosis.evidence) {
    if (e.family != "ftf" && e.score >= 1.0) ++candidates;
  }
  EXPECT_GE(candidates, 2) << Describe(r);  // measured: 3 in each
}

INSTANTIATE_TEST_SUITE_P(Cwru, BallFault, ::testing::Values("118", "119"));

TEST(PartlyDiagnosable, Record198IsReportedWithItsEvidence) {
  // Graded P2: no clear BPFO line in a plain band-passed envelope. Whatever the verdict, the
  // report carries the BPFO family's evidence and an explanation.
  // Measured (protrugram band 4.05–5.01 kHz): outer_race at confidence 0.11; BPFO×1 not found
  // (−1.1 dB at 104.07 Hz), ×2 at 208.02 Hz (17.3 dB) and ×5 at 519.46 Hz (12.0 dB) found, a
  // track at slip −1.76 % (fundamental 104.01 Hz); BPFI is nearly as strong (score 0.90 against
  // 1.24). That is what "partly diagnosable" means here: the right family, weakly.
  const DiagnoseResult r = Diagnose("198");
  std::printf("198: %s\n", Describe(r).c_str());
  EXPECT_FALSE(r.diagnosis.explanation.empty());
  // The nominal line: 3.5848 × 1772/60 = 105.87 Hz (docs/model.md §1). Catches the wrong speed or
  // geometry in the diagnosis.
  EXPECT_NEAR(r.frequencies.bpfo_hz, 105.87, 0.01);
  for (int order = 1; order <= 5; ++order) {
    const PeakFinding* p = Peak(r, "bpfo", order);
    ASSERT_NE(p, nullptr) << order;
    EXPECT_NEAR(p->expected_hz, order * r.frequencies.bpfo_hz, 1e-9) << order;
    // A found line lies in its ±2 % slip window (AnalysisOptions::slip_tolerance), give or take
    // the parabolic refinement's bin.
    if (p->found) {
      EXPECT_LE(std::fabs(p->found_hz / p->expected_hz - 1.0),
                0.02 + r.ses.resolution_hz / p->expected_hz)
          << order;
    }
  }
  // The BPFO family is found, weakly: at least two harmonics on one track, with a slip inside
  // the 1–2 % CWRU rigs show, and it leads, so the verdict is outer_race — at low confidence.
  // Catches a lost BPFO track (the verdict turns "none" or inner_race) and an over-confident call
  // (tried: a confidence without the runner-up margin gives 0.56 and fails).
  const FamilyEvidence* e = Evidence(r, "bpfo");
  ASSERT_NE(e, nullptr);
  EXPECT_GE(e->harmonics_found, 2) << Describe(r);
  EXPECT_TRUE(e->tracked) << Describe(r);
  EXPECT_NEAR(e->fundamental_hz / r.frequencies.bpfo_hz, 1.0, 0.02) << Describe(r);
  EXPECT_EQ(r.diagnosis.fault, "outer_race") << Describe(r);
  EXPECT_LT(r.diagnosis.confidence, 0.5) << Describe(r);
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
  // The values, not only the keys: each field is the diagnosis's own figure, and the fault
  // frequencies are the 6205's CWRU multiples at the file's 1796 rpm (BPFO 3.5848, BPFI 5.4152,
  // FTF 0.39828 and 2·BSF 4.7135 × 29.933 Hz). Catches a key written from the wrong member
  // (bpfi under "bpfo", expected_hz under "found_hz": tried, fails), a lost band edge or peak.
  const DiagnoseResult r = Diagnose("130");
  const double fr = 1796.0 / 60.0;
  EXPECT_NEAR(j["fault_frequencies_hz"]["bpfo"].get<double>(), 3.5848 * fr, 5e-4 * 3.5848 * fr);
  EXPECT_NEAR(j["fault_frequencies_hz"]["bpfi"].get<double>(), 5.4152 * fr, 5e-4 * 5.4152 * fr);
  EXPECT_NEAR(j["fault_frequencies_hz"]["ftf"].get<double>(), 0.39828 * fr, 5e-4 * 0.39828 * fr);
  EXPECT_NEAR(2.0 * j["fault_frequencies_hz"]["bsf"].get<double>(), 4.7135 * fr,
              5e-4 * 4.7135 * fr);
  EXPECT_EQ(j["fault"], r.diagnosis.fault);
  EXPECT_EQ(j["fault"], "outer_race");
  EXPECT_EQ(j["confidence"].get<double>(), r.diagnosis.confidence);
  EXPECT_EQ(j["band_hz"][0].get<double>(), r.band.lo_hz);
  EXPECT_EQ(j["band_hz"][1].get<double>(), r.band.hi_hz);
  EXPECT_LT(r.band.lo_hz, r.band.hi_hz);
  EXPECT_EQ(j["band_method"], r.band.method);
  ASSERT_EQ(j["peaks"].size(), r.diagnosis.peaks.size());
  for (size_t i = 0; i < r.diagnosis.peaks.size(); ++i) {
    const PeakFinding& p = r.diagnosis.peaks[i];
    const nlohmann::json& jp = j["peaks"][i];
    SCOPED_TRACE(p.family + " x" + std::to_string(p.order));
    EXPECT_EQ(jp["family"], p.family);
    EXPECT_EQ(jp["order"], p.order);
    EXPECT_EQ(jp["expected_hz"].get<double>(), p.expected_hz);
    EXPECT_EQ(jp["found_hz"].get<double>(), p.found_hz);
    EXPECT_EQ(jp["amplitude"].get<double>(), p.amplitude);
    EXPECT_EQ(jp["snr_db"].get<double>(), p.snr_db);
    EXPECT_EQ(jp["found"].get<bool>(), p.found);
  }
  // The first BPFO line of 130 in the JSON: found, within 1 % of the nominal line.
  EXPECT_EQ(j["peaks"][0]["family"], "bpfo");
  EXPECT_EQ(j["peaks"][0]["order"], 1);
  EXPECT_TRUE(j["peaks"][0]["found"].get<bool>());
  EXPECT_NEAR(j["peaks"][0]["found_hz"].get<double>() / (3.5848 * fr), 1.0, 0.01);
}

}  // namespace
}  // namespace bearingcal
