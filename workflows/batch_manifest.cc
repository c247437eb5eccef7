#include "workflows/batch_manifest.h"

#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "base/strings.h"
#include "data/file_util.h"
#include "data/yaml_config.h"

#ifndef BEARINGCAL_DEFAULT_DATA_DIR
#define BEARINGCAL_DEFAULT_DATA_DIR "../shared/data/cwru"
#endif

namespace bearingcal {
namespace {

const std::vector<std::string> kKinds = {"calibrate", "twin", "simulate", "diagnose"};

// Which keys each kind takes (besides name and kind).
const std::map<std::string, std::set<std::string>>& KindKeys() {
  static const std::map<std::string, std::set<std::string>> kKeys = {
      {"calibrate", {"config", "record", "channel"}},
      {"twin", {"config"}},
      {"simulate", {"config", "duration_s"}},
      {"diagnose", {"record", "channel", "bearing", "band", "rpm", "fs_hz"}},
  };
  return kKeys;
}

const std::map<std::string, std::string> kPathDefaults = {
    {"BEARINGCAL_DATA_DIR", BEARINGCAL_DEFAULT_DATA_DIR}};

// Reads the item keys present in `m` into *item (absent keys keep what *item holds); records in
// *given which were present.
void ReadItemKeys(YamlMap& m, BatchItem* item, std::set<std::string>* given, ConfigErrors* errors) {
  const auto note = [&](const char* key, bool ok) {
    if (ok) given->insert(key);
  };
  note("kind", m.GetChoice("kind", kKinds, &item->kind, errors, false));
  note("config", m.GetPath("config", &item->config, errors, false, kPathDefaults));
  note("record", m.GetPath("record", &item->record, errors, false, kPathDefaults));
  note("channel", m.GetChoice("channel", {"DE", "FE", "BA"}, &item->channel, errors, false));
  note("bearing", m.GetPath("bearing", &item->bearing, errors, false, kPathDefaults));
  note("band", m.Get("band", &item->band, errors, false,
                     "protrugram, kurtogram or LO:HI in Hz, e.g. band: 2000:4500"));
  const double kInf = std::numeric_limits<double>::infinity();
  note("rpm", m.GetInRange("rpm", &item->rpm, 0.0, 1e5, true, "rpm", errors, false));
  note("fs_hz", m.GetInRange("fs_hz", &item->fs_hz, 0.0, kInf, true, "Hz", errors, false));
  note("duration_s",
       m.GetInRange("duration_s", &item->duration_s, 0.0, 3600.0, true, "s", errors, false));
}

bool SafeName(const std::string& name) {
  if (name.empty() || name.size() > 120 || !std::isalnum(static_cast<unsigned char>(name[0]))) {
    return false;
  }
  for (char c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '_' && c != '-') {
      return false;
    }
  }
  return true;
}

}  // namespace

