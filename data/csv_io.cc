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

struct ContentLine {
  size_t number;  // 1-based physical line number
  std::string_view text;
};

bool ReadWholeFile(const std::string& path, std::string* content, std::string* problem) {
  // Never opened: a directory, a FIFO (opening one blocks), a device (/dev/zero never ends).
  if (std::string why = InputFileProblem(path); !why.empty()) {
    *problem = why == "it is a directory, not a file" ? "it is a directory, not a CSV file" : why;
    return false;
  }
  std::unique_ptr<FILE, FileCloser> file(std::fopen(path.c_str(), "rb"));
  if (file == nullptr) {
    *problem = ErrnoText(errno);
    return false;
  }
  content->clear();
  char buffer[1 << 16];
  size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof(buffer), file.get())) > 0) content->append(buffer, n);
  if (std::ferror(file.get())) {
    *problem = "read error: " + ErrnoText(errno);
    return false;
  }
  return true;
}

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
  bool all_numeric = !table.header.empty();
  for (size_t c = 0; c < table.header.size(); ++c) {
    const std::string problem = HeaderNameProblem(table.header[c]);
    if (!problem.empty()) {
      return Fail(error, context + "header name " + std::to_string(c + 1) + " " +
                             Quoted(table.header[c]) + " " + problem);
    }
    double ignored = 0.0;
    if (!ParseNumber(table.header[c], &ignored)) all_numeric = false;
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
  TempFileWriter temp(path + ".tmp." + std::to_string(getpid()));
  std::string problem;
  if (!temp.Open(&problem)) return Fail(error, context + problem);
  std::string buffer;
  buffer.reserve(kWriteChunkBytes + 4096);
  for (size_t c = 0; c < table.header.size(); ++c) {
    if (c > 0) buffer += ',';
    buffer += table.header[c];
  }
  if (!table.header.empty()) buffer += '\n';
  for (size_t r = 0; r < rows; ++r) {
    for (size_t c = 0; c < table.columns.size(); ++c) {
      if (c > 0) buffer += ',';
      AppendNumber(table.columns[c][r], &buffer);
    }
    buffer += '\n';
    if (buffer.size() >= kWriteChunkBytes) {
      if (!temp.Write(buffer, &problem)) return Fail(error, context + problem);
      buffer.clear();
    }
  }
  if (!temp.Write(buffer, &problem) || !temp.Commit(path, &problem)) {
    return Fail(error, context + problem);
  }
  SyncDirectoryBestEffort(path);
  return true;
}

bool ReadCsv(const std::string& path, CsvTable* table, std::string* error) {
  const std::string context = "cannot read " + QuotePath(path) + ": ";
  if (table == nullptr) return Fail(error, context + "no output table given");
  std::string content;
  std::string problem;
  if (!ReadWholeFile(path, &content, &problem)) return Fail(error, context + problem);
  std::string_view text(content);
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // UTF-8 byte-order mark
  if (text.empty()) return Fail(error, context + "the file is empty");

  std::vector<ContentLine> lines;
  size_t number = 0;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    ++number;
    const std::string_view trimmed = Trim(line);
    if (!trimmed.empty() && trimmed.front() != '#') lines.push_back({number, line});
    start = end + 1;
  }
  if (lines.empty()) {
    return Fail(error, context + "the file has no data, only blank or '#' comment lines");
  }

  const SplitRule rule =
      DetectSeparator(lines[0].text, lines.size() > 1 ? lines[1].text : std::string_view());
  std::vector<std::string_view> first = SplitFields(lines[0].text, rule);
  bool has_header = false;
  for (std::string_view field : first) {
    double ignored = 0.0;
    if (!ParseNumber(field, &ignored)) has_header = true;
  }
  // A single space-separated column whose name has spaces ("drive end g" over "0.5").
  if (has_header && rule.kind == Separator::kWhitespace && lines.size() > 1 &&
      SplitFields(lines[1].text, rule).size() == 1) {
    first = {Trim(lines[0].text)};
  }

  CsvTable result;
  const size_t num_columns = first.size();
  // The reader's resource budget (docs/errors.md, "Resource limits"): a 1 MiB line of 500k
  // one-byte fields cost 0.4 s and 64 MB; recordings have channels in columns, a few dozen at
  // most.
  if (num_columns > kMaxCsvColumns) {
    return Fail(error, context + "line " + std::to_string(lines[0].number) + " has " +
                           std::to_string(num_columns) + " columns, over the limit of " +
                           std::to_string(kMaxCsvColumns) +
                           " (a recording has one column per channel and one row per sample; "
                           "is the file transposed, or not a recording?)");
  }
  if (has_header) {
    for (std::string_view field : first) result.header.emplace_back(Unquote(field));
  }
  result.columns.assign(num_columns, {});
  for (auto& column : result.columns) column.reserve(lines.size());
  auto column_label = [&](size_t c) {
    std::string label = "column " + std::to_string(c + 1);
    if (has_header) label += " (" + Quoted(result.header[c]) + ")";
    return label;
  };

  for (size_t i = has_header ? 1 : 0; i < lines.size(); ++i) {
    const ContentLine& line = lines[i];
    const std::vector<std::string_view> fields = i == 0 ? first : SplitFields(line.text, rule);
    const std::string where = context + "line " + std::to_string(line.number);
    if (fields.size() != num_columns) {
      return Fail(error, where + " has " + std::to_string(fields.size()) + " fields, expected " +
                             std::to_string(num_columns) + " as in line " +
                             std::to_string(lines[0].number));
    }
    for (size_t c = 0; c < num_columns; ++c) {
      double value = 0.0;
      bool out_of_range = false;
      if (!ParseNumber(fields[c], &value, &out_of_range)) {
        const std::string field = Shorten(Trim(fields[c]));
        if (field.empty()) return Fail(error, where + ", " + column_label(c) + ": empty field");
        if (out_of_range) {
          return Fail(error, where + ", " + column_label(c) + ": " + Quoted(field) +
                                 " is outside the range of a double");
        }
        return Fail(error,
                    where + ", " + column_label(c) + ": " + Quoted(field) + " is not a number");
      }
      if (!std::isfinite(value)) {
        if (result.non_finite_count == 0) {
          result.first_non_finite_line = line.number;
          result.first_non_finite_column = c + 1;
        }
        ++result.non_finite_count;
      }
      result.columns[c].push_back(value);
    }
  }
  if (result.columns.front().empty()) {
    return Fail(error, context + "the file has a header (line " + std::to_string(lines[0].number) +
                           ") but no data rows");
  }
  *table = std::move(result);
  return true;
}

}  // namespace bearingcal
