// The paper's film and stiffness studies (studies/studies.h) and the gnuplot renderer
// (reports/gnuplot.h). Each study runs into a fresh temporary directory; the CSV is parsed back and
// its numbers are checked against docs/model.md §3 (6205, f = 0.52, u = 3 m/s,
// η₀ = 0.05 Pa·s, α_p = 2.2e-8 m²/N, h_min) and against the power laws of Hamrock–Dowson and Hertz.
#include "studies/studies.h"

#include <stdlib.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "reports/gnuplot.h"

namespace bearingcal {
namespace {

namespace fs = std::filesystem;

#define EXPECT_REL_NEAR(actual, expected, tol) \
  EXPECT_NEAR((actual), (expected), (tol)*std::fabs(static_cast<double>(expected)))

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A parsed CSV: column name → index, and the numeric rows.
struct Table {
  std::map<std::string, size_t> column;
  std::vector<std::vector<double>> rows;

  double At(size_t row, const std::string& name) const {
    const auto it = column.find(name);
    EXPECT_NE(it, column.end()) << "no column " << name;
    return it == column.end() ? std::nan("") : rows[row][it->second];
  }
  // Rows of one lubricant (by η₀), in file order.
  std::vector<size_t> RowsWithViscosity(double eta0) const {
    std::vector<size_t> out;
    for (size_t i = 0; i < rows.size(); ++i) {
      if (std::fabs(At(i, "eta0_pa_s") - eta0) < 1e-12) out.push_back(i);
    }
    return out;
  }
  // The row of lubricant eta0 whose column `axis` equals x.
  size_t Find(double eta0, const std::string& axis, double x) const {
    for (size_t i : RowsWithViscosity(eta0)) {
      if (std::fabs(At(i, axis) - x) < 1e-9 * std::max(1.0, x)) return i;
    }
    ADD_FAILURE() << "no row with eta0 = " << eta0 << ", " << axis << " = " << x;
    return 0;
  }
};

Table ParseCsv(const std::string& text) {
  Table t;
  std::istringstream in(text);
  std::string line;
  std::getline(in, line);
  std::istringstream header(line);
  std::string name;
  for (size_t i = 0; std::getline(header, name, ','); ++i) t.column[name] = i;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<double> row;
    std::istringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) row.push_back(std::stod(cell));
    EXPECT_EQ(row.size(), t.column.size()) << line;
    t.rows.push_back(row);
  }
  return t;
}

double LogLogSlope(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    sx += std::log(x[i]);
    sy += std::log(y[i]);
    sxx += std::log(x[i]) * std::log(x[i]);
    sxy += std::log(x[i]) * std::log(y[i]);
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

class StudiesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "bearingcal-studies-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    gnuplot_ = GnuplotAvailable(nullptr);
    options_.plot = gnuplot_;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  // Runs `name` into dir_/out and parses its CSV.
  Table Run(const std::string& name) {
    std::string error;
    EXPECT_TRUE(RunModelStudy(name, options_, Out(), &output_, &error)) << error;
    return ParseCsv(ReadFile(Out() + "/" + name + ".csv"));
  }
  std::string Out() const { return dir_ + "/out"; }

  std::string dir_;
  bool gnuplot_ = false;
  ModelStudyOptions options_;
  StudyOutput output_;
};

TEST(ModelStudyNamesTest, TheFourPaperStudies) {
  EXPECT_EQ(ModelStudyNames(),
            (std::vector<std::string>{"film_vs_load", "film_vs_speed", "stiffness_vs_load",
                                      "stiffness_vs_speed"}));
}

