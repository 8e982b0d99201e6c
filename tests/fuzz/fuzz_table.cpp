// libFuzzer target: the flight table loader (decode_table) in all three
// runtime scalars (double, float, FixedPx), and the corrector on whatever it
// accepts. Input: byte 0 is a mode, the rest is the packed table.
//   mode bit 0: re-seal the CRC after mutation (tests/support/table_seal.hpp:
//               after the body in version 1, at the declared end in version
//               2), so that the fuzzer explores the content checks behind the
//               CRC, the S-curve and temperature blocks included (a random
//               mutation almost never passes a CRC-32).
// Checks, beyond "no crash, no sanitizer report, no leak, no hang":
//  - the structural verdicts (too short, magic, version, kind, size,
//    dimensions, capacity, CRC) do not depend on the runtime scalar;
//  - a loaded table corrects probe centroids (its nodes, cell centres,
//    detector corners, off-detector and non-finite points) to a status made
//    of known flags and, whenever the status has no off-detector or
//    non-finite flag, a finite unit vector with z > 0; the same with the
//    optics of frames at temperatures below, inside and above the range.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "starcal/common/byte_order.hpp"
#include "starcal/common/crc32.hpp"
#include "starcal/common/status.hpp"
#include "starcal/common/table_layout.hpp"
#include "starcal/flight/corrector.hpp"
#include "starcal/flight/fixed_convert.hpp"
#include "starcal/flight/table_decoder.hpp"
#include "starcal/flight/frame_optics.hpp"
#include "support/table_seal.hpp"

