// Tests of data/csv_io: bit-exact round trips, header and separator detection, comments, CRLF,
// error messages that name the line and column, and atomic writes.
#include "data/csv_io.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "data/mat_io.h"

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

uint64_t Bits(double value) {
  uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof(bits));
  return bits;
}

// Same double, bit for bit; any NaN matches any NaN (the payload is not kept).
bool SameValue(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return Bits(a) == Bits(b);
}

class CsvIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp != nullptr && tmp[0] != '\0' ? tmp : "/tmp") +
                          "/bearingcal_csv_io_test.XXXXXX";
    ASSERT_NE(mkdtemp(pattern.data()), nullptr) << pattern;
    dir_ = pattern;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  std::string Path(const std::string& name) const { return dir_ + "/" + name; }
  std::string WriteText(const std::string& name, const std::string& text) {
    const std::string path = Path(name);
    std::ofstream out(path, std::ios::binary);
    out << text;
    return path;
  }
  std::string FileContents(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
  std::vector<std::string> DirEntries() const {
    std::vector<std::string> entries;
    for (const auto& entry : fs::directory_iterator(dir_)) {
      entries.push_back(entry.path().filename().string());
    }
    return entries;
  }
  // Reads `text` as a CSV file; on failure returns false with the message in *error.
  bool ReadText(const std::string& text, CsvTable* table, std::string* error) {
    return ReadCsv(WriteText("input.csv", text), table, error);
  }

  std::string dir_;
};

// ---------------------------------------------------------------------------------------------
// Writing and round trips.

// The readers' budget (docs/errors.md, "Resource limits"): a table wider than kMaxCsvColumns is
// refused with the count and the limit before any column is filled; exactly the limit is read.
// Catches the cap dropped (a 1 MiB header of 500k columns cost 0.4 s and 64 MB) or off by one.
TEST_F(CsvIoTest, TablesWiderThanTheColumnLimitAreRefused) {
  const auto row = [](size_t n, const char* field) {
    std::string line;
    for (size_t c = 0; c < n; ++c) line += (c ? "," : "") + std::string(field);
    return line + "\n";
  };
  CsvTable table;
  std::string error;
  ASSERT_TRUE(ReadText(row(kMaxCsvColumns, "1") + row(kMaxCsvColumns, "2"), &table, &error))
      << error;
  EXPECT_EQ(table.columns.size(), kMaxCsvColumns);
  EXPECT_FALSE(ReadText(row(kMaxCsvColumns + 1, "1"), &table, &error));
  EXPECT_NE(error.find("line 1 has 1025 columns, over the limit of 1024"), std::string::npos)
      << error;
  EXPECT_EQ(table.columns.size(), kMaxCsvColumns) << "the table was changed on failure";
}

TEST_F(CsvIoTest, WritesHeaderAndShortestRoundTripNumbers) {
  CsvTable table;
  table.header = {"time_s", "drive_end_g"};
  table.columns = {{0.0, 1.0 / 12000.0, 0.1}, {0.008527844311377245, -2.0, 1e-300}};
  const std::string path = Path("out.csv");
  std::string error;
  ASSERT_TRUE(WriteCsv(path, table, &error)) << error;
  EXPECT_EQ(FileContents(path),
            "time_s,drive_end_g\n"
            "0,0.008527844311377245\n"
            "8.333333333333333e-05,-2\n"
            "0.1,1e-300\n");
  EXPECT_EQ(DirEntries(), std::vector<std::string>{"out.csv"});  // no temporary left
}

