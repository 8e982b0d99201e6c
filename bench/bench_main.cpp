// starcal_bench: every timed row in one binary (so that ratios are
// taken within one run). Besides Google Benchmark's own flags:
//   --starcal_out_dir=DIR   write DIR/table_{f64,f32,fixed}.bin (the tables the
//                           callgrind drivers load) and DIR/accuracy.json
//                           (validation 3σ of every model) before timing.
#include <benchmark/benchmark.h>

#include <cstring>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "fixture.hpp"

int main(int argc, char** argv) {
  std::string out_dir;
  std::vector<char*> args;
  for (int k = 0; k < argc; ++k) {
    constexpr const char* kFlag = "--starcal_out_dir=";
    if (std::strncmp(argv[k], kFlag, std::strlen(kFlag)) == 0) {
      out_dir = argv[k] + std::strlen(kFlag);
    } else {
      args.push_back(argv[k]);
    }
  }
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;

  const starcal::bench::BenchData& d = starcal::bench::bench_data();  // fit everything once, up front
  std::cerr << "starcal_bench: accuracy on the validation set:\n" << d.accuracy.dump(2) << "\n";
  if (!out_dir.empty()) {
    static const char* kNames[3] = {"f64", "f32", "fixed"};
    for (int k = 0; k < 3; ++k) {
      std::ofstream f(out_dir + "/table_" + kNames[k] + ".bin", std::ios::binary);
      f.write(reinterpret_cast<const char*>(d.tables[static_cast<std::size_t>(k)].data()),
              static_cast<std::streamsize>(d.tables[static_cast<std::size_t>(k)].size()));
      if (!f) {
        std::cerr << "starcal_bench: cannot write tables into " << out_dir << "\n";
        return 1;
      }
    }
    std::ofstream a(out_dir + "/accuracy.json");
    a << d.accuracy.dump(2) << "\n";
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
