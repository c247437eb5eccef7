// The `bearingcal` executable end to end: every subcommand's --help, usage errors, `frequencies`,
// `simulate` to CSV, JSON and .mat, `study`, `diagnose` and `envelope` on CWRU and simulated
// records, and bad input (exit codes 2, 3 and 4 of
// app/commands.h) with no output left behind. Each test runs the built binary (BEARINGCAL_EXE) in
// a fresh temporary directory through the shell, capturing stdout, stderr and the exit status.
#include <stdlib.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "data/mat_io.h"
#include "data/recording.h"
#include "matio.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"

namespace bearingcal {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kG = 9.80665;

::testing::AssertionResult HasText(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "output\n"
                                       << text << "\ndoes not contain '" << part << "'";
}

std::string SourceDir() {
  const char* env = getenv("BEARINGCAL_SOURCE_DIR");
  return env != nullptr && *env != '\0' ? env : BEARINGCAL_SOURCE_DIR;
}
std::string Config(const std::string& relative) { return SourceDir() + "/configs/" + relative; }

// Single-quotes `s` for /bin/sh.
std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct RunResult {
  int exit_code = -1;  // -1 - signal number if the process was killed
  std::string out;
  std::string err;
};

std::ostream& operator<<(std::ostream& os, const RunResult& r) {
  return os << "exit " << r.exit_code << "\n--- stdout\n" << r.out << "--- stderr\n" << r.err;
}

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "cli_test.XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    root_ = pattern;
    work_ = root_ / "work";
    fs::create_directories(work_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }

  // Runs `bearingcal <args>` in work_; `args` are shell words (quote paths with Quote).
  RunResult Run(const std::string& args) {
    const fs::path out = root_ / "stdout.txt";
    const fs::path err = root_ / "stderr.txt";
    const std::string command = "cd " + Quote(work_.string()) + " && " + Quote(BEARINGCAL_EXE) +
                                " " + args + " >" + Quote(out.string()) + " 2>" +
                                Quote(err.string());
    const int status = std::system(command.c_str());
    RunResult r;
    if (status != -1 && WIFEXITED(status)) {
      r.exit_code = WEXITSTATUS(status);
    } else if (status != -1 && WIFSIGNALED(status)) {
      r.exit_code = -1 - WTERMSIG(status);
    }
    r.out = ReadFile(out);
    r.err = ReadFile(err);
    return r;
  }

  // Writes a file into work_ and returns its absolute path.
  std::string Write(const std::string& name, const std::string& text) {
    const fs::path path = work_ / name;
    std::ofstream(path) << text;
    return path.string();
  }

  // No file or directory in work_ other than `keep` (the inputs), and no temporary "*.tmp.*".
  ::testing::AssertionResult NothingWrittenBut(const std::vector<std::string>& keep) {
    for (const auto& entry : fs::recursive_directory_iterator(work_)) {
      const std::string name = entry.path().filename().string();
      bool kept = false;
      for (const auto& k : keep) kept = kept || name == k;
      if (!kept) return ::testing::AssertionFailure() << "left behind: " << entry.path();
    }
    return ::testing::AssertionSuccess();
  }

  // A run config with the shipped 6205 and a rig; `simulation` is the simulation section body.
  std::string RunConfig(const std::string& name, const std::string& rig,
                        const std::string& simulation) {
    return Write(name, "bearing: " + Quote(Config("bearings/skf6205.yaml")) + "\n" +
                           "rig: " + Quote(Config(rig)) + "\n" +
                           "operating:\n"
                           "  speed_rpm: 1772\n"
                           "  bearing_load_n: 500\n"
                           "defect:\n"
                           "  location: outer_race\n"
                           "  length_in: 0.007\n"
                           "simulation:\n" +
                           simulation);
  }

  fs::path root_;
  fs::path work_;
};

// The CSV written by simulate: header and two numeric columns.
struct Signal {
  std::string header;
  std::vector<double> time;
  std::vector<double> value;
};

bool ReadSignalCsv(const fs::path& path, Signal* s, std::string* error) {
  std::ifstream in(path);
  if (!std::getline(in, s->header)) {
    *error = "no header";
    return false;
  }
  std::string line;
  while (std::getline(in, line)) {
    const size_t comma = line.find(',');
    if (comma == std::string::npos) {
      *error = "no comma in '" + line + "'";
      return false;
    }
    char* end = nullptr;
    s->time.push_back(std::strtod(line.c_str(), &end));
    s->value.push_back(std::strtod(line.c_str() + comma + 1, &end));
    if (*end != '\0') {
      *error = "bad number in '" + line + "'";
      return false;
    }
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Usage.

TEST_F(CliTest, HelpForEverySubcommandListsItsFlags) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> subcommands = {
      {"frequencies", {"--bearing", "--rpm", "--json"}},
      {"simulate", {"--config", "--duration_s", "--out", "--json", "--mat_name"}},
      {"study", {"--name", "--out_dir", "--bearing", "--svg", "--config", "--rpms", "--loads_n",
                 "--friction", "--duration_s", "--harmonics", "--band"}},
      {"batch", {"--manifest", "--out_dir", "--jobs", "--shard", "--quiet"}},
      {"summary", {"--manifest", "--out_dir"}},
  };
  for (const auto& [name, flags] : subcommands) {
    for (const char* help : {"--help", "-h"}) {
      SCOPED_TRACE(name + " " + help);
      const RunResult r = Run(name + " " + help);
      EXPECT_EQ(r.exit_code, 0) << r;
      EXPECT_TRUE(HasText(r.out, "usage: bearingcal " + name));
      for (const auto& flag : flags) EXPECT_TRUE(HasText(r.out, "  " + flag + " ("));
    }
  }
  // A flag that belongs elsewhere is not listed.
  EXPECT_FALSE(HasText(Run("frequencies --help").out, "--config"));
  // --help wins over other flags, even bad ones.
  EXPECT_EQ(Run("simulate --config=nothing.yaml --help").exit_code, 0);
  EXPECT_TRUE(NothingWrittenBut({}));
}

TEST_F(CliTest, OverviewWithoutArgumentsIsAnError) {
  const RunResult r = Run("");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "usage: bearingcal <subcommand>"));
  for (const char* name : {"frequencies", "simulate", "study"}) EXPECT_TRUE(HasText(r.err, name));
  EXPECT_TRUE(HasText(r.err, "Exit codes"));

  const RunResult help = Run("--help");
  EXPECT_EQ(help.exit_code, 0) << help;
  EXPECT_TRUE(HasText(help.out, "usage: bearingcal <subcommand>"));
}

TEST_F(CliTest, UnknownSubcommand) {
  const RunResult r = Run("simulat --config=x.yaml");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "unknown subcommand 'simulat'"));
  EXPECT_TRUE(HasText(r.err, "simulate"));
}

TEST_F(CliTest, FlagOfAnotherSubcommand) {
  RunResult r = Run("frequencies --bearing=" + Quote(Config("bearings/skf6205.yaml")) +
                    " --rpm=1772 --config=x.yaml");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "flag --config does not apply here"));
  EXPECT_TRUE(HasText(r.err, "bearingcal frequencies --help"));
  EXPECT_TRUE(r.out.empty()) << r;

  r = Run("simulate --config=x.yaml --out=x.csv --rpm=100");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "flag --rpm does not apply here"));
  EXPECT_TRUE(NothingWrittenBut({}));
}

