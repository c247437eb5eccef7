#include "data/yaml_config.h"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>
#include <sstream>
#include <system_error>
#include <unordered_map>
#include <utility>

#include "data/file_util.h"

namespace bearingcal {

struct YamlMap::Record {
  std::set<std::string> read;         // Keys whose value was read (or rejected) by a Get*.
  std::vector<std::string> queried;   // Every key name asked about, in first-query order.
  std::set<std::string> queried_set;  // The same, for lookup.
  std::set<std::string> length_stems;
  std::set<std::string> duplicates_reported;
  std::map<std::string, std::shared_ptr<Record>> children;  // By key, or "key[i]" for lists.
  // The map's scalar keys, built on the first Find: each occurrence's value and position, in
  // document order. A loader asks a map for 10-40 keys; a scan of yaml-cpp's node list per
  // question (each step allocating Node handles) was a tenth of fuzz_yaml's time.
  struct Occurrence {
    YAML::Node value;
    int line = -1;
    int column = -1;
  };
  bool indexed = false;
  std::unordered_map<std::string, std::vector<Occurrence>> index;
};

struct YamlMap::Entry {
  YAML::Node value;
  int key_line = -1;
  int key_column = -1;
  int value_line = -1;
  int value_column = -1;
  std::vector<int> duplicate_lines;  // 0-based lines of the later occurrences of the key.
};

namespace {

namespace fs = std::filesystem;

// "FILE:LINE:COL" from 0-based line and column; parts that are unknown (< 0) are left out.
std::string Loc(const std::string& file, int line, int column) {
  if (line < 0) return file;
  std::string s = file + ":" + std::to_string(line + 1);
  if (column >= 0) s += ":" + std::to_string(column + 1);
  return s;
}

std::string HintSuffix(const std::string& hint) { return hint.empty() ? "" : " (" + hint + ")"; }

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string Trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

// A scalar as shown in messages: quoted, and shortened when very long.
std::string Shown(const std::string& text) {
  constexpr size_t kMax = 60;  // control characters escaped: a value may be a hostile file name
  if (text.size() <= kMax) return "'" + PrintablePath(text) + "'";
  return "'" + PrintablePath(text.substr(0, kMax)) + "...'";
}

// What a node is, for "(got ...)".
std::string Describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Scalar:
      return Shown(node.Scalar());
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Null:
      return "no value";
    default:
      return "nothing";
  }
}

// A range bound for messages.
std::string FormatBound(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  return buf;
}

int Threshold(const std::string& key) { return std::max(2, static_cast<int>(key.size()) / 3); }

// EditDistance(a, b) is at least the difference of their lengths, so a candidate whose length
// differs by `limit` or more cannot come closer than `limit`; its distance (quadratic in the
// lengths) is not computed. Fuzzing gives keys of thousands of bytes, and this was most of
// fuzz_yaml's time.
bool MayBeWithin(const std::string& a, size_t b_size, int limit) {
  const size_t gap = a.size() > b_size ? a.size() - b_size : b_size - a.size();
  return gap < static_cast<size_t>(std::max(limit, 0));
}

// The closest of `candidates` to `word` within Threshold(word), or "".
std::string Closest(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  int best_distance = Threshold(word) + 1;
  for (const std::string& c : candidates) {
    if (c == word || !MayBeWithin(word, c.size(), best_distance)) continue;
    const int d = EditDistance(word, c, best_distance - 1);
    if (d < best_distance) {
      best_distance = d;
      best = c;
    }
  }
  return best;
}

// Parses a YAML number: decimal or exponent form, an optional sign, 0x/0o integers. Sets
// *nonfinite for .nan/.inf spellings and for values that overflow a double.
bool ParseDouble(const std::string& raw, double* value, bool* nonfinite) {
  *nonfinite = false;
  std::string s = Trim(raw);
  if (s.empty()) return false;
  static const std::set<std::string> kSpecial = {".nan",     "nan",       ".inf",     "+.inf",
                                                 "-.inf",    "inf",       "+inf",     "-inf",
                                                 "infinity", "+infinity", "-infinity"};
  if (kSpecial.count(Lower(s)) != 0) {
    *nonfinite = true;
    return false;
  }
  bool negative = false;
  size_t i = 0;
  if (s[0] == '+' || s[0] == '-') {
    negative = s[0] == '-';
    i = 1;
  }
  if (i >= s.size() || s[i] == '+' || s[i] == '-') return false;
  const char* first = s.data() + i;
  const char* last = s.data() + s.size();
  if (s.size() - i > 2 && s[i] == '0' && (s[i + 1] == 'x' || s[i + 1] == 'o')) {
    const int base = s[i + 1] == 'x' ? 16 : 8;
    unsigned long long n = 0;
    auto [ptr, ec] = std::from_chars(first + 2, last, n, base);
    if (ec == std::errc::result_out_of_range) {
      *nonfinite = true;
      return false;
    }
    if (ec != std::errc() || ptr != last) return false;
    *value = negative ? -static_cast<double>(n) : static_cast<double>(n);
    return true;
  }
  // from_chars would also take "nan(...)"/"infinity" forms; those are caught below.
  double v = 0.0;
  auto [ptr, ec] = std::from_chars(first, last, v, std::chars_format::general);
  if (ptr != last || (ec != std::errc() && ec != std::errc::result_out_of_range)) return false;
  if (ec == std::errc::result_out_of_range) {
    // Overflow (1e400) is not finite; underflow (1e-400) is a tiny number: take strtod's value.
    v = std::strtod(std::string(first, last).c_str(), nullptr);
  }
  if (!std::isfinite(v)) {
    *nonfinite = true;
    return false;
  }
  *value = negative ? -v : v;
  return true;
}

// Converts the decimal text `raw` times multiplier * 10^exp10 to the nearest double, exactly
// (one rounding), so that "0.007" inches (× 254e-4) is the double nearest to 0.0001778. Returns
// false for text that is not a plain decimal number (the caller then multiplies in binary).
bool ScaleDecimalExactly(const std::string& raw, int multiplier, int exp10, double* out) {
  const std::string s = Trim(raw);
  size_t i = 0;
  bool negative = false;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) negative = s[i++] == '-';
  std::string digits;
  int exponent = 0;
  bool any_digit = false;
  while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) {
    digits += s[i++];
    any_digit = true;
  }
  if (i < s.size() && s[i] == '.') {
    ++i;
    while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) {
      digits += s[i++];
      --exponent;
      any_digit = true;
    }
  }
  if (!any_digit) return false;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    bool exp_negative = false;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) exp_negative = s[i++] == '-';
    const size_t start = i;
    int e = 0;
    while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) {
      if (i - start >= 6) return false;  // Absurd exponent; let the binary path decide.
      e = e * 10 + (s[i++] - '0');
    }
    if (i == start) return false;
    exponent += exp_negative ? -e : e;
  }
  if (i != s.size()) return false;
  // digits × multiplier, in decimal.
  std::string product;
  int carry = 0;
  for (auto it = digits.rbegin(); it != digits.rend(); ++it) {
    const int d = (*it - '0') * multiplier + carry;
    product += static_cast<char>('0' + d % 10);
    carry = d / 10;
  }
  while (carry > 0) {
    product += static_cast<char>('0' + carry % 10);
    carry /= 10;
  }
  std::reverse(product.begin(), product.end());
  const std::string text = (negative ? "-" : "") + product + "e" + std::to_string(exponent + exp10);
  // No decimal point in `text`, so strtod's locale does not matter.
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

