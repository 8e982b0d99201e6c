// Decoding and validating a packed table (common/table_layout.hpp) into a
// CoefficientTable of the runtime's scalar. Any stored kind loads into any
// runtime scalar; every value is checked finite and in range for the target
// representation. Nothing is trusted before it is bounded: the header is
// checked structurally (common/table_header.hpp), the capacity, then the
// CRC, then the content.
//
// Content checks after the CRC, in order:
//   reserved bytes zero, Q bytes zero unless kFixed (<= kMaxQ then)  -> kReservedNonZero
//   lookup_steps in [1, kMaxLookupSteps]                              -> kLookupUnbounded
//   detector dimensions in [kMinDetectorDim, kMaxDetectorDim]          -> kDimensionOutOfRange
//   every scalar finite                                                -> kNonFinite
//   every scalar representable and within the fixed-point runtime's
//   documented ranges (applied to EVERY runtime, so that all runtimes accept
//   the same tables): |rx|,|ry| <= 256 px, |g| <= 512 px, |guess slopes| <= 1,
//   |guess offsets| <= 16384, px values <= 32767; inv_scale, inv_cell > 0;
//   nodes in [-W/2, 1.5W] x [-H/2, 1.5H]; centre, x0, y0 in [-W/4, 1.25W] x
//   [-H/4, 1.25H]; f >= 1.5·max(W, H); the detector inside |xn|,|yn| <= 1.5;
//   cell flags known; fixed point only: W, H <= 8192                   -> kOutOfRange
//   every enabled cell strictly convex, counter-clockwise A->B->D->C    -> kBadMesh
//   index guess within kMaxLookupSteps-1 cells at every cell centre    -> kLookupUnbounded
//   (the nodes' range, the box, f, |xn|,|yn|, the convexity and the bounded
//   lookup are decided on the stored numbers in Q16, the same for every
//   runtime: stored_geometry.hpp)
//   version 2: the blocks (common/table_blocks.hpp), then the S-curve
//   block's own checks (scurve_decoder.hpp)
//
// The steps, in that order: decode_fields (structure, CRC, header fields,
// stored scalars), derive_geometry (premises, mesh and bounded lookup on
// the stored numbers, then bounds, edges, means, 1/f), decode_blocks, then
// build_lookup_grid.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "starcal/common/cell_flags.hpp"
#include "starcal/common/status.hpp"
#include "starcal/common/table_blocks.hpp"
#include "starcal/common/table_header.hpp"
#include "starcal/common/table_layout.hpp"
#include "starcal/common/table_recalibration_block.hpp"
#include "starcal/flight/cell_lookup.hpp"
#include "starcal/flight/coefficient_table.hpp"
#include "starcal/flight/load_premises.hpp"
#include "starcal/flight/lookup_grid_builder.hpp"
#include "starcal/flight/scurve_decoder.hpp"
#include "starcal/flight/sigma_decoder.hpp"
#include "starcal/flight/stored_geometry.hpp"
#include "starcal/flight/stored_number.hpp"
#include "starcal/flight/table_plausibility.hpp"
#include "starcal/flight/thermal_decoder.hpp"

