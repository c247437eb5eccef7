// Bounded memory (issue 13): `simulate`'s signal streamed to its file (workflows/
// simulation_output.h over data/'s CsvStreamWriter and CwruMatStreamWriter) is the in-memory
// path's file to the byte, and a failing run leaves nothing; a CSV record read in blocks
// (CsvBlockReader under ReadRecording) gives the whole reading's diagnosis and its NaN message.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "data/csv_io.h"
#include "data/mat_io.h"
#include "data/recording.h"
#include "model/bearing.h"
#include "model/simulator.h"
#include "workflows/diagnosis.h"
#include "workflows/run_config.h"
#include "workflows/simulation_output.h"

namespace bearingcal {
namespace {

namespace fs = std::filesystem;

std::string DataDir() {
  const char* env = std::getenv("BEARINGCAL_DATA_DIR");
  return env != nullptr && *env != '\0' ? env : BEARINGCAL_DEFAULT_DATA_DIR;
}

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> Listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

class StreamOutputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = "/tmp/bearingcal_stream_output_test.XXXXXX";
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    std::string error;
    ASSERT_TRUE(LoadRunConfig(std::string(BEARINGCAL_SOURCE_DIR) +
                                  "/configs/runs/cwru_48k_outer_007.yaml",
                              &run_, &error))
        << error;
    // 144000 samples: two whole sink blocks of 65536 and a partial one.
    run_.simulation.duration_s = 3.0;
  }
  void TearDown() override { fs::remove_all(dir_); }

  // The in-memory path as `simulate` had it: Simulate, then the whole table or vector written.
  void WriteInMemory(const RunConfig& run, const fs::path& path, double* rms, double* peak) {
    SimulationResult<double> result;
    std::string error;
    ASSERT_TRUE(Simulate(run.setup, run.params, run.simulation, &result, &error)) << error;
    const size_t n = result.acceleration.size();
    const double scale = run.output_in_g ? 1.0 / kStandardGravity : 1.0;
    std::vector<double> signal(n), time(n), in_g(n);
    double sum_sq = 0.0;
    *peak = 0.0;
    for (size_t i = 0; i < n; ++i) {
      signal[i] = result.acceleration[i] * scale;
      time[i] = static_cast<double>(i) / result.output_fs_hz;
      in_g[i] = result.acceleration[i] / kStandardGravity;
      sum_sq += signal[i] * signal[i];
      *peak = std::max(*peak, std::fabs(signal[i]));
    }
    *rms = std::sqrt(sum_sq / n);
    if (path.extension() == ".csv") {
      CsvTable table;
      table.header = {"time_s", run.output_in_g ? "accel_g" : "accel_m_s2"};
      table.columns = {time, signal};
      ASSERT_TRUE(WriteCsv(path.string(), table, &error)) << error;
    } else {
      ASSERT_TRUE(WriteCwruStyleMat(path.string(), "sim", in_g, {}, run.setup.shaft_rpm,
                                    result.output_fs_hz, &error))
          << error;
    }
  }

  SimulationOutput Stream(const RunConfig& run, const fs::path& path) {
    SimulationOutputOptions options;
    options.path = path.string();
    SimulationOutput out;
    SimulationOutputFailure failure = SimulationOutputFailure::kModel;
    std::string error;
    EXPECT_TRUE(SimulateToFile(run, options, &out, &failure, &error)) << error;
    EXPECT_EQ(failure, SimulationOutputFailure::kNone);
    return out;
  }

  fs::path dir_;
  RunConfig run_;
};

