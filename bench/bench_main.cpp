// starcal_bench: every timed row in one binary (so that ratios are
// taken within one run). Besides Google Benchmark's own flags:
//   --starcal_out_dir=DIR   write DIR/table_{f64,f32,fixed}.bin (the tables the
//                           callgrind drivers load), the same tables with an
//                           S-curve block as DIR/table_scurve_{f64,f32,fixed}.bin,
//                           with a star-weight block as DIR/table_sigma_{f64,f32,fixed}.bin,
//                           and DIR/accuracy.json (validation 3σ of every
//                           model) before timing.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "fixture.hpp"
#include "starcal/common/scurve_model.hpp"
#include "starcal/common/table_encoder.hpp"
#include "starcal/common/table_sigma_encoder.hpp"

namespace {

/// A known pixel-phase correction (12 bins, about 0.05 px, sawtooth-like),
/// added to a table as an S-curve block: what the S-curve step costs does
/// not depend on its values.
std::vector<std::uint8_t> with_scurve(std::vector<std::uint8_t> bytes, double w, double h) {
  starcal::common::ScurveModel m;
  m.bins = 12;
  m.centre_x_px = (w - 1.0) / 2.0;
  m.centre_y_px = (h - 1.0) / 2.0;
  m.inv_radius2 = 4.0 / (w * w + h * h);
  for (std::size_t k = 0; k < m.bins; ++k) {
    const double p = static_cast<double>(k) / m.bins;
    const double shape = -(std::sin(2.0 * M_PI * p) + 0.3 * std::sin(4.0 * M_PI * p));
    m.x_base[k] = 0.05 * shape;
    m.x_slope[k] = 0.025 * shape;
    m.y_base[k] = 0.04 * shape;
    m.y_slope[k] = 0.02 * shape;
  }
  std::size_t size = bytes.size();
  bytes.resize(size + 4096u);
  if (starcal::common::append_scurve_block(bytes.data(), size, bytes.size(), m) != starcal::common::EncodeError::kNone) {
    return {};
  }
  bytes.resize(size);
  return bytes;
}

/// The table with a star-weight block (σ varying from cell to cell): what
/// the σ lookup costs per star does not depend on its values.
std::vector<std::uint8_t> with_sigma(std::vector<std::uint8_t> bytes) {
  const std::size_t cells = static_cast<std::size_t>(starcal::common::get_u16(bytes.data() + starcal::common::hdr::kNx) - 1) *
                            static_cast<std::size_t>(starcal::common::get_u16(bytes.data() + starcal::common::hdr::kNy) - 1);
  std::vector<double> sx(cells), sy(cells);
  for (std::size_t c = 0; c < cells; ++c) {
    sx[c] = 1.0 + 0.01 * static_cast<double>(c);
    sy[c] = 1.2 + 0.01 * static_cast<double>(c);
  }
  std::size_t size = bytes.size();
  bytes.resize(size + starcal::common::sigma_block_size(cells));
  if (starcal::common::append_sigma_block(bytes.data(), size, bytes.size(), sx.data(), sy.data()) !=
      starcal::common::EncodeError::kNone) {
    return {};
  }
  bytes.resize(size);
  return bytes;
}

}  // namespace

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
    for (int k = 0; k < 3; ++k) {
      const auto& t = d.tables[static_cast<std::size_t>(k)];
      const auto sb = with_scurve(t, starcal::common::get_u16(t.data() + starcal::common::hdr::kDetWidth),
                                  starcal::common::get_u16(t.data() + starcal::common::hdr::kDetHeight));
      std::ofstream f(out_dir + "/table_scurve_" + kNames[k] + ".bin", std::ios::binary);
      f.write(reinterpret_cast<const char*>(sb.data()), static_cast<std::streamsize>(sb.size()));
      if (sb.empty() || !f) {
        std::cerr << "starcal_bench: cannot write the S-curve tables into " << out_dir << "\n";
        return 1;
      }
    }
    for (int k = 0; k < 3; ++k) {
      const auto sb = with_sigma(d.tables[static_cast<std::size_t>(k)]);
      std::ofstream f(out_dir + "/table_sigma_" + kNames[k] + ".bin", std::ios::binary);
      f.write(reinterpret_cast<const char*>(sb.data()), static_cast<std::streamsize>(sb.size()));
      if (sb.empty() || !f) {
        std::cerr << "starcal_bench: cannot write the star-weight tables into " << out_dir << "\n";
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
