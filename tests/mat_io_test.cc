// Tests of data/mat_io: reading the real CWRU records, damaged and foreign files, and writing
// CWRU-style files that read back bit for bit.
#include "data/mat_io.h"

#include <gtest/gtest.h>
#include <matio.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace bearingcal {
namespace {

namespace fs = std::filesystem;

std::string DataDir() {
  const char* env = std::getenv("BEARINGCAL_DATA_DIR");
  if (env != nullptr && env[0] != '\0') return env;
#ifdef BEARINGCAL_DEFAULT_DATA_DIR
  return BEARINGCAL_DEFAULT_DATA_DIR;
#else
  return "../shared/data/cwru";
#endif
}

std::string RecordPath(const std::string& record) { return DataDir() + "/" + record + ".mat"; }

#define REQUIRE_CWRU_FILE(path)                                                          \
  do {                                                                                   \
    if (!fs::exists(path)) {                                                             \
      GTEST_SKIP() << "CWRU record " << (path) << " not found; set BEARINGCAL_DATA_DIR"; \
    }                                                                                    \
  } while (0)

std::vector<std::string> Names(const std::vector<MatVariableInfo>& vars) {
  std::vector<std::string> names;
  for (const MatVariableInfo& v : vars) names.push_back(v.name);
  return names;
}

bool SameBits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// A fresh directory under $TMPDIR (or /tmp), removed with everything in it after each test.
class MatIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp != nullptr && tmp[0] != '\0' ? tmp : "/tmp") +
                          "/bearingcal_mat_io_test.XXXXXX";
    ASSERT_NE(mkdtemp(pattern.data()), nullptr) << pattern;
    dir_ = pattern;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string Path(const std::string& name) const { return dir_ + "/" + name; }
  std::vector<std::string> DirEntries() const {
    std::vector<std::string> entries;
    for (const auto& entry : fs::directory_iterator(dir_)) {
      entries.push_back(entry.path().filename().string());
    }
    return entries;
  }
  // A writable copy of a CWRU record cut to `size` bytes.
  std::string TruncatedCopy(const std::string& record, uintmax_t size) {
    const std::string copy = Path(record + "_truncated.mat");
    fs::copy_file(RecordPath(record), copy, fs::copy_options::overwrite_existing);
    fs::permissions(copy, fs::perms::owner_read | fs::perms::owner_write);
    fs::resize_file(copy, size);
    return copy;
  }
  void WriteText(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
  }

  std::string dir_;
};

// ---------------------------------------------------------------------------------------------
// The real CWRU records.

TEST_F(MatIoTest, ListsTheVariablesOfRecord130) {
  const std::string path = RecordPath("130");
  REQUIRE_CWRU_FILE(path);
  std::vector<MatVariableInfo> vars;
  std::string error;
  ASSERT_TRUE(ListMatVariables(path, &vars, &error)) << error;
  EXPECT_EQ(Names(vars),
            (std::vector<std::string>{"X130_DE_time", "X130_FE_time", "X130_BA_time", "X130RPM"}));
  ASSERT_EQ(vars.size(), 4u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(vars[i].dims, (std::vector<size_t>{121991, 1})) << vars[i].name;
    EXPECT_EQ(vars[i].class_name, "double");
    EXPECT_TRUE(vars[i].is_numeric);
    EXPECT_FALSE(vars[i].is_complex);
  }
  EXPECT_EQ(vars[3].dims, (std::vector<size_t>{1, 1}));
  EXPECT_EQ(vars[3].class_name, "double");
  EXPECT_TRUE(vars[3].is_numeric);
}

TEST_F(MatIoTest, ReadsTheDriveEndChannelAndRpmOfRecord130) {
  const std::string path = RecordPath("130");
  REQUIRE_CWRU_FILE(path);
  std::vector<double> de;
  std::string error;
  ASSERT_TRUE(ReadMatVector(path, "X130_DE_time", &de, &error)) << error;
  ASSERT_EQ(de.size(), 121991u);  // records.tsv n_samples
  std::printf("X130_DE_time[0] = %.17g, [last] = %.17g\n", de.front(), de.back());
  // Cross-checked with an independent Python reader of the Level 5 format.
  EXPECT_NEAR(de.front(), 0.008527844311377245, 1e-12);
  EXPECT_NEAR(de.back(), -0.10274021956087824, 1e-12);

  std::vector<double> fe;
  ASSERT_TRUE(ReadMatVector(path, "X130_FE_time", &fe, &error)) << error;
  ASSERT_EQ(fe.size(), 121991u);
  EXPECT_NEAR(fe.front(), -0.40700545454545456, 1e-12);

  // X130RPM is stored as uint16 data in a double array; matio converts it.
  double rpm = 0.0;
  ASSERT_TRUE(ReadMatScalar(path, "X130RPM", &rpm, &error)) << error;
  EXPECT_EQ(rpm, 1796.0);
  std::vector<double> rpm_vector;
  ASSERT_TRUE(ReadMatVector(path, "X130RPM", &rpm_vector, &error)) << error;
  EXPECT_EQ(rpm_vector, std::vector<double>{1796.0});
}