TEST_F(StreamOutputTest, StreamedCsvIsTheInMemoryCsvByteForByte) {
  for (const bool in_g : {false, true}) {
    RunConfig run = run_;
    run.output_in_g = in_g;
    if (in_g) run.simulation.duration_s = 0.5;
    double rms = 0.0, peak = 0.0;
    WriteInMemory(run, dir_ / "memory.csv", &rms, &peak);
    const SimulationOutput out = Stream(run, dir_ / "stream.csv");
    const std::string a = ReadBytes(dir_ / "memory.csv"), b = ReadBytes(dir_ / "stream.csv");
    ASSERT_GT(a.size(), 1000u);
    EXPECT_TRUE(a == b) << "in_g " << in_g << ": " << a.size() << " against " << b.size()
                        << " bytes";
    EXPECT_EQ(out.samples, static_cast<size_t>(std::llround(run.simulation.duration_s * 48000)));
    EXPECT_EQ(out.rms, rms);  // taken on the fly, in the same order
    EXPECT_EQ(out.peak, peak);
    EXPECT_TRUE(out.result.acceleration.empty());
    // And it reads back as a recording: the rate from the time column, the unit from the header.
    Recording rec;
    std::string error;
    ASSERT_TRUE(ReadRecording((dir_ / "stream.csv").string(), ReadOptions(), &rec, &error))
        << error;
    EXPECT_EQ(rec.samples.size(), out.samples);
    EXPECT_NEAR(rec.fs_hz, 48000.0, 1e-6);
    EXPECT_EQ(rec.unit, in_g ? SignalUnit::kG : SignalUnit::kMetersPerSecondSquared);
    EXPECT_EQ(Listing(dir_), (std::vector<std::string>{"memory.csv", "stream.csv"}));
    fs::remove(dir_ / "memory.csv");
    fs::remove(dir_ / "stream.csv");
  }
}

TEST_F(StreamOutputTest, StreamedMatIsTheInMemoryMatByteForByte) {
  double rms = 0.0, peak = 0.0;
  WriteInMemory(run_, dir_ / "memory.mat", &rms, &peak);
  const SimulationOutput out = Stream(run_, dir_ / "stream.mat");
  const std::string a = ReadBytes(dir_ / "memory.mat"), b = ReadBytes(dir_ / "stream.mat");
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 144000u * 8);
  // The header's text ends in matio's date ("... on Thu Dec 17 22:06:26 2026"): equal to it.
  const size_t on = a.find(" on ");
  ASSERT_NE(on, std::string::npos);
  ASSERT_LT(on, 116u);
  EXPECT_EQ(a.substr(0, on), b.substr(0, on));
  EXPECT_EQ(a.substr(116), b.substr(116)) << "the variables differ";
  EXPECT_EQ(out.rms, rms);
  EXPECT_EQ(out.peak, peak);
  // And the readers take it: the samples in g, the speed and the rate from the file.
  Recording rec;
  std::string error;
  ASSERT_TRUE(ReadRecording((dir_ / "stream.mat").string(), ReadOptions(), &rec, &error)) << error;
  EXPECT_EQ(rec.samples.size(), 144000u);
  EXPECT_EQ(rec.fs_hz, 48000.0);
  EXPECT_EQ(rec.rate_source, "file");
  EXPECT_EQ(rec.rpm, run_.setup.shaft_rpm);
  std::vector<double> memory;
  ASSERT_TRUE(ReadMatVector((dir_ / "memory.mat").string(), "Xsim_DE_time", &memory, &error));
  EXPECT_EQ(rec.samples, memory);
}

TEST_F(StreamOutputTest, AMatWriterGivenOtherThanTheStatedCountLeavesNothing) {
  const std::string path = (dir_ / "w.mat").string();
  const std::vector<double> x(10, 0.5);
  std::string error;
  {
    CwruMatStreamWriter w;
    ASSERT_TRUE(w.Open(path, "sim", 11, 1772.0, 12000.0, &error)) << error;
    EXPECT_EQ(Listing(dir_).size(), 1u) << "the temporary file, while it is written";
    ASSERT_TRUE(w.Append(x.data(), x.size(), &error)) << error;
    EXPECT_FALSE(w.Commit(&error));
    EXPECT_NE(error.find("10 of the 11 samples"), std::string::npos) << error;
  }
  EXPECT_TRUE(Listing(dir_).empty());
  {
    CwruMatStreamWriter w;
    ASSERT_TRUE(w.Open(path, "sim", 9, 1772.0, 12000.0, &error)) << error;
    EXPECT_FALSE(w.Append(x.data(), x.size(), &error));
    EXPECT_NE(error.find("more than the 9 samples"), std::string::npos) << error;
    EXPECT_TRUE(Listing(dir_).empty()) << "removed at the failure, not only at destruction";
  }
  {
    CwruMatStreamWriter w;  // destroyed before Commit
    ASSERT_TRUE(w.Open(path, "sim", 10, 1772.0, 12000.0, &error)) << error;
    ASSERT_TRUE(w.Append(x.data(), x.size(), &error)) << error;
  }
  EXPECT_TRUE(Listing(dir_).empty());
}

