#include "data/recording.h"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "base/error.h"
#include "data/csv_io.h"
#include "data/file_util.h"
#include "data/mat_io.h"
#include "data/sha256.h"
#include "data/yaml_config.h"

namespace bearingcal {
namespace {

namespace fs = std::filesystem;

constexpr double kInf = std::numeric_limits<double>::infinity();
// Largest relative deviation of one time step from the mean step for a uniform time column.
constexpr double kTimeStepTolerance = 1e-3;
// Largest relative disagreement between a sidecar rate and the time column's rate.
constexpr double kRateAgreementTolerance = 1e-3;

std::string Quoted(const std::string& s) { return "'" + s + "'"; }

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string Upper(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::toupper(c); });
  return s;
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool AllDigits(const std::string& s) {
  return !s.empty() &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

// "097" -> "97", "0" -> "0", "sim" -> "sim".
std::string StripZeros(const std::string& record) {
  if (!AllDigits(record)) return record;
  const size_t first = record.find_first_not_of('0');
  return first == std::string::npos ? "0" : record.substr(first);
}

std::string Join(const std::vector<std::string>& items, const std::string& separator) {
  std::string out;
  for (size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += separator;
    out += items[i];
  }
  return out;
}

// Shortest text that reads back to the same double, for messages ("12000", "0.007").
std::string Num(double x) {
  std::ostringstream out;
  out.precision(15);
  out << x;
  return out.str();
}

bool ParseDouble(const std::string& text, double* value) {
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const double x = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(x)) return false;
  *value = x;
  return true;
}

bool ParseInt(const std::string& text, int* value) {
  double x = 0.0;
  if (!ParseDouble(text, &x) || x != std::floor(x) || std::fabs(x) > 1e9) return false;
  *value = static_cast<int>(x);
  return true;
}

std::vector<std::string> SplitTabs(const std::string& line) {
  std::vector<std::string> fields;
  size_t start = 0;
  while (true) {
    const size_t tab = line.find('\t', start);
    fields.push_back(
        line.substr(start, tab == std::string::npos ? std::string::npos : tab - start));
    if (tab == std::string::npos) break;
    start = tab + 1;
  }
  return fields;
}

// Counts NaN / infinite samples; fills a message fragment if there are any.
bool CheckFinite(const std::vector<double>& samples, std::string* problem, size_t* first_index) {
  size_t nan = 0, inf = 0;
  *first_index = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    if (std::isfinite(samples[i])) continue;
    if (nan + inf == 0) *first_index = i;
    if (std::isnan(samples[i])) {
      ++nan;
    } else {
      ++inf;
    }
  }
  if (nan + inf == 0) return true;
  const size_t bad = nan + inf;
  *problem = "has " + std::to_string(bad) +
             (bad == 1 ? " non-finite sample" : " non-finite samples") + " of " +
             std::to_string(samples.size()) + " (" + std::to_string(nan) + " NaN, " +
             std::to_string(inf) + " infinite); the first at sample index " +
             std::to_string(*first_index) + " (0-based)";
  return false;
}

// What a sidecar file says; has_* are false for absent keys.
struct Sidecar {
  std::string path;  // empty when there is no sidecar
  bool has_fs = false, has_rpm = false, has_unit = false;
  double fs_hz = 0, rpm = 0;
  SignalUnit unit = SignalUnit::kG;
  std::string column, channel;
};

bool FileExists(const std::string& path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0 && !S_ISDIR(st.st_mode);
}

std::string SidecarPath(const std::string& data_path) { return data_path + ".yaml"; }

// A hint for a sidecar written under the other plausible name ("rec.yaml" for "rec.csv").
std::string MisnamedSidecarHint(const std::string& data_path) {
  const fs::path p(data_path);
  const std::string other = (p.parent_path() / p.stem()).string() + ".yaml";
  if (other != SidecarPath(data_path) && FileExists(other)) {
    return " (found " + Quoted(other) + ", but a sidecar must be named " +
           Quoted(SidecarPath(data_path)) + ": the data file's full name plus '.yaml')";
  }
  return "";
}

