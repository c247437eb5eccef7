// bearingcal: calibrate a physical model of a rolling-element bearing against measured vibration.
//
//   bearingcal <subcommand> [--flags]       bearingcal <subcommand> --help
//
// Flags are defined here only (STYLE.md 8); the work is done by app/commands.h.
#include <gflags/gflags.h>

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <exception>
#include <iostream>
#include <map>
#include <new>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/batch_command.h"
#include "app/calibrate_command.h"
#include "app/commands.h"
#include "app/compare_command.h"
#include "data/file_util.h"

DEFINE_string(bearing, "", "bearing definition YAML (configs/bearings/*.yaml)");
DEFINE_double(rpm, 0.0, "shaft speed, rpm");
DEFINE_string(json, "", "write a machine-readable JSON summary to this file");
DEFINE_string(config, "", "run config YAML (configs/runs/*.yaml)");
DEFINE_double(duration_s, 0.0, "simulated duration after the transient, s (overrides the config)");
DEFINE_string(out, "", "output signal: FILE.csv (time_s,accel_...) or FILE.mat (CWRU layout, g)");
DEFINE_string(mat_name, "sim", "record name in .mat output: variables X<name>_DE_time, X<name>RPM");
DEFINE_string(name, "", "study name");
DEFINE_string(out_dir, "", "output directory");
DEFINE_bool(svg, true, "render the study's plot with gnuplot (--nosvg to skip)");
DEFINE_string(record, "", "recording: a CWRU .mat file, a .mat written by simulate, or a CSV");
DEFINE_string(channel, "DE", "CWRU channel: DE (drive end), FE (fan end) or BA (base)");
DEFINE_double(fs_hz, 0.0, "sampling rate, Hz (overrides the CWRU catalogue or the CSV sidecar)");
DEFINE_string(band, "protrugram", "demodulation band: protrugram, kurtogram or LO:HI in Hz");
DEFINE_string(plot, "", "write the squared envelope spectrum with fault markers as SVG");
DEFINE_string(csv, "", "write the envelope spectrum as CSV (frequency_hz,amplitude,amplitude_db)");
DEFINE_bool(prewhiten, false, "cepstrum pre-whitening before band selection");
DEFINE_bool(quiet, false, "print only where the report was written");
DEFINE_string(in, "", "a calibration report.json");
DEFINE_string(manifest, "", "batch manifest YAML: the items to run (docs/configs.md)");
DEFINE_int32(jobs, 1, "items run at a time");
DEFINE_int32(threads, 0,
             "calibrate, twin: threads of the fit (0: the config's calibration.threads); batch: "
             "threads of each calibrate or twin item (0: each config's calibration.threads)");
DEFINE_string(shard, "", "run only shard I of N of the manifest, written I/N (e.g. 2/8)");
DEFINE_string(rpms, "", "vibration studies: shaft speeds, comma-separated rpm (default: the study's)");
DEFINE_string(loads_n, "", "vibration studies: bearing loads, comma-separated N (default: the study's)");
DEFINE_double(friction, 0.05, "vibration studies: friction coefficient of the 'with friction' runs, (0, 0.5]");
DEFINE_int32(harmonics, 0, "vibration studies: BPFO orders measured (0: 3)");