// "must be positive, i.e. in (0, inf] kg" and the like.
std::string RangeText(double lo, double hi, bool lo_exclusive, const std::string& unit) {
  const std::string unit_suffix = unit.empty() ? "" : " " + unit;
  const std::string interval = std::string(lo_exclusive ? "(" : "[") + FormatBound(lo) + ", " +
                               FormatBound(hi) + "]" + unit_suffix;
  if (lo == 0.0) {
    std::string head = lo_exclusive ? "must be positive" : "must be non-negative";
    if (!std::isinf(hi)) head += " and at most " + FormatBound(hi) + unit_suffix;
    return head + ", i.e. in " + interval;
  }
  return "must be in " + interval;
}

bool InRange(double v, double lo, double hi, bool lo_exclusive) {
  const bool above = lo_exclusive ? v > lo : v >= lo;
  return above && v <= hi;
}

bool IsNameStart(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool IsNameChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

// A non-empty environment variable, or nullptr.
const char* GetEnv(const std::string& name) {
  const char* v = std::getenv(name.c_str());
  return (v != nullptr && *v != '\0') ? v : nullptr;
}

struct LengthUnit {
  const char* suffix;
  const char* unit;
  int multiplier;  // Meters per unit = multiplier × 10^exp10, exactly.
  int exp10;
};
constexpr LengthUnit kLengthUnits[] = {
    {"_m", "m", 1, 0}, {"_mm", "mm", 1, -3}, {"_um", "um", 1, -6}, {"_in", "in", 254, -4}};

std::string LengthSpellings(const std::string& stem) {
  std::string s;
  for (size_t i = 0; i < std::size(kLengthUnits); ++i) {
    if (i > 0) s += i + 1 == std::size(kLengthUnits) ? " or " : ", ";
    s += stem + kLengthUnits[i].suffix;
  }
  return s;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// ConfigErrors

void ConfigErrors::Add(std::string message) {
  try {
    messages_.push_back(std::move(message));
  } catch (...) {
    // Out of memory: nothing sensible left to do, but do not throw.
  }
}

void ConfigErrors::Merge(const ConfigErrors& other) {
  if (&other == this) return;
  for (const std::string& m : other.messages_) Add(m);
}

std::string ConfigErrors::ToString() const {
  try {
    std::string s;
    for (size_t i = 0; i < messages_.size(); ++i) {
      if (i > 0) s += '\n';
      s += messages_[i];
    }
    return s;
  } catch (...) {
    return std::string();
  }
}

// ---------------------------------------------------------------------------------------------
// Free functions

int EditDistance(std::string_view a, std::string_view b, int limit) {
  // One row of the dynamic programme, on the stack for keys of ordinary length: this runs for
  // every unknown key against every known one, and fuzzing measured its three allocations per
  // call (and the per-character comparisons) as a tenth of fuzz_yaml's time.
  constexpr size_t kStackRow = 128;
  const auto lower = [](char c) {
    return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
  };
  int stack_row[kStackRow];
  std::vector<int> heap_row;
  int* row = stack_row;
  if (b.size() + 1 > kStackRow) {
    heap_row.resize(b.size() + 1);
    row = heap_row.data();
  }
  for (size_t j = 0; j <= b.size(); ++j) row[j] = static_cast<int>(j);
  for (size_t i = 1; i <= a.size(); ++i) {
    int diagonal = row[0];
    row[0] = static_cast<int>(i);
    int row_min = row[0];
    const char x = lower(a[i - 1]);
    for (size_t j = 1; j <= b.size(); ++j) {
      const int above = row[j];
      const int substitute = diagonal + (x == lower(b[j - 1]) ? 0 : 1);
      row[j] = std::min(std::min(above, row[j - 1]) + 1, substitute);
      row_min = std::min(row_min, row[j]);
      diagonal = above;
    }
    // Every later entry is at least this row's minimum.
    if (row_min > limit) return row_min;
  }
  return row[b.size()];
}

bool ExpandEnvironment(const std::string& text, const std::map<std::string, std::string>& defaults,
                       std::string* out, std::string* error) {
  try {
    std::string result;
    std::vector<std::string> unset;
    auto substitute = [&](const std::string& name) {
      if (const char* v = GetEnv(name)) {
        result += v;
        return;
      }
      auto it = defaults.find(name);
      if (it != defaults.end() && !it->second.empty()) {
        result += it->second;
        return;
      }
      if (std::find(unset.begin(), unset.end(), name) == unset.end()) unset.push_back(name);
    };
    for (size_t i = 0; i < text.size();) {
      const char c = text[i];
      if (c != '$' || i + 1 >= text.size()) {
        result += c;
        ++i;
        continue;
      }
      const char next = text[i + 1];
      if (next == '$') {
        result += '$';
        i += 2;
      } else if (next == '{') {
        const size_t close = text.find('}', i + 2);
        if (close == std::string::npos) {
          if (error) *error = "unterminated '${' in " + Shown(text) + " (close it with '}')";
          return false;
        }
        const std::string name = text.substr(i + 2, close - i - 2);
        bool valid = !name.empty() && IsNameStart(name[0]);
        for (char ch : name) valid = valid && IsNameChar(ch);
        if (!valid) {
          if (error) {
            *error = "'${" + name + "}' in " + Shown(text) +
                     " is not a variable name (letters, digits and '_', not starting with a "
                     "digit)";
          }
          return false;
        }
        substitute(name);
        i = close + 1;
      } else if (IsNameStart(next)) {
        size_t end = i + 1;
        while (end < text.size() && IsNameChar(text[end])) ++end;
        substitute(text.substr(i + 1, end - i - 1));
        i = end;
      } else {
        result += c;
        ++i;
      }
    }
    if (!unset.empty()) {
      if (error) {
        std::string names;
        for (size_t k = 0; k < unset.size(); ++k) names += (k > 0 ? ", '" : "'") + unset[k] + "'";
        *error = (unset.size() == 1 ? "environment variable " + names + " is not set"
                                    : "environment variables " + names + " are not set");
      }
      return false;
    }
    if (out) *out = std::move(result);
    return true;
  } catch (const std::exception& e) {
    if (error) *error = std::string("cannot expand variables: ") + e.what();
    return false;
  } catch (...) {
    if (error) *error = "cannot expand variables";
    return false;
  }
}

// ---------------------------------------------------------------------------------------------
// YamlMap: construction and loading

YamlMap::YamlMap() : node_(YAML::NodeType::Map), record_(std::make_shared<Record>()) {}

YamlMap::YamlMap(YAML::Node node, std::string file, std::string key_path, int line, int column,
                 std::shared_ptr<Record> record)
    : node_(node),
      file_(std::move(file)),
      key_path_(std::move(key_path)),
      line_(line),
      column_(column),
      record_(std::move(record)) {}

YamlMap::YamlMap(const YamlMap& other) = default;

YamlMap& YamlMap::operator=(const YamlMap& other) {
  if (this == &other) return *this;
  // YAML::Node::operator= would overwrite the node this one refers to (and so every map sharing
  // it); reset() only re-points this handle.
  try {
    node_.reset(other.node_);
  } catch (...) {
    node_ = YAML::Node(YAML::NodeType::Map);
  }
  file_ = other.file_;
  key_path_ = other.key_path_;
  line_ = other.line_;
  column_ = other.column_;
  record_ = other.record_;
  return *this;
}

YamlMap::~YamlMap() = default;

namespace {

// The cache of YamlParseCacheScope: the last few texts this thread parsed into a top-level
// mapping while a scope was open, by path and exact bytes. A tree is shared only by loaders that
// read it: YamlMap never writes to its node (every operator[] is on a const node), and each load
// gets its own record of read keys. Per thread, so no tree is shared across threads (yaml-cpp
// does not say that reading one from two threads is safe). Texts over kMaxCachedBytes are not
// kept: at yaml-cpp's ~140 bytes of tree per byte of keys, the cache holds at most kEntries *
// 1.1 MB.
class ParsedTextCache {
 public:
  struct Entry {
    std::string path;
    std::string text;
    YAML::Node top;
    int line = -1;
    int column = -1;
  };
  static constexpr size_t kEntries = 8;
  static constexpr size_t kMaxCachedBytes = 8 * 1024;

  const Entry* Find(const std::string& path, const std::string& text) const {
    if (text.size() > kMaxCachedBytes) return nullptr;
    for (const Entry& e : entries_) {
      if (e.text.size() == text.size() && e.path == path && e.text == text) return &e;
    }
    return nullptr;
  }

  void Clear() {
    entries_.clear();
    next_ = 0;
  }

  void Add(const std::string& path, const std::string& text, const YAML::Node& top, int line,
           int column) {
    if (text.size() > kMaxCachedBytes) return;
    Entry e{path, text, YAML::Node(), line, column};
    e.top.reset(top);
    if (entries_.size() < kEntries) {
      entries_.push_back(std::move(e));
    } else {
      entries_[next_] = std::move(e);
      next_ = (next_ + 1) % kEntries;
    }
  }

 private:
  std::vector<Entry> entries_;
  size_t next_ = 0;  // The oldest entry, replaced next once the cache is full.
};

struct ThreadCacheState {
  int scopes = 0;  // Open YamlParseCacheScope objects on this thread.
  ParsedTextCache cache;
};

ThreadCacheState& ThreadCache() {
  thread_local ThreadCacheState state;
  return state;
}

}  // namespace

bool YamlMap::LoadFile(const std::string& path, YamlMap* out, std::string* error) {
  std::string ignored;
  if (error == nullptr) error = &ignored;
  try {
    if (out == nullptr) {
      *error = path + ": internal error: no YamlMap to load into";
      return false;
    }
    std::error_code ec;
    const fs::path p(path);
    // Before anything opens it: a name that cannot be, a directory, a FIFO (opening one
    // blocks), a device (/dev/zero never ends), a file that cannot be read.
    bool missing = false;
    const std::string problem = InputFileProblem(path, &missing);
    if (!missing && !problem.empty()) {
      struct stat st;
      if (PathNameProblem(path).empty() && stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
        *error = PrintablePath(path) +
                 ": is a directory, not a config file (give the path of a .yaml file)";
      } else {
        *error = PrintablePath(path) + ": cannot open config file: " + problem;
      }
      return false;
    }
    errno = 0;
    std::ifstream in(p, std::ios::in | std::ios::binary);
    if (!in) {
      const int saved = errno;
      if (missing || !fs::exists(p, ec)) {
        std::string where;
        if (p.is_relative()) {
          const fs::path cwd = fs::current_path(ec);
          if (!ec) where = " (relative to the current directory '" + cwd.string() + "')";
        }
        *error = path + ": cannot open config file: no such file" + where + "; check the path";
      } else {
        *error = path + ": cannot open config file: " +
                 std::string(saved != 0 ? std::strerror(saved) : "unreadable") +
                 " (check its permissions)";
      }
      return false;
    }
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) {
      *error = path + ": cannot read config file: " + std::string(std::strerror(errno));
      return false;
    }
    return LoadText(text.str(), path, out, error);
  } catch (const std::exception& e) {
    *error = path + ": cannot read config file: " + e.what();
    return false;
  } catch (...) {
    *error = path + ": cannot read config file";
    return false;
  }
}

bool YamlMap::LoadString(const std::string& text, const std::string& pretend_path, YamlMap* out,
                         std::string* error) {
  std::string ignored;
  if (error == nullptr) error = &ignored;
  if (out == nullptr) {
    *error = pretend_path + ": internal error: no YamlMap to load into";
    return false;
  }
  return LoadText(text, pretend_path, out, error);
}

YamlParseCacheScope::YamlParseCacheScope() { ++ThreadCache().scopes; }

YamlParseCacheScope::~YamlParseCacheScope() {
  ThreadCacheState& state = ThreadCache();
  if (--state.scopes == 0) state.cache.Clear();
}

namespace {

// What yaml-cpp is not given: a config is text. Bytes that YAML does not allow (C0 controls but
// tab, line feed and carriage return; DEL), text that is not UTF-8, and flow collections nested
// deeper than kMaxFlowDepth (yaml-cpp recurses per level; fuzzing found control bytes that made
// it loop). Returns false with "FILE:LINE:COL: ..." in *error.
constexpr int kMaxFlowDepth = 64;

bool CheckYamlText(const std::string& text, const std::string& path, std::string* error) {
  int line = 1, column = 1, depth = 0;
  char quote = 0;
  bool comment = false;
  // Line state for the block-context ',' rule: at the line's start (indentation so far), the
  // line's indentation and last significant character, and the indentation of an open block
  // scalar (| or >) whose more-indented lines are free text (-1: none).
  bool line_start = true;
  int indent = 0, block_indent = -1;
  size_t last_significant = std::string::npos;
  bool content_before_line = false;  // a significant character on an earlier line
  const auto fail = [&](const std::string& what) {
    *error = path + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + what;
    return false;
  };
  for (size_t i = 0; i < text.size();) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    size_t length = 1;
    if (c >= 0x80) {
      // A UTF-8 sequence: its lead byte gives the length, continuation bytes are 10xxxxxx.
      length = c >= 0xF0 && c <= 0xF4 ? 4 : c >= 0xE0 ? 3 : c >= 0xC2 && c <= 0xDF ? 2 : 0;
      bool ok = length > 0 && i + length <= text.size();
      for (size_t k = 1; ok && k < length; ++k) {
        ok = (static_cast<unsigned char>(text[i + k]) & 0xC0) == 0x80;
      }
      if (!ok) {
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02X", c);
        return fail(std::string("byte ") + hex + " is not UTF-8 text; a config file must be "
                    "UTF-8 (is this a binary file?)");
      }
    } else if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7F) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02X", c);
      return fail(std::string("control character ") + hex + " is not allowed in a YAML "
                  "config (is this a binary file?)");
    } else if (c == '\n') {
      // yaml-cpp 0.7 never returns on some flow collections left open across lines (a campaign
      // found seven, e.g. "h[[x: 5\n  band: p\n ,shape[b:"): it allocates nodes without end. A
      // config writes [ ] and { } on one line (every shipped config does), so a flow collection
      // still open at the end of its line is refused, which keeps yaml-cpp out of that state.
      if (depth > 0) {
        return fail("a '[' or '{' on this line is not closed on it; write a flow collection on "
                    "one line (e.g. {name: radial_load, lower: 100, upper: 3000}), or use block "
                    "style ('- item' lines)");
      }
      // A line ending in a block-scalar indicator (key: |, - >-, …) opens free text below it.
      if (last_significant != std::string::npos && depth == 0 && quote == 0 && block_indent < 0) {
        size_t b = last_significant;
        while (b > 0 && text[b - 1] != ' ' && text[b - 1] != '\t' && text[b - 1] != '\n') --b;
        const std::string token = text.substr(b, last_significant - b + 1);
        if ((token[0] == '|' || token[0] == '>') &&
            token.find_first_not_of("|>+-0123456789") == std::string::npos) {
          block_indent = indent;
        }
      }
      content_before_line = content_before_line || last_significant != std::string::npos;
      comment = false;
      if (quote == '\'') quote = 0;  // a plain single-quoted scalar does not span lines here
      line_start = true;
      indent = 0;
      last_significant = std::string::npos;
    } else if (line_start && (c == ' ' || c == '\t' || c == '\r')) {
      ++indent;
    } else if (line_start && (line_start = false, block_indent >= 0 && indent > block_indent)) {
      // Inside a block scalar: free text to the end of the line.
      comment = true;
    } else if (!comment) {
      if (block_indent >= 0) block_indent = -1;  // the block scalar has ended
      // yaml-cpp 0.7 loops on a ',' that begins a line in block context (found by fuzzing:
      // "e\n#\n," hangs it); YAML does not allow one there anyway. This scan takes every '"'
      // for the start of a quoted text, also one inside a plain value, where YAML does not
      // ("e}/13:.mat\"}\n#\n," hangs it too: a campaign's find), so such a line is refused in
      // a quoted text as well; YAML allows it there, but no config needs it.
      if (c == ',' && column == indent + 1 && depth == 0) {
        if (quote == 0) return fail("a line cannot begin with ',' outside [ ] or { }");
        return fail("a line cannot begin with ',', not even inside a quoted text that spans "
                    "lines (a '\"' inside a plain value also reads as one here); move the ',' "
                    "to the end of the line above, or remove the stray quote");
      }
      // ... and on one after only a tag or an anchor on its line ("o\n#\n!," and "o\n#\n&a,"
      // hang it: the third campaign's find), the same ',' with node properties before it.
      // (A document whose first token is so is refused below, with its own message.)
      if (c == ',' && depth == 0 && column > indent + 1 && content_before_line) {
        const size_t line_begin = i - static_cast<size_t>(column - 1) + static_cast<size_t>(indent);
        bool properties_only = true;
        bool at_token = true;
        for (size_t k = line_begin; k < i && properties_only; ++k) {
          const char d = text[k];
          if (d == ' ' || d == '\t') {
            at_token = true;
          } else if (at_token) {
            properties_only = d == '!' || d == '&';
            at_token = false;
          }
        }
        if (properties_only) {
          return fail("a line cannot begin with a tag or anchor followed by ',' (e.g. '!t,' or "
                      "'&a,'); write the value after it, or quote the text");
        }
      }
      if (c != ' ' && c != '\t' && c != '\r') last_significant = i;
      if (quote != 0) {
        if (c == static_cast<unsigned char>(quote)) quote = 0;
      } else if (c == '"' || c == '\'') {
        quote = static_cast<char>(c);
      } else if (c == '#') {
        comment = true;
      } else if (c == '[' || c == '{') {
        if (++depth > kMaxFlowDepth) {
          return fail("collections are nested more than " + std::to_string(kMaxFlowDepth) +
                      " deep");
        }
      } else if ((c == ']' || c == '}') && depth > 0) {
        --depth;
      }
    }
    if (c == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
    i += length;
  }
  if (depth > 0) {
    return fail("a '[' or '{' on the last line is not closed; write a flow collection on one "
                "line, or use block style ('- item' lines)");
  }
  // yaml-cpp 0.7 never returns when a document's first token is ',' (found by fuzzing: a file
  // holding just "," hangs it). Refused here.
  bool at_start = true;
  line = 0;
  for (size_t begin = 0; begin <= text.size();) {
    size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    ++line;
    std::string rest = text.substr(begin, end - begin);
    size_t offset = 0;
    const bool marker = (rest.rfind("---", 0) == 0 || rest.rfind("...", 0) == 0) &&
                        (rest.size() == 3 || rest[3] == ' ' || rest[3] == '\t' || rest[3] == '\r');
    if (marker) {
      at_start = true;
      offset = 3;
    }
    if (at_start && !(offset == 0 && !rest.empty() && rest[0] == '%')) {
      const size_t first = rest.find_first_not_of(" \t\r", offset);
      if (first != std::string::npos && rest[first] != '#') {
        if (rest[first] == ',') {
          column = static_cast<int>(first) + 1;
          return fail("a YAML document cannot begin with ','");
        }
        // Nor, for yaml-cpp 0.7, with a node property followed by ',' ("&s," and "!t," hang it);
        // a config's top level is a plain mapping, so an anchor or tag there is refused.
        if (rest[first] == '&' || rest[first] == '!') {
          column = static_cast<int>(first) + 1;
          return fail(std::string("a config's top level is a mapping of 'key: value' lines; it "
                                  "cannot begin with ") +
                      (rest[first] == '&' ? "an anchor (&)" : "a tag (!)"));
        }
        // Nor with a quoted text followed by ',' ('","," and '"a",' hang it: the confirmation
        // campaign's find); the quoted text may span lines.
        if (rest[first] == '"' || rest[first] == '\'') {
          const char q = rest[first];
          size_t k = begin + first + 1;
          while (k < text.size()) {
            if (q == '"' && text[k] == '\\') {
              k += 2;
            } else if (text[k] == q && q == '\'' && k + 1 < text.size() && text[k + 1] == '\'') {
              k += 2;
            } else if (text[k] == q) {
              break;
            } else {
              ++k;
            }
          }
          size_t after = k + 1;
          while (after < text.size() && (text[after] == ' ' || text[after] == '\t')) ++after;
          if (k < text.size() && after < text.size() && text[after] == ',') {
            column = static_cast<int>(first) + 1;
            return fail("a YAML document cannot begin with a quoted text followed by ','; a "
                        "config's top level is a mapping of 'key: value' lines");
          }
        }
        at_start = false;
      }
    }
    begin = end + 1;
  }
  return true;
}

}  // namespace