// Every record listed in records.tsv has the variables, length and speed the table gives.
TEST_F(MatIoTest, EveryRecordMatchesRecordsTsv) {
  std::ifstream tsv(DataDir() + "/records.tsv");
  if (!tsv) GTEST_SKIP() << "records.tsv not found in " << DataDir();
  std::string line;
  std::getline(tsv, line);  // header
  int checked = 0;
  while (std::getline(tsv, line)) {
    std::vector<std::string> fields;
    std::stringstream ss(line);
    std::string field;
    while (std::getline(ss, field, '\t')) fields.push_back(field);
    ASSERT_GE(fields.size(), 10u) << line;
    const std::string& record = fields[0];
    const std::string path = DataDir() + "/" + fields[1];
    SCOPED_TRACE(path);
    std::vector<std::string> expected_names;
    std::stringstream names(fields[8]);
    while (std::getline(names, field, ';')) expected_names.push_back(field);
    std::vector<MatVariableInfo> vars;
    std::string error;
    ASSERT_TRUE(ListMatVariables(path, &vars, &error)) << error;
    EXPECT_EQ(Names(vars), expected_names);
    const std::string prefix = CwruVariablePrefix(record);
    std::vector<double> de;
    ASSERT_TRUE(ReadMatVector(path, prefix + kCwruDriveEndSuffix, &de, &error)) << error;
    EXPECT_EQ(de.size(), std::stoul(fields[9]));
    double rpm = 0.0;
    ASSERT_TRUE(ReadMatScalar(path, prefix + kCwruRpmSuffix, &rpm, &error)) << error;
    EXPECT_EQ(rpm, std::stod(fields[6]));
    ++checked;
  }
  EXPECT_GE(checked, 12);  // 14 since the fan-end records 294 and 295 joined; each is checked
}

TEST_F(MatIoTest, MissingVariableErrorListsTheExistingOnes) {
  const std::string path = RecordPath("130");
  REQUIRE_CWRU_FILE(path);
  std::vector<double> values = {42.0};
  std::string error;
  EXPECT_FALSE(ReadMatVector(path, "X131_DE_time", &values, &error));
  std::printf("%s\n", error.c_str());
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("'X131_DE_time'"), std::string::npos) << error;
  EXPECT_NE(error.find("no such variable"), std::string::npos) << error;
  for (const char* name : {"X130_DE_time", "X130_FE_time", "X130_BA_time", "X130RPM"}) {
    EXPECT_NE(error.find(name), std::string::npos) << error;
  }
  EXPECT_NE(error.find("121991x1 double"), std::string::npos) << error;
  EXPECT_EQ(values, std::vector<double>{42.0});  // untouched on failure
}

// ---------------------------------------------------------------------------------------------
// Damaged and foreign files.

TEST_F(MatIoTest, FileTruncatedTo60PercentIsRejected) {
  REQUIRE_CWRU_FILE(RecordPath("130"));
  const uintmax_t full = fs::file_size(RecordPath("130"));
  const std::string path = TruncatedCopy("130", full * 6 / 10);
  std::string error;
  std::vector<double> values;
  // X130_DE_time itself lies in the intact first 33 %; the file as a whole is still rejected.
  EXPECT_FALSE(ReadMatVector(path, "X130_DE_time", &values, &error));
  std::printf("%s\n", error.c_str());
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("X130_DE_time"), std::string::npos) << error;
  EXPECT_NE(error.find("truncated"), std::string::npos) << error;
  EXPECT_NE(error.find("'X130_FE_time'"), std::string::npos) << error;  // the cut variable
  EXPECT_TRUE(values.empty());

  double rpm = 0.0;
  EXPECT_FALSE(ReadMatScalar(path, "X130RPM", &rpm, &error));
  EXPECT_NE(error.find("truncated"), std::string::npos) << error;

  std::vector<MatVariableInfo> vars;
  EXPECT_FALSE(ListMatVariables(path, &vars, &error));
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("truncated"), std::string::npos) << error;
}

TEST_F(MatIoTest, FileTruncatedTo1KiBIsRejected) {
  REQUIRE_CWRU_FILE(RecordPath("130"));
  const std::string path = TruncatedCopy("130", 1024);
  std::string error;
  std::vector<double> values;
  EXPECT_FALSE(ReadMatVector(path, "X130_DE_time", &values, &error));
  std::printf("%s\n", error.c_str());
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("'X130_DE_time'"), std::string::npos) << error;
  EXPECT_NE(error.find("truncated"), std::string::npos) << error;
  EXPECT_NE(error.find("1024 bytes"), std::string::npos) << error;
  EXPECT_TRUE(values.empty());
}

TEST_F(MatIoTest, FileCutInsideTheHeaderOrATagIsRejected) {
  REQUIRE_CWRU_FILE(RecordPath("130"));
  std::string error;
  std::vector<double> values;
  const std::string in_header = TruncatedCopy("130", 100);
  EXPECT_FALSE(ReadMatVector(in_header, "X130_DE_time", &values, &error));
  EXPECT_NE(error.find(in_header), std::string::npos) << error;

  const std::string in_tag = TruncatedCopy("130", 128 + 5);
  EXPECT_FALSE(ReadMatVector(in_tag, "X130_DE_time", &values, &error));
  EXPECT_NE(error.find(in_tag), std::string::npos) << error;
  EXPECT_NE(error.find("truncated"), std::string::npos) << error;
}

TEST_F(MatIoTest, TruncatedThenZeroExtendedFileIsRejected) {
  // What a crashed copy onto a preallocated file leaves: the right size, zeros after 1 KiB.
  REQUIRE_CWRU_FILE(RecordPath("130"));
  const uintmax_t full = fs::file_size(RecordPath("130"));
  const std::string path = TruncatedCopy("130", 1024);
  fs::resize_file(path, full);
  std::string error;
  std::vector<double> values;
  EXPECT_FALSE(ReadMatVector(path, "X130_DE_time", &values, &error));
  std::printf("%s\n", error.c_str());
  EXPECT_NE(error.find(path), std::string::npos) << error;
}