TEST_F(CsvIoTest, RoundTripIsBitExactWithHeader) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0.0, 0.3);
  CsvTable table;
  table.header = {"time_s", "de_g", "fe_g"};
  table.columns.assign(3, {});
  for (int i = 0; i < 5000; ++i) {
    table.columns[0].push_back(i / 12000.0);
    table.columns[1].push_back(normal(rng));
    table.columns[2].push_back(normal(rng) * 1e-5);
  }
  const double tricky[] = {-0.0,
                           std::numeric_limits<double>::denorm_min(),
                           std::numeric_limits<double>::min(),
                           std::numeric_limits<double>::max(),
                           -std::numeric_limits<double>::max(),
                           0.1,
                           1.0 / 3.0,
                           M_PI,
                           std::nextafter(1.0, 2.0),
                           std::numeric_limits<double>::quiet_NaN(),
                           std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity()};
  for (double value : tricky) {
    table.columns[0].push_back(1.0);
    table.columns[1].push_back(value);
    table.columns[2].push_back(-value);
  }
  const std::string path = Path("round.csv");
  std::string error;
  ASSERT_TRUE(WriteCsv(path, table, &error)) << error;
  CsvTable back;
  ASSERT_TRUE(ReadCsv(path, &back, &error)) << error;
  EXPECT_EQ(back.header, table.header);
  ASSERT_EQ(back.columns.size(), 3u);
  ASSERT_EQ(back.num_rows(), 5012u);
  for (size_t c = 0; c < 3; ++c) {
    for (size_t r = 0; r < back.num_rows(); ++r) {
      ASSERT_TRUE(SameValue(back.columns[c][r], table.columns[c][r]))
          << "column " << c << " row " << r << ": " << back.columns[c][r] << " vs "
          << table.columns[c][r];
      if (!std::isnan(table.columns[c][r])) {
        ASSERT_EQ(back.columns[c][r], table.columns[c][r]);
      }
    }
  }
  // The NaN and the two infinities in each of columns 2 and 3: rows 5010..5012 = lines 5011..
  EXPECT_EQ(back.non_finite_count, 6u);
  EXPECT_EQ(back.first_non_finite_line, 1u + 5000u + 10u);  // header + 5000 rows + 10th tricky
  EXPECT_EQ(back.first_non_finite_column, 2u);
  EXPECT_EQ(back.ColumnIndex("fe_g"), 2);
  EXPECT_EQ(back.ColumnIndex("nope"), -1);
}

// 121991 real samples of record 130 survive MAT -> CSV -> memory unchanged.
TEST_F(CsvIoTest, RoundTripOfRecord130DriveEndIsBitExact) {
  const std::string mat = DataDir() + "/130.mat";
  if (!fs::exists(mat)) GTEST_SKIP() << mat << " not found; set BEARINGCAL_DATA_DIR";
  CsvTable table;
  table.header = {"drive_end_g"};
  table.columns.resize(1);
  std::string error;
  ASSERT_TRUE(ReadMatVector(mat, "X130_DE_time", &table.columns[0], &error)) << error;
  ASSERT_EQ(table.num_rows(), 121991u);
  const std::string path = Path("130.csv");
  ASSERT_TRUE(WriteCsv(path, table, &error)) << error;
  CsvTable back;
  ASSERT_TRUE(ReadCsv(path, &back, &error)) << error;
  EXPECT_EQ(back.header, table.header);
  ASSERT_EQ(back.num_rows(), 121991u);
  EXPECT_EQ(std::memcmp(back.columns[0].data(), table.columns[0].data(), 121991 * sizeof(double)),
            0);
  EXPECT_EQ(back.columns[0][0], 0.008527844311377245);
  EXPECT_EQ(back.non_finite_count, 0u);
}

TEST_F(CsvIoTest, TableWithoutHeaderIsWrittenAndReadWithoutOne) {
  CsvTable table;
  table.columns = {{1.0, 2.0}, {-3.5, 4.25}};
  const std::string path = Path("plain.csv");
  std::string error;
  ASSERT_TRUE(WriteCsv(path, table, &error)) << error;
  EXPECT_EQ(FileContents(path), "1,-3.5\n2,4.25\n");
  CsvTable back;
  ASSERT_TRUE(ReadCsv(path, &back, &error)) << error;
  EXPECT_TRUE(back.header.empty());
  EXPECT_EQ(back.columns, table.columns);
}

TEST_F(CsvIoTest, InvalidTablesAreRejectedAndNothingIsWritten) {
  const std::string path = Path("bad.csv");
  std::string error;
  CsvTable ragged;
  ragged.header = {"a", "b"};
  ragged.columns = {{1.0, 2.0, 3.0}, {1.0, 2.0}};
  EXPECT_FALSE(WriteCsv(path, ragged, &error));
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("column 2 ('b') has 2 rows, column 1 has 3"), std::string::npos) << error;

  CsvTable mismatch;
  mismatch.header = {"a"};
  mismatch.columns = {{1.0}, {2.0}};
  EXPECT_FALSE(WriteCsv(path, mismatch, &error));
  EXPECT_NE(error.find("1 names for 2 columns"), std::string::npos) << error;

  for (const char* name : {"", "a,b", "a;b", "a\tb", "a\"b", "a\nb", "#a", " a"}) {
    CsvTable bad_name;
    bad_name.header = {"ok", name};
    bad_name.columns = {{1.0}, {2.0}};
    EXPECT_FALSE(WriteCsv(path, bad_name, &error)) << "'" << name << "'";
    EXPECT_NE(error.find("header name 2"), std::string::npos) << error;
  }
  CsvTable numeric_header;
  numeric_header.header = {"1", "2.5"};
  numeric_header.columns = {{1.0}, {2.0}};
  EXPECT_FALSE(WriteCsv(path, numeric_header, &error));
  EXPECT_NE(error.find("every header name is a number"), std::string::npos) << error;

  CsvTable empty;
  EXPECT_FALSE(WriteCsv(path, empty, &error));
  EXPECT_NE(error.find("no columns"), std::string::npos) << error;
  CsvTable no_rows;
  no_rows.header = {"a"};
  no_rows.columns = {{}};
  EXPECT_FALSE(WriteCsv(path, no_rows, &error));
  EXPECT_NE(error.find("no rows"), std::string::npos) << error;
  EXPECT_TRUE(DirEntries().empty());
}

