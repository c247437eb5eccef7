// `bearingcal compare --config=COMPARISON.yaml --out_dir=DIR`: fits every variant of a model
// comparison (workflows/model_comparison.h) and writes DIR/compare.json and DIR/compare.md.
// Exit codes as app/commands.h: 0 every variant ran (whatever its status: the table says it),
// 2 a bad comparison file, 4 DIR cannot be written.
#ifndef BEARINGCAL_APP_COMPARE_COMMAND_H_
#define BEARINGCAL_APP_COMPARE_COMMAND_H_

#include <ostream>
#include <string>

namespace bearingcal {

struct CompareArgs {
  std::string config, out_dir;
  bool quiet = false;
};
int RunCompare(const CompareArgs& args, std::ostream& out, std::ostream& err);

}  // namespace bearingcal

#endif  // BEARINGCAL_APP_COMPARE_COMMAND_H_
