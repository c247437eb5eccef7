#include "data/csv_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <string_view>
#include <system_error>
#include <utility>

#include "base/error.h"
#include "data/file_util.h"

namespace bearingcal {
namespace {

constexpr size_t kWriteChunkBytes = 1 << 20;
constexpr size_t kMaxFieldInMessage = 40;

std::string Quoted(std::string_view text) { return "'" + std::string(text) + "'"; }

std::string ErrnoText(int errnum) { return std::strerror(errnum); }

bool IsBlank(char c) { return c == ' ' || c == '\t'; }

std::string_view Trim(std::string_view text) {
  while (!text.empty() && IsBlank(text.front())) text.remove_prefix(1);
  while (!text.empty() && IsBlank(text.back())) text.remove_suffix(1);
  return text;
}

// Parses a whole field as a double. False if it is not a number or is out of range
// (*out_of_range then says which).
bool ParseNumber(std::string_view field, double* value, bool* out_of_range = nullptr) {
  if (out_of_range != nullptr) *out_of_range = false;
  field = Trim(field);
  if (field.size() >= 2 && field[0] == '+' && field[1] != '-' && field[1] != '+') {
    field.remove_prefix(1);  // std::from_chars does not take a leading '+'
  }
  if (field.empty()) return false;
  const char* begin = field.data();
  const char* end = begin + field.size();
  const std::from_chars_result result = std::from_chars(begin, end, *value);
  if (result.ec == std::errc::result_out_of_range && result.ptr == end) {
    if (out_of_range != nullptr) *out_of_range = true;
    return false;
  }
  return result.ec == std::errc() && result.ptr == end;
}

// How fields of a line are separated.
enum class Separator { kChar, kWhitespace };

struct SplitRule {
  Separator kind = Separator::kChar;
  char separator = ',';
};

std::vector<std::string_view> SplitFields(std::string_view line, const SplitRule& rule) {
  std::vector<std::string_view> fields;
  if (rule.kind == Separator::kWhitespace) {
    size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && IsBlank(line[i])) ++i;
      if (i == line.size()) break;
      const size_t start = i;
      while (i < line.size() && !IsBlank(line[i])) ++i;
      fields.push_back(line.substr(start, i - start));
    }
    return fields;
  }
  size_t start = 0;
  while (true) {
    const size_t next = line.find(rule.separator, start);
    if (next == std::string_view::npos) {
      fields.push_back(Trim(line.substr(start)));
      break;
    }
    fields.push_back(Trim(line.substr(start, next - start)));
    start = next + 1;
  }
  return fields;
}

SplitRule DetectSeparator(std::string_view first, std::string_view second) {
  for (char c : {';', '\t', ','}) {
    if (first.find(c) != std::string_view::npos || second.find(c) != std::string_view::npos) {
      return {Separator::kChar, c};
    }
  }
  return {Separator::kWhitespace, ' '};
}

std::string_view Unquote(std::string_view field) {
  if (field.size() >= 2 && field.front() == '"' && field.back() == '"') {
    return field.substr(1, field.size() - 2);
  }
  return field;
}

std::string Shorten(std::string_view field) {
  if (field.size() <= kMaxFieldInMessage) return std::string(field);
  return std::string(field.substr(0, kMaxFieldInMessage)) + "...";
}

struct FileCloser {
  void operator()(FILE* file) const {
    if (file != nullptr) std::fclose(file);
  }
};

constexpr size_t kReadChunkBytes = 1 << 20;

// A file's physical lines, read a chunk at a time: each Next gives the 1-based line number, the
// byte offset where the line starts and its text without the '\n' and a trailing '\r' (valid
// until the next call). A UTF-8 byte-order mark at the start of the file is skipped.
class LineSource {
 public:
  // Never opened: a directory, a FIFO (opening one blocks), a device (/dev/zero never ends).
  bool Open(const std::string& path, uint64_t offset, size_t line_number, std::string* problem) {
    if (std::string why = InputFileProblem(path); !why.empty()) {
      *problem = why == "it is a directory, not a file" ? "it is a directory, not a CSV file" : why;
      return false;
    }
    file_.reset(std::fopen(path.c_str(), "rb"));
    if (file_ == nullptr) {
      *problem = ErrnoText(errno);
      return false;
    }
    if (offset > 0 && fseeko(file_.get(), static_cast<off_t>(offset), SEEK_SET) != 0) {
      *problem = "seek error: " + ErrnoText(errno);
      return false;
    }
    base_ = offset;
    number_ = line_number;
    at_start_ = offset == 0;
    return true;
  }
  // True if the file held nothing but (at most) a byte-order mark; valid once Next returned false.
  bool empty() const { return total_bytes_ <= bom_bytes_; }