TEST_F(CsvIoTest, WritingIntoAMissingDirectoryFailsAndLeavesNothing) {
  CsvTable table;
  table.header = {"x"};
  table.columns = {{1.0}};
  const std::string path = Path("no_such_dir/out.csv");
  std::string error;
  EXPECT_FALSE(WriteCsv(path, table, &error));
  std::printf("%s\n", error.c_str());
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("No such file or directory"), std::string::npos) << error;
  EXPECT_TRUE(DirEntries().empty());
}

TEST_F(CsvIoTest, WritingOverAnExistingFileReplacesIt) {
  const std::string path = WriteText("out.csv", "old,content\n1,2\n3,4\n5,6\n");
  CsvTable table;
  table.header = {"x"};
  table.columns = {{9.5}};
  std::string error;
  ASSERT_TRUE(WriteCsv(path, table, &error)) << error;
  EXPECT_EQ(FileContents(path), "x\n9.5\n");

  // A failed write leaves the previous file as it was.
  CsvTable bad;
  bad.header = {"a,b"};
  bad.columns = {{1.0}};
  EXPECT_FALSE(WriteCsv(path, bad, &error));
  EXPECT_EQ(FileContents(path), "x\n9.5\n");
  EXPECT_EQ(DirEntries(), std::vector<std::string>{"out.csv"});
}

TEST_F(CsvIoTest, FailedRenameRemovesTheTemporaryFile) {
  const std::string path = Path("occupied");
  fs::create_directory(path);
  WriteText("occupied/keep.txt", "keep");
  CsvTable table;
  table.header = {"x"};
  table.columns = {{1.0}};
  std::string error;
  EXPECT_FALSE(WriteCsv(path, table, &error));
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("rename"), std::string::npos) << error;
  EXPECT_EQ(DirEntries(), std::vector<std::string>{"occupied"});
}

// ---------------------------------------------------------------------------------------------
// Reading.

TEST_F(CsvIoTest, DetectsAHeaderOnlyWhenTheFirstLineHasANonNumericField) {
  CsvTable table;
  std::string error;
  ASSERT_TRUE(ReadText("1,2\n3,4\n", &table, &error)) << error;
  EXPECT_TRUE(table.header.empty());
  EXPECT_EQ(table.columns, (std::vector<std::vector<double>>{{1, 3}, {2, 4}}));

  ASSERT_TRUE(ReadText("time,value\n1,2\n3,4\n", &table, &error)) << error;
  EXPECT_EQ(table.header, (std::vector<std::string>{"time", "value"}));
  EXPECT_EQ(table.columns, (std::vector<std::vector<double>>{{1, 3}, {2, 4}}));

  // pandas style: quoted names, an unnamed index column.
  ASSERT_TRUE(ReadText("\"\",\"time\",\"value\"\n0,1,2\n1,3,4\n", &table, &error)) << error;
  EXPECT_EQ(table.header, (std::vector<std::string>{"", "time", "value"}));
  EXPECT_EQ(table.columns[2], (std::vector<double>{2, 4}));

  // One non-numeric field is enough.
  ASSERT_TRUE(ReadText("1,rpm\n1,1796\n", &table, &error)) << error;
  EXPECT_EQ(table.header, (std::vector<std::string>{"1", "rpm"}));

  // Numbers in every notation, with spaces around them.
  ASSERT_TRUE(ReadText(" -1.5e-3 , +2 ,.5, 5. ,-0\n", &table, &error)) << error;
  EXPECT_TRUE(table.header.empty());
  ASSERT_EQ(table.columns.size(), 5u);
  EXPECT_EQ(table.columns[0][0], -1.5e-3);
  EXPECT_EQ(table.columns[1][0], 2.0);
  EXPECT_EQ(table.columns[2][0], 0.5);
  EXPECT_EQ(table.columns[3][0], 5.0);
  EXPECT_TRUE(std::signbit(table.columns[4][0]));
}

