// The subcommands of `bearingcal`, as functions of plain argument structs so that tests call them
// without a process. main.cc parses the flags and calls these.
//
// Exit codes (the same for every subcommand):
//   0 success; 2 bad input (usage, config, file); 3 the model cannot be run as configured
//   (unstable step, no static equilibrium, divergence); 4 an output cannot be written;
//   (5 a fit did not converge, app/calibrate_command.h; 6 batch items failed, app/batch_command.h);
//   7 an internal error: an exception nothing else caught, reported by main's catch-all (a bug:
//   please report it with the command line).
// Nothing is written unless the whole command succeeds: outputs go to temporary files renamed
// into place at the end, and are removed again if a later output fails.
#ifndef BEARINGCAL_APP_COMMANDS_H_
#define BEARINGCAL_APP_COMMANDS_H_

#include <ostream>
#include <string>
#include <utility>

#include "model/bearing.h"
#include "nlohmann/json.hpp"

namespace bearingcal {

enum ExitCode {
  kExitOk = 0,
  kExitBadInput = 2,
  kExitModelFailure = 3,
  kExitWriteFailure = 4,
  kExitInternalError = 7,
};

// A library message in the command line's words: each "option NAME" (base/error.h) whose NAME is
// a flag of the tool becomes "--NAME"; other text is left as it is.
std::string InFlagWords(const std::string& message);

// Writes "bearingcal: <message>" and a newline to err, the message InFlagWords; returns code
// (return Fail(err, 2, "...")).
int Fail(std::ostream& err, int code, const std::string& message);

// Whether an output file can be written at `path`: not a directory, FIFO or device, and its
// folder exists and is writable (found before minutes of work, not after). The subcommands' files.
bool ParentWritable(const std::string& path, std::string* error);


struct FrequenciesArgs {
  std::string bearing;  // bearing YAML
  double rpm = 0.0;
  std::string json;  // optional output
};
int RunFrequencies(const FrequenciesArgs& args, std::ostream& out, std::ostream& err);

struct SimulateArgs {
  std::string config;            // run config YAML
  double duration_s = 0.0;       // > 0 overrides the config
  std::string out;               // .csv or .mat
  std::string json;              // optional summary
  std::string mat_name = "sim";  // X<mat_name>_DE_time in .mat output
};
int RunSimulate(const SimulateArgs& args, std::ostream& out, std::ostream& err);

// `bearingcal study`: the model studies (studies/studies.h) and the vibration studies
// (studies/vibration_studies.h). Fields after `plot` apply to the vibration studies only; left at
// their defaults they give the paper's conditions, and set for a model study they are an error.
struct StudyArgs {
  // The model-study fields; the vibration-study fields are then set by name (s.config = …).
  StudyArgs(std::string name_ = "", std::string out_dir_ = "", std::string bearing_ = "",
            bool plot_ = true)
      : name(std::move(name_)),
        out_dir(std::move(out_dir_)),
        bearing(std::move(bearing_)),
        plot(plot_) {}
  std::string name;
  std::string out_dir;
  std::string bearing;  // optional; SKF 6205 by default (model studies only)
  bool plot = true;
  // --- vibration studies ---
  std::string config;        // base run config; empty: configs/runs/cwru_198_outer_014.yaml
  double duration_s = 0.0;   // > 0: simulated per condition (default 2 s)
  std::string rpms;          // "1800,2000,2200": speeds, rpm (empty: the study's default)
  std::string loads_n;       // "500,1500": bearing loads, N (empty: the study's default)
  double friction = 0.05;    // μ of the "with friction" runs, (0, 0.5]; = the studies' default
  int harmonics = 0;         // > 0: BPFO orders measured (default 3)
  std::string band;          // "LO:HI" Hz; empty: the rig's resonator frequency ±30 %
};
int RunStudy(const StudyArgs& args, std::ostream& out, std::ostream& err);

struct DiagnoseArgs {
  std::string record;        // .mat or .csv
  std::string channel = "DE";
  double fs_hz = 0.0;        // > 0 overrides the catalogue / sidecar
  double rpm = 0.0;          // > 0 overrides the file's speed
  std::string bearing;       // bearing YAML
  std::string band = "protrugram";
  bool prewhiten = false;
  std::string json, plot, csv;
};
int RunDiagnose(const DiagnoseArgs& args, std::ostream& out, std::ostream& err);
int RunEnvelope(const DiagnoseArgs& args, std::ostream& out, std::ostream& err);

}  // namespace bearingcal

#endif  // BEARINGCAL_APP_COMMANDS_H_