  // False at the end of the file, or on a read error (*problem then says so).
  bool Next(size_t* number, uint64_t* offset, std::string_view* line, std::string* problem) {
    size_t end = buffer_.find('\n', pos_);
    while (end == std::string::npos && !eof_) {
      if (!Fill(problem)) return false;
      end = buffer_.find('\n', pos_);
    }
    if (pos_ >= buffer_.size()) return false;  // the end (a final '\n' ends the last line)
    if (end == std::string::npos) end = buffer_.size();
    std::string_view text(buffer_.data() + pos_, end - pos_);
    if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
    *number = ++number_;
    *offset = base_ + pos_;
    *line = text;
    pos_ = std::min(end + 1, buffer_.size());
    return true;
  }

 private:
  bool Fill(std::string* problem) {
    buffer_.erase(0, pos_);
    base_ += pos_;
    pos_ = 0;
    const size_t old = buffer_.size();
    buffer_.resize(old + kReadChunkBytes);
    const size_t n = std::fread(&buffer_[old], 1, kReadChunkBytes, file_.get());
    buffer_.resize(old + n);
    if (std::ferror(file_.get())) {
      *problem = "read error: " + ErrnoText(errno);
      return false;
    }
    if (n < kReadChunkBytes) eof_ = true;
    total_bytes_ += n;
    if (at_start_) {
      at_start_ = false;
      if (buffer_.compare(0, 3, "\xEF\xBB\xBF") == 0) {  // UTF-8 byte-order mark
        pos_ = 3;
        bom_bytes_ = 3;
      }
    }
    return true;
  }

  std::unique_ptr<FILE, FileCloser> file_;
  std::string buffer_;
  size_t pos_ = 0;
  uint64_t base_ = 0;  // file offset of buffer_[0]
  size_t number_ = 0;
  uint64_t total_bytes_ = 0, bom_bytes_ = 0;
  bool eof_ = false;
  bool at_start_ = true;
};

// ---------------------------------------------------------------------------------------------
// Writing.

void AppendNumber(double value, std::string* out) {
  char buffer[64];
  const std::to_chars_result result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out->append(buffer, result.ptr);
}

// Why a header name cannot be written, or "" if it can.
std::string HeaderNameProblem(const std::string& name) {
  if (name.empty()) return "is empty";
  if (IsBlank(name.front()) || IsBlank(name.back())) return "has leading or trailing spaces";
  if (name.front() == '#') return "starts with '#' (a comment line)";
  for (char c : name) {
    if (c == ',' || c == ';' || c == '\t' || c == '"' || c == '\n' || c == '\r') {
      return "contains a separator, a quote or a line break";
    }
  }
  return "";
}

class TempFileWriter {
 public:
  explicit TempFileWriter(std::string path) : path_(std::move(path)) {}
  ~TempFileWriter() {
    if (file_ != nullptr) std::fclose(file_);
    if (!committed_) unlink(path_.c_str());
  }
  TempFileWriter(const TempFileWriter&) = delete;
  TempFileWriter& operator=(const TempFileWriter&) = delete;

  bool Open(std::string* problem) {
    file_ = std::fopen(path_.c_str(), "wb");
    if (file_ == nullptr) {
      *problem = "cannot create temporary file " + Quoted(path_) + ": " + ErrnoText(errno);
      return false;
    }
    return true;
  }
  bool Write(const std::string& data, std::string* problem) {
    if (std::fwrite(data.data(), 1, data.size(), file_) != data.size()) {
      *problem = "writing " + Quoted(path_) + " failed: " + ErrnoText(errno);
      return false;
    }
    return true;
  }
  // Flushes to disk, closes and renames over `destination`.
  bool Commit(const std::string& destination, std::string* problem) {
    if (std::fflush(file_) != 0 || fsync(fileno(file_)) != 0) {
      *problem = "writing " + Quoted(path_) + " failed: " + ErrnoText(errno);
      return false;
    }
    FILE* file = file_;
    file_ = nullptr;
    if (std::fclose(file) != 0) {
      *problem = "closing " + Quoted(path_) + " failed: " + ErrnoText(errno);
      return false;
    }
    if (std::rename(path_.c_str(), destination.c_str()) != 0) {
      *problem = "cannot rename " + Quoted(path_) + " to it: " + ErrnoText(errno);
      return false;
    }
    committed_ = true;
    return true;
  }

