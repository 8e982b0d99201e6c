// A small, valid packed table built with the common/ primitives only (no
// ground code, no Eigen, no heap beyond the caller's std::vector), for the
// flight fault tests and the table fuzzer's seeds. A regular nx x ny mesh over
// a W x H detector, a gentle polynomial and per-cell terms, in any stored kind.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "starcal/common/byte_order.hpp"
#include "starcal/common/cell_flags.hpp"
#include "starcal/common/crc32.hpp"
#include "starcal/common/table_layout.hpp"

namespace starcal::faultgen {

struct TableSpec {
  common::ScalarKind kind = common::ScalarKind::kF64;
  std::uint16_t width_px = 1024;
  std::uint16_t height_px = 1024;
  std::uint16_t nx = 5;
  std::uint16_t ny = 5;
  double margin_px = 12.0;   ///< first node this far inside the detector edge
  double f_px = 2896.0;
  double x0_px = 509.25;
  double y0_px = 514.75;
  double poly_gain = 1.0;    ///< scales the polynomial coefficients
  double cell_gain = 1.0;    ///< scales the per-cell coefficients
  std::uint8_t lookup_steps = 2;
  std::uint8_t flag_cell = 0xFF;  ///< index of one cell to flag (synthesised corner), 0xFF: none
};

// Q formats of a fixed-point table (any Q up to common::kMaxQ is legal; these are generous).
inline constexpr std::uint8_t kSpecQPx = 16, kSpecQCoef = 20, kSpecQInvScale = 30, kSpecQInvCell = 30,
                              kSpecQGuessLin = 30, kSpecQGuessOff = 16;

inline void put_scalar(std::uint8_t* p, common::ScalarKind kind, double v, std::uint8_t q) {
  switch (kind) {
    case common::ScalarKind::kF64: common::put_f64(p, v); break;
    case common::ScalarKind::kF32: common::put_f32(p, static_cast<float>(v)); break;
    case common::ScalarKind::kFixed:
      common::put_i32(p, static_cast<std::int32_t>(std::llround(std::ldexp(v, q))));
      break;
  }
}

/// Re-seals a (possibly edited) table: recomputes the CRC at the offset its
/// header's dimensions imply. No-op if the buffer is too short for that.
inline void reseal(std::vector<std::uint8_t>& t) {
  if (t.size() < common::kHeaderSize + common::kCrcSize) return;
  const std::size_t width = common::scalar_width(t[common::hdr::kKind]);
  const std::uint16_t nx = common::get_u16(t.data() + common::hdr::kNx);
  const std::uint16_t ny = common::get_u16(t.data() + common::hdr::kNy);
  if (width == 0u || nx < 2u || ny < 2u) return;
  const auto g = common::table_geometry(width, nx, ny);
  if (g.crc_offset + common::kCrcSize > t.size()) return;
  common::put_u32(t.data() + g.crc_offset, common::crc32(t.data(), g.crc_offset));
}

inline std::vector<std::uint8_t> make_table(const TableSpec& s) {
  namespace sc = common::sc;
  namespace hdr = common::hdr;
  const std::size_t width = common::scalar_width(static_cast<std::uint8_t>(s.kind));
  const auto g = common::table_geometry(width, s.nx, s.ny);
  std::vector<std::uint8_t> t(g.total_size, 0u);
  std::uint8_t* b = t.data();
  const bool fixed = s.kind == common::ScalarKind::kFixed;
  common::put_u32(b + hdr::kMagic, common::kTableMagic);
  common::put_u16(b + hdr::kVersion, common::kFormatVersionPlain);
  common::put_u8(b + hdr::kKind, static_cast<std::uint8_t>(s.kind));
  common::put_u8(b + hdr::kWidth, static_cast<std::uint8_t>(width));
  common::put_u32(b + hdr::kTotalSize, static_cast<std::uint32_t>(g.total_size));
  common::put_u16(b + hdr::kDetWidth, s.width_px);
  common::put_u16(b + hdr::kDetHeight, s.height_px);
  common::put_u16(b + hdr::kNx, s.nx);
  common::put_u16(b + hdr::kNy, s.ny);
  if (fixed) {
    b[hdr::kQPx] = kSpecQPx;
    b[hdr::kQCoef] = kSpecQCoef;
    b[hdr::kQInvScale] = kSpecQInvScale;
    b[hdr::kQInvCell] = kSpecQInvCell;
    b[hdr::kQGuessLin] = kSpecQGuessLin;
    b[hdr::kQGuessOff] = kSpecQGuessOff;
  }
  b[hdr::kLookupSteps] = s.lookup_steps;

  auto q_of = [&](std::size_t index) -> std::uint8_t {
    if (!fixed) return 0u;
    switch (common::q_class_of(index, g.nodes)) {
      case common::QClass::kPx: return kSpecQPx;
      case common::QClass::kCoef: return kSpecQCoef;
      case common::QClass::kInvScale: return kSpecQInvScale;
      case common::QClass::kInvCell: return kSpecQInvCell;
      case common::QClass::kGuessLin: return kSpecQGuessLin;
      case common::QClass::kGuessOff: return kSpecQGuessOff;
    }
    return 0u;
  };
  auto put = [&](std::size_t index, double v) { put_scalar(b + common::scalar_offset(g, index), s.kind, v, q_of(index)); };

  const double W = s.width_px, H = s.height_px;
  const double x_first = s.margin_px, y_first = s.margin_px;
  const double dx = (W - 1.0 - 2.0 * s.margin_px) / (s.nx - 1);
  const double dy = (H - 1.0 - 2.0 * s.margin_px) / (s.ny - 1);
  const double cell = dx > dy ? dx : dy;
  put(sc::kCentreX, s.x0_px);
  put(sc::kCentreY, s.y0_px);
  put(sc::kInvScale, 2.0 / W);
  const double rx[9] = {0.8, -0.35, 0.6, 0.12, -0.2, 0.9, -0.05, 0.3, 0.07};
  const double ry[9] = {-0.25, 0.7, 0.1, -0.4, 0.5, 0.02, 0.85, -0.1, 0.4};
  for (std::size_t k = 0; k < 9; ++k) {
    put(sc::kRx + k, s.poly_gain * rx[k]);
    put(sc::kRy + k, s.poly_gain * ry[k]);
  }
  put(sc::kF, s.f_px);
  put(sc::kX0, s.x0_px);
  put(sc::kY0, s.y0_px);
  put(sc::kGuessUx, 1.0 / dx);
  put(sc::kGuessUy, 0.0);
  put(sc::kGuessU0, -x_first / dx);
  put(sc::kGuessVx, 0.0);
  put(sc::kGuessVy, 1.0 / dy);
  put(sc::kGuessV0, -y_first / dy);
  put(sc::kInvCell, 1.0 / cell);
  for (std::size_t j = 0; j < s.ny; ++j) {
    for (std::size_t i = 0; i < s.nx; ++i) {
      // A slight, smooth warp keeps cells convex but not rectangles.
      const double wx = 0.8 * std::sin(0.7 * static_cast<double>(j) + 0.3 * static_cast<double>(i));
      const double wy = 0.8 * std::cos(0.5 * static_cast<double>(i) + 0.2 * static_cast<double>(j));
      put(g.node_x_index + j * s.nx + i, x_first + dx * static_cast<double>(i) + wx);
      put(g.node_y_index + j * s.nx + i, y_first + dy * static_cast<double>(j) + wy);
    }
  }
  for (std::size_t c = 0; c < g.cells; ++c) {
    const double k = static_cast<double>(c % 7) - 3.0;
    const double gx[4] = {0.01 * k, 0.004, -0.003, 0.001 * k};
    const double gy[4] = {-0.008 * k, -0.002, 0.005, 0.0005};
    for (std::size_t m = 0; m < 4; ++m) {
      put(g.cell_index + 8 * c + m, s.cell_gain * gx[m]);
      put(g.cell_index + 8 * c + 4 + m, s.cell_gain * gy[m]);
    }
    b[g.flags_offset + c] = (c == s.flag_cell) ? std::uint8_t{starcal::common::kCellSynthesizedCorner} : std::uint8_t{0};
  }
  common::put_u32(b + g.crc_offset, common::crc32(b, g.crc_offset));
  return t;
}

}  // namespace starcal::faultgen
