// Writing a packed table (layout in table_layout.hpp) from plain arrays of
// doubles. Used by the ground packer (ground/table/table_writer.cpp) and by
// the flight tests' in-test packer, so that there is one encoder. No heap;
// it works in double, so it belongs to the ground/test side of a build even
// though it follows the flight rules.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "starcal/common/byte_order.hpp"
#include "starcal/common/crc32.hpp"
#include "starcal/common/table_layout.hpp"

namespace starcal::common {

/// A model in the table's terms (pointers to the caller's arrays).
struct TableSource {
  std::uint16_t detector_width = 0;
  std::uint16_t detector_height = 0;
  std::uint16_t nx = 0;
  std::uint16_t ny = 0;
  double centre_x = 0.0, centre_y = 0.0, inv_scale = 1.0;
  const double* rx = nullptr;  ///< 9
  const double* ry = nullptr;  ///< 9
  double f = 0.0, x0 = 0.0, y0 = 0.0;
  double guess[6] = {0, 0, 0, 0, 0, 0};  ///< ux, uy, u0, vx, vy, v0 (fit_index_guess)
  double inv_cell = 1.0;
  const double* node_x = nullptr;  ///< nx*ny, index j*nx+i
  const double* node_y = nullptr;
  const double* gx = nullptr;      ///< 4 per cell, index 4*(j*(nx-1)+i)+m
  const double* gy = nullptr;
  const std::uint8_t* cell_flags = nullptr;  ///< per cell
  std::uint8_t lookup_steps = 3;
};

/// Least-squares affine map node position -> lattice index (u ≈ i, v ≈ j),
/// the start of the flight runtime's bounded cell walk. False if singular.
inline bool fit_index_guess(const double* node_x, const double* node_y, std::size_t nx, std::size_t ny,
                            double out[6]) {
  // Normal equations of [x y 1]·p = target, centred on the mean for conditioning.
  const std::size_t n = nx * ny;
  if (n < 3u) return false;
  double mx = 0, my = 0;
  for (std::size_t k = 0; k < n; ++k) {
    mx += node_x[k];
    my += node_y[k];
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxx = 0, sxy = 0, syy = 0, mi = 0, mj = 0;
  for (std::size_t k = 0; k < n; ++k) {
    mi += static_cast<double>(k % nx);
    mj += static_cast<double>(k / nx);
  }
  mi /= static_cast<double>(n);
  mj /= static_cast<double>(n);
  double sxi = 0, syi = 0, sxj = 0, syj = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double dx = node_x[k] - mx, dy = node_y[k] - my;
    const double di = static_cast<double>(k % nx) - mi, dj = static_cast<double>(k / nx) - mj;
    sxx += dx * dx;
    sxy += dx * dy;
    syy += dy * dy;
    sxi += dx * di;
    syi += dy * di;
    sxj += dx * dj;
    syj += dy * dj;
  }
  const double det = sxx * syy - sxy * sxy;
  if (!(std::fabs(det) > 0.0) || !std::isfinite(det)) return false;
  const double ux = (syy * sxi - sxy * syi) / det;
  const double uy = (sxx * syi - sxy * sxi) / det;
  const double vx = (syy * sxj - sxy * syj) / det;
  const double vy = (sxx * syj - sxy * sxj) / det;
  out[0] = ux;
  out[1] = uy;
  out[2] = mi - ux * mx - uy * my;
  out[3] = vx;
  out[4] = vy;
  out[5] = mj - vx * mx - vy * my;
  return true;
}

/// The fractional bits a fixed-point table uses for values up to max_abs:
/// the largest q (<= kMaxQ) with max_abs·2^q < 2^30.
inline std::uint8_t choose_q(double max_abs) {
  if (!(max_abs > 0.0)) return 30u;
  int e = 0;
  (void)std::frexp(max_abs, &e);  // max_abs < 2^e
  int q = 30 - e;
  if (q < 0) q = 0;
  if (q > 62) q = 62;
  return static_cast<std::uint8_t>(q);
}

enum class EncodeError : std::uint8_t {
  kNone = 0,
  kBadDimensions,
  kBufferTooSmall,
  kNonFinite,
  kFixedOverflow,
  kMissingArray,
};

constexpr const char* encode_error_name(EncodeError e) {
  switch (e) {
    case EncodeError::kNone: return "ok";
    case EncodeError::kBadDimensions: return "mesh or detector dimensions outside the format's limits";
    case EncodeError::kBufferTooSmall: return "output buffer too small";
    case EncodeError::kNonFinite: return "a value is NaN or infinite";
    case EncodeError::kFixedOverflow: return "a value does not fit the fixed-point format";
    case EncodeError::kMissingArray: return "a required array is missing";
  }
  return "unknown";
}

/// Size in bytes of the table for kind and dimensions (0 for bad input).
inline std::size_t encoded_table_size(ScalarKind kind, std::size_t nx, std::size_t ny) {
  const std::size_t w = scalar_width(static_cast<std::uint8_t>(kind));
  if (w == 0u || nx < kMinMeshDim || ny < kMinMeshDim || nx > kMaxMeshDim || ny > kMaxMeshDim) return 0u;
  return table_geometry(w, nx, ny).total_size;
}

/// Encodes src in kind into out[0, size); returns kNone and the size written.
inline EncodeError encode_table(const TableSource& src, ScalarKind kind, std::uint8_t* out, std::size_t capacity,
                                std::size_t& written) {
  written = 0;
  if (src.rx == nullptr || src.ry == nullptr || src.node_x == nullptr || src.node_y == nullptr ||
      src.gx == nullptr || src.gy == nullptr || src.cell_flags == nullptr || out == nullptr) {
    return EncodeError::kMissingArray;
  }
  const std::size_t size = encoded_table_size(kind, src.nx, src.ny);
  if (size == 0u || src.detector_width < kMinDetectorDim || src.detector_height < kMinDetectorDim ||
      src.detector_width > kMaxDetectorDim || src.detector_height > kMaxDetectorDim) {
    return EncodeError::kBadDimensions;
  }
  if (capacity < size) return EncodeError::kBufferTooSmall;
  const std::size_t w = scalar_width(static_cast<std::uint8_t>(kind));
  const TableGeometry g = table_geometry(w, src.nx, src.ny);

  // Gather the scalars in block order (index -> value) through one accessor.
  auto value = [&](std::size_t k) -> double {
    if (k < sc::kHeadScalarCount) {
      if (k == sc::kCentreX) return src.centre_x;
      if (k == sc::kCentreY) return src.centre_y;
      if (k == sc::kInvScale) return src.inv_scale;
      if (k >= sc::kRx && k < sc::kRx + 9u) return src.rx[k - sc::kRx];
      if (k >= sc::kRy && k < sc::kRy + 9u) return src.ry[k - sc::kRy];
      if (k == sc::kF) return src.f;
      if (k == sc::kX0) return src.x0;
      if (k == sc::kY0) return src.y0;
      if (k >= sc::kGuessUx && k <= sc::kGuessV0) return src.guess[k - sc::kGuessUx];
      return src.inv_cell;
    }
    if (k < g.node_y_index) return src.node_x[k - g.node_x_index];
    if (k < g.cell_index) return src.node_y[k - g.node_y_index];
    const std::size_t c = (k - g.cell_index) / sc::kPerCellScalars;
    const std::size_t m = (k - g.cell_index) % sc::kPerCellScalars;
    return m < 4u ? src.gx[4u * c + m] : src.gy[4u * c + (m - 4u)];
  };

  // Q per class (fixed only): from the largest magnitude in the class.
  std::uint8_t q[6] = {0, 0, 0, 0, 0, 0};
  if (kind == ScalarKind::kFixed) {
    double max_abs[6] = {0, 0, 0, 0, 0, 0};
    for (std::size_t k = 0; k < g.scalar_count; ++k) {
      const double v = value(k);
      if (!std::isfinite(v)) return EncodeError::kNonFinite;
      const std::size_t c = static_cast<std::size_t>(q_class_of(k, g.nodes));
      if (std::fabs(v) > max_abs[c]) max_abs[c] = std::fabs(v);
    }
    for (std::size_t c = 0; c < 6u; ++c) q[c] = choose_q(max_abs[c]);
  }

  for (std::size_t k = 0; k < size; ++k) out[k] = 0u;
  put_u32(out + hdr::kMagic, kTableMagic);
  put_u16(out + hdr::kVersion, kFormatVersion);
  put_u8(out + hdr::kKind, static_cast<std::uint8_t>(kind));
  put_u8(out + hdr::kWidth, static_cast<std::uint8_t>(w));
  put_u32(out + hdr::kTotalSize, static_cast<std::uint32_t>(size));
  put_u16(out + hdr::kDetWidth, src.detector_width);
  put_u16(out + hdr::kDetHeight, src.detector_height);
  put_u16(out + hdr::kNx, src.nx);
  put_u16(out + hdr::kNy, src.ny);
  for (std::size_t c = 0; c < 6u; ++c) put_u8(out + q_header_offset(static_cast<QClass>(c)), q[c]);
  put_u8(out + hdr::kLookupSteps, src.lookup_steps);

  for (std::size_t k = 0; k < g.scalar_count; ++k) {
    const double v = value(k);
    if (!std::isfinite(v)) return EncodeError::kNonFinite;
    std::uint8_t* p = out + scalar_offset(g, k);
    if (kind == ScalarKind::kF64) {
      put_f64(p, v);
    } else if (kind == ScalarKind::kF32) {
      if (std::fabs(v) > 3.0e38) return EncodeError::kFixedOverflow;
      put_f32(p, static_cast<float>(v));
    } else {
      const double scaled = std::round(std::ldexp(v, q[static_cast<std::size_t>(q_class_of(k, g.nodes))]));
      if (!(scaled < 2147483647.0 && scaled > -2147483648.0)) return EncodeError::kFixedOverflow;
      put_i32(p, static_cast<std::int32_t>(scaled));
    }
  }
  for (std::size_t c = 0; c < g.cells; ++c) out[g.flags_offset + c] = src.cell_flags[c];
  put_u32(out + g.crc_offset, crc32(out, g.crc_offset));
  written = size;
  return EncodeError::kNone;
}

}  // namespace starcal::common