TEST_F(CliTest, UnknownFlagAndPositionalArgument) {
  // main.cc parses the flags itself (through gflags' typed setter): exit 2 with our message.
  RunResult r = Run("frequencies --bogus=1");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "unknown flag --bogus; see 'bearingcal frequencies --help'"));
  r = Run("frequencies --rpm=abc");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "bad value 'abc' for --rpm (a double)"));
  r = Run("frequencies --rpm");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "flag --rpm needs a value"));

  r = Run("frequencies extra --rpm=1772");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "unexpected argument 'extra'"));
}

// ---------------------------------------------------------------------------------------------
// frequencies.

TEST_F(CliTest, FrequenciesOfThe6205) {
  const RunResult r = Run("frequencies --bearing=" + Quote(Config("bearings/skf6205.yaml")) +
                          " --rpm=1772 --json=f.json");
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_TRUE(HasText(r.out, "SKF 6205-2RS JEM at 1772 rpm"));
  EXPECT_TRUE(HasText(r.out, "105.87"));
  EXPECT_TRUE(HasText(r.out, "159.93"));
  const json j = json::parse(ReadFile(work_ / "f.json"));
  EXPECT_NEAR(j.at("bpfo_hz").get<double>(), 105.870, 0.01);
  EXPECT_NEAR(j.at("bpfi_hz").get<double>(), 159.93, 0.01);
  EXPECT_NEAR(j.at("bsf_hz").get<double>(), 69.60, 0.01);
  EXPECT_NEAR(j.at("ftf_hz").get<double>(), 11.763, 0.001);
  EXPECT_EQ(j.at("rpm").get<double>(), 1772.0);
  EXPECT_EQ(j.at("bearing").get<std::string>(), "SKF 6205-2RS JEM");
  EXPECT_TRUE(NothingWrittenBut({"f.json"}));
}

TEST_F(CliTest, FrequenciesBadInput) {
  const std::string bearing = " --bearing=" + Quote(Config("bearings/skf6205.yaml"));
  for (const char* rpm : {"--rpm=0", "--rpm=-5", ""}) {
    SCOPED_TRACE(rpm);
    const RunResult r = Run("frequencies" + bearing + " " + rpm + " --json=f.json");
    EXPECT_EQ(r.exit_code, 2) << r;
    EXPECT_TRUE(HasText(r.err, "--rpm must be a positive shaft speed"));
  }
  RunResult r = Run("frequencies --rpm=1772 --json=f.json");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "--bearing=FILE is required"));

  r = Run("frequencies --bearing=missing.yaml --rpm=1772 --json=f.json");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "missing.yaml"));
  EXPECT_TRUE(HasText(r.err, "no such file"));
  EXPECT_TRUE(NothingWrittenBut({}));

  r = Run("frequencies" + bearing + " --rpm=1772 --json=" + Quote((work_ / "no/f.json").string()));
  EXPECT_EQ(r.exit_code, 4) << r;
  EXPECT_TRUE(HasText(r.err, "no/f.json"));
  EXPECT_TRUE(NothingWrittenBut({}));
}

// ---------------------------------------------------------------------------------------------
// simulate.

// `bearingcal study` for a vibration study: its flags into the study's options (the speeds and
// loads as lists, the friction, the band), and each wrong flag refused with exit 2, naming it.
TEST_F(CliTest, StudyDispatchesAndValidatesTheFlags) {
  const std::string base = " --config=" + Quote(Config("runs/cwru_198_outer_014.yaml")) +
                           " --duration_s=0.5 --nosvg --out_dir=" + Quote((root_ / "study").string());
  RunResult r = Run("study --name=bpfo_vs_speed" + base + " --rpms='1800, 2400' --loads_n=500");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(HasText(r.out, "wrote " + (root_ / "study").string() + "/bpfo_vs_speed.csv"));
  EXPECT_TRUE(HasText(Run("study --help").out, "--friction (")) << "the flag is listed";
  const auto fails = [&](const std::string& args, const std::string& text) {
    const RunResult f = Run("study " + args);
    EXPECT_EQ(f.exit_code, 2) << args << "\n" << f.err;
    EXPECT_TRUE(HasText(f.err, text)) << args;
  };
  fails("--name=bpfo_vs_speed" + base + " --rpms=1800,fast --loads_n=500", "--rpms");
  fails("--name=bpfo_vs_speed" + base + " --rpms=1800 --loads_n=,", "--loads_n");
  fails("--name=bpfo_vs_speed" + base + " --rpms=1800 --band=protrugram", "--band=LO:HI");
  fails("--name=bpfo_vs_speed" + base + " --rpms=1800 --friction=0", "friction_coefficient");
  fails("--name=bpfo_vs_speed" + base + " --rpms=1800 --bearing=" +
            Quote(Config("bearings/skf6205.yaml")),
        "--config=FILE");
  fails("--name=nope" + base, "friction_vs_load");  // the list holds every study
  fails("--name=film_vs_load --nosvg --out_dir=" + Quote((root_ / "film").string()) +
            " --config=" + Quote(Config("runs/cwru_198_outer_014.yaml")),
        "apply to the vibration studies");
}

TEST_F(CliTest, SimulateToCsvWithJsonSummary) {
  const RunResult r = Run("simulate --config=" + Quote(Config("runs/cwru_131_outer_007.yaml")) +
                          " --duration_s=0.2 --out=sim.csv --json=sim.json");
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_TRUE(HasText(r.out, "wrote sim.csv and sim.json"));
  EXPECT_TRUE(NothingWrittenBut({"sim.csv", "sim.json"}));

  Signal s;
  std::string error;
  ASSERT_TRUE(ReadSignalCsv(work_ / "sim.csv", &s, &error)) << error;
  EXPECT_EQ(s.header, "time_s,accel_m_s2");
  ASSERT_EQ(s.time.size(), 2400u);
  double sum_sq = 0.0;
  for (size_t i = 0; i < s.time.size(); ++i) {
    ASSERT_TRUE(std::isfinite(s.value[i])) << "row " << i;
    EXPECT_NEAR(s.time[i], i / 12000.0, 1e-12 * (i / 12000.0)) << "row " << i;
    sum_sq += s.value[i] * s.value[i];
  }
  EXPECT_EQ(s.time[0], 0.0);
  EXPECT_NEAR(s.time[1] - s.time[0], 1.0 / 12000.0, 1e-12 / 12000.0);
  EXPECT_NEAR(s.time.back() - s.time[s.time.size() - 2], 1.0 / 12000.0, 1e-9 / 12000.0);
  const double rms = std::sqrt(sum_sq / s.value.size());
  EXPECT_GT(rms, 0.0);  // a defect signal, not silence

  const json j = json::parse(ReadFile(work_ / "sim.json"));
  EXPECT_NEAR(j.at("bpfo_hz").get<double>(), 105.870, 0.01);
  EXPECT_NEAR(j.at("bpfi_hz").get<double>(), 159.93, 0.01);
  EXPECT_NEAR(j.at("bsf_hz").get<double>(), 69.60, 0.01);
  EXPECT_NEAR(j.at("ftf_hz").get<double>(), 11.763, 0.001);
  EXPECT_NEAR(j.at("bearing_load_n").get<double>(), 500.0, 1e-6);
  EXPECT_EQ(j.at("output_fs_hz").get<double>(), 12000.0);
  EXPECT_EQ(j.at("samples").get<int>(), 2400);
  EXPECT_EQ(j.at("rpm").get<double>(), 1772.0);
  const double step = j.at("step_s").get<double>();
  EXPECT_GT(step, 0.0);
  // The step divides the output period.
  const double m = (1.0 / 12000.0) / step;
  EXPECT_NEAR(m, std::round(m), 1e-6 * m);
  EXPECT_NEAR(j.at("rms").get<double>(), rms, 1e-9 * rms);
  EXPECT_EQ(j.at("output_unit").get<std::string>(), "m/s^2");
}