bool YamlMap::LoadText(const std::string& text, const std::string& path, YamlMap* out,
                       std::string* error) {
  // The reader's resource budget (docs/errors.md, "Resource limits"): yaml-cpp takes about
  // 1 s and 140 MB for 1 MB of keys, and parses every document before the loader can refuse the
  // second, so the size is checked before it sees the text. The shipped configs are under 2 KiB.
  if (text.size() > kMaxConfigBytes) {
    *error = path + ": config file is " + std::to_string(text.size()) +
             " bytes, over the limit of " + std::to_string(kMaxConfigBytes) +
             " bytes for a config (a bearing, rig, run or calibration config is a page of keys; "
             "is this the right file? split a longer batch manifest into several, or shard it)";
    return false;
  }
  // Inside a YamlParseCacheScope, a text this thread parsed before under the same path is not
  // parsed again: the same YAML::Node tree, with a fresh record of read keys.
  ThreadCacheState& state = ThreadCache();
  ParsedTextCache& cache = state.cache;
  if (state.scopes == 0) cache.Clear();
  if (const ParsedTextCache::Entry* hit = cache.Find(path, text)) {
    *out = YamlMap(hit->top, path, "", hit->line, hit->column, std::make_shared<Record>());
    return true;
  }
  if (!CheckYamlText(text, path, error)) return false;
  try {
    std::vector<YAML::Node> docs;
    try {
      docs = YAML::LoadAll(text);
    } catch (const YAML::Exception& e) {
      std::string fix;
      if (e.msg.find("tab") != std::string::npos) fix = " (indent with spaces, not tabs)";
      *error = Loc(path, e.mark.line, e.mark.column) + ": YAML syntax error: " + e.msg + fix;
      return false;
    }
    if (docs.empty() || (docs.size() == 1 && docs[0].IsNull())) {
      *error = path + ": config file is empty (expected 'key: value' lines, e.g. 'name: SKF 6205')";
      return false;
    }
    if (docs.size() > 1) {
      const YAML::Mark m = docs[1].Mark();
      *error = Loc(path, m.line, m.column) + ": file holds " + std::to_string(docs.size()) +
               " YAML documents (separated by '---'); a config file must hold exactly one";
      return false;
    }
    const YAML::Node& top = docs[0];
    const YAML::Mark m = top.Mark();
    if (!top.IsMap()) {
      *error = Loc(path, m.line, m.column) +
               ": the top level of a config file must be a mapping of 'key: value' lines, got " +
               (top.IsSequence() ? std::string("a list") : "the single value " + Describe(top));
      return false;
    }
    *out = YamlMap(top, path, "", m.line, m.column, std::make_shared<Record>());
    if (state.scopes > 0) cache.Add(path, text, top, m.line, m.column);
    return true;
  } catch (const std::exception& e) {
    *error = path + ": cannot parse config file: " + e.what();
    return false;
  } catch (...) {
    *error = path + ": cannot parse config file";
    return false;
  }
}

