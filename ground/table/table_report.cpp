#include "starcal/ground/table/table_report.hpp"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "starcal/common/cell_flags.hpp"
#include "starcal/common/table_blocks.hpp"
#include "starcal/common/table_header.hpp"
#include "starcal/common/table_scurve_block.hpp"
#include "starcal/common/table_recalibration_block.hpp"
#include "starcal/common/table_thermal_block.hpp"
#include "starcal/ground/io/input_file.hpp"
#include "starcal/flight/fixed.hpp"
#include "starcal/flight/fixed_point_bound.hpp"
#include "starcal/flight/stored_number.hpp"
#include "starcal/flight/table_decoder.hpp"

namespace starcal::ground {

namespace {

constexpr std::size_t kCap = common::kMaxMeshDim;

template <typename Scalar>
common::TableStatus decode_as(std::span<const std::uint8_t> bytes) {
  auto t = std::make_unique<flight::CoefficientTable<Scalar, kCap, kCap>>();
  return flight::decode_table(bytes.data(), bytes.size(), *t);
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

/// The S-curve's phase slope as the runtimes decided it at load (the
/// decoded table's TableInfo, the same in every runtime), and what it makes
/// of the float and fixed-point bounds against double on an unrounded
/// centroid (docs/table-format.md, "The float bound, with an S-curve").
void describe_phase_slope(std::ostringstream& o, const std::uint8_t* b, const common::TableHeader& h) {
  auto t = std::make_unique<flight::CoefficientTable<double, kCap, kCap>>();
  if (flight::decode_table(b, h.total_size, *t) != common::TableStatus::kOk) return;  // the status line says why
  const double s = t->info.scurve_phase_slope_q8 / 256.0, f = t->f;
  const double W = h.detector_width, H = h.detector_height;
  const double fl = common::centroid_rounding_arcsec(common::float_centroid_half_step_px(W, H), s, f);
  const double fx = common::centroid_rounding_arcsec(std::ldexp(1.0, -17), s, f);
  const double fa = flight::fixed_arithmetic_bound_arcsec(flight::fixed_cell_rounding_px(b, h.total_size), f);
  o << "  S-curve slope      " << fmt("%.3f", s) << " px per px of centroid (limit "
    << fmt("%.0f", common::kScurveMaxPhaseSlope) << ")\n"
    << "  float bound        0.02\" against double on the same float centroid; " << fmt("%.4f", 0.02 + fl)
    << "\" against double on the unrounded centroid (fixed point: " << fmt("%.4f", fa) << "\", "
    << fmt("%.4f", fa + fx) << "\")\n";
}

/// Bound (a) of the fixed-point runtime against double on the same Q16
/// centroid, with the table's own f (docs/table-format.md, "The float bound,
/// with an S-curve"): the constant part and the table's cell-term rounding.
void describe_fixed_bound(std::ostringstream& o, const std::uint8_t* b, const common::TableHeader& h) {
  const double cell_px = flight::fixed_cell_rounding_px(b, h.total_size);
  const double f = flight::detail::number_to_double(flight::detail::body_number(b, h, common::sc::kF));
  if (cell_px < 0.0 || !(f > 0.0)) return;
  o << "fixed-point bound    " << fmt("%.4f", flight::fixed_arithmetic_bound_arcsec(cell_px, f))
    << "\" against double on the same Q16 centroid (" << fmt("%.3f", flight::kFixedArithmeticArcsec)
    << "\" + cell-term rounding " << fmt("%.3g", cell_px) << " px at f = " << fmt("%.1f", f) << " px)\n";
}

/// How the runtimes find a star's cell in this table (TableInfo::exact_lookup,
/// the same in every runtime): with the lookup grid, or, for a mesh with a
/// cell that is not well-conditioned, with the exact integer lookup alone.
void describe_cell_lookup(std::ostringstream& o, const std::uint8_t* b, const common::TableHeader& h) {
  auto t = std::make_unique<flight::CoefficientTable<double, kCap, kCap>>();
  if (flight::decode_table(b, h.total_size, *t) != common::TableStatus::kOk) return;
  if (t->info.exact_lookup != 0u) {
    o << "cell lookup          exact, in integers (a cell is folded, nearly straight at a corner or has an edge "
         "under 1/32 px): the same cell in every runtime, no lookup grid\n";
  } else {
    o << "cell lookup          lookup grid, then the edge tests in the runtime's own arithmetic\n";
  }
}

/// The S-curve block: bins, centre, radius, and per axis the amplitude (the
/// largest |correction| over the phase) on axis (rho2 = 0) and at rho2 = 1.
void describe_scurve(std::ostringstream& o, const std::uint8_t* b, const common::BlockRef& ref,
                     const common::TableHeader& h) {
  namespace scb = common::scb;
  const std::uint8_t* p = b + ref.payload_offset;
  const std::size_t bins = ref.length >= scb::kScalars ? common::get_u16(p + scb::kBins) : 0u;
  const std::size_t w = h.geometry.width;
  if (bins < common::kScurveMinBins || bins > common::kScurveMaxBins || ref.length != common::scurve_payload_size(w, bins)) {
    o << "  S-curve            malformed (" << bins << " bins, " << ref.length << " payload bytes)\n";
    return;
  }
  const flight::detail::StoredRun run{p + scb::kScalars, static_cast<common::ScalarKind>(h.kind), w};
  auto value = [&](std::size_t k) {
    const int q = common::get_u8(p + common::scurve_q_offset(common::scurve_q_class(k, bins)));
    return flight::detail::number_to_double(run.at(k, q));
  };
  const double ir2 = value(scb::kInvRadius2);
  o << "  S-curve            " << bins << " bins, centre (" << fmt("%.3f", value(scb::kCentreX)) << ", "
    << fmt("%.3f", value(scb::kCentreY)) << ") px, radius (rho2 = 1) "
    << fmt("%.1f", ir2 > 0.0 ? 1.0 / std::sqrt(ir2) : 0.0) << " px\n";
  for (std::size_t axis = 0; axis < 2u; ++axis) {
    double a0 = 0.0, a1 = 0.0;
    for (std::size_t k = 0; k < bins; ++k) {
      const double base = value(scb::kTables + 2u * bins * axis + k);
      const double slope = value(scb::kTables + 2u * bins * axis + bins + k);
      a0 = std::max(a0, std::fabs(base));
      a1 = std::max(a1, std::fabs(base + slope));
    }
    o << "  S-curve amplitude  " << (axis == 0 ? "x" : "y") << " " << fmt("%.4f", a0) << " px on axis, "
      << fmt("%.4f", a1) << " px at rho2 = 1\n";
  }
  describe_phase_slope(o, b, h);
}

/// The thermal block as a model (no range checks: the decoder's verdict
/// covers them); false when its length or order is not the format's.
bool thermal_from_block(const std::uint8_t* b, const common::BlockRef& ref, const common::TableHeader& h,
                        common::ThermalModel& m) {
  namespace thb = common::thb;
  const std::uint8_t* p = b + ref.payload_offset;
  const std::size_t w = h.geometry.width;
  if (ref.length != common::thermal_payload_size(w)) return false;
  const flight::detail::StoredRun run{p + thb::kScalars, static_cast<common::ScalarKind>(h.kind), w};
  auto value = [&](std::size_t k) {
    const int q = common::get_u8(p + common::thermal_q_offset(common::thermal_q_class(k)));
    return flight::detail::number_to_double(run.at(k, q));
  };
  m.order = common::get_u8(p + thb::kOrder);
  if (m.order != 1u && m.order != 2u) return false;
  m.reference_c = value(thb::kReference);
  m.lo_c = value(thb::kLo);
  m.hi_c = value(thb::kHi);
  for (std::size_t k = 0; k < common::kThermalParams; ++k) {
    m.d1[k] = value(thb::kD1 + k);
    m.d2[k] = value(thb::kD2 + k);
  }
  return true;
}

/// The thermal block: order, range, and the drift of f, x0, y0 and the
/// polynomial (its largest coefficient change per °C).
void describe_thermal(std::ostringstream& o, const std::uint8_t* b, const common::BlockRef& ref,
                      const common::TableHeader& h) {
  namespace thp = common::thp;
  common::ThermalModel m;
  if (!thermal_from_block(b, ref, h, m)) {
    o << "  temperature model  malformed (" << ref.length << " payload bytes)\n";
    return;
  }
  o << "  temperature model  order " << static_cast<int>(m.order) << ", reference " << fmt("%.2f", m.reference_c)
    << " °C, calibrated " << fmt("%.2f", m.lo_c) << " .. " << fmt("%.2f", m.hi_c) << " °C, usable "
    << fmt("%.2f", m.lo_c - common::kThermalMarginC) << " .. " << fmt("%.2f", m.hi_c + common::kThermalMarginC)
    << " °C (beyond: clamped, flagged)\n";
  const char* names[3] = {"f", "x0", "y0"};
  for (std::size_t k = 0; k < 3u; ++k) {
    o << "  drift " << names[k] << (k == 0 ? "            " : "           ") << fmt("%+.6g", m.d1[k]) << " px/°C, "
      << fmt("%+.6g", m.d2[k]) << " px/°C²\n";
  }
  double r1 = 0.0, r2 = 0.0;
  for (std::size_t k = thp::kRx; k < common::kThermalParams; ++k) {
    r1 = std::max(r1, std::fabs(m.d1[k]));
    r2 = std::max(r2, std::fabs(m.d2[k]));
  }
  o << "  drift rx, ry       up to " << fmt("%.6g", r1) << " px/°C, " << fmt("%.6g", r2) << " px/°C²\n";
}

/// Version 2: the blocks after the body.
std::optional<RecalibrationBlock> recalibration_from_block(const std::uint8_t* b, const common::BlockRef& r) {
  if (common::check_recalibration_block(b, r) != common::TableStatus::kOk) return std::nullopt;
  namespace rb = common::recal_blk;
  const std::uint8_t* p = b + r.payload_offset;
  RecalibrationBlock out;
  out.from_table = p[rb::kStart] == common::kRecalStartTable;
  out.base_crc32 = common::get_u32(p + rb::kBaseCrc);
  out.base_bytes = common::get_u32(p + rb::kBaseSize);
  out.df_px = common::get_f64(p + rb::kDeltaF);
  out.dx0_px = common::get_f64(p + rb::kDeltaX0);
  out.dy0_px = common::get_f64(p + rb::kDeltaY0);
  out.radial_px = common::get_f64(p + rb::kRadial);
  return out;
}

void describe_recalibration(std::ostringstream& o, const std::uint8_t* b, const common::BlockRef& r) {
  const auto m = recalibration_from_block(b, r);
  if (!m) {
    o << "    malformed\n";
    return;
  }
  char buf[200];
  if (m->from_table) {
    std::snprintf(buf, sizeof buf, "    recalibrated from table CRC-32 %08" PRIx32 " (%" PRIu32 " bytes)\n", m->base_crc32,
                  m->base_bytes);
  } else {
    std::snprintf(buf, sizeof buf, "    recalibrated from a nominal pinhole (no base table)\n");
  }
  o << buf;
  std::snprintf(buf, sizeof buf, "    change: f %+.6f px, x0 %+.6f px, y0 %+.6f px, radial %+.6f px\n", m->df_px, m->dx0_px,
                m->dy0_px, m->radial_px);
  o << buf;
}

void describe_blocks(std::ostringstream& o, const std::uint8_t* b, const common::TableHeader& h) {
  if (h.version != common::kFormatVersionBlocks) {
    o << "blocks               none (format version 1)\n";
    return;
  }
  common::BlockList list;
  const common::TableStatus st = common::parse_table_blocks(b, h.geometry.body_end, h.geometry.crc_offset, list);
  o << "blocks               " << list.count << " (" << h.geometry.crc_offset - h.geometry.body_end << " bytes)";
  if (st != common::TableStatus::kOk) o << ", " << common::table_status_name(st);
  o << "\n";
  for (std::size_t k = 0; k < list.count; ++k) {
    const common::BlockRef& r = list.blocks[k];
    const bool scurve = r.tag == static_cast<std::uint16_t>(common::BlockTag::kScurve);
    const bool thermal = r.tag == static_cast<std::uint16_t>(common::BlockTag::kThermal);
    const bool recal = r.tag == static_cast<std::uint16_t>(common::BlockTag::kRecalibration);
    const bool sigma = r.tag == static_cast<std::uint16_t>(common::BlockTag::kStarSigma);
    o << "  block " << k << "            tag " << r.tag
      << (scurve ? " (S-curve)"
                 : (thermal ? " (temperature model)"
                            : (recal ? " (recalibration)" : (sigma ? " (star weights: per-cell sigma)" : " (unknown)"))))
      << ", " << r.length << " bytes"
      << ((r.flags & common::kBlockMustUnderstand) != 0u ? ", must understand" : ", optional") << "\n";
    if (scurve) describe_scurve(o, b, r, h);
    if (thermal) describe_thermal(o, b, r, h);
    if (recal) describe_recalibration(o, b, r);
  }
}

}  // namespace

namespace {

/// The block with this tag of a version-2 table (and its header), if any.
std::optional<std::pair<common::TableHeader, common::BlockRef>> find_block(std::span<const std::uint8_t> bytes,
                                                                           common::BlockTag tag) {
  common::TableHeader h;
  if (common::parse_table_header(bytes.data(), bytes.size(), h) != common::TableStatus::kOk) return std::nullopt;
  if (h.version != common::kFormatVersionBlocks) return std::nullopt;
  common::BlockList list;
  if (common::parse_table_blocks(bytes.data(), h.geometry.body_end, h.geometry.crc_offset, list) !=
      common::TableStatus::kOk) {
    return std::nullopt;
  }
  const common::BlockRef* r = list.find(tag);
  if (r == nullptr) return std::nullopt;
  return std::make_pair(h, *r);
}

}  // namespace

std::optional<common::ThermalModel> read_thermal_block(std::span<const std::uint8_t> bytes) {
  const auto b = find_block(bytes, common::BlockTag::kThermal);
  common::ThermalModel m;
  if (!b || !thermal_from_block(bytes.data(), b->second, b->first, m)) return std::nullopt;
  return m;
}

std::optional<RecalibrationBlock> read_recalibration_block(std::span<const std::uint8_t> bytes) {
  const auto b = find_block(bytes, common::BlockTag::kRecalibration);
  if (!b) return std::nullopt;
  return recalibration_from_block(bytes.data(), b->second);
}

std::string scalar_kind_name(std::uint8_t kind) {
  switch (kind) {
    case static_cast<std::uint8_t>(common::ScalarKind::kF64): return "f64";
    case static_cast<std::uint8_t>(common::ScalarKind::kF32): return "f32";
    case static_cast<std::uint8_t>(common::ScalarKind::kFixed): return "fixed";
    default: return "unknown(" + std::to_string(kind) + ")";
  }
}

std::optional<common::ScalarKind> parse_scalar_kind(std::string_view name) {
  if (name == "f64") return common::ScalarKind::kF64;
  if (name == "f32") return common::ScalarKind::kF32;
  if (name == "fixed") return common::ScalarKind::kFixed;
  return std::nullopt;
}

std::vector<std::uint8_t> read_table_file(const std::filesystem::path& path) {
  // No table is longer than the format's largest (128 x 128 nodes, f64):
  // reading stops there, so /dev/zero or an endless pipe ends in a message.
  constexpr std::size_t kMax = common::max_table_size(common::kMaxMeshDim, common::kMaxMeshDim);
  static const std::string reason = "the largest table the format allows (" + std::to_string(common::kMaxMeshDim) +
                                    " x " + std::to_string(common::kMaxMeshDim) + " nodes, f64)";
  const std::string text = read_input_file(path, {kMax, 0, "table", reason});
  std::vector<std::uint8_t> bytes(text.begin(), text.end());
  // The header says how long the table is: bytes after it are not part of
  // any table (a concatenation, a wrong file), so they are refused.
  common::TableHeader h;
  if (common::parse_table_header(bytes.data(), bytes.size(), h) == common::TableStatus::kOk &&
      bytes.size() > h.total_size) {
    throw std::runtime_error(path.string() + ": " + std::to_string(bytes.size() - h.total_size) +
                             " bytes after the end of the table (its header gives " + std::to_string(h.total_size) +
                             " bytes, the file holds " + std::to_string(bytes.size()) + ")");
  }
  return bytes;
}

TableCheck check_table(std::span<const std::uint8_t> bytes) {
  TableCheck c;
  c.as_f64 = decode_as<double>(bytes);
  c.as_f32 = decode_as<float>(bytes);
  c.as_fixed = decode_as<flight::FixedPx>(bytes);
  common::TableHeader h;
  const common::TableStatus hs = common::parse_table_header(bytes.data(), bytes.size(), h);
  if (hs != common::TableStatus::kOk) {
    c.status = hs;
  } else if (h.kind == static_cast<std::uint8_t>(common::ScalarKind::kF32)) {
    c.status = c.as_f32;
  } else if (h.kind == static_cast<std::uint8_t>(common::ScalarKind::kFixed)) {
    c.status = c.as_fixed;
  } else {
    c.status = c.as_f64;
  }
  return c;
}

namespace {

/// The header's fields as stored, whether or not the header is valid.
void describe_header_fields(std::ostringstream& o, const std::uint8_t* b) {
  namespace hd = common::hdr;
  char buf[160];
  std::snprintf(buf, sizeof buf, "magic                0x%08" PRIX32 " (%s)\n", common::get_u32(b + hd::kMagic),
                common::get_u32(b + hd::kMagic) == common::kTableMagic ? "SCAL" : "not a starcal table");
  o << buf;
  o << "format version       " << common::get_u16(b + hd::kVersion) << "\n";
  o << "scalar kind          " << scalar_kind_name(b[hd::kKind]) << " (" << int(b[hd::kKind]) << "), width "
    << int(b[hd::kWidth]) << " bytes\n";
  o << "total size           " << common::get_u32(b + hd::kTotalSize) << " bytes\n";
  o << "detector             " << common::get_u16(b + hd::kDetWidth) << " x " << common::get_u16(b + hd::kDetHeight)
    << " px\n";
  const unsigned nx = common::get_u16(b + hd::kNx), ny = common::get_u16(b + hd::kNy);
  o << "mesh                 " << nx << " x " << ny << " nodes";
  if (nx >= 2 && ny >= 2) o << ", " << (nx - 1) * (ny - 1) << " cells";
  o << "\n";
  o << "store capacity       " << store_capacity_text(nx, ny) << "\n";
  o << "Q formats (fixed)    px " << int(b[hd::kQPx]) << ", coef " << int(b[hd::kQCoef]) << ", inv_scale "
    << int(b[hd::kQInvScale]) << ", inv_cell " << int(b[hd::kQInvCell]) << ", guess slope " << int(b[hd::kQGuessLin])
    << ", guess offset " << int(b[hd::kQGuessOff]) << "\n";
  o << "lookup steps         " << int(b[hd::kLookupSteps]) << "\n";
  o << "reserved             " << int(b[hd::kReserved8]) << ", " << common::get_u32(b + hd::kReserved32) << "\n";
}

/// The stored scalar at an index of a table whose header parsed, as a double.
struct StoredValue {
  const std::uint8_t* b;
  const common::TableHeader& h;
  double operator()(std::size_t index) const {
    return flight::detail::number_to_double(flight::detail::body_number(b, h, index));
  }
};

/// The polynomial, interior orientation and mesh lookup scalars.
void describe_global_terms(std::ostringstream& o, const StoredValue& value) {
  namespace sc = common::sc;
  o << "polynomial centre    (" << fmt("%.6f", value(sc::kCentreX)) << ", " << fmt("%.6f", value(sc::kCentreY))
    << ") px, inv_scale " << fmt("%.9g", value(sc::kInvScale)) << " 1/px\n";
  o << "polynomial rx        ";
  for (std::size_t k = 0; k < 9; ++k) o << fmt("% .6g", value(sc::kRx + k)) << (k < 8 ? " " : " px\n");
  o << "polynomial ry        ";
  for (std::size_t k = 0; k < 9; ++k) o << fmt("% .6g", value(sc::kRy + k)) << (k < 8 ? " " : " px\n");
  o << "f, x0, y0            " << fmt("%.6f", value(sc::kF)) << ", " << fmt("%.6f", value(sc::kX0)) << ", "
    << fmt("%.6f", value(sc::kY0)) << " px\n";
  o << "index guess          u = " << fmt("%.6g", value(sc::kGuessUx)) << " x + " << fmt("%.6g", value(sc::kGuessUy))
    << " y + " << fmt("%.6g", value(sc::kGuessU0)) << ",  v = " << fmt("%.6g", value(sc::kGuessVx)) << " x + "
    << fmt("%.6g", value(sc::kGuessVy)) << " y + " << fmt("%.6g", value(sc::kGuessV0)) << "\n";
  o << "inv_cell_size        " << fmt("%.9g", value(sc::kInvCell)) << " 1/px\n";
}

/// The nodes' extent, then every node row.
void describe_nodes(std::ostringstream& o, const StoredValue& value, unsigned nx, unsigned ny) {
  const auto& g = value.h.geometry;
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (std::size_t k = 0; k < g.nodes; ++k) {
    const double x = value(g.node_x_index + k), y = value(g.node_y_index + k);
    xmin = std::min(xmin, x);
    xmax = std::max(xmax, x);
    ymin = std::min(ymin, y);
    ymax = std::max(ymax, y);
  }
  o << "nodes                x " << fmt("%.3f", xmin) << " .. " << fmt("%.3f", xmax) << ", y " << fmt("%.3f", ymin)
    << " .. " << fmt("%.3f", ymax) << " px\n";
  o << "node rows (j, then x,y per i):\n";
  for (unsigned j = 0; j < ny; ++j) {
    o << "  j=" << j << ":";
    for (unsigned i = 0; i < nx; ++i) {
      const std::size_t k = j * nx + i;
      o << " (" << fmt("%.2f", value(g.node_x_index + k)) << "," << fmt("%.2f", value(g.node_y_index + k)) << ")";
    }
    o << "\n";
  }
}

/// The largest cell term of each kind and the cell flags counted.
void describe_cells(std::ostringstream& o, const StoredValue& value) {
  const auto& g = value.h.geometry;
  double gmax[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  std::size_t flagged = 0, synthesized = 0, disabled = 0;
  for (std::size_t c = 0; c < g.cells; ++c) {
    for (std::size_t m = 0; m < 8; ++m) gmax[m] = std::max(gmax[m], std::fabs(value(g.cell_index + 8 * c + m)));
    const std::uint8_t f = value.b[g.flags_offset + c];
    flagged += f != 0;
    synthesized += (f & common::kCellSynthesizedCorner) != 0;
    disabled += (f & common::kCellDisabled) != 0;
  }
  o << "cell terms max |g|   gx " << fmt("%.4g", gmax[0]) << " " << fmt("%.4g", gmax[1]) << " "
    << fmt("%.4g", gmax[2]) << " " << fmt("%.4g", gmax[3]) << ", gy " << fmt("%.4g", gmax[4]) << " "
    << fmt("%.4g", gmax[5]) << " " << fmt("%.4g", gmax[6]) << " " << fmt("%.4g", gmax[7]) << " px\n";
  o << "cell flags           " << flagged << " flagged (" << synthesized << " synthesised corner, " << disabled
    << " disabled)\n";
}

}  // namespace

std::string describe_table(std::span<const std::uint8_t> bytes, const TableCheck& check) {
  std::ostringstream o;
  const std::uint8_t* b = bytes.data();
  o << "file size            " << bytes.size() << " bytes\n";
  if (bytes.size() < common::kHeaderSize) {
    o << "verdict              " << common::table_status_name(check.status) << " (shorter than the "
      << common::kHeaderSize << "-byte header)\n";
    return o.str();
  }
  describe_header_fields(o, b);
  common::TableHeader h;
  const common::TableStatus hs = common::parse_table_header(b, bytes.size(), h);
  if (hs == common::TableStatus::kOk) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "CRC-32               %08" PRIx32 " stored, %08" PRIx32 " computed\n",
                  h.stored_crc, common::crc32(b, h.geometry.crc_offset));
    o << buf;
    const StoredValue value{b, h};
    describe_global_terms(o, value);
    describe_nodes(o, value, common::get_u16(b + common::hdr::kNx), common::get_u16(b + common::hdr::kNy));
    describe_cells(o, value);
    describe_blocks(o, b, h);
  }
  o << "loads as f64 / f32 / fixed runtime: " << common::table_status_name(check.as_f64) << " / "
    << common::table_status_name(check.as_f32) << " / " << common::table_status_name(check.as_fixed) << "\n";
  if (hs == common::TableStatus::kOk && check.as_f64 == common::TableStatus::kOk) describe_cell_lookup(o, b, h);
  if (hs == common::TableStatus::kOk && check.as_fixed == common::TableStatus::kOk) describe_fixed_bound(o, b, h);
  o << "verdict              " << common::table_status_name(check.status) << "\n";
  return o.str();
}

std::string store_capacity_text(unsigned nx, unsigned ny) {
  const unsigned need = nx > ny ? nx : ny;
  std::string s = "at least " + std::to_string(nx) + " x " + std::to_string(ny) + " nodes (C++ TableStore<Scalar, " +
                  std::to_string(nx) + ", " + std::to_string(ny) + ">; C ";
  for (unsigned c : {10u, 16u, 32u}) {
    if (need <= c) return s + "STARCAL_C_CAPACITY=" + std::to_string(c) + " or more)";
  }
  return s + "interface: none, its largest STARCAL_C_CAPACITY is 32)";
}

}  // namespace starcal::ground
