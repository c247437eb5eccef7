// Seed corpora for the fuzz targets, made from the real records (nothing of them is committed):
//   make_fuzz_seeds DATA_DIR OUT_DIR
// For every DATA_DIR/*.mat: OUT_DIR/mat/<rec>.mat, the first 512 samples of its DE and FE channels
// with its RPM in the CWRU layout (and one with the rate stored, as simulate writes), and
// OUT_DIR/csv/<rec>, a CSV cut of the same samples with its sidecar after a NUL byte (the input
// format of fuzz_csv). scripts/fuzz.sh adds the leading bytes of each real file and the shipped
// YAML configs.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "data/mat_io.h"
#include "data/recording.h"

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  using namespace bearingcal;
  if (argc != 3) {
    std::cerr << "usage: make_fuzz_seeds DATA_DIR OUT_DIR\n";
    return 2;
  }
  const fs::path out = argv[2];
  fs::create_directories(out / "mat");
  fs::create_directories(out / "csv");
  int made = 0;
  for (const auto& entry : fs::directory_iterator(argv[1])) {
    if (entry.path().extension() != ".mat") continue;
    Recording de, fe;
    ReadOptions o;
    std::string error;
    if (!ReadRecording(entry.path().string(), o, &de, &error)) {
      std::cerr << "make_fuzz_seeds: skipping " << entry.path() << ": " << error << "\n";
      continue;
    }
    o.channel = "FE";
    const bool have_fe = ReadRecording(entry.path().string(), o, &fe, &error);
    const size_t n = std::min<size_t>(512, de.samples.size());
    const std::vector<double> cut(de.samples.begin(), de.samples.begin() + n);
    std::vector<CwruChannel> extra;
    if (have_fe) extra.push_back({kCwruFanEndSuffix, {fe.samples.begin(), fe.samples.begin() + n}});
    const std::string stem = entry.path().stem().string();
    if (!WriteCwruStyleMat((out / "mat" / (stem + ".mat")).string(), de.record, cut, extra, de.rpm,
                           &error) ||
        !WriteCwruStyleMat((out / "mat" / (stem + "_rate.mat")).string(), de.record, cut, {},
                           de.rpm, de.fs_hz, &error)) {
      std::cerr << "make_fuzz_seeds: " << error << "\n";
      return 1;
    }
    std::ostringstream csv;
    csv << "time_s,accel_g\n";
    for (size_t i = 0; i < n; ++i) csv << i / de.fs_hz << "," << cut[i] << "\n";
    std::ofstream f(out / "csv" / stem, std::ios::binary);
    f << csv.str() << '\0' << "fs_hz: " << de.fs_hz << "\nrpm: " << de.rpm << "\nunit: g\n";
    ++made;
  }
  std::cout << "make_fuzz_seeds: " << made << " records cut into " << out << "\n";
  return made > 0 ? 0 : 1;
}
