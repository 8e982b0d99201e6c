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
#include "starcal/common/scurve_model.hpp"
#include "starcal/common/table_blocks.hpp"
#include "starcal/common/table_layout.hpp"
#include "starcal/common/table_scurve_block.hpp"
#include "starcal/common/table_thermal_block.hpp"
#include "starcal/common/thermal_model.hpp"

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
  std::uint8_t lookup_steps = static_cast<std::uint8_t>(kMaxLookupSteps);
  /// Optional pixel-phase correction: written as an S-curve block (format
  /// version 2); without it the table is version 1.
  const ScurveModel* scurve = nullptr;
  /// Optional: the temperature model (a thermal block after the S-curve one).
  const ThermalModel* thermal = nullptr;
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
  kBadBlock,
};

constexpr const char* encode_error_name(EncodeError e) {
  switch (e) {
    case EncodeError::kNone: return "ok";
    case EncodeError::kBadDimensions: return "mesh or detector dimensions outside the format's limits";
    case EncodeError::kBufferTooSmall: return "output buffer too small";
    case EncodeError::kNonFinite: return "a value is NaN or infinite";
    case EncodeError::kFixedOverflow: return "a value does not fit the fixed-point format";
    case EncodeError::kMissingArray: return "a required array is missing";
    case EncodeError::kBadBlock: return "an optional block is malformed (S-curve bins outside the format's limits, a temperature model of an order other than 1 or 2, or too large)";
  }
  return "unknown";
}

/// Size in bytes of the table for kind and dimensions (0 for bad input).
inline std::size_t encoded_table_size(ScalarKind kind, std::size_t nx, std::size_t ny) {
  const std::size_t w = scalar_width(static_cast<std::uint8_t>(kind));
  if (w == 0u || nx < kMinMeshDim || ny < kMinMeshDim || nx > kMaxMeshDim || ny > kMaxMeshDim) return 0u;
  return table_geometry(w, nx, ny).total_size;
}

/// Scalar k of the body in block order (index -> value).
inline double table_scalar(const TableSource& src, const TableGeometry& g, std::size_t k) {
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
}

/// One scalar in the stored kind at p (q: its Q for kFixed).
inline EncodeError put_scalar(std::uint8_t* p, ScalarKind kind, double v, std::uint8_t q) {
  if (!std::isfinite(v)) return EncodeError::kNonFinite;
  if (kind == ScalarKind::kF64) {
    put_f64(p, v);
  } else if (kind == ScalarKind::kF32) {
    if (std::fabs(v) > 3.0e38) return EncodeError::kFixedOverflow;
    put_f32(p, static_cast<float>(v));
  } else {
    const double scaled = std::round(std::ldexp(v, q));
    if (!(scaled < 2147483647.0 && scaled > -2147483648.0)) return EncodeError::kFixedOverflow;
    put_i32(p, static_cast<std::int32_t>(scaled));
  }
  return EncodeError::kNone;
}

/// Bytes of the S-curve block of m (header, payload, padding) in kind; 0
/// when m's bin count is outside the format's limits.
inline std::size_t scurve_block_size(const ScurveModel& m, ScalarKind kind) {
  const std::size_t w = scalar_width(static_cast<std::uint8_t>(kind));
  if (w == 0u || m.bins < kScurveMinBins || m.bins > kScurveMaxBins) return 0u;
  return kBlockHeaderSize + block_padded_length(scurve_payload_size(w, m.bins));
}

/// Bytes of the thermal block (header, payload, padding) in kind; 0 when
/// the model's order is not 1 or 2, or order 1 carries a non-zero d2.
inline std::size_t thermal_block_size(const ThermalModel& m, ScalarKind kind) {
  const std::size_t w = scalar_width(static_cast<std::uint8_t>(kind));
  if (w == 0u || (m.order != 1u && m.order != 2u)) return 0u;
  if (m.order == 1u) {
    for (std::size_t k = 0; k < kThermalParams; ++k) {
      if (m.d2[k] != 0.0) return 0u;
    }
  }
  return kBlockHeaderSize + block_padded_length(thermal_payload_size(w));
}

/// Size in bytes of the table src encodes to in kind (0 for bad input).
inline std::size_t encoded_table_size(const TableSource& src, ScalarKind kind) {
  const std::size_t body = encoded_table_size(kind, src.nx, src.ny);
  if (body == 0u) return body;
  std::size_t total = body;
  if (src.scurve != nullptr) {
    const std::size_t block = scurve_block_size(*src.scurve, kind);
    if (block == 0u) return 0u;
    total += block;
  }
  if (src.thermal != nullptr) {
    const std::size_t block = thermal_block_size(*src.thermal, kind);
    if (block == 0u) return 0u;
    total += block;
  }
  return total;
}