// ---------------------------------------------------------------------------------------------
// YamlMap: inspection

std::string YamlMap::FullKey(const std::string& key) const {
  return key_path_.empty() ? key : key_path_ + "." + key;
}

void YamlMap::NoteQueried(const std::string& key) const {
  try {
    if (record_->queried_set.insert(key).second) record_->queried.push_back(key);
  } catch (...) {
  }
}

std::string YamlMap::MapLine() const { return Loc(file_, line_, -1); }

bool YamlMap::Find(const std::string& key, Entry* entry) const {
  if (!node_.IsMap()) return false;
  Record& rec = *record_;
  if (!rec.indexed) {
    rec.index.clear();
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      const YAML::Node k = it->first;
      if (!k.IsScalar()) continue;
      const YAML::Mark km = k.Mark();
      rec.index[k.Scalar()].push_back({it->second, km.line, km.column});
    }
    rec.indexed = true;
  }
  const auto hit = rec.index.find(key);
  if (hit == rec.index.end()) return false;
  const std::vector<Record::Occurrence>& all = hit->second;
  for (size_t i = 1; i < all.size(); ++i) entry->duplicate_lines.push_back(all[i].line);
  const Record::Occurrence& first = all.front();
  entry->value.reset(first.value);
  entry->key_line = first.line;
  entry->key_column = first.column;
  // A null value has no position of its own (yaml-cpp marks the next token); use the key's.
  if (entry->value.IsNull()) {
    entry->value_line = first.line;
    entry->value_column = first.column;
  } else {
    const YAML::Mark vm = entry->value.Mark();
    entry->value_line = vm.line >= 0 ? vm.line : first.line;
    entry->value_column = vm.line >= 0 ? vm.column : first.column;
  }
  return true;
}

