// Tests of data/recording: every shared CWRU record against records.tsv (length, rate, speed,
// SHA-256), the shipped catalogue, every error the header promises, simulate-style .mat files,
// CSV files with and without header and sidecar, and scripts/fetch_cwru.sh against a local
// file:// mirror (the project cannot test CWRU's site).
#include "data/recording.h"

#include <algorithm>
#include <gtest/gtest.h>
#include <matio.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "data/csv_io.h"
#include "data/mat_io.h"
#include "data/sha256.h"

namespace bearingcal {
namespace {

namespace fs = std::filesystem;

// EXPECT_THAT(text, HasSubstr(part)) without gmock (the tests link gtest only).
struct HasSubstr {
  explicit HasSubstr(std::string part) : part(std::move(part)) {}
  std::string part;
};
::testing::AssertionResult Contains(const char* text_expr, const char*, const std::string& text,
                                    const HasSubstr& sub) {
  if (text.find(sub.part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << text_expr << " does not contain\n  \"" << sub.part << "\"\nit is\n  \"" << text << "\"";
}
#define EXPECT_THAT(text, sub) EXPECT_PRED_FORMAT2(Contains, text, sub)

std::string DataDir() {
  const char* env = std::getenv("BEARINGCAL_DATA_DIR");
  if (env != nullptr && env[0] != '\0') return env;
#ifdef BEARINGCAL_DEFAULT_DATA_DIR
  return BEARINGCAL_DEFAULT_DATA_DIR;
#else
  return "../shared/data/cwru";
#endif
}

std::string SourceDir() {
#ifdef BEARINGCAL_SOURCE_DIR
  return BEARINGCAL_SOURCE_DIR;
#else
  const char* env = std::getenv("BEARINGCAL_SOURCE_DIR");
  return env != nullptr ? env : ".";
#endif
}

std::string CatalogPath() { return SourceDir() + "/data/cwru_catalog.tsv"; }
std::string RecordPath(const std::string& record) { return DataDir() + "/" + record + ".mat"; }

#define REQUIRE_CWRU_FILE(path)                                                          \
  do {                                                                                   \
    if (!fs::exists(path)) {                                                             \
      GTEST_SKIP() << "CWRU record " << (path) << " not found; set BEARINGCAL_DATA_DIR"; \
    }                                                                                    \
  } while (0)

// records.tsv as a list of column-name -> value maps.
std::vector<std::map<std::string, std::string>> ReadRecordsTsv() {
  std::vector<std::map<std::string, std::string>> rows;
  std::ifstream in(DataDir() + "/records.tsv");
  std::string line;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream ss(line);
    std::string field;
    while (std::getline(ss, field, '\t')) fields.push_back(field);
    if (line.back() == '\t') fields.push_back("");
    if (header.empty()) {
      header = fields;
      continue;
    }
    std::map<std::string, std::string> row;
    for (size_t i = 0; i < header.size() && i < fields.size(); ++i) row[header[i]] = fields[i];
    rows.push_back(row);
  }
  return rows;
}

ReadOptions Options() {
  ReadOptions options;
  options.catalog_path = CatalogPath();
  return options;
}

class RecordingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp != nullptr && tmp[0] != '\0' ? tmp : "/tmp") +
                          "/bearingcal_recording_test.XXXXXX";
    ASSERT_NE(mkdtemp(pattern.data()), nullptr) << pattern;
    dir_ = pattern;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string Path(const std::string& name) const { return dir_ + "/" + name; }
  void WriteText(const std::string& name, const std::string& text) const {
    std::ofstream out(Path(name), std::ios::binary);
    out << text;
  }
  // Reads and expects failure; returns the message.
  std::string ReadError(const std::string& path, const ReadOptions& options) {
    Recording rec;
    rec.record = "untouched";
    std::string error;
    EXPECT_FALSE(ReadRecording(path, options, &rec, &error)) << path;
    EXPECT_EQ(rec.record, "untouched");
    EXPECT_THAT(error, HasSubstr(path));
    return error;
  }
  std::string dir_;
};

// ----- the shared records -----

TEST_F(RecordingTest, EverySharedRecordMatchesRecordsTsv) {
  const auto rows = ReadRecordsTsv();
  if (rows.empty()) GTEST_SKIP() << "no records.tsv in " << DataDir();
  // No fixed count: the table grows (12 rows, then 14 with the fan-end 294 and 295). Instead every
  // .mat file in the data directory must be a row of the table and every row a file, so a file
  // added without its row (or a row whose file is missing) fails here.
  std::set<std::string> listed_files;
  for (const auto& row : rows) listed_files.insert(row.at("file"));
  EXPECT_EQ(listed_files.size(), rows.size()) << "a file is listed twice in records.tsv";
  for (const auto& entry : fs::directory_iterator(DataDir())) {
    if (entry.path().extension() == ".mat") {
      EXPECT_EQ(listed_files.count(entry.path().filename().string()), 1u)
          << entry.path() << " is not in records.tsv";
    }
  }
  for (const auto& row : rows) {
    const std::string path = DataDir() + "/" + row.at("file");
    SCOPED_TRACE(path);
    Recording rec;
    std::string error;
    ASSERT_TRUE(ReadRecording(path, Options(), &rec, &error)) << error;
    EXPECT_EQ(rec.record, row.at("record"));
    EXPECT_EQ(rec.channel, "DE");
    EXPECT_EQ(rec.samples.size(), std::stoul(row.at("n_samples")));
    EXPECT_EQ(rec.fs_hz, std::stod(row.at("sampling_hz")));
    EXPECT_EQ(rec.rate_source, "catalogue");
    EXPECT_EQ(rec.rpm, std::stod(row.at("rpm")));
    EXPECT_EQ(rec.rpm_source, "file");
    EXPECT_NEAR(rec.duration_s(), std::stod(row.at("duration_s")), 0.0005);
    EXPECT_EQ(rec.unit, SignalUnit::kG);
    // The SHA-256 of each whole file (this also tests data/sha256 on 2.9-3.9 MB inputs).
    EXPECT_EQ(rec.sha256, row.at("sha256"));
    // The channels records.tsv lists are the ones the reader finds.
    const std::string vars = row.at("variables");
    for (const char* channel : {"DE", "FE", "BA"}) {
      ReadOptions options = Options();
      options.channel = channel;
      const bool listed = vars.find(std::string("_") + channel + "_time") != std::string::npos;
      Recording other;
      EXPECT_EQ(ReadRecording(path, options, &other, &error), listed) << channel << ": " << error;
      if (listed) {
        EXPECT_EQ(other.samples.size(), rec.samples.size());
        // The channel read is the one asked for: X<rec>_FE_time for FE, and its samples. The
        // fan-end records 294 and 295 carry their fault on the FE channel, but the fault shows
        // on the DE sensor too (diagnose_test), so a diagnosis alone would not notice a reader
        // that returns DE data for FE.
        const std::string variable = CwruVariablePrefix(row.at("record")) + "_" + channel + "_time";
        EXPECT_EQ(other.variable, variable) << channel;
        std::vector<double> direct;
        ASSERT_TRUE(ReadMatVector(path, variable, &direct, &error)) << error;
        EXPECT_TRUE(other.samples == direct) << channel;
      }
    }
  }
}

TEST_F(RecordingTest, CatalogueAgreesWithRecordsTsvForTheSharedRecords) {
  const auto rows = ReadRecordsTsv();
  if (rows.empty()) GTEST_SKIP() << "no records.tsv in " << DataDir();
  std::vector<CwruCatalogEntry> catalog;
  std::string error;
  ASSERT_TRUE(LoadCwruCatalog(CatalogPath(), &catalog, &error)) << error;
  const std::map<std::string, std::string> faults = {
      {"normal", "normal"}, {"IR", "inner_race"}, {"OR", "outer_race"}, {"B", "ball"}};
  for (const auto& row : rows) {
    SCOPED_TRACE(row.at("record"));
    const CwruCatalogEntry* e = FindCwruRecord(catalog, row.at("record"));
    ASSERT_NE(e, nullptr);
    EXPECT_TRUE(e->verified()) << e->provenance;
    EXPECT_EQ(e->provenance, "verified: records.tsv");
    EXPECT_EQ(e->fs_hz, std::stod(row.at("sampling_hz")));
    EXPECT_EQ(e->fault, faults.at(row.at("fault")));
    EXPECT_EQ(e->diameter_in,
              row.at("diameter_in").empty() ? 0.0 : std::stod(row.at("diameter_in")));
    EXPECT_EQ(e->load_hp, std::stoi(row.at("load_hp")));
    EXPECT_EQ(e->rpm, std::stod(row.at("rpm")));
    EXPECT_EQ(e->sha256, row.at("sha256"));
    // records.tsv marks a fault on the fan-end bearing (SKF 6203; 294, 295) by its location
    // "fan-end outer race @6:00"; the catalogue must then name bearing 6203 at position FE, or a
    // diagnosis that follows the catalogue reads the wrong channel with the wrong geometry.
    const bool fan_end = row.at("fault_location").rfind("fan-end ", 0) == 0;
    EXPECT_EQ(e->bearing, fan_end ? "6203" : "6205");
    if (e->fault == "outer_race") {
      EXPECT_EQ(std::string(fan_end ? "fan-end " : "") + "outer race @" + e->or_position,
                row.at("fault_location"));
    } else {
      EXPECT_EQ(e->or_position, "");
    }
    EXPECT_EQ(e->position, e->fault == "normal" ? "none" : (fan_end ? "FE" : "DE"));
  }
}

TEST(CwruCatalogTest, ShippedTableIsSmallConsistentAndHonestAboutProvenance) {
  EXPECT_LT(fs::file_size(CatalogPath()), 20000u);
  std::vector<CwruCatalogEntry> catalog;
  std::string error;
  ASSERT_TRUE(LoadCwruCatalog(CatalogPath(), &catalog, &error)) << error;
  size_t verified = 0;
  std::set<std::string> records;
  for (const CwruCatalogEntry& e : catalog) {
    SCOPED_TRACE(e.record);
    records.insert(e.record);
    if (e.verified()) {
      ++verified;
      EXPECT_EQ(e.sha256.size(), 64u);
    } else {
      // A row not checked against a file must say so and carries no digest to trust.
      EXPECT_EQ(e.provenance, "catalogue [M]: CWRU web table, not verified here");
      EXPECT_EQ(e.sha256, "");
    }
    EXPECT_TRUE(e.fs_hz == 12000 || e.fs_hz == 48000);
    EXPECT_TRUE(e.load_hp >= 0 && e.load_hp <= 3);
    EXPECT_TRUE(e.rpm > 1700 && e.rpm < 1800);
    EXPECT_EQ(e.fault == "normal", e.diameter_in == 0);
    EXPECT_EQ(e.fault == "outer_race", !e.or_position.empty());
  }
  // The verified rows are exactly the records of ../shared/data/cwru/records.tsv (14 rows now,
  // 12 before the fan-end 294 and 295), whatever their number.
  std::set<std::string> verified_records;
  for (const CwruCatalogEntry& e : catalog) {
    if (e.verified()) verified_records.insert(e.record);
  }
  EXPECT_EQ(verified_records.size(), verified);
  const auto rows = ReadRecordsTsv();
  if (!rows.empty()) {
    std::set<std::string> shared;
    for (const auto& row : rows) shared.insert(row.at("record"));
    EXPECT_EQ(verified_records, shared);
  }
  // The two fan-end records: their fault is on the SKF 6203 at the fan end.
  for (const char* r : {"294", "295"}) {
    const CwruCatalogEntry* fe = FindCwruRecord(catalog, r);
    ASSERT_NE(fe, nullptr) << r;
    EXPECT_EQ(fe->bearing, "6203") << r;
    EXPECT_EQ(fe->position, "FE") << r;
    EXPECT_EQ(fe->fault, "outer_race") << r;
    EXPECT_EQ(fe->or_position, "6:00") << r;
  }
  // The normal baselines and the 12k drive-end 0.007/0.014/0.021 in IR, ball and OR@6 series.
  for (int r : {97,  98,  99,  100, 105, 106, 107, 108, 118, 119, 120, 121, 130, 131,
                132, 133, 169, 170, 171, 172, 185, 186, 187, 188, 197, 198, 199, 200,
                209, 210, 211, 212, 222, 223, 224, 225, 234, 235, 236, 237}) {
    EXPECT_EQ(records.count(std::to_string(r)), 1u) << r;
  }
  const CwruCatalogEntry* e = FindCwruRecord(catalog, "097");
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->record, "97");
  EXPECT_EQ(FindCwruRecord(catalog, "999"), nullptr);
  EXPECT_EQ(FindCwruRecord(catalog, "sim"), nullptr);
  EXPECT_THAT(DefaultCwruCatalogPath(), HasSubstr("data/cwru_catalog.tsv"));
}