// Reads `<data_path>.yaml` if it exists. `is_csv` allows the CSV-only keys.
bool ReadSidecar(const std::string& data_path, bool is_csv, Sidecar* sidecar, std::string* error) {
  const std::string path = SidecarPath(data_path);
  if (!FileExists(path)) return true;
  YamlMap map;
  std::string problem;
  if (!YamlMap::LoadFile(path, &map, &problem)) {
    return Fail(error, "cannot read the sidecar of " + Quoted(data_path) + ": " + problem);
  }
  sidecar->path = path;
  ConfigErrors errors;
  sidecar->has_fs = map.GetInRange("fs_hz", &sidecar->fs_hz, 0.0, kInf, /*lo_exclusive=*/true, "Hz",
                                   &errors, false, "the sampling rate, e.g. fs_hz: 12000");
  sidecar->has_rpm = map.GetInRange("rpm", &sidecar->rpm, 0.0, kInf, /*lo_exclusive=*/true, "rpm",
                                    &errors, false, "the shaft speed, e.g. rpm: 1772");
  std::string unit;
  if (map.GetChoice("unit", {"g", "m_s2"}, &unit, &errors, false,
                    "the unit of the samples: g or m_s2 (m/s^2)")) {
    sidecar->has_unit = true;
    sidecar->unit = unit == "g" ? SignalUnit::kG : SignalUnit::kMetersPerSecondSquared;
  }
  if (is_csv) {
    map.Get("column", &sidecar->column, &errors, false,
            "the signal column: a header name or a 1-based number, e.g. column: accel_g");
    map.GetChoice("channel", {"DE", "FE", "BA"}, &sidecar->channel, &errors, false,
                  "the sensor this column is: DE, FE or BA");
  } else {
    for (const char* key : {"column", "channel"}) {
      if (map.Has(key)) {
        map.Get(key, &problem, nullptr, false);  // mark read; reported here instead
        errors.Add(map.Where(key) + ": key " + Quoted(key) +
                   " applies to CSV sidecars only; choose the channel of a .mat file with "
                   "option channel=DE|FE|BA");
      }
    }
  }
  map.CheckUnknownKeys(&errors);
  if (!errors.empty()) return Fail(error, errors.ToString());
  return true;
}

bool CheckOptions(const std::string& path, const ReadOptions& options, std::string* error) {
  if (!(options.fs_hz >= 0.0) || !std::isfinite(options.fs_hz)) {
    return Fail(error, "cannot read " + Quoted(path) + ": option fs_hz=" + Num(options.fs_hz) +
                           " must be a positive rate in Hz (0: not given)");
  }
  if (!(options.rpm >= 0.0) || !std::isfinite(options.rpm)) {
    return Fail(error, "cannot read " + Quoted(path) + ": option rpm=" + Num(options.rpm) +
                           " must be a positive speed in rpm (0: not given)");
  }
  return true;
}

// ----- .mat -----

struct MatRecordVariables {
  std::string prefix;                           // "X130"
  std::map<std::string, std::string> channels;  // "DE" -> "X130_DE_time"
  bool has_rpm = false;
  bool has_rate = false;                        // X<rec>_fs_hz (simulate's files)
};

// A 1x1 variable that must hold a positive, finite value (a rate or a speed stored in the file).
bool ReadPositiveMatScalar(const std::string& path, const std::string& variable, const char* what,
                           const char* flag, const std::string& context, double* value,
                           std::string* error) {
  if (!ReadMatScalar(path, variable, value, error)) return false;
  if (!(std::isfinite(*value) && *value > 0)) {
    return Fail(error, context + "variable " + Quoted(variable) + " = " + Num(*value) +
                           " is not a valid " + what + "; give the " + what + " with " + flag);
  }
  return true;
}