TEST_F(StreamOutputTest, AFailingRunLeavesNoFileAndNoTemporaryFile) {
  // A shaft force that pushes the rings apart by more than a ball radius: the model diverges
  // after the temporary file was made (tests/simulator_test.cc, DivergenceIsAFailureNotNan).
  RunConfig diverging = run_;
  diverging.setup.load_mode = LoadMode::kShaftForce;
  diverging.params.radial_load_n = 5e7;
  for (const char* name : {"o.csv", "o.mat"}) {
    // An older file at the path stays as it was.
    std::ofstream(dir_ / name) << "old";
    SimulationOutputOptions options;
    options.path = (dir_ / name).string();
    SimulationOutput out;
    SimulationOutputFailure failure = SimulationOutputFailure::kNone;
    std::string error;
    EXPECT_FALSE(SimulateToFile(diverging, options, &out, &failure, &error)) << name;
    EXPECT_EQ(failure, SimulationOutputFailure::kModel) << name;
    EXPECT_NE(error.find("diverged"), std::string::npos) << error;
    EXPECT_EQ(Listing(dir_), std::vector<std::string>{name}) << "no temporary file left";
    EXPECT_EQ(ReadBytes(dir_ / name), "old");
    fs::remove(dir_ / name);
  }
  // An output that cannot be written: a write failure, before the run, and nothing made.
  for (const char* name : {"nodir/o.csv", "nodir/o.mat"}) {
    SimulationOutputOptions options;
    options.path = (dir_ / name).string();
    SimulationOutput out;
    SimulationOutputFailure failure = SimulationOutputFailure::kNone;
    std::string error;
    EXPECT_FALSE(SimulateToFile(run_, options, &out, &failure, &error)) << name;
    EXPECT_EQ(failure, SimulationOutputFailure::kWrite) << name;
    EXPECT_NE(error.find("nodir/o."), std::string::npos) << error;
    EXPECT_TRUE(Listing(dir_).empty());
  }
}

// ---------------------------------------------------------------------------------------------
// CSV records in blocks.

class CsvBlocksTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = "/tmp/bearingcal_csv_blocks_test.XXXXXX";
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    std::string error;
    ASSERT_TRUE(ReadRecording(DataDir() + "/130.mat", ReadOptions(), &mat_, &error)) << error;
  }
  void TearDown() override { fs::remove_all(dir_); }

  // 130's drive end as CSV (time_s, drive_end_g), with a comment and a blank line here and there
  // and a NaN at data row `nan_row` if it is not npos.
  std::string WriteCsvRecord(const std::string& name, size_t nan_row = std::string::npos) {
    const fs::path path = dir_ / name;
    std::ofstream out(path);
    out.precision(17);
    out << "time_s,drive_end_g\n";
    for (size_t i = 0; i < mat_.samples.size(); ++i) {
      if (i % 30011 == 7) out << "# a comment\n\n";
      out << static_cast<double>(i) / mat_.fs_hz << ",";
      if (i == nan_row) {
        out << "nan\n";
      } else {
        out << mat_.samples[i] << "\n";
      }
    }
    std::ofstream(path.string() + ".yaml") << "rpm: 1796\n";
    return path.string();
  }

  fs::path dir_;
  Recording mat_;
};