 private:
  std::string path_;
  FILE* file_ = nullptr;
  bool committed_ = false;
};

void SyncDirectoryBestEffort(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const std::string directory =
      slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  const int fd = open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  fsync(fd);
  close(fd);
}

}  // namespace

int CsvTable::ColumnIndex(const std::string& name) const {
  const auto it = std::find(header.begin(), header.end(), name);
  return it == header.end() ? -1 : static_cast<int>(it - header.begin());
}

struct CsvStreamWriter::State {
  std::string path, context;
  size_t num_columns = 0;
  size_t rows = 0;
  std::unique_ptr<TempFileWriter> temp;
  std::string buffer;
};

CsvStreamWriter::CsvStreamWriter() = default;
CsvStreamWriter::~CsvStreamWriter() = default;  // ~TempFileWriter removes an uncommitted file

void CsvStreamWriter::Abandon() { state_.reset(); }

bool CsvStreamWriter::Open(const std::string& path, const std::vector<std::string>& header,
                           size_t num_columns, std::string* error) {
  state_.reset();
  const std::string context = "cannot write " + Quoted(path) + ": ";
  if (path.empty()) return Fail(error, "cannot write a CSV file: empty path");
  if (num_columns == 0) return Fail(error, context + "the table has no columns");
  if (!header.empty() && header.size() != num_columns) {
    return Fail(error, context + "the header has " + std::to_string(header.size()) +
                           " names for " + std::to_string(num_columns) + " columns");
  }
  bool all_numeric = !header.empty();
  for (size_t c = 0; c < header.size(); ++c) {
    const std::string problem = HeaderNameProblem(header[c]);
    if (!problem.empty()) {
      return Fail(error, context + "header name " + std::to_string(c + 1) + " " +
                             Quoted(header[c]) + " " + problem);
    }
    double ignored = 0.0;
    if (!ParseNumber(header[c], &ignored)) all_numeric = false;
  }
  if (all_numeric) {
    return Fail(error, context +
                           "every header name is a number; the header would read back "
                           "as a data row");
  }
  // Never replaced: a FIFO or device at `path` (the temporary is renamed over it), nor written
  // under a name that cannot be. A directory is left to the rename, which fails on it.
  struct stat st;
  const bool is_directory = stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
  if (const std::string why = OutputFileProblem(path); !why.empty() && !is_directory) {
    return Fail(error, "cannot write " + QuotePath(path) + ": " + why);
  }
  auto state = std::make_unique<State>();
  state->path = path;
  state->context = context;
  state->num_columns = num_columns;
  state->temp = std::make_unique<TempFileWriter>(path + ".tmp." + std::to_string(getpid()));
  std::string problem;
  if (!state->temp->Open(&problem)) return Fail(error, context + problem);
  state->buffer.reserve(kWriteChunkBytes + 4096);
  for (size_t c = 0; c < header.size(); ++c) {
    if (c > 0) state->buffer += ',';
    state->buffer += header[c];
  }
  if (!header.empty()) state->buffer += '\n';
  state_ = std::move(state);
  return true;
}

bool CsvStreamWriter::AppendRows(const double* const* columns, size_t rows, std::string* error) {
  if (state_ == nullptr) return Fail(error, "cannot write a CSV file: the writer is not open");
  State& st = *state_;
  std::string problem;
  for (size_t r = 0; r < rows; ++r) {
    for (size_t c = 0; c < st.num_columns; ++c) {
      if (c > 0) st.buffer += ',';
      AppendNumber(columns[c][r], &st.buffer);
    }
    st.buffer += '\n';
    if (st.buffer.size() >= kWriteChunkBytes) {
      if (!st.temp->Write(st.buffer, &problem)) {
        const std::string context = st.context;
        state_.reset();
        return Fail(error, context + problem);
      }
      st.buffer.clear();
    }
  }
  st.rows += rows;
  return true;
}

bool CsvStreamWriter::Commit(std::string* error) {
  if (state_ == nullptr) return Fail(error, "cannot write a CSV file: the writer is not open");
  std::unique_ptr<State> state = std::move(state_);
  if (state->rows == 0) return Fail(error, state->context + "the table has no rows");
  std::string problem;
  if (!state->temp->Write(state->buffer, &problem) || !state->temp->Commit(state->path, &problem)) {
    return Fail(error, state->context + problem);
  }
  SyncDirectoryBestEffort(state->path);
  return true;
}