namespace {

using namespace starcal;
using common::TableStatus;

constexpr std::size_t kCap = 24;
flight::CoefficientTable<double, kCap, kCap> g_d;
flight::CoefficientTable<float, kCap, kCap> g_f;
flight::CoefficientTable<flight::FixedPx, kCap, kCap> g_x;

[[noreturn]] void finding(const char* what, double a = 0.0, double b = 0.0) {
  std::fprintf(stderr, "fuzz_table invariant violated: %s (%.17g, %.17g)\n", what, a, b);
  __builtin_trap();
}

bool structural(TableStatus s) {
  switch (s) {
    case TableStatus::kTooShort:
    case TableStatus::kBadMagic:
    case TableStatus::kBadVersion:
    case TableStatus::kBadScalarKind:
    case TableStatus::kSizeMismatch:
    case TableStatus::kBadCrc:
    case TableStatus::kDimensionOutOfRange:
    case TableStatus::kExceedsCapacity:
      return true;
    default:
      return false;
  }
}

// Every documented bit but numerical_fault: a table that loads must never
// make the runtime give up on a finite centroid (the plausibility checks'
// promise), so that bit is a finding here too.
constexpr common::StarStatus kKnownFlags =
    static_cast<common::StarStatus>(common::kStarAllBits & ~common::kStarNumericalFault);

/// Frame temperatures (°C): far below, at and inside the usual range, far above.
constexpr double kFrameTemperatures[] = {-1000.0, -25.0, 20.0, 65.0, 1000.0};

void check_vector(double vx, double vy, double vz, common::StarStatus st, double x, double y, double tol) {
  if ((st & ~kKnownFlags) != 0u) finding("unknown status flag", st, 0);
  if ((st & (common::kStarOffDetector | common::kStarNonFinite)) != 0u) return;
  if (!std::isfinite(vx) || !std::isfinite(vy) || !std::isfinite(vz)) finding("non-finite vector on the detector", x, y);
  const double n = std::sqrt(vx * vx + vy * vy + vz * vz);
  if (std::fabs(n - 1.0) > tol) finding("vector not unit length", x, n);
  if (!(vz > 0.0)) finding("vector not in front of the sensor", x, vz);
}

template <typename Table>
void probe_points(const Table& t, std::vector<double>& xs, std::vector<double>& ys) {
  const double W = t.info.detector_width, H = t.info.detector_height;
  const double fixed_pts[][2] = {{0, 0},        {W / 2, H / 2},     {W - 0.5001, H - 0.5001}, {-0.5, -0.5},
                                 {W - 0.5, 0},  {-3, H / 3},        {W * 3, H * 3},           {-1e6, 5},
                                 {1e30, -1e30}, {W / 3, H * 0.77}};
  for (const auto& p : fixed_pts) {
    xs.push_back(p[0]);
    ys.push_back(p[1]);
  }
}

template <typename Table>
void node_points(const Table& t, std::vector<double>& xs, std::vector<double>& ys) {
  const std::size_t n = static_cast<std::size_t>(t.info.nx) * static_cast<std::size_t>(t.info.ny);
  for (std::size_t k = 0; k < n && k < 64; ++k) {
    double x, y;
    if constexpr (Table::Repr::kFixed) {
      x = t.node_x[k] / 65536.0;
      y = t.node_y[k] / 65536.0;
    } else {
      x = static_cast<double>(t.node_x[k]);
      y = static_cast<double>(t.node_y[k]);
    }
    xs.push_back(x);
    ys.push_back(y);
    xs.push_back(x + 3.25);
    ys.push_back(y + 2.5);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t mode = data[0];
  std::vector<std::uint8_t> t(data + 1, data + size);
  if ((mode & 1u) != 0u) testing::reseal(t);
  // Exact-size heap copy, so ASan sees any read past the buffer's end.
  std::uint8_t* buf = new std::uint8_t[t.size() == 0 ? 1 : t.size()];
  if (!t.empty()) std::memcpy(buf, t.data(), t.size());
  const TableStatus sd = flight::decode_table(buf, t.size(), g_d);
  const TableStatus sf = flight::decode_table(buf, t.size(), g_f);
  const TableStatus sx = flight::decode_table(buf, t.size(), g_x);
  delete[] buf;
  if (structural(sd) || structural(sf) || structural(sx)) {
    if (!(sd == sf && sf == sx)) finding("structural verdict depends on the runtime scalar", double(sd), double(sx));
  }

  std::vector<double> xs, ys;
  if (sd == TableStatus::kOk) {
    probe_points(g_d, xs, ys);
    node_points(g_d, xs, ys);
    for (std::size_t k = 0; k < xs.size(); ++k) {
      const auto r = flight::correct_star(g_d, xs[k], ys[k]);
      check_vector(r.v.x, r.v.y, r.v.z, r.status, xs[k], ys[k], 1e-9);
    }
    for (double tc : kFrameTemperatures) {
      flight::FrameOptics<double> o;
      if (flight::optics_at(g_d, tc, o) != TableStatus::kOk) finding("frame optics refused", tc);
      for (std::size_t k = 0; k < xs.size(); ++k) {
        const auto q = flight::correct_star(g_d, o, xs[k], ys[k]);
        check_vector(q.v.x, q.v.y, q.v.z, q.status, xs[k], ys[k], 1e-9);
      }
    }
    const auto r = flight::correct_star(g_d, std::nan(""), 1.0);
    if ((r.status & common::kStarNonFinite) == 0u) finding("NaN input not flagged");
  }
  xs.clear();
  ys.clear();
  if (sf == TableStatus::kOk) {
    probe_points(g_f, xs, ys);
    node_points(g_f, xs, ys);
    for (std::size_t k = 0; k < xs.size(); ++k) {
      const auto r = flight::correct_star(g_f, static_cast<float>(xs[k]), static_cast<float>(ys[k]));
      check_vector(r.v.x, r.v.y, r.v.z, r.status, xs[k], ys[k], 1e-5);
    }
    for (double tc : kFrameTemperatures) {
      flight::FrameOptics<float> o;
      if (flight::optics_at(g_f, static_cast<float>(tc), o) != TableStatus::kOk) finding("frame optics refused", tc);
      for (std::size_t k = 0; k < xs.size(); ++k) {
        const auto q = flight::correct_star(g_f, o, static_cast<float>(xs[k]), static_cast<float>(ys[k]));
        check_vector(q.v.x, q.v.y, q.v.z, q.status, xs[k], ys[k], 1e-5);
      }
    }
    const auto r = flight::correct_star(g_f, INFINITY, 1.0f);
    if ((r.status & common::kStarNonFinite) == 0u) finding("inf input not flagged");
  }
  xs.clear();
  ys.clear();
  if (sx == TableStatus::kOk) {
    probe_points(g_x, xs, ys);
    node_points(g_x, xs, ys);
    for (std::size_t k = 0; k < xs.size(); ++k) {
      const double x = std::fmax(-30000.0, std::fmin(30000.0, xs[k]));
      const double y = std::fmax(-30000.0, std::fmin(30000.0, ys[k]));
      const auto r = flight::correct_star(g_x, flight::fixed_from_double<16>(x), flight::fixed_from_double<16>(y));
      check_vector(flight::to_double(r.v.x), flight::to_double(r.v.y), flight::to_double(r.v.z), r.status, x, y,
                   1e-6);
    }
    for (double tc : kFrameTemperatures) {
      flight::FrameOptics<flight::FixedPx> o;
      if (flight::optics_at(g_x, flight::fixed_from_double<16>(tc), o) != TableStatus::kOk) {
        finding("frame optics refused", tc);
      }
      for (std::size_t k = 0; k < xs.size(); ++k) {
        const double x = std::fmax(-30000.0, std::fmin(30000.0, xs[k]));
        const double y = std::fmax(-30000.0, std::fmin(30000.0, ys[k]));
        const auto q =
            flight::correct_star(g_x, o, flight::fixed_from_double<16>(x), flight::fixed_from_double<16>(y));
        check_vector(flight::to_double(q.v.x), flight::to_double(q.v.y), flight::to_double(q.v.z), q.status, x, y,
                     1e-6);
      }
    }
  }
  return 0;
}