TEST_F(CliTest, SimulateToMatMatchesCsvInG) {
  const std::string config = " --config=" + Quote(Config("runs/cwru_131_outer_007.yaml"));
  RunResult r = Run("simulate" + config + " --duration_s=0.2 --out=sim.csv");
  ASSERT_EQ(r.exit_code, 0) << r;
  r = Run("simulate" + config + " --duration_s=0.2 --out=sim.mat");
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_TRUE(NothingWrittenBut({"sim.csv", "sim.mat"}));

  Signal s;
  std::string error;
  ASSERT_TRUE(ReadSignalCsv(work_ / "sim.csv", &s, &error)) << error;
  std::vector<double> de;
  ASSERT_TRUE(ReadMatVector((work_ / "sim.mat").string(), "Xsim_DE_time", &de, &error)) << error;
  ASSERT_EQ(de.size(), 2400u);
  ASSERT_EQ(s.value.size(), de.size());
  for (size_t i = 0; i < de.size(); ++i) {
    const double expected = s.value[i] / kG;
    ASSERT_NEAR(de[i], expected, 1e-12 * std::fabs(expected) + 1e-300) << "sample " << i;
  }
  double rpm = 0.0;
  ASSERT_TRUE(ReadMatScalar((work_ / "sim.mat").string(), "XsimRPM", &rpm, &error)) << error;
  EXPECT_EQ(rpm, 1772.0);
}

TEST_F(CliTest, SimulateUnstableStepIsRefusedWithAStepThatWould) {
  // The 15 kHz resonator at 10 kHz output: 1e-4 s divides the output period but is unstable.
  const std::string config =
      RunConfig("unstable.yaml", "rigs/sawalhi_15k.yaml",
                "  output_fs_hz: 10000\n  step_s: 1.0e-4\n  duration_s: 0.1\n");
  const RunResult r = Run("simulate --config=" + Quote(config) + " --out=o.csv --json=o.json");
  EXPECT_EQ(r.exit_code, 3) << r;
  EXPECT_TRUE(HasText(r.err, "unstable.yaml"));
  EXPECT_TRUE(HasText(r.err, "integration step 0.0001 s is unstable"));
  EXPECT_TRUE(HasText(r.err, "or 0 to choose it automatically"));
  // It names a step that would do: below the stability limit it states.
  const size_t limit_at = r.err.find("stable only for h ≤ ");
  const size_t use_at = r.err.find("Use step_s: ");
  ASSERT_NE(limit_at, std::string::npos) << r;
  ASSERT_NE(use_at, std::string::npos) << r;
  const double limit =
      std::strtod(r.err.c_str() + limit_at + std::string("stable only for h ≤ ").size(), nullptr);
  const double use =
      std::strtod(r.err.c_str() + use_at + std::string("Use step_s: ").size(), nullptr);
  EXPECT_GT(use, 0.0);
  EXPECT_LT(use, limit);
  EXPECT_LT(limit, 1e-4);
  // The suggested step, pasted back as it is printed, is accepted.
  const std::string fixed =
      RunConfig("fixed.yaml", "rigs/sawalhi_15k.yaml",
                "  output_fs_hz: 10000\n  step_s: " +
                    r.err.substr(use_at + 12, r.err.find(' ', use_at + 12) - use_at - 12) +
                    "\n  duration_s: 0.05\n");
  const RunResult ok = Run("simulate --config=" + Quote(fixed) + " --out=f.csv");
  EXPECT_EQ(ok.exit_code, 0) << ok;
  std::filesystem::remove(work_ / "f.csv");
  std::filesystem::remove(work_ / "fixed.yaml");
  EXPECT_TRUE(NothingWrittenBut({"unstable.yaml"}));
}

TEST_F(CliTest, SimulateStepThatDoesNotDivideTheOutputPeriod) {
  // Refused by the config loader at the key's line: bad input, exit 2.
  const std::string config = RunConfig("nodivide.yaml", "rigs/sawalhi_3k3.yaml",
                                       "  output_fs_hz: 12000\n  step_s: 5.0e-5\n");
  const RunResult r = Run("simulate --config=" + Quote(config) + " --out=o.csv --json=o.json");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "nodivide.yaml:"));
  EXPECT_TRUE(HasText(r.err, "key 'simulation.step_s' = 5e-05 s must divide the output period"));
  EXPECT_TRUE(HasText(r.err, "1/12000 Hz"));
  EXPECT_TRUE(HasText(r.err, "use 1/(12000·M) s"));
  EXPECT_TRUE(NothingWrittenBut({"nodivide.yaml"}));
}

TEST_F(CliTest, SimulateStepEqualToTheOutputPeriod) {
  // Stable for the 3.3 kHz rig, but the anti-alias filter needs two steps per sample.
  const std::string config = RunConfig("onestep.yaml", "rigs/sawalhi_3k3.yaml",
                                       "  output_fs_hz: 10000\n  step_s: 1.0e-4\n");
  const RunResult r = Run("simulate --config=" + Quote(config) + " --out=o.csv");
  EXPECT_EQ(r.exit_code, 3) << r;
  EXPECT_TRUE(HasText(r.err, "equals the output period"));
  EXPECT_TRUE(HasText(r.err, "at least two steps per output sample"));
  EXPECT_TRUE(NothingWrittenBut({"onestep.yaml"}));
}

TEST_F(CliTest, SimulateStepOutsideTheOutputPeriodIsBadInput) {
  const std::string config = RunConfig("bigstep.yaml", "rigs/sawalhi_3k3.yaml", "  step_s: 0.5\n");
  const RunResult r = Run("simulate --config=" + Quote(config) + " --out=o.csv --json=o.json");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "bigstep.yaml"));
  EXPECT_TRUE(HasText(r.err, "key 'simulation.step_s' = 0.5 s must divide the output period"));
  EXPECT_TRUE(NothingWrittenBut({"bigstep.yaml"}));
}

TEST_F(CliTest, SimulateOutputDirectoryThatDoesNotExist) {
  const std::string config = " --config=" + Quote(Config("runs/cwru_131_outer_007.yaml"));
  RunResult r = Run("simulate" + config + " --duration_s=0.2 --out=nodir/o.csv --json=o.json");
  EXPECT_EQ(r.exit_code, 4) << r;
  EXPECT_TRUE(HasText(r.err, "cannot write 'nodir/o.csv': directory 'nodir' does not exist"));
  EXPECT_TRUE(HasText(r.err, "create it first"));
  EXPECT_TRUE(NothingWrittenBut({}));

  r = Run("simulate" + config + " --duration_s=0.2 --out=o.csv --json=nodir/o.json");
  EXPECT_EQ(r.exit_code, 4) << r;
  EXPECT_TRUE(HasText(r.err, "nodir/o.json"));
  EXPECT_TRUE(NothingWrittenBut({}));
}

