// The one error helper of the library: bad input is a returned false with a message for the user
// (file, field, fix); a broken invariant is a bug and fails a CHECK instead (glog, through Ceres).
//
//   if (rate <= 0) return Fail(error, path + ": the sampling rate must be positive");
//
// base/ is the lowest layer: header-only helpers that every other layer may include.
#ifndef BEARINGCAL_BASE_ERROR_H_
#define BEARINGCAL_BASE_ERROR_H_

#include <string>

namespace bearingcal {

// Sets *error to `message` (when error is not null) and returns false.
inline bool Fail(std::string* error, const std::string& message) {
  if (error != nullptr) *error = message;
  return false;
}

}  // namespace bearingcal

#endif  // BEARINGCAL_BASE_ERROR_H_
