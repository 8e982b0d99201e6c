// pack_table(): CalibrationModel -> the packed flight table (common/
// table_encoder.hpp), then proved loadable by the flight decoder itself and
// checked for a bounded cell lookup over a dense sample of the detector.
#include "starcal/ground/table/table_writer.hpp"

#include <array>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "starcal/common/status.hpp"
#include "starcal/common/table_encoder.hpp"
#include "starcal/flight/cell_lookup.hpp"
#include "starcal/flight/table_decoder.hpp"
#include "starcal/ground/models/zone_model.hpp"

namespace starcal::ground {

namespace {

constexpr std::size_t kCap = common::kMaxMeshDim;

[[noreturn]] void fail(const std::string& why) { throw std::invalid_argument("pack_table: " + why); }

void require_finite(double v, const char* what) {
  if (!std::isfinite(v)) fail(std::string(what) + " is not finite");
}

/// Every point of a dense grid over the detector must be placed by the
/// bounded walk in a cell that contains it whenever any cell does.
void check_lookup(const CalibrationModel& model, const flight::CoefficientTable<double, kCap, kCap>& t) {
  const ZoneMesh& m = model.mesh;
  constexpr int kSteps = 160;
  for (int a = 0; a <= kSteps; ++a) {
    for (int b = 0; b <= kSteps; ++b) {
      const double x = -0.5 + model.detector_width_px * (a + 0.37) / (kSteps + 1);
      const double y = -0.5 + model.detector_height_px * (b + 0.61) / (kSteps + 1);
      const flight::CellHit hit = flight::locate_cell(t, x, y);
      if (!hit.extrapolated) {
        if (!cell_contains(m, hit.i, hit.j, x, y)) {
          fail("bounded cell lookup lands outside its cell at (" + std::to_string(x) + ", " + std::to_string(y) + ")");
        }
        continue;
      }
      for (int j = 0; j + 1 < m.ny; ++j) {
        for (int i = 0; i + 1 < m.nx; ++i) {
          if (cell_contains(m, i, j, x, y)) {
            fail("bounded cell lookup (" + std::to_string(flight::kMaxLookupSteps) +
                 " steps) misses cell (" + std::to_string(i) + ", " + std::to_string(j) + ") at (" +
                 std::to_string(x) + ", " + std::to_string(y) + "): mesh too distorted for the affine index guess");
          }
        }
      }
    }
  }
}

template <typename Scalar>
void require_loads(const std::vector<std::uint8_t>& bytes, const char* runtime) {
  auto t = std::make_unique<flight::CoefficientTable<Scalar, kCap, kCap>>();
  const common::TableStatus st = flight::decode_table(bytes.data(), bytes.size(), *t);
  if (st != common::TableStatus::kOk) {
    fail(std::string("the flight runtime (") + runtime + ") refuses the table: " + common::table_status_name(st) +
         " (see docs/table-format.md, validation rules)");
  }
}

}  // namespace

std::vector<std::uint8_t> pack_table(const CalibrationModel& model, common::ScalarKind kind) {
  const ZoneMesh& m = model.mesh;
  if (kind != common::ScalarKind::kF64 && kind != common::ScalarKind::kF32 && kind != common::ScalarKind::kFixed) {
    fail("unknown scalar kind " + std::to_string(static_cast<int>(kind)));
  }
  if (m.nx < common::kMinMeshDim || m.ny < common::kMinMeshDim || m.nx > common::kMaxMeshDim ||
      m.ny > common::kMaxMeshDim) {
    fail("mesh " + std::to_string(m.nx) + " x " + std::to_string(m.ny) + " outside the format's " +
         std::to_string(common::kMinMeshDim) + ".." + std::to_string(common::kMaxMeshDim) + " nodes per axis");
  }
  if (model.detector_width_px < common::kMinDetectorDim || model.detector_width_px > common::kMaxDetectorDim ||
      model.detector_height_px < common::kMinDetectorDim || model.detector_height_px > common::kMaxDetectorDim) {
    fail("detector " + std::to_string(model.detector_width_px) + " x " + std::to_string(model.detector_height_px) +
         " px outside " + std::to_string(common::kMinDetectorDim) + ".." + std::to_string(common::kMaxDetectorDim));
  }
  const std::size_t nodes = static_cast<std::size_t>(m.nx) * static_cast<std::size_t>(m.ny);
  const std::size_t cells = static_cast<std::size_t>(m.nx - 1) * static_cast<std::size_t>(m.ny - 1);
  if (m.node_x.size() != nodes || m.node_y.size() != nodes) fail("node arrays do not have nx*ny entries");
  if (m.gx.size() != cells || m.gy.size() != cells || m.cell_flags.size() != cells) {
    fail("cell arrays do not have (nx-1)*(ny-1) entries");
  }
  const PolynomialModel& p = model.polynomial;
  require_finite(p.centre_x, "polynomial centre_x");
  require_finite(p.centre_y, "polynomial centre_y");
  require_finite(p.inv_scale, "polynomial inv_scale");
  for (double v : p.rx) require_finite(v, "a polynomial coefficient rx");
  for (double v : p.ry) require_finite(v, "a polynomial coefficient ry");
  require_finite(model.intrinsics.f_px, "f");
  require_finite(model.intrinsics.x0_px, "x0");
  require_finite(model.intrinsics.y0_px, "y0");
  require_finite(m.inv_cell_size, "inv_cell_size");
  for (std::size_t k = 0; k < nodes; ++k) {
    require_finite(m.node_x[k], "a node x");
    require_finite(m.node_y[k], "a node y");
  }
  std::vector<double> gx(4 * cells), gy(4 * cells);
  for (std::size_t c = 0; c < cells; ++c) {
    for (std::size_t k = 0; k < 4; ++k) {
      gx[4 * c + k] = m.gx[c][k];
      gy[4 * c + k] = m.gy[c][k];
      require_finite(gx[4 * c + k], "a cell coefficient gx");
      require_finite(gy[4 * c + k], "a cell coefficient gy");
    }
    if ((m.cell_flags[c] & ~0x03u) != 0u) fail("cell " + std::to_string(c) + " has unknown flag bits");
  }

  common::TableSource src;
  src.detector_width = static_cast<std::uint16_t>(model.detector_width_px);
  src.detector_height = static_cast<std::uint16_t>(model.detector_height_px);
  src.nx = static_cast<std::uint16_t>(m.nx);
  src.ny = static_cast<std::uint16_t>(m.ny);
  src.centre_x = p.centre_x;
  src.centre_y = p.centre_y;
  src.inv_scale = p.inv_scale;
  src.rx = p.rx.data();
  src.ry = p.ry.data();
  src.f = model.intrinsics.f_px;
  src.x0 = model.intrinsics.x0_px;
  src.y0 = model.intrinsics.y0_px;
  if (!common::fit_index_guess(m.node_x.data(), m.node_y.data(), static_cast<std::size_t>(m.nx),
                               static_cast<std::size_t>(m.ny), src.guess)) {
    fail("degenerate node mesh: no affine index guess");
  }
  src.inv_cell = m.inv_cell_size;
  src.node_x = m.node_x.data();
  src.node_y = m.node_y.data();
  src.gx = gx.data();
  src.gy = gy.data();
  src.cell_flags = m.cell_flags.data();
  src.lookup_steps = static_cast<std::uint8_t>(flight::kMaxLookupSteps);

  std::vector<std::uint8_t> bytes(common::encoded_table_size(kind, src.nx, src.ny));
  std::size_t written = 0;
  const common::EncodeError e = common::encode_table(src, kind, bytes.data(), bytes.size(), written);
  if (e != common::EncodeError::kNone) fail(common::encode_error_name(e));
  bytes.resize(written);

  // The flight decoder is the judge of what is representable.
  require_loads<double>(bytes, "double");
  if (kind == common::ScalarKind::kF32) require_loads<float>(bytes, "float");
  if (kind == common::ScalarKind::kFixed) require_loads<flight::FixedPx>(bytes, "fixed point");
  auto t = std::make_unique<flight::CoefficientTable<double, kCap, kCap>>();
  (void)flight::decode_table(bytes.data(), bytes.size(), *t);
  check_lookup(model, *t);
  return bytes;
}

}  // namespace starcal::ground