bool ReadMatRecording(const std::string& path, const ReadOptions& options, Recording* out,
                      std::string* error) {
  const std::string context = "cannot read " + Quoted(path) + ": ";
  const std::string channel = Upper(options.channel);
  if (channel != "DE" && channel != "FE" && channel != "BA") {
    return Fail(error, context + "unknown channel " + Quoted(options.channel) +
                           "; the CWRU layout has DE (drive end), FE (fan end) and BA (base)");
  }
  std::vector<MatVariableInfo> vars;
  if (!ListMatVariables(path, &vars, error)) return false;

  // Group the channel variables by record (prefix), in file order.
  const std::vector<std::pair<std::string, std::string>> suffixes = {
      {"DE", kCwruDriveEndSuffix}, {"FE", kCwruFanEndSuffix}, {"BA", kCwruBaseSuffix}};
  std::vector<std::string> records;  // stripped record names, file order
  std::map<std::string, MatRecordVariables> by_record;
  std::vector<std::string> names;
  for (const MatVariableInfo& v : vars) {
    names.push_back(v.name);
    for (const auto& [name, suffix] : suffixes) {
      if (!EndsWith(v.name, suffix) || v.name.size() <= suffix.size() + 1 || v.name[0] != 'X') {
        continue;
      }
      const std::string prefix = v.name.substr(0, v.name.size() - suffix.size());
      const std::string record = StripZeros(prefix.substr(1));
      if (by_record.count(record) == 0) records.push_back(record);
      MatRecordVariables& rv = by_record[record];
      rv.prefix = prefix;
      rv.channels[name] = v.name;
    }
  }
  if (records.empty()) {
    return Fail(error, context +
                           "no variable of the CWRU layout (X<record>_DE_time, _FE_time or "
                           "_BA_time); its variables: " +
                           (names.empty() ? std::string("none") : Join(names, ", ")));
  }
  std::string record;
  if (!options.record.empty()) {
    record = StripZeros(options.record);
    if (by_record.count(record) == 0) {
      return Fail(error, context + "it holds no variables of record " + Quoted(options.record) +
                             "; it holds record(s) " + Join(records, ", "));
    }
  } else if (records.size() > 1) {
    return Fail(error, context + "it holds the variables of several records (" +
                           Join(records, ", ") + "); choose one with option record");
  } else {
    record = records.front();
  }
  MatRecordVariables& rv = by_record[record];
  for (const MatVariableInfo& v : vars) {
    if (v.name == rv.prefix + kCwruRpmSuffix) rv.has_rpm = true;
    if (v.name == rv.prefix + kCwruRateSuffix) rv.has_rate = true;
  }
  const auto it = rv.channels.find(channel);
  if (it == rv.channels.end()) {
    std::vector<std::string> present;
    std::string missing_variable;
    for (const auto& [name, suffix] : suffixes) {
      if (name == channel) missing_variable = rv.prefix + suffix;
      if (rv.channels.count(name) > 0) present.push_back(name + " (" + rv.channels[name] + ")");
    }
    return Fail(error, context + "no channel " + channel + " (no variable " +
                           Quoted(missing_variable) + "); record " + record + " has the channels " +
                           Join(present, ", "));
  }
  const std::string variable = it->second;

  Recording rec;
  std::string problem;
  Sidecar sidecar;
  if (!ReadSidecar(path, /*is_csv=*/false, &sidecar, error)) return false;

  // The catalogue, loaded when a value must come from it.
  const std::string catalog_path =
      options.catalog_path.empty() ? DefaultCwruCatalogPath() : options.catalog_path;
  std::vector<CwruCatalogEntry> catalog;
  const CwruCatalogEntry* entry = nullptr;
  bool looked_up = false;
  auto lookup = [&](std::string* why) -> bool {
    if (looked_up) return true;
    if (!LoadCwruCatalog(catalog_path, &catalog, why)) {
      *why = "the CWRU catalogue is needed but cannot be loaded: " + *why;
      return false;
    }
    entry = FindCwruRecord(catalog, record);
    looked_up = true;
    return true;
  };

  // Rate.
  if (options.fs_hz > 0) {
    rec.fs_hz = options.fs_hz;
    rec.rate_source = "flag";
  } else if (sidecar.has_fs) {
    rec.fs_hz = sidecar.fs_hz;
    rec.rate_source = "sidecar";
  } else if (rv.has_rate) {
    if (!ReadPositiveMatScalar(path, rv.prefix + kCwruRateSuffix, "sampling rate", "option fs_hz",
                               context, &rec.fs_hz, error)) {
      return false;
    }
    rec.rate_source = "file";
  } else {
    if (!lookup(&problem)) return Fail(error, context + problem);
    if (entry == nullptr) {
      return Fail(
          error, context + "sampling rate unknown: record " + Quoted(record) + " (from variable " +
                     Quoted(variable) + ") is not in the CWRU catalogue " + Quoted(catalog_path) +
                     " (CWRU-layout files do not store their rate); pass option fs_hz=RATE or write " +
                     Quoted(SidecarPath(path)) + " with 'fs_hz: RATE'" + MisnamedSidecarHint(path));
    }
    rec.fs_hz = entry->fs_hz;
    rec.rate_source = "catalogue";
  }

  // Speed.
  if (options.rpm > 0) {
    rec.rpm = options.rpm;
    rec.rpm_source = "flag";
  } else if (sidecar.has_rpm) {
    rec.rpm = sidecar.rpm;
    rec.rpm_source = "sidecar";
  } else if (rv.has_rpm) {
    if (!ReadPositiveMatScalar(path, rv.prefix + kCwruRpmSuffix, "speed", "option rpm", context,
                               &rec.rpm, error)) {
      return false;
    }
    rec.rpm_source = "file";
  } else {
    // The speed is optional: a catalogue that cannot be loaded leaves it unknown.
    lookup(&problem);
    if (entry != nullptr && entry->rpm > 0) {
      rec.rpm = entry->rpm;
      rec.rpm_source = "catalogue";
    } else {
      rec.rpm = 0;
      rec.rpm_source = "unknown";
    }
  }

  // The samples (the part asked for), now that the rate is known.
  size_t count = options.max_samples;
  if (options.max_duration_s > 0) {
    const size_t by_time = static_cast<size_t>(std::floor(options.max_duration_s * rec.fs_hz));
    count = count == 0 ? std::max<size_t>(1, by_time) : std::min(count, std::max<size_t>(1, by_time));
  }
  if (!ReadMatVectorRange(path, variable, options.first_sample, count, &rec.samples,
                          &rec.total_samples, error)) {
    return false;
  }
  rec.first_sample = options.first_sample;
  if (rec.samples.empty()) {
    return Fail(error, context + "variable " + Quoted(variable) + " is empty");
  }
  size_t first_bad = 0;
  if (!options.allow_non_finite && !CheckFinite(rec.samples, &problem, &first_bad)) {
    return Fail(error, context + "variable " + Quoted(variable) + " " + problem);
  }

  rec.unit = sidecar.has_unit ? sidecar.unit : SignalUnit::kG;
  rec.unit_source = sidecar.has_unit ? "sidecar" : "file";
  rec.channel = channel;
  rec.record = record;
  rec.variable = variable;
  rec.source = path;
  if (options.hash && !Sha256File(path, &rec.sha256, error)) return false;
  *out = std::move(rec);
  return true;
}

