#include "data/yaml_config.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace bearingcal {
namespace {

namespace fs = std::filesystem;

constexpr double kInf = std::numeric_limits<double>::infinity();

::testing::AssertionResult HasText(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

// Sets (or unsets) an environment variable for the life of the object.
class ScopedEnv {
 public:
  ScopedEnv(const std::string& name, const char* value) : name_(name) {
    if (const char* old = getenv(name.c_str())) old_ = old;
    if (value) {
      setenv(name.c_str(), value, 1);
    } else {
      unsetenv(name.c_str());
    }
  }
  ~ScopedEnv() {
    if (old_) {
      setenv(name_.c_str(), old_->c_str(), 1);
    } else {
      unsetenv(name_.c_str());
    }
  }

 private:
  std::string name_;
  std::optional<std::string> old_;
};

class YamlConfigTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "yaml_config_test.XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  // Writes `text` to `name` under the temp dir and returns its path.
  std::string Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p.string();
  }

  // Parses `text` as if it were the file "rig.yaml"; fails the test if it does not load.
  YamlMap Parse(const std::string& text) {
    YamlMap map;
    std::string error;
    EXPECT_TRUE(YamlMap::LoadString(text, "rig.yaml", &map, &error)) << error;
    return map;
  }

  // The message of a file that must not load.
  std::string LoadError(const std::string& text) {
    YamlMap map;
    std::string error;
    EXPECT_FALSE(YamlMap::LoadString(text, "rig.yaml", &map, &error));
    return error;
  }

  fs::path dir_;
};

// ---------------------------------------------------------------------------------------------
// Loading

TEST_F(YamlConfigTest, LoadsFileAndReportsItsName) {
  const std::string path = Write("bearing.yaml", "name: SKF 6205\nballs: 9\n");
  YamlMap map;
  std::string error;
  ASSERT_TRUE(YamlMap::LoadFile(path, &map, &error)) << error;
  EXPECT_EQ(map.file(), path);
  EXPECT_EQ(map.key_path(), "");
  EXPECT_EQ(map.Keys(), (std::vector<std::string>{"name", "balls"}));
  EXPECT_TRUE(map.Has("balls"));
  EXPECT_FALSE(map.Has("mass_kg"));
  EXPECT_EQ(map.Where("balls"), path + ":2:1");
  EXPECT_EQ(map.Where(), path + ":1:1");
  EXPECT_EQ(map.Where("absent"), path + ":1:1");
}

// YamlParseCacheScope: inside it a text seen before under the same path gives the same map, but
// each load keeps its own record of read keys, a changed file or another path is parsed anew, and
// nothing is kept once the scope ends. Catches a cache keyed by the text alone (the second path's
// messages would name the first), a stale hit after the file changed, a record shared between
// loads (the second load's unknown-key check would see the first load's reads), and a refusal
// cached as a success.
TEST_F(YamlConfigTest, ParseCacheScopeGivesEachLoadItsOwnRecordAndSeesChanges) {
  const std::string a = Write("a.yaml", "mass_kg: 2.5\nstifness: 1\n");
  const std::string b = Write("b.yaml", "mass_kg: 2.5\nstifness: 1\n");
  const auto unknown = [](const std::string& path, bool read_stiffness) {
    YamlMap map;
    std::string error;
    EXPECT_TRUE(YamlMap::LoadFile(path, &map, &error)) << error;
    ConfigErrors errors;
    double value = 0.0;
    EXPECT_TRUE(map.Get("mass_kg", &value, &errors, true));
    EXPECT_EQ(value, 2.5);
    if (read_stiffness) map.Get("stifness", &value, &errors, true);
    map.CheckUnknownKeys(&errors);
    return errors.ToString();
  };
  const std::string plain_a = unknown(a, false);
  ASSERT_NE(plain_a.find(a + ":2:1: unknown key 'stifness'"), std::string::npos) << plain_a;
  {
    YamlParseCacheScope scope;
    EXPECT_EQ(unknown(a, true), "");       // this load read the key
    EXPECT_EQ(unknown(a, false), plain_a);  // this one did not: its own record
    const std::string plain_b = unknown(b, false);
    EXPECT_NE(plain_b.find(b + ":2:1: unknown key 'stifness'"), std::string::npos) << plain_b;
    {
      YamlParseCacheScope inner;
      Write("a.yaml", "mass_kg: 3.5\n");
      YamlMap map;
      std::string error;
      ASSERT_TRUE(YamlMap::LoadFile(a, &map, &error)) << error;
      double value = 0.0;
      ConfigErrors errors;
      EXPECT_TRUE(map.Get("mass_kg", &value, &errors, true));
      EXPECT_EQ(value, 3.5);
    }
    // A refused text is refused every time, with its message.
    YamlMap map;
    std::string first, second;
    EXPECT_FALSE(YamlMap::LoadString("a: [1,\n", "c.yaml", &map, &first));
    EXPECT_FALSE(YamlMap::LoadString("a: [1,\n", "c.yaml", &map, &second));
    EXPECT_FALSE(first.empty());
    EXPECT_EQ(first, second);
    // The same text under another path names that path.
    ASSERT_TRUE(YamlMap::LoadString("x: 1\n", "d.yaml", &map, &first));
    ASSERT_TRUE(YamlMap::LoadString("x: 1\n", "e.yaml", &map, &first));
    EXPECT_EQ(map.Where("x"), "e.yaml:1:1");
  }
  // A duplicate key is reported with both lines whether or not the text was cached.
  for (int pass = 0; pass < 2; ++pass) {
    YamlParseCacheScope scope;
    YamlMap map;
    std::string error;
    ASSERT_TRUE(YamlMap::LoadString("k: 1\nj: 2\nk: 3\n", "f.yaml", &map, &error));
    ASSERT_TRUE(YamlMap::LoadString("k: 1\nj: 2\nk: 3\n", "f.yaml", &map, &error));
    ConfigErrors errors;
    double value = 0.0;
    map.Get("k", &value, &errors, true);
    EXPECT_NE(errors.ToString().find("line 3"), std::string::npos) << errors.ToString();
  }
}

// The readers' budget (docs/errors.md, "Resource limits"): a config over kMaxConfigBytes is
// refused with its size and the limit before yaml-cpp parses it (1 MB of keys cost yaml-cpp
// 1.0-1.4 s and 140 MB); one at the limit is read. Catches the cap dropped or off by one.
TEST_F(YamlConfigTest, ConfigsOverTheSizeLimitAreRefusedBeforeParsing) {
  const std::string head = "name: SKF 6205\n#";
  std::string at_limit = head + std::string(kMaxConfigBytes - head.size() - 1, 'x') + "\n";
  ASSERT_EQ(at_limit.size(), kMaxConfigBytes);
  YamlMap map;
  std::string error;
  EXPECT_TRUE(YamlMap::LoadFile(Write("at.yaml", at_limit), &map, &error)) << error;
  EXPECT_EQ(map.Keys(), (std::vector<std::string>{"name"}));
  const std::string over = at_limit + "#\n";
  EXPECT_FALSE(YamlMap::LoadFile(Write("over.yaml", over), &map, &error));
  EXPECT_NE(error.find("over.yaml: config file is 65538 bytes, over the limit of 65536"),
            std::string::npos)
      << error;
  EXPECT_FALSE(YamlMap::LoadString(over, "s.yaml", &map, &error));
  EXPECT_NE(error.find("s.yaml: config file is 65538 bytes"), std::string::npos) << error;
}