// Found by fuzzing (tests/fuzz_regressions/fuzz_mat; inputs are kept there without the .mat extension, so that no .mat file is tracked): a dimensions tag claiming 4 GiB inside a
// small variable made matio allocate 8 GiB. The structure check refuses it first, as it refuses
// dimensions whose product no data could fill and a compressed variable that claims more than
// its compressed bytes can inflate to.
TEST_F(MatIoTest, DamagedLengthsInsideAVariableAreRefusedBeforeMatioAllocates) {
  std::vector<double> samples(512, 0.25);
  std::string error;
  ASSERT_TRUE(WriteCwruStyleMat(Path("ok.mat"), "130", samples, 1797.0, &error)) << error;
  const auto patched = [&](const std::string& name, size_t offset, uint32_t value) {
    std::string bytes;
    {
      std::ifstream in(Path("ok.mat"), std::ios::binary);
      bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    for (int k = 0; k < 4; ++k) bytes[offset + k] = static_cast<char>((value >> (8 * k)) & 0xFF);
    std::ofstream(Path(name), std::ios::binary) << bytes;
    return Path(name);
  };
  // Layout (little endian): tag at 128 (miMATRIX, n); flags tag 136, flags 144; dims tag 152
  // (miINT32 at 152, its byte count at 156), dims 160 and 164.
  std::vector<MatVariableInfo> vars;
  EXPECT_FALSE(ListMatVariables(patched("dimsbytes.mat", 156, 0xFFFFFD08u), &vars, &error));
  EXPECT_NE(error.find("its dimensions subelement is damaged (4294966536 bytes of type 5"),
            std::string::npos)
      << error;
  EXPECT_FALSE(ListMatVariables(patched("dims.mat", 160, 0x7FFFFFFFu), &vars, &error));
  EXPECT_NE(error.find("its dimensions claim 2147483647 elements, more than its"), std::string::npos)
      << error;
  EXPECT_FALSE(ListMatVariables(patched("flags.mat", 136, 9u), &vars, &error));
  EXPECT_NE(error.find("its array flags are damaged"), std::string::npos) << error;
  ASSERT_TRUE(ListMatVariables(Path("ok.mat"), &vars, &error)) << error;
  EXPECT_EQ(vars.size(), 2u);
}

// ---------------------------------------------------------------------------------------------
// The whole-structure check (docs/errors.md, "Resource limits").

std::string RegressionInput(const std::string& name) {
  const char* env = std::getenv("BEARINGCAL_SOURCE_DIR");
  const std::string root = env != nullptr && env[0] != '\0' ? env : BEARINGCAL_SOURCE_DIR;
  return root + "/tests/fuzz_regressions/fuzz_mat/" + name;
}

void Put32(std::string* out, uint32_t value, bool big_endian) {
  for (int k = 0; k < 4; ++k) {
    const int shift = big_endian ? 8 * (3 - k) : 8 * k;
    out->push_back(static_cast<char>((value >> shift) & 0xFF));
  }
}

// A Level 4 variable: header (type, rows, cols, imaginary, name length), name and NUL, data.
std::string Mat4Variable(uint32_t type, uint32_t rows, uint32_t cols, const std::string& name,
                         const std::string& data, bool big_endian) {
  std::string out;
  for (uint32_t v : {type, rows, cols, 0u, static_cast<uint32_t>(name.size() + 1)}) {
    Put32(&out, v, big_endian);
  }
  out += name;
  out.push_back('\0');
  return out + data;
}

// Found by a fuzz campaign (../shared/fuzz-findings/mat): each made matio 1.5.23 spend 1.5–3.6 s
// and 540–745 MB in Mat_Open. Two are Level 4 headers stored big-endian whose type says little
// endian (matio then reads a name length of 0x20 as 512 MiB, mallocs and zero-fills it); two
// look like Level 5 but have a version matio does not take, so matio reads them as Level 4 (a
// name length of 744 MiB). matio never sees any of them now.
TEST_F(MatIoTest, FuzzFindingsOfTheClassAreRefusedWithTheReason) {
  struct Finding {
    const char* file;
    const char* reason;
  };
  const Finding findings[] = {
      {"mat-slow-unit-a34a45fc2302",
       "has type 51 stored big-endian, but its M digit says little-endian"},
      {"mat-timeout-65c0a8d18907",
       "has type 51 stored big-endian, but its M digit says little-endian"},
      {"mat-timeout-8c3f49d3d7fc", "its Level 5 header has the version 0x0120, not 0x0100"},
      {"mat-timeout-f0469f789ead", "its Level 5 header has the version 0x0120, not 0x0100"},
  };
  for (const Finding& f : findings) {
    const std::string path = RegressionInput(f.file);
    SCOPED_TRACE(path);
    ASSERT_TRUE(fs::exists(path));
    std::string error;
    std::vector<MatVariableInfo> vars;
    EXPECT_FALSE(ListMatVariables(path, &vars, &error));
    std::printf("%s\n", error.c_str());
    EXPECT_NE(error.find(path), std::string::npos) << error;
    EXPECT_NE(error.find("not a MATLAB MAT file"), std::string::npos) << error;
    EXPECT_NE(error.find(f.reason), std::string::npos) << error;
    std::vector<double> values;
    EXPECT_FALSE(ReadMatVector(path, "x", &values, &error));
    EXPECT_NE(error.find(f.reason), std::string::npos) << error;
  }
  // The two 140-byte ones, read as Level 4 as matio would: a negative size, a bad flag.
  std::string error;
  std::vector<MatVariableInfo> vars;
  EXPECT_FALSE(ListMatVariables(RegressionInput("mat-timeout-8c3f49d3d7fc"), &vars, &error));
  EXPECT_NE(error.find("read as Level 4, the header at byte 0 has a negative dimension"),
            std::string::npos)
      << error;
  EXPECT_FALSE(ListMatVariables(RegressionInput("mat-timeout-f0469f789ead"), &vars, &error));
  EXPECT_NE(error.find("has the imaginary flag"), std::string::npos) << error;
}

// Level 4 is read here, not by matio: both byte orders, every type, a part, bit for bit.
TEST_F(MatIoTest, Level4FilesAreReadInBothByteOrders) {
  const std::vector<double> samples = {0.1, -0.0, 1e-310, -2.5e300, M_PI};
  for (const bool big : {false, true}) {
    SCOPED_TRACE(big ? "big endian" : "little endian");
    std::string data;
    for (double v : samples) {
      uint64_t u = 0;
      std::memcpy(&u, &v, 8);
      for (int k = 0; k < 8; ++k) {
        data.push_back(static_cast<char>((u >> (big ? 8 * (7 - k) : 8 * k)) & 0xFF));
      }
    }
    std::string shorts;
    for (int16_t v : {int16_t{-32768}, int16_t{7}, int16_t{32767}}) {
      const uint16_t u = static_cast<uint16_t>(v);
      shorts.push_back(static_cast<char>(big ? u >> 8 : u & 0xFF));
      shorts.push_back(static_cast<char>(big ? u & 0xFF : u >> 8));
    }
    const uint32_t m = big ? 1000 : 0;
    const std::string path = Path(big ? "be.mat" : "le.mat");
    WriteText(path, Mat4Variable(m + 0, 5, 1, "X130_DE_time", data, big) +
                        Mat4Variable(m + 30, 1, 3, "i16", shorts, big) +
                        Mat4Variable(m + 51, 1, 2, "txt", "hi", big));
    std::string error;
    std::vector<MatVariableInfo> vars;
    ASSERT_TRUE(ListMatVariables(path, &vars, &error)) << error;
    ASSERT_EQ(Names(vars), (std::vector<std::string>{"X130_DE_time", "i16", "txt"}));
    EXPECT_EQ(vars[0].dims, (std::vector<size_t>{5, 1}));
    EXPECT_EQ(vars[0].class_name, "double");
    EXPECT_EQ(vars[2].class_name, "char");
    std::vector<double> values;
    ASSERT_TRUE(ReadMatVector(path, "X130_DE_time", &values, &error)) << error;
    EXPECT_TRUE(SameBits(values, samples));
    size_t total = 0;
    ASSERT_TRUE(ReadMatVectorRange(path, "X130_DE_time", 2, 2, &values, &total, &error)) << error;
    EXPECT_TRUE(SameBits(values, {1e-310, -2.5e300}));
    EXPECT_EQ(total, 5u);
    ASSERT_TRUE(ReadMatVector(path, "i16", &values, &error)) << error;
    EXPECT_EQ(values, (std::vector<double>{-32768, 7, 32767}));
    EXPECT_FALSE(ReadMatVector(path, "txt", &values, &error));
    EXPECT_NE(error.find("1x2 char"), std::string::npos) << error;
    EXPECT_FALSE(ReadMatVector(path, "nope", &values, &error));
    EXPECT_NE(error.find("no such variable; the file has X130_DE_time (5x1 double)"),
              std::string::npos)
        << error;
  }
}

// Every Level 4 header is checked against the file before anything is allocated from it.
TEST_F(MatIoTest, Level4HeadersThatDoNotFitAreRefused) {
  const std::string ok = Mat4Variable(0, 1, 1, "a", std::string(8, '\0'), false);
  struct Case {
    const char* name;
    std::string bytes;
    const char* reason;
  };
  std::string huge_name = ok;
  huge_name[16] = 0x00;
  huge_name[19] = 0x20;  // a name length of 512 MiB
  std::string huge_rows = ok;
  huge_rows[4] = '\xFF';
  huge_rows[5] = '\xFF';
  const Case cases[] = {
      {"name.mat", huge_name, "has a name of 536870912 bytes (1 to 64 with its NUL)"},
      {"rows.mat", huge_rows, "needs 65535 elements of 8 bytes, more than the 8 bytes left"},
      {"cut.mat", ok + ok.substr(0, 12), "its 2nd Level 4 variable (byte 30) is cut short"},
      {"vax.mat", Mat4Variable(2000, 1, 1, "a", std::string(8, '\0'), false),
       "names a VAX or Cray number format"},
      {"type.mat", Mat4Variable(61, 1, 1, "a", std::string(8, '\0'), false),
       "has the invalid type 61"},
      {"mixed.mat", Mat4Variable(51, 1, 1, "a", std::string(1, 'x'), true),
       "has type 51 stored big-endian, but its M digit says little-endian"},
      // Type 0 reads as 0 in either order; the rest, read little-endian, does not fit.
      {"zero.mat", Mat4Variable(0, 1, 1, "a", std::string(8, '\0'), true),
       "has a name of 33554432 bytes"},
      {"word.mat", std::string(24, '\xEE'), "has no Level 4 type word (MOPT) in either byte order"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    WriteText(Path(c.name), c.bytes);
    std::string error;
    std::vector<MatVariableInfo> vars;
    EXPECT_FALSE(ListMatVariables(Path(c.name), &vars, &error));
    EXPECT_NE(error.find(c.reason), std::string::npos) << error;
  }
}

// Level 5: the check reaches inside cells, refuses what matio would misread, and bounds what a
// compressed variable may inflate to.
TEST_F(MatIoTest, Level5StructureIsCheckedDownToEveryCell) {
  const std::string path = Path("cell.mat");
  {
    mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
    ASSERT_NE(mat, nullptr);
    size_t dims13[2] = {1, 3};
    double values[3] = {1, 2, 3};
    matvar_t* inner = Mat_VarCreate(nullptr, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims13, values, 0);
    size_t dims11[2] = {1, 1};
    matvar_t* cells[1] = {inner};
    matvar_t* cell = Mat_VarCreate("c", MAT_C_CELL, MAT_T_CELL, 2, dims11, cells, 0);
    ASSERT_NE(cell, nullptr);
    EXPECT_EQ(Mat_VarWrite(mat, cell, MAT_COMPRESSION_NONE), 0);
    Mat_VarFree(cell);
    ASSERT_EQ(Mat_Close(mat), 0);
  }
  std::string error;
  std::vector<MatVariableInfo> vars;
  ASSERT_TRUE(ListMatVariables(path, &vars, &error)) << error;
  ASSERT_EQ(vars.size(), 1u);
  EXPECT_EQ(vars[0].class_name, "cell");
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  // Layout: tag 128, flags 136–151, dims 152–167, name "c" (small) 168, the cell's tag 176, its
  // flags 184–199, its dimensions tag 200, dimensions 208 and 212.
  ASSERT_EQ(bytes[176], 14);
  std::string damaged = bytes;
  damaged[212] = '\xFF';
  damaged[213] = '\xFF';
  damaged[214] = '\xFF';
  damaged[215] = '\x7F';
  WriteText(Path("damaged_cell.mat"), damaged);
  EXPECT_FALSE(ListMatVariables(Path("damaged_cell.mat"), &vars, &error));
  EXPECT_NE(error.find("the 1st variable ('c')"), std::string::npos) << error;
  EXPECT_NE(error.find("its dimensions claim 2147483647 elements"), std::string::npos) << error;

  // A version matio does not take makes matio read the file as Level 4: so do we.
  std::string version = bytes;
  version[124] = 0x00;
  version[125] = 0x07;
  WriteText(Path("version.mat"), version);
  EXPECT_FALSE(ListMatVariables(Path("version.mat"), &vars, &error));
  EXPECT_NE(error.find("its Level 5 header has the version 0x0700"), std::string::npos) << error;
  // v7.3 in the header, but no HDF5 data.
  std::string v73 = bytes;
  v73[124] = 0x00;
  v73[125] = 0x02;
  WriteText(Path("v73.mat"), v73 + std::string(600, '\0'));
  EXPECT_FALSE(ListMatVariables(Path("v73.mat"), &vars, &error));
  EXPECT_NE(error.find("it says v7.3, but there is no HDF5 signature at byte 512"),
            std::string::npos)
      << error;

  // Compressed zeros inflate ~1000:1, beyond the 8:1 the reader allows.
  const std::string zeros = Path("zeros.mat");
  {
    mat_t* mat = Mat_CreateVer(zeros.c_str(), nullptr, MAT_FT_MAT5);
    ASSERT_NE(mat, nullptr);
    std::vector<double> z(100000, 0.0);
    size_t dims[2] = {z.size(), 1};
    matvar_t* var = Mat_VarCreate("z", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, z.data(), 0);
    EXPECT_EQ(Mat_VarWrite(mat, var, MAT_COMPRESSION_ZLIB), 0);
    Mat_VarFree(var);
    ASSERT_EQ(Mat_Close(mat), 0);
  }
  EXPECT_FALSE(ListMatVariables(zeros, &vars, &error));
  EXPECT_NE(error.find("more than 8 times its"), std::string::npos) << error;
  EXPECT_NE(error.find("save it uncompressed"), std::string::npos) << error;
}

TEST_F(MatIoTest, TextFileIsNotAMatFile) {
  const std::string path = Path("notes.mat");
  WriteText(path, "time,value\n0,1.5\n1,2.5\nThis is a text file, not MATLAB data.\n");
  std::string error;
  std::vector<double> values;
  EXPECT_FALSE(ReadMatVector(path, "x", &values, &error));
  std::printf("%s\n", error.c_str());
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("not a MATLAB MAT file"), std::string::npos) << error;
  std::vector<MatVariableInfo> vars;
  EXPECT_FALSE(ListMatVariables(path, &vars, &error));
  EXPECT_NE(error.find("not a MATLAB MAT file"), std::string::npos) << error;
}

TEST_F(MatIoTest, EmptyMissingAndDirectoryPathsAreRejected) {
  std::string error;
  std::vector<double> values;
  std::vector<MatVariableInfo> vars;

  const std::string missing = Path("does_not_exist.mat");
  EXPECT_FALSE(ReadMatVector(missing, "x", &values, &error));
  EXPECT_NE(error.find(missing), std::string::npos) << error;
  EXPECT_NE(error.find("No such file"), std::string::npos) << error;
  EXPECT_FALSE(ListMatVariables(missing, &vars, &error));
  EXPECT_NE(error.find("No such file"), std::string::npos) << error;

  const std::string empty = Path("empty.mat");
  WriteText(empty, "");
  EXPECT_FALSE(ReadMatVector(empty, "x", &values, &error));
  EXPECT_NE(error.find(empty), std::string::npos) << error;
  EXPECT_NE(error.find("empty"), std::string::npos) << error;

  EXPECT_FALSE(ListMatVariables(dir_, &vars, &error));
  EXPECT_NE(error.find("directory"), std::string::npos) << error;
}

// Variables of other kinds, written with matio directly as MATLAB would store them.
TEST_F(MatIoTest, ReadsOtherNumericClassesAndRejectsNonNumericOnes) {
  const std::string path = Path("kinds.mat");
  {
    mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
    ASSERT_NE(mat, nullptr);
    auto write = [&](matvar_t* var) {
      ASSERT_NE(var, nullptr);
      EXPECT_EQ(Mat_VarWrite(mat, var, MAT_COMPRESSION_NONE), 0);
      Mat_VarFree(var);
    };
    size_t dims23[2] = {2, 3};
    double matrix[6] = {1, 2, 3, 4, 5, 6};  // column-major: [1 3 5; 2 4 6]
    write(Mat_VarCreate("m", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims23, matrix, 0));
    size_t dims31[2] = {3, 1};
    int16_t shorts[3] = {-32768, 0, 32767};
    write(Mat_VarCreate("i16", MAT_C_INT16, MAT_T_INT16, 2, dims31, shorts, 0));
    float floats[3] = {0.5f, -1.25f, 3.0f};
    write(Mat_VarCreate("f32", MAT_C_SINGLE, MAT_T_SINGLE, 2, dims31, floats, 0));
    size_t dims15[2] = {1, 5};
    char text[5] = {'h', 'e', 'l', 'l', 'o'};
    write(Mat_VarCreate("s", MAT_C_CHAR, MAT_T_UINT8, 2, dims15, text, 0));
    double re[3] = {1, 2, 3};
    double im[3] = {0, 1, 0};
    mat_complex_split_t split = {re, im};
    write(Mat_VarCreate("z", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims31, &split, MAT_F_COMPLEX));
    size_t dims00[2] = {0, 0};
    write(Mat_VarCreate("e", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims00, nullptr, 0));
    uint8_t flags[3] = {1, 0, 1};
    write(Mat_VarCreate("b", MAT_C_UINT8, MAT_T_UINT8, 2, dims31, flags, MAT_F_LOGICAL));
    ASSERT_EQ(Mat_Close(mat), 0);
  }
  std::string error;
  std::vector<MatVariableInfo> vars;
  ASSERT_TRUE(ListMatVariables(path, &vars, &error)) << error;
  ASSERT_EQ(Names(vars), (std::vector<std::string>{"m", "i16", "f32", "s", "z", "e", "b"}));
  EXPECT_EQ(vars[1].class_name, "int16");
  EXPECT_EQ(vars[3].class_name, "char");
  EXPECT_FALSE(vars[3].is_numeric);
  EXPECT_TRUE(vars[4].is_complex);
  EXPECT_EQ(vars[6].class_name, "logical");
  EXPECT_FALSE(vars[6].is_numeric);

  std::vector<double> values;
  ASSERT_TRUE(ReadMatVector(path, "m", &values, &error)) << error;
  EXPECT_EQ(values, (std::vector<double>{1, 2, 3, 4, 5, 6}));
  ASSERT_TRUE(ReadMatVector(path, "i16", &values, &error)) << error;
  EXPECT_EQ(values, (std::vector<double>{-32768, 0, 32767}));
  ASSERT_TRUE(ReadMatVector(path, "f32", &values, &error)) << error;
  EXPECT_EQ(values, (std::vector<double>{0.5, -1.25, 3.0}));

  EXPECT_FALSE(ReadMatVector(path, "s", &values, &error));
  EXPECT_NE(error.find("'s'"), std::string::npos) << error;
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("1x5 char"), std::string::npos) << error;
  EXPECT_NE(error.find("not a numeric array"), std::string::npos) << error;
  EXPECT_FALSE(ReadMatVector(path, "z", &values, &error));
  EXPECT_NE(error.find("complex"), std::string::npos) << error;
  EXPECT_FALSE(ReadMatVector(path, "e", &values, &error));
  EXPECT_NE(error.find("empty"), std::string::npos) << error;
  EXPECT_FALSE(ReadMatVector(path, "b", &values, &error));
  EXPECT_NE(error.find("logical"), std::string::npos) << error;
  double scalar = 0.0;
  EXPECT_FALSE(ReadMatScalar(path, "m", &scalar, &error));
  EXPECT_NE(error.find("expected a scalar, found 6"), std::string::npos) << error;
}