TEST_F(RecordingTest, CatalogueErrorsNameFileAndLine) {
  const std::string header =
      "record\tfs_hz\tbearing\tposition\tfault\tdiameter_in\tload_hp\trpm\tor_position\tsha256\t"
      "provenance\n";
  std::vector<CwruCatalogEntry> catalog;
  std::string error;
  WriteText("missing_column.tsv", "# comment\nrecord\tfs_hz\n1\t2\n");
  EXPECT_FALSE(LoadCwruCatalog(Path("missing_column.tsv"), &catalog, &error));
  EXPECT_THAT(error,
              HasSubstr(Path("missing_column.tsv") + ":2: the header has no column 'bearing'"));
  WriteText("bad_rate.tsv",
            header + "130\tfast\t6205\tDE\touter_race\t0.007\t0\t1796\t6:00\t\tx\n");
  EXPECT_FALSE(LoadCwruCatalog(Path("bad_rate.tsv"), &catalog, &error));
  EXPECT_THAT(error,
              HasSubstr(Path("bad_rate.tsv") + ":2: record 130: fs_hz 'fast' is not a number"));
  WriteText("twice.tsv", header + "130\t12000\t6205\tDE\touter_race\t0.007\t0\t1796\t6:00\t\tx\n" +
                             "0130\t12000\t6205\tDE\touter_race\t0.007\t0\t1796\t6:00\t\tx\n");
  EXPECT_FALSE(LoadCwruCatalog(Path("twice.tsv"), &catalog, &error));
  EXPECT_THAT(error, HasSubstr(":3: record 130 is listed twice"));
  WriteText("fault.tsv", header + "130\t12000\t6205\tDE\tspall\t0.007\t0\t1796\t6:00\t\tx\n");
  EXPECT_FALSE(LoadCwruCatalog(Path("fault.tsv"), &catalog, &error));
  EXPECT_THAT(error, HasSubstr("fault 'spall' is not normal, inner_race, outer_race or ball"));
  WriteText("ragged.tsv", header + "130\t12000\n");
  EXPECT_FALSE(LoadCwruCatalog(Path("ragged.tsv"), &catalog, &error));
  EXPECT_THAT(error, HasSubstr(":2: the row has 2 tab-separated fields, the header 11"));
  EXPECT_FALSE(LoadCwruCatalog(Path("none.tsv"), &catalog, &error));
  EXPECT_THAT(error, HasSubstr("No such file"));
  EXPECT_TRUE(catalog.empty());

  // A .mat whose rate must come from a broken catalogue says which catalogue.
  if (!fs::exists(RecordPath("130"))) return;
  ReadOptions options = Options();
  options.catalog_path = Path("none.tsv");
  EXPECT_THAT(ReadError(RecordPath("130"), options),
              HasSubstr("the CWRU catalogue is needed but cannot be loaded"));
  options.fs_hz = 12000;  // rate given: the catalogue is not needed (the speed is in the file)
  Recording rec;
  EXPECT_TRUE(ReadRecording(RecordPath("130"), options, &rec, &error)) << error;
}