TEST(ModelStudyOptionsTest, DefaultsAreThePaperConditions) {
  const ModelStudyOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  EXPECT_EQ(o.bearing.name, Skf6205().name);
  ASSERT_EQ(o.lubricants.size(), 3u);
  EXPECT_DOUBLE_EQ(o.lubricants[0].viscosity_pa_s, 0.05);  // the paper's LGMT3 first
  for (const Lubricant& l : o.lubricants) EXPECT_DOUBLE_EQ(l.pressure_viscosity_m2_per_n, 2.2e-8);
  EXPECT_DOUBLE_EQ(o.entrainment_speed_m_s, 3.0);  // Figs 7–8
  EXPECT_DOUBLE_EQ(o.load_n, 1500.0);              // Figs 9–10
  EXPECT_DOUBLE_EQ(o.load_min_n, 100.0);
  EXPECT_DOUBLE_EQ(o.load_max_n, 2000.0);
}

TEST(ModelStudyOptionsTest, RejectsBadOptionsByName) {
  std::string error;
  ModelStudyOptions o;
  o.points = 1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("points"), std::string::npos) << error;
  o = ModelStudyOptions();
  o.load_min_n = 3000;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("load_min_n"), std::string::npos) << error;
  o = ModelStudyOptions();
  o.lubricants.clear();
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("lubricant"), std::string::npos) << error;
  o = ModelStudyOptions();
  o.lubricants[1].viscosity_pa_s = -1;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("lubricants[1]"), std::string::npos) << error;
  o = ModelStudyOptions();
  o.speed_min_m_s = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("speed"), std::string::npos) << error;
}

TEST_F(StudiesTest, FilmVsLoadReproducesTheHamrockDowsonNumbers) {
  const Table t = Run("film_vs_load");
  ASSERT_EQ(t.rows.size(), 3u * 20u);  // three oils × 20 loads
  for (const char* c :
       {"eta0_pa_s", "ball_load_n", "stribeck_bearing_load_n", "h_min_inner_um", "h_min_outer_um",
        "h_c_inner_um", "h_c_outer_um", "film_stiffness_inner_n_per_m",
        "film_stiffness_outer_n_per_m", "hertz_stiffness_inner_n_per_m",
        "hertz_stiffness_outer_n_per_m", "ball_stiffness_hertz_only_n_per_m",
        "ball_stiffness_comprehensive_n_per_m", "comprehensive_over_hertz_only"}) {
    EXPECT_EQ(t.column.count(c), 1u) << c;
  }
  // docs/model.md §3.3 table at 500 N, 3 m/s.
  const size_t r500 = t.Find(0.05, "ball_load_n", 500);
  EXPECT_REL_NEAR(t.At(r500, "h_min_inner_um"), 0.360, 0.03);
  EXPECT_REL_NEAR(t.At(r500, "h_min_outer_um"), 0.434, 0.03);
  EXPECT_REL_NEAR(t.At(r500, "h_c_inner_um"), 0.446, 0.03);
  EXPECT_REL_NEAR(t.At(r500, "film_stiffness_inner_n_per_m"), 1.91e10, 0.03);
  EXPECT_REL_NEAR(t.At(r500, "film_stiffness_outer_n_per_m"), 1.58e10, 0.03);
  EXPECT_REL_NEAR(t.At(r500, "stribeck_bearing_load_n"), 900.0, 1e-9);  // Z·Q/5
  const size_t r100 = t.Find(0.05, "ball_load_n", 100);
  const size_t r2000 = t.Find(0.05, "ball_load_n", 2000);
  EXPECT_REL_NEAR(t.At(r100, "h_min_inner_um"), 0.404, 0.03);
  EXPECT_REL_NEAR(t.At(r2000, "h_min_inner_um"), 0.325, 0.03);
  // −19.6 % over 100→2000 N: 20^−0.073.
  EXPECT_REL_NEAR(t.At(r2000, "h_min_inner_um") / t.At(r100, "h_min_inner_um"),
                  std::pow(20.0, -0.073), 1e-6);

  // Paper Fig. 7: film thinner and film stiffer with load, for every oil; outer film thicker.
  for (double eta0 : {0.025, 0.05, 0.1}) {
    const std::vector<size_t> rows = t.RowsWithViscosity(eta0);
    ASSERT_EQ(rows.size(), 20u) << eta0;
    std::vector<double> q, kf;
    for (size_t i = 0; i < rows.size(); ++i) {
      q.push_back(t.At(rows[i], "ball_load_n"));
      kf.push_back(t.At(rows[i], "film_stiffness_inner_n_per_m"));
      EXPECT_GT(t.At(rows[i], "h_min_outer_um"), t.At(rows[i], "h_min_inner_um"));
      EXPECT_DOUBLE_EQ(t.At(rows[i], "entrainment_speed_m_s"), 3.0);
      if (i == 0) continue;
      EXPECT_LT(t.At(rows[i], "h_min_inner_um"), t.At(rows[i - 1], "h_min_inner_um"));
      EXPECT_GT(t.At(rows[i], "film_stiffness_inner_n_per_m"),
                t.At(rows[i - 1], "film_stiffness_inner_n_per_m"));
    }
    EXPECT_NEAR(LogLogSlope(q, kf), 1.073, 1e-3);  // k_f ∝ Q^1.073
  }
  // h ∝ η₀^0.68: doubling the viscosity gives 2^0.68 = 1.602.
  EXPECT_REL_NEAR(
      t.At(t.Find(0.1, "ball_load_n", 500), "h_min_inner_um") / t.At(r500, "h_min_inner_um"),
      std::pow(2.0, 0.68), 1e-6);

  EXPECT_NE(output_.summary_markdown.find("reproduced"), std::string::npos);
  EXPECT_NE(output_.summary_markdown.find("Fig. 7"), std::string::npos);
  EXPECT_EQ(ReadFile(Out() + "/film_vs_load.md"), output_.summary_markdown);
}