TEST_F(CliTest, SimulateRemovesTheSignalWhenTheSummaryCannotBeWritten) {
  // The JSON path cannot be created although its directory exists (/proc/self takes no new
  // files, not even from root): the signal is written first, then removed again. (A JSON path
  // that is a directory is refused before anything runs: hostile_paths_test.)
  const RunResult r = Run("simulate --config=" + Quote(Config("runs/cwru_131_outer_007.yaml")) +
                          " --duration_s=0.05 --out=o.csv --json=/proc/self/s.json");
  EXPECT_EQ(r.exit_code, 4) << r;
  EXPECT_TRUE(HasText(r.err, "cannot write '/proc/self/s.json'"));
  EXPECT_TRUE(NothingWrittenBut({}));
  fs::create_directories(work_ / "taken");
  const RunResult t = Run("simulate --config=" + Quote(Config("runs/cwru_131_outer_007.yaml")) +
                          " --duration_s=0.05 --out=o.csv --json=taken");
  EXPECT_EQ(t.exit_code, 4) << t;
  EXPECT_TRUE(HasText(t.err, "cannot write 'taken': it is a directory, not a file"));
  EXPECT_TRUE(NothingWrittenBut({"taken"}));
}

TEST_F(CliTest, SimulateConfigWithAMisspeltKey) {
  const std::string config =
      Write("typo.yaml", "bearing: " + Quote(Config("bearings/skf6205.yaml")) +
                             "\nrig: " + Quote(Config("rigs/sawalhi_3k3.yaml")) +
                             "\n"
                             "operating:\n"
                             "  speed_rpm: 1772\n"
                             "  bearing_load_n: 500\n"
                             "contact:\n"
                             "  clearence_um: 5\n");  // line 7
  const RunResult r = Run("simulate --config=" + Quote(config) + " --out=o.csv --json=o.json");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err,
                      "typo.yaml:7:3: unknown key 'contact.clearence_um' (did you mean "
                      "'clearance_um'?)"));
  EXPECT_TRUE(NothingWrittenBut({"typo.yaml"}));
}

TEST_F(CliTest, SimulateUsageErrors) {
  const std::string config = " --config=" + Quote(Config("runs/cwru_131_outer_007.yaml"));
  RunResult r = Run("simulate --out=o.csv");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "--config=FILE is required"));

  r = Run("simulate" + config);
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "--out=FILE.csv or --out=FILE.mat is required"));

  r = Run("simulate" + config + " --out=o.txt");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "--out must end in .csv or .mat (got 'o.txt')"));

  r = Run("simulate" + config + " --out=o.csv --duration_s=-1");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "--duration_s must lie in (0, 3600] s"));

  r = Run("simulate --config=absent.yaml --out=o.csv --json=o.json");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "absent.yaml"));
  EXPECT_TRUE(HasText(r.err, "no such file"));
  EXPECT_TRUE(NothingWrittenBut({}));
}

// ---------------------------------------------------------------------------------------------
// study.

TEST_F(CliTest, StudyWritesCsvMarkdownAndPlot) {
  const RunResult r = Run("study --name=film_vs_load --out_dir=out");
  ASSERT_EQ(r.exit_code, 0) << r;
  const fs::path out = work_ / "out";
  EXPECT_TRUE(fs::is_regular_file(out / "film_vs_load.csv"));
  EXPECT_TRUE(fs::is_regular_file(out / "film_vs_load.md"));
  EXPECT_GT(fs::file_size(out / "film_vs_load.csv"), 100u);
  EXPECT_TRUE(HasText(ReadFile(out / "film_vs_load.md"), "film_vs_load"));
  const bool have_gnuplot = std::system("command -v gnuplot >/dev/null 2>&1") == 0;
  EXPECT_EQ(fs::is_regular_file(out / "film_vs_load.svg"), have_gnuplot);
  EXPECT_TRUE(HasText(r.out, "wrote "));
  for (const auto& entry : fs::recursive_directory_iterator(work_)) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp."), std::string::npos) << entry.path();
  }
}

TEST_F(CliTest, StudyWithoutPlot) {
  const RunResult r = Run("study --name=film_vs_load --out_dir=out --nosvg");
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_TRUE(NothingWrittenBut({"out", "film_vs_load.csv", "film_vs_load.md"}));
}

TEST_F(CliTest, StudyBadInput) {
  RunResult r = Run("study --name=nope --out_dir=out");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "unknown study 'nope'"));
  for (const char* name :
       {"film_vs_load", "film_vs_speed", "stiffness_vs_load", "stiffness_vs_speed"}) {
    EXPECT_TRUE(HasText(r.err, name));
  }
  EXPECT_TRUE(NothingWrittenBut({}));

  r = Run("study --out_dir=out");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "--name is required, one of: film_vs_load"));

  r = Run("study --name=film_vs_load");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "--out_dir=DIR is required"));

  r = Run("study --name=film_vs_load --out_dir=out --bearing=missing.yaml");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "missing.yaml"));
  EXPECT_TRUE(NothingWrittenBut({}));
}

TEST_F(CliTest, VibrationStudyTakesItsFlagsFromTheCommandLine) {
  // A reduced Fig. 21 through the binary: two speeds, one load, 0.5 s each; the BPFO line rises
  // with speed (vibration_studies_test checks the physics; this checks the flags arrive).
  const RunResult r = Run("study --name=bpfo_vs_speed --out_dir=out --nosvg --rpms=1800,2400 "
                          "--loads_n=500 --duration_s=0.5 --harmonics=2 --band=2300:4300");
  ASSERT_EQ(r.exit_code, 0) << r;
  std::istringstream csv(ReadFile(work_ / "out" / "bpfo_vs_speed.csv"));
  std::string header, line;
  std::getline(csv, header);
  std::vector<std::string> names;
  {
    std::istringstream h(header);
    for (std::string c; std::getline(h, c, ',');) names.push_back(c);
  }
  std::vector<std::vector<std::string>> rows;
  while (std::getline(csv, line)) {
    std::istringstream l(line);
    std::vector<std::string> cells;
    for (std::string c; std::getline(l, c, ',');) cells.push_back(c);
    rows.push_back(cells);
  }
  ASSERT_EQ(rows.size(), 2u) << header;
  const auto column = [&](const std::string& name) {
    for (size_t i = 0; i < names.size(); ++i) {
      if (names[i] == name) return i;
    }
    ADD_FAILURE() << "no column " << name << " in " << header;
    return size_t{0};
  };
  const size_t rpm = column("rpm"), a1 = column("h1_amplitude_m_s2");
  EXPECT_EQ(std::stod(rows[0][rpm]), 1800.0);
  EXPECT_EQ(std::stod(rows[1][rpm]), 2400.0);
  EXPECT_GT(std::stod(rows[1][a1]), std::stod(rows[0][a1]));
  EXPECT_EQ(header.find("h3_"), std::string::npos) << header;  // --harmonics=2

  RunResult bad = Run("study --name=bpfo_vs_speed --out_dir=out2 --friction=0");
  EXPECT_EQ(bad.exit_code, 2) << bad;
  EXPECT_TRUE(HasText(bad.err, "friction"));
  bad = Run("study --name=film_vs_load --out_dir=out2 --rpms=1800");
  EXPECT_EQ(bad.exit_code, 2) << bad;
  EXPECT_FALSE(fs::exists(work_ / "out2"));
}