TEST_F(RecordingTest, Record97Is48kHzWith243938Samples) {
  REQUIRE_CWRU_FILE(RecordPath("97"));
  Recording rec;
  std::string error;
  ASSERT_TRUE(ReadRecording(RecordPath("97"), Options(), &rec, &error)) << error;
  EXPECT_EQ(rec.samples.size(), 243938u);
  EXPECT_EQ(rec.fs_hz, 48000);
  EXPECT_EQ(rec.channel, "DE");
  EXPECT_EQ(rec.record, "97");  // from X097_DE_time, zero padding removed
  EXPECT_EQ(rec.variable, "X097_DE_time");
  EXPECT_EQ(rec.rpm, 1796);
  EXPECT_NEAR(rec.duration_s(), 5.082, 0.001);
  EXPECT_EQ(rec.source, RecordPath("97"));
}

TEST_F(RecordingTest, Record135Is48kHzAnd130Is12kHzFromTheCatalogue) {
  REQUIRE_CWRU_FILE(RecordPath("135"));
  REQUIRE_CWRU_FILE(RecordPath("130"));
  Recording rec;
  std::string error;
  ASSERT_TRUE(ReadRecording(RecordPath("135"), Options(), &rec, &error)) << error;
  EXPECT_EQ(rec.fs_hz, 48000);
  EXPECT_EQ(rec.rate_source, "catalogue");
  ASSERT_TRUE(ReadRecording(RecordPath("130"), Options(), &rec, &error)) << error;
  EXPECT_EQ(rec.fs_hz, 12000);
  EXPECT_EQ(rec.rate_source, "catalogue");
  EXPECT_EQ(rec.samples.size(), 121991u);
}