bool LoadBatchManifest(const std::string& path, BatchManifest* manifest, std::string* error) {
  YamlMap top;
  if (!YamlMap::LoadFile(path, &top, error)) return false;
  ConfigErrors errors;
  BatchItem defaults;
  std::set<std::string> default_keys;
  YamlMap d;
  if (top.GetMap("defaults", &d, &errors, false)) {
    ReadItemKeys(d, &defaults, &default_keys, &errors);
    d.CheckUnknownKeys(&errors);
  }
  std::vector<YamlMap> entries;
  BatchManifest m;
  m.path = path;
  std::set<std::string> names;
  if (top.GetMapList("items", &entries, &errors, true) || !entries.empty()) {
    if (entries.empty()) {
      errors.Add(top.Where("items") + ": 'items' is empty; list at least one {name, kind, ...}");
    }
    for (YamlMap& e : entries) {
      BatchItem item = defaults;
      item.where = e.Where("");
      std::set<std::string> given;
      e.Get("name", &item.name, &errors, true, "the item's folder name, e.g. name: r130");
      ReadItemKeys(e, &item, &given, &errors);
      e.CheckUnknownKeys(&errors);
      if (!item.name.empty() && !SafeName(item.name)) {
        errors.Add(e.Where("name") + ": " + e.FullKey("name") + " = '" + item.name +
                   "' is not a folder name: use letters, digits, '.', '_' and '-', starting "
                   "with a letter or digit");
      } else if (!item.name.empty() && !names.insert(item.name).second) {
        errors.Add(e.Where("name") + ": " + e.FullKey("name") + " = '" + item.name +
                   "' is used by an earlier item; names must be unique");
      }
      if (item.kind.empty()) {
        errors.Add(item.where + ": " + e.FullKey("kind") +
                   " is missing (calibrate, twin, simulate or diagnose; or set defaults.kind)");
        continue;
      }
      const std::set<std::string>& keys = KindKeys().at(item.kind);
      for (const std::string& k : given) {
        if (k != "kind" && keys.count(k) == 0) {
          errors.Add(e.Where(k) + ": " + e.FullKey(k) + " does not apply to a " + item.kind +
                     " item (it takes " + Join({keys.begin(), keys.end()}, ", ") + ")");
        }
      }
      const auto need = [&](const std::string& key, const std::string& value, const char* hint) {
        if (value.empty()) {
          errors.Add(item.where + ": " + e.FullKey(key) + " is required for a " + item.kind +
                     " item (" + hint + ")");
        }
      };
      if (item.kind == "diagnose") {
        need("record", item.record, "the recording, e.g. record: ${BEARINGCAL_DATA_DIR}/130.mat");
        need("bearing", item.bearing, "e.g. bearing: ../bearings/skf6205.yaml");
      } else {
        need("config", item.config, "e.g. config: ../calibrations/calibrate_131.yaml");
      }
      if (item.kind == "calibrate" && item.record.empty() && !item.channel.empty()) {
        errors.Add(item.where + ": " + e.FullKey("channel") + " applies to a calibrate item only "
                   "with its 'record' (otherwise the config's records say their channel)");
      }
      // Defaults that do not apply to this kind are dropped, not passed on.
      if (keys.count("record") == 0) item.record.clear();
      if (keys.count("channel") == 0) item.channel.clear();
      if (keys.count("bearing") == 0) item.bearing.clear();
      if (keys.count("band") == 0) item.band.clear();
      if (keys.count("config") == 0) item.config.clear();
      if (keys.count("duration_s") == 0) item.duration_s = 0;
      if (keys.count("rpm") == 0) item.rpm = 0;
      if (keys.count("fs_hz") == 0) item.fs_hz = 0;
      // An item's files may not exist yet (the item then fails on its own), but one that
      // exists and cannot be read is refused here, before any item runs: a directory, a FIFO
      // (reading its config for the fingerprint would block), a device, no read permission.
      for (const auto& [key, value] :
           {std::pair<const char*, const std::string*>{"config", &item.config},
            {"record", &item.record},
            {"bearing", &item.bearing}}) {
        bool missing = false;
        const std::string problem = value->empty() ? "" : InputFileProblem(*value, &missing);
        if (!missing && !problem.empty()) {
          errors.Add((given.count(key) ? e.Where(key) + ": " + e.FullKey(key)
                                       : d.Where(key) + ": " + d.FullKey(key)) +
                     " = " + QuotePath(*value) + " cannot be read: " + problem);
        }
      }
      m.items.push_back(item);
    }
  }
  top.CheckUnknownKeys(&errors);
  if (!errors.empty()) {
    *error = errors.ToString();
    return false;
  }
  *manifest = std::move(m);
  return true;
}

bool ParseShard(const std::string& spec, int* index, int* count, std::string* error) {
  if (spec.empty()) {
    *index = *count = 1;
    return true;
  }
  int i = 0, n = 0;
  char tail = 0;
  if (std::sscanf(spec.c_str(), "%d/%d%c", &i, &n, &tail) != 2 || n < 1 || n > 100000 || i < 1 ||
      i > n) {
    *error = "option shard='" + spec + "' must be I/N with 1 <= I <= N (e.g. option shard=2/8; in a "
             "Slurm array: option shard=${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT} with "
             "sbatch --array=1-N)";
    return false;
  }
  *index = i;
  *count = n;
  return true;
}

std::vector<size_t> ShardItems(size_t num_items, int index, int count) {
  std::vector<size_t> out;
  for (size_t i = 0; i < num_items; ++i) {
    if (static_cast<int>(i % static_cast<size_t>(count)) == index - 1) out.push_back(i);
  }
  return out;
}

}  // namespace bearingcal