bool WriteCsv(const std::string& path, const CsvTable& table, std::string* error) {
  const std::string context = "cannot write " + Quoted(path) + ": ";
  if (path.empty()) return Fail(error, "cannot write a CSV file: empty path");
  if (table.columns.empty()) return Fail(error, context + "the table has no columns");
  if (!table.header.empty() && table.header.size() != table.columns.size()) {
    return Fail(error, context + "the header has " + std::to_string(table.header.size()) +
                           " names for " + std::to_string(table.columns.size()) + " columns");
  }
  const size_t rows = table.columns.front().size();
  if (rows == 0) return Fail(error, context + "the table has no rows");
  for (size_t c = 0; c < table.columns.size(); ++c) {
    if (table.columns[c].size() != rows) {
      const std::string name =
          table.header.empty() ? std::string() : " (" + Quoted(table.header[c]) + ")";
      return Fail(error, context + "column " + std::to_string(c + 1) + name + " has " +
                             std::to_string(table.columns[c].size()) + " rows, column 1 has " +
                             std::to_string(rows));
    }
  }
  CsvStreamWriter writer;
  if (!writer.Open(path, table.header, table.columns.size(), error)) return false;
  std::vector<const double*> columns;
  for (const std::vector<double>& column : table.columns) columns.push_back(column.data());
  return writer.AppendRows(columns.data(), rows, error) && writer.Commit(error);
}

