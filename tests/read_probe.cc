// Reads one input through the library's own reader and exits: the child process of
// reader_budget_test, which measures its time and peak memory.
//
//   read_probe --record=FILE   ReadRecording (what `bearingcal diagnose --record=FILE
//                              --fs_hz=12000` does first), .mat or .csv (+ its sidecar)
//   read_probe --config=FILE   LoadRunConfig (a run config with its bearing and rig)
//   read_probe --bearing=FILE  LoadBearingFile
//
// Exit status: 0 read, 1 refused (the message on stderr), 2 usage, 3 an exception escaped.
#include <cstdio>
#include <exception>
#include <string>

#include "workflows/run_config.h"
#include "data/recording.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: read_probe --record=FILE | --config=FILE | --bearing=FILE\n");
    return 2;
  }
  const std::string arg = argv[1];
  const auto value = [&](const std::string& flag) {
    return arg.rfind(flag, 0) == 0 ? arg.substr(flag.size()) : std::string();
  };
  try {
    std::string error;
    bool ok = false;
    if (!value("--record=").empty()) {
      bearingcal::ReadOptions options;
      options.fs_hz = 12000.0;  // as `diagnose --fs_hz=12000`
      bearingcal::Recording recording;
      ok = bearingcal::ReadRecording(value("--record="), options, &recording, &error);
    } else if (!value("--config=").empty()) {
      bearingcal::RunConfig config;
      ok = bearingcal::LoadRunConfig(value("--config="), &config, &error);
    } else if (!value("--bearing=").empty()) {
      bearingcal::BearingGeometry geometry;
      ok = bearingcal::LoadBearingFile(value("--bearing="), &geometry, &error);
    } else {
      std::fprintf(stderr, "read_probe: unknown argument '%s'\n", arg.c_str());
      return 2;
    }
    if (!ok) {
      std::fprintf(stderr, "%s\n", error.c_str());
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "read_probe: exception: %s\n", e.what());
    return 3;
  } catch (...) {
    std::fprintf(stderr, "read_probe: unknown exception\n");
    return 3;
  }
}