TEST_F(CsvBlocksTest, BlockReadingGivesTheWholeReadingsDiagnosis) {
  const std::string path = WriteCsvRecord("rec.csv");
  DiagnoseOptions options;
  options.block_samples = 40000;  // 3 blocks, their starts across the readers' 65536-row marks
  std::string error;

  // Whole: the record read at once, its blocks cut from memory.
  Recording whole;
  ASSERT_TRUE(ReadRecording(path, ReadOptions(), &whole, &error)) << error;
  ASSERT_EQ(whole.samples, mat_.samples);
  const std::vector<double> all = whole.samples;
  whole.samples.resize(options.block_samples);
  const BlockReader from_memory = [&](int k, std::vector<double>* x, std::string*) {
    x->assign(all.begin() + k * options.block_samples,
              all.begin() + (k + 1) * options.block_samples);
    return true;
  };
  DiagnoseResult expected;
  ASSERT_TRUE(DiagnoseRecordingInBlocks(whole, 3, from_memory, Skf6205(), options, &expected,
                                        &error))
      << error;

  // In blocks, as `diagnose` reads them: a part of the file at a time.
  ReadOptions ro;
  ro.max_samples = options.block_samples;
  Recording first;
  ASSERT_TRUE(ReadRecording(path, ro, &first, &error)) << error;
  EXPECT_EQ(first.samples.size(), options.block_samples);
  EXPECT_EQ(first.total_samples, all.size());
  EXPECT_EQ(first.sha256, whole.sha256);
  const BlockReader from_file = [&](int k, std::vector<double>* x, std::string* why) {
    ReadOptions part = ro;
    part.first_sample = static_cast<size_t>(k) * options.block_samples;
    part.hash = false;
    Recording block;
    if (!ReadRecording(path, part, &block, why)) return false;
    *x = std::move(block.samples);
    return true;
  };
  DiagnoseResult got;
  ASSERT_TRUE(DiagnoseRecordingInBlocks(first, 3, from_file, Skf6205(), options, &got, &error))
      << error;
  EXPECT_EQ(got.ses.amplitude, expected.ses.amplitude);  // bit for bit
  EXPECT_EQ(got.diagnosis.fault, expected.diagnosis.fault);
  EXPECT_EQ(got.diagnosis.fault, "outer_race");
  EXPECT_EQ(got.band.lo_hz, expected.band.lo_hz);
  EXPECT_EQ(got.blocks, 3);

  // The library's own reading (RecordingReader, the CSV checked once) gives the same.
  DiagnoseResult loaded;
  ASSERT_TRUE(LoadAndDiagnoseRecording(path, ReadOptions(), Skf6205(), options, &loaded, &error))
      << error;
  EXPECT_EQ(loaded.ses.amplitude, expected.ses.amplitude);
  EXPECT_EQ(loaded.blocks, 3);
  EXPECT_EQ(loaded.sha256, whole.sha256);
  RecordingReader parts;
  Recording part0;
  ASSERT_TRUE(parts.Open(path, ro, &part0, &error)) << error;
  EXPECT_EQ(part0.samples, first.samples);
  EXPECT_EQ(part0.fs_hz, first.fs_hz);
  for (size_t start : {size_t{40000}, size_t{80000}, size_t{121990}}) {
    std::vector<double> x;
    ASSERT_TRUE(parts.ReadPart(start, &x, &error)) << error;
    const size_t n = std::min<size_t>(options.block_samples, all.size() - start);
    EXPECT_EQ(x, std::vector<double>(all.begin() + start, all.begin() + start + n)) << start;
  }
  std::vector<double> beyond;
  EXPECT_FALSE(parts.ReadPart(all.size(), &beyond, &error));
  EXPECT_NE(error.find("is beyond its end"), std::string::npos) << error;

  // Any part is the same samples as the whole column cut.
  CsvBlockReader reader;
  ASSERT_TRUE(reader.Open(path, &error)) << error;
  EXPECT_EQ(reader.num_rows(), all.size());
  for (const auto& [first_row, count] : std::vector<std::pair<size_t, size_t>>{
           {0, 1}, {65535, 2}, {65536, 10}, {70000, 51991}, {121990, 1}, {0, 121991}}) {
    std::vector<double> part;
    ASSERT_TRUE(reader.ReadColumn(1, first_row, count, &part, &error)) << error;
    EXPECT_EQ(part, std::vector<double>(all.begin() + first_row,
                                        all.begin() + first_row + count))
        << first_row << " + " << count;
  }
}

TEST_F(CsvBlocksTest, ANanInALaterBlockFailsTheFirstReadWithFileAndLine) {
  // Data row 100000 lies in the third block of 40000; its line: the header, the row's own
  // number + 1, and two lines per comment before it (rows 7, 30018, 60029, 90040).
  const std::string path = WriteCsvRecord("nan.csv", 100000);
  ReadOptions ro;
  ro.max_samples = 40000;
  Recording rec;
  std::string error;
  EXPECT_FALSE(ReadRecording(path, ro, &rec, &error));
  EXPECT_NE(error.find("nan.csv"), std::string::npos) << error;
  EXPECT_NE(error.find("'drive_end_g' (column 2) has 1 non-finite sample of 121991 (1 NaN, 0 "
                       "infinite); the first at sample index 100000 (0-based), line 100010"),
            std::string::npos)
      << error;
  // The same message as the whole file read at once gives.
  std::string whole_error;
  EXPECT_FALSE(ReadRecording(path, ReadOptions(), &rec, &whole_error));
  EXPECT_EQ(error, whole_error);
}

}  // namespace
}  // namespace bearingcal
