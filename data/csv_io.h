// Reading and writing numeric tables as CSV text (simulated signals, spectra, fit results).
//
// Format written by WriteCsv: one header line of column names, then one line per row, fields
// separated by ',' and lines ended by '\n'. Numbers are written in the shortest form that reads
// back to the identical double (std::to_chars), so a write/read round trip is bit-exact; NaN and
// infinities are written as "nan", "inf" and "-inf".
//
//   time_s,drive_end_g
//   0,0.008527844311377245
//   8.333333333333333e-05,-0.0213
//
// Format read by ReadCsv (a superset, for files from spreadsheets, numpy or pandas):
//   - '#' lines (after optional spaces) and blank lines are skipped anywhere; so a numpy
//     "# a,b" header is a comment and gives no column names.
//   - The first remaining line is a header if any of its fields is not a number; surrounding
//     double quotes of header fields are removed ("time","value"). Otherwise it is data and the
//     table has no header. Quoted data fields are not supported.
//   - Separator, from the first two remaining lines: ';' if either has one, else tab, else ',',
//     else runs of spaces. Spaces around fields are ignored. A UTF-8 byte-order mark, CRLF line
//     ends and a missing final newline are accepted. Decimal commas are not.
//   - Numbers: decimal or exponent notation with optional sign ("-1.5e-3", "+2", ".5");
//     "nan", "inf", "infinity" in any case, with optional sign. Values outside the range of a
//     double (e.g. 1e400) are errors, not infinities.
//   - Every data row must have as many fields as the first line.
//
// Errors name the file and, for a bad field, the line (1-based, counting every physical line)
// and the column (1-based, with its header name): a non-numeric or empty field, a ragged row, an
// empty file, a file with no data rows. WriteCsv is atomic: it writes "<path>.tmp.<pid>", flushes
// it to disk and renames it over `path`; on any failure the temporary file is removed and `path`
// is untouched.
//
// Example:
//   CsvTable table;
//   table.header = {"time_s", "drive_end_g"};
//   table.columns = {times, samples};
//   std::string error;
//   if (!WriteCsv("out/sim.csv", table, &error)) std::cerr << error << "\n";
//   CsvTable back;
//   if (!ReadCsv("out/sim.csv", &back, &error)) std::cerr << error << "\n";
//   const std::vector<double>& g = back.columns[back.ColumnIndex("drive_end_g")];
//   if (back.non_finite_count > 0) { /* NaN or Inf at back.first_non_finite_line ... */ }
#ifndef BEARINGCAL_DATA_CSV_IO_H_
#define BEARINGCAL_DATA_CSV_IO_H_

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace bearingcal {

// A numeric table stored by column: columns[c][r] is row r of column c.
struct CsvTable {
  // Column names; empty if the file has no header line (WriteCsv then writes none).
  std::vector<std::string> header;
  std::vector<std::vector<double>> columns;

  // Set by ReadCsv (ignored by WriteCsv): how many fields were NaN or ±Inf, and the 1-based line
  // and column of the first of them (0 if there are none). The caller decides what to do.
  size_t non_finite_count = 0;
  size_t first_non_finite_line = 0;
  size_t first_non_finite_column = 0;

  // Number of rows (of the first column; 0 if there are no columns).
  size_t num_rows() const { return columns.empty() ? 0 : columns.front().size(); }
  // Index of the first column named `name` in header, or -1 if there is none.
  int ColumnIndex(const std::string& name) const;
};

// Writes the table (see the top of this file), atomically. Errors (nothing is written): no
// columns, no rows, columns of different lengths, a header of a different size than columns,
// a header name that is empty, has surrounding spaces, starts with '#' or contains ',', ';',
// tab, '"' or a line break, a header whose names are all numbers (it would read back as data),
// a directory that does not exist or is not writable, a failed write (e.g. disk full).
bool WriteCsv(const std::string& path, const CsvTable& table, std::string* error);

// WriteCsv for a table given a block of rows at a time, so that it need not be held: the same
// bytes as WriteCsv of the whole table, the same refusals (a table that has no rows at Commit),
// atomic the same way. Open checks the header (empty: none) of `num_columns` columns and creates
// the temporary file; AppendRows gives rows in order (row r of column c is columns[c][r]);
// Commit flushes the file and renames it over `path`. On any failure, on Abandon and on
// destruction before Commit the temporary file is removed; after a failure every call fails.
class CsvStreamWriter {
 public:
  CsvStreamWriter();
  ~CsvStreamWriter();
  CsvStreamWriter(const CsvStreamWriter&) = delete;
  CsvStreamWriter& operator=(const CsvStreamWriter&) = delete;

  bool Open(const std::string& path, const std::vector<std::string>& header, size_t num_columns,
            std::string* error);
  bool AppendRows(const double* const* columns, size_t rows, std::string* error);
  bool Commit(std::string* error);
  void Abandon();

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// The most columns ReadCsv takes; a wider table is refused before any column is filled, so that
// a file under 1 MiB is read or refused within the readers' budget (docs/errors.md, "Resource
// limits").
inline constexpr size_t kMaxCsvColumns = 1024;

// Reads a numeric CSV file (see the top of this file) into *table, replacing its contents.
// *table is left unchanged on failure.
bool ReadCsv(const std::string& path, CsvTable* table, std::string* error);

// What CsvBlockReader::Open learns of one column without keeping its values.
struct CsvColumnSummary {
  size_t nan_count = 0, inf_count = 0;
  size_t first_non_finite_row = 0;  // 0-based data row of the first NaN or ±Inf, if any
  double first_value = 0.0, last_value = 0.0;
  // The differences of consecutive finite values (a time axis' steps): the smallest and the
  // largest, each with the 0-based data row it starts from (the first such row).
  bool has_steps = false;
  double min_step = 0.0, max_step = 0.0;
  size_t min_step_row = 0, max_step_row = 0;
};

// A CSV file read in parts, for a record too long to hold: Open makes one pass, a chunk at a
// time, that checks every line as ReadCsv does (the same rules and messages, with file, line and
// column) and counts and summarises the rows, keeping no values but where every 65536th row
// starts; ReadColumn then reads rows first_row … first_row + count − 1 of one column from the
// nearest such row. Memory: the rows asked for. A file changed between the two is an error.
class CsvBlockReader {
 public:
  CsvBlockReader();
  ~CsvBlockReader();
  CsvBlockReader(const CsvBlockReader&) = delete;
  CsvBlockReader& operator=(const CsvBlockReader&) = delete;

  bool Open(const std::string& path, std::string* error);
  // After a successful Open:
  const std::vector<std::string>& header() const;  // empty without a header line
  size_t num_columns() const;
  size_t num_rows() const;
  const CsvColumnSummary& summary(size_t column) const;
  // As CsvTable's fields of the same names.
  size_t non_finite_count() const;
  size_t first_non_finite_line() const;
  size_t first_non_finite_column() const;
  bool ReadColumn(size_t column, size_t first_row, size_t count, std::vector<double>* values,
                  std::string* error) const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace bearingcal

#endif  // BEARINGCAL_DATA_CSV_IO_H_