// ----- .csv -----

bool IsTimeName(const std::string& name) {
  const std::string lower = Lower(name);
  return lower == "time_s" || lower == "t";
}

// `opened`: a CsvBlockReader already opened on `path` (RecordingReader), or null to open one.
bool ReadCsvRecording(const std::string& path, const ReadOptions& options, Recording* out,
                      std::string* error, const CsvBlockReader* opened = nullptr) {
  const std::string context = "cannot read " + Quoted(path) + ": ";
  // One checking pass that keeps no values, then only the part asked for (CsvBlockReader).
  CsvBlockReader local;
  if (opened == nullptr && !local.Open(path, error)) return false;
  const CsvBlockReader& table = opened != nullptr ? *opened : local;
  Sidecar sidecar;
  if (!ReadSidecar(path, /*is_csv=*/true, &sidecar, error)) return false;
  const std::vector<std::string>& header = table.header();
  const bool has_header = !header.empty();
  const size_t num_columns = table.num_columns();
  auto label = [&](size_t c) {
    return has_header ? Quoted(header[c]) + " (column " + std::to_string(c + 1) + ")"
                      : "column " + std::to_string(c + 1);
  };
  auto list_columns = [&]() {
    std::vector<std::string> all;
    for (size_t c = 0; c < num_columns; ++c) all.push_back(label(c));
    return Join(all, ", ");
  };

  int time_column = -1;
  if (has_header) {
    for (size_t c = 0; c < num_columns; ++c) {
      if (IsTimeName(header[c])) {
        time_column = static_cast<int>(c);
        break;
      }
    }
  }

  // The signal column.
  const std::string wanted = !options.column.empty() ? options.column : sidecar.column;
  const std::string wanted_from =
      !options.column.empty() ? "option column" : "'column' in " + Quoted(sidecar.path);
  size_t column = 0;
  if (!wanted.empty()) {
    if (AllDigits(wanted)) {
      const long index = std::strtol(wanted.c_str(), nullptr, 10);
      if (index < 1 || static_cast<size_t>(index) > num_columns) {
        return Fail(error, context + wanted_from + "=" + wanted + " is not a column number (1.." +
                               std::to_string(num_columns) + "); the columns: " + list_columns());
      }
      column = static_cast<size_t>(index - 1);
    } else {
      const auto it = std::find(header.begin(), header.end(), wanted);
      const int index = it == header.end() ? -1 : static_cast<int>(it - header.begin());
      if (index < 0) {
        return Fail(error, context + "no column " + Quoted(wanted) + " (" + wanted_from +
                               "); the columns: " +
                               (has_header ? list_columns()
                                           : list_columns() + " (the file has no header line: "
                                                              "give a column number)"));
      }
      column = static_cast<size_t>(index);
    }
  } else {
    bool found = false;
    for (size_t c = 0; c < num_columns && !found; ++c) {
      if (static_cast<int>(c) != time_column) {
        column = c;
        found = true;
      }
    }
    if (!found) {
      return Fail(error,
                  context + "no signal column: its only column " + label(0) + " is a time axis");
    }
  }

  Recording rec;
  const size_t rows = table.num_rows();
  const CsvColumnSummary& signal = table.summary(column);
  if (rows == 0) return Fail(error, context + "the file has no data rows");
  if (!options.allow_non_finite && signal.nan_count + signal.inf_count > 0) {
    // As CheckFinite words it for a column held whole.
    const size_t bad = signal.nan_count + signal.inf_count;
    std::string where;
    if (table.first_non_finite_column() == column + 1) {
      where = ", line " + std::to_string(table.first_non_finite_line());
    }
    return Fail(error, context + label(column) + " has " + std::to_string(bad) +
                           (bad == 1 ? " non-finite sample" : " non-finite samples") + " of " +
                           std::to_string(rows) + " (" + std::to_string(signal.nan_count) +
                           " NaN, " + std::to_string(signal.inf_count) +
                           " infinite); the first at sample index " +
                           std::to_string(signal.first_non_finite_row) + " (0-based)" + where);
  }

  // Rate from the time column, when there is one: its mean step, and its steps within 0.1 % of
  // it. The step farthest from the mean is the smallest or the largest.
  double time_fs = 0;
  std::string time_problem;
  if (time_column >= 0 && static_cast<size_t>(time_column) != column) {
    const CsvColumnSummary& t = table.summary(static_cast<size_t>(time_column));
    const std::string tlabel = label(time_column);
    if (rows < 2) {
      time_problem = "the time column " + tlabel + " has a single row, so it gives no rate";
    } else {
      const bool finite = t.nan_count + t.inf_count == 0;
      const double mean_step = (t.last_value - t.first_value) / static_cast<double>(rows - 1);
      if (!finite) {
        time_problem = "the time column " + tlabel + " has NaN or infinite values";
      } else if (!(mean_step > 0)) {
        time_problem = "the time column " + tlabel + " does not increase";
      } else {
        const double dev_min = std::fabs(t.min_step - mean_step);
        const double dev_max = std::fabs(t.max_step - mean_step);
        const bool take_max =
            dev_max > dev_min || (dev_max == dev_min && t.max_step_row < t.min_step_row);
        const double worst_dev = take_max ? dev_max : dev_min;
        const size_t worst = take_max ? t.max_step_row : t.min_step_row;
        const double worst_step = take_max ? t.max_step : t.min_step;
        if (worst_dev > kTimeStepTolerance * mean_step) {
          time_problem = "the time column " + tlabel + " is not uniform: the step from row " +
                         std::to_string(worst + 1) + " to " + std::to_string(worst + 2) +
                         " (1-based data rows) is " + Num(worst_step) +
                         " s against a mean step of " + Num(mean_step) +
                         " s (more than 0.1 % off), so it gives no rate";
        } else {
          time_fs = 1.0 / mean_step;
        }
      }
    }
  }

  if (options.fs_hz > 0) {
    rec.fs_hz = options.fs_hz;
    rec.rate_source = "flag";
  } else if (sidecar.has_fs) {
    if (time_fs > 0 &&
        std::fabs(sidecar.fs_hz - time_fs) > kRateAgreementTolerance * sidecar.fs_hz) {
      return Fail(error, context + "the sidecar " + Quoted(sidecar.path) +
                             " says fs_hz: " + Num(sidecar.fs_hz) + " but the time column " +
                             label(time_column) + " gives " + Num(time_fs) +
                             " Hz; correct one of them (or override with option fs_hz)");
    }
    rec.fs_hz = sidecar.fs_hz;
    rec.rate_source = "sidecar";
  } else if (time_fs > 0) {
    rec.fs_hz = time_fs;
    rec.rate_source = "time column";
  } else {
    return Fail(error, context + "sampling rate unknown: " +
                           (time_problem.empty() ? std::string("the file has no time column "
                                                               "(header 'time_s' or 't')")
                                                 : time_problem) +
                           "; pass option fs_hz=RATE or write " + Quoted(SidecarPath(path)) +
                           " with 'fs_hz: RATE'" + MisnamedSidecarHint(path));
  }

  if (options.rpm > 0) {
    rec.rpm = options.rpm;
    rec.rpm_source = "flag";
  } else if (sidecar.has_rpm) {
    rec.rpm = sidecar.rpm;
    rec.rpm_source = "sidecar";
  } else {
    rec.rpm_source = "unknown";
  }

  // Unit: from the header name, the sidecar, or assumed g.
  bool header_unit = false;
  SignalUnit unit = SignalUnit::kG;
  if (has_header) {
    const std::string lower = Lower(header[column]);
    if (EndsWith(lower, "_m_s2")) {
      header_unit = true;
      unit = SignalUnit::kMetersPerSecondSquared;
    } else if (EndsWith(lower, "_g")) {
      header_unit = true;
      unit = SignalUnit::kG;
    }
  }
  if (header_unit) {
    if (sidecar.has_unit && sidecar.unit != unit) {
      return Fail(error, context + "the sidecar " + Quoted(sidecar.path) +
                             " says unit: " + (sidecar.unit == SignalUnit::kG ? "g" : "m_s2") +
                             " but the column name " + Quoted(header[column]) + " says " +
                             SignalUnitName(unit));
    }
    rec.unit = unit;
    rec.unit_source = "header";
  } else if (sidecar.has_unit) {
    rec.unit = sidecar.unit;
    rec.unit_source = "sidecar";
  } else {
    rec.unit = SignalUnit::kG;
    rec.unit_source = "assumed";
  }

  rec.variable = has_header ? header[column] : std::to_string(column + 1);
  rec.channel = sidecar.channel.empty() ? rec.variable : sidecar.channel;
  rec.record = fs::path(path).stem().string();
  rec.source = path;
  // The part asked for, read alone.
  rec.total_samples = rows;
  if (options.first_sample >= rec.total_samples) {
    return Fail(error, context + "it has " + std::to_string(rec.total_samples) + " samples; sample " +
                           std::to_string(options.first_sample) + " is beyond its end");
  }
  size_t count = rec.total_samples - options.first_sample;
  if (options.max_samples > 0) count = std::min(count, options.max_samples);
  if (options.max_duration_s > 0) {
    count = std::min(count, std::max<size_t>(1, static_cast<size_t>(
                                                    std::floor(options.max_duration_s * rec.fs_hz))));
  }
  if (!table.ReadColumn(column, options.first_sample, count, &rec.samples, error)) return false;
  rec.first_sample = options.first_sample;
  if (options.hash && !Sha256File(path, &rec.sha256, error)) return false;
  *out = std::move(rec);
  return true;
}

}  // namespace