TEST_F(YamlConfigTest, MissingFileNamesTheFile) {
  const std::string path = (dir_ / "no_such_rig.yaml").string();
  YamlMap map;
  std::string error;
  EXPECT_FALSE(YamlMap::LoadFile(path, &map, &error));
  EXPECT_TRUE(HasText(error, path + ": cannot open config file: no such file"));
}

TEST_F(YamlConfigTest, DirectoryIsNotAConfig) {
  YamlMap map;
  std::string error;
  EXPECT_FALSE(YamlMap::LoadFile(dir_.string(), &map, &error));
  EXPECT_TRUE(HasText(error, dir_.string() + ": is a directory"));
}

TEST_F(YamlConfigTest, SyntaxErrorReportsLine) {
  const std::string path = Write("bad.yaml", "name: rig\nkey: value: x\n");
  YamlMap map;
  std::string error;
  EXPECT_FALSE(YamlMap::LoadFile(path, &map, &error));
  EXPECT_TRUE(HasText(error, path + ":2:11: YAML syntax error: illegal map value"));
}

TEST_F(YamlConfigTest, TabIndentationSaysSo) {
  const std::string error = LoadError("shaft:\n  mass_kg: 1\n\tstiffness: 2\n");
  EXPECT_TRUE(HasText(error, "rig.yaml:3:1: YAML syntax error"));
  EXPECT_TRUE(HasText(error, "indent with spaces, not tabs"));
}

TEST_F(YamlConfigTest, TopLevelListIsRejected) {
  const std::string path = Write("list.yaml", "- mass_kg: 1\n- mass_kg: 2\n");
  YamlMap map;
  std::string error;
  EXPECT_FALSE(YamlMap::LoadFile(path, &map, &error));
  EXPECT_TRUE(HasText(error, path + ":1:1: the top level of a config file must be a mapping"));
  EXPECT_TRUE(HasText(error, "got a list"));
}

TEST_F(YamlConfigTest, PlainTextIsRejected) {
  EXPECT_TRUE(HasText(LoadError("this is not a config\n"),
                      "rig.yaml:1:1: the top level of a config file must be a mapping of 'key: "
                      "value' lines, got the single value 'this is not a config'"));
}

// Found by fuzzing (tests/fuzz_regressions/fuzz_csv): control bytes in a sidecar made yaml-cpp
// loop. Text that is not YAML text is refused before yaml-cpp sees it, with the line and column.
TEST_F(YamlConfigTest, ControlCharactersNonUtf8AndDeepNestingAreRefused) {
  YamlMap m;
  std::string error;
  EXPECT_FALSE(YamlMap::LoadString(std::string("x: 0\x99\xf5_324\xbd\x02\x1c" "0\xcf\xd3" "2"),
                                   "side.yaml", &m, &error));
  EXPECT_NE(error.find("side.yaml:1:5: byte 0x99 is not UTF-8 text"), std::string::npos) << error;
  EXPECT_FALSE(YamlMap::LoadString("a: 1\nb: x\x02y\n", "c.yaml", &m, &error));
  EXPECT_NE(error.find("c.yaml:2:5: control character 0x02 is not allowed"), std::string::npos)
      << error;
  EXPECT_FALSE(YamlMap::LoadString("a: " + std::string(100, '[') + std::string(100, ']') + "\n",
                                   "d.yaml", &m, &error));
  EXPECT_NE(error.find("d.yaml:1:68: collections are nested more than 64 deep"), std::string::npos)
      << error;
  // yaml-cpp 0.7 hangs on a document that begins with ',' (tests/fuzz_regressions/fuzz_yaml).
  for (const char* text : {"&s,", "!t,", "--- &a\nb: 1"}) {
    EXPECT_FALSE(YamlMap::LoadString(text, "f.yaml", &m, &error)) << text;
    EXPECT_NE(error.find("it cannot begin with a"), std::string::npos) << error;
  }
  EXPECT_FALSE(YamlMap::LoadString("--- ,", "f.yaml", &m, &error));
  EXPECT_NE(error.find("f.yaml:1:5: a YAML document cannot begin with ','"), std::string::npos)
      << error;
  // ... and on a ',' that begins a line in block context ("e\n#\n,": fuzz_csv's second find).
  for (const char* text : {",", "  , x", "# c\n\n,", "a: 1\n---\n,", "e\n#\n,", "e #\n, x",
                           "a: 1\n  , b\n"}) {
    EXPECT_FALSE(YamlMap::LoadString(text, "g.yaml", &m, &error)) << text;
    EXPECT_NE(error.find("a line cannot begin with ',' outside [ ] or { }"), std::string::npos)
        << error;
  }
  EXPECT_NE(error.find("g.yaml:2:3:"), std::string::npos) << error;
  // ... also after a '"' that opens no quoted text (inside a plain value) or one that does: the
  // campaign's find "\ne}/13:.mat\"}\n#\n," hangs yaml-cpp 0.7 as "e\n#\n," does.
  for (const char* text : {"\ne}/13:.mat\"}\n#\n,", "a: b\"c\n, d", "a: \"x\n, y\""}) {
    EXPECT_FALSE(YamlMap::LoadString(text, "q.yaml", &m, &error)) << text;
    EXPECT_NE(error.find("a line cannot begin with ',', not even inside a quoted text"),
              std::string::npos)
        << error;
  }
  EXPECT_NE(error.find("q.yaml:2:1:"), std::string::npos) << error;
  // ... nor with a quoted text followed by ',' (the confirmation campaign's find '",",').
  for (const char* text : {"\",\",", "\"a\",", "'a',", "\"a\" ,", "# c\n\"a\",", "\"a\n b\",",
                           "\"a\\\"b\",", "'a''b',"}) {
    EXPECT_FALSE(YamlMap::LoadString(text, "d.yaml", &m, &error)) << text;
    EXPECT_NE(error.find("a YAML document cannot begin with a quoted text followed by ','"),
              std::string::npos)
        << text << ": " << error;
  }
  // A quoted key is not refused by this rule.
  ASSERT_TRUE(YamlMap::LoadString("\"a\": 1\nb: 2\n", "d.yaml", &m, &error)) << error;
  // ... and after only a tag or anchor on its line (the third campaign's find "o\n#\n!,").
  for (const char* text : {"o\n#\n!,", "o\n#\n&a,", "o\n#\n!t ,", "o\n#\n!!str &x ,",
                           "a: 1\n  !, b\n"}) {
    EXPECT_FALSE(YamlMap::LoadString(text, "p.yaml", &m, &error)) << text;
    EXPECT_NE(error.find("a line cannot begin with a tag or anchor followed by ','"),
              std::string::npos)
        << text << ": " << error;
  }
  EXPECT_NE(error.find("p.yaml:2:4:"), std::string::npos) << error;
  // A tag or anchor with its value before the ',' is not refused by this rule.
  ASSERT_TRUE(YamlMap::LoadString("a: !!str x, y\nb: &n 1, 2\n", "p.yaml", &m, &error)) << error;
  // A ',' inside a quoted text on one line, or after the line's start, is text.
  ASSERT_TRUE(YamlMap::LoadString("a: \"x, y\"\nb: \"p\n  q, r\"\n", "q.yaml", &m, &error))
      << error;
  // A ',' beginning a line inside a block scalar is text.
  ASSERT_TRUE(YamlMap::LoadString("b: [1, 2]\nnote: |\n  , free text\n  more\nc: 3\n", "h.yaml",
                                  &m, &error))
      << error;
  // A flow collection left open at the end of its line is refused (yaml-cpp 0.7 allocates
  // without end on some of them: the seven fuzz_yaml/yaml-timeout-* regression inputs), with or
  // without a ',' beginning the next line, and at the end of the text.
  for (const char* text : {"b: [1\n  , 2]\n", "b: {x: 1,\n  y: 2}\n", "a: 1\nb: [[1]\n",
                           "a: 1\nb: [1"}) {
    EXPECT_FALSE(YamlMap::LoadString(text, "f.yaml", &m, &error)) << text;
    EXPECT_NE(error.find("is not closed"), std::string::npos) << error;
  }
  EXPECT_NE(error.find("f.yaml:2:"), std::string::npos) << error;
  // Brackets inside quotes or comments do not open a collection.
  ASSERT_TRUE(YamlMap::LoadString("a: \"[\"  # {\nb: '{'\n", "q.yaml", &m, &error)) << error;
  // UTF-8, tabs inside values, brackets in quotes and comments are text.
  ASSERT_TRUE(YamlMap::LoadString("name: \"Kugellager \xc3\xa4 [[[\"  # {{{ \nb: [1, [2]]\r\n",
                                  "e.yaml", &m, &error))
      << error;
}