TEST_F(StudiesTest, StiffnessVsLoadFollowsHertzNotThePaperPlateau) {
  const Table t = Run("stiffness_vs_load");
  const auto k = [&](double q) {
    return t.At(t.Find(0.05, "ball_load_n", q), "ball_stiffness_comprehensive_n_per_m");
  };
  // docs/model.md §3.3: 3.02e7, 5.23e7, 5.57e7, 7.03e7, 8.34e7 N/m.
  EXPECT_REL_NEAR(k(100), 3.02e7, 0.02);
  EXPECT_REL_NEAR(k(500), 5.23e7, 0.02);
  EXPECT_REL_NEAR(k(2000), 8.34e7, 0.02);
  EXPECT_REL_NEAR(t.At(t.Find(0.05, "ball_load_n", 500), "ball_stiffness_hertz_only_n_per_m"),
                  5.27e7, 0.02);
  // +84 % over 100→600 N and +19 % over 1200→2000 N (docs/model.md §9 #7).
  EXPECT_NEAR(k(600) / k(100) - 1, 0.84, 0.02);
  EXPECT_NEAR(k(2000) / k(1200) - 1, 0.19, 0.01);
  // The film is a ≤ 2 % correction at 3 m/s for the paper's oil; ≤ 3.5 % for the thicker one.
  for (size_t i = 0; i < t.rows.size(); ++i) {
    const double ratio = t.At(i, "comprehensive_over_hertz_only");
    EXPECT_LT(ratio, 1.0);
    EXPECT_GT(ratio, t.At(i, "eta0_pa_s") <= 0.05 ? 0.979 : 0.965);
    EXPECT_REL_NEAR(ratio,
                    t.At(i, "ball_stiffness_comprehensive_n_per_m") /
                        t.At(i, "ball_stiffness_hertz_only_n_per_m"),
                    1e-6);
  }
  // The summary names the contradicted plateau with the number.
  const std::string& md = output_.summary_markdown;
  EXPECT_NE(md.find("almost no change"), std::string::npos);
  EXPECT_NE(md.find("contradicted"), std::string::npos);
  EXPECT_NE(md.find("+18.7 %"), std::string::npos) << md;
}