const char* SignalUnitName(SignalUnit unit) { return unit == SignalUnit::kG ? "g" : "m/s^2"; }

double Recording::duration_s() const {
  return fs_hz > 0 ? static_cast<double>(samples.size()) / fs_hz : 0.0;
}

std::vector<double> Recording::InMetersPerSecondSquared() const {
  std::vector<double> out = samples;
  if (unit == SignalUnit::kG) {
    for (double& x : out) x *= kMetersPerSecondSquaredPerG;
  }
  return out;
}

std::string DefaultCwruCatalogPath() {
#if defined(BEARINGCAL_CATALOG_PATH)
  return BEARINGCAL_CATALOG_PATH;
#elif defined(BEARINGCAL_SOURCE_DIR)
  return std::string(BEARINGCAL_SOURCE_DIR) + "/data/cwru_catalog.tsv";
#else
  return "data/cwru_catalog.tsv";
#endif
}

bool LoadCwruCatalog(const std::string& path, std::vector<CwruCatalogEntry>* entries,
                     std::string* error) {
  const std::string context = "cannot read the CWRU catalogue " + Quoted(path) + ": ";
  if (entries == nullptr) return Fail(error, context + "no output vector given");
  if (const std::string problem = InputFileProblem(path); !problem.empty()) {
    return Fail(error, "cannot read the CWRU catalogue " + QuotePath(path) + ": " + problem);
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return Fail(error, context + std::strerror(errno));
  static const std::vector<std::string> kColumns = {
      "record",  "fs_hz", "bearing",     "position", "fault",     "diameter_in",
      "load_hp", "rpm",   "or_position", "sha256",   "provenance"};
  std::map<std::string, size_t> index;
  size_t num_fields = 0;
  std::vector<CwruCatalogEntry> result;
  std::set<std::string> seen;
  std::string line;
  size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::vector<std::string> fields = SplitTabs(line);
    const std::string where = path + ":" + std::to_string(number) + ": ";
    if (index.empty()) {
      for (size_t i = 0; i < fields.size(); ++i) index[fields[i]] = i;
      for (const std::string& name : kColumns) {
        if (index.count(name) == 0) {
          return Fail(error, where + "the header has no column " + Quoted(name) +
                                 " (tab-separated; it needs " + Join(kColumns, ", ") + ")");
        }
      }
      num_fields = fields.size();
      continue;
    }
    if (fields.size() != num_fields) {
      return Fail(error, where + "the row has " + std::to_string(fields.size()) +
                             " tab-separated fields, the header " + std::to_string(num_fields));
    }
    auto field = [&](const char* name) { return fields[index[name]]; };
    CwruCatalogEntry e;
    e.record = field("record");
    if (!AllDigits(e.record)) {
      return Fail(error, where + "record " + Quoted(e.record) + " is not a record number");
    }
    e.record = StripZeros(e.record);
    if (!seen.insert(e.record).second) {
      return Fail(error, where + "record " + e.record + " is listed twice");
    }
    auto number_field = [&](const char* name, double* value, bool allow_empty) {
      const std::string text = field(name);
      if (allow_empty && text.empty()) {
        *value = 0;
        return true;
      }
      if (!ParseDouble(text, value)) {
        return Fail(error, where + "record " + e.record + ": " + name + " " + Quoted(text) +
                               " is not a number");
      }
      return true;
    };
    if (!number_field("fs_hz", &e.fs_hz, false)) return false;
    if (!(e.fs_hz > 0)) {
      return Fail(error, where + "record " + e.record + ": fs_hz must be positive");
    }
    if (!number_field("diameter_in", &e.diameter_in, true)) return false;
    if (!number_field("rpm", &e.rpm, true)) return false;
    if (!ParseInt(field("load_hp"), &e.load_hp)) {
      return Fail(error, where + "record " + e.record + ": load_hp " + Quoted(field("load_hp")) +
                             " is not an integer");
    }
    e.bearing = field("bearing");
    e.position = field("position");
    e.fault = field("fault");
    e.or_position = field("or_position");
    e.sha256 = field("sha256");
    e.provenance = field("provenance");
    const std::set<std::string> faults = {"normal", "inner_race", "outer_race", "ball"};
    const std::set<std::string> positions = {"DE", "FE", "none"};
    if (faults.count(e.fault) == 0) {
      return Fail(error, where + "record " + e.record + ": fault " + Quoted(e.fault) +
                             " is not normal, inner_race, outer_race or ball");
    }
    if (positions.count(e.position) == 0) {
      return Fail(error, where + "record " + e.record + ": position " + Quoted(e.position) +
                             " is not DE, FE or none");
    }
    if (!e.sha256.empty() &&
        (e.sha256.size() != 64 ||
         e.sha256.find_first_not_of("0123456789abcdef") != std::string::npos)) {
      return Fail(error, where + "record " + e.record +
                             ": sha256 must be 64 lower-case hex digits or empty");
    }
    if (e.provenance.empty()) {
      return Fail(error, where + "record " + e.record + ": provenance is empty");
    }
    result.push_back(std::move(e));
  }
  if (in.bad()) return Fail(error, context + "read error");
  if (index.empty()) return Fail(error, context + "no header line");
  if (result.empty()) return Fail(error, context + "no records");
  *entries = std::move(result);
  return true;
}