bool YamlMap::Has(const std::string& key) const {
  try {
    NoteQueried(key);
    Entry e;
    return Find(key, &e);
  } catch (...) {
    return false;
  }
}

std::vector<std::string> YamlMap::Keys() const {
  std::vector<std::string> keys;
  try {
    if (!node_.IsMap()) return keys;
    std::set<std::string> seen;
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      if (!it->first.IsScalar()) continue;
      if (seen.insert(it->first.Scalar()).second) keys.push_back(it->first.Scalar());
    }
  } catch (...) {
  }
  return keys;
}

std::string YamlMap::Where(const std::string& key) const {
  try {
    Entry e;
    if (!key.empty() && Find(key, &e)) return Loc(file_, e.key_line, e.key_column);
    return Loc(file_, line_, column_);
  } catch (...) {
    return file_;
  }
}

// ---------------------------------------------------------------------------------------------
// YamlMap: typed reads

bool YamlMap::Lookup(const std::string& key, const char* expected, ConfigErrors* errors,
                     bool required, const std::string& hint, Entry* entry) {
  NoteQueried(key);
  if (!Find(key, entry)) {
    if (required) {
      const std::string fix = hint.empty()
                                  ? "add '" + key + ": " + expected + "' " +
                                        (key_path_.empty() ? std::string("at the top level")
                                                           : "under '" + key_path_ + "'")
                                  : hint;
      errors->Add(MapLine() + ": missing required key '" + FullKey(key) + "' (" + fix + ")");
    }
    return false;
  }
  record_->read.insert(key);
  if (!entry->duplicate_lines.empty()) {
    if (record_->duplicates_reported.insert(key).second) {
      std::string lines = "line " + std::to_string(entry->key_line + 1);
      for (int l : entry->duplicate_lines) lines += " and line " + std::to_string(l + 1);
      errors->Add(Loc(file_, entry->key_line, entry->key_column) + ": duplicate key '" +
                  FullKey(key) + "' (at " + lines + "); keep only one");
    }
    return false;
  }
  if (entry->value.IsNull()) {
    errors->Add(Loc(file_, entry->key_line, entry->key_column) + ": key '" + FullKey(key) +
                "' has no value (write '" + key + ": " + expected + "' or remove the line)" +
                HintSuffix(hint));
    return false;
  }
  return true;
}