namespace {

// A subcommand: its help line and usage, the flags it accepts, and how it runs (the flags into
// its argument struct, the call, the exit code). The one table of them is Subcommands().
struct Subcommand {
  const char* summary;
  const char* usage;
  std::vector<std::string> flags;
  int (*run)(const char* argv0);
};

// Whether a flag was left at its default (a default that means "not given").
bool IsDefault(const char* flag) { return gflags::GetCommandLineFlagInfoOrDie(flag).is_default; }

bearingcal::DiagnoseArgs DiagnoseFlags() {
  bearingcal::DiagnoseArgs d;
  d.record = FLAGS_record;
  d.channel = FLAGS_channel;
  d.fs_hz = FLAGS_fs_hz;
  d.rpm = FLAGS_rpm;
  d.bearing = FLAGS_bearing;
  d.band = FLAGS_band;
  d.prewhiten = FLAGS_prewhiten;
  d.json = FLAGS_json;
  d.plot = FLAGS_plot;
  d.csv = FLAGS_csv;
  return d;
}

bearingcal::CalibrateArgs CalibrateFlags() {
  return {FLAGS_config, FLAGS_out_dir, FLAGS_quiet, FLAGS_record,
          IsDefault("channel") ? "" : FLAGS_channel, FLAGS_threads};
}

int RunFrequencies(const char*) {
  return bearingcal::RunFrequencies({FLAGS_bearing, FLAGS_rpm, FLAGS_json}, std::cout, std::cerr);
}
int RunSimulate(const char*) {
  bearingcal::SimulateArgs s{FLAGS_config, FLAGS_duration_s, FLAGS_out, FLAGS_json,
                             FLAGS_mat_name};
  return bearingcal::RunSimulate(s, std::cout, std::cerr);
}
int RunStudy(const char*) {
  bearingcal::StudyArgs s{FLAGS_name, FLAGS_out_dir, FLAGS_bearing, FLAGS_svg};
  s.config = FLAGS_config;
  s.duration_s = FLAGS_duration_s;
  s.rpms = FLAGS_rpms;
  s.loads_n = FLAGS_loads_n;
  s.friction = FLAGS_friction;
  s.harmonics = FLAGS_harmonics;
  s.band = IsDefault("band") ? "" : FLAGS_band;
  return bearingcal::RunStudy(s, std::cout, std::cerr);
}
int RunDiagnose(const char*) { return bearingcal::RunDiagnose(DiagnoseFlags(), std::cout, std::cerr); }
int RunEnvelope(const char*) { return bearingcal::RunEnvelope(DiagnoseFlags(), std::cout, std::cerr); }
int RunBatch(const char* argv0) {
  bearingcal::BatchArgs b;
  b.manifest = FLAGS_manifest;
  b.out_dir = FLAGS_out_dir;
  b.jobs = FLAGS_jobs;
  b.threads = FLAGS_threads;
  b.shard = FLAGS_shard;
  b.quiet = FLAGS_quiet;
  char self[4096];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  b.executable = n > 0 ? std::string(self, static_cast<size_t>(n)) : std::string(argv0);
  return bearingcal::RunBatch(b, std::cout, std::cerr);
}
int RunCalibrate(const char*) {
  return bearingcal::RunCalibrate(CalibrateFlags(), std::cout, std::cerr);
}
int RunCheck(const char*) { return bearingcal::RunCheck(FLAGS_config, std::cout, std::cerr); }
int RunReport(const char*) {
  bearingcal::ReportArgs r{FLAGS_in, FLAGS_out_dir.empty() ? FLAGS_out : FLAGS_out_dir};
  return bearingcal::RunReport(r, std::cout, std::cerr);
}
int RunSummary(const char*) {
  return bearingcal::RunBatchSummary(FLAGS_manifest, FLAGS_out_dir, std::cout, std::cerr);
}
int RunCompareCommand(const char*) {
  return bearingcal::RunCompare({FLAGS_config, FLAGS_out_dir, FLAGS_quiet}, std::cout, std::cerr);
}
int RunTwin(const char*) { return bearingcal::RunTwin(CalibrateFlags(), std::cout, std::cerr); }

const std::map<std::string, Subcommand>& Subcommands() {
  static const std::map<std::string, Subcommand> kCommands = {
      {"frequencies",
       {"the four fault frequencies of a bearing at a shaft speed",
        "bearingcal frequencies --bearing=FILE --rpm=R [--json=FILE]",
        {"bearing", "rpm", "json"}, RunFrequencies}},
      {"simulate",
       {"run the 5-DOF lubricated bearing model from a run config",
        "bearingcal simulate --config=FILE [--duration_s=S] --out=FILE.csv|FILE.mat [--json=FILE] "
        "[--mat_name=NAME]",
        {"config", "duration_s", "out", "json", "mat_name"}, RunSimulate}},
      {"study",
       {"the paper's film, stiffness (Figs 7-10) and vibration (Figs 20-26) studies: CSV, SVG, md",
        "bearingcal study --name=film_vs_load|film_vs_speed|stiffness_vs_load|stiffness_vs_speed|"
        "bpfo_vs_speed|bpfo_vs_load|friction_vs_speed|friction_vs_load --out_dir=DIR [--nosvg] "
        "[--bearing=FILE (film/stiffness)] [--config=RUN.yaml --rpms=R1,R2,... --loads_n=F1,F2,... "
        "--friction=MU --duration_s=S --harmonics=K --band=LO:HI (vibration)]",
        {"name", "out_dir", "bearing", "svg", "config", "rpms", "loads_n", "friction", "duration_s",
         "harmonics", "band"}, RunStudy}},
      {"diagnose",
       {"envelope diagnosis of a recording: band, squared envelope spectrum, fault verdict",
        "bearingcal diagnose --record=FILE [--channel=DE] [--fs_hz=F] [--rpm=R] --bearing=FILE "
        "[--band=protrugram|kurtogram|LO:HI] [--prewhiten] [--json=FILE] [--plot=FILE.svg]",
        {"record", "channel", "fs_hz", "rpm", "bearing", "band", "prewhiten", "json", "plot"}, RunDiagnose}},
      {"envelope",
       {"export the squared envelope spectrum of a recording as CSV",
        "bearingcal envelope --record=FILE [--channel=DE] [--fs_hz=F] [--rpm=R] --bearing=FILE "
        "[--band=protrugram|kurtogram|LO:HI] [--prewhiten] --csv=FILE",
        {"record", "channel", "fs_hz", "rpm", "bearing", "band", "prewhiten", "csv"}, RunEnvelope}},
      {"batch",
       {"run the calibrations, twins, simulations or diagnoses of a manifest, resumably",
        "bearingcal batch --manifest=FILE --out_dir=DIR [--jobs=N] [--threads=T] [--shard=I/N] "
        "[--quiet]",
        {"manifest", "out_dir", "jobs", "threads", "shard", "quiet"}, RunBatch}},
      {"calibrate",
       {"fit free model parameters to measured envelope spectra (writes DIR/report.json)",
        "bearingcal calibrate --config=FILE --out_dir=DIR [--record=FILE [--channel=DE]] "
        "[--threads=T] [--quiet]",
        {"config", "out_dir", "record", "channel", "threads", "quiet"}, RunCalibrate}},
      {"compare",
       {"fit named model variants (calibration configs) and rank them by out-of-sample gap, AIC",
        "bearingcal compare --config=COMPARISON.yaml --out_dir=DIR [--quiet]",
        {"config", "out_dir", "quiet"}, RunCompareCommand}},
      {"check",
       {"validate a run or calibration config, or a batch manifest, without running it",
        "bearingcal check --config=FILE",
        {"config"}, RunCheck}},
      {"report",
       {"regenerate report.md and report.html from a calibration's report.json",
        "bearingcal report --in=DIR/report.json --out=DIR (or --out_dir=DIR)",
        {"in", "out", "out_dir"}, RunReport}},
      {"summary",
       {"summary.csv and summary.md over a manifest's item folders (e.g. after shards)",
        "bearingcal summary --manifest=FILE --out_dir=DIR",
        {"manifest", "out_dir"}, RunSummary}},
      {"twin",
       {"twin experiment: simulate a record from hidden true parameters, calibrate, compare",
        "bearingcal twin --config=FILE --out_dir=DIR [--threads=T] [--quiet]",
        {"config", "out_dir", "threads", "quiet"}, RunTwin}},
  };
  return kCommands;
}

void PrintOverview(std::ostream& os) {
  os << "bearingcal: calibrate a physical bearing model against measured vibration\n\n"
        "usage: bearingcal <subcommand> [--flags]\n\nsubcommands:\n";
  for (const auto& [name, cmd] : Subcommands()) {
    os << "  " << name << std::string(14 - name.size(), ' ') << cmd.summary << "\n";
  }
  os << "\n'bearingcal <subcommand> --help' lists its flags. Exit codes: 0 ok, 2 bad input,\n"
        "3 model cannot be run as configured, 4 output cannot be written, 5 a fit did not converge,\n"
        "6 some batch items failed, 7 internal error (a bug; please report it), 8 a record is\n"
        "inconsistent with the model's defect (calibrate: report.json says why).\n";
}

void PrintHelp(const std::string& name, const Subcommand& cmd) {
  std::cout << name << ": " << cmd.summary << "\n\nusage: " << cmd.usage << "\n\nflags:\n";
  for (const auto& flag : cmd.flags) {
    gflags::CommandLineFlagInfo info;
    gflags::GetCommandLineFlagInfo(flag.c_str(), &info);
    std::cout << "  --" << flag << " (" << info.description << ")";
    if (!info.default_value.empty()) std::cout << " default: " << info.default_value;
    std::cout << "\n";
  }
}

int Main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0 ||
      std::strcmp(argv[1], "help") == 0) {
    PrintOverview(argc < 2 ? std::cerr : std::cout);
    return argc < 2 ? bearingcal::kExitBadInput : bearingcal::kExitOk;
  }
  const std::string sub = argv[1];
  const auto it = Subcommands().find(sub);
  if (it == Subcommands().end()) {
    std::cerr << "bearingcal: unknown subcommand '" << bearingcal::PrintablePath(sub) << "'\n\n";
    PrintOverview(std::cerr);
    return bearingcal::kExitBadInput;
  }
  for (int i = 2; i < argc; ++i) {
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0 ||
        std::strcmp(argv[i], "-help") == 0) {
      PrintHelp(sub, it->second);
      return bearingcal::kExitOk;
    }
  }
  // Parse the flags after the subcommand ourselves, through gflags' typed setter, so that every
  // mistake gets our message and exit code 2.
  const std::set<std::string> allowed(it->second.flags.begin(), it->second.flags.end());
  for (int i = 2; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg.rfind("-", 0) != 0) {
      std::cerr << "bearingcal " << sub << ": unexpected argument '"
                << bearingcal::PrintablePath(arg) << "' (flags are written --name=value)\n";
      return bearingcal::kExitBadInput;
    }
    arg = arg.substr(arg.rfind("--", 0) == 0 ? 2 : 1);
    const size_t eq = arg.find('=');
    std::string name = arg.substr(0, eq);
    std::string value = eq == std::string::npos ? "" : arg.substr(eq + 1);
    gflags::CommandLineFlagInfo info;
    bool known = gflags::GetCommandLineFlagInfo(name.c_str(), &info);
    if (!known && name.rfind("no", 0) == 0 && eq == std::string::npos &&
        gflags::GetCommandLineFlagInfo(name.substr(2).c_str(), &info) && info.type == "bool") {
      name = name.substr(2);
      value = "false";
      known = true;
    } else if (known && eq == std::string::npos) {
      if (info.type != "bool") {
        std::cerr << "bearingcal " << sub << ": flag --" << name << " needs a value (--" << name
                  << "=...)\n";
        return bearingcal::kExitBadInput;
      }
      value = "true";
    }
    if (!known || allowed.count(name) == 0) {
      std::cerr << "bearingcal " << sub << ": "
                << (known ? "flag --" + name + " does not apply here"
                          : "unknown flag --" + bearingcal::PrintablePath(name))
                << "; see 'bearingcal " << sub << " --help'\n";
      return bearingcal::kExitBadInput;
    }
    if (gflags::SetCommandLineOption(name.c_str(), value.c_str()).empty()) {
      std::cerr << "bearingcal " << sub << ": bad value '" << bearingcal::PrintablePath(value)
                << "' for --" << name << " (a "
                << info.type << ")\n";
      return bearingcal::kExitBadInput;
    }
  }
  return it->second.run(argv[0]);
}

}  // namespace

