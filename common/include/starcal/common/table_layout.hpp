// The packed coefficient table: the one definition of its byte layout, shared
// by the ground packer (ground/table/table_writer.cpp) and the flight decoder
// (flight/.../coefficient_table.hpp). docs/table-format.md documents it byte
// by byte; keep the two in step, and bump the format version on any change
// that is not a new optional block.
//
// Layout (little-endian throughout, no implicit padding):
//   [0, 32)            header (fields below)
//   [32, 32 + w*S)     S scalars of width w in the stored kind (f64: 8, f32: 4,
//                      fixed: 4 = int32 two's complement with the field's Q)
//   then C bytes       per-cell flags (CellFlag bits of cell_flags.hpp)
//   then 0..3 bytes    zero padding to a multiple of 4
//   then (version 2)   optional tagged blocks (table_blocks.hpp)
//   then 4 bytes       CRC-32 (crc32.hpp) of every byte before it
// with N = nx*ny nodes, C = (nx-1)*(ny-1) cells and
//   S = kHeadScalarCount + 2*N + 8*C.
#pragma once

#include <cstddef>
#include <cstdint>

namespace starcal::common {

/// How the table's real numbers are stored (and, separately, the scalar type
/// the flight runtime computes in; any stored kind loads into any runtime).
enum class ScalarKind : std::uint8_t { kF64 = 1, kF32 = 2, kFixed = 3 };

inline constexpr std::uint32_t kTableMagic = 0x4C414353u;  ///< bytes 'S','C','A','L'
/// Version 1: the body alone. Version 2: the body, then optional tagged
/// blocks (table_blocks.hpp). A writer emits version 1 when it has no block,
/// so that such tables stay byte-identical to version 1.
inline constexpr std::uint16_t kFormatVersionPlain = 1u;
inline constexpr std::uint16_t kFormatVersionBlocks = 2u;
inline constexpr std::uint16_t kFormatVersion = kFormatVersionBlocks;  ///< the newest version this code reads
inline constexpr std::size_t kHeaderSize = 32u;
inline constexpr std::size_t kCrcSize = 4u;

/// Format-wide limits (a runtime's own capacity may be smaller).
inline constexpr std::uint16_t kMinMeshDim = 2u;
inline constexpr std::uint16_t kMaxMeshDim = 128u;
inline constexpr std::uint16_t kMinDetectorDim = 8u;
inline constexpr std::uint16_t kMaxDetectorDim = 32768u;
inline constexpr std::uint8_t kMaxQ = 62u;  // value = raw·2^-q; q > 31 keeps small factors precise
/// Walk steps of the bounded cell lookup (affine guess, then at most this
/// many one-cell moves and a final check). The writer refuses a mesh whose
/// index guess is not within kMaxLookupSteps-1 cells at every cell centre,
/// and so does the flight decoder. The header's lookup_steps byte records
/// the writer's value (it writes kMaxLookupSteps) and must lie in
/// [1, kMaxLookupSteps]; the runtime walks kMaxLookupSteps steps whatever it
/// says (docs/table-format.md): the decoder proves the bound itself, and
/// walking fewer steps than that could only turn a star found by the walk
/// into an extrapolated one.
inline constexpr std::int32_t kMaxLookupSteps = 3;

/// Header byte offsets.
namespace hdr {
inline constexpr std::size_t kMagic = 0;        // u32
inline constexpr std::size_t kVersion = 4;      // u16
inline constexpr std::size_t kKind = 6;         // u8  ScalarKind
inline constexpr std::size_t kWidth = 7;        // u8  bytes per stored scalar (8 / 4 / 4)
inline constexpr std::size_t kTotalSize = 8;    // u32 bytes including the CRC
inline constexpr std::size_t kDetWidth = 12;    // u16 pixels
inline constexpr std::size_t kDetHeight = 14;   // u16 pixels
inline constexpr std::size_t kNx = 16;          // u16 mesh nodes along x
inline constexpr std::size_t kNy = 18;          // u16 mesh nodes along y
inline constexpr std::size_t kQPx = 20;         // u8  fixed: fractional bits of pixel-valued fields
inline constexpr std::size_t kQCoef = 21;       // u8  fixed: ... of correction coefficients (px)
inline constexpr std::size_t kQInvScale = 22;   // u8  fixed: ... of the polynomial's inv_scale (1/px)
inline constexpr std::size_t kQInvCell = 23;    // u8  fixed: ... of inv_cell_size (1/px)
inline constexpr std::size_t kQGuessLin = 24;   // u8  fixed: ... of the index guess's slopes (1/px)
inline constexpr std::size_t kQGuessOff = 25;   // u8  fixed: ... of the index guess's offsets (cells)
inline constexpr std::size_t kLookupSteps = 26; // u8  walk steps the writer verified sufficient
inline constexpr std::size_t kReserved8 = 27;   // u8  0
inline constexpr std::size_t kReserved32 = 28;  // u32 0
}  // namespace hdr

/// Index of each head scalar in the scalar block.
namespace sc {
inline constexpr std::size_t kCentreX = 0;   // polynomial normalisation centre, px
inline constexpr std::size_t kCentreY = 1;
inline constexpr std::size_t kInvScale = 2;  // 1/px: xn = (x - centre_x) * inv_scale
inline constexpr std::size_t kRx = 3;        // rx[0..8], px (eq. 7, monomials xn, yn, xn², xn·yn, yn², xn³, xn²yn, xn·yn², yn³)
inline constexpr std::size_t kRy = 12;       // ry[0..8], px
inline constexpr std::size_t kF = 21;        // focal length, px (eq. 4)
inline constexpr std::size_t kX0 = 22;       // principal point, px
inline constexpr std::size_t kY0 = 23;
inline constexpr std::size_t kGuessUx = 24;  // u = ux*x + uy*y + u0 ≈ lattice column index i (fractional)
inline constexpr std::size_t kGuessUy = 25;
inline constexpr std::size_t kGuessU0 = 26;
inline constexpr std::size_t kGuessVx = 27;  // v = vx*x + vy*y + v0 ≈ lattice row index j
inline constexpr std::size_t kGuessVy = 28;
inline constexpr std::size_t kGuessV0 = 29;
inline constexpr std::size_t kInvCell = 30;  // 1/px: s = (x - node_x(i,j)) * inv_cell, t likewise
inline constexpr std::size_t kHeadScalarCount = 31;
/// Then node_x[N], node_y[N] (index j*nx + i), then per cell (index j*(nx-1)+i)
/// gx[0..3], gy[0..3] (eq. 8 in the local form g0 + g1·s + g2·t + g3·s·t).
inline constexpr std::size_t kPerCellScalars = 8;
}  // namespace sc

/// Which fixed-point Q byte applies to a scalar (by its index in the block).
enum class QClass : std::uint8_t { kPx, kCoef, kInvScale, kInvCell, kGuessLin, kGuessOff };

constexpr QClass q_class_of(std::size_t scalar_index, std::size_t nodes) {
  if (scalar_index >= sc::kHeadScalarCount) {
    return (scalar_index < sc::kHeadScalarCount + 2u * nodes) ? QClass::kPx : QClass::kCoef;
  }
  if (scalar_index == sc::kInvScale) return QClass::kInvScale;
  if (scalar_index == sc::kInvCell) return QClass::kInvCell;
  if (scalar_index >= sc::kRx && scalar_index < sc::kF) return QClass::kCoef;
  if (scalar_index == sc::kGuessU0 || scalar_index == sc::kGuessV0) return QClass::kGuessOff;
  if (scalar_index >= sc::kGuessUx && scalar_index <= sc::kGuessVy) return QClass::kGuessLin;
  return QClass::kPx;  // centre, f, x0, y0
}

constexpr std::size_t q_header_offset(QClass c) {
  switch (c) {
    case QClass::kPx: return hdr::kQPx;
    case QClass::kCoef: return hdr::kQCoef;
    case QClass::kInvScale: return hdr::kQInvScale;
    case QClass::kInvCell: return hdr::kQInvCell;
    case QClass::kGuessLin: return hdr::kQGuessLin;
    case QClass::kGuessOff: return hdr::kQGuessOff;
  }
  return hdr::kQPx;
}

/// Bytes per stored scalar, 0 for an unknown kind.
constexpr std::size_t scalar_width(std::uint8_t kind) {
  return kind == static_cast<std::uint8_t>(ScalarKind::kF64)   ? 8u
         : kind == static_cast<std::uint8_t>(ScalarKind::kF32) ? 4u
         : kind == static_cast<std::uint8_t>(ScalarKind::kFixed) ? 4u
                                                                 : 0u;
}

/// Where everything sits for given dimensions (all sizes fit comfortably in
/// 32 bits: at kMaxMeshDim and f64 the table is about 1.3 MB).
struct TableGeometry {
  std::size_t width = 0;        ///< bytes per scalar
  std::size_t nodes = 0;        ///< N
  std::size_t cells = 0;        ///< C
  std::size_t scalar_count = 0; ///< S
  std::size_t scalars_offset = kHeaderSize;
  std::size_t node_x_index = sc::kHeadScalarCount;
  std::size_t node_y_index = 0;
  std::size_t cell_index = 0;   ///< index of cell 0's gx[0]
  std::size_t flags_offset = 0;
  std::size_t body_end = 0;     ///< end of the flags' zero padding (where optional blocks start)
  std::size_t crc_offset = 0;
  std::size_t total_size = 0;
};

constexpr TableGeometry table_geometry(std::size_t width, std::size_t nx, std::size_t ny) {
  TableGeometry g{};
  g.width = width;
  g.nodes = nx * ny;
  g.cells = (nx - 1u) * (ny - 1u);
  g.node_y_index = sc::kHeadScalarCount + g.nodes;
  g.cell_index = sc::kHeadScalarCount + 2u * g.nodes;
  g.scalar_count = g.cell_index + sc::kPerCellScalars * g.cells;
  g.flags_offset = kHeaderSize + width * g.scalar_count;
  const std::size_t unpadded = g.flags_offset + g.cells;
  g.body_end = (unpadded + 3u) & ~static_cast<std::size_t>(3u);
  g.crc_offset = g.body_end;
  g.total_size = g.crc_offset + kCrcSize;
  return g;
}

/// Byte offset of scalar `index`.
constexpr std::size_t scalar_offset(const TableGeometry& g, std::size_t index) {
  return g.scalars_offset + g.width * index;
}

/// Bytes of all optional blocks of a version-2 table together, at most
/// (table_blocks.hpp).
inline constexpr std::size_t kMaxBlockRegion = 16384u;
inline constexpr std::size_t kBlockHeaderSize = 8u;  ///< u16 tag, u16 flags, u32 payload length

/// Largest table (any kind) with at most max_nx x max_ny nodes: the bound a
/// loader applies to a declared total size before using it.
constexpr std::size_t max_table_size(std::size_t max_nx, std::size_t max_ny) {
  return table_geometry(8u, max_nx, max_ny).total_size + kMaxBlockRegion;
}

}  // namespace starcal::common