// Every regression input of the YAML fuzz target (tests/fuzz_regressions/fuzz_yaml/: inputs on
// which yaml-cpp 0.7 never returned, or that crashed a loader) is refused with a located message;
// a hang here is the ctest timeout.
TEST_F(YamlConfigTest, EveryFuzzRegressionInputIsRefused) {
  const fs::path dir = fs::path(BEARINGCAL_SOURCE_DIR) / "tests" / "fuzz_regressions" / "fuzz_yaml";
  std::error_code ec;
  int count = 0;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    SCOPED_TRACE(entry.path().string());
    YamlMap m;
    std::string error;
    const bool loaded = YamlMap::LoadFile(entry.path().string(), &m, &error);
    // The long-path crash input is for the config loaders (hostile_paths_test holds it).
    if (entry.path().filename().string().rfind("yaml-crash-", 0) != 0) {
      EXPECT_FALSE(loaded);
      EXPECT_NE(error.find(entry.path().string() + ":"), std::string::npos) << error;
    }
    ++count;
  }
  EXPECT_FALSE(ec) << ec.message();
  EXPECT_GE(count, 12);
}

TEST_F(YamlConfigTest, EmptyFileIsRejected) {
  const std::string path = Write("empty.yaml", "");
  YamlMap map;
  std::string error;
  EXPECT_FALSE(YamlMap::LoadFile(path, &map, &error));
  EXPECT_TRUE(HasText(error, path + ": config file is empty"));
  EXPECT_TRUE(HasText(LoadError("# only a comment\n\n"), "rig.yaml: config file is empty"));
  EXPECT_TRUE(HasText(LoadError("---\n"), "rig.yaml: config file is empty"));
}

TEST_F(YamlConfigTest, SeveralDocumentsAreRejected) {
  EXPECT_TRUE(HasText(LoadError("a: 1\n---\nb: 2\n"),
                      "rig.yaml:3:1: file holds 2 YAML documents (separated by '---')"));
}

// ---------------------------------------------------------------------------------------------
// Unknown and missing keys

TEST_F(YamlConfigTest, MisspeltKeyGetsDidYouMean) {
  YamlMap top = Parse("rig:\n  shaft:\n    mass_kg: 2.5\n    stifness: 1e7\n    mass_kgg: 1\n");
  ConfigErrors errors;
  YamlMap rig, shaft;
  ASSERT_TRUE(top.GetMap("rig", &rig, &errors, true));
  ASSERT_TRUE(rig.GetMap("shaft", &shaft, &errors, true));
  double mass = 0.0, stiffness = 0.0;
  EXPECT_TRUE(shaft.Get("mass_kg", &mass, &errors, true));
  EXPECT_FALSE(shaft.Get("stiffness_n_per_m", &stiffness, &errors, false));
  EXPECT_TRUE(errors.empty()) << errors.ToString();
  shaft.CheckUnknownKeys(&errors);
  ASSERT_EQ(errors.size(), 2u) << errors.ToString();
  EXPECT_EQ(errors.messages()[0],
            "rig.yaml:4:5: unknown key 'rig.shaft.stifness' (did you mean 'stiffness_n_per_m'?)");
  EXPECT_EQ(errors.messages()[1],
            "rig.yaml:5:5: unknown key 'rig.shaft.mass_kgg' (did you mean 'mass_kg'?)");
  ConfigErrors top_errors;
  top.CheckUnknownKeys(&top_errors);
  rig.CheckUnknownKeys(&top_errors);
  EXPECT_TRUE(top_errors.empty()) << top_errors.ToString();
}

TEST_F(YamlConfigTest, HasCountsAsAskedAbout) {
  YamlMap map = Parse("verbos: true\n");
  EXPECT_FALSE(map.Has("verbose"));
  ConfigErrors errors;
  map.CheckUnknownKeys(&errors);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors.messages()[0], "rig.yaml:1:1: unknown key 'verbos' (did you mean 'verbose'?)");
}

TEST_F(YamlConfigTest, FarOffKeyListsAcceptedKeys) {
  YamlMap map = Parse("name: a\ncolour: red\n");
  ConfigErrors errors;
  std::string name;
  double mass = 0.0;
  map.Get("name", &name, &errors, true);
  map.Get("mass_kg", &mass, &errors, false);
  map.CheckUnknownKeys(&errors);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors.messages()[0],
            "rig.yaml:2:1: unknown key 'colour' (accepted keys in the top level: mass_kg, name)");
}

TEST_F(YamlConfigTest, BareLengthStemIsToldToAddItsUnit) {
  YamlMap map = Parse("clearance: 5\n");
  ConfigErrors errors;
  double clearance = 0.0;
  EXPECT_FALSE(map.GetLength("clearance", &clearance, 0.0, kInf, false, &errors, false));
  map.CheckUnknownKeys(&errors);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors.messages()[0],
            "rig.yaml:1:1: unknown key 'clearance' (a length needs its unit in the key name: write "
            "clearance_m, clearance_mm, clearance_um or clearance_in)");
}

TEST_F(YamlConfigTest, MissingRequiredKeyNamesLineKeyAndHint) {
  YamlMap top = Parse("name: test rig\nrig:\n  shaft:\n    stiffness_n_per_m: 1e7\n");
  ConfigErrors errors;
  YamlMap rig, shaft;
  ASSERT_TRUE(top.GetMap("rig", &rig, &errors, true));
  ASSERT_TRUE(rig.GetMap("shaft", &shaft, &errors, true));
  double mass = 0.0, stiffness = 0.0;
  EXPECT_TRUE(shaft.Get("stiffness_n_per_m", &stiffness, &errors, true));
  EXPECT_FALSE(shaft.Get("mass_kg", &mass, &errors, true, "the rotor mass, e.g. mass_kg: 2.5"));
  EXPECT_FALSE(shaft.Get("damping_ratio", &mass, &errors, true));
  int balls = 0;
  EXPECT_FALSE(top.Get("balls", &balls, &errors, true));
  ASSERT_EQ(errors.size(), 3u);
  EXPECT_EQ(errors.messages()[0],
            "rig.yaml:3: missing required key 'rig.shaft.mass_kg' (the rotor mass, e.g. mass_kg: "
            "2.5)");
  EXPECT_EQ(errors.messages()[1],
            "rig.yaml:3: missing required key 'rig.shaft.damping_ratio' (add 'damping_ratio: "
            "<number>' under 'rig.shaft')");
  EXPECT_EQ(errors.messages()[2],
            "rig.yaml:1: missing required key 'balls' (add 'balls: <integer>' at the top level)");
}

