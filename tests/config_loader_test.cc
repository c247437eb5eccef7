// Loading bearing, rig and run configs (workflows/run_config.h): every shipped config loads with the
// values it states, and every bad config is refused with a message that names the file, the line,
// the key and the fix. Bad configs are written to a fresh temporary directory; they use the shipped
// bearing and rig files by absolute path unless the test is about those.
#include "workflows/run_config.h"

#include <stdlib.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "workflows/config_check.h"
#include "model/bearing.h"
#include "model/contact.h"
#include "model/defect.h"

namespace bearingcal {
namespace {

namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;

#define EXPECT_REL_NEAR(actual, expected, tol) \
  EXPECT_NEAR((actual), (expected), (tol)*std::fabs(static_cast<double>(expected)))

::testing::AssertionResult HasText(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "message\n"
                                       << text << "\ndoes not contain '" << part << "'";
}

std::string SourceDir() {
  const char* env = getenv("BEARINGCAL_SOURCE_DIR");
  return env != nullptr && *env != '\0' ? env : BEARINGCAL_SOURCE_DIR;
}
std::string ConfigDir() { return SourceDir() + "/configs"; }
std::string ShippedBearing() { return ConfigDir() + "/bearings/skf6205.yaml"; }
std::string ShippedRig() { return ConfigDir() + "/rigs/sawalhi_3k3.yaml"; }

// The YAML files of one shipped directory, sorted.
std::vector<std::string> YamlFilesIn(const std::string& dir) {
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.is_regular_file() && entry.path().extension() == ".yaml") {
      files.push_back(entry.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

int CountLines(const std::string& text) {
  return text.empty() ? 0 : 1 + static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

// ---------------------------------------------------------------------------------------------
// Shipped configs.

TEST(ShippedConfigsTest, EveryBearingFileLoads) {
  const std::vector<std::string> files = YamlFilesIn(ConfigDir() + "/bearings");
  ASSERT_GE(files.size(), 3u) << "expected skf6205, skf6203 and er16k in " << ConfigDir();
  for (const std::string& path : files) {
    SCOPED_TRACE(path);
    BearingGeometry g;
    std::string error;
    EXPECT_TRUE(LoadBearingFile(path, &g, &error)) << error;
    EXPECT_TRUE(g.IsValid(&error)) << error;
    EXPECT_FALSE(g.name.empty());
  }
}

TEST(ShippedConfigsTest, EveryRunConfigLoads) {
  const std::vector<std::string> files = YamlFilesIn(ConfigDir() + "/runs");
  ASSERT_GE(files.size(), 6u) << ConfigDir() + "/runs";
  for (const std::string& path : files) {
    SCOPED_TRACE(path);
    RunConfig run;
    std::string error;
    ASSERT_TRUE(LoadRunConfig(path, &run, &error)) << error;
    EXPECT_TRUE(run.setup.IsValid(&error)) << error;
    EXPECT_TRUE(run.params.IsValid(&error)) << error;
    EXPECT_TRUE(run.simulation.IsValid(&error)) << error;
    EXPECT_EQ(run.path, path);
    EXPECT_TRUE(fs::exists(run.bearing_path)) << run.bearing_path;
    EXPECT_TRUE(fs::exists(run.rig_path)) << run.rig_path;
    EXPECT_FALSE(run.rig_name.empty());
    // Every shipped run has a defect, 500 N on the bearing and a 5 um clearance.
    EXPECT_NE(run.setup.defect.location, DefectLocation::kNone);
    EXPECT_EQ(run.setup.load_mode, LoadMode::kBearingLoad);
    EXPECT_EQ(run.params.radial_load_n, 500.0);
    EXPECT_EQ(run.params.radial_clearance_m, 5e-6);
    EXPECT_GT(run.params.defect_depth_m, 0.0);
  }
}

TEST(ShippedConfigsTest, Skf6205Geometry) {
  BearingGeometry g;
  std::string error;
  ASSERT_TRUE(LoadBearingFile(ShippedBearing(), &g, &error)) << error;
  EXPECT_EQ(g.name, "SKF 6205-2RS JEM");
  EXPECT_EQ(g.num_balls, 9);
  EXPECT_REL_NEAR(g.ball_diameter_m, 7.94e-3, 1e-3);
  EXPECT_DOUBLE_EQ(g.ball_diameter_m, 0.3126 * kInchToMeter);
  EXPECT_DOUBLE_EQ(g.pitch_diameter_m, 1.537 * kInchToMeter);
  EXPECT_EQ(g.contact_angle_rad, 0.0);
  EXPECT_EQ(g.inner_conformity, 0.52);
  EXPECT_EQ(g.outer_conformity, 0.52);
  EXPECT_EQ(g.ball_material.youngs_modulus_pa, 2.08e11);
  EXPECT_EQ(g.race_material.youngs_modulus_pa, 2.08e11);
  EXPECT_EQ(g.ball_material.poisson_ratio, 0.3);
  // The file and the built-in definition agree.
  const BearingGeometry builtin = Skf6205();
  EXPECT_EQ(g.num_balls, builtin.num_balls);
  EXPECT_DOUBLE_EQ(g.ball_diameter_m, builtin.ball_diameter_m);
  EXPECT_DOUBLE_EQ(g.pitch_diameter_m, builtin.pitch_diameter_m);
}

TEST(ShippedConfigsTest, OtherBearingsGeometry) {
  BearingGeometry g;
  std::string error;
  ASSERT_TRUE(LoadBearingFile(ConfigDir() + "/bearings/skf6203.yaml", &g, &error)) << error;
  EXPECT_EQ(g.num_balls, 8);
  EXPECT_DOUBLE_EQ(g.ball_diameter_m, 0.2656 * kInchToMeter);
  EXPECT_DOUBLE_EQ(g.pitch_diameter_m, 1.122 * kInchToMeter);
  ASSERT_TRUE(LoadBearingFile(ConfigDir() + "/bearings/er16k.yaml", &g, &error)) << error;
  EXPECT_EQ(g.num_balls, 9);
  EXPECT_DOUBLE_EQ(g.ball_diameter_m, 0.3125 * kInchToMeter);
  EXPECT_DOUBLE_EQ(g.pitch_diameter_m, 1.516 * kInchToMeter);
}

TEST(ShippedConfigsTest, Cwru131Values) {
  const std::string path = ConfigDir() + "/runs/cwru_131_outer_007.yaml";
  RunConfig run;
  std::string error;
  ASSERT_TRUE(LoadRunConfig(path, &run, &error)) << error;
  EXPECT_EQ(run.bearing_path, fs::path(ShippedBearing()).lexically_normal().string());
  EXPECT_EQ(run.rig_path, fs::path(ShippedRig()).lexically_normal().string());
  EXPECT_EQ(run.rig_name, "Sawalhi-type rig, resonator at 3.3 kHz");
  const ModelSetup& s = run.setup;
  const ModelParameters<double>& p = run.params;
  EXPECT_EQ(s.geometry.num_balls, 9);
  // Operating point.
  EXPECT_EQ(s.shaft_rpm, 1772.0);
  EXPECT_EQ(s.load_mode, LoadMode::kBearingLoad);
  EXPECT_EQ(p.radial_load_n, 500.0);
  EXPECT_TRUE(s.gravity);
  // Lubricant and film.
  EXPECT_EQ(s.lubricant.viscosity_pa_s, 0.05);
  EXPECT_EQ(s.lubricant.pressure_viscosity_m2_per_n, 2.2e-8);
  EXPECT_EQ(s.film_model, FilmModel::kReferenceLoad);
  EXPECT_EQ(s.film_formula, FilmFormula::kMinimum);
  EXPECT_EQ(s.entrainment_speed_m_s, 3.0);
  // Rig: structural values, and the resonator from frequency and damping ratio.
  EXPECT_EQ(p.shaft_mass_kg, 3.2638);
  EXPECT_EQ(p.shaft_stiffness_n_per_m, 7.42e7);
  EXPECT_EQ(p.shaft_damping_n_s_per_m, 1376.8);
  EXPECT_EQ(p.pedestal_mass_kg, 6.638);
  EXPECT_EQ(p.pedestal_stiffness_n_per_m, 1.51e7);
  EXPECT_EQ(p.pedestal_damping_n_s_per_m, 2210.7);
  EXPECT_EQ(p.resonator_mass_kg, 1.0);
  const double k_r = (2.0 * kPi * 3300.0) * (2.0 * kPi * 3300.0);
  EXPECT_DOUBLE_EQ(p.resonator_stiffness_n_per_m, k_r);
  EXPECT_DOUBLE_EQ(p.resonator_damping_n_s_per_m, 2.0 * 0.05 * std::sqrt(k_r * 1.0));
  // Defect: 0.007 in converted exactly; depth 0.011 in; 270 deg.
  EXPECT_EQ(s.defect.location, DefectLocation::kOuterRace);
  EXPECT_EQ(s.defect.profile, DefectProfile::kSineEntryFlatExit);
  EXPECT_EQ(s.defect.length_m, 1.778e-4);
  EXPECT_EQ(s.defect.depth_m, 2.794e-4);
  EXPECT_DOUBLE_EQ(s.defect.angle_rad, 1.5 * kPi);
  EXPECT_EQ(s.defect.entry_fraction, 0.2);
  EXPECT_TRUE(s.defect.race_curvature);
  // Contact.
  EXPECT_EQ(p.radial_clearance_m, 5e-6);
  EXPECT_EQ(p.contact_loss_factor, 0.05);
  EXPECT_EQ(p.friction_coefficient, 0.01);
  EXPECT_EQ(s.damping_excitation_rad_s, 0.0);  // bpfo: the dynamics use 2π·BPFO
  EXPECT_FALSE(s.load_zone_mask);
  // Contact stiffness from the geometry (Hertz, exact ellipticity): docs/model.md §2 gives 9.30e9.
  EXPECT_TRUE(run.contact_stiffness_from_geometry);
  EXPECT_REL_NEAR(p.contact_stiffness_n_per_m1_5, 9.3e9, 0.03);
  EXPECT_DOUBLE_EQ(p.contact_stiffness_n_per_m1_5,
                   ComputeContactStiffness(s.geometry).combined_n_per_m1_5);
  // Defect depth from the sagitta cap: ≈ 0.83 um for 0.007 in on the 6205 outer race.
  EXPECT_TRUE(run.defect_depth_from_geometry);
  EXPECT_NEAR(p.defect_depth_m, 0.83e-6, 0.01e-6);
  EXPECT_DOUBLE_EQ(p.defect_depth_m, ComputeDefectGeometry(s.defect, s.geometry).effective_depth_m);
  // Slip, sensor, simulation.
  EXPECT_EQ(s.slip_jitter_rad, 0.01);
  EXPECT_EQ(s.seed, 1u);
  EXPECT_EQ(s.sensor, SensorOutput::kResonatorAcceleration);
  EXPECT_FALSE(run.output_in_g);
  EXPECT_EQ(run.simulation.output_fs_hz, 12000.0);
  EXPECT_EQ(run.simulation.duration_s, 1.0);
  EXPECT_EQ(run.simulation.transient_s, 0.1);
  EXPECT_EQ(run.simulation.step_s, 0.0);
  EXPECT_EQ(run.simulation.integrator, IntegratorKind::kRk4);
}

TEST(ShippedConfigsTest, Cwru48kUsesResonatorConstantsAndDefaults) {
  RunConfig run;
  std::string error;
  ASSERT_TRUE(LoadRunConfig(ConfigDir() + "/runs/cwru_48k_outer_007.yaml", &run, &error)) << error;
  EXPECT_EQ(run.setup.shaft_rpm, 1796.0);
  EXPECT_EQ(run.params.resonator_mass_kg, 1.0);
  EXPECT_EQ(run.params.resonator_stiffness_n_per_m, 8.8826e9);
  EXPECT_EQ(run.params.resonator_damping_n_s_per_m, 9424.8);
  EXPECT_EQ(run.simulation.output_fs_hz, 48000.0);
  // Omitted keys keep their documented defaults.
  EXPECT_EQ(run.setup.entrainment_speed_m_s, 0.0);  // kinematic
  EXPECT_EQ(run.setup.lubricant.viscosity_pa_s, 0.05);
  EXPECT_EQ(run.setup.defect.profile, DefectProfile::kSineEntryFlatExit);
  EXPECT_EQ(run.setup.defect.depth_m, 0.011 * kInchToMeter);
  EXPECT_DOUBLE_EQ(run.setup.defect.angle_rad, 1.5 * kPi);
  EXPECT_EQ(run.params.contact_loss_factor, 0.05);
  EXPECT_EQ(run.params.friction_coefficient, 0.01);
  EXPECT_EQ(run.simulation.transient_s, 0.1);
  EXPECT_EQ(run.simulation.step_s, 0.0);
}

TEST(ShippedConfigsTest, DefectLocationsAndDefaultAngles) {
  RunConfig run;
  std::string error;
  ASSERT_TRUE(LoadRunConfig(ConfigDir() + "/runs/cwru_ball_007.yaml", &run, &error)) << error;
  EXPECT_EQ(run.setup.defect.location, DefectLocation::kBall);
  EXPECT_EQ(run.setup.defect.angle_rad, 0.0);
  ASSERT_TRUE(LoadRunConfig(ConfigDir() + "/runs/cwru_inner_007.yaml", &run, &error)) << error;
  EXPECT_EQ(run.setup.defect.location, DefectLocation::kInnerRace);
  EXPECT_DOUBLE_EQ(run.setup.defect.angle_rad, 1.5 * kPi);
  ASSERT_TRUE(LoadRunConfig(ConfigDir() + "/runs/cwru_198_outer_014.yaml", &run, &error)) << error;
  EXPECT_EQ(run.setup.defect.length_m, 3.556e-4);  // exactly the decimal 0.014 in
  // A larger pit lets the ball drop deeper (sagitta grows as L²).
  EXPECT_NEAR(run.params.defect_depth_m, 4.0 * 0.827e-6, 0.05e-6);
}

// ---------------------------------------------------------------------------------------------
// Configs written by the tests.

class ConfigLoaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "config_loader_test.XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  // Writes `text` to dir_/name (creating subdirectories) and returns the path.
  std::string Write(const std::string& name, const std::string& text) {
    const fs::path path = fs::path(dir_) / name;
    fs::create_directories(path.parent_path());
    std::ofstream(path) << text;
    return path.string();
  }

  // The shipped bearing and rig by absolute path, on lines 1 and 2.
  static std::string Parts() {
    return "bearing: '" + ShippedBearing() + "'\nrig: '" + ShippedRig() + "'\n";
  }

  // A valid run config of 10 lines (the numbers below); `clearance_line` is line 10.
  static std::string GoodRun(const std::string& clearance_line = "  clearance_um: 5\n") {
    return Parts() +
           "operating:\n"              // 3
           "  speed_rpm: 1772\n"       // 4
           "  bearing_load_n: 500\n"   // 5
           "defect:\n"                 // 6
           "  location: outer_race\n"  // 7
           "  length_in: 0.007\n"      // 8
           "contact:\n" +              // 9
           clearance_line;             // 10
  }

  // Loads the run config at `path`, expects failure and returns the message.
  std::string LoadError(const std::string& path) {
    RunConfig run;
    std::string error;
    EXPECT_FALSE(LoadRunConfig(path, &run, &error)) << path << " should not load";
    EXPECT_FALSE(error.empty());
    return error;
  }

  std::string dir_;
};

TEST_F(ConfigLoaderTest, GoodRunLoads) {
  const std::string path = Write("good.yaml", GoodRun());
  RunConfig run;
  std::string error;
  ASSERT_TRUE(LoadRunConfig(path, &run, &error)) << error;
  EXPECT_EQ(run.params.radial_clearance_m, 5e-6);
  EXPECT_EQ(run.setup.defect.length_m, 1.778e-4);
}

TEST_F(ConfigLoaderTest, LengthUnitsInKeyNames) {
  for (const char* line : {"  clearance_um: 5\n", "  clearance_mm: 0.005\n",
                           "  clearance_m: 5.0e-6\n", "  clearance_in: 0.000196850393700787\n"}) {
    SCOPED_TRACE(line);
    const std::string path = Write("units.yaml", GoodRun(line));
    RunConfig run;
    std::string error;
    ASSERT_TRUE(LoadRunConfig(path, &run, &error)) << error;
    EXPECT_REL_NEAR(run.params.radial_clearance_m, 5e-6, 1e-12);
  }
}

TEST_F(ConfigLoaderTest, RelativeAndEnvironmentPaths) {
  // Relative to the run config's directory, as the shipped configs do.
  fs::create_directories(fs::path(dir_) / "bearings");
  fs::copy_file(ShippedBearing(), fs::path(dir_) / "bearings" / "mine.yaml");
  const std::string path =
      Write("runs/rel.yaml", "bearing: ../bearings/mine.yaml\nrig: '" + ShippedRig() +
                                 "'\noperating: {speed_rpm: 1772, "
                                 "bearing_load_n: 500}\n");
  RunConfig run;
  std::string error;
  ASSERT_TRUE(LoadRunConfig(path, &run, &error)) << error;
  EXPECT_EQ(run.bearing_path, (fs::path(dir_) / "bearings" / "mine.yaml").string());
  EXPECT_EQ(run.setup.geometry.num_balls, 9);

  // ${VAR} from the environment.
  setenv("BEARINGCAL_TEST_CONFIG_DIR", ConfigDir().c_str(), 1);
  const std::string env_path =
      Write("env.yaml",
            "bearing: ${BEARINGCAL_TEST_CONFIG_DIR}/bearings/skf6203.yaml\n"
            "rig: $BEARINGCAL_TEST_CONFIG_DIR/rigs/sawalhi_15k.yaml\n"
            "operating: {speed_rpm: 1772, bearing_load_n: 500}\n");
  ASSERT_TRUE(LoadRunConfig(env_path, &run, &error)) << error;
  EXPECT_EQ(run.setup.geometry.num_balls, 8);
  EXPECT_EQ(run.params.resonator_stiffness_n_per_m, 8.8826e9);

  // An unset variable is named.
  unsetenv("BEARINGCAL_TEST_CONFIG_DIR");
  const std::string message = LoadError(env_path);
  EXPECT_TRUE(HasText(message, "env.yaml:1:"));
  EXPECT_TRUE(HasText(message, "key 'bearing'"));
  EXPECT_TRUE(HasText(message, "environment variable 'BEARINGCAL_TEST_CONFIG_DIR' is not set"));
}

TEST_F(ConfigLoaderTest, InlineBearingAndRig) {
  const std::string path =
      Write("inline.yaml",
            "bearing:\n"
            "  name: test\n"
            "  balls: 8\n"
            "  ball_diameter_mm: 8\n"
            "  pitch_diameter_mm: 40\n"
            "rig:\n"
            "  shaft: {mass_kg: 3, stiffness_n_per_m: 7e7, "
            "damping_n_s_per_m: 1000}\n"
            "  pedestal: {mass_kg: 6, stiffness_n_per_m: 1.5e7, "
            "damping_n_s_per_m: 2000}\n"
            "  resonator: {mass_kg: 2, frequency_hz: 1000, "
            "damping_ratio: 0.1}\n"
            "operating: {speed_rpm: 600, shaft_force_n: 300}\n"
            "contact: {stiffness_n_per_m1_5: 8.0e9}\n"
            "defect: {location: ball, length_mm: 0.2, effective_depth_um: 1.5}\n");
  RunConfig run;
  std::string error;
  ASSERT_TRUE(LoadRunConfig(path, &run, &error)) << error;
  EXPECT_TRUE(run.bearing_path.empty());
  EXPECT_TRUE(run.rig_path.empty());
  EXPECT_EQ(run.setup.geometry.ball_diameter_m, 8e-3);
  EXPECT_EQ(run.setup.geometry.inner_conformity, 0.52);  // default
  EXPECT_EQ(run.setup.load_mode, LoadMode::kShaftForce);
  EXPECT_EQ(run.params.radial_load_n, 300.0);
  const double k = 2.0 * std::pow(2.0 * kPi * 1000.0, 2);
  EXPECT_DOUBLE_EQ(run.params.resonator_stiffness_n_per_m, k);
  EXPECT_DOUBLE_EQ(run.params.resonator_damping_n_s_per_m, 2.0 * 0.1 * std::sqrt(k * 2.0));
  // Configured values replace the computed ones.
  EXPECT_FALSE(run.contact_stiffness_from_geometry);
  EXPECT_EQ(run.params.contact_stiffness_n_per_m1_5, 8.0e9);
  EXPECT_FALSE(run.defect_depth_from_geometry);
  EXPECT_EQ(run.params.defect_depth_m, 1.5e-6);
}

TEST_F(ConfigLoaderTest, MisspeltKeyNamesFileLineKeyAndSuggestion) {
  const std::string path = Write("misspelt.yaml", GoodRun("  clearence_um: 5\n"));
  const std::string message = LoadError(path);
  EXPECT_TRUE(HasText(message, "misspelt.yaml:10:3: "));
  EXPECT_TRUE(HasText(message, "unknown key 'contact.clearence_um'"));
  EXPECT_TRUE(HasText(message, "did you mean 'clearance_um'?"));
  EXPECT_EQ(CountLines(message), 1) << message;
}

TEST_F(ConfigLoaderTest, LengthWithoutUnitIsToldToAddIt) {
  const std::string message = LoadError(Write("nounit.yaml", GoodRun("  clearance: 5\n")));
  EXPECT_TRUE(HasText(message, "nounit.yaml:10:3: "));
  EXPECT_TRUE(HasText(message, "'contact.clearance'"));
  EXPECT_TRUE(HasText(message, "clearance_um"));
  EXPECT_TRUE(HasText(message, "unit in the key name"));
}

TEST_F(ConfigLoaderTest, UnknownTopLevelSection) {
  const std::string path = Write("section.yaml", GoodRun() + "simulaton:\n  duration_s: 1\n");
  const std::string message = LoadError(path);
  EXPECT_TRUE(HasText(message, "section.yaml:11:1: "));
  EXPECT_TRUE(HasText(message, "unknown key 'simulaton'"));
  EXPECT_TRUE(HasText(message, "did you mean 'simulation'?"));
}

TEST_F(ConfigLoaderTest, UnrelatedUnknownKeyListsTheAcceptedKeys) {
  const std::string message = LoadError(Write("zz.yaml", GoodRun() + "zzz: 1\n"));
  EXPECT_TRUE(HasText(message, "zz.yaml:11:1: unknown key 'zzz'"));
  EXPECT_TRUE(HasText(message, "accepted keys"));
  EXPECT_TRUE(HasText(message, "operating"));
  EXPECT_TRUE(HasText(message, "simulation"));
}

TEST_F(ConfigLoaderTest, MissingRequiredField) {
  std::string text = GoodRun();
  const std::string line = "  speed_rpm: 1772\n";
  text.erase(text.find(line), line.size());
  const std::string message = LoadError(Write("missing.yaml", text));
  EXPECT_TRUE(HasText(message, "missing.yaml:3: "));
  EXPECT_TRUE(HasText(message, "missing required key 'operating.speed_rpm'"));
  EXPECT_TRUE(HasText(message, "speed_rpm: 1772"));  // the fix, by example
}

TEST_F(ConfigLoaderTest, MissingSectionsAndParts) {
  const std::string message = LoadError(Write("empty_run.yaml", "contact: {clearance_um: 5}\n"));
  EXPECT_TRUE(HasText(message, "empty_run.yaml:1:1: missing required key 'bearing'"));
  EXPECT_TRUE(HasText(message, "bearing: ../bearings/<name>.yaml"));
  EXPECT_TRUE(HasText(message, "missing required key 'rig'"));
  EXPECT_TRUE(HasText(message, "missing required key 'operating'"));
  EXPECT_EQ(CountLines(message), 3) << message;
}

TEST_F(ConfigLoaderTest, WrongType) {
  std::string text = GoodRun();
  text.replace(text.find("1772"), 4, "fast");
  const std::string message = LoadError(Write("type.yaml", text));
  EXPECT_TRUE(HasText(message, "type.yaml:4:14: "));
  EXPECT_TRUE(HasText(message, "key 'operating.speed_rpm' must be a number (got 'fast')"));
}

TEST_F(ConfigLoaderTest, KeyWithoutValue) {
  std::string text = GoodRun();
  text.replace(text.find(" 1772"), 5, "");
  const std::string message = LoadError(Write("novalue.yaml", text));
  EXPECT_TRUE(HasText(message, "novalue.yaml:4:3: "));
  EXPECT_TRUE(HasText(message, "key 'operating.speed_rpm' has no value"));
}

TEST_F(ConfigLoaderTest, NegativeRpmIsUnphysical) {
  std::string text = GoodRun();
  text.replace(text.find("1772"), 4, "-10");
  const std::string message = LoadError(Write("rpm.yaml", text));
  EXPECT_TRUE(HasText(message, "rpm.yaml:4:14: "));
  EXPECT_TRUE(HasText(message, "key 'operating.speed_rpm' = -10 is unphysical: must be positive"));
}

TEST_F(ConfigLoaderTest, NegativeMassInInlineRig) {
  const std::string path = Write("rig.yaml",
                                 "bearing: '" + ShippedBearing() +
                                     "'\n"
                                     "rig:\n"                           // 2
                                     "  name: bad rig\n"                // 3
                                     "  shaft:\n"                       // 4
                                     "    mass_kg: -3\n"                // 5
                                     "    stiffness_n_per_m: 7.42e7\n"  // 6
                                     "    damping_n_s_per_m: 1376.8\n"  // 7
                                     "  pedestal:\n"                    // 8
                                     "    mass_kg: 6.638\n"             // 9
                                     "    stiffness_n_per_m: 1.51e7\n"  // 10
                                     "    damping_n_s_per_m: 2210.7\n"  // 11
                                     "  resonator:\n"                   // 12
                                     "    mass_kg: 1\n"                 // 13
                                     "    frequency_hz: 3300\n"         // 14
                                     "    damping_ratio: 0.05\n"        // 15
                                     "operating: {speed_rpm: 1772, bearing_load_n: 500}\n");
  const std::string message = LoadError(path);
  EXPECT_TRUE(HasText(message, "rig.yaml:5:14: "));
  EXPECT_TRUE(HasText(message, "key 'rig.shaft.mass_kg' = -3 is unphysical: must be positive"));
  EXPECT_TRUE(HasText(message, "kg"));
  EXPECT_EQ(CountLines(message), 1) << message;
}

TEST_F(ConfigLoaderTest, ErrorInRigFileNamesThatFile) {
  const std::string rig =
      Write("rigs/typo.yaml",
            "name: typo rig\n"
            "shaft: {mass_kg: 3, stiffness_n_per_m: 7e7, damping_n_s_per_m: 1}\n"
            "pedestal: {mass_kg: 6, stiffnes_n_per_m: 1.5e7, "
            "damping_n_s_per_m: 2}\n"
            "resonator: {mass_kg: 1, frequency_hz: 3300, damping_ratio: 0.05}\n");
  const std::string run =
      Write("runs/run.yaml", "bearing: '" + ShippedBearing() +
                                 "'\nrig: ../rigs/typo.yaml\n"
                                 "operating: {speed_rpm: 1772, bearing_load_n: 500}\n");
  const std::string message = LoadError(run);
  EXPECT_TRUE(HasText(message, rig + ":3:"));
  EXPECT_TRUE(HasText(message, "missing required key 'pedestal.stiffness_n_per_m'"));
  EXPECT_TRUE(HasText(message, "unknown key 'pedestal.stiffnes_n_per_m'"));
  EXPECT_TRUE(HasText(message, "did you mean 'stiffness_n_per_m'?"));
}

TEST_F(ConfigLoaderTest, ResonatorNeedsBothOfOneForm) {
  const std::string path = Write("res.yaml", Parts().substr(0, Parts().find("rig:")) +
                                                 "rig:\n"
                                                 "  shaft: {mass_kg: 3, stiffness_n_per_m: 7e7, "
                                                 "damping_n_s_per_m: 1}\n"
                                                 "  pedestal: {mass_kg: 6, stiffness_n_per_m: "
                                                 "1.5e7, damping_n_s_per_m: 2}\n"
                                                 "  resonator: {mass_kg: 1, frequency_hz: 3300, "
                                                 "stiffness_n_per_m: 4e8}\n"
                                                 "operating: {speed_rpm: 1772, bearing_load_n: "
                                                 "500}\n");
  const std::string message = LoadError(path);
  EXPECT_TRUE(HasText(message, "res.yaml:5:3: "));
  EXPECT_TRUE(HasText(message,
                      "either as frequency_hz + damping_ratio or as stiffness_n_per_m + "
                      "damping_n_s_per_m, not both"));
}

TEST_F(ConfigLoaderTest, ClearanceAboveTheRangeCap) {
  // With a 7.94 mm ball the 1 mm range cap catches a clearance larger than the ball radius first.
  const std::string message = LoadError(Write("clear.yaml", GoodRun("  clearance_mm: 4\n")));
  EXPECT_TRUE(HasText(message, "clear.yaml:10:17: "));
  EXPECT_TRUE(HasText(message, "key 'contact.clearance_mm' = 4 mm is unphysical"));
  EXPECT_TRUE(HasText(message, "[0, 1] mm"));
}

TEST_F(ConfigLoaderTest, ClearanceLargerThanTheBallRadius) {
  const std::string path = Write("tiny.yaml",
                                 "bearing:\n"
                                 "  name: tiny\n"
                                 "  balls: 9\n"
                                 "  ball_diameter_mm: 1.5\n"
                                 "  pitch_diameter_mm: 20\n"
                                 "rig: '" +
                                     ShippedRig() +
                                     "'\n"
                                     "operating: {speed_rpm: 1772, bearing_load_n: 500}\n"
                                     "contact:\n"             // 8
                                     "  clearance_mm: 0.8\n"  // 9
  );
  const std::string message = LoadError(path);
  EXPECT_TRUE(HasText(message, "tiny.yaml:9:3: key 'contact.clearance_mm'"));
  EXPECT_TRUE(HasText(message, "radial clearance 800 um is larger than the ball radius (0.75 mm)"));
  EXPECT_TRUE(HasText(message, "typically 0-20 um"));
}

TEST_F(ConfigLoaderTest, DefectLargerThanTheBall) {
  std::string text = GoodRun();
  text.replace(text.find("length_in: 0.007"), 16, "length_in: 0.5");
  const std::string message = LoadError(Write("defect.yaml", text));
  EXPECT_TRUE(HasText(message, "defect.yaml:8:3: "));
  EXPECT_TRUE(HasText(message, "defect length 12.7 mm is not smaller than the ball diameter"));
  EXPECT_TRUE(HasText(message, "L < d is required"));
}

TEST_F(ConfigLoaderTest, DefectNeedsALength) {
  std::string text = GoodRun();
  const std::string line = "  length_in: 0.007\n";
  text.erase(text.find(line), line.size());
  const std::string message = LoadError(Write("nolength.yaml", text));
  EXPECT_TRUE(HasText(message, "nolength.yaml:6: "));
  EXPECT_TRUE(HasText(message, "'defect.length"));
  EXPECT_TRUE(HasText(message, "length_in: 0.007"));
}

TEST_F(ConfigLoaderTest, BadDefectLocationSuggestsTheNearestChoice) {
  std::string text = GoodRun();
  text.replace(text.find("outer_race"), 10, "outer_rce");
  const std::string message = LoadError(Write("loc.yaml", text));
  EXPECT_TRUE(HasText(message, "loc.yaml:7:"));
  EXPECT_TRUE(HasText(message, "'defect.location'"));
  EXPECT_TRUE(HasText(message, "outer_race"));
  EXPECT_TRUE(HasText(message, "did you mean"));
}

TEST_F(ConfigLoaderTest, BearingLoadAndShaftForceTogether) {
  std::string text = GoodRun();
  text.insert(text.find("defect:"), "  shaft_force_n: 400\n");  // line 6
  const std::string message = LoadError(Write("both.yaml", text));
  EXPECT_TRUE(HasText(message, "both.yaml:6:3: "));
  EXPECT_TRUE(HasText(message,
                      "give bearing_load_n (the load the bearing carries) or "
                      "shaft_force_n (the force on the shaft), not both"));
}

TEST_F(ConfigLoaderTest, BearingFileThatDoesNotExist) {
  const std::string missing = (fs::path(dir_) / "bearings" / "nope.yaml").string();
  const std::string path =
      Write("runs/nofile.yaml", "bearing: ../bearings/nope.yaml\nrig: '" + ShippedRig() +
                                    "'\noperating: {speed_rpm: 1772, bearing_load_n: 500}\n");
  const std::string message = LoadError(path);
  EXPECT_TRUE(HasText(message, "nofile.yaml:1:1: bearing file cannot be used: "));
  EXPECT_TRUE(HasText(message, missing));
  EXPECT_TRUE(HasText(message, "no such file"));
  EXPECT_TRUE(HasText(message, "check the path"));

  BearingGeometry g;
  std::string error;
  EXPECT_FALSE(LoadBearingFile(missing, &g, &error));
  EXPECT_TRUE(HasText(error, missing));
}

TEST_F(ConfigLoaderTest, BallsThatDoNotFit) {
  const std::string bearing = Write("fat.yaml",
                                    "name: Fat\n"
                                    "balls: 20\n"
                                    "ball_diameter_mm: 10\n"
                                    "pitch_diameter_mm: 40\n");
  BearingGeometry g;
  std::string error;
  EXPECT_FALSE(LoadBearingFile(bearing, &g, &error));
  EXPECT_TRUE(HasText(error, bearing + ":1:1: bearing 'Fat': "));
  EXPECT_TRUE(HasText(error, "20 balls of 10 mm do not fit on a pitch circle of 40 mm"));
  EXPECT_TRUE(HasText(error, "Z·d must be below π·D"));

  // The same through a run config: the message names the bearing file.
  const std::string run =
      Write("fatrun.yaml", "bearing: fat.yaml\nrig: '" + ShippedRig() +
                               "'\noperating: {speed_rpm: 1772, bearing_load_n: 500}\n");
  EXPECT_TRUE(HasText(LoadError(run), bearing + ":1:1: bearing 'Fat': 20 balls"));
}

TEST_F(ConfigLoaderTest, TooManyBallsAndPitchBelowBall) {
  BearingGeometry g;
  std::string error;
  EXPECT_FALSE(LoadBearingFile(Write("many.yaml",
                                     "name: many\nballs: 50\nball_diameter_mm: 1\n"
                                     "pitch_diameter_mm: 200\n"),
                               &g, &error));
  EXPECT_TRUE(HasText(error, "many.yaml:2:"));
  EXPECT_TRUE(HasText(error, "key 'balls' = 50 is unphysical: give 3 to 40 balls"));

  EXPECT_FALSE(LoadBearingFile(Write("inside.yaml",
                                     "name: inside\nballs: 9\nball_diameter_mm: 10\n"
                                     "pitch_diameter_mm: 8\n"),
                               &g, &error));
  EXPECT_TRUE(HasText(error, "inside.yaml:1:1: "));
  EXPECT_TRUE(HasText(error, "must exceed the ball diameter"));
}

TEST_F(ConfigLoaderTest, BearingFileMisspeltKey) {
  const std::string path = Write("bearing_typo.yaml",
                                 "name: typo\n"
                                 "balls: 9\n"
                                 "ball_diameter_in: 0.3126\n"
                                 "pitch_diamter_in: 1.537\n");
  BearingGeometry g;
  std::string error;
  EXPECT_FALSE(LoadBearingFile(path, &g, &error));
  EXPECT_TRUE(HasText(error, "bearing_typo.yaml:1: missing required length 'pitch_diameter'"));
  EXPECT_TRUE(HasText(error, "pitch_diameter_mm"));
  EXPECT_TRUE(HasText(error, "bearing_typo.yaml:4:1: unknown key 'pitch_diamter_in'"));
  EXPECT_TRUE(HasText(error, "did you mean 'pitch_diameter_in'?"));
}

TEST_F(ConfigLoaderTest, LengthGivenInTwoUnits) {
  const std::string message =
      LoadError(Write("two.yaml", GoodRun("  clearance_um: 5\n  clearance_mm: 0.005\n")));
  EXPECT_TRUE(HasText(message, "two.yaml:10:3: "));
  EXPECT_TRUE(HasText(message, "'contact.clearance_mm' (line 11)"));
  EXPECT_TRUE(HasText(message, "'contact.clearance_um' (line 10)"));
  EXPECT_TRUE(HasText(message, "keep exactly one"));
}

TEST_F(ConfigLoaderTest, SeveralErrorsAllReported) {
  const std::string path = Write("several.yaml", Parts() +
                                                     "operating:\n"             // 3
                                                     "  speed_rpm: -10\n"       // 4
                                                     "  bearing_load_n: 500\n"  // 5
                                                     "contact:\n"               // 6
                                                     "  clearence_um: 5\n"      // 7
                                                     "  loss_factor: abc\n"     // 8
                                                     "simulation:\n"            // 9
                                                     "  duraton_s: 2\n"         // 10
                                                     "sensor: {unit: mg}\n");   // 11
  const std::string message = LoadError(path);
  EXPECT_TRUE(HasText(message, "several.yaml:4:14: key 'operating.speed_rpm' = -10 is unphysical"));
  EXPECT_TRUE(HasText(message, "several.yaml:7:3: unknown key 'contact.clearence_um'"));
  EXPECT_TRUE(HasText(message, "several.yaml:8:16: key 'contact.loss_factor' must be a number"));
  EXPECT_TRUE(HasText(message,
                      "several.yaml:10:3: unknown key 'simulation.duraton_s' (did you "
                      "mean 'duration_s'?)"));
  EXPECT_TRUE(HasText(message, "several.yaml:11:"));
  EXPECT_TRUE(HasText(message, "'sensor.unit'"));
  EXPECT_EQ(CountLines(message), 5) << message;
}

TEST_F(ConfigLoaderTest, SyntaxErrorAndEmptyFile) {
  std::string message = LoadError(Write("syntax.yaml", "bearing: a\n  b: c\n"));
  EXPECT_TRUE(HasText(message, "syntax.yaml:2:"));
  EXPECT_TRUE(HasText(message, "YAML syntax error"));
  // A flow collection left open at the end of its line is refused before yaml-cpp sees it.
  message = LoadError(Write("open.yaml", "bearing: a\n  b: [\n"));
  EXPECT_TRUE(HasText(message, "open.yaml:2:"));
  EXPECT_TRUE(HasText(message, "is not closed on it"));
  message = LoadError(Write("empty.yaml", ""));
  EXPECT_TRUE(HasText(message, "empty.yaml"));
  EXPECT_TRUE(HasText(message, "empty"));
  message = LoadError((fs::path(dir_) / "absent.yaml").string());
  EXPECT_TRUE(HasText(message, "absent.yaml"));
  EXPECT_TRUE(HasText(message, "no such file"));
}

}  // namespace
}  // namespace bearingcal

namespace bearingcal {
namespace {

// `bearingcal check`'s reading of a file (workflows/config_check.h), on the shipped configs: each
// kind is told by its keys and loaded with its own validation.
TEST(ConfigCheckTest, EachShippedKindIsRecognisedAndLoaded) {
  ConfigCheck c;
  std::string error;
  ASSERT_TRUE(CheckConfigFile(ConfigDir() + "/bearings/skf6205.yaml", &c, &error)) << error;
  EXPECT_EQ(c.kind, ConfigKind::kBearing);
  EXPECT_EQ(c.balls, 9);
  ASSERT_TRUE(CheckConfigFile(ConfigDir() + "/rigs/sawalhi_15k.yaml", &c, &error)) << error;
  EXPECT_EQ(c.kind, ConfigKind::kRig);
  EXPECT_EQ(c.name, "Sawalhi-type rig, resonator at 15 kHz");
  ASSERT_TRUE(CheckConfigFile(ConfigDir() + "/batches/cwru_outer_007.yaml", &c, &error)) << error;
  EXPECT_EQ(c.kind, ConfigKind::kBatchManifest);
  EXPECT_EQ(c.items, 8);
  EXPECT_EQ(c.item_kinds, (std::map<std::string, int>{{"calibrate", 4}, {"diagnose", 4}}));
  ASSERT_TRUE(CheckConfigFile(ConfigDir() + "/calibrations/twin_131.yaml", &c, &error)) << error;
  EXPECT_EQ(c.kind, ConfigKind::kCalibration);
  EXPECT_EQ(c.free_parameters, 3);
  EXPECT_TRUE(c.twin);
  ASSERT_TRUE(CheckConfigFile(ConfigDir() + "/runs/cwru_131_outer_007.yaml", &c, &error)) << error;
  EXPECT_EQ(c.kind, ConfigKind::kRun);
  EXPECT_EQ(c.rpm, 1772.0);
}

TEST(ConfigCheckTest, AnInvalidFileOfEachKindIsRefusedByItsOwnLoader) {
  const std::string dir = ::testing::TempDir();
  const auto check = [&](const std::string& text) {
    const std::string path = dir + "/config_check.yaml";
    std::ofstream(path) << text;
    ConfigCheck c;
    std::string error;
    EXPECT_FALSE(CheckConfigFile(path, &c, &error)) << text;
    return error;
  };
  EXPECT_NE(check("name: b\nballs: 0\n").find("balls"), std::string::npos);
  EXPECT_NE(check("items: []\n").find("items"), std::string::npos);
  EXPECT_NE(check("model: /no/such/run.yaml\n").find("/no/such/run.yaml"), std::string::npos);
  EXPECT_NE(check("bearnig: x\n").find("bearnig"), std::string::npos);
}

}  // namespace
}  // namespace bearingcal
