// The decoded, validated coefficient table in the runtime's own
// representation, with compile-time capacity (no heap): what the corrector
// reads. Produced only by decode_table() (table_decoder.hpp).
//
// Representation per runtime scalar:
//   double / float : every field in that type.
//   FixedPx (Q16)  : integers with fixed Q formats (see TableRepr<FixedPx> and
//                    the range analysis in corrector.hpp).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "starcal/flight/scrub_sum.hpp"
#include "starcal/common/status.hpp"
#include "starcal/common/table_layout.hpp"
#include "starcal/flight/edge_line.hpp"
#include "starcal/flight/exact_lookup_mesh.hpp"
#include "starcal/flight/fixed.hpp"
#include "starcal/flight/load_premises.hpp"
#include "starcal/flight/scurve_table.hpp"
#include "starcal/flight/sigma_table.hpp"
#include "starcal/flight/stored_number.hpp"
#include "starcal/flight/thermal_table.hpp"

namespace starcal::flight {

template <typename Scalar>
struct TableRepr;

template <typename T>
struct FloatRepr {
  using Px = T;        // pixel positions and lengths
  using EdgeA = T;     // edge line slopes (px)
  using EdgeC = T;     // edge line offsets (px²)
  using Coef = T;      // corrections, px
  using Mul = T;       // 1/px factors
  using GuessLin = T;  // cells per px
  using GuessOff = T;  // cells
  using Vec = T;       // star vector components
  static constexpr bool kFixed = false;
  // |inv_scale|, |inv_cell| (1/px) a floating runtime accepts; the fixed
  // runtime bounds them by its shift range instead (FieldCodec<FixedPx>).
  static constexpr double kMaxMul = 65536.0;
};
template <>
struct TableRepr<double> : FloatRepr<double> {};
template <>
struct TableRepr<float> : FloatRepr<float> {};

/// Fixed-point representation (Q formats of corrector.hpp's range analysis).
template <>
struct TableRepr<FixedPx> {
  using Px = std::int32_t;        // Q16
  using EdgeA = std::int32_t;     // Q16 node differences
  using EdgeC = std::int64_t;     // Q32
  using Coef = std::int32_t;      // Q20
  using Mul = detail::ScaledMul;  // m * 2^-shift
  using GuessLin = std::int32_t;  // Q30
  using GuessOff = std::int32_t;  // Q16
  using Vec = FixedUnit;          // Q30
  static constexpr bool kFixed = true;
  static constexpr std::int32_t kQPx = 16;
  static constexpr std::int32_t kQCoef = 20;
  static constexpr std::int32_t kQGuessLin = 30;
  static constexpr std::int32_t kQGuessOff = 16;
  static constexpr std::int64_t kOnePx = fx::pow2(kQPx);      // 1 px in Q16 (positions)
  static constexpr std::int64_t kOneCoef = fx::pow2(kQCoef);  // 1 px in Q20 (corrections, local s and t)
  static constexpr std::int64_t kOneVec = fx::pow2(FixedUnit::kFracBits);  // 1.0 in Q30 (unit vectors, a, b)
  // Q formats of the corrector's intermediates (corrector.hpp, range analysis):
  static constexpr std::int32_t kQNorm = 29;            // xn, yn (eq. 7 normalised coordinates), monomials
  static constexpr std::int32_t kQLocal = kQCoef;       // s, t (eq. 8 cell coordinates, cells)
  static constexpr std::int32_t kQEx = 18;              // ex, ey = x0 - x' (eq. 10)
  // Shift offsets. A Q(a) value times a ScaledMul m·2^-shift is Q(a + shift);
  // the corrector rounds it to Q(b) by shift - (b - a): the offset b - a.
  static constexpr std::int32_t kShiftNorm = kQNorm - kQPx;               // Q16 px · inv_scale -> Q29 xn
  static constexpr std::int32_t kShiftLocal = kQLocal - kQPx;             // Q16 px · inv_cell  -> Q20 s
  static constexpr std::int32_t kShiftVec = FixedUnit::kFracBits - kQEx;  // Q18 ex · inv_f     -> Q30 a
  /// fx::round_shift rounds by 1..62 bits: a stored factor is accepted when
  /// shift - offset lies in that range, i.e. shift in [offset + 1, offset + 62].
  static constexpr std::int32_t kMinRoundShift = 1;
  static constexpr std::int32_t kMaxRoundShift = 62;
  static constexpr int kMulBitsInvScale = 31;
  /// inv_scale's shift range (inv_scale in about [2^-45, 2^17)). Every
  /// runtime applies it (table_decoder.hpp), so that all accept the same tables.
  static constexpr std::int32_t kMinShiftInvScale = kShiftNorm + kMinRoundShift;
  static constexpr std::int32_t kMaxShiftInvScale = kShiftNorm + kMaxRoundShift;
  static constexpr int kMulBitsInvCell = 31;
  /// inv_cell's shift range. Every runtime applies it.
  static constexpr std::int32_t kMinShiftInvCell = kShiftLocal + kMinRoundShift;
  static constexpr std::int32_t kMaxShiftInvCell = kShiftLocal + kMaxRoundShift;
  static constexpr int kMulBitsInvF = 30;
  /// 1/f's shift range (derived at load from f; the fixed-point decoder's check).
  static constexpr std::int32_t kMinShiftInvF = kShiftVec + kMinRoundShift;
  static constexpr std::int32_t kMaxShiftInvF = kShiftVec + kMaxRoundShift;
  static constexpr std::int32_t kMaxDetector = 8192;   // px
  static constexpr std::int64_t kMaxPolyCoef = detail::premise::kPolyCoefMaxPx;  // px, |rx[k]|, |ry[k]|
  static constexpr std::int64_t kMaxCellCoef = 512;    // px, |g|
  static constexpr std::int64_t kMaxCorrection = 2048; // px, clamp of the total Δ
  static constexpr std::int64_t kMaxLocal = 32;        // |s|, |t| clamp (cells)
  static constexpr std::int64_t kMaxGuessLin = 1;      // cells per px, |ux|, |uy|, |vx|, |vy|
  static constexpr std::int64_t kMaxStoredPx = detail::premise::kFocalMaxPx;  // px, |stored pixel values| (float runtimes) and f
  static constexpr std::int64_t kMaxGuessOff = 16384;  // cells, |u0|, |v0| of the lattice-index guess
  // |xn|, |yn| (eq. 7 normalised coordinates) anywhere in the detector: 1.5 in Q29.
  static constexpr std::int64_t kMaxNormQ29 = 3 * fx::pow2(kQNorm - 1);
  // The detector's low edge, -0.5 px in Q16 (pixel centres at integers).
  static constexpr std::int64_t kDetLoQ16 = -fx::pow2(kQPx - 1);
};
// Why the names agree (each fails if one of the numbers it relates changes alone):
namespace detail {
using FixedRepr = TableRepr<FixedPx>;
// The pixel format is FixedPx's, the vector format FixedUnit's: the corrector
// reads inputs and writes outputs in them.
static_assert(FixedRepr::kQPx == FixedPx::kFracBits && FixedRepr::kOneVec == fx::pow2(FixedUnit::kFracBits),
              "Q16 pixels in, Q30 vectors out");
// The corrector rounds by shift - offset; the decoder's range keeps that in
// fx::round_shift's domain [1, 62] for every accepted table.
static_assert(FixedRepr::kMinShiftInvScale - FixedRepr::kShiftNorm == 1 &&
                  FixedRepr::kMaxShiftInvScale - FixedRepr::kShiftNorm == 62,
              "inv_scale's accepted shifts give the corrector's xn rounding 1..62 bits");
static_assert(FixedRepr::kMinShiftInvCell - FixedRepr::kShiftLocal == 1 &&
                  FixedRepr::kMaxShiftInvCell - FixedRepr::kShiftLocal == 62,
              "inv_cell's accepted shifts give the corrector's s, t rounding 1..62 bits");
static_assert(FixedRepr::kMinShiftInvF - FixedRepr::kShiftVec == 1 && FixedRepr::kMaxShiftInvF - FixedRepr::kShiftVec == 62,
              "1/f's accepted shifts give the corrector's a, b rounding 1..62 bits");
// The corrector's constant conversions between the formats: Q16 -> Q18 by
// x4 and Q20 -> Q18 by 2 bits (ex), Q20 -> Q16 by 4 bits (the output);
// the ranges in corrector.hpp's analysis are worked out for these formats.
static_assert(FixedRepr::kQEx - FixedRepr::kQPx == 2 && FixedRepr::kQCoef - FixedRepr::kQEx == 2 &&
                  FixedRepr::kQNorm == 29 && FixedRepr::kQLocal == 20,
              "the range analysis of corrector.hpp is for Q16 px, Q18 ex, Q20 corrections, Q29 xn");

/// 1/f from f in Q16 (F): 2^16/F = round(2^62/F)·2^(16-62), as m·2^-shift
/// with a kMulBitsInvF-bit m. The decoder (table_decoder.hpp) and a frame's
/// optics (frame_optics.hpp) derive it alike; false for F <= 0.
inline bool fixed_inv_f(std::int64_t F, ScaledMul& out) {
  if (F <= 0) return false;
  constexpr int kNumer = 62;  // the largest power of two an int64 quotient starts from
  return scaled_from_parts((fx::pow2(kNumer) + F / 2) / F, FixedRepr::kQPx - kNumer, FixedRepr::kMulBitsInvF, out);
}
}  // namespace detail
static_assert(TableRepr<FixedPx>::kMaxNormQ29 == 3 * fx::pow2(28), "1.5 in Q29");
// The exact lookup of a floating runtime is the fixed-point runtime's lookup.
using ExactRepr = ExactLookupRepr;
static_assert(std::is_same<ExactRepr::Px, TableRepr<FixedPx>::Px>::value &&
                  std::is_same<ExactRepr::GuessLin, TableRepr<FixedPx>::GuessLin>::value &&
                  std::is_same<ExactRepr::GuessOff, TableRepr<FixedPx>::GuessOff>::value &&
                  std::is_same<ExactLookupMesh<2, 2>::Edge,
                               EdgeLine<TableRepr<FixedPx>::EdgeA, TableRepr<FixedPx>::EdgeC>>::value &&
                  ExactRepr::kOnePx == TableRepr<FixedPx>::kOnePx,
              "the exact lookup's types are the fixed-point runtime's");
static_assert(TableRepr<FixedPx>::kDetLoQ16 == -fx::pow2(TableRepr<FixedPx>::kQPx - 1), "-0.5 px in Q16");

/// Header facts kept with the decoded table (for telemetry and inspect).
struct TableInfo {
  std::uint16_t format_version = 0;
  common::ScalarKind stored_kind{};  // zero until decoded (keeps static tables in .bss)
  std::uint8_t lookup_steps = 0;
  std::uint16_t detector_width = 0;
  std::uint16_t detector_height = 0;
  std::int32_t nx = 0;
  std::int32_t ny = 0;
  /// The S-curve's largest phase slope (px of correction per px of centroid,
  /// Q8, rounded up; 0 without an S-curve), decided in integers on the stored
  /// numbers, so the same in every runtime: the centroid's rounding before
  /// the correction is amplified by at most 1 + this (docs/table-format.md).
  /// Sits in what was padding.
  std::uint16_t scurve_phase_slope_q8 = 0;
  /// A new value at every decode (next_table_load_id): what a frame's optics
  /// are tied to (frame_optics.hpp), so that a frame never outlives the load
  /// it was made from, whatever the content. Sits in what was padding.
  std::uint16_t load_id = 0;
  std::uint32_t total_size = 0;
  std::uint32_t stored_crc = 0;  ///< the packed table's CRC-32 (identifies the content)
  /// 1 when some cell of the mesh is not well-conditioned (folded, nearly
  /// straight at a corner, or with an edge shorter than about 1/32 px;
  /// stored_geometry.hpp, decided on the stored numbers, so the same in
  /// every runtime): then every runtime finds every star's cell with the
  /// fixed-point runtime's exact lookup (exact_lookup_mesh.hpp), and the
  /// lookup grid resolves no star. 0 otherwise.
  std::uint8_t exact_lookup = 0;
};

namespace detail {

/// Decodes so far, process-wide (constant-initialised, no constructor).
inline std::atomic<std::uint32_t> g_table_loads{0u};

/// The identity of the next decode: 1..65535, cycling (never 0, the value
/// of a table never decoded).
inline std::uint16_t next_table_load_id() {
  const std::uint32_t n = g_table_loads.fetch_add(1u);
  return static_cast<std::uint16_t>(n % 65535u + 1u);
}

}  // namespace detail

/// Word offsets of one cell's record in CoefficientTable::cell_words. The x
/// and y coefficients of each term sit side by side, so that a vectorised
/// float batch fetches both with one 64-bit gather (frame_corrector.hpp).
struct CellWord {
  static constexpr std::int32_t kCount = 12;
  /// Δx = gx0 + gx1·s + gx2·t + gx3·s·t (eq. 8, local form), likewise Δy.
  static constexpr std::int32_t gx(std::int32_t m) { return 2 * m; }
  static constexpr std::int32_t gy(std::int32_t m) { return 2 * m + 1; }
  static constexpr std::int32_t kAs = 8;   ///< float/double only, derived at load: ax·inv_cell and
  static constexpr std::int32_t kAt = 9;   ///< ay·inv_cell, so that s = x·inv_cell - as is one multiply-add
  static constexpr std::int32_t kAx = 10;  ///< the cell's origin node (i, j), copied here so that
  static constexpr std::int32_t kAy = 11;  ///< one index reaches everything the term needs
};
static_assert(CellWord::gy(0) == CellWord::gx(0) + 1 && CellWord::kAt == CellWord::kAs + 1, "pairs adjacent");

template <typename Scalar, std::size_t MaxNx, std::size_t MaxNy>
struct CoefficientTable {
  static_assert(MaxNx >= common::kMinMeshDim && MaxNy >= common::kMinMeshDim,
                "starcal capacity <Scalar, MaxNx, MaxNy> (TableStore, CoefficientTable): MaxNx and MaxNy are mesh "
                "nodes per axis and must be at least 2");
  static_assert(MaxNx <= common::kMaxMeshDim && MaxNy <= common::kMaxMeshDim,
                "starcal capacity <Scalar, MaxNx, MaxNy> (TableStore, CoefficientTable): MaxNx and MaxNy are mesh "
                "nodes per axis and must be at most 128, the table format's limit");
  using Repr = TableRepr<Scalar>;
  using RuntimeScalar = Scalar;
  using Px = typename Repr::Px;
  using Coef = typename Repr::Coef;
  using Mul = typename Repr::Mul;
  static constexpr std::size_t kMaxNx = MaxNx;
  static constexpr std::size_t kMaxNy = MaxNy;
  static constexpr std::size_t kMaxNodes = MaxNx * MaxNy;
  static constexpr std::size_t kMaxCells = (MaxNx - 1u) * (MaxNy - 1u);
  static constexpr std::size_t kMaxVEdges = MaxNx * (MaxNy - 1u);  ///< (i,j)->(i,j+1), index j*nx+i
  static constexpr std::size_t kMaxHEdges = (MaxNx - 1u) * MaxNy;  ///< (i,j)->(i+1,j), index j*(nx-1)+i
  using Edge = EdgeLine<typename Repr::EdgeA, typename Repr::EdgeC>;
  /// Bound on any table this capacity can hold (checked before a size field is used).
  static constexpr std::size_t kMaxTableBytes = common::max_table_size(MaxNx, MaxNy);