// ---------------------------------------------------------------------------------------------
// Writing.

std::vector<double> TrickySamples() {
  std::mt19937_64 rng(20240611);
  std::normal_distribution<double> normal(0.0, 0.3);
  std::vector<double> samples(12000);
  for (double& s : samples) s = normal(rng);
  samples[0] = 0.008527844311377245;
  samples[1] = -0.0;
  samples[2] = std::numeric_limits<double>::denorm_min();
  samples[3] = std::numeric_limits<double>::max();
  samples[4] = -std::numeric_limits<double>::min();
  samples[5] = 0.1;
  samples[6] = M_PI;
  return samples;
}

TEST_F(MatIoTest, CwruStyleFileRoundTripsBitForBit) {
  const std::string path = Path("sim.mat");
  const std::vector<double> samples = TrickySamples();
  std::string error;
  ASSERT_TRUE(WriteCwruStyleMat(path, "sim", samples, 1772.5, &error)) << error;

  std::vector<MatVariableInfo> vars;
  ASSERT_TRUE(ListMatVariables(path, &vars, &error)) << error;
  EXPECT_EQ(Names(vars), (std::vector<std::string>{"Xsim_DE_time", "XsimRPM"}));
  ASSERT_EQ(vars.size(), 2u);
  EXPECT_EQ(vars[0].dims, (std::vector<size_t>{12000, 1}));  // a column vector, as CWRU's
  EXPECT_EQ(vars[0].class_name, "double");
  EXPECT_EQ(vars[1].dims, (std::vector<size_t>{1, 1}));

  std::vector<double> read;
  ASSERT_TRUE(ReadMatVector(path, "Xsim_DE_time", &read, &error)) << error;
  ASSERT_EQ(read.size(), samples.size());
  for (size_t i = 0; i < samples.size(); ++i) ASSERT_EQ(read[i], samples[i]) << i;
  EXPECT_TRUE(SameBits(read, samples));  // also -0.0 and the denormal
  double rpm = 0.0;
  ASSERT_TRUE(ReadMatScalar(path, "XsimRPM", &rpm, &error)) << error;
  EXPECT_EQ(rpm, 1772.5);
  EXPECT_EQ(DirEntries(), std::vector<std::string>{"sim.mat"});  // no temporary left
}

