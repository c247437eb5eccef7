// Batch manifests (`bearingcal batch`; workflows/batch_runner.h documents the layout and the runner;
// docs/configs.md has every key): the items to run, each with its kind and files, and the split of
// a manifest into shards for a cluster's job array.
#ifndef BEARINGCAL_WORKFLOWS_BATCH_MANIFEST_H_
#define BEARINGCAL_WORKFLOWS_BATCH_MANIFEST_H_

#include <cstddef>
#include <string>
#include <vector>

namespace bearingcal {

struct BatchItem {
  std::string name, kind;  // kind: calibrate | twin | simulate | diagnose
  std::string config;      // absolute path (calibrate, twin, simulate)
  std::string record;      // absolute path (diagnose; calibrate: replaces the config's records)
  std::string channel, bearing, band;
  double duration_s = 0, rpm = 0, fs_hz = 0;  // 0: not given
  std::string where;                          // "MANIFEST:LINE:COL" of the entry
};

struct BatchManifest {
  std::string path;
  std::vector<BatchItem> items;
};

// Reads and validates a manifest: unknown keys (with "did you mean"), wrong types, missing name
// or kind-specific keys, keys that do not apply to the kind, duplicate or unsafe names, an empty
// item list; every problem at once, with file, line and key. Files named by items are not
// opened here: a missing one fails that item only, when it runs.
bool LoadBatchManifest(const std::string& path, BatchManifest* manifest, std::string* error);

// "I/N" with 1 ≤ I ≤ N ≤ 100000; "" is the whole manifest (1/1).
bool ParseShard(const std::string& spec, int* index, int* count, std::string* error);

// The items of shard index/count (1-based index): i with i mod count == index − 1.
std::vector<size_t> ShardItems(size_t num_items, int index, int count);

}  // namespace bearingcal

#endif  // BEARINGCAL_WORKFLOWS_BATCH_MANIFEST_H_