TEST_F(YamlConfigTest, OptionalAbsentKeyLeavesValueUntouched) {
  YamlMap map = Parse("name: a\n");
  ConfigErrors errors;
  double d = 1.5;
  int i = 7;
  bool b = true;
  std::string s = "default";
  std::vector<double> v = {1.0};
  double length = 0.25;
  std::string choice = "lbfgs";
  EXPECT_FALSE(map.Get("d", &d, &errors, false));
  EXPECT_FALSE(map.Get("i", &i, &errors, false));
  EXPECT_FALSE(map.Get("b", &b, &errors, false));
  EXPECT_FALSE(map.Get("s", &s, &errors, false));
  EXPECT_FALSE(map.Get("v", &v, &errors, false));
  EXPECT_FALSE(map.GetLength("gap", &length, 0.0, kInf, false, &errors, false));
  EXPECT_FALSE(map.GetChoice("solver", {"lbfgs", "lm"}, &choice, &errors, false));
  EXPECT_TRUE(errors.empty()) << errors.ToString();
  EXPECT_EQ(d, 1.5);
  EXPECT_EQ(i, 7);
  EXPECT_TRUE(b);
  EXPECT_EQ(s, "default");
  EXPECT_EQ(v, std::vector<double>{1.0});
  EXPECT_EQ(length, 0.25);
  EXPECT_EQ(choice, "lbfgs");
}

// ---------------------------------------------------------------------------------------------
// Types

TEST_F(YamlConfigTest, WrongTypeNamesKeyAndValue) {
  YamlMap map = Parse(
      "mass_kg: abc\n"
      "balls: 9.5\n"
      "verbose: maybe\n"
      "name: [a, b]\n"
      "speeds_rpm: 1772\n"
      "load_n: [1, 2]\n");
  ConfigErrors errors;
  double mass = 1.0, load = 0.0;
  int balls = 3;
  bool verbose = false;
  std::string name = "x";
  std::vector<double> speeds;
  EXPECT_FALSE(map.Get("mass_kg", &mass, &errors, true, "the rotor mass in kg"));
  EXPECT_FALSE(map.Get("balls", &balls, &errors, true));
  EXPECT_FALSE(map.Get("verbose", &verbose, &errors, true));
  EXPECT_FALSE(map.Get("name", &name, &errors, true));
  EXPECT_FALSE(map.Get("speeds_rpm", &speeds, &errors, true));
  EXPECT_FALSE(map.Get("load_n", &load, &errors, true));
  ASSERT_EQ(errors.size(), 6u) << errors.ToString();
  EXPECT_EQ(errors.messages()[0],
            "rig.yaml:1:10: key 'mass_kg' must be a number (got 'abc') (the rotor mass in kg)");
  EXPECT_EQ(errors.messages()[1], "rig.yaml:2:8: key 'balls' must be an integer (got '9.5')");
  EXPECT_EQ(errors.messages()[2],
            "rig.yaml:3:10: key 'verbose' must be true or false (got 'maybe')");
  EXPECT_EQ(errors.messages()[3],
            "rig.yaml:4:7: key 'name' must be a single value (text), not a list");
  EXPECT_EQ(errors.messages()[4],
            "rig.yaml:5:13: key 'speeds_rpm' must be a list of numbers, e.g. [1, 2.5] (got "
            "'1772')");
  EXPECT_EQ(errors.messages()[5], "rig.yaml:6:9: key 'load_n' must be a number (got a list)");
  EXPECT_EQ(mass, 1.0);
  EXPECT_EQ(balls, 3);
  EXPECT_EQ(name, "x");
  // A key that was read with the wrong type is not also "unknown".
  ConfigErrors unknown;
  map.CheckUnknownKeys(&unknown);
  EXPECT_TRUE(unknown.empty()) << unknown.ToString();
}

TEST_F(YamlConfigTest, NonFiniteNumbersAreErrors) {
  YamlMap map = Parse("a: .nan\nb: .inf\nc: -.Inf\nd: 1e400\ne: 1e-400\nf: .NaN\n");
  ConfigErrors errors;
  double v = 2.0;
  EXPECT_FALSE(map.Get("a", &v, &errors, true));
  EXPECT_FALSE(map.Get("b", &v, &errors, true));
  EXPECT_FALSE(map.Get("c", &v, &errors, true));
  EXPECT_FALSE(map.Get("d", &v, &errors, true));
  EXPECT_FALSE(map.GetInRange("f", &v, 0.0, 1.0, false, "", &errors, true));
  EXPECT_EQ(v, 2.0);
  ASSERT_EQ(errors.size(), 5u) << errors.ToString();
  EXPECT_EQ(errors.messages()[0], "rig.yaml:1:4: key 'a' must be a finite number (got '.nan')");
  EXPECT_EQ(errors.messages()[1], "rig.yaml:2:4: key 'b' must be a finite number (got '.inf')");
  EXPECT_TRUE(HasText(errors.messages()[2], "rig.yaml:3:4: key 'c' must be a finite number"));
  EXPECT_TRUE(HasText(errors.messages()[3], "rig.yaml:4:4: key 'd' must be a finite number"));
  EXPECT_TRUE(HasText(errors.messages()[4], "rig.yaml:6:4: key 'f' must be a finite number"));
  EXPECT_TRUE(map.Get("e", &v, &errors, true));  // Underflow is a (tiny) finite number.
  EXPECT_GE(v, 0.0);
  EXPECT_LT(v, 1e-300);
}

TEST_F(YamlConfigTest, KeyWithNoValueIsAnError) {
  YamlMap map = Parse("mass_kg:\nname: ~\n");
  ConfigErrors errors;
  double mass = 4.0;
  std::string name = "x";
  EXPECT_FALSE(map.Get("mass_kg", &mass, &errors, false, "the rotor mass"));
  EXPECT_FALSE(map.Get("name", &name, &errors, false));
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_EQ(errors.messages()[0],
            "rig.yaml:1:1: key 'mass_kg' has no value (write 'mass_kg: <number>' or remove the "
            "line) (the rotor mass)");
  EXPECT_TRUE(HasText(errors.messages()[1], "rig.yaml:2:1: key 'name' has no value"));
  EXPECT_EQ(mass, 4.0);
}

TEST_F(YamlConfigTest, NumbersInTheirYamlForms) {
  YamlMap map = Parse("a: 2.5\nb: -3\nc: 1e-3\nd: +4\ne: \"7.5\"\nf: 0x10\ng: .5\n");
  ConfigErrors errors;
  double a = 0, b = 0, c = 0, d = 0, e = 0, f = 0, g = 0;
  EXPECT_TRUE(map.Get("a", &a, &errors, true));
  EXPECT_TRUE(map.Get("b", &b, &errors, true));
  EXPECT_TRUE(map.Get("c", &c, &errors, true));
  EXPECT_TRUE(map.Get("d", &d, &errors, true));
  EXPECT_TRUE(map.Get("e", &e, &errors, true));
  EXPECT_TRUE(map.Get("f", &f, &errors, true));
  EXPECT_TRUE(map.Get("g", &g, &errors, true));
  EXPECT_TRUE(errors.empty()) << errors.ToString();
  EXPECT_EQ(a, 2.5);
  EXPECT_EQ(b, -3.0);
  EXPECT_EQ(c, 1e-3);
  EXPECT_EQ(d, 4.0);
  EXPECT_EQ(e, 7.5);
  EXPECT_EQ(f, 16.0);
  EXPECT_EQ(g, 0.5);
  YamlMap bad = Parse("a: 1.2.3\nb: 3kg\nc: true\nd: +-3\n");
  for (const char* key : {"a", "b", "c", "d"}) {
    EXPECT_FALSE(bad.Get(key, &a, &errors, true)) << key;
  }
  EXPECT_EQ(errors.size(), 4u) << errors.ToString();
}