// A part of a record (bounded memory for long ones): the same samples as the whole read, cut;
// the whole length reported; a start beyond the end refused; a duration cap in seconds.
TEST_F(RecordingTest, PartOfARecordIsTheSameSamplesCut) {
  Recording whole, part, timed;
  std::string error;
  ASSERT_TRUE(ReadRecording(RecordPath("130"), ReadOptions(), &whole, &error)) << error;
  ReadOptions o;
  o.first_sample = 50000;
  o.max_samples = 30000;
  ASSERT_TRUE(ReadRecording(RecordPath("130"), o, &part, &error)) << error;
  ASSERT_EQ(part.samples.size(), 30000u);
  EXPECT_TRUE(std::equal(part.samples.begin(), part.samples.end(), whole.samples.begin() + 50000));
  EXPECT_EQ(part.total_samples, whole.samples.size());
  EXPECT_EQ(part.first_sample, 50000u);
  EXPECT_EQ(part.fs_hz, whole.fs_hz);
  EXPECT_EQ(part.rpm, whole.rpm);
  o.first_sample = whole.samples.size() - 10;  // cut to the end
  ASSERT_TRUE(ReadRecording(RecordPath("130"), o, &part, &error)) << error;
  EXPECT_EQ(part.samples.size(), 10u);
  EXPECT_EQ(part.samples.back(), whole.samples.back());
  o.first_sample = whole.samples.size();
  EXPECT_FALSE(ReadRecording(RecordPath("130"), o, &part, &error));
  EXPECT_NE(error.find("is beyond its end"), std::string::npos) << error;
  ReadOptions t;
  t.max_duration_s = 2.5;
  ASSERT_TRUE(ReadRecording(RecordPath("130"), t, &timed, &error)) << error;
  EXPECT_EQ(timed.samples.size(), 30000u);  // 2.5 s at 12 kHz
  EXPECT_EQ(timed.samples[29999], whole.samples[29999]);
}

TEST_F(RecordingTest, RpmFromX130Rpm) {
  REQUIRE_CWRU_FILE(RecordPath("130"));
  Recording rec;
  std::string error;
  ASSERT_TRUE(ReadRecording(RecordPath("130"), Options(), &rec, &error)) << error;
  EXPECT_EQ(rec.rpm, 1796);  // the catalogue's row agrees, but the file is the source
  EXPECT_EQ(rec.rpm_source, "file");
}

TEST_F(RecordingTest, RecordNumberComesFromVariableNamesNotFileName) {
  REQUIRE_CWRU_FILE(RecordPath("130"));
  const std::string copy = Path("999.mat");
  fs::copy_file(RecordPath("130"), copy);
  Recording rec;
  std::string error;
  ASSERT_TRUE(ReadRecording(copy, Options(), &rec, &error)) << error;
  EXPECT_EQ(rec.record, "130");
  EXPECT_EQ(rec.fs_hz, 12000);
  EXPECT_EQ(rec.rpm, 1796);
  EXPECT_EQ(rec.source, copy);
  EXPECT_EQ(rec.sha256, "35a095307d0971477049b343a1b5981dde465a58fb7f233ad89b035068c1717d");
}

TEST_F(RecordingTest, FlagsOverrideCatalogueAndFile) {
  REQUIRE_CWRU_FILE(RecordPath("130"));
  ReadOptions options = Options();
  options.fs_hz = 48000;
  options.rpm = 1800;
  Recording rec;
  std::string error;
  ASSERT_TRUE(ReadRecording(RecordPath("130"), options, &rec, &error)) << error;
  EXPECT_EQ(rec.fs_hz, 48000);
  EXPECT_EQ(rec.rate_source, "flag");
  EXPECT_EQ(rec.rpm, 1800);
  EXPECT_EQ(rec.rpm_source, "flag");
  options.fs_hz = -1;
  EXPECT_THAT(ReadError(RecordPath("130"), options), HasSubstr("option fs_hz=-1 must be a positive"));
  options.fs_hz = 0;
  options.rpm = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(ReadError(RecordPath("130"), options), HasSubstr("option rpm=nan must be a positive"));
}

TEST_F(RecordingTest, ChannelsBySuffix) {
  REQUIRE_CWRU_FILE(RecordPath("130"));
  Recording de, fe, ba;
  std::string error;
  ReadOptions options = Options();
  ASSERT_TRUE(ReadRecording(RecordPath("130"), options, &de, &error)) << error;
  options.channel = "FE";
  ASSERT_TRUE(ReadRecording(RecordPath("130"), options, &fe, &error)) << error;
  options.channel = "ba";  // case-insensitive
  ASSERT_TRUE(ReadRecording(RecordPath("130"), options, &ba, &error)) << error;
  EXPECT_EQ(fe.channel, "FE");
  EXPECT_EQ(fe.variable, "X130_FE_time");
  EXPECT_EQ(ba.channel, "BA");
  EXPECT_EQ(ba.variable, "X130_BA_time");
  EXPECT_EQ(fe.samples.size(), de.samples.size());
  EXPECT_EQ(ba.samples.size(), de.samples.size());
  EXPECT_NE(fe.samples, de.samples);
  EXPECT_NE(ba.samples, fe.samples);
  options.channel = "XY";
  EXPECT_THAT(ReadError(RecordPath("130"), options),
              HasSubstr("unknown channel 'XY'; the CWRU layout has DE (drive end), FE (fan end) "
                        "and BA (base)"));
}

// ----- the errors -----

TEST_F(RecordingTest, NoSuchChannelListsTheChannelsThatExist) {
  REQUIRE_CWRU_FILE(RecordPath("97"));
  ReadOptions options = Options();
  options.channel = "BA";
  const std::string error = ReadError(RecordPath("97"), options);
  EXPECT_THAT(error, HasSubstr("no channel BA (no variable 'X097_BA_time'); record 97 has the "
                               "channels DE (X097_DE_time), FE (X097_FE_time)"));
}

