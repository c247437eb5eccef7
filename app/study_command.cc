// `bearingcal study`: the model and vibration studies of studies/.
#include "app/commands.h"

#include <cmath>
#include <vector>

#include "data/file_util.h"
#include "reports/gnuplot.h"
#include "signal/band_selection.h"
#include "studies/studies.h"
#include "studies/vibration_studies.h"
#include "workflows/run_config.h"

namespace bearingcal {

using nlohmann::json;

int RunStudy(const StudyArgs& args, std::ostream& out, std::ostream& err) {
  // "1800,2000, 2200" → {1800, 2000, 2200}. False with a message naming the flag.
  auto parse_list = [](const std::string& text, const std::string& flag, std::vector<double>* out,
                       std::string* error) {
    out->clear();
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ',')) {
      const size_t a = item.find_first_not_of(" \t"), b = item.find_last_not_of(" \t");
      const std::string trimmed = a == std::string::npos ? "" : item.substr(a, b - a + 1);
      char* end = nullptr;
      const double v = std::strtod(trimmed.c_str(), &end);
      if (trimmed.empty() || end == nullptr || *end != '\0' || !std::isfinite(v)) {
        *error = "study: --" + flag + "='" + text + "': '" + trimmed +
                 "' is not a number; give a comma-separated list, e.g. --" + flag +
                 (flag == "rpms" ? "=1800,2000,2200,2400" : "=500,1000,1500");
        return false;
      }
      out->push_back(v);
    }
    if (out->empty()) {
      *error = "study: --" + flag + " is empty; give a comma-separated list or leave it out";
      return false;
    }
    return true;
  };
  std::string names;
  for (const auto& s : ModelStudyNames()) names += (names.empty() ? "" : ", ") + s;
  for (const auto& s : VibrationStudyNames()) names += ", " + s;
  if (args.name.empty()) {
    return Fail(err, kExitBadInput, "study: --name is required, one of: " + names);
  }
  if (args.out_dir.empty()) return Fail(err, kExitBadInput, "study: --out_dir=DIR is required");
  if (const std::string problem = OutputDirectoryProblem(args.out_dir); !problem.empty()) {
    return Fail(err, kExitWriteFailure,
                "study: cannot write to --out_dir=" + QuotePath(args.out_dir) + ": " + problem);
  }
  const std::vector<std::string> model_names = ModelStudyNames();
  if (!IsVibrationStudy(args.name) &&
      std::find(model_names.begin(), model_names.end(), args.name) == model_names.end()) {
    return Fail(err, kExitBadInput, "unknown study '" + args.name + "'; valid names: " + names);
  }
  std::string error;
  if (IsVibrationStudy(args.name)) {
    if (!args.bearing.empty()) {
      return Fail(err, kExitBadInput,
                  "study " + args.name +
                      ": --bearing applies to the model studies; the vibration studies take the "
                      "bearing from the run config (--config=FILE)");
    }
    VibrationStudyOptions options;
    options.regenerate = "bearingcal study --name=" + args.name + " --out_dir=DIR";
    options.config = args.config;
    options.plot = args.plot;
    options.friction_coefficient = args.friction;
    if (args.duration_s != 0.0) options.duration_s = args.duration_s;
    if (args.harmonics != 0) options.harmonics = args.harmonics;
    if (!args.rpms.empty() && !parse_list(args.rpms, "rpms", &options.speeds_rpm, &error)) {
      return Fail(err, kExitBadInput, error);
    }
    if (!args.loads_n.empty() &&
        !parse_list(args.loads_n, "loads_n", &options.loads_n, &error)) {
      return Fail(err, kExitBadInput, error);
    }
    if (!args.band.empty()) {
      std::string method, why;
      double lo = 0, hi = 0;
      if (!ParseBandSpec(args.band, &method, &lo, &hi, &why) || method != "fixed") {
        return Fail(err, kExitBadInput,
                    "study " + args.name + ": --band='" + args.band +
                        "': the studies demodulate every condition in one fixed band; give "
                        "--band=LO:HI in Hz, or leave it out for the rig's resonator band" +
                        (why.empty() ? "" : " (" + why + ")"));
      }
      options.band_lo_hz = lo;
      options.band_hi_hz = hi;
    }
    VibrationStudyResult result;
    StudyFailure failure = StudyFailure::kNone;
    if (!RunVibrationStudy(args.name, options, args.out_dir, &result, &error, &failure)) {
      const int code = failure == StudyFailure::kBadInput       ? kExitBadInput
                       : failure == StudyFailure::kModelFailure ? kExitModelFailure
                                                                : kExitWriteFailure;
      return Fail(err, code, error);
    }
    out << result.output.summary_markdown;
    for (const auto& f : result.output.files_written) out << "wrote " << f << "\n";
    return kExitOk;
  }
  if (!args.config.empty() || args.duration_s != 0.0 || !args.rpms.empty() ||
      !args.loads_n.empty() || args.friction != kDefaultStudyFrictionCoefficient ||
      args.harmonics != 0 || !args.band.empty()) {
    return Fail(err, kExitBadInput,
                "study " + args.name +
                    ": --config, --duration_s, --rpms, --loads_n, --friction, --harmonics and "
                    "--band apply to the vibration studies (" +
                    names.substr(names.find(VibrationStudyNames().front())) + ")");
  }
  if (args.plot && !GnuplotAvailable(nullptr)) {
    return Fail(err, kExitWriteFailure,
                "study " + args.name + ": a plot was requested but gnuplot cannot be run ('" +
                    GnuplotExecutable() + "' not found or not working); install it with "
                    "`apt-get install gnuplot-nox`, or turn plotting off with --nosvg");
  }
  ModelStudyOptions options;
  options.regenerate = "bearingcal study --name=" + args.name + " --out_dir=DIR";
  if (!args.bearing.empty() && !LoadBearingFile(args.bearing, &options.bearing, &error)) {
    return Fail(err, kExitBadInput, error);
  }
  options.plot = args.plot;
  StudyOutput output;
  if (!RunModelStudy(args.name, options, args.out_dir, &output, &error)) {
    const bool bad_name = error.find("unknown study") != std::string::npos ||
                          error.find("valid") != std::string::npos;
    return Fail(err, bad_name ? kExitBadInput : kExitWriteFailure, error);
  }
  out << output.summary_markdown;
  for (const auto& f : output.files_written) out << "wrote " << f << "\n";
  return kExitOk;
}

}  // namespace bearingcal