TEST_F(YamlConfigTest, IntegersAcceptIntegralNumbersOnly) {
  YamlMap map = Parse("a: 3.0\nb: 1e3\nc: -12\nd: 3.5\ne: 1e12\nf: .nan\n");
  ConfigErrors errors;
  int a = 0, b = 0, c = 0, d = 0, e = 0, f = 0;
  EXPECT_TRUE(map.Get("a", &a, &errors, true));
  EXPECT_TRUE(map.Get("b", &b, &errors, true));
  EXPECT_TRUE(map.Get("c", &c, &errors, true));
  EXPECT_TRUE(errors.empty()) << errors.ToString();
  EXPECT_EQ(a, 3);
  EXPECT_EQ(b, 1000);
  EXPECT_EQ(c, -12);
  EXPECT_FALSE(map.Get("d", &d, &errors, true));
  EXPECT_FALSE(map.Get("e", &e, &errors, true));
  EXPECT_FALSE(map.Get("f", &f, &errors, true));
  ASSERT_EQ(errors.size(), 3u);
  EXPECT_EQ(errors.messages()[0], "rig.yaml:4:4: key 'd' must be an integer (got '3.5')");
  EXPECT_EQ(errors.messages()[1],
            "rig.yaml:5:4: key 'e' must be an integer in [-2147483648, 2147483647] (got '1e12')");
  EXPECT_EQ(errors.messages()[2], "rig.yaml:6:4: key 'f' must be an integer (got '.nan')");
}

TEST_F(YamlConfigTest, BooleansPerYaml) {
  YamlMap map = Parse("a: yes\nb: No\nc: TRUE\nd: off\ne: false\nf: 1\n");
  ConfigErrors errors;
  bool a = false, b = true, c = false, d = true, e = true, f = false;
  EXPECT_TRUE(map.Get("a", &a, &errors, true));
  EXPECT_TRUE(map.Get("b", &b, &errors, true));
  EXPECT_TRUE(map.Get("c", &c, &errors, true));
  EXPECT_TRUE(map.Get("d", &d, &errors, true));
  EXPECT_TRUE(map.Get("e", &e, &errors, true));
  EXPECT_TRUE(errors.empty()) << errors.ToString();
  EXPECT_TRUE(a);
  EXPECT_FALSE(b);
  EXPECT_TRUE(c);
  EXPECT_FALSE(d);
  EXPECT_FALSE(e);
  EXPECT_FALSE(map.Get("f", &f, &errors, true));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors.messages()[0], "rig.yaml:6:4: key 'f' must be true or false (got '1')");
}

TEST_F(YamlConfigTest, ListsOfNumbers) {
  YamlMap map = Parse("speeds: [1797, 1772.5, 1750]\nbad:\n  - 1\n  - x\n  - .nan\nempty: []\n");
  ConfigErrors errors;
  std::vector<double> speeds, bad = {9.0}, empty = {1.0};
  EXPECT_TRUE(map.Get("speeds", &speeds, &errors, true));
  EXPECT_EQ(speeds, (std::vector<double>{1797, 1772.5, 1750}));
  EXPECT_TRUE(map.Get("empty", &empty, &errors, true));
  EXPECT_TRUE(empty.empty());
  EXPECT_FALSE(map.Get("bad", &bad, &errors, true));
  EXPECT_EQ(bad, std::vector<double>{9.0});
  ASSERT_EQ(errors.size(), 2u) << errors.ToString();
  EXPECT_EQ(errors.messages()[0], "rig.yaml:4:5: element 'bad[1]' must be a number (got 'x')");
  EXPECT_EQ(errors.messages()[1],
            "rig.yaml:5:5: element 'bad[2]' must be a finite number (got '.nan')");
}

// ---------------------------------------------------------------------------------------------
// Ranges, choices, lengths

TEST_F(YamlConfigTest, OutOfRangeSaysMustBePositive) {
  YamlMap top = Parse("rig:\n  shaft:\n    mass_kg: -3\n    damping_ratio: 1.5\n    gain: 0\n");
  ConfigErrors errors;
  YamlMap rig, shaft;
  ASSERT_TRUE(top.GetMap("rig", &rig, &errors, true));
  ASSERT_TRUE(rig.GetMap("shaft", &shaft, &errors, true));
  double mass = 1.0, damping = 0.1, gain = 1.0;
  EXPECT_FALSE(
      shaft.GetInRange("mass_kg", &mass, 0.0, kInf, true, "kg", &errors, true, "the rotor mass"));
  EXPECT_FALSE(shaft.GetInRange("damping_ratio", &damping, 0.0, 1.0, false, "", &errors, true));
  EXPECT_FALSE(shaft.GetInRange("gain", &gain, 0.0, 10.0, true, "V/g", &errors, true));
  ASSERT_EQ(errors.size(), 3u);
  EXPECT_EQ(errors.messages()[0],
            "rig.yaml:3:14: key 'rig.shaft.mass_kg' = -3 is unphysical: must be positive, i.e. "
            "in (0, inf] kg (the rotor mass)");
  EXPECT_EQ(errors.messages()[1],
            "rig.yaml:4:20: key 'rig.shaft.damping_ratio' = 1.5 is unphysical: must be "
            "non-negative and at most 1, i.e. in [0, 1]");
  EXPECT_EQ(errors.messages()[2],
            "rig.yaml:5:11: key 'rig.shaft.gain' = 0 is unphysical: must be positive and at most "
            "10 V/g, i.e. in (0, 10] V/g");
  EXPECT_EQ(mass, 1.0);
}

TEST_F(YamlConfigTest, RangeBoundsAreInclusiveUnlessSaid) {
  YamlMap map = Parse("lo: 1\nhi: 10\nmid: 5\n");
  ConfigErrors errors;
  double v = 0.0;
  EXPECT_TRUE(map.GetInRange("lo", &v, 1.0, 10.0, false, "Hz", &errors, true));
  EXPECT_TRUE(map.GetInRange("hi", &v, 1.0, 10.0, false, "Hz", &errors, true));
  EXPECT_TRUE(map.GetInRange("mid", &v, -kInf, kInf, false, "Hz", &errors, true));
  EXPECT_EQ(v, 5.0);
  EXPECT_TRUE(errors.empty()) << errors.ToString();
  EXPECT_FALSE(map.GetInRange("lo", &v, 1.0, 10.0, true, "Hz", &errors, true));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors.messages()[0],
            "rig.yaml:1:5: key 'lo' = 1 is unphysical: must be in (1, 10] Hz");
}