const CwruCatalogEntry* FindCwruRecord(const std::vector<CwruCatalogEntry>& catalog,
                                       const std::string& record) {
  const std::string key = StripZeros(record);
  for (const CwruCatalogEntry& e : catalog) {
    if (e.record == key) return &e;
  }
  return nullptr;
}

namespace {

// The options, and the path before a reader opens it: a directory, a FIFO (opening one blocks),
// a device (/dev/zero never ends), an over-long or control-character name, a file that cannot be
// read.
bool CheckPathAndOptions(const std::string& path, const ReadOptions& options, std::string* error) {
  if (!CheckOptions(path, options, error)) return false;
  if (const std::string problem = InputFileProblem(path); !problem.empty()) {
    return Fail(error, "cannot read " + QuotePath(path) + ": " + problem);
  }
  return true;
}

}  // namespace

struct RecordingReader::State {
  std::string path;
  ReadOptions options;
  bool csv = false;
  CsvBlockReader table;  // a CSV's, checked once
};

RecordingReader::RecordingReader() = default;
RecordingReader::~RecordingReader() = default;

bool RecordingReader::Open(const std::string& path, const ReadOptions& options, Recording* first,
                           std::string* error) {
  state_.reset();
  auto state = std::make_unique<State>();
  state->path = path;
  state->options = options;
  state->options.hash = false;  // the first part has it
  state->csv = FileExtension(path) == "csv";
  if (!state->csv) {
    if (!ReadRecording(path, options, first, error)) return false;
  } else {
    if (first == nullptr) return Fail(error, "cannot read " + Quoted(path) + ": no output given");
    // ReadRecording's checks, then the one checking pass, kept for the other parts.
    if (!CheckPathAndOptions(path, options, error) || !state->table.Open(path, error) ||
        !ReadCsvRecording(path, options, first, error, &state->table)) {
      return false;
    }
  }
  state_ = std::move(state);
  return true;
}

