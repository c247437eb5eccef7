// Small string helpers shared by the layers (header-only, base/ is the lowest layer).
#ifndef BEARINGCAL_BASE_STRINGS_H_
#define BEARINGCAL_BASE_STRINGS_H_

#include <cstdio>
#include <string>
#include <vector>

namespace bearingcal {

// The parts joined with `sep` between them; empty parts at the start are skipped.
inline std::string Join(const std::vector<std::string>& parts, const std::string& sep) {
  std::string s;
  for (const std::string& x : parts) s += (s.empty() ? "" : sep) + x;
  return s;
}

// `v` with exactly `digits` digits after the point ("%.*f").
inline std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

}  // namespace bearingcal

#endif  // BEARINGCAL_BASE_STRINGS_H_
