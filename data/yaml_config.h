// Strict reading of YAML config files (bearing, rig and run configs).
//
// Every config loader reads its file through YamlMap so that a bad config always produces a
// message naming the file, the line, the key and the fix: there are no silent defaults and no
// exceptions. Problems are collected in a ConfigErrors so the user sees all of them at once,
// not one per run.
//
// What a YamlMap checks:
//   - the file exists, is valid YAML, holds a single document whose top level is a mapping;
//   - every key read has the right type: numbers are finite (.nan and .inf are rejected),
//     integers are integral (3.0 is accepted as 3, 3.5 is not), booleans are YAML booleans
//     (true/false, yes/no, on/off, y/n in lower, Title or UPPER case), a key with no value
//     ("mass_kg:") is an error, not a default;
//   - physical quantities lie in their range (GetInRange) and lengths carry their unit in the
//     key name (GetLength: clearance_um, clearance_mm, clearance_in or clearance_m);
//   - a key given twice in one map is reported with both lines (yaml-cpp keeps the first);
//   - every key that the loader never read is reported with a "did you mean" (CheckUnknownKeys).
//
// Message format: "FILE:LINE:COL: ..." with 1-based line and column (just "FILE:LINE: ..." for a
// missing key, located at the map that should contain it). Keys are named by their dotted path
// from the top of the file: 'rig.shaft.mass_kg', 'bearings[1].name'.
//
// Example:
//   const double kInf = std::numeric_limits<double>::infinity();
//   YamlMap top;
//   std::string error;
//   if (!YamlMap::LoadFile("configs/rigs/cwru.yaml", &top, &error)) return Fail(error);
//   ConfigErrors errors;
//   YamlMap shaft;
//   double mass_kg = 0.0, clearance_m = 0.0;
//   std::string solver = "lbfgs", record;
//   if (top.GetMap("shaft", &shaft, &errors, /*required=*/true)) {
//     shaft.GetInRange("mass_kg", &mass_kg, 0.0, kInf, /*lo_exclusive=*/true, "kg", &errors,
//                      /*required=*/true, "the rotor mass, e.g. mass_kg: 2.5");
//     shaft.CheckUnknownKeys(&errors);
//   }
//   top.GetLength("clearance", &clearance_m, 0.0, 1e-3, false, &errors, /*required=*/true);
//   top.GetChoice("solver", {"lbfgs", "levenberg_marquardt"}, &solver, &errors, false);
//   top.GetPath("record", &record, &errors, true,
//               {{"BEARINGCAL_DATA_DIR", BEARINGCAL_DEFAULT_DATA_DIR}});
//   top.CheckUnknownKeys(&errors);
//   if (!errors.empty()) return Fail(errors.ToString());
//
// A YamlMap is a cheap handle: copies refer to the same YAML node and share the record of which
// keys were read, so a loader may pass maps around by value. Asking twice for the same child map
// (GetMap or GetMapList) also shares that child's record. Not thread-safe.
#ifndef BEARINGCAL_DATA_YAML_CONFIG_H_
#define BEARINGCAL_DATA_YAML_CONFIG_H_

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace bearingcal {

// Collects every problem found in a config, so a user sees all of them at once.
class ConfigErrors {
 public:
  // Appends one message (it should already name the file and line).
  void Add(std::string message);
  // Appends every message of `other`, in order.
  void Merge(const ConfigErrors& other);
  bool empty() const { return messages_.empty(); }
  size_t size() const { return messages_.size(); }
  const std::vector<std::string>& messages() const { return messages_; }
  // The messages, one per line, joined by '\n' (no trailing newline).
  std::string ToString() const;

 private:
  std::vector<std::string> messages_;
};

// A view of one YAML mapping of one file, that records which keys were read.
//
// Every Get* function takes the key name (not the dotted path), an error sink, whether the key is
// required and, for most, a hint that is appended to its messages in parentheses: say what the
// key means and give an example, e.g. "the rotor mass, e.g. mass_kg: 2.5". When a key is
// absent and optional the output is left untouched (so it keeps the caller's default) and the
// function returns false without an error. The functions return true exactly when a valid value
// was stored. A null `errors` is allowed (messages are dropped). No function throws.
// The largest config text the loaders take (bytes): anything longer is refused before yaml-cpp
// parses it, so that a file under 1 MiB is read or refused within the readers' budget
// (docs/errors.md, "Resource limits").
inline constexpr size_t kMaxConfigBytes = 64 * 1024;

class YamlMap {
 public:
  // An empty mapping with no file name; every required read reports a missing key.
  YamlMap();
  YamlMap(const YamlMap& other);
  YamlMap& operator=(const YamlMap& other);
  ~YamlMap();

  // Parses `path`; the top level must be a mapping. On failure returns false and *error names the
  // file, and the line and column for syntax errors ("FILE:LINE:COL: YAML syntax error: ...").
  // Rejected: a missing or unreadable file, a directory, invalid YAML, an empty (or comment-only)
  // file, several YAML documents in one file, a top level that is a list or a single value.
  static bool LoadFile(const std::string& path, YamlMap* out, std::string* error);
  // As LoadFile, for YAML text; `pretend_path` is used as the file name in messages and as the
  // base for relative paths (GetPath).
  static bool LoadString(const std::string& text, const std::string& pretend_path, YamlMap* out,
                         std::string* error);

  const std::string& file() const { return file_; }
  // Dotted path of this map from the top ("" at top, "rig.shaft" below, "bearings[0]" in a list).
  const std::string& key_path() const { return key_path_; }
  // The dotted path of `key` in this map: "rig.shaft" + "mass_kg" -> "rig.shaft.mass_kg".
  std::string FullKey(const std::string& key) const;

  // Whether `key` appears in this map. Does not mark it as read, but records that it was asked
  // about (for the "did you mean" of CheckUnknownKeys).
  bool Has(const std::string& key) const;
  // The keys of this map in file order, each once.
  std::vector<std::string> Keys() const;
  // "FILE:LINE:COL" of a key (1-based line and column), or of the map itself when key is empty or
  // absent. The map itself is located at the key that introduced it (the list item for an element
  // of GetMapList, the first key for the top level).
  std::string Where(const std::string& key = "") const;

  // Typed reads; each marks the key as read. Required and missing:
  //   "FILE:LINE: missing required key 'rig.shaft.mass_kg' (<hint>)"
  // where LINE is that of the map; without a hint the fix is spelt out ("add 'mass_kg: <number>'
  // under 'rig.shaft'"). Wrong type, at the value:
  //   "FILE:LINE:COL: key 'rig.shaft.mass_kg' must be a number (got 'abc')"
  // Numbers must be finite. Quoted scalars are accepted if their text has the right form.
  bool Get(const std::string& key, double* value, ConfigErrors* errors, bool required,
           const std::string& hint = "");
  // An integer; an integral number such as 3.0 or 1e3 is accepted, 3.5 is not, nor is a value
  // outside the range of int.
  bool Get(const std::string& key, int* value, ConfigErrors* errors, bool required,
           const std::string& hint = "");
  // A YAML boolean: true/false, yes/no, on/off, y/n (lower, Title or UPPER case). 0 and 1 are not.
  bool Get(const std::string& key, bool* value, ConfigErrors* errors, bool required,
           const std::string& hint = "");
  // Any scalar, as written (a number is taken as its text). Lists, maps and no value are errors;
  // an explicitly empty string ('') is accepted.
  bool Get(const std::string& key, std::string* value, ConfigErrors* errors, bool required,
           const std::string& hint = "");
  // A list of finite numbers, block or flow ([1, 2.5, 3]); each bad element is reported as
  // 'key[i]' at its own line. On any error *value is untouched.
  bool Get(const std::string& key, std::vector<double>* value, ConfigErrors* errors, bool required,
           const std::string& hint = "");

  // A number that must lie in [lo, hi] (pass ±infinity for open ends; `lo_exclusive` excludes
  // lo), with a unit for messages, e.g. for lo = 0 exclusive, hi = inf, unit "kg":
  //   "FILE:LINE:COL: key 'rig.shaft.mass_kg' = -3 is unphysical: must be positive, i.e. in
  //    (0, inf] kg"
  // ("must be non-negative" for lo = 0 inclusive, "must be in [1, 10] kg" otherwise). An
  // out-of-range value is not stored.
  bool GetInRange(const std::string& key, double* value, double lo, double hi, bool lo_exclusive,
                  const std::string& unit, ConfigErrors* errors, bool required,
                  const std::string& hint = "");

  // One of a fixed set of strings (exact, case-sensitive match). The error lists the allowed
  // values and adds "did you mean 'x'?" when one is close (edit distance, ignoring case).
  bool GetChoice(const std::string& key, const std::vector<std::string>& allowed,
                 std::string* value, ConfigErrors* errors, bool required,
                 const std::string& hint = "");

  // A length given with its unit in the key name: exactly one of stem_m, stem_mm, stem_um, stem_in
  // may appear ("clearance_um: 5" -> 5e-6 m). Stores meters, converted exactly from the decimal
  // text (0.007 in -> 1.778e-4 m, the double nearest to 0.0001778). Two spellings at once is an
  // error naming both lines; none and required is an error that lists the accepted spellings.
  // The value is range-checked in meters as in GetInRange, with the bounds shown in the unit the
  // user wrote.
  bool GetLength(const std::string& stem, double* meters, double lo_m, double hi_m,
                 bool lo_exclusive, ConfigErrors* errors, bool required,
                 const std::string& hint = "");

  // A nested mapping; *child gets key_path "parent.key". Missing and required -> error; present
  // but not a mapping (including no value) -> error.
  bool GetMap(const std::string& key, YamlMap* child, ConfigErrors* errors, bool required);
  // A list of mappings; element i gets key_path "parent.key[i]" and is located at its list item.
  // An empty list is valid. Elements that are not mappings are each reported; the valid ones are
  // still stored (so they can be checked too) but the function then returns false.
  bool GetMapList(const std::string& key, std::vector<YamlMap>* children, ConfigErrors* errors,
                  bool required);

  // Every key of this map that was never read is an error:
  //   "FILE:LINE:COL: unknown key 'rig.shaft.stifness' (did you mean 'stiffness_n_per_m'?)"
  // The suggestion is the closest key this map read or was asked about (present or not), by edit
  // distance ignoring case, either to the whole candidate or to one of its '_'-delimited leading
  // parts (so "stifness" finds "stiffness_n_per_m"), when that distance is at most
  // max(2, length / 3) of the unknown key; a bare length stem ("clearance") is told to add its
  // unit. Otherwise the message lists the accepted keys. Does not recurse: call it on each child
  // map too.
  void CheckUnknownKeys(ConfigErrors* errors) const;

  // Resolves a path value found in this file: ${VAR} and $VAR are expanded from the environment,
  // then from `defaults` (e.g. {{"BEARINGCAL_DATA_DIR", BEARINGCAL_DEFAULT_DATA_DIR}}); a variable
  // set in neither is an error naming it. A leading "~/" is $HOME. Relative paths are resolved
  // against the directory of this file; the result is absolute and lexically normalised. The
  // path is not required to exist.
  bool GetPath(const std::string& key, std::string* path, ConfigErrors* errors, bool required,
               const std::map<std::string, std::string>& defaults = {});

 private:
  struct Record;  // Read and asked-about keys, shared by copies.
  struct Entry;   // One key found in the map.

  YamlMap(YAML::Node node, std::string file, std::string key_path, int line, int column,
          std::shared_ptr<Record> record);
  static bool LoadText(const std::string& text, const std::string& path, YamlMap* out,
                       std::string* error);

  // Looks `key` up, records the query, and on a hit marks it read and reports duplicates and a
  // missing value. Returns true with *entry filled when there is a value to convert.
  bool Lookup(const std::string& key, const char* expected, ConfigErrors* errors, bool required,
              const std::string& hint, Entry* entry);
  bool Find(const std::string& key, Entry* entry) const;
  void NoteQueried(const std::string& key) const;
  std::string MapLine() const;
  bool ReadNumber(const std::string& key, double* value, std::string* text, ConfigErrors* errors,
                  bool required, const std::string& hint, Entry* entry);

  YAML::Node node_;
  std::string file_;
  std::string key_path_;
  int line_ = -1;  // 0-based position of the map (see Where), -1 when unknown.
  int column_ = -1;
  std::shared_ptr<Record> record_;
};

// While an object of this class lives, YamlMap::LoadFile and LoadString on the same thread keep
// the texts they parse into a mapping (the last 8, each up to 8 KiB) and give a text they saw
// before, under the same path and with the same bytes, the tree they parsed then instead of
// parsing it again; every load still gets its own record of read keys, so the unknown-key check
// is the same. For a program that gives one file to several loaders, or whose configs include the
// same run config, bearing and rig (the fuzz target of the loaders parsed each input and its
// includes 5-10 times). Scopes nest; the kept trees are freed when the outermost one ends. Not
// copyable; open and close it on one thread.
class YamlParseCacheScope {
 public:
  YamlParseCacheScope();
  ~YamlParseCacheScope();
  YamlParseCacheScope(const YamlParseCacheScope&) = delete;
  YamlParseCacheScope& operator=(const YamlParseCacheScope&) = delete;
};

// Edit (Levenshtein) distance, ignoring ASCII case. With `limit`, a distance over `limit` may be
// returned as any value over it (the computation stops once every path is longer): the key
// suggestions only want candidates within a threshold.
int EditDistance(std::string_view a, std::string_view b,
                 int limit = std::numeric_limits<int>::max());

// Expands ${VAR} and $VAR (VAR = letter or '_', then letters, digits, '_') in `text` using the
// environment, then `defaults`; a variable set to the empty string counts as unset. "$$" is a
// literal '$', and a '$' not followed by a name or '{' is kept as is. Returns false with *error
// naming every unset variable ("environment variable 'FOO' is not set") or describing a
// malformed "${" reference; *out is then untouched.
bool ExpandEnvironment(const std::string& text, const std::map<std::string, std::string>& defaults,
                       std::string* out, std::string* error);

}  // namespace bearingcal

#endif  // BEARINGCAL_DATA_YAML_CONFIG_H_