namespace {

// What the first two content lines of a CSV file say about all of it.
struct CsvShape {
  SplitRule rule;
  bool has_header = false;
  std::vector<std::string> header;
  size_t num_columns = 0;
  size_t first_line = 0;  // the first content line's number
};

struct NonFiniteFields {
  size_t count = 0, first_line = 0, first_column = 0;
};

// Called with each data row: its line number, the byte offset of its line and its values.
using CsvRowFn = std::function<void(size_t line, uint64_t offset, const double* values)>;

bool IsContent(std::string_view line) {
  const std::string_view trimmed = Trim(line);
  return !trimmed.empty() && trimmed.front() != '#';
}

std::string ColumnLabel(const CsvShape& shape, size_t c) {
  std::string label = "column " + std::to_string(c + 1);
  if (shape.has_header) label += " (" + Quoted(shape.header[c]) + ")";
  return label;
}

// Splits and parses one data line as ReadCsv does; false with ReadCsv's message.
bool ParseDataLine(const std::string& context, const CsvShape& shape, size_t number,
                   std::string_view text, std::vector<double>* values, NonFiniteFields* non_finite,
                   std::string* error) {
  const std::vector<std::string_view> fields = SplitFields(text, shape.rule);
  const std::string where = context + "line " + std::to_string(number);
  if (fields.size() != shape.num_columns) {
    return Fail(error, where + " has " + std::to_string(fields.size()) + " fields, expected " +
                           std::to_string(shape.num_columns) + " as in line " +
                           std::to_string(shape.first_line));
  }
  for (size_t c = 0; c < shape.num_columns; ++c) {
    double value = 0.0;
    bool out_of_range = false;
    if (!ParseNumber(fields[c], &value, &out_of_range)) {
      const std::string field = Shorten(Trim(fields[c]));
      if (field.empty()) return Fail(error, where + ", " + ColumnLabel(shape, c) + ": empty field");
      if (out_of_range) {
        return Fail(error, where + ", " + ColumnLabel(shape, c) + ": " + Quoted(field) +
                               " is outside the range of a double");
      }
      return Fail(error,
                  where + ", " + ColumnLabel(shape, c) + ": " + Quoted(field) + " is not a number");
    }
    if (!std::isfinite(value) && non_finite != nullptr) {
      if (non_finite->count == 0) {
        non_finite->first_line = number;
        non_finite->first_column = c + 1;
      }
      ++non_finite->count;
    }
    (*values)[c] = value;
  }
  return true;
}

// One pass over `path`, a chunk at a time: the shape from the first two content lines, then
// every data row checked and given to on_row. The rules and messages are ReadCsv's (the top of
// csv_io.h).
bool ParseCsvFile(const std::string& path, CsvShape* shape, NonFiniteFields* non_finite,
                  size_t* rows, const CsvRowFn& on_row, std::string* error) {
  const std::string context = "cannot read " + QuotePath(path) + ": ";
  LineSource source;
  std::string problem;
  if (!source.Open(path, 0, 0, &problem)) return Fail(error, context + problem);
  struct Held {
    size_t number = 0;
    uint64_t offset = 0;
    std::string text;
  };
  std::vector<Held> head;  // the first two content lines
  size_t number = 0;
  uint64_t offset = 0;
  std::string_view line;
  while (head.size() < 2 && source.Next(&number, &offset, &line, &problem)) {
    if (IsContent(line)) head.push_back({number, offset, std::string(line)});
  }
  if (!problem.empty()) return Fail(error, context + problem);
  if (head.empty()) {
    if (source.empty()) return Fail(error, context + "the file is empty");
    return Fail(error, context + "the file has no data, only blank or '#' comment lines");
  }
  CsvShape& sh = *shape;
  sh.first_line = head[0].number;
  sh.rule = DetectSeparator(head[0].text, head.size() > 1 ? head[1].text : std::string_view());
  std::vector<std::string_view> first = SplitFields(head[0].text, sh.rule);
  for (std::string_view field : first) {
    double ignored = 0.0;
    if (!ParseNumber(field, &ignored)) sh.has_header = true;
  }
  // A single space-separated column whose name has spaces ("drive end g" over "0.5").
  if (sh.has_header && sh.rule.kind == Separator::kWhitespace && head.size() > 1 &&
      SplitFields(head[1].text, sh.rule).size() == 1) {
    first = {Trim(head[0].text)};
  }
  sh.num_columns = first.size();
  // The reader's resource budget (docs/errors.md, "Resource limits"): a 1 MiB line of 500k
  // one-byte fields cost 0.4 s and 64 MB; recordings have channels in columns, a few dozen at
  // most.
  if (sh.num_columns > kMaxCsvColumns) {
    return Fail(error, context + "line " + std::to_string(sh.first_line) + " has " +
                           std::to_string(sh.num_columns) + " columns, over the limit of " +
                           std::to_string(kMaxCsvColumns) +
                           " (a recording has one column per channel and one row per sample; "
                           "is the file transposed, or not a recording?)");
  }
  if (sh.has_header) {
    for (std::string_view field : first) sh.header.emplace_back(Unquote(field));
  }
  std::vector<double> values(sh.num_columns);
  *rows = 0;
  const auto data_line = [&](size_t n, uint64_t at, std::string_view text) {
    if (!ParseDataLine(context, sh, n, text, &values, non_finite, error)) return false;
    on_row(n, at, values.data());
    ++*rows;
    return true;
  };
  for (size_t i = sh.has_header ? 1 : 0; i < head.size(); ++i) {
    if (!data_line(head[i].number, head[i].offset, head[i].text)) return false;
  }
  while (source.Next(&number, &offset, &line, &problem)) {
    if (IsContent(line) && !data_line(number, offset, line)) return false;
  }
  if (!problem.empty()) return Fail(error, context + problem);
  if (*rows == 0) {
    return Fail(error, context + "the file has a header (line " + std::to_string(sh.first_line) +
                           ") but no data rows");
  }
  return true;
}

// Every this many data rows, CsvBlockReader notes where the row's line starts.
constexpr size_t kCsvCheckpointRows = size_t{1} << 16;

}  // namespace

bool ReadCsv(const std::string& path, CsvTable* table, std::string* error) {
  const std::string context = "cannot read " + QuotePath(path) + ": ";
  if (table == nullptr) return Fail(error, context + "no output table given");
  CsvShape shape;
  NonFiniteFields non_finite;
  size_t rows = 0;
  CsvTable result;
  const CsvRowFn keep = [&](size_t, uint64_t, const double* values) {
    if (result.columns.empty()) result.columns.assign(shape.num_columns, {});
    for (size_t c = 0; c < shape.num_columns; ++c) result.columns[c].push_back(values[c]);
  };
  if (!ParseCsvFile(path, &shape, &non_finite, &rows, keep, error)) return false;
  result.header = shape.header;
  result.non_finite_count = non_finite.count;
  result.first_non_finite_line = non_finite.first_line;
  result.first_non_finite_column = non_finite.first_column;
  *table = std::move(result);
  return true;
}

struct CsvBlockReader::State {
  std::string path;
  CsvShape shape;
  size_t rows = 0;
  std::vector<CsvColumnSummary> summaries;
  NonFiniteFields non_finite;
  struct Checkpoint {
    uint64_t offset;
    size_t line;  // the line's number
  };
  std::vector<Checkpoint> checkpoints;  // of rows 0, kCsvCheckpointRows, 2 kCsvCheckpointRows ...
};