TEST_F(StudiesTest, FilmVsSpeedThickensAndSoftensTheFilm) {
  const Table t = Run("film_vs_speed");
  const std::vector<size_t> rows = t.RowsWithViscosity(0.05);
  ASSERT_EQ(rows.size(), 20u);
  std::vector<double> u, h, kf;
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_DOUBLE_EQ(t.At(rows[i], "ball_load_n"), 1500.0);  // paper Figs 9–10
    u.push_back(t.At(rows[i], "entrainment_speed_m_s"));
    h.push_back(t.At(rows[i], "h_min_inner_um"));
    kf.push_back(t.At(rows[i], "film_stiffness_inner_n_per_m"));
    if (i == 0) continue;
    EXPECT_GT(h[i], h[i - 1]);    // film thickens with speed …
    EXPECT_LT(kf[i], kf[i - 1]);  // … so its stiffness falls (against the paper's claim)
  }
  EXPECT_DOUBLE_EQ(u.front(), 0.5);
  EXPECT_DOUBLE_EQ(u.back(), 10.0);
  EXPECT_NEAR(LogLogSlope(u, h), 0.68, 1e-3);    // h ∝ u^0.68
  EXPECT_NEAR(LogLogSlope(u, kf), -0.68, 1e-3);  // k_f ∝ u^−0.68
  // At 3 m/s and 1500 N the load study's film: 0.332 µm.
  EXPECT_REL_NEAR(t.At(t.Find(0.05, "entrainment_speed_m_s", 3.0), "h_min_inner_um"), 0.332, 0.03);
  EXPECT_NE(output_.summary_markdown.find("contradicted"), std::string::npos);
}

TEST_F(StudiesTest, StiffnessVsSpeedFallsByLessThanOnePercent) {
  options_.load_n = 500;  // docs/model.md §9 #6 numbers
  const Table t = Run("stiffness_vs_speed");
  const std::vector<size_t> rows = t.RowsWithViscosity(0.05);
  for (size_t i = 1; i < rows.size(); ++i) {
    EXPECT_LT(t.At(rows[i], "ball_stiffness_comprehensive_n_per_m"),
              t.At(rows[i - 1], "ball_stiffness_comprehensive_n_per_m"));
    EXPECT_REL_NEAR(t.At(rows[i], "ball_stiffness_hertz_only_n_per_m"),
                    t.At(rows[0], "ball_stiffness_hertz_only_n_per_m"), 1e-12);
  }
  // k_f,i 6.4e10 → 8.4e9 N/m over 0.5→10 m/s at 500 N (docs/model.md §9 #6).
  EXPECT_REL_NEAR(t.At(rows.front(), "film_stiffness_inner_n_per_m"), 6.4e10, 0.03);
  EXPECT_REL_NEAR(t.At(rows.back(), "film_stiffness_inner_n_per_m"), 8.4e9, 0.03);
  const double drop = 1 - t.At(rows.back(), "ball_stiffness_comprehensive_n_per_m") /
                              t.At(rows.front(), "ball_stiffness_comprehensive_n_per_m");
  EXPECT_GT(drop, 0.0);
  EXPECT_LT(drop, 0.02);
  EXPECT_NE(output_.summary_markdown.find("Fig. 10"), std::string::npos);
}

TEST_F(StudiesTest, CentralFilmFormulaChangesOnlyTheFilmStiffness) {
  options_.formula = FilmFormula::kCentral;
  const Table t = Run("film_vs_load");
  const size_t r = t.Find(0.05, "ball_load_n", 500);
  // k_f = Q/(0.067 h_c): 12 % below the h_min version (docs/model.md §3.4).
  EXPECT_REL_NEAR(t.At(r, "film_stiffness_inner_n_per_m"),
                  500.0 / (0.067 * t.At(r, "h_c_inner_um") * 1e-6), 1e-5);
  EXPECT_REL_NEAR(t.At(r, "h_min_inner_um"), 0.360, 0.03);
}

