#include "data/json_file.h"

#include <exception>
#include <fstream>

#include "data/file_util.h"

namespace bearingcal {

bool ReadJsonFile(const std::string& path, nlohmann::json* out) {
  if (!InputFileProblem(path).empty()) return false;
  std::ifstream in(path);
  if (!in) return false;
  try {
    *out = nlohmann::json::parse(in);
  } catch (const std::exception&) {
    return false;
  }
  return true;
}

}  // namespace bearingcal