TEST_F(MatIoTest, WrittenFileIsUncompressedLevel5WithStandardHeader) {
  const std::string path = Path("sim.mat");
  std::string error;
  ASSERT_TRUE(WriteCwruStyleMat(path, "sim", {1.0, 2.0, 3.0}, 1796.0, &error)) << error;
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GE(bytes.size(), 136u);
  EXPECT_EQ(bytes.compare(0, 19, "MATLAB 5.0 MAT-file"), 0) << bytes.substr(0, 116);
  EXPECT_EQ(static_cast<unsigned char>(bytes[124]), 0x00);  // version 0x0100, little-endian
  EXPECT_EQ(static_cast<unsigned char>(bytes[125]), 0x01);
  EXPECT_EQ(bytes.substr(126, 2), "IM");
  EXPECT_EQ(static_cast<unsigned char>(bytes[128]), 14);  // miMATRIX: not miCOMPRESSED (15)
  // Two uncompressed double arrays: tag + flags + dims + name + data, 8-byte aligned.
  EXPECT_EQ(bytes.size(), 128u + (8 + 16 + 16 + 8 + 16 + 8 + 24) + (8 + 16 + 16 + 16 + 8 + 8));
}

TEST_F(MatIoTest, AllDigitRecordNamesAreZeroPadded) {
  EXPECT_EQ(CwruVariablePrefix("7"), "X007");
  EXPECT_EQ(CwruVariablePrefix("97"), "X097");
  EXPECT_EQ(CwruVariablePrefix("131"), "X131");
  EXPECT_EQ(CwruVariablePrefix("1234"), "X1234");
  EXPECT_EQ(CwruVariablePrefix("sim"), "Xsim");
  EXPECT_EQ(CwruVariablePrefix("sim_2"), "Xsim_2");
  EXPECT_EQ(CwruVariablePrefix(""), "");
  EXPECT_EQ(CwruVariablePrefix("a b"), "");
  EXPECT_EQ(CwruVariablePrefix("-1"), "");

  const std::string path = Path("7.mat");
  std::string error;
  ASSERT_TRUE(WriteCwruStyleMat(path, "7", {0.25, -0.5}, 1750.0, &error)) << error;
  std::vector<MatVariableInfo> vars;
  ASSERT_TRUE(ListMatVariables(path, &vars, &error)) << error;
  EXPECT_EQ(Names(vars), (std::vector<std::string>{"X007_DE_time", "X007RPM"}));

  EXPECT_FALSE(WriteCwruStyleMat(Path("bad.mat"), "a b", {1.0}, 1750.0, &error));
  EXPECT_NE(error.find("'a b'"), std::string::npos) << error;
  EXPECT_FALSE(WriteCwruStyleMat(Path("bad.mat"), "sim", {1.0}, NAN, &error));
  EXPECT_NE(error.find("rpm"), std::string::npos) << error;
  EXPECT_FALSE(fs::exists(Path("bad.mat")));
}