bool YamlMap::ReadNumber(const std::string& key, double* value, std::string* text,
                         ConfigErrors* errors, bool required, const std::string& hint,
                         Entry* entry) {
  if (!Lookup(key, "<number>", errors, required, hint, entry)) return false;
  const std::string where = Loc(file_, entry->value_line, entry->value_column);
  if (!entry->value.IsScalar()) {
    errors->Add(where + ": key '" + FullKey(key) + "' must be a number (got " +
                Describe(entry->value) + ")" + HintSuffix(hint));
    return false;
  }
  bool nonfinite = false;
  double v = 0.0;
  if (!ParseDouble(entry->value.Scalar(), &v, &nonfinite)) {
    errors->Add(where + ": key '" + FullKey(key) + "' must be " +
                (nonfinite ? "a finite number" : "a number") + " (got " +
                Shown(entry->value.Scalar()) + ")" + HintSuffix(hint));
    return false;
  }
  *value = v;
  *text = Trim(entry->value.Scalar());
  return true;
}

namespace {
// Runs `body`, turning any exception into a message; returns false then.
template <typename F>
bool Guarded(const YamlMap& map, const std::string& key, ConfigErrors* errors, F body) {
  try {
    return body();
  } catch (const std::exception& e) {
    try {
      errors->Add(map.Where() + ": cannot read key '" + map.FullKey(key) + "': " + e.what());
    } catch (...) {
    }
  } catch (...) {
    try {
      errors->Add(map.Where() + ": cannot read key '" + map.FullKey(key) + "'");
    } catch (...) {
    }
  }
  return false;
}
}  // namespace

bool YamlMap::Get(const std::string& key, double* value, ConfigErrors* errors, bool required,
                  const std::string& hint) {
  ConfigErrors sink;
  if (errors == nullptr) errors = &sink;
  return Guarded(*this, key, errors, [&]() -> bool {
    Entry e;
    double v = 0.0;
    std::string text;
    if (!ReadNumber(key, &v, &text, errors, required, hint, &e)) return false;
    if (value) *value = v;
    return true;
  });
}

bool YamlMap::Get(const std::string& key, int* value, ConfigErrors* errors, bool required,
                  const std::string& hint) {
  ConfigErrors sink;
  if (errors == nullptr) errors = &sink;
  return Guarded(*this, key, errors, [&]() -> bool {
    Entry e;
    if (!Lookup(key, "<integer>", errors, required, hint, &e)) return false;
    const std::string where = Loc(file_, e.value_line, e.value_column);
    const std::string got = e.value.IsScalar() ? Shown(e.value.Scalar()) : Describe(e.value);
    bool nonfinite = false;
    double v = 0.0;
    if (!e.value.IsScalar() || !ParseDouble(e.value.Scalar(), &v, &nonfinite) ||
        v != std::trunc(v)) {
      errors->Add(where + ": key '" + FullKey(key) + "' must be an integer (got " + got + ")" +
                  HintSuffix(hint));
      return false;
    }
    if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
      errors->Add(where + ": key '" + FullKey(key) + "' must be an integer in [" +
                  std::to_string(std::numeric_limits<int>::min()) + ", " +
                  std::to_string(std::numeric_limits<int>::max()) + "] (got " + got + ")" +
                  HintSuffix(hint));
      return false;
    }
    if (value) *value = static_cast<int>(v);
    return true;
  });
}

bool YamlMap::Get(const std::string& key, bool* value, ConfigErrors* errors, bool required,
                  const std::string& hint) {
  ConfigErrors sink;
  if (errors == nullptr) errors = &sink;
  return Guarded(*this, key, errors, [&]() -> bool {
    Entry e;
    if (!Lookup(key, "true", errors, required, hint, &e)) return false;
    bool b = false;
    if (!e.value.IsScalar() || !YAML::convert<bool>::decode(e.value, b)) {
      errors->Add(Loc(file_, e.value_line, e.value_column) + ": key '" + FullKey(key) +
                  "' must be true or false (got " + Describe(e.value) + ")" + HintSuffix(hint));
      return false;
    }
    if (value) *value = b;
    return true;
  });
}

bool YamlMap::Get(const std::string& key, std::string* value, ConfigErrors* errors, bool required,
                  const std::string& hint) {
  ConfigErrors sink;
  if (errors == nullptr) errors = &sink;
  return Guarded(*this, key, errors, [&]() -> bool {
    Entry e;
    if (!Lookup(key, "<text>", errors, required, hint, &e)) return false;
    if (!e.value.IsScalar()) {
      errors->Add(Loc(file_, e.value_line, e.value_column) + ": key '" + FullKey(key) +
                  "' must be a single value (text), not " + Describe(e.value) + HintSuffix(hint));
      return false;
    }
    if (value) *value = e.value.Scalar();
    return true;
  });
}

bool YamlMap::Get(const std::string& key, std::vector<double>* value, ConfigErrors* errors,
                  bool required, const std::string& hint) {
  ConfigErrors sink;
  if (errors == nullptr) errors = &sink;
  return Guarded(*this, key, errors, [&]() -> bool {
    Entry e;
    if (!Lookup(key, "[<number>, ...]", errors, required, hint, &e)) return false;
    if (!e.value.IsSequence()) {
      errors->Add(Loc(file_, e.value_line, e.value_column) + ": key '" + FullKey(key) +
                  "' must be a list of numbers, e.g. [1, 2.5] (got " + Describe(e.value) + ")" +
                  HintSuffix(hint));
      return false;
    }
    std::vector<double> numbers;
    bool ok = true;
    const YAML::Node& sequence = e.value;  // const: operator[] must not insert.
    for (size_t i = 0; i < sequence.size(); ++i) {
      const YAML::Node item = sequence[i];
      bool nonfinite = false;
      double v = 0.0;
      if (item.IsScalar() && ParseDouble(item.Scalar(), &v, &nonfinite)) {
        numbers.push_back(v);
        continue;
      }
      ok = false;
      int line = e.value_line, column = e.value_column;
      if (!item.IsNull() && item.Mark().line >= 0) {
        line = item.Mark().line;
        column = item.Mark().column;
      }
      errors->Add(Loc(file_, line, column) + ": element '" + FullKey(key) + "[" +
                  std::to_string(i) + "]' must be " + (nonfinite ? "a finite number" : "a number") +
                  " (got " + Describe(item) + ")" + HintSuffix(hint));
    }
    if (!ok) return false;
    if (value) *value = std::move(numbers);
    return true;
  });
}

