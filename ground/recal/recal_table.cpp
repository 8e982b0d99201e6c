// The recalibrated table (recal_table.hpp): the change is written into the
// stored scalars of the base table in its own stored kind, the blocks are
// copied, the recalibration block is appended, and the flight decoder of
// every runtime scalar must accept the result.
#include "starcal/ground/recal/recal_table.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "starcal/common/byte_order.hpp"
#include "starcal/common/crc32.hpp"
#include "starcal/common/table_blocks.hpp"
#include "starcal/common/table_header.hpp"
#include "starcal/common/table_layout.hpp"
#include "starcal/common/table_recalibration_block.hpp"
#include "starcal/ground/core/calibration_model.hpp"
#include "starcal/ground/table/table_report.hpp"
#include "starcal/ground/table/table_writer.hpp"

namespace starcal::ground {

namespace {

namespace sc = common::sc;

[[noreturn]] void fail(const std::string& why) { throw std::invalid_argument("recalibrated table: " + why); }

common::TableHeader parse_header(std::span<const std::uint8_t> bytes) {
  common::TableHeader h;
  const common::TableStatus st = common::parse_table_header(bytes.data(), bytes.size(), h);
  if (st != common::TableStatus::kOk) fail(std::string("the base table is not valid: ") + common::table_status_name(st));
  return h;
}

/// Stored scalar `index` of the body, as a double.
double stored_value(const std::vector<std::uint8_t>& b, const common::TableHeader& h, std::size_t index) {
  const std::uint8_t* p = b.data() + common::scalar_offset(h.geometry, index);
  switch (static_cast<common::ScalarKind>(h.kind)) {
    case common::ScalarKind::kF64: return common::get_f64(p);
    case common::ScalarKind::kF32: return static_cast<double>(common::f32_from_bits(common::get_u32(p)));
    case common::ScalarKind::kFixed: {
      const int q = common::header_q(h, common::q_class_of(index, h.geometry.nodes));
      return std::ldexp(static_cast<double>(common::get_i32(p)), -q);
    }
  }
  fail("unknown scalar kind");
}

/// Writes v into stored scalar `index` in the table's kind; a fixed-point
/// value beyond the class's Q format is refused (never wrapped).
void store_value(std::vector<std::uint8_t>& b, const common::TableHeader& h, std::size_t index, double v,
                 const char* what) {
  std::uint8_t* p = b.data() + common::scalar_offset(h.geometry, index);
  switch (static_cast<common::ScalarKind>(h.kind)) {
    case common::ScalarKind::kF64: common::put_f64(p, v); return;
    case common::ScalarKind::kF32: common::put_f32(p, static_cast<float>(v)); return;
    case common::ScalarKind::kFixed: {
      const int q = common::header_q(h, common::q_class_of(index, h.geometry.nodes));
      const double raw = std::nearbyint(std::ldexp(v, q));
      if (!(std::fabs(raw) <= static_cast<double>(std::numeric_limits<std::int32_t>::max()))) {
        fail(std::string("the new ") + what + " (" + std::to_string(v) + ") does not fit the base table's fixed-point format (Q" +
             std::to_string(q) + ")");
      }
      common::put_i32(p, static_cast<std::int32_t>(raw));
      return;
    }
  }
  fail("unknown scalar kind");
}

void add_to(std::vector<std::uint8_t>& b, const common::TableHeader& h, std::size_t index, double dv, const char* what) {
  const double v = stored_value(b, h, index) + dv;
  if (!std::isfinite(v)) fail(std::string("the new ") + what + " is not finite");
  store_value(b, h, index, v, what);
}

/// The base's blocks except an earlier recalibration block (replaced).
std::vector<std::uint8_t> kept_blocks(std::span<const std::uint8_t> base, const common::TableHeader& h) {
  std::vector<std::uint8_t> out;
  if (h.version == common::kFormatVersionPlain) return out;
  common::BlockList list;
  const common::TableStatus st =
      common::parse_table_blocks(base.data(), h.geometry.body_end, h.geometry.crc_offset, list);
  if (st != common::TableStatus::kOk) fail(std::string("the base table's blocks: ") + common::table_status_name(st));
  for (std::size_t k = 0; k < list.count; ++k) {
    const common::BlockRef& r = list.blocks[k];
    if (r.tag == static_cast<std::uint16_t>(common::BlockTag::kRecalibration)) continue;
    const std::size_t begin = r.payload_offset - common::kBlockHeaderSize;
    const std::size_t end = r.payload_offset + common::block_padded_length(r.length);
    out.insert(out.end(), base.begin() + static_cast<std::ptrdiff_t>(begin), base.begin() + static_cast<std::ptrdiff_t>(end));
  }
  return out;
}

std::vector<std::uint8_t> recalibration_block(const common::TableHeader& h, const OpticsDelta& c, bool from_table) {
  namespace rb = common::recal_blk;
  std::vector<std::uint8_t> b(common::kBlockHeaderSize + rb::kLength, 0u);
  common::put_u16(b.data() + common::blk::kTag, static_cast<std::uint16_t>(common::BlockTag::kRecalibration));
  common::put_u16(b.data() + common::blk::kFlags, 0u);  // optional: a runtime may skip it
  common::put_u32(b.data() + common::blk::kLength, static_cast<std::uint32_t>(rb::kLength));
  std::uint8_t* p = b.data() + common::kBlockHeaderSize;
  common::put_u32(p + rb::kBaseCrc, from_table ? h.stored_crc : 0u);
  common::put_u32(p + rb::kBaseSize, from_table ? h.total_size : 0u);
  p[rb::kStart] = from_table ? common::kRecalStartTable : common::kRecalStartNominal;
  common::put_f64(p + rb::kDeltaF, c.df_px);
  common::put_f64(p + rb::kDeltaX0, c.dx0_px);
  common::put_f64(p + rb::kDeltaY0, c.dy0_px);
  common::put_f64(p + rb::kRadial, c.radial_px);
  return b;
}

}  // namespace

std::vector<std::uint8_t> nominal_table(int width_px, int height_px, double f_px, double x0_px, double y0_px) {
  CalibrationModel m;
  m.detector_width_px = width_px;
  m.detector_height_px = height_px;
  m.intrinsics = {f_px, x0_px, y0_px};
  PolynomialModel& p = m.polynomial;
  p.centre_x = x0_px;
  p.centre_y = y0_px;
  // The farthest detector edge from the centre at |xn| = 1.
  const double reach = std::max({std::fabs(-0.5 - x0_px), std::fabs(width_px - 0.5 - x0_px), std::fabs(-0.5 - y0_px),
                                 std::fabs(height_px - 0.5 - y0_px)});
  p.inv_scale = 1.0 / reach;
  ZoneMesh& z = m.mesh;
  z.nx = z.ny = 2;
  z.node_x = {-1.0, static_cast<double>(width_px), -1.0, static_cast<double>(width_px)};
  z.node_y = {-1.0, -1.0, static_cast<double>(height_px), static_cast<double>(height_px)};
  z.node_synthesized.assign(4, 0u);
  z.inv_cell_size = 2.0 / (width_px + height_px + 2.0);
  z.gx.assign(1, {0.0, 0.0, 0.0, 0.0});
  z.gy.assign(1, {0.0, 0.0, 0.0, 0.0});
  z.cell_flags.assign(1, 0u);
  return pack_table(m, common::ScalarKind::kF64);
}

std::vector<std::uint8_t> recalibrated_table(std::span<const std::uint8_t> base, const OpticsDelta& c, bool from_table) {
  const common::TableHeader h = parse_header(base);
  std::vector<std::uint8_t> out(base.begin(), base.begin() + static_cast<std::ptrdiff_t>(h.geometry.body_end));
  add_to(out, h, sc::kF, c.df_px, "f");
  add_to(out, h, sc::kX0, c.dx0_px, "x0");
  add_to(out, h, sc::kY0, c.dy0_px, "y0");
  add_to(out, h, sc::kRx + 5, c.radial_px, "rx5");
  add_to(out, h, sc::kRx + 7, c.radial_px, "rx7");
  add_to(out, h, sc::kRy + 6, c.radial_px, "ry6");
  add_to(out, h, sc::kRy + 8, c.radial_px, "ry8");
  const std::vector<std::uint8_t> blocks = kept_blocks(base, h);
  out.insert(out.end(), blocks.begin(), blocks.end());
  const std::vector<std::uint8_t> recal = recalibration_block(h, c, from_table);
  out.insert(out.end(), recal.begin(), recal.end());
  out.resize(out.size() + common::kCrcSize, 0u);
  if (out.size() - common::kCrcSize - h.geometry.body_end > common::kMaxBlockRegion) fail("the blocks exceed the format's room");
  common::put_u16(out.data() + common::hdr::kVersion, common::kFormatVersionBlocks);
  common::put_u32(out.data() + common::hdr::kTotalSize, static_cast<std::uint32_t>(out.size()));
  const std::size_t crc_at = out.size() - common::kCrcSize;
  common::put_u32(out.data() + crc_at, common::crc32(out.data(), crc_at));
  // Every runtime must load it (as the base table was).
  const TableCheck check = check_table(out);
  const auto ok = common::TableStatus::kOk;
  if (check.as_f64 != ok || check.as_f32 != ok || check.as_fixed != ok) {
    fail(std::string("a runtime refuses it: double ") + common::table_status_name(check.as_f64) + ", float " +
         common::table_status_name(check.as_f32) + ", fixed point " + common::table_status_name(check.as_fixed));
  }
  return out;
}

}  // namespace starcal::ground