TEST_F(MatIoTest, ExtraChannelsFollowTheDriveEnd) {
  const std::string path = Path("131.mat");
  const std::vector<double> de = {0.1, 0.2, 0.3};
  const std::vector<double> fe = {-1.0, -2.0, -3.0};
  const std::vector<double> ba = {7.0, 8.0, 9.0};
  std::string error;
  ASSERT_TRUE(WriteCwruStyleMat(path, "131", de, {{kCwruFanEndSuffix, fe}, {kCwruBaseSuffix, ba}},
                                1773.0, &error))
      << error;
  std::vector<MatVariableInfo> vars;
  ASSERT_TRUE(ListMatVariables(path, &vars, &error)) << error;
  EXPECT_EQ(Names(vars),
            (std::vector<std::string>{"X131_DE_time", "X131_FE_time", "X131_BA_time", "X131RPM"}));
  std::vector<double> read;
  ASSERT_TRUE(ReadMatVector(path, "X131_FE_time", &read, &error)) << error;
  EXPECT_TRUE(SameBits(read, fe));
  ASSERT_TRUE(ReadMatVector(path, "X131_BA_time", &read, &error)) << error;
  EXPECT_TRUE(SameBits(read, ba));
}

TEST_F(MatIoTest, WriteMatFileWritesVectorsAndScalarsInOrder) {
  const std::string path = Path("vars.mat");
  std::string error;
  ASSERT_TRUE(WriteMatFile(path,
                           {{"fs_hz", {12000.0}, true},
                            {"signal", {1.0, -2.0, 3.5}, false},
                            {"one_sample", {4.0}, false}},
                           &error))
      << error;
  std::vector<MatVariableInfo> vars;
  ASSERT_TRUE(ListMatVariables(path, &vars, &error)) << error;
  ASSERT_EQ(Names(vars), (std::vector<std::string>{"fs_hz", "signal", "one_sample"}));
  EXPECT_EQ(vars[1].dims, (std::vector<size_t>{3, 1}));
  EXPECT_EQ(vars[2].dims, (std::vector<size_t>{1, 1}));
  double fs_hz = 0.0;
  ASSERT_TRUE(ReadMatScalar(path, "fs_hz", &fs_hz, &error)) << error;
  EXPECT_EQ(fs_hz, 12000.0);
}