TEST_F(CsvIoTest, RaggedRowErrorNamesTheLine) {
  CsvTable table;
  table.header = {"untouched"};
  std::string error;
  EXPECT_FALSE(ReadText("a,b,c\n1,2,3\n4,5\n", &table, &error));
  std::printf("%s\n", error.c_str());
  EXPECT_NE(error.find(Path("input.csv")), std::string::npos) << error;
  EXPECT_NE(error.find("line 3 has 2 fields, expected 3 as in line 1"), std::string::npos) << error;
  EXPECT_EQ(table.header, std::vector<std::string>{"untouched"});  // unchanged on failure

  EXPECT_FALSE(ReadText("1,2\n3,4,\n", &table, &error));  // a trailing separator is a field
  EXPECT_NE(error.find("line 2 has 3 fields, expected 2"), std::string::npos) << error;
}

TEST_F(CsvIoTest, NonNumericFieldErrorNamesTheLineAndColumn) {
  CsvTable table;
  std::string error;
  EXPECT_FALSE(ReadText("time,de_g,fe_g\n0,1,2\n1,0.5x,3\n", &table, &error));
  std::printf("%s\n", error.c_str());
  EXPECT_NE(error.find(Path("input.csv")), std::string::npos) << error;
  EXPECT_NE(error.find("line 3, column 2 ('de_g'): '0.5x' is not a number"), std::string::npos)
      << error;

  EXPECT_FALSE(ReadText("1,2\n3,abc\n", &table, &error));  // no header: column by number only
  EXPECT_NE(error.find("line 2, column 2: 'abc' is not a number"), std::string::npos) << error;

  EXPECT_FALSE(ReadText("a,b\n1,\n", &table, &error));
  EXPECT_NE(error.find("line 2, column 2 ('b'): empty field"), std::string::npos) << error;

  EXPECT_FALSE(ReadText("a\n1e400\n", &table, &error));
  EXPECT_NE(error.find("line 2, column 1 ('a'): '1e400' is outside the range of a double"),
            std::string::npos)
      << error;

  EXPECT_FALSE(ReadText("a\n0x10\n", &table, &error));  // no hexadecimal
  EXPECT_NE(error.find("'0x10' is not a number"), std::string::npos) << error;
}

TEST_F(CsvIoTest, CommentAndBlankLinesAreSkippedButCounted) {
  const std::string text =
      "# bearingcal simulation, record sim\n"
      "\n"
      "time,value\n"
      "  # a comment inside the data\n"
      "0,1.5\n"
      "\n"
      "1,2.5\n"
      "\n";
  CsvTable table;
  std::string error;
  ASSERT_TRUE(ReadText(text, &table, &error)) << error;
  EXPECT_EQ(table.header, (std::vector<std::string>{"time", "value"}));
  EXPECT_EQ(table.columns, (std::vector<std::vector<double>>{{0, 1}, {1.5, 2.5}}));

  // Line numbers in errors are physical lines, comments included.
  EXPECT_FALSE(ReadText("# c\n\na,b\n# c\n1,2\nx,3\n", &table, &error));
  EXPECT_NE(error.find("line 6, column 1 ('a'): 'x' is not a number"), std::string::npos) << error;
  EXPECT_FALSE(ReadText("# c\na,b,c\n1,2\n", &table, &error));
  EXPECT_NE(error.find("line 3 has 2 fields, expected 3 as in line 2"), std::string::npos) << error;
}

TEST_F(CsvIoTest, AcceptsCrlfByteOrderMarkAndNoFinalNewline) {
  CsvTable table;
  std::string error;
  ASSERT_TRUE(ReadText("time,value\r\n0,1.5\r\n1,2.5\r\n", &table, &error)) << error;
  EXPECT_EQ(table.header, (std::vector<std::string>{"time", "value"}));
  EXPECT_EQ(table.columns, (std::vector<std::vector<double>>{{0, 1}, {1.5, 2.5}}));

  ASSERT_TRUE(ReadText("\xEF\xBB\xBFtime,value\r\n0,1.5\r\n1,2.5", &table, &error)) << error;
  EXPECT_EQ(table.header, (std::vector<std::string>{"time", "value"}));
  EXPECT_EQ(table.columns[1], (std::vector<double>{1.5, 2.5}));

  EXPECT_FALSE(ReadText("a,b\r\n1,2\r\n3,q\r\n", &table, &error));
  EXPECT_NE(error.find("line 3, column 2 ('b'): 'q' is not a number"), std::string::npos)
      << error;  // the '\r' is not part of the field
}