  TableInfo info{};

  // Polynomial (eq. 7) in normalised coordinates.
  Px centre_x{}, centre_y{};
  Mul inv_scale{};
  Coef rx[9]{}, ry[9]{};

  // Pinhole (eq. 4, 10).
  Px f{}, x0{}, y0{};
  Mul inv_f{};  ///< derived at load: 1/f
  // Float/double only, derived at load: centre·inv_scale (xn = x·inv_scale -
  // centre_xs, one multiply-add) and f².
  Px centre_xs{}, centre_ys{}, f_sq{};

  // Affine lattice-index guess for the bounded cell walk.
  typename Repr::GuessLin ux{}, uy{}, vx{}, vy{};
  typename Repr::GuessOff u0{}, v0{};

  // Detector: valid centroids lie in [lo, hi) (pixel centres at integers).
  Px det_lo_x{}, det_hi_x{}, det_lo_y{}, det_hi_y{};
  // Fixed point only: inputs are clamped into this box before any arithmetic
  // (the range analysis depends on it); such stars are flagged off-detector.
  Px box_lo_x{}, box_hi_x{}, box_lo_y{}, box_hi_y{};

  // Zone mesh (eq. 8): nodes j*nx + i, cells j*(nx-1) + i.
  Mul inv_cell{};
  Px node_x[kMaxNodes]{};
  Px node_y[kMaxNodes]{};
  // Derived at load, for the rim rule: mean x of each node column, mean y of
  // each node row (the ground's zone_correction uses the same means).
  Px col_mean_x[MaxNx]{};
  Px row_mean_y[MaxNy]{};
  // Derived at load, used only while building the lookup grid: the x extent
  // of each node column and the y extent of each node row, so that a grid
  // bin is tested only against the cells whose bands it meets.
  Px col_lo_x[MaxNx]{};
  Px col_hi_x[MaxNx]{};
  Px row_lo_y[MaxNy]{};
  Px row_hi_y[MaxNy]{};
  // Derived at load: the mesh edges as lines, for the cell walk and the split
  // bins of the lookup grid, in one index space so that a grid entry names
  // any of them with one index (kGridEdgeShift):
  //   [0, kMaxVEdges)                 vertical edges, j*nx + i
  //   [kMaxVEdges, kHEdge0)           column thresholds of the rim rule: the
  //                                   line x = col_mean_x[c] at kMaxVEdges + c
  //   [kHEdge0, kRowThreshold0)       horizontal edges, kHEdge0 + j*(nx-1) + i
  //   [kRowThreshold0, kMaxEdges)     row thresholds: y = row_mean_y[r]
  // Splits across the first two kinds step +1 cell, across the last two
  // -(nx-1) (split_cell). Structure of arrays: a vectorised batch gathers each
  // coefficient with one instruction.
  static constexpr std::size_t kHEdge0 = kMaxVEdges + MaxNx;
  static constexpr std::size_t kRowThreshold0 = kHEdge0 + kMaxHEdges;
  static constexpr std::size_t kMaxEdges = kRowThreshold0 + MaxNy;
  // a and b side by side (edge_ab[2k], edge_ab[2k + 1]): one 64-bit gather
  // in the float batch.
  typename Repr::EdgeA edge_ab[2u * kMaxEdges]{};
  typename Repr::EdgeC edge_c[kMaxEdges]{};
  Edge edge(std::int32_t k) const { return Edge{edge_ab[2 * k], edge_ab[2 * k + 1], edge_c[k]}; }
  Edge vedge(std::int32_t k) const { return edge(k); }
  Edge hedge(std::int32_t k) const { return edge(static_cast<std::int32_t>(kHEdge0) + k); }
  void set_edge(std::int32_t k, const Edge& e) {
    edge_ab[2 * k] = e.a;
    edge_ab[2 * k + 1] = e.b;
    edge_c[k] = e.c;
  }
  // Per cell, CellWord::kCount words (the bilinear coefficients and the
  // origin node; Coef and Px are one type in every representation), one flat
  // array so that one index reaches a cell's record and a vectorised batch
  // can gather from it: cell_words[ci * CellWord::kCount + CellWord::gx(m)].
  static_assert(std::is_same<Coef, Px>::value, "cell words hold coefficients and positions");
  Coef cell_words[kMaxCells * static_cast<std::size_t>(CellWord::kCount)]{};
  Coef* cell(std::size_t ci) { return cell_words + ci * static_cast<std::size_t>(CellWord::kCount); }
  const Coef* cell(std::size_t ci) const { return cell_words + ci * static_cast<std::size_t>(CellWord::kCount); }
  std::uint8_t cell_flags[kMaxCells]{};