TEST_F(StudiesTest, WritesSvgWhenGnuplotIsPresent) {
  if (!gnuplot_) GTEST_SKIP() << "gnuplot is not installed (apt-get install gnuplot-nox)";
  for (const std::string& name : ModelStudyNames()) {
    StudyOutput out;
    std::string error;
    ASSERT_TRUE(RunModelStudy(name, options_, Out(), &out, &error)) << error;
    const std::string svg_path = Out() + "/" + name + ".svg";
    EXPECT_EQ(out.files_written, (std::vector<std::string>{Out() + "/" + name + ".csv", svg_path,
                                                           Out() + "/" + name + ".md"}));
    const std::string svg = ReadFile(svg_path);
    EXPECT_TRUE(svg.rfind("<?xml", 0) == 0 || svg.find("<svg") != std::string::npos) << name;
    EXPECT_NE(svg.find("</svg>"), std::string::npos) << name;  // complete
  }
  // Only the study files: no staging leftovers.
  size_t n = 0;
  for (const auto& entry : fs::directory_iterator(Out())) {
    EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << entry.path();
    ++n;
  }
  EXPECT_EQ(n, 12u);
}

TEST_F(StudiesTest, NoPlotWritesCsvAndSummaryOnly) {
  options_.plot = false;
  std::string error;
  ASSERT_TRUE(RunModelStudy("film_vs_speed", options_, Out(), &output_, &error)) << error;
  EXPECT_EQ(output_.files_written,
            (std::vector<std::string>{Out() + "/film_vs_speed.csv", Out() + "/film_vs_speed.md"}));
  EXPECT_FALSE(fs::exists(Out() + "/film_vs_speed.svg"));
}

TEST_F(StudiesTest, UnknownNameListsTheValidNames) {
  std::string error;
  EXPECT_FALSE(RunModelStudy("film_vs_temperature", options_, Out(), &output_, &error));
  EXPECT_NE(error.find("film_vs_temperature"), std::string::npos) << error;
  for (const std::string& name : ModelStudyNames()) {
    EXPECT_NE(error.find(name), std::string::npos) << error;
  }
  EXPECT_FALSE(fs::exists(Out()));
  EXPECT_FALSE(RunModelStudy("", options_, Out(), nullptr, nullptr));  // null outputs are fine
}

TEST_F(StudiesTest, UnwritableDirectoryIsAnError) {
  options_.plot = false;
  std::string error;
  EXPECT_FALSE(RunModelStudy("film_vs_load", options_, "/proc/x", &output_, &error));
  EXPECT_NE(error.find("/proc/x"), std::string::npos) << error;
  EXPECT_FALSE(fs::exists("/proc/x/film_vs_load.csv"));

  // A regular file where the directory should be.
  const std::string file = dir_ + "/not_a_dir";
  std::ofstream(file) << "x";
  EXPECT_FALSE(RunModelStudy("film_vs_load", options_, file, &output_, &error));
  EXPECT_NE(error.find(file), std::string::npos) << error;
}

TEST_F(StudiesTest, MissingGnuplotIsAnErrorThatSaysHowToInstallIt) {
  const char* old = std::getenv("BEARINGCAL_GNUPLOT");
  const std::string saved = old != nullptr ? old : "";
  setenv("BEARINGCAL_GNUPLOT", "/nonexistent/bin/gnuplot", 1);
  options_.plot = true;
  std::string error;
  const bool ok = RunModelStudy("film_vs_load", options_, Out(), &output_, &error);
  std::string version;
  const bool available = GnuplotAvailable(&version);
  std::string render_error;
  const bool rendered = RenderGnuplot("plot x\n", dir_ + "/x.svg", &render_error);
  if (old != nullptr) {
    setenv("BEARINGCAL_GNUPLOT", saved.c_str(), 1);
  } else {
    unsetenv("BEARINGCAL_GNUPLOT");
  }
  EXPECT_FALSE(ok);
  EXPECT_NE(error.find("gnuplot"), std::string::npos) << error;
  EXPECT_NE(error.find("apt-get install gnuplot-nox"), std::string::npos) << error;
  EXPECT_FALSE(fs::exists(Out())) << "nothing is written when the plot cannot be made";
  EXPECT_FALSE(available);
  EXPECT_FALSE(rendered);
  EXPECT_NE(render_error.find("gnuplot-nox"), std::string::npos) << render_error;
  EXPECT_FALSE(fs::exists(dir_ + "/x.svg"));
}

