#include "app/calibrate_command.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "app/commands.h"
#include "data/file_util.h"
#include "data/recording.h"
#include "reports/calibration_json.h"
#include "reports/calibration_text.h"
#include "reports/calibration_report.h"
#include "workflows/config_check.h"

namespace bearingcal {
namespace {

using nlohmann::json;

// report.json, then report.md and report.html made from it (as `bearingcal report` would).
bool WriteReport(const std::string& out_dir, const json& report, std::ostream& err,
                 std::string* error) {
  if (!WriteFileAtomic(out_dir + "/report.json", report.dump(2) + "\n", error)) return false;
  std::string note;
  if (!WriteCalibrationReports(report, out_dir, &note, error)) return false;
  if (!note.empty()) err << "bearingcal: " << note << "\n";
  return true;
}

int FailJob(std::ostream& err, const JobFailure& failure) {
  return Fail(err, failure.kind == JobFailure::Kind::kModelFailure ? kExitModelFailure
                                                                    : kExitBadInput,
              failure.message);
}

// The checks of --config and --out_dir that come before anything is read.
int CheckArgs(const char* command, const CalibrateArgs& args, std::ostream& err) {
  const std::string c = command;
  if (args.config.empty()) return Fail(err, kExitBadInput, c + ": --config=FILE is required");
  if (args.out_dir.empty()) return Fail(err, kExitBadInput, c + ": --out_dir=DIR is required");
  if (args.threads < 0 || args.threads > 256) {
    return Fail(err, kExitBadInput,
                c + ": --threads=" + std::to_string(args.threads) +
                    " must lie in [1, 256] (or 0 for the config's calibration.threads)");
  }
  if (const std::string problem = OutputDirectoryProblem(args.out_dir); !problem.empty()) {
    return Fail(err, kExitWriteFailure,
                c + ": cannot write to --out_dir=" + QuotePath(args.out_dir) + ": " + problem);
  }
  return kExitOk;
}

}  // namespace

int RunCalibrate(const CalibrateArgs& args, std::ostream& out, std::ostream& err) {
  if (const int code = CheckArgs("calibrate", args, err); code != kExitOk) return code;
  CalibrationConfig config;
  std::string error;
  if (!LoadCalibrationConfig(args.config, &config, &error)) return Fail(err, kExitBadInput, error);
  if (args.threads > 0) config.solve.num_threads = args.threads;
  if (args.record.empty() && !args.channel.empty()) {
    return Fail(err, kExitBadInput, "calibrate: --channel applies only with --record=FILE");
  }
  CalibrationJob job;
  JobFailure failure;
  if (!PrepareCalibrationJob(config, {args.record, args.channel}, &job, &failure)) {
    if (failure.kind != JobFailure::Kind::kInadequate) return FailJob(err, failure);
    if (!EnsureDirectory(args.out_dir, &error) ||
        !WriteFileAtomic(args.out_dir + "/report.json", InadequacyJson(job).dump(2) + "\n",
                         &error)) {
      return Fail(err, kExitWriteFailure, error);
    }
    out << "wrote " << args.out_dir << "/report.json (status: inadequate)\n";
    return Fail(err, kExitInadequate, "calibrate: " + failure.message);
  }
  if (!EnsureDirectory(args.out_dir, &error)) return Fail(err, kExitWriteFailure, error);
  const JitterProgress progress = [&](const SlipJitterPoint& p) {
    if (!args.quiet) out << JitterPointText(p);
  };
  if (!RunCalibrationJob(&job, progress, &failure)) return FailJob(err, failure);
  if (!args.quiet) out << ValidationText(job);
  if (!WriteReport(args.out_dir, CalibrationJobJson(job), err, &error)) {
    return Fail(err, kExitWriteFailure, error);
  }
  if (!args.quiet) out << CalibrationResultText(job.result) << JobTimingText(job.timing);
  out << "wrote " << args.out_dir << "/report.json, report.md, report.html\n";
  if (!job.result.converged) {
    err << "bearingcal: calibrate: the fit did not converge (" << job.result.termination
        << "); the report holds where it stopped\n";
    return kExitNotConverged;
  }
  return kExitOk;
}

int RunTwin(const CalibrateArgs& args, std::ostream& out, std::ostream& err) {
  if (const int code = CheckArgs("twin", args, err); code != kExitOk) return code;
  CalibrationConfig config;
  std::string error;
  if (!LoadCalibrationConfig(args.config, &config, &error)) return Fail(err, kExitBadInput, error);
  if (args.threads > 0) config.solve.num_threads = args.threads;
  TwinJob job;
  JobFailure failure;
  if (!PrepareTwinJob(config, args.config, &job, &failure)) return FailJob(err, failure);
  if (!EnsureDirectory(args.out_dir, &error)) return Fail(err, kExitWriteFailure, error);
  if (!RunTwinJob(&job, &failure)) return FailJob(err, failure);
  if (!args.quiet) out << TwinText(job);
  if (!WriteReport(args.out_dir, TwinJobJson(job), err, &error)) {
    return Fail(err, kExitWriteFailure, error);
  }
  if (!args.quiet) out << "\n" << CalibrationResultText(job.result);
  out << "wrote " << args.out_dir << "/report.json, report.md, report.html\n";
  if (!job.result.converged) {
    err << "bearingcal: twin: the fit did not converge (" << job.result.termination << ")\n";
    return kExitNotConverged;
  }
  return kExitOk;
}

int RunCheck(const std::string& config, std::ostream& out, std::ostream& err) {
  if (config.empty()) return Fail(err, kExitBadInput, "check: --config=FILE is required");
  ConfigCheck c;
  std::string error;
  if (!CheckConfigFile(config, &c, &error)) return Fail(err, kExitBadInput, error);
  out << config << ": a valid ";
  switch (c.kind) {
    case ConfigKind::kBearing:
      out << "bearing file (" << c.name << ", " << c.balls << " balls)\n";
      break;
    case ConfigKind::kRig:
      out << "rig file" << (c.name.empty() ? "" : " (" + c.name + ")") << "\n";
      break;
    case ConfigKind::kBatchManifest: {
      out << "batch manifest (" << c.items << " items:";
      const char* separator = " ";
      for (const auto& [kind, n] : c.item_kinds) {
        out << separator << n << " " << kind;
        separator = ", ";
      }
      out << ")\n";
      break;
    }
    case ConfigKind::kComparison:
      out << "model comparison (" << c.items << " variants)\n";
      break;
    case ConfigKind::kCalibration:
      out << "calibration config (" << c.free_parameters << " free parameters, " << c.records
          << " records" << (c.twin ? ", a twin section" : "") << ")\n";
      break;
    case ConfigKind::kRun:
      out << "run config (" << c.name << ", " << c.rpm << " rpm)\n";
      break;
  }
  return kExitOk;
}

int RunReport(const ReportArgs& args, std::ostream& out, std::ostream& err) {
  if (args.in.empty()) return Fail(err, kExitBadInput, "report: --in=DIR/report.json is required");
  if (args.out_dir.empty()) return Fail(err, kExitBadInput, "report: --out=DIR is required");
  if (const std::string problem = OutputDirectoryProblem(args.out_dir); !problem.empty()) {
    return Fail(err, kExitWriteFailure,
                "report: cannot write to --out=" + QuotePath(args.out_dir) + ": " + problem);
  }
  if (const std::string problem = InputFileProblem(args.in); !problem.empty()) {
    return Fail(err, kExitBadInput, "report: cannot read " + QuotePath(args.in) + ": " + problem);
  }
  std::ifstream in(args.in);
  if (!in) return Fail(err, kExitBadInput, "report: cannot open '" + args.in + "'");
  json report;
  try {
    report = json::parse(in);
  } catch (const std::exception& e) {
    return Fail(err, kExitBadInput, "report: '" + args.in + "' is not valid JSON: " + e.what());
  }
  std::string error, note;
  if (!report.is_object() || !report.contains("parameters") || !report.contains("fit")) {
    return Fail(err, kExitBadInput,
                "report: '" + args.in + "' is not a bearingcal calibration report (no 'parameters' "
                "or 'fit'); give the report.json that calibrate or twin wrote");
  }
  if (!EnsureDirectory(args.out_dir, &error)) return Fail(err, kExitWriteFailure, error);
  try {
    if (!WriteCalibrationReports(report, args.out_dir, &note, &error)) {
      return Fail(err, kExitWriteFailure, error);
    }
  } catch (const json::exception& e) {  // a hand-edited report.json: a value of the wrong type
    return Fail(err, kExitBadInput, "report: '" + args.in + "' is not a bearingcal calibration "
                                    "report as calibrate or twin writes it: " + e.what());
  }
  if (!note.empty()) err << "bearingcal: " << note << "\n";
  out << "wrote " << args.out_dir << "/report.md, report.html\n";
  return kExitOk;
}

}  // namespace bearingcal