// The catch-all: an exception that nothing below caught is a bug, but it still ends with a
// message and exit code 7 (app/commands.h), never std::terminate's abort and core dump.
int main(int argc, char** argv) {
  const std::string sub = argc >= 2 ? argv[1] : "";
  const auto internal = [&](const std::string& what) {
    std::cout.flush();
    std::cerr << "bearingcal" << (sub.empty() ? "" : " " + bearingcal::PrintablePath(sub))
              << ": internal error: " << bearingcal::PrintablePath(what)
              << " (exit code 7; please report this with the command line)\n";
    return bearingcal::kExitInternalError;
  };
  try {
    // For tests of this catch-all only (tests/hostile_paths_test.cc): nothing else throws on
    // purpose.
    if (const char* t = std::getenv("BEARINGCAL_TEST_THROW"); t != nullptr && *t != '\0') {
      if (std::string(t) == "unknown") throw 42;
      throw std::runtime_error(std::string("BEARINGCAL_TEST_THROW=") + t);
    }
    return Main(argc, argv);
  } catch (const std::bad_alloc&) {
    return internal("out of memory (std::bad_alloc)");
  } catch (const std::exception& e) {
    return internal(std::string("unexpected exception: ") + e.what());
  } catch (...) {
    return internal("unexpected exception of unknown type");
  }
}