TEST_F(CsvIoTest, AcceptsSemicolonTabAndWhitespaceSeparators) {
  const std::vector<std::vector<double>> expected = {{0, 1}, {1.5, -2.5}};
  CsvTable table;
  std::string error;
  ASSERT_TRUE(ReadText("time;value\n0;1.5\n1;-2.5\n", &table, &error)) << error;
  EXPECT_EQ(table.header, (std::vector<std::string>{"time", "value"}));
  EXPECT_EQ(table.columns, expected);
  ASSERT_TRUE(ReadText("time\tvalue\n0\t1.5\n1\t-2.5\n", &table, &error)) << error;
  EXPECT_EQ(table.header, (std::vector<std::string>{"time", "value"}));
  EXPECT_EQ(table.columns, expected);
  ASSERT_TRUE(ReadText("  time   value\n0  1.5\n  1 -2.5  \n", &table, &error)) << error;
  EXPECT_EQ(table.header, (std::vector<std::string>{"time", "value"}));
  EXPECT_EQ(table.columns, expected);
  ASSERT_TRUE(ReadText("drive end (g)\n0.5\n-0.25\n", &table, &error)) << error;
  EXPECT_EQ(table.header, (std::vector<std::string>{"drive end (g)"}));
  EXPECT_EQ(table.columns, (std::vector<std::vector<double>>{{0.5, -0.25}}));
  // A decimal comma is an error, not a silent misreading.
  EXPECT_FALSE(ReadText("a;b\n1,5;2\n", &table, &error));
  EXPECT_NE(error.find("'1,5' is not a number"), std::string::npos) << error;
}

TEST_F(CsvIoTest, NanAndInfAreParsedAndCounted) {
  CsvTable table;
  std::string error;
  ASSERT_TRUE(ReadText("x,y\n1,2\n3,nan\n-inf,Infinity\nNaN,+inf\n", &table, &error)) << error;
  ASSERT_EQ(table.num_rows(), 4u);
  EXPECT_TRUE(std::isnan(table.columns[1][1]));
  EXPECT_EQ(table.columns[0][2], -std::numeric_limits<double>::infinity());
  EXPECT_EQ(table.columns[1][2], std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(table.columns[0][3]));
  EXPECT_EQ(table.columns[1][3], std::numeric_limits<double>::infinity());
  EXPECT_EQ(table.non_finite_count, 5u);
  EXPECT_EQ(table.first_non_finite_line, 3u);
  EXPECT_EQ(table.first_non_finite_column, 2u);

  ASSERT_TRUE(ReadText("x\n1\n2\n", &table, &error)) << error;
  EXPECT_EQ(table.non_finite_count, 0u);
  EXPECT_EQ(table.first_non_finite_line, 0u);
}

TEST_F(CsvIoTest, EmptyCommentOnlyHeaderOnlyMissingAndDirectoryAreErrors) {
  CsvTable table;
  std::string error;
  EXPECT_FALSE(ReadText("", &table, &error));
  EXPECT_NE(error.find(Path("input.csv")), std::string::npos) << error;
  EXPECT_NE(error.find("the file is empty"), std::string::npos) << error;

  EXPECT_FALSE(ReadText("# only a comment\n\n  \n", &table, &error));
  EXPECT_NE(error.find("only blank or '#' comment lines"), std::string::npos) << error;

  EXPECT_FALSE(ReadText("# c\ntime,value\n", &table, &error));
  EXPECT_NE(error.find("has a header (line 2) but no data rows"), std::string::npos) << error;

  const std::string missing = Path("missing.csv");
  EXPECT_FALSE(ReadCsv(missing, &table, &error));
  EXPECT_NE(error.find(missing), std::string::npos) << error;
  EXPECT_NE(error.find("No such file or directory"), std::string::npos) << error;

  EXPECT_FALSE(ReadCsv(dir_, &table, &error));
  EXPECT_NE(error.find("directory"), std::string::npos) << error;
}

}  // namespace
}  // namespace bearingcal