TEST_F(MatIoTest, InvalidVariablesAreRejectedAndNothingIsWritten) {
  const std::string path = Path("bad.mat");
  std::string error;
  for (const std::string& name :
       {std::string(""), std::string("1abc"), std::string("_x"), std::string("a-b"),
        std::string("a b"), std::string("end"), std::string("for"), std::string(64, 'x')}) {
    EXPECT_FALSE(WriteMatFile(path, {{name, {1.0}, false}}, &error)) << name;
    EXPECT_NE(error.find("not a valid MATLAB variable name"), std::string::npos) << error;
    EXPECT_NE(error.find(path), std::string::npos) << error;
  }
  EXPECT_TRUE(IsValidMatlabName(std::string(63, 'x')));
  EXPECT_TRUE(IsValidMatlabName("X130_DE_time"));
  EXPECT_TRUE(IsValidMatlabName("End"));

  EXPECT_FALSE(WriteMatFile(path, {{"a", {1.0}, false}, {"a", {2.0}, false}}, &error));
  EXPECT_NE(error.find("twice"), std::string::npos) << error;
  EXPECT_FALSE(WriteMatFile(path, {{"rpm", {1.0, 2.0}, true}}, &error));
  EXPECT_NE(error.find("expected 1"), std::string::npos) << error;
  EXPECT_FALSE(WriteMatFile(path, {{"x", {}, false}}, &error));
  EXPECT_NE(error.find("no values"), std::string::npos) << error;
  EXPECT_TRUE(DirEntries().empty());
}