TEST_F(RecordingTest, NotAMatFile) {
  WriteText("text.mat", "time_s,accel_g\n0,1\n");
  EXPECT_THAT(ReadError(Path("text.mat"), Options()), HasSubstr("not a MATLAB MAT file"));
  EXPECT_THAT(ReadError(Path("missing.mat"), Options()), HasSubstr("No such file"));
}

TEST_F(RecordingTest, TruncatedMatFile) {
  REQUIRE_CWRU_FILE(RecordPath("130"));
  const std::string copy = Path("130.mat");
  fs::copy_file(RecordPath("130"), copy);
  fs::resize_file(copy, fs::file_size(copy) - 1000);
  EXPECT_THAT(ReadError(copy, Options()), HasSubstr("truncated"));
  fs::resize_file(copy, 100000);
  EXPECT_THAT(ReadError(copy, Options()), HasSubstr("the file is truncated"));
}

TEST_F(RecordingTest, NanSamplesAreCountedAndLocated) {
  std::vector<double> samples(1000, 0.25);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  samples[17] = samples[18] = samples[900] = nan;
  ASSERT_TRUE(WriteMatFile(Path("nan.mat"), {{"X130_DE_time", samples, false}}, nullptr));
  const std::string error = ReadError(Path("nan.mat"), Options());
  EXPECT_THAT(error, HasSubstr("variable 'X130_DE_time' has 3 non-finite samples of 1000 (3 NaN, 0 "
                               "infinite); the first at sample index 17 (0-based)"));
  // Infinities count too.
  samples[17] = samples[18] = samples[900] = 0.0;
  samples[5] = std::numeric_limits<double>::infinity();
  samples[6] = -std::numeric_limits<double>::infinity();
  samples[7] = nan;
  ASSERT_TRUE(WriteMatFile(Path("inf.mat"), {{"X130_DE_time", samples, false}}, nullptr));
  EXPECT_THAT(ReadError(Path("inf.mat"), Options()),
              HasSubstr("has 3 non-finite samples of 1000 (1 NaN, 2 infinite); the first at "
                        "sample index 5"));
  // Kept when asked for.
  ReadOptions options = Options();
  options.allow_non_finite = true;
  Recording rec;
  std::string message;
  ASSERT_TRUE(ReadRecording(Path("inf.mat"), options, &rec, &message)) << message;
  EXPECT_TRUE(std::isinf(rec.samples[5]));
  EXPECT_TRUE(std::isnan(rec.samples[7]));
}

TEST_F(RecordingTest, EmptyChannel) {
  // WriteMatFile refuses empty vectors, so write a 0x1 double with matio directly.
  mat_t* mat = Mat_CreateVer(Path("empty.mat").c_str(), nullptr, MAT_FT_MAT5);
  ASSERT_NE(mat, nullptr);
  size_t dims[2] = {0, 1};
  matvar_t* var = Mat_VarCreate("X130_DE_time", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, nullptr, 0);
  ASSERT_NE(var, nullptr);
  ASSERT_EQ(Mat_VarWrite(mat, var, MAT_COMPRESSION_NONE), 0);
  Mat_VarFree(var);
  Mat_Close(mat);
  EXPECT_THAT(ReadError(Path("empty.mat"), Options()), HasSubstr("empty"));

  WriteText("empty.csv", "");
  EXPECT_THAT(ReadError(Path("empty.csv"), Options()), HasSubstr("the file is empty"));
  WriteText("header_only.csv", "time_s,accel_g\n");
  EXPECT_THAT(ReadError(Path("header_only.csv"), Options()), HasSubstr("no data rows"));
}

TEST_F(RecordingTest, NoCwruVariables) {
  ASSERT_TRUE(WriteMatFile(Path("other.mat"), {{"signal", {1, 2, 3}, false}}, nullptr));
  EXPECT_THAT(ReadError(Path("other.mat"), Options()),
              HasSubstr("no variable of the CWRU layout (X<record>_DE_time, _FE_time or "
                        "_BA_time); its variables: signal"));
}

TEST_F(RecordingTest, RateMissingForARecordNotInTheCatalogue) {
  ASSERT_TRUE(
      WriteCwruStyleMat(Path("4242.mat"), "4242", std::vector<double>(100, 0.1), 1750, nullptr));
  const std::string error = ReadError(Path("4242.mat"), Options());
  EXPECT_THAT(error, HasSubstr("sampling rate unknown: record '4242' (from variable "
                               "'X4242_DE_time') is not in the CWRU catalogue"));
  EXPECT_THAT(error, HasSubstr("pass option fs_hz=RATE or write '" + Path("4242.mat.yaml") +
                               "' with 'fs_hz: RATE'"));
  // A sidecar under the other name is pointed out.
  WriteText("4242.yaml", "fs_hz: 12000\n");
  EXPECT_THAT(ReadError(Path("4242.mat"), Options()),
              HasSubstr("found '" + Path("4242.yaml") + "', but a sidecar must be named '" +
                        Path("4242.mat.yaml") + "'"));
}