TEST_F(YamlConfigTest, LengthInEachUnitIsExactMeters) {
  YamlMap map =
      Parse("a_um: 5\nb_mm: 2.5\nc_in: 0.007\nd_m: 0.0254\ne_in: 1\nf_mm: 7.94\ng_in: 3.125e-1\n");
  ConfigErrors errors;
  double a = 0, b = 0, c = 0, d = 0, e = 0, f = 0, g = 0;
  EXPECT_TRUE(map.GetLength("a", &a, 0.0, kInf, true, &errors, true));
  EXPECT_TRUE(map.GetLength("b", &b, 0.0, kInf, true, &errors, true));
  EXPECT_TRUE(map.GetLength("c", &c, 0.0, kInf, true, &errors, true));
  EXPECT_TRUE(map.GetLength("d", &d, 0.0, kInf, true, &errors, true));
  EXPECT_TRUE(map.GetLength("e", &e, 0.0, kInf, true, &errors, true));
  EXPECT_TRUE(map.GetLength("f", &f, 0.0, kInf, true, &errors, true));
  EXPECT_TRUE(map.GetLength("g", &g, 0.0, kInf, true, &errors, true));
  EXPECT_TRUE(errors.empty()) << errors.ToString();
  EXPECT_EQ(a, 5e-6);
  EXPECT_EQ(b, 2.5e-3);
  EXPECT_EQ(c, 1.778e-4);
  EXPECT_EQ(d, 0.0254);
  EXPECT_EQ(e, 0.0254);
  EXPECT_EQ(f, 7.94e-3);
  EXPECT_EQ(g, 7.9375e-3);
  map.CheckUnknownKeys(&errors);
  EXPECT_TRUE(errors.empty()) << errors.ToString();
}

TEST_F(YamlConfigTest, LengthGivenInTwoUnitsIsAnError) {
  YamlMap map = Parse("clearance_mm: 0.005\nclearance_um: 5\n");
  ConfigErrors errors;
  double clearance = 1.0;
  EXPECT_FALSE(map.GetLength("clearance", &clearance, 0.0, kInf, false, &errors, true));
  EXPECT_EQ(clearance, 1.0);
  map.CheckUnknownKeys(&errors);  // Both spellings count as read: no "unknown key" on top.
  ASSERT_EQ(errors.size(), 1u) << errors.ToString();
  EXPECT_EQ(errors.messages()[0],
            "rig.yaml:2:1: keys 'clearance_mm' (line 1) and 'clearance_um' (line 2) both give "
            "the length 'clearance'; keep exactly one");
}

TEST_F(YamlConfigTest, MissingLengthListsSpellings) {
  YamlMap top = Parse("bearing:\n  balls: 9\n");
  ConfigErrors errors;
  YamlMap bearing;
  ASSERT_TRUE(top.GetMap("bearing", &bearing, &errors, true));
  double d = 0.0;
  EXPECT_FALSE(bearing.GetLength("ball_diameter", &d, 0.0, kInf, true, &errors, true,
                                 "e.g. ball_diameter_in: 0.3126"));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors.messages()[0],
            "rig.yaml:1: missing required length 'bearing.ball_diameter' (give it with its unit "
            "in the key name, as ball_diameter_m, ball_diameter_mm, ball_diameter_um or "
            "ball_diameter_in; e.g. ball_diameter_in: 0.3126)");
}

TEST_F(YamlConfigTest, LengthRangeIsShownInTheUnitWritten) {
  YamlMap map = Parse("clearance_um: -5\ngap_mm: abc\n");
  ConfigErrors errors;
  double clearance = 0.0, gap = 0.0;
  EXPECT_FALSE(map.GetLength("clearance", &clearance, 0.0, 1e-3, false, &errors, true));
  EXPECT_FALSE(map.GetLength("gap", &gap, 0.0, kInf, false, &errors, true));
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_EQ(errors.messages()[0],
            "rig.yaml:1:15: key 'clearance_um' = -5 um is unphysical: must be non-negative and at "
            "most 1000 um, i.e. in [0, 1000] um");
  EXPECT_EQ(errors.messages()[1], "rig.yaml:2:9: key 'gap_mm' must be a number (got 'abc')");
}

TEST_F(YamlConfigTest, ChoiceNearMissSuggests) {
  YamlMap map = Parse("solver: lbgfs\nmethod: LBFGS\nwindow: hann\nother: cubic\n");
  ConfigErrors errors;
  const std::vector<std::string> solvers = {"lbfgs", "levenberg_marquardt"};
  std::string solver = "lbfgs", method, window, other;
  EXPECT_FALSE(map.GetChoice("solver", solvers, &solver, &errors, true));
  EXPECT_FALSE(map.GetChoice("method", solvers, &method, &errors, true));
  EXPECT_TRUE(map.GetChoice("window", {"hann", "hamming"}, &window, &errors, true));
  EXPECT_FALSE(map.GetChoice("other", solvers, &other, &errors, true));
  EXPECT_EQ(solver, "lbfgs");
  EXPECT_EQ(window, "hann");
  ASSERT_EQ(errors.size(), 3u);
  EXPECT_EQ(errors.messages()[0],
            "rig.yaml:1:9: key 'solver' = 'lbgfs' is not one of 'lbfgs', 'levenberg_marquardt' "
            "(did you mean 'lbfgs'?)");
  EXPECT_EQ(errors.messages()[1],
            "rig.yaml:2:9: key 'method' = 'LBFGS' is not one of 'lbfgs', 'levenberg_marquardt' "
            "(did you mean 'lbfgs'?)");
  EXPECT_EQ(errors.messages()[2],
            "rig.yaml:4:8: key 'other' = 'cubic' is not one of 'lbfgs', 'levenberg_marquardt'");
  ConfigErrors missing;
  EXPECT_FALSE(map.GetChoice("window_type", {"hann", "flat_top"}, &window, &missing, true));
  ASSERT_EQ(missing.size(), 1u);
  EXPECT_EQ(missing.messages()[0],
            "rig.yaml:1: missing required key 'window_type' (one of 'hann', 'flat_top')");
}

// ---------------------------------------------------------------------------------------------
// Nested maps

TEST_F(YamlConfigTest, NestedMapsReportDottedPathAndOwnLines) {
  YamlMap top = Parse(
      "name: CWRU\n"       // 1
      "rig:\n"             // 2
      "  motor: 2hp\n"     // 3
      "  shaft:\n"         // 4
      "    mass_kg: x\n"   // 5
      "    extra: 1\n"     // 6
      "bearings:\n"        // 7
      "  - name: 6205\n"   // 8
      "    balls: 9\n"     // 9
      "  - name: 6203\n"   // 10
      "    balls: nine\n"  // 11
      "    bals: 8\n"      // 12
      "  - just text\n");  // 13
  ConfigErrors errors;
  YamlMap rig, shaft, motor;
  ASSERT_TRUE(top.GetMap("rig", &rig, &errors, true));
  ASSERT_TRUE(rig.GetMap("shaft", &shaft, &errors, true));
  EXPECT_FALSE(rig.GetMap("motor", &motor, &errors, true));
  EXPECT_EQ(rig.key_path(), "rig");
  EXPECT_EQ(shaft.key_path(), "rig.shaft");
  EXPECT_EQ(shaft.file(), "rig.yaml");
  EXPECT_EQ(shaft.Where(), "rig.yaml:4:3");
  EXPECT_EQ(shaft.Where("extra"), "rig.yaml:6:5");
  EXPECT_EQ(shaft.FullKey("mass_kg"), "rig.shaft.mass_kg");
  double mass = 0.0;
  EXPECT_FALSE(shaft.Get("mass_kg", &mass, &errors, true));
  EXPECT_FALSE(shaft.Get("inertia_kg_m2", &mass, &errors, true));
  shaft.CheckUnknownKeys(&errors);

  std::vector<YamlMap> bearings;
  EXPECT_FALSE(top.GetMapList("bearings", &bearings, &errors, true));
  ASSERT_EQ(bearings.size(), 2u);  // The two valid elements are still handed back.
  EXPECT_EQ(bearings[1].key_path(), "bearings[1]");
  EXPECT_EQ(bearings[1].Where(), "rig.yaml:10:5");
  for (YamlMap& b : bearings) {
    std::string name;
    int balls = 0;
    b.Get("name", &name, &errors, true);
    b.Get("balls", &balls, &errors, true);
    b.CheckUnknownKeys(&errors);
  }
  std::string name;
  top.Get("name", &name, &errors, true);
  top.CheckUnknownKeys(&errors);
  rig.CheckUnknownKeys(&errors);

  const std::vector<std::string> expected = {
      "rig.yaml:3:10: key 'rig.motor' must be a mapping of indented 'key: value' lines (got "
      "'2hp')",
      "rig.yaml:5:14: key 'rig.shaft.mass_kg' must be a number (got 'x')",
      "rig.yaml:4: missing required key 'rig.shaft.inertia_kg_m2' (add 'inertia_kg_m2: "
      "<number>' under 'rig.shaft')",
      "rig.yaml:6:5: unknown key 'rig.shaft.extra' (accepted keys in 'rig.shaft': "
      "inertia_kg_m2, mass_kg)",
      "rig.yaml:13:5: element 'bearings[2]' must be a mapping of 'key: value' lines (got 'just "
      "text')",
      "rig.yaml:11:12: key 'bearings[1].balls' must be an integer (got 'nine')",
      "rig.yaml:12:5: unknown key 'bearings[1].bals' (did you mean 'balls'?)",
  };
  EXPECT_EQ(errors.messages(), expected) << errors.ToString();
}