// --- reports/gnuplot.h ---------------------------------------------------------------------------

class GnuplotTest : public StudiesTest {
 protected:
  void SetUp() override {
    StudiesTest::SetUp();
    if (!gnuplot_) GTEST_SKIP() << "gnuplot is not installed (apt-get install gnuplot-nox)";
  }
  // Files in dir_ whose name contains ".tmp-".
  int Leftovers() const {
    int n = 0;
    for (const auto& e : fs::directory_iterator(dir_)) {
      if (e.path().filename().string().find(".tmp-") != std::string::npos) ++n;
    }
    return n;
  }
};

TEST_F(GnuplotTest, ReportsItsVersion) {
  std::string version;
  ASSERT_TRUE(GnuplotAvailable(&version));
  EXPECT_EQ(version.rfind("gnuplot ", 0), 0u) << version;
  EXPECT_NE(version.back(), '\n');
}

TEST_F(GnuplotTest, RendersAnSvg) {
  const std::string path = dir_ + "/sine.svg";
  std::string error;
  ASSERT_TRUE(RenderGnuplot("set title 'h_{min} [µm]'\nplot sin(x) title 'sin'", path, &error))
      << error;
  const std::string svg = ReadFile(path);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("viewBox=\"0 0 900 600\""), std::string::npos);  // size 900,600
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_EQ(Leftovers(), 0);
}

TEST_F(GnuplotTest, ScriptErrorNamesTheLineAndLeavesTheOldFile) {
  const std::string path = dir_ + "/plot.svg";
  std::ofstream(path) << "previous";
  std::string error;
  EXPECT_FALSE(RenderGnuplot("set xrange [0:1]\nplot foo(x)\n", path, &error));
  EXPECT_NE(error.find("script line 2"), std::string::npos) << error;
  EXPECT_NE(error.find("undefined function: foo"), std::string::npos) << error;
  EXPECT_NE(error.find("plot foo(x)"), std::string::npos) << error;        // the line is quoted
  EXPECT_EQ(error.find("/bearingcal-plot-"), std::string::npos) << error;  // no temp name
  EXPECT_EQ(ReadFile(path), "previous");
  EXPECT_EQ(Leftovers(), 0);
}

TEST_F(GnuplotTest, RefusesScriptsThatSetTerminalOrOutput) {
  std::string error;
  EXPECT_FALSE(RenderGnuplot("set term png\nplot x\n", dir_ + "/a.svg", &error));
  EXPECT_NE(error.find("set term png"), std::string::npos) << error;
  EXPECT_FALSE(RenderGnuplot("set grid; set out 'x.svg'\nplot x\n", dir_ + "/a.svg", &error));
  EXPECT_NE(error.find("set out 'x.svg'"), std::string::npos) << error;
  EXPECT_TRUE(RenderGnuplot("set tics out\nset offsets 0,0,0,0\nplot x\n", dir_ + "/a.svg", &error))
      << error;
}

TEST_F(GnuplotTest, ScriptWithoutPlotIsAnError) {
  std::string error;
  EXPECT_FALSE(RenderGnuplot("set grid\n", dir_ + "/empty.svg", &error));
  EXPECT_NE(error.find("drew nothing"), std::string::npos) << error;
  EXPECT_FALSE(fs::exists(dir_ + "/empty.svg"));
  EXPECT_EQ(Leftovers(), 0);
}

TEST_F(GnuplotTest, MissingDirectoryIsAnError) {
  std::string error;
  EXPECT_FALSE(RenderGnuplot("plot x\n", dir_ + "/no/such/dir/a.svg", &error));
  EXPECT_NE(error.find(dir_ + "/no/such/dir/a.svg"), std::string::npos) << error;
}

}  // namespace
}  // namespace bearingcal