bool YamlMap::GetInRange(const std::string& key, double* value, double lo, double hi,
                         bool lo_exclusive, const std::string& unit, ConfigErrors* errors,
                         bool required, const std::string& hint) {
  ConfigErrors sink;
  if (errors == nullptr) errors = &sink;
  return Guarded(*this, key, errors, [&]() -> bool {
    Entry e;
    double v = 0.0;
    std::string text;
    if (!ReadNumber(key, &v, &text, errors, required, hint, &e)) return false;
    if (!InRange(v, lo, hi, lo_exclusive)) {
      errors->Add(Loc(file_, e.value_line, e.value_column) + ": key '" + FullKey(key) +
                  "' = " + text + " is unphysical: " + RangeText(lo, hi, lo_exclusive, unit) +
                  HintSuffix(hint));
      return false;
    }
    if (value) *value = v;
    return true;
  });
}

bool YamlMap::GetChoice(const std::string& key, const std::vector<std::string>& allowed,
                        std::string* value, ConfigErrors* errors, bool required,
                        const std::string& hint) {
  ConfigErrors sink;
  if (errors == nullptr) errors = &sink;
  return Guarded(*this, key, errors, [&]() -> bool {
    std::string list;
    for (size_t i = 0; i < allowed.size(); ++i) list += (i > 0 ? ", '" : "'") + allowed[i] + "'";
    const std::string expected = allowed.empty() ? "<text>" : allowed.front();
    Entry e;
    if (!Lookup(key, expected.c_str(), errors, required, hint.empty() ? "one of " + list : hint,
                &e)) {
      return false;
    }
    const std::string where = Loc(file_, e.value_line, e.value_column);
    if (!e.value.IsScalar()) {
      errors->Add(where + ": key '" + FullKey(key) + "' must be one of " + list + " (got " +
                  Describe(e.value) + ")" + HintSuffix(hint));
      return false;
    }
    const std::string& s = e.value.Scalar();
    if (std::find(allowed.begin(), allowed.end(), s) != allowed.end()) {
      if (value) *value = s;
      return true;
    }
    const std::string suggestion = Closest(s, allowed);
    errors->Add(where + ": key '" + FullKey(key) + "' = " + Shown(s) + " is not one of " + list +
                (suggestion.empty() ? "" : " (did you mean '" + suggestion + "'?)") +
                HintSuffix(hint));
    return false;
  });
}

bool YamlMap::GetLength(const std::string& stem, double* meters, double lo_m, double hi_m,
                        bool lo_exclusive, ConfigErrors* errors, bool required,
                        const std::string& hint) {
  ConfigErrors sink;
  if (errors == nullptr) errors = &sink;
  return Guarded(*this, stem, errors, [&]() -> bool {
    record_->length_stems.insert(stem);
    std::vector<size_t> present;
    std::vector<Entry> entries(std::size(kLengthUnits));
    for (size_t i = 0; i < std::size(kLengthUnits); ++i) {
      const std::string name = stem + kLengthUnits[i].suffix;
      NoteQueried(name);
      if (Find(name, &entries[i])) present.push_back(i);
    }
    if (present.empty()) {
      if (required) {
        errors->Add(MapLine() + ": missing required length '" + FullKey(stem) +
                    "' (give it with its unit in the key name, as " + LengthSpellings(stem) +
                    (hint.empty() ? "" : "; " + hint) + ")");
      }
      return false;
    }
    if (present.size() > 1) {
      std::string keys;
      for (size_t k = 0; k < present.size(); ++k) {
        const size_t i = present[k];
        record_->read.insert(stem + kLengthUnits[i].suffix);
        if (k > 0) keys += k + 1 == present.size() ? " and " : ", ";
        keys += "'" + FullKey(stem + kLengthUnits[i].suffix) + "' (line " +
                std::to_string(entries[i].key_line + 1) + ")";
      }
      const Entry& second = entries[present[1]];
      errors->Add(Loc(file_, second.key_line, second.key_column) + ": keys " + keys +
                  (present.size() == 2 ? " both" : " all") + " give the length '" + FullKey(stem) +
                  "'; keep exactly one");
      return false;
    }
    const LengthUnit& u = kLengthUnits[present[0]];
    const std::string name = stem + u.suffix;
    Entry e;
    double v = 0.0;
    std::string text;
    if (!ReadNumber(name, &v, &text, errors, required, hint, &e)) return false;
    const double factor = u.multiplier * std::pow(10.0, u.exp10);
    double m = 0.0;
    if (!ScaleDecimalExactly(text, u.multiplier, u.exp10, &m)) m = v * factor;
    if (!std::isfinite(m)) {
      errors->Add(Loc(file_, e.value_line, e.value_column) + ": key '" + FullKey(name) +
                  "' = " + text + " " + u.unit + " is too large" + HintSuffix(hint));
      return false;
    }
    if (!InRange(m, lo_m, hi_m, lo_exclusive)) {
      errors->Add(Loc(file_, e.value_line, e.value_column) + ": key '" + FullKey(name) +
                  "' = " + text + " " + u.unit + " is unphysical: " +
                  RangeText(lo_m / factor, hi_m / factor, lo_exclusive, u.unit) + HintSuffix(hint));
      return false;
    }
    if (meters) *meters = m;
    return true;
  });
}

bool YamlMap::GetMap(const std::string& key, YamlMap* child, ConfigErrors* errors, bool required) {
  ConfigErrors sink;
  if (errors == nullptr) errors = &sink;
  return Guarded(*this, key, errors, [&]() -> bool {
    Entry e;
    if (!Lookup(key, "<mapping>", errors, required, "", &e)) return false;
    if (!e.value.IsMap()) {
      errors->Add(Loc(file_, e.value_line, e.value_column) + ": key '" + FullKey(key) +
                  "' must be a mapping of indented 'key: value' lines (got " + Describe(e.value) +
                  ")");
      return false;
    }
    std::shared_ptr<Record>& rec = record_->children[key];
    if (!rec) rec = std::make_shared<Record>();
    if (child) *child = YamlMap(e.value, file_, FullKey(key), e.key_line, e.key_column, rec);
    return true;
  });
}