TEST_F(YamlConfigTest, CopiesShareTheRecordOfReadKeys) {
  YamlMap top = Parse("shaft:\n  mass_kg: 2\nhousing:\n  mass_kg: 30\n");
  ConfigErrors errors;
  YamlMap shaft, housing;
  ASSERT_TRUE(top.GetMap("shaft", &shaft, &errors, true));
  ASSERT_TRUE(top.GetMap("housing", &housing, &errors, true));
  YamlMap copy = shaft;
  double mass = 0.0;
  EXPECT_TRUE(copy.Get("mass_kg", &mass, &errors, true));
  shaft.CheckUnknownKeys(&errors);
  EXPECT_TRUE(errors.empty()) << errors.ToString();
  // Asking again for the same child shares its record too.
  YamlMap again;
  ASSERT_TRUE(top.GetMap("shaft", &again, &errors, true));
  again.CheckUnknownKeys(&errors);
  EXPECT_TRUE(errors.empty()) << errors.ToString();
  // Assigning one map to another re-points the handle; it must not overwrite the YAML it held.
  copy = housing;
  EXPECT_TRUE(copy.Get("mass_kg", &mass, &errors, true));
  EXPECT_EQ(mass, 30.0);
  EXPECT_TRUE(shaft.Get("mass_kg", &mass, &errors, true));
  EXPECT_EQ(mass, 2.0);
  EXPECT_EQ(copy.key_path(), "housing");
  EXPECT_EQ(shaft.key_path(), "shaft");
}

// ---------------------------------------------------------------------------------------------
// Paths

TEST_F(YamlConfigTest, PathExpandsEnvironmentVariables) {
  ScopedEnv env("BEARINGCAL_TEST_ROOT", "/srv/vibration");
  YamlMap map = Parse("a: ${BEARINGCAL_TEST_ROOT}/cwru/97.mat\nb: $BEARINGCAL_TEST_ROOT/x.csv\n");
  ConfigErrors errors;
  std::string a, b;
  EXPECT_TRUE(map.GetPath("a", &a, &errors, true));
  EXPECT_TRUE(map.GetPath("b", &b, &errors, true));
  EXPECT_TRUE(errors.empty()) << errors.ToString();
  EXPECT_EQ(a, "/srv/vibration/cwru/97.mat");
  EXPECT_EQ(b, "/srv/vibration/x.csv");
}

TEST_F(YamlConfigTest, PathUsesDefaultForDataDir) {
  const std::map<std::string, std::string> defaults = {
      {"BEARINGCAL_DATA_DIR", "/shared/data/cwru"}};
  YamlMap map = Parse("record: ${BEARINGCAL_DATA_DIR}/97.mat\n");
  std::string record;
  ConfigErrors errors;
  {
    ScopedEnv unset("BEARINGCAL_DATA_DIR", nullptr);
    EXPECT_TRUE(map.GetPath("record", &record, &errors, true, defaults));
    EXPECT_EQ(record, "/shared/data/cwru/97.mat");
  }
  {
    ScopedEnv set("BEARINGCAL_DATA_DIR", "/mnt/cwru");
    EXPECT_TRUE(map.GetPath("record", &record, &errors, true, defaults));
    EXPECT_EQ(record, "/mnt/cwru/97.mat");  // The environment wins over the default.
  }
  EXPECT_TRUE(errors.empty()) << errors.ToString();
}

TEST_F(YamlConfigTest, RelativePathIsAgainstTheFilesDirectory) {
  const std::string path =
      Write("configs/runs/run.yaml", "record: ../data/97.mat\nout: report.json\nabs: /tmp/x\n");
  YamlMap map;
  std::string error;
  ASSERT_TRUE(YamlMap::LoadFile(path, &map, &error)) << error;
  ConfigErrors errors;
  std::string record, out, abs;
  EXPECT_TRUE(map.GetPath("record", &record, &errors, true));
  EXPECT_TRUE(map.GetPath("out", &out, &errors, true));
  EXPECT_TRUE(map.GetPath("abs", &abs, &errors, true));
  EXPECT_TRUE(errors.empty()) << errors.ToString();
  const fs::path base = fs::absolute(dir_);
  EXPECT_EQ(record, (base / "configs/data/97.mat").string());
  EXPECT_EQ(out, (base / "configs/runs/report.json").string());
  EXPECT_EQ(abs, "/tmp/x");
}

TEST_F(YamlConfigTest, PathWithHomeTilde) {
  ScopedEnv home("HOME", "/home/analyst");
  YamlMap map = Parse("record: ~/cwru/97.mat\n");
  ConfigErrors errors;
  std::string record;
  EXPECT_TRUE(map.GetPath("record", &record, &errors, true));
  EXPECT_EQ(record, "/home/analyst/cwru/97.mat");
}

TEST_F(YamlConfigTest, UnsetVariableIsAnErrorNamingIt) {
  ScopedEnv unset("BEARINGCAL_NO_SUCH_VAR", nullptr);
  YamlMap map = Parse("name: x\nrecord: ${BEARINGCAL_NO_SUCH_VAR}/97.mat\n");
  ConfigErrors errors;
  std::string record = "unchanged";
  EXPECT_FALSE(map.GetPath("record", &record, &errors, true));
  EXPECT_EQ(record, "unchanged");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_TRUE(HasText(errors.messages()[0],
                      "rig.yaml:2:9: key 'record' = '${BEARINGCAL_NO_SUCH_VAR}/97.mat': "
                      "environment variable 'BEARINGCAL_NO_SUCH_VAR' is not set"));
}