// --- diagnose and envelope ---

std::string CwruRecord(const std::string& number) {
  const char* env = getenv("BEARINGCAL_DATA_DIR");
  const std::string dir = env != nullptr && *env != '\0' ? env : BEARINGCAL_DEFAULT_DATA_DIR;
  return dir + "/" + number + ".mat";
}

TEST_F(CliTest, DiagnoseWritesTableJsonAndPlot) {
  const RunResult r = Run("diagnose --record=" + Quote(CwruRecord("131")) + " --bearing=" +
                          Quote(Config("bearings/skf6205.yaml")) +
                          " --json=d.json --plot=d.svg");
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_TRUE(HasText(r.out, "verdict: outer_race"));
  EXPECT_TRUE(HasText(r.out, "bpfo       1"));
  const json j = json::parse(ReadFile(work_ / "d.json"));
  EXPECT_EQ(j["record"], "131");
  EXPECT_EQ(j["fault"], "outer_race");
  EXPECT_EQ(j["rpm"], 1773.0);
  EXPECT_EQ(j["peaks"][0]["family"], "bpfo");
  EXPECT_NEAR(j["peaks"][0]["found_hz"].get<double>(), 106.3, 0.2);  // the paper's 106.3 Hz
  const bool have_gnuplot = std::system("command -v gnuplot >/dev/null 2>&1") == 0;
  if (have_gnuplot) {
    const std::string svg = ReadFile(work_ / "d.svg");
    EXPECT_TRUE(HasText(svg, "<svg"));
    EXPECT_TRUE(HasText(svg, "1xBPFO"));  // the tracked harmonics are labelled
  }
  EXPECT_TRUE(NothingWrittenBut({"d.json", "d.svg"}));
}

TEST_F(CliTest, SimulatedOuterRaceRecordIsDiagnosedAsOuterRace) {
  // The tool's two halves agree: what `simulate` writes, `diagnose` reads (rate and speed from
  // the file) and diagnoses as the defect it was given, at the BPFO of the geometry.
  RunResult r = Run("simulate --config=" + Quote(Config("runs/cwru_131_outer_007.yaml")) +
                    " --duration_s=3 --out=sim.mat");
  ASSERT_EQ(r.exit_code, 0) << r;
  r = Run("diagnose --record=sim.mat --bearing=" + Quote(Config("bearings/skf6205.yaml")) +
          " --json=d.json");
  ASSERT_EQ(r.exit_code, 0) << r;
  const json j = json::parse(ReadFile(work_ / "d.json"));
  EXPECT_EQ(j["fault"], "outer_race") << j["explanation"];
  EXPECT_EQ(j["fs_source"], "file");
  EXPECT_EQ(j["rpm_source"], "file");
  EXPECT_NEAR(j["peaks"][0]["found_hz"].get<double>() / j["fault_frequencies_hz"]["bpfo"].get<double>(),
              1.0, 0.005);
}

TEST_F(CliTest, EnvelopeExportsTheSpectrumAsCsv) {
  const RunResult r = Run("envelope --record=" + Quote(CwruRecord("130")) + " --bearing=" +
                          Quote(Config("bearings/skf6205.yaml")) + " --band=2000:4000 --csv=e.csv");
  ASSERT_EQ(r.exit_code, 0) << r;
  std::istringstream csv(ReadFile(work_ / "e.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "frequency_hz,amplitude,amplitude_db");
  int rows = 0;
  double f = -1, a = 0, db = 0, last_f = -1, best = 0, best_f = 0;
  char comma;
  while (std::getline(csv, line)) {
    std::istringstream row(line);
    row >> f >> comma >> a >> comma >> db;
    ASSERT_TRUE(row) << line;
    EXPECT_GT(f, last_f);
    last_f = f;
    if (f > 50 && a > best) {
      best = a;
      best_f = f;
    }
    ++rows;
  }
  EXPECT_GT(rows, 5000);
  EXPECT_NEAR(best_f, 107.6, 0.3);  // the strongest line above 50 Hz is BPFO (record 130)
}

TEST_F(CliTest, DiagnoseBadInputLeavesNothing) {
  const std::string bearing = " --bearing=" + Quote(Config("bearings/skf6205.yaml"));
  // Truncated .mat.
  {
    std::ifstream in(CwruRecord("130"), std::ios::binary);
    std::string head(50000, '\0');
    in.read(head.data(), head.size());
    std::ofstream(work_ / "cut.mat", std::ios::binary) << head;
  }
  RunResult r = Run("diagnose --record=cut.mat" + bearing + " --json=d.json");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "truncated"));
  EXPECT_TRUE(NothingWrittenBut({"cut.mat"}));
  // No such channel: the ones that exist are named.
  r = Run("diagnose --record=" + Quote(CwruRecord("97")) + " --channel=BA" + bearing +
          " --json=d.json");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "no channel BA"));
  EXPECT_TRUE(HasText(r.err, "DE (X097_DE_time), FE (X097_FE_time)"));
  // NaN in a CSV: how many and where.
  Write("nan.csv", "accel_g\n0.1\n0.2\nnan\n0.3\n");
  r = Run("diagnose --record=nan.csv --fs_hz=12000 --rpm=1797" + bearing + " --json=d.json");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "1 non-finite sample"));
  EXPECT_TRUE(HasText(r.err, "line 4"));
  // A rate that puts the fault frequencies beyond Nyquist.
  r = Run("diagnose --record=" + Quote(CwruRecord("130")) + " --fs_hz=200" + bearing +
          " --json=d.json");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "Nyquist"));
  // A band that is not a band; a plot that is not SVG; a missing --record.
  r = Run("diagnose --record=" + Quote(CwruRecord("130")) + " --band=4000:2000" + bearing);
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "HI must be above LO"));
  r = Run("diagnose --record=" + Quote(CwruRecord("130")) + " --plot=p.png" + bearing);
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "--plot must name an .svg file"));
  r = Run("diagnose" + bearing);
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "--record"));
  EXPECT_TRUE(NothingWrittenBut({"cut.mat", "nan.csv"}));
}

// --- twin and calibrate ---

