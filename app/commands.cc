#include "app/commands.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <vector>

#include <gflags/gflags.h>

#include "workflows/run_config.h"
#include "reports/diagnosis_report.h"
#include "workflows/diagnosis.h"
#include "data/recording.h"
#include "reports/gnuplot.h"
#include "signal/band_selection.h"
#include "signal/spectrum.h"
#include "studies/studies.h"
#include "studies/vibration_studies.h"
#include "data/csv_io.h"
#include "data/file_util.h"
#include "data/mat_io.h"
#include "model/bearing.h"
#include "model/simulator.h"
#include "nlohmann/json.hpp"

#ifndef BEARINGCAL_VERSION
#define BEARINGCAL_VERSION "dev"
#endif

namespace bearingcal {
using nlohmann::json;

bool ParentWritable(const std::string& path, std::string* error) {
  namespace fs = std::filesystem;
  // Never a directory, FIFO or device at the output path, nor a name that cannot be.
  if (const std::string problem = OutputFileProblem(path); !problem.empty()) {
    *error = "cannot write " + QuotePath(path) + ": " + problem;
    return false;
  }
  fs::path parent = fs::path(path).parent_path();
  if (parent.empty()) parent = ".";
  std::error_code ec;
  if (!fs::is_directory(parent, ec)) {
    *error = "cannot write '" + path + "': " +
             (fs::exists(parent, ec) ? "'" + parent.string() + "' is a file, not a directory"
                                     : "directory '" + parent.string() +
                                           "' does not exist (create it first)");
    return false;
  }
  if (access(parent.c_str(), W_OK | X_OK) != 0) {  // found now, not after minutes of work
    *error = "cannot write '" + path + "': directory '" + parent.string() +
             "' cannot be written into: " + std::strerror(errno);
    return false;
  }
  return true;
}

std::string InFlagWords(const std::string& message) {
  static const std::string kOption = "option ";
  std::string out;
  size_t from = 0;
  for (size_t at = message.find(kOption); at != std::string::npos;
       at = message.find(kOption, at + 1)) {
    size_t end = at + kOption.size();
    while (end < message.size() && (std::islower(static_cast<unsigned char>(message[end])) ||
                                    std::isdigit(static_cast<unsigned char>(message[end])) ||
                                    message[end] == '_')) {
      ++end;
    }
    const std::string name = message.substr(at + kOption.size(), end - at - kOption.size());
    gflags::CommandLineFlagInfo info;
    if (name.empty() || !gflags::GetCommandLineFlagInfo(name.c_str(), &info)) continue;
    out += message.substr(from, at - from) + "--" + name;
    from = end;
  }
  return out + message.substr(from);
}

int Fail(std::ostream& err, int code, const std::string& raw) {
  const std::string message = InFlagWords(raw);
  // The last line of defence against a hostile name in a message: control characters other
  // than line breaks and tabs (ESC above all) are escaped, so that no message drives the
  // terminal. Paths are escaped where they enter (QuotePath), line breaks included.
  std::string shown;
  shown.reserve(message.size());
  for (const char ch : message) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if ((c < 0x20 && c != '\n' && c != '\t') || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      shown += buf;
    } else {
      shown += ch;
    }
  }
  err << "bearingcal: " << shown << "\n";
  return code;
}

}  // namespace bearingcal