/// Appends the S-curve block of m to the valid table table[0, size) (version
/// 1 or 2, without an S-curve block): the table becomes version 2, its total
/// size and CRC are rewritten, size grows. On failure the table is left as
/// it was (bytes of the capacity beyond it may have been zeroed).
inline EncodeError append_scurve_block(std::uint8_t* table, std::size_t& size, std::size_t capacity,
                                       const ScurveModel& m) {
  if (table == nullptr || size < kHeaderSize + kCrcSize) return EncodeError::kMissingArray;
  const auto kind = static_cast<ScalarKind>(get_u8(table + hdr::kKind));
  const std::size_t w = scalar_width(static_cast<std::uint8_t>(kind));
  const std::size_t block = scurve_block_size(m, kind);
  if (block == 0u) return EncodeError::kBadBlock;
  const std::size_t total = size + block;
  if (total > capacity) return EncodeError::kBufferTooSmall;
  const std::size_t body_end =
      table_geometry(w, get_u16(table + hdr::kNx), get_u16(table + hdr::kNy)).body_end;
  if (total - kCrcSize - body_end > kMaxBlockRegion) return EncodeError::kBadBlock;
  // Q per class (fixed only), from the largest magnitude in the class.
  const std::size_t n = scurve_scalar_count(m.bins);
  std::uint8_t q[4] = {0, 0, 0, 0};
  if (kind == ScalarKind::kFixed) {
    double max_abs[4] = {0, 0, 0, 0};
    for (std::size_t k = 0; k < n; ++k) {
      const double v = scurve_scalar(m, k);
      if (!std::isfinite(v)) return EncodeError::kNonFinite;
      const auto c = static_cast<std::size_t>(scurve_q_class(k, m.bins));
      max_abs[c] = std::fabs(v) > max_abs[c] ? std::fabs(v) : max_abs[c];
    }
    for (std::size_t c = 0; c < 4u; ++c) q[c] = choose_q(max_abs[c]);
  }
  std::uint8_t* b = table + (size - kCrcSize);  // the block replaces the old CRC
  std::uint8_t* pl = b + kBlockHeaderSize;
  for (std::size_t k = 0; k < kBlockHeaderSize + block_padded_length(scurve_payload_size(w, m.bins)); ++k) b[k] = 0u;
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint8_t qk = q[static_cast<std::size_t>(scurve_q_class(k, m.bins))];
    const EncodeError e = put_scalar(pl + scb::kScalars + w * k, kind, scurve_scalar(m, k), qk);
    if (e != EncodeError::kNone) {
      for (std::size_t j = 0; j < block; ++j) b[j] = 0u;  // the old CRC is rewritten below
      put_u32(table + size - kCrcSize, crc32(table, size - kCrcSize));
      return e;
    }
  }
  put_u16(b + blk::kTag, static_cast<std::uint16_t>(BlockTag::kScurve));
  put_u16(b + blk::kFlags, kBlockMustUnderstand);  // a runtime must not ignore a correction
  put_u32(b + blk::kLength, static_cast<std::uint32_t>(scurve_payload_size(w, m.bins)));
  put_u16(pl + scb::kBins, m.bins);
  for (std::size_t c = 0; c < 4u; ++c) put_u8(pl + scurve_q_offset(static_cast<ScurveQClass>(c)), q[c]);
  put_u16(table + hdr::kVersion, kFormatVersionBlocks);
  put_u32(table + hdr::kTotalSize, static_cast<std::uint32_t>(total));
  put_u32(table + total - kCrcSize, crc32(table, total - kCrcSize));
  size = total;
  return EncodeError::kNone;
}