bool YamlMap::GetMapList(const std::string& key, std::vector<YamlMap>* children,
                         ConfigErrors* errors, bool required) {
  ConfigErrors sink;
  if (errors == nullptr) errors = &sink;
  return Guarded(*this, key, errors, [&]() -> bool {
    Entry e;
    if (!Lookup(key, "<list of mappings>", errors, required, "", &e)) return false;
    if (!e.value.IsSequence()) {
      errors->Add(Loc(file_, e.value_line, e.value_column) + ": key '" + FullKey(key) +
                  "' must be a list of mappings (items starting with '- ') (got " +
                  Describe(e.value) + ")");
      return false;
    }
    std::vector<YamlMap> maps;
    bool ok = true;
    const YAML::Node& sequence = e.value;  // const: operator[] must not insert.
    for (size_t i = 0; i < sequence.size(); ++i) {
      const YAML::Node item = sequence[i];
      const std::string item_key = key + "[" + std::to_string(i) + "]";
      int line = e.value_line, column = e.value_column;
      if (!item.IsNull() && item.Mark().line >= 0) {
        line = item.Mark().line;
        column = item.Mark().column;
      }
      if (!item.IsMap()) {
        ok = false;
        errors->Add(Loc(file_, line, column) + ": element '" + FullKey(item_key) +
                    "' must be a mapping of 'key: value' lines (got " + Describe(item) + ")");
        continue;
      }
      std::shared_ptr<Record>& rec = record_->children[item_key];
      if (!rec) rec = std::make_shared<Record>();
      maps.push_back(YamlMap(item, file_, FullKey(item_key), line, column, rec));
    }
    if (children) *children = std::move(maps);
    return ok;
  });
}

bool YamlMap::GetPath(const std::string& key, std::string* path, ConfigErrors* errors,
                      bool required, const std::map<std::string, std::string>& defaults) {
  ConfigErrors sink;
  if (errors == nullptr) errors = &sink;
  return Guarded(*this, key, errors, [&]() -> bool {
    Entry e;
    if (!Lookup(key, "<path>", errors, required, "", &e)) return false;
    const std::string where = Loc(file_, e.value_line, e.value_column);
    if (!e.value.IsScalar()) {
      errors->Add(where + ": key '" + FullKey(key) + "' must be a path (got " + Describe(e.value) +
                  ")");
      return false;
    }
    const std::string raw = e.value.Scalar();
    std::string expanded, problem;
    if (!ExpandEnvironment(raw, defaults, &expanded, &problem)) {
      errors->Add(where + ": key '" + FullKey(key) + "' = " + Shown(raw) + ": " + problem +
                  " (set it before running, e.g. 'export NAME=/some/dir', or write the path "
                  "out in full)");
      return false;
    }
    if (expanded == "~" || expanded.rfind("~/", 0) == 0) {
      const char* home = GetEnv("HOME");
      if (home == nullptr) {
        errors->Add(where + ": key '" + FullKey(key) + "' = " + Shown(raw) +
                    ": '~' needs the environment variable 'HOME', which is not set (write the "
                    "path out in full)");
        return false;
      }
      expanded = std::string(home) + expanded.substr(1);
    }
    if (expanded.empty()) {
      errors->Add(where + ": key '" + FullKey(key) + "' = " + Shown(raw) +
                  " is an empty path (give a file or directory)");
      return false;
    }
    fs::path p(expanded);
    if (p.is_relative()) {
      std::error_code ec;
      fs::path base;
      if (!file_.empty()) base = fs::absolute(fs::path(file_), ec).parent_path();
      if (file_.empty() || ec) base = fs::current_path(ec);
      p = base / p;
    }
    const std::string normal = p.lexically_normal().string();
    if (const std::string bad = PathNameProblem(normal); !bad.empty()) {
      errors->Add(where + ": key '" + FullKey(key) + "' = " + Shown(raw) + ": " + bad);
      return false;
    }
    if (path) *path = normal;
    return true;
  });
}

// ---------------------------------------------------------------------------------------------
// YamlMap: unknown keys

void YamlMap::CheckUnknownKeys(ConfigErrors* errors) const {
  ConfigErrors ignored;
  if (errors == nullptr) errors = &ignored;
  try {
    if (!node_.IsMap()) return;
    const Record& rec = *record_;
    const std::string here = key_path_.empty() ? "the top level" : "'" + key_path_ + "'";
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      const YAML::Node k = it->first;
      const bool scalar = k.IsScalar();
      if (scalar && rec.read.count(k.Scalar()) != 0) continue;
      const YAML::Mark km = k.Mark();
      const std::string where = Loc(file_, km.line, km.column);
      if (!scalar) {
        errors->Add(where + ": keys must be plain names, not " + Describe(k) + " (in " + here +
                    ")");
        continue;
      }
      const std::string& name = k.Scalar();

      // 1. The closest whole key; 2. a bare length stem; 3. a key missing its '_unit' tail.
      const int threshold = Threshold(name);
      int direct_distance = threshold + 1;
      std::string direct;
      for (const std::string& c : rec.queried) {
        if (c == name || !MayBeWithin(name, c.size(), direct_distance)) continue;
        const int d = EditDistance(name, c, direct_distance - 1);
        if (d < direct_distance) {
          direct_distance = d;
          direct = c;
        }
      }
      int stem_distance = threshold + 1;
      std::string stem;
      for (const std::string& s : rec.length_stems) {
        if (!MayBeWithin(name, s.size(), stem_distance)) continue;
        const int d = EditDistance(name, s, stem_distance - 1);
        if (d < stem_distance) {
          stem_distance = d;
          stem = s;
        }
      }
      std::string advice;
      if (!stem.empty() && stem_distance < direct_distance) {
        advice = "a length needs its unit in the key name: write " + LengthSpellings(stem);
      } else if (!direct.empty()) {
        advice = "did you mean '" + direct + "'?";
      } else {
        int prefix_distance = threshold + 1;
        std::string best;
        for (const std::string& c : rec.queried) {
          for (size_t p = c.find('_'); p != std::string::npos; p = c.find('_', p + 1)) {
            if (!MayBeWithin(name, p, prefix_distance)) continue;
            const int d = EditDistance(name, std::string_view(c).substr(0, p), prefix_distance - 1);
            if (d < prefix_distance) {
              prefix_distance = d;
              best = c;
            }
          }
        }
        if (!best.empty()) {
          advice = "did you mean '" + best + "'?";
        } else if (rec.queried.empty()) {
          advice = "no keys are read in " + here + "; remove it";
        } else {
          std::vector<std::string> accepted = rec.queried;
          std::sort(accepted.begin(), accepted.end());
          advice = "accepted keys in " + here + ": ";
          for (size_t i = 0; i < accepted.size(); ++i) {
            advice += (i > 0 ? ", " : "") + accepted[i];
          }
        }
      }
      errors->Add(where + ": unknown key '" + FullKey(name) + "' (" + advice + ")");
    }
  } catch (const std::exception& e) {
    errors->Add(Loc(file_, line_, column_) + ": cannot check the keys of " +
                (key_path_.empty() ? std::string("the top level") : "'" + key_path_ + "'") + ": " +
                e.what());
  } catch (...) {
    errors->Add(Loc(file_, line_, column_) + ": cannot check the keys");
  }
}

}  // namespace bearingcal
