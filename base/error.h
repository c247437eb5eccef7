// The one error helper of the library: bad input is a returned false with a message for the user
// (file, field, fix); a broken invariant is a bug and fails a CHECK instead (glog, through Ceres).
//
//   if (rate <= 0) return Fail(error, path + ": the sampling rate must be positive");
//
// A message that tells the caller to set one of its options names it "option NAME", NAME being
// the field of the options struct (ReadOptions::fs_hz -> "option fs_hz=RATE"); that is also the
// Python keyword and the command-line flag without its dashes. Front ends put their own spelling
// in its place: the CLI shows "--fs_hz=RATE" (app/commands.cc, InFlagWords). Library code never
// writes a flag.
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

// "option NAME", the library's way of naming an option of its caller (see above).
inline std::string OptionName(const std::string& name) { return "option " + name; }

}  // namespace bearingcal

#endif  // BEARINGCAL_BASE_ERROR_H_