TEST_F(MatIoTest, WritingIntoAMissingDirectoryFailsAndLeavesNothing) {
  const std::string missing_dir = Path("no_such_dir");
  const std::string path = missing_dir + "/sim.mat";
  std::string error;
  EXPECT_FALSE(WriteCwruStyleMat(path, "sim", {1.0, 2.0}, 1796.0, &error));
  std::printf("%s\n", error.c_str());
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("No such file or directory"), std::string::npos) << error;
  EXPECT_FALSE(fs::exists(missing_dir));
  EXPECT_TRUE(DirEntries().empty());
}

TEST_F(MatIoTest, FailedRenameRemovesTheTemporaryFile) {
  // The destination is a non-empty directory: everything succeeds up to the rename.
  const std::string path = Path("occupied");
  fs::create_directory(path);
  WriteText(path + "/keep.txt", "keep");
  std::string error;
  EXPECT_FALSE(WriteCwruStyleMat(path, "sim", {1.0, 2.0}, 1796.0, &error));
  std::printf("%s\n", error.c_str());
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("rename"), std::string::npos) << error;
  EXPECT_EQ(DirEntries(), std::vector<std::string>{"occupied"});
  EXPECT_TRUE(fs::exists(path + "/keep.txt"));
}

TEST_F(MatIoTest, WritingOverAnExistingFileReplacesIt) {
  const std::string path = Path("sim.mat");
  std::string error;
  ASSERT_TRUE(WriteCwruStyleMat(path, "sim", std::vector<double>(100, 1.0), 1796.0, &error))
      << error;
  ASSERT_TRUE(WriteCwruStyleMat(path, "sim", std::vector<double>(50, -2.0), 1730.0, &error))
      << error;
  std::vector<double> read;
  ASSERT_TRUE(ReadMatVector(path, "Xsim_DE_time", &read, &error)) << error;
  EXPECT_EQ(read, std::vector<double>(50, -2.0));
  double rpm = 0.0;
  ASSERT_TRUE(ReadMatScalar(path, "XsimRPM", &rpm, &error)) << error;
  EXPECT_EQ(rpm, 1730.0);

  // A failed write over it leaves the previous file intact.
  EXPECT_FALSE(WriteMatFile(path, {{"bad name", {1.0}, false}}, &error));
  ASSERT_TRUE(ReadMatVector(path, "Xsim_DE_time", &read, &error)) << error;
  EXPECT_EQ(read.size(), 50u);
  EXPECT_EQ(DirEntries(), std::vector<std::string>{"sim.mat"});
}

// A real record re-written in the CWRU layout reads back identical to the original.
TEST_F(MatIoTest, RewritingRecord130PreservesEverySample) {
  const std::string original = RecordPath("130");
  REQUIRE_CWRU_FILE(original);
  std::vector<double> de, fe, ba;
  double rpm = 0.0;
  std::string error;
  ASSERT_TRUE(ReadMatVector(original, "X130_DE_time", &de, &error)) << error;
  ASSERT_TRUE(ReadMatVector(original, "X130_FE_time", &fe, &error)) << error;
  ASSERT_TRUE(ReadMatVector(original, "X130_BA_time", &ba, &error)) << error;
  ASSERT_TRUE(ReadMatScalar(original, "X130RPM", &rpm, &error)) << error;
  const std::string copy = Path("130.mat");
  ASSERT_TRUE(WriteCwruStyleMat(copy, "130", de, {{kCwruFanEndSuffix, fe}, {kCwruBaseSuffix, ba}},
                                rpm, &error))
      << error;
  std::vector<MatVariableInfo> original_vars, copy_vars;
  ASSERT_TRUE(ListMatVariables(original, &original_vars, &error)) << error;
  ASSERT_TRUE(ListMatVariables(copy, &copy_vars, &error)) << error;
  EXPECT_EQ(Names(copy_vars), Names(original_vars));
  std::vector<double> read;
  ASSERT_TRUE(ReadMatVector(copy, "X130_DE_time", &read, &error)) << error;
  EXPECT_TRUE(SameBits(read, de));
  double read_rpm = 0.0;
  ASSERT_TRUE(ReadMatScalar(copy, "X130RPM", &read_rpm, &error)) << error;
  EXPECT_EQ(read_rpm, 1796.0);
}

}  // namespace
}  // namespace bearingcal
