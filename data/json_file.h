// JSON files read back: the batch runner's item.json and the reports a batch summarises.
#ifndef BEARINGCAL_DATA_JSON_FILE_H_
#define BEARINGCAL_DATA_JSON_FILE_H_

#include <string>

#include "nlohmann/json.hpp"

namespace bearingcal {

// A JSON file read and parsed; false if it is not a regular readable file (never a FIFO, which
// would block, or a device) or not JSON.
bool ReadJsonFile(const std::string& path, nlohmann::json* out);

}  // namespace bearingcal

#endif  // BEARINGCAL_DATA_JSON_FILE_H_