  // The pixel-phase (S-curve) correction of a version-2 table's S-curve
  // block (scurve_table.hpp), applied to the measured centroid before
  // everything else; bins == 0 without one.
  typename ScurveRepr<Scalar>::Type scurve{};

  // The temperature model of a version-2 table's thermal block
  // (thermal_table.hpp), evaluated once per frame into a FrameOptics
  // (frame_optics.hpp); order == 0 without one.
  typename ThermalRepr<Scalar>::Type thermal{};

  // The per-cell 1σ of a star direction of a version-2 table's star-weight
  // block (sigma_table.hpp), returned with each star by
  // weighted_corrector.hpp; cells == 0 without one.
  SigmaTable<typename SigmaRepr<Scalar>::Type, kMaxCells> sigma{};

  // Derived at load (build_lookup_grid, lookup_grid_builder.hpp): a lookup grid over
  // the detector [det_lo, det_hi) in square-ish bins of 2^grid_kx x 2^grid_ky
  // px, so that most stars find their cell with one load. A bin records
  //   - one cell, when its (slightly enlarged) rectangle lies strictly inside
  //     that enabled cell, with enabled neighbours;
  //   - a split: two neighbouring cells and the one mesh edge between them,
  //     when the rectangle lies inside their union and crosses only that
  //     edge: the star takes `cell` when side(edge) > 0, `cell + step` when
  //     side(edge) < 0 (step +1 across a vertical edge, -(nx-1) across a
  //     horizontal one), and the exact lookup on a tie;
  //   - the rim cell, extrapolated, when the rectangle is wholly outside the
  //     mesh within one rim-rule interval;
  //   - kGridSlow otherwise: the exact lookup (affine guess, edge tests, walk,
  //     rim rule).
  // Same cell as the exact lookup in every case. Row-major, grid_nx per row.
  // Bins per axis: 8 per mesh column up to 128, plus one so that a detector
  // of 2^n px gets 2^n / bin + 1 bins at the finer power of two (W = 1024 at
  // capacity >= 16: 8-px bins, 129 of them). Finer bins leave fewer stars to
  // the exact lookup (only bins crossed by two edges or the mesh border).
  static constexpr std::size_t kGridCapX = (8u * MaxNx < 128u ? 8u * MaxNx : 128u) + 1u;
  static constexpr std::size_t kGridCapY = (8u * MaxNy < 128u ? 8u * MaxNy : 128u) + 1u;
  // Entry: bits 0-13 cell index (kGridSlow: none), bit 14 extrapolated, bit 15
  // flagged cell (both bits are the star's status flags as they stand), bit 16
  // split, bits 17-31 the split edge's index in `edges`.
  using GridEntry = std::uint32_t;
  static constexpr std::uint32_t kGridCellMask = 0x3FFFu;
  static constexpr GridEntry kGridSlow = kGridCellMask;
  static constexpr std::uint32_t kGridStatusShift = 14u;
  static constexpr std::uint32_t kGridExtrapolated = 1u << 14;
  static constexpr std::uint32_t kGridFlagged = 1u << 15;
  static constexpr std::uint32_t kGridSplit = 1u << 16;
  static constexpr std::uint32_t kGridEdgeShift = 17u;
  static_assert(kMaxCells < kGridSlow, "cell index must fit a grid entry");
  static_assert(kMaxEdges <= (1u << (32u - kGridEdgeShift)), "edge index must fit a grid entry");
  static_assert(common::kStarExtrapolated == 1u && common::kStarFlaggedCell == 2u,
                "grid entry status bits are the star status flags");
  std::int32_t grid_kx = 0, grid_ky = 0;  ///< bin width / height = 2^k px
  std::int32_t grid_nx = 0, grid_ny = 0;  ///< bins used per row / column (0: no grid)
  Px grid_lo_x{}, grid_lo_y{};            ///< the grid's origin: det_lo, less a margin (build_lookup_grid)
  Px grid_inv_wx{}, grid_inv_wy{};        ///< float only: 2^-k exactly
  GridEntry grid[kGridCapX * kGridCapY]{};