TEST(ExpandEnvironmentTest, Forms) {
  ScopedEnv a("BEARINGCAL_TEST_A", "alpha");
  ScopedEnv empty("BEARINGCAL_TEST_EMPTY", "");
  ScopedEnv unset("BEARINGCAL_TEST_UNSET", nullptr);
  std::string out, error;
  EXPECT_TRUE(ExpandEnvironment("x/${BEARINGCAL_TEST_A}/$BEARINGCAL_TEST_A.d", {}, &out, &error));
  EXPECT_EQ(out, "x/alpha/alpha.d");
  EXPECT_TRUE(ExpandEnvironment("cost $$5 $ 1 end$", {}, &out, &error));
  EXPECT_EQ(out, "cost $5 $ 1 end$");
  EXPECT_TRUE(
      ExpandEnvironment("$BEARINGCAL_TEST_EMPTY", {{"BEARINGCAL_TEST_EMPTY", "d"}}, &out, &error));
  EXPECT_EQ(out, "d");  // Set but empty counts as unset.
  out = "kept";
  EXPECT_FALSE(
      ExpandEnvironment("${BEARINGCAL_TEST_UNSET}/$BEARINGCAL_TEST_EMPTY", {}, &out, &error));
  EXPECT_EQ(out, "kept");
  EXPECT_EQ(error,
            "environment variables 'BEARINGCAL_TEST_UNSET', 'BEARINGCAL_TEST_EMPTY' are not set");
  EXPECT_FALSE(ExpandEnvironment("${BEARINGCAL_TEST_A", {}, &out, &error));
  EXPECT_TRUE(HasText(error, "unterminated '${'"));
  EXPECT_FALSE(ExpandEnvironment("${1abc}", {}, &out, &error));
  EXPECT_TRUE(HasText(error, "is not a variable name"));
}

// ---------------------------------------------------------------------------------------------
// Duplicates, collection, robustness

TEST_F(YamlConfigTest, DuplicateKeysReportBothLines) {
  YamlMap map = Parse("mass_kg: 1\nname: a\nmass_kg: 2\n");
  ConfigErrors errors;
  double mass = 0.0;
  EXPECT_FALSE(map.Get("mass_kg", &mass, &errors, true));
  EXPECT_FALSE(map.GetInRange("mass_kg", &mass, 0, kInf, true, "kg", &errors, true));
  EXPECT_EQ(mass, 0.0);
  ASSERT_EQ(errors.size(), 1u);  // Reported once, however often it is read.
  EXPECT_EQ(errors.messages()[0],
            "rig.yaml:1:1: duplicate key 'mass_kg' (at line 1 and line 3); keep only one");
}

TEST_F(YamlConfigTest, AllErrorsOfAFileAreCollected) {
  const std::string path = Write("bearing.yaml",
                                 "name: SKF 6205\n"
                                 "balls: 9.5\n"
                                 "ball_diameter_in: -0.3126\n"
                                 "contact_angel_deg: 0\n");
  YamlMap map;
  std::string error;
  ASSERT_TRUE(YamlMap::LoadFile(path, &map, &error)) << error;
  ConfigErrors errors;
  std::string name;
  int balls = 0;
  double ball_d = 0.0, angle = 0.0;
  map.Get("name", &name, &errors, true);
  map.Get("balls", &balls, &errors, true);
  map.GetLength("ball_diameter", &ball_d, 0.0, kInf, true, &errors, true);
  map.GetInRange("contact_angle_deg", &angle, 0.0, 90.0, false, "deg", &errors, false);
  map.CheckUnknownKeys(&errors);
  ASSERT_EQ(errors.size(), 3u) << errors.ToString();
  EXPECT_TRUE(HasText(errors.messages()[0], path + ":2:8: key 'balls' must be an integer"));
  EXPECT_TRUE(HasText(errors.messages()[1],
                      path + ":3:19: key 'ball_diameter_in' = -0.3126 in is unphysical: must be "
                             "positive"));
  EXPECT_EQ(errors.messages()[2], path +
                                      ":4:1: unknown key 'contact_angel_deg' (did you mean "
                                      "'contact_angle_deg'?)");
  const std::string all = errors.ToString();
  EXPECT_EQ(std::count(all.begin(), all.end(), '\n'), 2);
  EXPECT_EQ(all, errors.messages()[0] + "\n" + errors.messages()[1] + "\n" + errors.messages()[2]);
}

TEST_F(YamlConfigTest, NothingThrowsOnOddInput) {
  // A complex key, an alias, a flow map, a null errors sink, a default-constructed map.
  YamlMap map = Parse("? [a, b]\n: 1\nbase: &b 3\ncopy: *b\nflow: {x: 1}\n");
  ConfigErrors errors;
  double v = 0.0;
  EXPECT_TRUE(map.Get("copy", &v, &errors, true));
  EXPECT_EQ(v, 3.0);
  YamlMap flow;
  EXPECT_TRUE(map.GetMap("flow", &flow, &errors, true));
  EXPECT_EQ(flow.Where(), "rig.yaml:5:1");
  EXPECT_FALSE(map.Get("absent", &v, nullptr, true));
  EXPECT_FALSE(map.GetMap("base", &flow, nullptr, true));
  std::vector<YamlMap> list;
  EXPECT_FALSE(map.GetMapList("base", &list, &errors, true));
  map.CheckUnknownKeys(nullptr);
  map.CheckUnknownKeys(&errors);
  EXPECT_TRUE(HasText(errors.ToString(), "rig.yaml:1:3: keys must be plain names, not a list"));
  EXPECT_TRUE(HasText(errors.ToString(), "rig.yaml:3:7: key 'base' must be a list of mappings"));

  YamlMap empty;
  ConfigErrors empty_errors;
  EXPECT_EQ(empty.Where(), "");
  EXPECT_FALSE(empty.Has("x"));
  EXPECT_TRUE(empty.Keys().empty());
  EXPECT_FALSE(empty.Get("x", &v, &empty_errors, true));
  std::string p;
  EXPECT_FALSE(empty.GetPath("x", &p, &empty_errors, true));
  empty.CheckUnknownKeys(&empty_errors);
  EXPECT_EQ(empty_errors.size(), 2u);

  std::string error;
  EXPECT_FALSE(YamlMap::LoadString("a: 1", "x.yaml", nullptr, &error));
  EXPECT_FALSE(YamlMap::LoadString("{{{{", "x.yaml", &map, nullptr));
}

TEST(EditDistanceTest, Values) {
  EXPECT_EQ(EditDistance("", ""), 0);
  EXPECT_EQ(EditDistance("abc", ""), 3);
  EXPECT_EQ(EditDistance("kitten", "sitting"), 3);
  EXPECT_EQ(EditDistance("stifness", "stiffness"), 1);
  EXPECT_EQ(EditDistance("Mass_KG", "mass_kg"), 0);
  EXPECT_EQ(EditDistance("lbgfs", "lbfgs"), 2);
  // Symmetric, and the row kept on the heap for long strings gives the same numbers.
  EXPECT_EQ(EditDistance("sitting", "kitten"), 3);
  const std::string long_a(300, 'a');
  std::string long_b = long_a;
  long_b[10] = 'b';
  long_b.push_back('c');
  EXPECT_EQ(EditDistance(long_a, long_b), 2);
  EXPECT_EQ(EditDistance(long_b, long_a), 2);
  // A limit: within it the exact distance, over it any value over it.
  EXPECT_EQ(EditDistance("kitten", "sitting", 3), 3);
  EXPECT_GT(EditDistance("kitten", "sitting", 2), 2);
  EXPECT_GT(EditDistance("abcdef", "uvwxyz", 1), 1);
  EXPECT_EQ(EditDistance("stifness", "stiffness", 1), 1);
  EXPECT_GT(EditDistance(long_a, std::string(300, 'z'), 5), 5);
}

TEST(ConfigErrorsTest, CollectsAndMerges) {
  ConfigErrors a, b;
  EXPECT_TRUE(a.empty());
  EXPECT_EQ(a.ToString(), "");
  a.Add("one");
  b.Add("two");
  b.Add("three");
  a.Merge(b);
  EXPECT_EQ(a.size(), 3u);
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a.ToString(), "one\ntwo\nthree");
}

}  // namespace
}  // namespace bearingcal