TEST_F(CliTest, TwinWritesTheReportWithTheIssuesFields) {
  const std::string config = Write(
      "twin.yaml", "model: " + Quote(Config("runs/cwru_131_outer_007.yaml")) +
                       "\ncalibration:\n  segment_s: 0.5\n  starts: 0\n  refine: 1\n"
                       "  max_iterations: 20\n  parameters:\n"
                       "    - {name: resonator_frequency_hz, initial: 3000, lower: 1500, upper: 5500}\n"
                       "    - {name: resonator_damping_ratio, initial: 0.05, lower: 0.01, upper: 0.3}\n"
                       "twin:\n  duration_s: 3\n  truth: {resonator_frequency_hz: 3000, "
                       "resonator_damping_ratio: 0.05}\n");
  const RunResult r = Run("twin --config=" + Quote(config) + " --out_dir=out");
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_TRUE(HasText(r.out, "resonator_frequency_hz"));
  const json j = json::parse(ReadFile(work_ / "out" / "report.json"));
  for (const char* key : {"parameters", "fit", "amplitude_gap", "gap_rms_db", "starts", "twin"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  const json& p0 = j["parameters"][0];
  for (const char* key :
       {"name", "unit", "free", "initial", "value", "std_error", "ci95_low", "ci95_high"}) {
    EXPECT_TRUE(p0.contains(key)) << key;
  }
  EXPECT_EQ(p0["name"], "resonator_frequency_hz");
  EXPECT_TRUE(p0["free"].get<bool>());
  EXPECT_NEAR(p0["value"].get<double>(), 3000.0, 150.0);
  for (const char* key : {"termination", "iterations", "cost_initial", "cost_final", "wall_s"}) {
    EXPECT_TRUE(j["fit"].contains(key)) << key;
  }
  const json& g = j["amplitude_gap"][0];
  for (const char* key : {"measured_db", "nominal_db", "calibrated_db"}) {
    EXPECT_TRUE(g.contains(key)) << key;
  }
  EXPECT_LT(j["gap_rms_db"]["calibrated"].get<double>(), j["gap_rms_db"]["nominal"].get<double>());
  // Fixed parameters are listed too, not free, except the fields a free one sets (k_r, c_r).
  bool fixed_listed = false;
  for (const json& p : j["parameters"]) {
    fixed_listed = fixed_listed || !p["free"].get<bool>();
    EXPECT_NE(p["name"], "resonator_stiffness");
  }
  EXPECT_TRUE(fixed_listed);
  // report.md and report.html beside it, and `report` regenerates them from the JSON alone.
  EXPECT_TRUE(fs::is_regular_file(work_ / "out" / "report.md"));
  EXPECT_TRUE(fs::is_regular_file(work_ / "out" / "report.html"));
  const RunResult again = Run("report --in=out/report.json --out=again");
  ASSERT_EQ(again.exit_code, 0) << again;
  const std::string md = ReadFile(work_ / "again" / "report.md");
  for (const char* section : {"## Summary", "## Parameters", "## Envelope spectra",
                              "## Amplitude gap", "## The gap explained", "## Attribution",
                              "## Correlations", "## Identifiability", "## Bootstrap",
                              "## Multi-start",
                              "## Convergence"}) {
    EXPECT_TRUE(HasText(md, section));
  }
  EXPECT_EQ(ReadFile(work_ / "again" / "report.html"), ReadFile(work_ / "out" / "report.html"));
  Write("not_a_report.json", "{\"record\": \"130\"}");
  const RunResult bad = Run("report --in=not_a_report.json --out_dir=x");
  EXPECT_EQ(bad.exit_code, 2) << bad;
  EXPECT_TRUE(HasText(bad.err, "not a bearingcal calibration report"));
  EXPECT_FALSE(fs::exists(work_ / "x"));
}

TEST_F(CliTest, CalibrateThatDoesNotConvergeExitsWithFiveAndStillReports) {
  const std::string config = Write(
      "cal.yaml", "model: " + Quote(Config("runs/cwru_131_outer_007.yaml")) +
                      "\nrecords:\n  - path: " + Quote(CwruRecord("131")) +
                      "\ncalibration:\n  starts: 0\n  refine: 1\n  max_iterations: 1\n"
                      "  parameters:\n    - {name: resonator_frequency_hz, lower: 1000, upper: 5500}\n"
                      "    - {name: resonator_damping_ratio, initial: 0.05, lower: 0.005, upper: 0.5}\n");
  const RunResult r = Run("calibrate --config=" + Quote(config) + " --out_dir=out");
  EXPECT_EQ(r.exit_code, 5) << r;
  EXPECT_TRUE(HasText(r.err, "did not converge"));
  const json j = json::parse(ReadFile(work_ / "out" / "report.json"));
  EXPECT_EQ(j["fit"]["termination"], "NO_CONVERGENCE");
  EXPECT_FALSE(j["fit"]["converged"].get<bool>());
  EXPECT_EQ(j["records"][0]["name"], "131");
}

TEST_F(CliTest, CalibrateBadConfigIsRefusedBeforeAnythingRuns) {
  const std::string config = Write(
      "bad.yaml", "model: " + Quote(Config("runs/cwru_131_outer_007.yaml")) +
                      "\nrecords:\n  - path: /nonexistent/131.mat\ncalibration:\n"
                      "  parameters:\n    - {name: resonator_freq, lower: 1000, upper: 5500}\n");
  const RunResult r = Run("calibrate --config=" + Quote(config) + " --out_dir=out");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "unknown parameter 'resonator_freq'"));
  EXPECT_TRUE(HasText(r.err, "does not exist"));
  EXPECT_TRUE(NothingWrittenBut({"bad.yaml"}));
  const RunResult h = Run("calibrate --help");
  EXPECT_EQ(h.exit_code, 0) << h;
  EXPECT_TRUE(HasText(h.out, "--out_dir"));
}

TEST_F(CliTest, CalibrateOfARecordInconsistentWithTheModelExitsWithEight) {
  // CWRU 198's BPFO line barely stands above its floor: the fit is refused as inadequate, and
  // report.json (no md, no html) says why; nothing else is written.
  if (!fs::exists(CwruRecord("198"))) GTEST_SKIP() << "no CWRU record 198";
  const RunResult r =
      Run("calibrate --config=" + Quote(Config("calibrations/calibrate_198.yaml")) + " --out_dir=out");
  EXPECT_EQ(r.exit_code, 8) << r;
  EXPECT_TRUE(HasText(r.err, "record 198 is inconsistent with the model's defect"));
  EXPECT_TRUE(HasText(r.out, "status: inadequate"));
  const json j = json::parse(ReadFile(work_ / "out" / "report.json"));
  EXPECT_EQ(j["status"], "inadequate");
  EXPECT_LT(j["records"][0]["prominence_db"].get<double>(), 10.0);
  EXPECT_FALSE(fs::exists(work_ / "out" / "report.html"));
}

TEST_F(CliTest, CompareRefusesABadComparisonBeforeAnyFit) {
  Write("one.yaml", "variants:\n  - {name: a, config: " + Quote(Config("calibrations/calibrate_131.yaml")) +
                        "}\n");
  RunResult r = Run("compare --config=one.yaml --out_dir=out");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "a comparison needs at least two variants (got 1)"));
  EXPECT_TRUE(NothingWrittenBut({"one.yaml"}));
  r = Run("compare --out_dir=out");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "--config=FILE is required"));
  r = Run("check --config=" + Quote(SourceDir() + "/configs/comparisons/predict_131_133.yaml"));
  EXPECT_EQ(r.exit_code, 0) << r;
  EXPECT_TRUE(HasText(r.out, "a valid model comparison (3 variants)"));
}

TEST_F(CliTest, CalibrateRecordOverride) {
  // What a calibrate item with `record:` runs: the config's records replaced by that file.
  const std::string config = Config("calibrations/calibrate_131.yaml");
  RunResult r = Run("calibrate --config=" + Quote(config) + " --out_dir=out --quiet --record=" +
                    Quote((work_ / "no.mat").string()) + " --channel=FE");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "no.mat"));
  EXPECT_FALSE(fs::exists(work_ / "out" / "report.json"));
  r = Run("calibrate --config=" + Quote(config) + " --out_dir=out --quiet --channel=FE");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "--channel applies only with --record=FILE"));
}