TEST_F(RecordingTest, SimulateStyleMatNeedsTheRate) {
  std::vector<double> g(1200);
  for (size_t i = 0; i < g.size(); ++i) g[i] = std::sin(0.01 * i);
  ASSERT_TRUE(WriteCwruStyleMat(Path("sim.mat"), "sim", g, 1772, nullptr));
  EXPECT_THAT(ReadError(Path("sim.mat"), Options()),
              HasSubstr("record 'sim' (from variable 'Xsim_DE_time') is not in the CWRU "
                        "catalogue"));
  ReadOptions options = Options();
  options.fs_hz = 12000;
  Recording rec;
  std::string error;
  ASSERT_TRUE(ReadRecording(Path("sim.mat"), options, &rec, &error)) << error;
  EXPECT_EQ(rec.record, "sim");
  EXPECT_EQ(rec.fs_hz, 12000);
  EXPECT_EQ(rec.rate_source, "flag");
  EXPECT_EQ(rec.rpm, 1772);
  EXPECT_EQ(rec.rpm_source, "file");
  EXPECT_EQ(rec.unit, SignalUnit::kG);
  EXPECT_EQ(rec.samples, g);
  EXPECT_DOUBLE_EQ(rec.duration_s(), 0.1);
  const std::vector<double> si = rec.InMetersPerSecondSquared();
  EXPECT_DOUBLE_EQ(si[100], g[100] * 9.80665);

  // Or from the sidecar sim.mat.yaml.
  WriteText("sim.mat.yaml", "fs_hz: 48000\nrpm: 1750\n");
  ASSERT_TRUE(ReadRecording(Path("sim.mat"), Options(), &rec, &error)) << error;
  EXPECT_EQ(rec.fs_hz, 48000);
  EXPECT_EQ(rec.rate_source, "sidecar");
  EXPECT_EQ(rec.rpm, 1750);
  EXPECT_EQ(rec.rpm_source, "sidecar");
  // A .mat sidecar cannot choose a CSV column.
  WriteText("sim.mat.yaml", "fs_hz: 48000\ncolumn: accel_g\n");
  EXPECT_THAT(ReadError(Path("sim.mat"), Options()),
              HasSubstr("key 'column' applies to CSV sidecars only"));
}

TEST_F(RecordingTest, SimulateStyleMatWithItsRateIsSelfDescribing) {
  std::vector<double> g(4800);
  for (size_t i = 0; i < g.size(); ++i) g[i] = 0.25 * std::sin(0.003 * i * i);
  ASSERT_TRUE(WriteCwruStyleMat(Path("sim.mat"), "sim", g, {}, 1772, 48000.0, nullptr));
  Recording rec;
  std::string error;
  ASSERT_TRUE(ReadRecording(Path("sim.mat"), Options(), &rec, &error)) << error;
  EXPECT_EQ(rec.fs_hz, 48000);
  EXPECT_EQ(rec.rate_source, "file");
  EXPECT_EQ(rec.rpm, 1772);
  EXPECT_EQ(rec.samples, g);  // exactly: doubles round-trip bit for bit
  // The flag still wins.
  ReadOptions options = Options();
  options.fs_hz = 12000;
  ASSERT_TRUE(ReadRecording(Path("sim.mat"), options, &rec, &error)) << error;
  EXPECT_EQ(rec.fs_hz, 12000);
  EXPECT_EQ(rec.rate_source, "flag");
  // A rate variable that is not a rate is refused with its name.
  ASSERT_TRUE(WriteMatFile(Path("bad_rate.mat"),
                           {{"Xsim_DE_time", {1, 2, 3}, false},
                            {"XsimRPM", {1772}, true},
                            {"Xsim_fs_hz", {-5}, true}},
                           nullptr));
  EXPECT_THAT(ReadError(Path("bad_rate.mat"), Options()),
              HasSubstr("variable 'Xsim_fs_hz' = -5 is not a valid sampling rate"));
  EXPECT_FALSE(WriteCwruStyleMat(Path("x.mat"), "sim", g, {}, 1772, -1.0, &error));
  EXPECT_THAT(error, HasSubstr("fs_hz"));
}

TEST_F(RecordingTest, FileWithSeveralRecordsNeedsAChoice) {
  ASSERT_TRUE(WriteMatFile(Path("two.mat"),
                           {{"X098_DE_time", {1, 2, 3}, false},
                            {"X099_DE_time", {4, 5, 6, 7}, false},
                            {"X099RPM", {1750}, true}},
                           nullptr));
  EXPECT_THAT(ReadError(Path("two.mat"), Options()),
              HasSubstr("it holds the variables of several records (98, 99); choose one with "
                        "option record"));
  ReadOptions options = Options();
  options.record = "099";
  Recording rec;
  std::string error;
  ASSERT_TRUE(ReadRecording(Path("two.mat"), options, &rec, &error)) << error;
  EXPECT_EQ(rec.record, "99");
  EXPECT_EQ(rec.samples.size(), 4u);
  EXPECT_EQ(rec.fs_hz, 48000);  // catalogue (recalled row)
  EXPECT_EQ(rec.rpm, 1750);     // X099RPM
  options.record = "98";
  ASSERT_TRUE(ReadRecording(Path("two.mat"), options, &rec, &error)) << error;
  EXPECT_EQ(rec.samples.size(), 3u);
  EXPECT_EQ(rec.rpm, 1772);  // no X098RPM: the catalogue's nominal speed
  EXPECT_EQ(rec.rpm_source, "catalogue");
  options.record = "97";
  EXPECT_THAT(ReadError(Path("two.mat"), options),
              HasSubstr("it holds no variables of record '97'; it holds record(s) 98, 99"));
}

TEST_F(RecordingTest, UnsupportedExtension) {
  WriteText("signal.txt", "1\n2\n");
  EXPECT_THAT(ReadError(Path("signal.txt"), Options()),
              HasSubstr("unsupported file type '.txt'; a recording is a .mat (CWRU layout) or "
                        ".csv file"));
}

// ----- CSV -----