namespace starcal::flight {

namespace detail {

using common::TableStatus;

/// One stored scalar where it lies: its bytes, the table's stored kind and
/// the Q byte of its class (kFixed only).
struct StoredRef {
  const std::uint8_t* p;
  common::ScalarKind kind;
  std::int32_t q;
  StoredNumber number() const { return read_stored(p, kind, q); }
};

/// The bit pattern of the integer v (0 < v < 2^24) as a double (Bits =
/// uint64_t) or a float (uint32_t), exactly, in integers.
template <typename Bits>
constexpr Bits float_bits_of_integer(std::int64_t v) {
  constexpr int kFrac = sizeof(Bits) == 8 ? 52 : 23;
  constexpr int kBias = sizeof(Bits) == 8 ? 1023 : 127;
  const int e = fx::bit_length(static_cast<std::uint64_t>(v)) - 1;  // v = 1.f · 2^e
  const Bits frac = static_cast<Bits>((static_cast<Bits>(v) << (kFrac - e)) & ((Bits{1} << kFrac) - 1u));
  return static_cast<Bits>((static_cast<Bits>(e + kBias) << kFrac) | frac);
}

/// Stored number -> runtime field, floating runtimes. The magnitude limits
/// are the fixed-point runtime's (TableRepr<FixedPx>), applied to every
/// runtime so that no runtime accepts a table another one refuses.
template <typename T>
struct FieldCodec {
  using F = TableRepr<FixedPx>;
  static TableStatus real(const StoredNumber& n, T& out, std::int64_t max_abs) {
    if (!n.finite) return TableStatus::kNonFinite;
    // Range first (exactly, on the integers: no soft-float compare without
    // an FPU): converting a double beyond float's range is undefined.
    if (!number_within(n, max_abs)) return TableStatus::kOutOfRange;
    out = static_cast<T>(number_to_double(n));
    return TableStatus::kOk;
  }
  /// real(r.number(), out, kMaxAbs), from the stored bits of a float kind:
  /// a stored f64 or f32 is its value already, and decomposing it into
  /// mant·2^exp to assemble the same bits again is most of a table's field
  /// decoding (880 numbers in a 10 x 10 table). The same decisions, on the
  /// integers: a float's magnitude bits order like its magnitude, so
  /// |v| <= kMaxAbs is a comparison with the bits of kMaxAbs; -0 becomes +0
  /// as in number_to_double.
  template <std::int64_t kMaxAbs>
  static TableStatus real(const StoredRef& r, T& out) {
    if (r.kind == common::ScalarKind::kF64) return from_bits<kMaxAbs>(common::get_u64(r.p), out);
    if (r.kind == common::ScalarKind::kF32) return from_bits<kMaxAbs>(common::get_u32(r.p), out);
    return real(r.number(), out, kMaxAbs);
  }
  /// The value of a stored f64 (Bits = uint64_t) or f32 (uint32_t) u.
  template <std::int64_t kMaxAbs, typename Bits>
  static TableStatus from_bits(Bits u, T& out) {
    constexpr bool kWide = sizeof(Bits) == 8;
    constexpr Bits kSign = static_cast<Bits>(Bits{1} << (8u * sizeof(Bits) - 1u));
    constexpr Bits kInf = kWide ? static_cast<Bits>(0x7FF0000000000000ull) : static_cast<Bits>(0x7F800000u);
    constexpr Bits kLimit = float_bits_of_integer<Bits>(kMaxAbs);
    const Bits mag = static_cast<Bits>(u & ~kSign);
    if (mag >= kInf) return TableStatus::kNonFinite;
    if (mag > kLimit) return TableStatus::kOutOfRange;
    if (mag == 0u) {
      out = T(0);
    } else if constexpr (kWide) {
      out = static_cast<T>(common::f64_from_bits(static_cast<std::uint64_t>(u)));
    } else {
      out = static_cast<T>(common::f32_from_bits(static_cast<std::uint32_t>(u)));
    }
    return TableStatus::kOk;
  }
  static TableStatus px(const StoredNumber& n, T& out) { return real(n, out, F::kMaxStoredPx); }
  static TableStatus poly_coef(const StoredNumber& n, T& out) { return real(n, out, F::kMaxPolyCoef); }
  static TableStatus cell_coef(const StoredNumber& n, T& out) { return real(n, out, F::kMaxCellCoef); }
  static_assert(F::kMaxStoredPx < (1 << 24) && F::kMaxCellCoef < (1 << 24), "limits exact in float");
  static TableStatus px(const StoredRef& r, T& out) { return real<F::kMaxStoredPx>(r, out); }
  static TableStatus cell_coef(const StoredRef& r, T& out) { return real<F::kMaxCellCoef>(r, out); }
  static TableStatus guess_lin(const StoredNumber& n, T& out) { return real(n, out, F::kMaxGuessLin); }
  static TableStatus guess_off(const StoredNumber& n, T& out) { return real(n, out, F::kMaxGuessOff); }
  /// Positive, and within the fixed-point runtime's shift range (the same
  /// decision on the stored number in every runtime: a tiny factor that
  /// float would flush to zero, or that FixedPx cannot shift, is refused by all).
  static TableStatus inv_scale(const StoredNumber& n, T& out) {
    using R = TableRepr<FixedPx>;
    return shiftable(n, R::kMulBitsInvScale, R::kMinShiftInvScale, R::kMaxShiftInvScale, out);
  }
  static TableStatus inv_cell(const StoredNumber& n, T& out) {
    using R = TableRepr<FixedPx>;
    return shiftable(n, R::kMulBitsInvCell, R::kMinShiftInvCell, R::kMaxShiftInvCell, out);
  }
  static TableStatus shiftable(const StoredNumber& n, int bits, std::int32_t min_shift, std::int32_t max_shift,
                               T& out) {
    ScaledMul m{};
    if (!number_to_scaled(n, bits, m) || m.shift < min_shift || m.shift > max_shift) {
      return n.finite ? TableStatus::kOutOfRange : TableStatus::kNonFinite;
    }
    // Within [2^(bits - 1 - max_shift), 2^(bits - min_shift)): inside
    // float's normal range, so the conversion is defined and positive.
    out = static_cast<T>(number_to_double(n));
    return out > T(0) ? TableStatus::kOk : TableStatus::kOutOfRange;
  }
};

/// Stored number -> runtime field, fixed-point runtime (Q formats of TableRepr<FixedPx>).
template <>
struct FieldCodec<FixedPx> {
  using R = TableRepr<FixedPx>;
  static TableStatus fixed(const StoredNumber& n, std::int32_t q, std::int64_t max_abs, std::int32_t& out) {
    if (!n.finite) return TableStatus::kNonFinite;
    std::int64_t v = 0;
    if (!number_to_fixed_raw(n, q, max_abs, v)) return TableStatus::kOutOfRange;
    out = static_cast<std::int32_t>(v);
    return TableStatus::kOk;
  }
  static TableStatus px(const StoredNumber& n, std::int32_t& out) { return fixed(n, R::kQPx, fx::kI32Max, out); }
  static TableStatus px(const StoredRef& r, std::int32_t& out) { return px(r.number(), out); }
  static TableStatus cell_coef(const StoredRef& r, std::int32_t& out) { return cell_coef(r.number(), out); }
  static TableStatus poly_coef(const StoredNumber& n, std::int32_t& out) {
    return fixed(n, R::kQCoef, R::kMaxPolyCoef * fx::pow2(R::kQCoef), out);
  }
  static TableStatus cell_coef(const StoredNumber& n, std::int32_t& out) {
    return fixed(n, R::kQCoef, R::kMaxCellCoef * fx::pow2(R::kQCoef), out);
  }
  static TableStatus guess_lin(const StoredNumber& n, std::int32_t& out) {
    return fixed(n, R::kQGuessLin, R::kMaxGuessLin * fx::pow2(R::kQGuessLin), out);
  }
  static TableStatus guess_off(const StoredNumber& n, std::int32_t& out) {
    return fixed(n, R::kQGuessOff, R::kMaxGuessOff * fx::pow2(R::kQGuessOff), out);
  }
  static TableStatus scaled(const StoredNumber& n, int bits, std::int32_t min_shift, std::int32_t max_shift,
                            ScaledMul& out) {
    if (!n.finite) return TableStatus::kNonFinite;
    if (!number_to_scaled(n, bits, out)) return TableStatus::kOutOfRange;  // zero or negative
    // The corrector rounds by shift - offset, which must lie in [1, 62] (TableRepr<FixedPx>).
    if (out.shift < min_shift || out.shift > max_shift) return TableStatus::kOutOfRange;
    return TableStatus::kOk;
  }
  static TableStatus inv_scale(const StoredNumber& n, ScaledMul& out) {
    return scaled(n, R::kMulBitsInvScale, R::kMinShiftInvScale, R::kMaxShiftInvScale, out);
  }
  static TableStatus inv_cell(const StoredNumber& n, ScaledMul& out) {
    return scaled(n, R::kMulBitsInvCell, R::kMinShiftInvCell, R::kMaxShiftInvCell, out);
  }
};


/// Keeps the first failing status of a sequence of conversions (so that the
/// status reported is the one of the first bad field, in table order).
struct FirstFailure {
  TableStatus status = TableStatus::kOk;
  void operator()(TableStatus s) {
    if (status == TableStatus::kOk) status = s;
  }
};

/// The stored scalars of a table whose header parsed kOk, by block index.
struct StoredScalars {
  const std::uint8_t* bytes;
  const common::TableHeader& h;
  StoredNumber operator()(std::size_t index) const { return body_number(bytes, h, index); }
  /// Scalar `index` of a known class, read with that class's Q byte q.
  StoredNumber in_class(std::size_t index, std::uint8_t q) const { return ref(index, q).number(); }
  StoredRef ref(std::size_t index, std::uint8_t q) const {
    return StoredRef{bytes + h.geometry.scalars_offset + h.geometry.width * index,
                     static_cast<common::ScalarKind>(h.kind), q};
  }
};

/// Header fields covered by the CRC: reserved bytes, Q bytes, lookup steps,
/// detector dimensions (and the fixed-point runtime's detector limit).
template <typename Repr>
TableStatus check_header_fields(const common::TableHeader& h) {
  const bool is_fixed = static_cast<common::ScalarKind>(h.kind) == common::ScalarKind::kFixed;
  const std::uint8_t qs[6] = {h.q_px, h.q_coef, h.q_inv_scale, h.q_inv_cell, h.q_guess_lin, h.q_guess_off};
  if (h.reserved8 != 0u || h.reserved32 != 0u) return TableStatus::kReservedNonZero;
  for (int k = 0; k < 6; ++k) {
    if (is_fixed ? (qs[k] > common::kMaxQ) : (qs[k] != 0u)) return TableStatus::kReservedNonZero;
  }
  // Recorded and checked, not used by the walk (common::kMaxLookupSteps).
  if (h.lookup_steps < 1u || h.lookup_steps > common::kMaxLookupSteps) return TableStatus::kLookupUnbounded;
  if (h.detector_width < common::kMinDetectorDim || h.detector_width > common::kMaxDetectorDim ||
      h.detector_height < common::kMinDetectorDim || h.detector_height > common::kMaxDetectorDim) {
    return TableStatus::kDimensionOutOfRange;
  }
  return TableStatus::kOk;
}

template <typename Table>
void decode_info(const common::TableHeader& h, Table& t) {
  t.info.format_version = h.version;
  t.info.stored_kind = static_cast<common::ScalarKind>(h.kind);
  t.info.detector_width = h.detector_width;
  t.info.detector_height = h.detector_height;
  t.info.nx = h.nx;
  t.info.ny = h.ny;
  t.info.lookup_steps = h.lookup_steps;
  t.info.scurve_phase_slope_q8 = 0;  // set by the S-curve block's decoder
  t.info.total_size = h.total_size;
  t.info.stored_crc = h.stored_crc;
  t.info.load_id = next_table_load_id();
}

/// The 31 head scalars: polynomial, pinhole, index guess, inv_cell.
template <typename Table>
TableStatus decode_head_scalars(const StoredScalars& num, Table& t) {
  using Codec = FieldCodec<typename Table::RuntimeScalar>;
  namespace sc = common::sc;
  FirstFailure ff;
  ff(Codec::px(num(sc::kCentreX), t.centre_x));
  ff(Codec::px(num(sc::kCentreY), t.centre_y));
  ff(Codec::inv_scale(num(sc::kInvScale), t.inv_scale));
  for (std::size_t k = 0; k < 9u; ++k) {
    ff(Codec::poly_coef(num(sc::kRx + k), t.rx[k]));
    ff(Codec::poly_coef(num(sc::kRy + k), t.ry[k]));
  }
  ff(Codec::px(num(sc::kF), t.f));
  ff(Codec::px(num(sc::kX0), t.x0));
  ff(Codec::px(num(sc::kY0), t.y0));
  ff(Codec::guess_lin(num(sc::kGuessUx), t.ux));
  ff(Codec::guess_lin(num(sc::kGuessUy), t.uy));
  ff(Codec::guess_off(num(sc::kGuessU0), t.u0));
  ff(Codec::guess_lin(num(sc::kGuessVx), t.vx));
  ff(Codec::guess_lin(num(sc::kGuessVy), t.vy));
  ff(Codec::guess_off(num(sc::kGuessV0), t.v0));
  ff(Codec::inv_cell(num(sc::kInvCell), t.inv_cell));
  return ff.status;
}

/// Nodes, cell coefficients and cell flags (a disabled cell's coefficients
/// are zeroed: the polynomial alone applies), then the zero padding.
template <typename Table>
TableStatus decode_mesh_scalars(const StoredScalars& num, const std::uint8_t* bytes, Table& t) {
  using Codec = FieldCodec<typename Table::RuntimeScalar>;
  const common::TableGeometry& g = num.h.geometry;
  FirstFailure ff;
  for (std::size_t k = 0; k < g.nodes; ++k) {
    ff(Codec::px(num.ref(g.node_x_index + k, num.h.q_px), t.node_x[k]));
    ff(Codec::px(num.ref(g.node_y_index + k, num.h.q_px), t.node_y[k]));
  }
  for (std::size_t c = 0; c < g.cells && ff.status == TableStatus::kOk; ++c) {
    for (std::int32_t m = 0; m < 4; ++m) {
      const std::size_t k = g.cell_index + 8u * c + static_cast<std::size_t>(m);
      ff(Codec::cell_coef(num.ref(k, num.h.q_coef), t.cell(c)[CellWord::gx(m)]));
      ff(Codec::cell_coef(num.ref(k + 4u, num.h.q_coef), t.cell(c)[CellWord::gy(m)]));
    }
    const std::uint8_t flags = bytes[g.flags_offset + c];
    if ((flags & ~common::kCellFlagsKnown) != 0) ff(TableStatus::kOutOfRange);
    t.cell_flags[c] = flags;
    if ((flags & common::kCellDisabled) != 0) {  // the polynomial alone applies
      for (std::int32_t m = 0; m < 4; ++m) {
        t.cell(c)[CellWord::gx(m)] = typename Table::Coef{};
        t.cell(c)[CellWord::gy(m)] = typename Table::Coef{};
      }
    }
  }
  if (ff.status != TableStatus::kOk) return ff.status;
  for (std::size_t k = g.flags_offset + g.cells; k < g.body_end; ++k) {
    if (bytes[k] != 0u) return TableStatus::kReservedNonZero;  // padding
  }
  return TableStatus::kOk;
}

/// Pixel-valued constants in the runtime representation: v = dim·numer/denom px.
template <typename Repr>
typename Repr::Px px_frac(std::int32_t dim, std::int32_t numer, std::int32_t denom) {
  using Px = typename Repr::Px;
  if constexpr (Repr::kFixed) {
    return static_cast<Px>(static_cast<std::int64_t>(dim) * Repr::kOnePx * numer / denom);
  } else {
    return static_cast<Px>(static_cast<Px>(dim) * static_cast<Px>(numer) / static_cast<Px>(denom));
  }
}

/// A premise's bound (load_premises.hpp) for a dimension of dim px.
template <typename Repr>
typename Repr::Px px_frac(std::int32_t dim, const DimFraction& b) {
  return px_frac<Repr>(dim, static_cast<std::int32_t>(b.numer), static_cast<std::int32_t>(b.denom));
}

/// The detector [lo, hi) and the clamp box [-W/4, 1.25W] x [-H/4, 1.25H]
/// (the nodes' range and f are decided on the stored numbers,
/// check_stored_geometry).
template <typename Table>
void derive_bounds(Table& t) {
  using Repr = typename Table::Repr;
  using Px = typename Table::Px;
  const std::int32_t W = t.info.detector_width;
  const std::int32_t H = t.info.detector_height;
  t.det_lo_x = px_frac<Repr>(1, -1, 2);
  t.det_lo_y = t.det_lo_x;
  t.det_hi_x = static_cast<Px>(px_frac<Repr>(W, 1, 1) - px_frac<Repr>(1, 1, 2));
  t.det_hi_y = static_cast<Px>(px_frac<Repr>(H, 1, 1) - px_frac<Repr>(1, 1, 2));
  t.box_lo_x = px_frac<Repr>(W, premise::kBoxLo);
  t.box_hi_x = px_frac<Repr>(W, premise::kBoxHi);
  t.box_lo_y = px_frac<Repr>(H, premise::kBoxLo);
  t.box_hi_y = px_frac<Repr>(H, premise::kBoxHi);
}

/// Edge line A -> B: side = a·x + b·y + c with a = -(By-Ay), b = Bx-Ax,
/// c = (By-Ay)·Ax - (Bx-Ax)·Ay (exact integers in fixed point; computed in
/// double, then rounded, for float).
template <typename Table>
typename Table::Edge make_edge(const Table& t, std::int32_t ia, std::int32_t ib) {
  using Px = typename Table::Px;
  typename Table::Edge e{};
  if constexpr (Table::Repr::kFixed) {
    e = q16_edge_line(t.node_x[ia], t.node_y[ia], t.node_x[ib], t.node_y[ib]);
  } else {
    const double ax = static_cast<double>(t.node_x[ia]), ay = static_cast<double>(t.node_y[ia]);
    const double dx = static_cast<double>(t.node_x[ib]) - ax;
    const double dy = static_cast<double>(t.node_y[ib]) - ay;
    e.a = static_cast<Px>(-dy);
    e.b = static_cast<Px>(dx);
    e.c = static_cast<Px>(dy * ax - dx * ay);
  }
  return e;
}

/// The mesh edges for the walk, and each cell's origin node in its record.
template <typename Table>
void derive_edges(Table& t) {
  const std::int32_t nx = t.info.nx;
  const std::int32_t ny = t.info.ny;
  for (std::int32_t j = 0; j + 1 < ny; ++j) {
    for (std::int32_t i = 0; i < nx; ++i) t.set_edge(j * nx + i, make_edge(t, j * nx + i, (j + 1) * nx + i));
    for (std::int32_t i = 0; i + 1 < nx; ++i) {
      t.cell(static_cast<std::size_t>(j * (nx - 1) + i))[CellWord::kAx] = t.node_x[j * nx + i];
      t.cell(static_cast<std::size_t>(j * (nx - 1) + i))[CellWord::kAy] = t.node_y[j * nx + i];
    }
  }
  for (std::int32_t j = 0; j < ny; ++j) {
    for (std::int32_t i = 0; i + 1 < nx; ++i) {
      t.set_edge(static_cast<std::int32_t>(Table::kHEdge0) + j * (nx - 1) + i, make_edge(t, j * nx + i, j * nx + i + 1));
    }
  }
}

/// Mean of `count` values v[first + k·stride] (same summation order as the
/// ground; fixed point rounds to nearest).
template <typename Repr>
typename Repr::Px node_mean(const typename Repr::Px* v, std::int32_t first, std::int32_t stride, std::int32_t count) {
  using Px = typename Repr::Px;
  if constexpr (Repr::kFixed) {
    std::int64_t sum = 0;
    for (std::int32_t k = 0; k < count; ++k) sum += v[first + k * stride];
    return static_cast<Px>(sum >= 0 ? (sum + count / 2) / count : -((-sum + count / 2) / count));
  } else {
    Px sum = Px(0);
    for (std::int32_t k = 0; k < count; ++k) sum += v[first + k * stride];
    return sum / static_cast<Px>(count);
  }
}

/// Column and row means for the rim rule.
template <typename Table>
void derive_means(Table& t) {
  using Repr = typename Table::Repr;
  const std::int32_t nx = t.info.nx;
  const std::int32_t ny = t.info.ny;
  for (std::int32_t c = 0; c < nx; ++c) t.col_mean_x[c] = node_mean<Repr>(t.node_x, c, nx, ny);
  for (std::int32_t r = 0; r < ny; ++r) t.row_mean_y[r] = node_mean<Repr>(t.node_y, r * nx, 1, nx);
}

/// 1/f in the runtime's form (fixed point: a ScaledMul within the
/// corrector's shift range). The premises of the fixed-point range analysis
/// (corrector.hpp) are decided for every runtime on the stored numbers
/// (check_stored_geometry), so that all accept and refuse the same tables.
template <typename Table>
TableStatus derive_inv_f(Table& t) {
  using Repr = typename Table::Repr;
  using Px = typename Table::Px;
  if constexpr (Repr::kFixed) {
    if (!fixed_inv_f(t.f, t.inv_f)) return TableStatus::kOutOfRange;
    if (t.inv_f.shift < Repr::kMinShiftInvF || t.inv_f.shift > Repr::kMaxShiftInvF) return TableStatus::kOutOfRange;
  } else {
    t.inv_f = static_cast<Px>(1) / t.f;
  }
  return TableStatus::kOk;
}

/// The rim rule's thresholds as lines, for the grid's threshold splits:
/// side = X - x (column c: positive left of x = X) and y - Y (row r:
/// positive above y = Y); exact in every representation (one subtraction).
/// Then the float/double products that save the corrector a multiply.
template <typename Table>
void derive_lines_and_products(Table& t) {
  const std::int32_t nx = t.info.nx;
  const std::int32_t ny = t.info.ny;
  for (std::int32_t c = 0; c < nx; ++c) {
    typename Table::Edge e{};
    e.a = -1;
    e.b = 0;
    e.c = t.col_mean_x[c];
    t.set_edge(static_cast<std::int32_t>(Table::kMaxVEdges) + c, e);
  }
  for (std::int32_t r = 0; r < ny; ++r) {
    typename Table::Edge e{};
    e.a = 0;
    e.b = 1;
    e.c = -static_cast<typename Table::Repr::EdgeC>(t.row_mean_y[r]);
    t.set_edge(static_cast<std::int32_t>(Table::kRowThreshold0) + r, e);
  }
  if constexpr (!Table::Repr::kFixed) {
    t.centre_xs = t.centre_x * t.inv_scale;
    t.centre_ys = t.centre_y * t.inv_scale;
    t.f_sq = t.f * t.f;
    for (std::size_t c = 0; c < static_cast<std::size_t>((nx - 1) * (ny - 1)); ++c) {  // bounded by kMaxCells
      t.cell(c)[CellWord::kAs] = t.cell(c)[CellWord::kAx] * t.inv_cell;
      t.cell(c)[CellWord::kAt] = t.cell(c)[CellWord::kAy] * t.inv_cell;
    }
  }
}

/// Structure, capacity, CRC, header fields, finiteness and the stored
/// scalars (everything read from the bytes of the version-1 body).
template <typename Table>
TableStatus decode_fields(const std::uint8_t* bytes, std::size_t len, Table& t, common::TableHeader& h) {
  TableStatus st = common::parse_table_header(bytes, len, h);
  if (st != TableStatus::kOk) return st;
  if (h.nx > Table::kMaxNx || h.ny > Table::kMaxNy) return TableStatus::kExceedsCapacity;
  if (!common::table_crc_ok(bytes, h)) return TableStatus::kBadCrc;
  st = check_header_fields<typename Table::Repr>(h);
  if (st != TableStatus::kOk) return st;
  const StoredScalars num{bytes, h};
  // Finite first (so a NaN anywhere reports kNonFinite), then convert.
  const StoredRun run = body_run(bytes, h);
  for (std::size_t k = 0; k < h.geometry.scalar_count; ++k) {  // bounded by the capacity's scalar count
    if (!stored_finite(run.first + run.width * k, run.kind)) return TableStatus::kNonFinite;
  }
  decode_info(h, t);
  st = decode_head_scalars(num, t);
  if (st != TableStatus::kOk) return st;
  st = decode_mesh_scalars(num, bytes, t);
  if (st != TableStatus::kOk) return st;
  // The fixed-point runtime's own premise on the detector: after every check
  // of the fields that all runtimes make, so that a NaN, a reserved byte or a
  // value out of range gets the same status from every runtime.
  if constexpr (Table::Repr::kFixed) {
    if (h.detector_width > Table::Repr::kMaxDetector || h.detector_height > Table::Repr::kMaxDetector) {
      return TableStatus::kOutOfRange;
    }
  }
  return TableStatus::kOk;
}

/// Fills m from the stored table (kOk from check_stored_geometry, so every
/// node and the guess convert): the fixed-point decoder's values. Bounded by
/// the capacity (the header's nx, ny were checked against it).
template <std::size_t MaxNx, std::size_t MaxNy>
void fill_exact_lookup_mesh(const std::uint8_t* bytes, const common::TableHeader& h, ExactLookupMesh<MaxNx, MaxNy>& m) {
  const plausibility::StoredTable v{bytes, &h};
  stored_geometry::StoredGuess g;
  (void)stored_geometry::read_guess(v, g);  // converts: check_stored_geometry read it
  m.info.nx = h.nx;
  m.info.ny = h.ny;
  m.ux = g.ux;
  m.uy = g.uy;
  m.vx = g.vx;
  m.vy = g.vy;
  m.u0 = g.u0;
  m.v0 = g.v0;
  const std::int32_t nodes = m.info.nx * m.info.ny;
  for (std::int32_t k = 0; k < nodes && k < static_cast<std::int32_t>(MaxNx * MaxNy); ++k) {
    std::int64_t x = 0, y = 0;
    (void)v.node(k, x, y);  // in [-W/2, 1.5 W] (check_stored_geometry)
    m.node_x[k] = static_cast<std::int32_t>(x);
    m.node_y[k] = static_cast<std::int32_t>(y);
  }
  using R = TableRepr<FixedPx>;
  for (std::int32_t c = 0; c < m.info.nx; ++c) m.col_mean_x[c] = node_mean<R>(m.node_x, c, m.info.nx, m.info.ny);
  for (std::int32_t r = 0; r < m.info.ny; ++r) m.row_mean_y[r] = node_mean<R>(m.node_y, r * m.info.nx, 1, m.info.nx);
}

/// Whether the table's mesh needs the exact lookup and, for a floating
/// runtime, its integers. The exact lookup's arithmetic is the fixed-point
/// runtime's, whose ranges hold for a detector of at most 8192 px: a wider
/// detector with a mesh that needs it is refused (kBadMesh; the fixed-point
/// runtime refuses every such detector already).
template <typename Table>
TableStatus derive_exact_lookup(const std::uint8_t* bytes, const common::TableHeader& h, bool ill, Table& t) {
  t.info.exact_lookup = ill ? 1u : 0u;
  if constexpr (!Table::Repr::kFixed) t.exact_mesh.info = {};
  if (!ill) return TableStatus::kOk;
  constexpr std::int32_t kMax = TableRepr<FixedPx>::kMaxDetector;
  if (h.detector_width > kMax || h.detector_height > kMax) return TableStatus::kBadMesh;
  if constexpr (!Table::Repr::kFixed) fill_exact_lookup_mesh(bytes, h, t.exact_mesh);
  return TableStatus::kOk;
}

/// Geometry derived from the fields, and the premises it must satisfy.
template <typename Table>
TableStatus derive_geometry(const std::uint8_t* bytes, const common::TableHeader& h, Table& t) {
  bool ill = false;
  TableStatus st = check_stored_geometry(bytes, h, &ill);
  if (st != TableStatus::kOk) return st;
  st = derive_exact_lookup(bytes, h, ill, t);
  if (st != TableStatus::kOk) return st;
  derive_bounds(t);
  derive_edges(t);
  derive_means(t);
  st = derive_inv_f(t);
  if (st != TableStatus::kOk) return st;
  derive_lines_and_products(t);
  return TableStatus::kOk;
}

/// The optional blocks of a version-2 table (common/table_blocks.hpp): the
/// container's rules, then the S-curve block's own checks (the thermal
/// block's come after the body's plausibility, decode_table). A version-1
/// table has none; either way t.scurve and t.thermal are reset first (the
/// slot may hold an older table's).
template <typename Table>
TableStatus decode_blocks(const std::uint8_t* bytes, const common::TableHeader& h, Table& t, common::BlockList& list) {
  t.scurve.bins = 0;
  t.thermal.order = 0;
  list = common::BlockList{};
  if (h.version == common::kFormatVersionPlain) return TableStatus::kOk;
  const TableStatus st = common::parse_table_blocks(bytes, h.geometry.body_end, h.geometry.crc_offset, list);
  if (st != TableStatus::kOk) return st;
  // The recalibration block holds provenance only; its layout is checked.
  const common::BlockRef* recal = list.find(common::BlockTag::kRecalibration);
  if (recal != nullptr) {
    const TableStatus rs = common::check_recalibration_block(bytes, *recal);
    if (rs != TableStatus::kOk) return rs;
  }
  const common::BlockRef* scurve = list.find(common::BlockTag::kScurve);
  if (scurve != nullptr) return decode_scurve_block(bytes, *scurve, h, t);
  return TableStatus::kOk;
}

/// The clamp box of off-detector stars, narrowed to where the polynomial's
/// normalised coordinates stay within the ±1.5 that the fixed-point corrector
/// clamps them to (corrector.hpp): |x - centre|·inv_scale <= 1.5. The
/// detector itself maps inside ±1.5 (check_premises), so only the box's rim
/// beyond it can shrink; with it, every runtime corrects an off-detector star
/// at the same point, and their vectors agree there as they do on the
/// detector. Done after every premise check (they are made on the whole box),
/// in each runtime's own arithmetic: a rounding of the narrowed edge moves a
/// star's clamp point by far less than a pixel's rounding, and the
/// correction is continuous there.
template <typename Table>
void narrow_clamp_box(Table& t) {
  using Px = typename Table::Px;
  auto narrow = [](Px centre, Px half, Px& lo, Px& hi) {
    lo = centre - half > lo ? static_cast<Px>(centre - half) : lo;
    hi = centre + half < hi ? static_cast<Px>(centre + half) : hi;
  };
  if constexpr (Table::Repr::kFixed) {
    // 1.5 / (m·2^-shift) px in Q16 = 3·2^(shift + 15) / m, rounded down (inside
    // the ±1.5); beyond 2^61 it exceeds every box (m < 2^31), nothing to narrow.
    const std::int32_t e = t.inv_scale.shift + 15;
    if (t.inv_scale.m <= 0 || e < 0 || e > 61) return;
    const std::int64_t half = (std::int64_t{3} << e) / t.inv_scale.m;
    if (half > std::int64_t{1} << 30) return;  // beyond every box (|box| < 2^30 raw)
    const Px h = static_cast<Px>(half);
    narrow(t.centre_x, h, t.box_lo_x, t.box_hi_x);
    narrow(t.centre_y, h, t.box_lo_y, t.box_hi_y);
  } else {
    const Px h = static_cast<Px>(Px(1.5) / t.inv_scale);
    narrow(t.centre_x, h, t.box_lo_x, t.box_hi_x);
    narrow(t.centre_y, h, t.box_lo_y, t.box_hi_y);
  }
}

/// Margin of the lookup grid beyond the detector when the table corrects the
/// centroid before the lookup: the S-curve moves an on-detector centroid by
/// at most kScurveMaxCorrectionPx (plus rounding), never off the grid.
inline constexpr std::int32_t kScurveGridMarginPx = 2;
static_assert(common::kScurveMaxCorrectionPx < kScurveGridMarginPx, "grid margin covers the S-curve");

}  // namespace detail

/// Decodes and validates `len` bytes into `t`. On any status but kOk the
/// content of `t` is unspecified (TableStore only ever decodes into its
/// inactive slot). Bounded: every loop runs over at most the capacity.
template <typename Scalar, std::size_t NX, std::size_t NY>
common::TableStatus decode_table(const std::uint8_t* bytes, std::size_t len, CoefficientTable<Scalar, NX, NY>& t) {
  using common::TableStatus;
  common::TableHeader h;
  TableStatus st = detail::decode_fields(bytes, len, t, h);
  if (st != TableStatus::kOk) return st;
  st = detail::derive_geometry(bytes, h, t);
  if (st != TableStatus::kOk) return st;
  common::BlockList blocks;
  st = detail::decode_blocks(bytes, h, t, blocks);
  if (st != TableStatus::kOk) return st;
  // What a lens can do (table_plausibility.hpp): read from the stored
  // numbers, so every runtime decides alike.
  st = detail::check_table_plausible(bytes, h);
  if (st != TableStatus::kOk) return st;
  // The temperature model: the same premises at every usable temperature.
  const common::BlockRef* thermal = blocks.find(common::BlockTag::kThermal);
  if (thermal != nullptr) {
    st = detail::decode_thermal_block(bytes, *thermal, h, t);
    if (st != TableStatus::kOk) return st;
  }
  // The star weights (optional): checked like every block, returned per star.
  st = detail::decode_sigma_block(bytes, blocks, t);
  if (st != TableStatus::kOk) return st;
  detail::narrow_clamp_box(t);
  detail::build_lookup_grid(t, t.scurve.bins != 0 ? detail::kScurveGridMarginPx : 0);
  return TableStatus::kOk;
}

}  // namespace starcal::flight