/// Appends the thermal block of m to the valid table table[0, size) (version
/// 1 or 2, without a thermal block), as append_scurve_block does. Optional
/// (not "must understand"): a runtime that skips it corrects at reference_c.
inline EncodeError append_thermal_block(std::uint8_t* table, std::size_t& size, std::size_t capacity,
                                        const ThermalModel& m) {
  if (table == nullptr || size < kHeaderSize + kCrcSize) return EncodeError::kMissingArray;
  const auto kind = static_cast<ScalarKind>(get_u8(table + hdr::kKind));
  const std::size_t w = scalar_width(static_cast<std::uint8_t>(kind));
  const std::size_t block = thermal_block_size(m, kind);
  if (block == 0u) return EncodeError::kBadBlock;
  const std::size_t total = size + block;
  if (total > capacity) return EncodeError::kBufferTooSmall;
  const std::size_t body_end = table_geometry(w, get_u16(table + hdr::kNx), get_u16(table + hdr::kNy)).body_end;
  if (total - kCrcSize - body_end > kMaxBlockRegion) return EncodeError::kBadBlock;
  std::uint8_t q[3] = {0, 0, 0};
  if (kind == ScalarKind::kFixed) {
    double max_abs[3] = {0, 0, 0};
    for (std::size_t k = 0; k < thb::kCount; ++k) {
      const double v = thermal_scalar(m, k);
      if (!std::isfinite(v)) return EncodeError::kNonFinite;
      const auto c = static_cast<std::size_t>(thermal_q_class(k));
      max_abs[c] = std::fabs(v) > max_abs[c] ? std::fabs(v) : max_abs[c];
    }
    for (std::size_t c = 0; c < 3u; ++c) q[c] = choose_q(max_abs[c]);
  }
  std::uint8_t* b = table + (size - kCrcSize);  // the block replaces the old CRC
  std::uint8_t* pl = b + kBlockHeaderSize;
  for (std::size_t k = 0; k < block; ++k) b[k] = 0u;
  for (std::size_t k = 0; k < thb::kCount; ++k) {
    const std::uint8_t qk = q[static_cast<std::size_t>(thermal_q_class(k))];
    const EncodeError e = put_scalar(pl + thb::kScalars + w * k, kind, thermal_scalar(m, k), qk);
    if (e != EncodeError::kNone) {
      for (std::size_t j = 0; j < block; ++j) b[j] = 0u;  // the old CRC is rewritten below
      put_u32(table + size - kCrcSize, crc32(table, size - kCrcSize));
      return e;
    }
  }
  put_u16(b + blk::kTag, static_cast<std::uint16_t>(BlockTag::kThermal));
  put_u16(b + blk::kFlags, 0u);
  put_u32(b + blk::kLength, static_cast<std::uint32_t>(thermal_payload_size(w)));
  put_u8(pl + thb::kOrder, m.order);
  for (std::size_t c = 0; c < 3u; ++c) put_u8(pl + thermal_q_offset(static_cast<ThermalQClass>(c)), q[c]);
  put_u16(table + hdr::kVersion, kFormatVersionBlocks);
  put_u32(table + hdr::kTotalSize, static_cast<std::uint32_t>(total));
  put_u32(table + total - kCrcSize, crc32(table, total - kCrcSize));
  size = total;
  return EncodeError::kNone;
}

/// Encodes the version-1 body of src in kind into out[0, size).
inline EncodeError encode_table_body(const TableSource& src, ScalarKind kind, std::uint8_t* out, std::size_t size) {
  const std::size_t w = scalar_width(static_cast<std::uint8_t>(kind));
  const TableGeometry g = table_geometry(w, src.nx, src.ny);
  // Q per class (fixed only): from the largest magnitude in the class.
  std::uint8_t q[6] = {0, 0, 0, 0, 0, 0};
  if (kind == ScalarKind::kFixed) {
    double max_abs[6] = {0, 0, 0, 0, 0, 0};
    for (std::size_t k = 0; k < g.scalar_count; ++k) {
      const double v = table_scalar(src, g, k);
      if (!std::isfinite(v)) return EncodeError::kNonFinite;
      const std::size_t c = static_cast<std::size_t>(q_class_of(k, g.nodes));
      if (std::fabs(v) > max_abs[c]) max_abs[c] = std::fabs(v);
    }
    for (std::size_t c = 0; c < 6u; ++c) q[c] = choose_q(max_abs[c]);
  }
  for (std::size_t k = 0; k < size; ++k) out[k] = 0u;
  put_u32(out + hdr::kMagic, kTableMagic);
  put_u16(out + hdr::kVersion, kFormatVersionPlain);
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
    const std::uint8_t qk = q[static_cast<std::size_t>(q_class_of(k, g.nodes))];
    const EncodeError e = put_scalar(out + scalar_offset(g, k), kind, table_scalar(src, g, k), qk);
    if (e != EncodeError::kNone) return e;
  }
  for (std::size_t c = 0; c < g.cells; ++c) out[g.flags_offset + c] = src.cell_flags[c];
  put_u32(out + g.crc_offset, crc32(out, g.crc_offset));
  return EncodeError::kNone;
}

/// Encodes src in kind into out[0, size); returns kNone and the size
/// written: version 1 without a block, else version 2 with its blocks (the
/// S-curve, then the temperature model).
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
  if (src.scurve != nullptr && scurve_block_size(*src.scurve, kind) == 0u) return EncodeError::kBadBlock;
  if (src.thermal != nullptr && thermal_block_size(*src.thermal, kind) == 0u) return EncodeError::kBadBlock;
  if (capacity < encoded_table_size(src, kind)) return EncodeError::kBufferTooSmall;
  EncodeError e = encode_table_body(src, kind, out, size);
  if (e != EncodeError::kNone) return e;
  std::size_t total = size;
  if (src.scurve != nullptr) {
    e = append_scurve_block(out, total, capacity, *src.scurve);
    if (e != EncodeError::kNone) return e;
  }
  if (src.thermal != nullptr) {
    e = append_thermal_block(out, total, capacity, *src.thermal);
    if (e != EncodeError::kNone) return e;
  }
  written = total;
  return EncodeError::kNone;
}

}  // namespace starcal::common