TEST_F(RecordingTest, CsvWithHeaderAndSidecar) {
  CsvTable table;
  table.header = {"time_s", "accel_m_s2"};
  std::vector<double> t(600), a(600);
  for (size_t i = 0; i < t.size(); ++i) {
    t[i] = static_cast<double>(i) / 12000.0;
    a[i] = std::cos(0.3 * i);
  }
  table.columns = {t, a};
  ASSERT_TRUE(WriteCsv(Path("rec.csv"), table, nullptr));
  WriteText("rec.csv.yaml", "fs_hz: 12000\nrpm: 1772\nchannel: DE\n");
  Recording rec;
  std::string error;
  ASSERT_TRUE(ReadRecording(Path("rec.csv"), Options(), &rec, &error)) << error;
  EXPECT_EQ(rec.samples, a);
  EXPECT_EQ(rec.fs_hz, 12000);
  EXPECT_EQ(rec.rate_source, "sidecar");
  EXPECT_EQ(rec.rpm, 1772);
  EXPECT_EQ(rec.rpm_source, "sidecar");
  EXPECT_EQ(rec.unit, SignalUnit::kMetersPerSecondSquared);
  EXPECT_EQ(rec.unit_source, "header");
  EXPECT_EQ(rec.InMetersPerSecondSquared(), a);
  EXPECT_EQ(rec.channel, "DE");
  EXPECT_EQ(rec.variable, "accel_m_s2");
  EXPECT_EQ(rec.record, "rec");
  std::string sha;
  ASSERT_TRUE(Sha256File(Path("rec.csv"), &sha, nullptr));
  EXPECT_EQ(rec.sha256, sha);

  // Without the sidecar the rate comes from the time column; the speed is unknown.
  fs::remove(Path("rec.csv.yaml"));
  ASSERT_TRUE(ReadRecording(Path("rec.csv"), Options(), &rec, &error)) << error;
  EXPECT_NEAR(rec.fs_hz, 12000, 1e-6);
  EXPECT_EQ(rec.rate_source, "time column");
  EXPECT_EQ(rec.rpm, 0);
  EXPECT_EQ(rec.rpm_source, "unknown");
  EXPECT_EQ(rec.channel, "accel_m_s2");

  // A sidecar that contradicts the time column, or the header's unit, is an error.
  WriteText("rec.csv.yaml", "fs_hz: 48000\n");
  EXPECT_THAT(ReadError(Path("rec.csv"), Options()),
              HasSubstr("says fs_hz: 48000 but the time column 'time_s' (column 1) gives 12000"));
  WriteText("rec.csv.yaml", "unit: g\n");
  EXPECT_THAT(ReadError(Path("rec.csv"), Options()),
              HasSubstr("says unit: g but the column name 'accel_m_s2' says m/s^2"));
  // Unknown keys are errors with a did-you-mean; values are range-checked, at their line.
  WriteText("rec.csv.yaml", "fs: 12000\n");
  EXPECT_THAT(ReadError(Path("rec.csv"), Options()),
              HasSubstr(Path("rec.csv.yaml") + ":1:1: unknown key 'fs' (did you mean 'fs_hz'?)"));
  WriteText("rec.csv.yaml", "rpm: 1772\nfs_hz: -5\n");
  EXPECT_THAT(ReadError(Path("rec.csv"), Options()),
              HasSubstr(Path("rec.csv.yaml") + ":2:8: key 'fs_hz' = -5 is unphysical"));
  WriteText("rec.csv.yaml", "unit: m/s2\n");
  EXPECT_THAT(ReadError(Path("rec.csv"), Options()), HasSubstr("key 'unit'"));
  // The flag wins over everything.
  ReadOptions options = Options();
  options.fs_hz = 24000;
  WriteText("rec.csv.yaml", "fs_hz: 48000\n");
  ASSERT_TRUE(ReadRecording(Path("rec.csv"), options, &rec, &error)) << error;
  EXPECT_EQ(rec.fs_hz, 24000);
  EXPECT_EQ(rec.rate_source, "flag");
}

TEST_F(RecordingTest, CsvInGFromSimulateHeader) {
  WriteText("g.csv", "time_s,accel_g\n0,0.5\n0.001,-0.5\n0.002,0.25\n");
  Recording rec;
  std::string error;
  ASSERT_TRUE(ReadRecording(Path("g.csv"), Options(), &rec, &error)) << error;
  EXPECT_EQ(rec.unit, SignalUnit::kG);
  EXPECT_EQ(rec.unit_source, "header");
  EXPECT_NEAR(rec.fs_hz, 1000, 1e-9);
  EXPECT_DOUBLE_EQ(rec.InMetersPerSecondSquared()[0], 0.5 * 9.80665);
}

TEST_F(RecordingTest, CsvWithoutHeader) {
  WriteText("plain.csv", "0.1\n-0.2\n0.3\n0.4\n");
  const std::string error = ReadError(Path("plain.csv"), Options());
  EXPECT_THAT(error, HasSubstr("sampling rate unknown: the file has no time column (header "
                               "'time_s' or 't'); pass option fs_hz=RATE or write '" +
                               Path("plain.csv.yaml") + "' with 'fs_hz: RATE'"));
  ReadOptions options = Options();
  options.fs_hz = 12000;
  Recording rec;
  std::string message;
  ASSERT_TRUE(ReadRecording(Path("plain.csv"), options, &rec, &message)) << message;
  EXPECT_EQ(rec.samples, (std::vector<double>{0.1, -0.2, 0.3, 0.4}));
  EXPECT_EQ(rec.channel, "1");
  EXPECT_EQ(rec.unit, SignalUnit::kG);
  EXPECT_EQ(rec.unit_source, "assumed");
  // Two columns without a header: the first is the signal unless a column is named.
  WriteText("two.csv", "1 10\n2 20\n3 30\n");
  ASSERT_TRUE(ReadRecording(Path("two.csv"), options, &rec, &message)) << message;
  EXPECT_EQ(rec.samples, (std::vector<double>{1, 2, 3}));
  options.column = "2";
  ASSERT_TRUE(ReadRecording(Path("two.csv"), options, &rec, &message)) << message;
  EXPECT_EQ(rec.samples, (std::vector<double>{10, 20, 30}));
  EXPECT_EQ(rec.channel, "2");
  options.column = "3";
  EXPECT_THAT(
      ReadError(Path("two.csv"), options),
      HasSubstr("option column=3 is not a column number (1..2); the columns: column 1, column 2"));
  options.column = "accel";
  EXPECT_THAT(ReadError(Path("two.csv"), options),
              HasSubstr("no column 'accel' (option column); the columns: column 1, column 2 (the file "
                        "has no header line: give a column number)"));
}