  // Float/double only, filled at load when info.exact_lookup is set: the mesh
  // in the fixed-point runtime's integers, which the exact lookup walks
  // (exact_lookup_mesh.hpp). The fixed-point runtime walks its own fields.
  std::conditional_t<Repr::kFixed, NoExactLookupMesh, ExactLookupMesh<MaxNx, MaxNy>> exact_mesh{};
};

/// Every member of a TableInfo, in declaration order.
template <typename Visitor>
void for_each_member(const TableInfo& i, Visitor&& v) {
  v(i.format_version);
  v(i.stored_kind);
  v(i.lookup_steps);
  v(i.detector_width);
  v(i.detector_height);
  v(i.nx);
  v(i.ny);
  v(i.scurve_phase_slope_q8);
  v(i.load_id);
  v(i.total_size);
  v(i.stored_crc);
  v(i.exact_lookup);
}

/// Every member of the decoded table, in declaration order: the one list of
/// what the table holds. decoded_checksum feeds the elements in use to the
/// scrub's sums; the member-coverage test checks, with the capacities, that the list
/// spans the whole object, so that a member added to CoefficientTable but not
/// here fails that test instead of silently falling outside the scrub.
///
/// Visitor protocol: v(member) for one member (a number, an enum, or a struct
/// with its own for_each_member), v(first, used, capacity) for an array of
/// numbers of which the first `used` elements are in use (0 <= used <=
/// capacity; counts come from the table's own dimensions, bounded first, so
/// that a table that never decoded lists nothing in use).
template <typename Scalar, std::size_t MaxNx, std::size_t MaxNy, typename Visitor>
void for_each_member(const CoefficientTable<Scalar, MaxNx, MaxNy>& t, Visitor&& v) {
  using Table = CoefficientTable<Scalar, MaxNx, MaxNy>;
  const std::size_t nx = static_cast<std::size_t>(t.info.nx), ny = static_cast<std::size_t>(t.info.ny);
  const bool dims_ok = nx >= 2u && ny >= 2u && nx <= MaxNx && ny <= MaxNy;
  const std::size_t nodes = dims_ok ? nx * ny : 0u, cells = dims_ok ? (nx - 1u) * (ny - 1u) : 0u;
  // Edge indices in use: everything below the last row threshold (the gap
  // of MaxNx - nx unused column thresholds in between is fed as it stands).
  const std::size_t edges = dims_ok ? Table::kRowThreshold0 + ny : 0u;
  const bool grid_ok = t.grid_nx >= 0 && t.grid_ny >= 0 && static_cast<std::size_t>(t.grid_nx) <= Table::kGridCapX &&
                       static_cast<std::size_t>(t.grid_ny) <= Table::kGridCapY;
  const std::size_t bins = grid_ok ? static_cast<std::size_t>(t.grid_nx) * static_cast<std::size_t>(t.grid_ny) : 0u;
  v(t.info);
  v(t.centre_x); v(t.centre_y); v(t.inv_scale); v(t.rx, 9u, 9u); v(t.ry, 9u, 9u);
  v(t.f); v(t.x0); v(t.y0); v(t.inv_f); v(t.centre_xs); v(t.centre_ys); v(t.f_sq);
  v(t.ux); v(t.uy); v(t.vx); v(t.vy); v(t.u0); v(t.v0);
  v(t.det_lo_x); v(t.det_hi_x); v(t.det_lo_y); v(t.det_hi_y);
  v(t.box_lo_x); v(t.box_hi_x); v(t.box_lo_y); v(t.box_hi_y);
  v(t.inv_cell); v(t.node_x, nodes, Table::kMaxNodes); v(t.node_y, nodes, Table::kMaxNodes);
  v(t.col_mean_x, dims_ok ? nx : 0u, MaxNx); v(t.row_mean_y, dims_ok ? ny : 0u, MaxNy);
  // Read only while the grid is built at load: an upset after it changes no
  // answer, so nothing of them is in use for the scrub.
  v(t.col_lo_x, 0u, MaxNx); v(t.col_hi_x, 0u, MaxNx); v(t.row_lo_y, 0u, MaxNy); v(t.row_hi_y, 0u, MaxNy);
  v(t.edge_ab, 2u * edges, 2u * Table::kMaxEdges); v(t.edge_c, edges, Table::kMaxEdges);
  constexpr std::size_t kWords = static_cast<std::size_t>(CellWord::kCount);
  v(t.cell_words, cells * kWords, Table::kMaxCells * kWords); v(t.cell_flags, cells, Table::kMaxCells);
  v(t.scurve);
  v(t.thermal);
  v(t.sigma);
  v(t.grid_kx); v(t.grid_ky); v(t.grid_nx); v(t.grid_ny);
  v(t.grid_lo_x); v(t.grid_lo_y); v(t.grid_inv_wx); v(t.grid_inv_wy);
  v(t.grid, bins, Table::kGridCapX * Table::kGridCapY);
  v(t.exact_mesh);
}

namespace detail {

template <typename T>
constexpr bool kMemberIsNumber = std::is_arithmetic<T>::value || std::is_enum<T>::value;

/// for_each_member visitor: the scrub's sums over the elements in use,
/// number by number in their object bytes (never the padding between
/// members, whose bytes are not defined).
struct MemberSum {
  ScrubSum sum;
  template <typename T>
  void operator()(const T* first, std::size_t used, std::size_t capacity) {
    static_assert(kMemberIsNumber<T>, "arrays of numbers only: a struct lists its own members");
    const std::size_t n = used < capacity ? used : capacity;
    sum.add(reinterpret_cast<const std::uint8_t*>(first), sizeof(T) * n);
  }
  template <typename T>
  void operator()(const T& member) {
    if constexpr (kMemberIsNumber<T>) {
      (*this)(&member, 1u, 1u);
    } else {
      for_each_member(member, *this);  // another type's list: no recursion
    }
  }
};

}  // namespace detail

/// The scrub's checksum of the decoded table's content in use
/// (for_each_member; scrub_sum.hpp). TableStore::verify compares it with the
/// value recorded at load, so that an upset in the decoded coefficients in
/// RAM is caught, not only one in the packed bytes.
template <typename Scalar, std::size_t MaxNx, std::size_t MaxNy>
ScrubSum decoded_checksum(const CoefficientTable<Scalar, MaxNx, MaxNy>& t) {
  detail::MemberSum s;
  for_each_member(t, s);
  return s.sum;
}

}  // namespace starcal::flight