TEST_F(CliTest, BatchItemsBecomeTheSubcommandsTheyName) {
  // item.json records the command each item ran: this executable, the item's subcommand and its
  // flags. The calibrate and diagnose items fail at once (their record does not exist).
  const std::string missing = (work_ / "no.mat").string();
  const std::string run = Config("runs/cwru_131_outer_007.yaml");
  const std::string cal = Config("calibrations/calibrate_131.yaml");
  const std::string bearing = Config("bearings/skf6205.yaml");
  Write("m.yaml", "items:\n"
                  "  - {name: c, kind: calibrate, config: " + Quote(cal) + ", record: " +
                      Quote(missing) + ", channel: FE}\n"
                  "  - {name: s, kind: simulate, config: " + Quote(run) + ", duration_s: 0.1}\n"
                  "  - {name: d, kind: diagnose, record: " + Quote(missing) + ", bearing: " +
                      Quote(bearing) + ", band: '1000:3000'}\n");
  const RunResult r = Run("batch --manifest=m.yaml --out_dir=out --quiet");
  EXPECT_EQ(r.exit_code, 6) << r;
  const std::string out = fs::canonical(work_ / "out").string();
  const auto command = [&](const std::string& item) {
    const json j = json::parse(ReadFile(work_ / "out" / item / "item.json"));
    std::vector<std::string> c = j["command"].get<std::vector<std::string>>();
    EXPECT_EQ(fs::canonical(c.at(0)), fs::canonical(BEARINGCAL_EXE)) << item;
    c.erase(c.begin());
    return c;
  };
  EXPECT_EQ(command("c"), (std::vector<std::string>{"calibrate", "--config=" + cal,
                                                    "--record=" + missing, "--channel=FE",
                                                    "--out_dir=" + out + "/c", "--quiet"}));
  EXPECT_EQ(command("s"), (std::vector<std::string>{"simulate", "--config=" + run,
                                                    "--duration_s=0.10000000000000001",
                                                    "--out=" + out + "/s/signal.mat",
                                                    "--json=" + out + "/s/simulation.json"}));
  EXPECT_EQ(command("d"), (std::vector<std::string>{"diagnose", "--record=" + missing,
                                                    "--bearing=" + bearing, "--band=1000:3000",
                                                    "--json=" + out + "/d/diagnosis.json",
                                                    "--plot=" + out + "/d/ses.svg"}));
  EXPECT_TRUE(fs::exists(work_ / "out" / "s" / "signal.mat"));
  const std::string csv = ReadFile(work_ / "out" / "summary.csv");
  EXPECT_TRUE(HasText(csv, "c,calibrate,failed,2,"));
  EXPECT_TRUE(HasText(csv, "s,simulate,ok,0,"));
}

TEST_F(CliTest, BatchFlagErrorsRunNothing) {
  Write("m.yaml", "items:\n  - {name: a, kind: twin, config: t.yaml}\n");
  RunResult r = Run("batch --manifest=m.yaml --out_dir=out --jobs=0");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "--jobs=0 must lie in [1, 256]"));
  r = Run("batch --manifest=m.yaml --out_dir=out --threads=-2");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "--threads=-2 must lie in [1, 256]"));
  r = Run("calibrate --config=m.yaml --out_dir=out --threads=257");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "calibrate: --threads=257 must lie in [1, 256]"));
  r = Run("batch --manifest=missing.yaml --out_dir=out");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "missing.yaml"));
  r = Run("batch --out_dir=out");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "--manifest=FILE is required"));
  EXPECT_TRUE(NothingWrittenBut({"m.yaml"}));
  // A folder in out_dir with an item's name that the batch did not write is not overwritten.
  fs::create_directories(work_ / "out" / "a");
  std::ofstream(work_ / "out" / "a" / "mine.txt") << "precious";
  r = Run("batch --manifest=m.yaml --out_dir=out");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "exists but is not a batch item's folder (no item.json); move it "
                             "away or choose another --out_dir"));
  EXPECT_TRUE(fs::exists(work_ / "out" / "a" / "mine.txt"));
}

TEST_F(CliTest, CheckValidatesRunAndCalibrationConfigsWithoutRunning) {
  RunResult r = Run("check --config=" + Quote(Config("runs/cwru_131_outer_007.yaml")));
  EXPECT_EQ(r.exit_code, 0) << r;
  EXPECT_TRUE(HasText(r.out, "a valid run config"));
  r = Run("check --config=" + Quote(Config("bearings/skf6205.yaml")));
  EXPECT_EQ(r.exit_code, 0) << r;
  EXPECT_TRUE(HasText(r.out, "a valid bearing file (SKF 6205-2RS JEM, 9 balls)")) << r;
  r = Run("check --config=" + Quote(Config("rigs/sawalhi_3k3.yaml")));
  EXPECT_EQ(r.exit_code, 0) << r;
  EXPECT_TRUE(HasText(r.out, "a valid rig file")) << r;
  r = Run("check --config=" + Quote(Write("rig.yaml", "shaft: {mass_kg: -1}\n")));
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "rig.yaml:1:")) << r;
  r = Run("check --config=" + Quote(Config("batches/cwru_outer_007.yaml")));
  EXPECT_EQ(r.exit_code, 0) << r;
  EXPECT_TRUE(HasText(r.out, "a valid batch manifest (8 items: 4 calibrate, 4 diagnose)")) << r;
  r = Run("check --config=" + Quote(Config("calibrations/calibrate_130_133.yaml")));
  EXPECT_EQ(r.exit_code, 0) << r;
  EXPECT_TRUE(HasText(r.out, "4 free parameters, 4 records"));
  const std::string bad = Write(
      "bad.yaml", "model: " + Quote(Config("runs/cwru_131_outer_007.yaml")) +
                      "\ncalibration:\n  familly: bpfo\n  parameters:\n"
                      "    - {name: shaft_damping, initial: 9000, lower: 100, upper: 5000}\n");
  r = Run("check --config=" + Quote(bad));
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "bad.yaml:3:3: unknown key 'calibration.familly' (did you mean 'family'?)"));
  EXPECT_TRUE(HasText(r.err, "outside its bounds"));
  r = Run("check --config=" + Quote(Write("run.yaml", "bearing: nope.yaml\n")));
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "run.yaml"));
  EXPECT_TRUE(NothingWrittenBut({"bad.yaml", "run.yaml", "rig.yaml"}));
}

// ---------------------------------------------------------------------------------------------
// The bad-input matrix of docs/errors.md: the rows not covered by the readers' own tests.

// Writes X130_DE_time (n samples) and X130RPM = 1797 with matio in `version`, compressed or not.
bool WriteMatVersion(const std::string& path, mat_ft version, matio_compression compression,
                     const std::vector<double>& samples) {
  mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, version);
  if (mat == nullptr) return false;
  size_t dims[2] = {samples.size(), 1};
  std::vector<double> data = samples;
  matvar_t* de = Mat_VarCreate("X130_DE_time", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, data.data(), 0);
  double rpm = 1797;
  size_t one[2] = {1, 1};
  matvar_t* r = Mat_VarCreate("X130RPM", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, one, &rpm, 0);
  const bool ok = de != nullptr && r != nullptr && Mat_VarWrite(mat, de, compression) == 0 &&
                  Mat_VarWrite(mat, r, compression) == 0;
  Mat_VarFree(de);
  Mat_VarFree(r);
  Mat_Close(mat);
  return ok;
}