TEST_F(RecordingTest, CsvColumnChoiceAndErrors) {
  WriteText("multi.csv", "t,de_g,fe_g\n0,1,10\n0.5,2,20\n1.0,3,30\n");
  ReadOptions options = Options();
  Recording rec;
  std::string error;
  ASSERT_TRUE(ReadRecording(Path("multi.csv"), options, &rec, &error)) << error;
  EXPECT_EQ(rec.variable, "de_g");  // first non-time column
  EXPECT_EQ(rec.fs_hz, 2);
  options.column = "fe_g";
  ASSERT_TRUE(ReadRecording(Path("multi.csv"), options, &rec, &error)) << error;
  EXPECT_EQ(rec.samples, (std::vector<double>{10, 20, 30}));
  options.column = "";
  WriteText("multi.csv.yaml", "column: fe_g\nchannel: FE\n");
  ASSERT_TRUE(ReadRecording(Path("multi.csv"), options, &rec, &error)) << error;
  EXPECT_EQ(rec.variable, "fe_g");
  EXPECT_EQ(rec.channel, "FE");
  options.column = "ba_g";
  EXPECT_THAT(ReadError(Path("multi.csv"), options),
              HasSubstr("no column 'ba_g' (option column); the columns: 't' (column 1), 'de_g' (column "
                        "2), 'fe_g' (column 3)"));
  WriteText("multi.csv.yaml", "channel: DR\n");
  options.column = "";
  EXPECT_THAT(ReadError(Path("multi.csv"), options), HasSubstr("did you mean 'DE'?"));

  WriteText("only_time.csv", "time_s\n0\n1\n");
  EXPECT_THAT(ReadError(Path("only_time.csv"), Options()),
              HasSubstr("no signal column: its only column 'time_s' (column 1) is a time axis"));
}

TEST_F(RecordingTest, CsvNonUniformTimeColumn) {
  WriteText("jitter.csv", "time_s,accel_g\n0,1\n0.001,2\n0.0025,3\n0.0035,4\n");
  const std::string error = ReadError(Path("jitter.csv"), Options());
  EXPECT_THAT(error, HasSubstr("the time column 'time_s' (column 1) is not uniform: the step from "
                               "row 2 to 3 (1-based data rows) is 0.0015 s"));
  EXPECT_THAT(error, HasSubstr("pass option fs_hz=RATE"));
  ReadOptions options = Options();
  options.fs_hz = 1000;
  Recording rec;
  std::string message;
  EXPECT_TRUE(ReadRecording(Path("jitter.csv"), options, &rec, &message)) << message;
}

TEST_F(RecordingTest, CsvNanSamplesAreCountedAndLocated) {
  WriteText("nan.csv", "# a comment\ntime_s,accel_g\n0,1\n0.001,nan\n0.002,inf\n0.003,2\n");
  EXPECT_THAT(ReadError(Path("nan.csv"), Options()),
              HasSubstr("'accel_g' (column 2) has 2 non-finite samples of 4 (1 NaN, 1 infinite); "
                        "the first at sample index 1 (0-based), line 4"));
}

// ----- scripts/fetch_cwru.sh, offline -----

int RunShell(const std::string& command, std::string* output) {
  std::FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return -1;
  char buffer[4096];
  output->clear();
  while (size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) output->append(buffer, n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST_F(RecordingTest, FetchScriptHelpIsHonest) {
  std::string output;
  ASSERT_EQ(RunShell("bash " + SourceDir() + "/scripts/fetch_cwru.sh --help", &output), 0)
      << output;
  EXPECT_THAT(output, HasSubstr("https://engineering.case.edu/sites/default/files/RECORD.mat"));
  EXPECT_THAT(output, HasSubstr("may change"));
  EXPECT_THAT(output, HasSubstr("cannot test downloads"));
  EXPECT_EQ(RunShell("bash " + SourceDir() + "/scripts/fetch_cwru.sh", &output), 2);
  EXPECT_EQ(RunShell("bash " + SourceDir() + "/scripts/fetch_cwru.sh 13x", &output), 2);
  EXPECT_THAT(output, HasSubstr("'13x' is not a CWRU record number"));
}

// Runs the script against a file:// mirror: a good copy is verified and kept, a damaged one is
// refused and nothing is left behind.
TEST_F(RecordingTest, FetchScriptChecksSha256AgainstTheCatalogue) {
  REQUIRE_CWRU_FILE(RecordPath("130"));
  std::string output;
  if (RunShell("command -v curl && command -v sha256sum", &output) != 0) {
    GTEST_SKIP() << "curl or sha256sum not installed";
  }
  fs::create_directories(Path("mirror"));
  fs::copy_file(RecordPath("130"), Path("mirror/130.mat"));
  fs::copy_file(RecordPath("130"), Path("mirror/131.mat"));  // wrong content for 131
  const std::string script = "BEARINGCAL_CWRU_URL_BASE=file://" + Path("mirror") + " bash " +
                             SourceDir() + "/scripts/fetch_cwru.sh";
  ASSERT_EQ(RunShell(script + " 130 --dir " + Path("out"), &output), 0) << output;
  EXPECT_THAT(output, HasSubstr("SHA-256 verified"));
  std::string sha;
  ASSERT_TRUE(Sha256File(Path("out/130.mat"), &sha, nullptr));
  EXPECT_EQ(sha, "35a095307d0971477049b343a1b5981dde465a58fb7f233ad89b035068c1717d");
  EXPECT_EQ(RunShell(script + " 130 --dir " + Path("out"), &output), 0) << output;
  EXPECT_THAT(output, HasSubstr("already present, SHA-256 verified"));

  EXPECT_EQ(RunShell(script + " 131 --dir " + Path("out"), &output), 1) << output;
  EXPECT_THAT(output, HasSubstr("REFUSED"));
  EXPECT_FALSE(fs::exists(Path("out/131.mat")));
  size_t files = 0;
  for (const auto& entry : fs::directory_iterator(Path("out"))) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 1u);  // no partial download left

  EXPECT_EQ(RunShell(script + " 4242 --dir " + Path("out"), &output), 1) << output;
  EXPECT_THAT(output, HasSubstr("download failed"));
}

}  // namespace
}  // namespace bearingcal