bool RecordingReader::ReadPart(size_t first_sample, std::vector<double>* samples,
                               std::string* error) const {
  if (!state_) return Fail(error, "internal: RecordingReader::ReadPart before a successful Open");
  ReadOptions part = state_->options;
  part.first_sample = first_sample;
  Recording rec;
  const bool ok = state_->csv ? ReadCsvRecording(state_->path, part, &rec, error, &state_->table)
                              : ReadRecording(state_->path, part, &rec, error);
  if (!ok) return false;
  *samples = std::move(rec.samples);
  return true;
}

bool ReadRecording(const std::string& path, const ReadOptions& options, Recording* out,
                   std::string* error) {
  if (out == nullptr) return Fail(error, "cannot read " + Quoted(path) + ": no output given");
  if (!CheckPathAndOptions(path, options, error)) return false;
  const std::string ext = FileExtension(path);
  if (ext == "mat") return ReadMatRecording(path, options, out, error);
  if (ext == "csv") return ReadCsvRecording(path, options, out, error);
  return Fail(error, "cannot read " + Quoted(path) + ": unsupported file type " +
                         (ext.empty() ? std::string("(no extension)") : Quoted("." + ext)) +
                         "; a recording is a .mat (CWRU layout) or .csv file");
}

}  // namespace bearingcal