TEST_F(CliTest, MatVersionsCompressionAndAWrongVersion) {
  std::vector<double> samples(20000);
  for (size_t i = 0; i < samples.size(); ++i) samples[i] = std::sin(0.37 * i) * 1e-3 * (i % 97);
  struct Case {
    const char* name;
    mat_ft version;
    matio_compression compression;
  };
  for (const Case& c : {Case{"v5_zlib.mat", MAT_FT_MAT5, MAT_COMPRESSION_ZLIB},
                        Case{"v73.mat", MAT_FT_MAT73, MAT_COMPRESSION_NONE},
                        Case{"v4.mat", MAT_FT_MAT4, MAT_COMPRESSION_NONE}}) {
    SCOPED_TRACE(c.name);
    const std::string path = (work_ / c.name).string();
    ASSERT_TRUE(WriteMatVersion(path, c.version, c.compression, samples));
    Recording rec;
    std::string error;
    ASSERT_TRUE(ReadRecording(path, ReadOptions(), &rec, &error)) << error;
    EXPECT_EQ(rec.samples, samples);  // bit for bit
    EXPECT_EQ(rec.record, "130");
    EXPECT_EQ(rec.fs_hz, 12000.0);    // from the catalogue
    EXPECT_EQ(rec.rpm, 1797.0);
  }
  // A Level 5 header whose version field is not 0x0100: refused by name.
  std::string bytes = ReadFile(CwruRecord("130")).substr(0, 4096);
  bytes[124] = 0x00;
  bytes[125] = 0x03;
  Write("badversion.mat", bytes);
  const RunResult r = Run("diagnose --record=badversion.mat --bearing=" +
                          Quote(Config("bearings/skf6205.yaml")));
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "badversion.mat")) << r;
  EXPECT_TRUE(HasText(r.err, "not a MATLAB MAT file")) << r;
}

TEST_F(CliTest, FaultFrequenciesBeyondNyquistAreRefused) {
  // 130 at a claimed 150 Hz: BPFO·(1 + slip) and its sidebands pass Nyquist (75 Hz).
  const RunResult r = Run("diagnose --record=" + Quote(CwruRecord("130")) +
                          " --fs_hz=150 --bearing=" + Quote(Config("bearings/skf6205.yaml")));
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "too close to the Nyquist frequency 75 Hz of a 150 Hz record")) << r;
  EXPECT_TRUE(HasText(r.err, "check --fs_hz and --rpm")) << r;
}

TEST_F(CliTest, ASpeedOfZeroIsRefused) {
  std::string run = ReadFile(Config("runs/cwru_131_outer_007.yaml"));
  run.replace(run.find("speed_rpm: 1772"), 15, "speed_rpm: 0");
  const std::string dir = Config("runs");
  for (const char* part : {"../bearings/", "../rigs/"}) {
    const size_t at = run.find(part);
    run.replace(at, 3, dir + "/../");
  }
  Write("zero.yaml", run);
  RunResult r = Run("check --config=zero.yaml");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "zero.yaml:7:14: key 'operating.speed_rpm' = 0 is unphysical")) << r;
  r = Run("frequencies --bearing=" + Quote(Config("bearings/skf6205.yaml")) + " --rpm=0");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "--rpm")) << r;
}

TEST_F(CliTest, IncludeCyclesAreRefused) {
  Write("self.yaml", "bearing: self.yaml\nrig: " + Quote(Config("rigs/sawalhi_3k3.yaml")) +
                         "\noperating: {speed_rpm: 1772, bearing_load_n: 500}\n"
                         "defect: {location: outer_race, length_in: 0.007}\n");
  RunResult r = Run("check --config=self.yaml");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "self.yaml:1:1: bearing: names this run config itself (an include cycle)"))
      << r;
  // Two run configs naming each other as their rig.
  Write("a.yaml", "bearing: " + Quote(Config("bearings/skf6205.yaml")) + "\nrig: b.yaml\n"
                  "operating: {speed_rpm: 1772, bearing_load_n: 500}\n");
  Write("b.yaml", "bearing: " + Quote(Config("bearings/skf6205.yaml")) + "\nrig: a.yaml\n"
                  "operating: {speed_rpm: 1772, bearing_load_n: 500}\n");
  r = Run("check --config=a.yaml");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "is a run or calibration config (it has 'bearing:'), not a rig file; "
                             "includes are one level deep")) << r;
  // A calibration config naming itself, or another calibration config, as its model.
  Write("cal.yaml", "model: cal.yaml\ncalibration:\n  parameters:\n"
                    "    - {name: resonator_damping_ratio, initial: 0.05, lower: 0.01, upper: 0.3}\n");
  r = Run("check --config=cal.yaml");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "model: names this calibration config itself (an include cycle)")) << r;
  Write("cal2.yaml", "model: cal.yaml\ncalibration:\n  parameters: []\n");
  r = Run("check --config=cal2.yaml");
  EXPECT_EQ(r.exit_code, 2) << r;
  EXPECT_TRUE(HasText(r.err, "is a calibration config (it has its own 'model:'), not a run config"))
      << r;
}

TEST_F(CliTest, OutputFolderThatCannotBeWritten) {
  Write("afile", "x");
  RunResult r = Run("simulate --config=" + Quote(Config("runs/cwru_131_outer_007.yaml")) +
                    " --out=afile/x.csv");
  EXPECT_EQ(r.exit_code, 4) << r;
  EXPECT_TRUE(HasText(r.err, "cannot write 'afile/x.csv': 'afile' is a file, not a directory")) << r;
  // /proc/self takes no new folders, not even from root.
  r = Run("twin --config=" + Quote(Config("calibrations/twin_131.yaml")) + " --out_dir=/proc/self/out");
  EXPECT_EQ(r.exit_code, 4) << r;
  EXPECT_TRUE(HasText(r.err, "cannot create directory '/proc/self/out'")) << r;
  r = Run("batch --manifest=" + Quote(Write("m.yaml", "items:\n  - {name: a, kind: twin, config: t.yaml}\n")) +
          " --out_dir=afile/out");
  EXPECT_EQ(r.exit_code, 4) << r;
  EXPECT_TRUE(HasText(r.err, "afile")) << r;
  EXPECT_TRUE(NothingWrittenBut({"afile", "m.yaml"}));
}

TEST_F(CliTest, ADiskThatFillsLeavesNoHalfWrittenFile) {
  // A file-size limit of 64 KiB (ulimit -f, with SIGXFSZ ignored so that write() fails with
  // EFBIG, as on a full disk with ENOSPC): 10 s of signal does not fit.
  const std::string config = Quote(Config("runs/cwru_131_outer_007.yaml"));
  for (const char* out : {"big.csv", "big.mat"}) {
    SCOPED_TRACE(out);
    const std::string command = "sh -c " + Quote(std::string("ulimit -f 64; trap '' XFSZ; exec ") +
                                                 BEARINGCAL_EXE + " simulate --config=" + config +
                                                 " --duration_s=10 --out=" + out);
    const fs::path err = root_ / "stderr.txt";
    const int status = std::system(("cd " + Quote(work_.string()) + " && " + command + " 2>" +
                                    Quote(err.string()) + " >/dev/null").c_str());
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 4);
    const std::string message = ReadFile(err);
    EXPECT_TRUE(HasText(message, std::string("cannot write '") + out + "'")) << message;
    EXPECT_TRUE(HasText(message, "File too large") || HasText(message, "ulimit -f")) << message;
    EXPECT_TRUE(NothingWrittenBut({}));
  }
}

}  // namespace
}  // namespace bearingcal