CsvBlockReader::CsvBlockReader() = default;
CsvBlockReader::~CsvBlockReader() = default;

bool CsvBlockReader::Open(const std::string& path, std::string* error) {
  state_.reset();
  auto st = std::make_unique<State>();
  st->path = path;
  std::vector<double> previous;
  size_t row = 0;
  const CsvRowFn summarise = [&](size_t line, uint64_t offset, const double* values) {
    const size_t columns = st->shape.num_columns;
    if (row == 0) {
      st->summaries.assign(columns, CsvColumnSummary());
      previous.assign(values, values + columns);
    }
    if (row % kCsvCheckpointRows == 0) st->checkpoints.push_back({offset, line});
    for (size_t c = 0; c < columns; ++c) {
      CsvColumnSummary& sum = st->summaries[c];
      const double v = values[c];
      if (row == 0) sum.first_value = v;
      sum.last_value = v;
      if (!std::isfinite(v)) {
        if (sum.nan_count + sum.inf_count == 0) sum.first_non_finite_row = row;
        ++(std::isnan(v) ? sum.nan_count : sum.inf_count);
      } else if (row > 0 && std::isfinite(previous[c])) {
        const double step = v - previous[c];
        if (!sum.has_steps || step < sum.min_step) {
          sum.min_step = step;
          sum.min_step_row = row - 1;
        }
        if (!sum.has_steps || step > sum.max_step) {
          sum.max_step = step;
          sum.max_step_row = row - 1;
        }
        sum.has_steps = true;
      }
      previous[c] = v;
    }
    ++row;
  };
  if (!ParseCsvFile(path, &st->shape, &st->non_finite, &st->rows, summarise, error)) return false;
  state_ = std::move(st);
  return true;
}

const std::vector<std::string>& CsvBlockReader::header() const { return state_->shape.header; }
size_t CsvBlockReader::num_columns() const { return state_->shape.num_columns; }
size_t CsvBlockReader::num_rows() const { return state_->rows; }
const CsvColumnSummary& CsvBlockReader::summary(size_t column) const {
  return state_->summaries.at(column);
}
size_t CsvBlockReader::non_finite_count() const { return state_->non_finite.count; }
size_t CsvBlockReader::first_non_finite_line() const { return state_->non_finite.first_line; }
size_t CsvBlockReader::first_non_finite_column() const { return state_->non_finite.first_column; }

bool CsvBlockReader::ReadColumn(size_t column, size_t first_row, size_t count,
                                std::vector<double>* values, std::string* error) const {
  if (state_ == nullptr) return Fail(error, "cannot read a CSV file: the reader is not open");
  const State& st = *state_;
  const std::string context = "cannot read " + QuotePath(st.path) + ": ";
  if (column >= st.shape.num_columns || first_row > st.rows || count > st.rows - first_row) {
    return Fail(error, context + "internal: rows " + std::to_string(first_row) + " + " +
                           std::to_string(count) + " of column " + std::to_string(column + 1) +
                           " are not in its " + std::to_string(st.rows) + " rows");
  }
  values->clear();
  if (count == 0) return true;
  values->reserve(count);
  const size_t k = first_row / kCsvCheckpointRows;
  const State::Checkpoint& at = st.checkpoints[k];
  LineSource source;
  std::string problem;
  if (!source.Open(st.path, at.offset, at.line - 1, &problem)) return Fail(error, context + problem);
  size_t row = k * kCsvCheckpointRows;
  size_t number = 0;
  uint64_t offset = 0;
  std::string_view line;
  std::vector<double> fields(st.shape.num_columns);
  while (values->size() < count && source.Next(&number, &offset, &line, &problem)) {
    if (!IsContent(line)) continue;
    if (row++ < first_row) continue;
    if (!ParseDataLine(context, st.shape, number, line, &fields, nullptr, &problem)) {
      return Fail(error, problem + " (the file changed since it was opened?)");
    }
    values->push_back(fields[column]);
  }
  if (!problem.empty()) return Fail(error, context + problem);
  if (values->size() != count) {
    return Fail(error, context + "it ended after " + std::to_string(row) + " of its " +
                           std::to_string(st.rows) + " rows (the file changed since it was opened?)");
  }
  return true;
}

}  // namespace bearingcal
