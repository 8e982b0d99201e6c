// pack_table(): CalibrationModel -> the packed flight table (common/
// table_encoder.hpp), then proved loadable by the flight decoder itself and
// checked for a bounded cell lookup over a dense sample of the detector, in
// double and in the table's own scalar, against the mesh it decoded.
#include "starcal/ground/table/table_writer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <type_traits>
#include <stdexcept>
#include <string>

#include "starcal/common/cell_flags.hpp"
#include "starcal/common/status.hpp"
#include "starcal/common/table_encoder.hpp"
#include "starcal/flight/cell_lookup.hpp"
#include "starcal/flight/fixed_convert.hpp"
#include "starcal/flight/table_decoder.hpp"
#include "starcal/ground/models/zone_model.hpp"

namespace starcal::ground {

namespace {

constexpr std::size_t kCap = common::kMaxMeshDim;

[[noreturn]] void fail(const std::string& why) { throw std::invalid_argument("pack_table: " + why); }

void require_finite(double v, const char* what) {
  if (!std::isfinite(v)) fail(std::string(what) + " is not finite");
}

/// Node k of a decoded table, in pixels.
template <typename Table>
double node_px(const typename Table::Px* nodes, std::size_t k) {
  if constexpr (Table::Repr::kFixed) {
    return std::ldexp(static_cast<double>(nodes[k]), -16);
  } else {
    return static_cast<double>(nodes[k]);
  }
}

/// Whether cell (i, j) of the decoded table's own mesh contains (x, y), each
/// edge test allowed `tol` px (tol < 0: strictly inside by -tol px).
template <typename Table>
bool decoded_cell_contains(const Table& t, int i, int j, double x, double y, double tol) {
  const int nx = t.info.nx;
  const std::size_t a = static_cast<std::size_t>(j * nx + i), b = a + 1, c = a + static_cast<std::size_t>(nx),
                    d = c + 1;
  auto X = [&](std::size_t k) { return node_px<Table>(t.node_x, k); };
  auto Y = [&](std::size_t k) { return node_px<Table>(t.node_y, k); };
  // side(p)/|B - A|: signed distance of p left of A -> B, px.
  auto dist = [&](std::size_t p, std::size_t q) {
    const double ex = X(q) - X(p), ey = Y(q) - Y(p);
    return (ex * (y - Y(p)) - ey * (x - X(p))) / std::hypot(ex, ey);
  };
  return dist(a, c) <= tol && dist(b, d) >= -tol && dist(a, b) >= -tol && dist(c, d) <= tol;
}

/// Every point of a dense grid over the detector, as runtime `t` (decoded
/// from the packed bytes) receives it, must be placed by the bounded walk in
/// a cell of the table's OWN decoded mesh that contains it, and no cell may
/// contain a point the walk calls extrapolated. Judged with the runtime's
/// rounding as tolerance: a point within rounding of an edge belongs to
/// either cell, and the stored mesh of an f32 or fixed table is the rounded
/// one, not the fitter's.
template <typename Scalar>
void check_lookup(const CalibrationModel& model, const flight::CoefficientTable<Scalar, kCap, kCap>& t) {
  using Table = flight::CoefficientTable<Scalar, kCap, kCap>;
  const int nx = t.info.nx, ny = t.info.ny;
  const double maxdim = std::max(model.detector_width_px, model.detector_height_px);
  double tol = 1e-9 * maxdim;  // double: the edge test's own rounding
  if constexpr (std::is_same_v<Scalar, float>) tol = 16.0 * std::numeric_limits<float>::epsilon() * maxdim;
  constexpr int kSteps = 160;
  for (int a = 0; a <= kSteps; ++a) {
    for (int b = 0; b <= kSteps; ++b) {
      const Scalar xs = flight::centroid_from_double<Scalar>(-0.5 + model.detector_width_px * (a + 0.37) / (kSteps + 1));
      const Scalar ys = flight::centroid_from_double<Scalar>(-0.5 + model.detector_height_px * (b + 0.61) / (kSteps + 1));
      typename Table::Px px{}, py{};
      double x = 0.0, y = 0.0;
      if constexpr (Table::Repr::kFixed) {
        px = xs.raw();
        py = ys.raw();
        x = flight::to_double(xs);
        y = flight::to_double(ys);
      } else {
        px = xs;
        py = ys;
        x = static_cast<double>(xs);
        y = static_cast<double>(ys);
      }
      const flight::detail::CellHit hit = flight::detail::locate_cell(t, px, py);
      if (!hit.extrapolated) {
        if (!decoded_cell_contains(t, hit.i, hit.j, x, y, tol)) {
          fail("bounded cell lookup lands outside its cell at (" + std::to_string(x) + ", " + std::to_string(y) + ")");
        }
        continue;
      }
      for (int j = 0; j + 1 < ny; ++j) {
        for (int i = 0; i + 1 < nx; ++i) {
          if (decoded_cell_contains(t, i, j, x, y, -tol)) {
            fail("bounded cell lookup (" + std::to_string(common::kMaxLookupSteps) +
                 " steps) misses cell (" + std::to_string(i) + ", " + std::to_string(j) + ") at (" +
                 std::to_string(x) + ", " + std::to_string(y) + "): mesh too distorted for the affine index guess");
          }
        }
      }
    }
  }
}

/// The flight decoder of runtime Scalar loads the packed bytes, and its
/// bounded lookup finds the cells of the mesh it decoded.
template <typename Scalar>
void require_loads(const CalibrationModel& model, const std::vector<std::uint8_t>& bytes, const char* runtime) {
  auto t = std::make_unique<flight::CoefficientTable<Scalar, kCap, kCap>>();
  const common::TableStatus st = flight::decode_table(bytes.data(), bytes.size(), *t);
  if (st != common::TableStatus::kOk) {
    fail(std::string("the flight runtime (") + runtime + ") refuses the table: " + common::table_status_name(st) +
         " (see docs/table-format.md, validation rules)");
  }
  check_lookup(model, *t);
}

/// Refuses a scalar kind, mesh or detector the format cannot hold, and
/// arrays that do not match the mesh.
void check_table_shape(const CalibrationModel& model, common::ScalarKind kind) {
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
}

/// Refuses a non-finite global term (polynomial, interior orientation, cell
/// size) or node.
void check_finite_terms(const CalibrationModel& model) {
  const ZoneMesh& m = model.mesh;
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
  for (std::size_t k = 0; k < m.node_x.size(); ++k) {
    require_finite(m.node_x[k], "a node x");
    require_finite(m.node_y[k], "a node y");
  }
}

/// The cell terms as the format stores them (4 per cell and axis), refused
/// when non-finite or when a cell carries unknown flag bits.
void flat_cell_terms(const ZoneMesh& m, std::vector<double>& gx, std::vector<double>& gy) {
  const std::size_t cells = m.gx.size();
  gx.assign(4 * cells, 0.0);
  gy.assign(4 * cells, 0.0);
  for (std::size_t c = 0; c < cells; ++c) {
    for (std::size_t k = 0; k < 4; ++k) {
      gx[4 * c + k] = m.gx[c][k];
      gy[4 * c + k] = m.gy[c][k];
      require_finite(gx[4 * c + k], "a cell coefficient gx");
      require_finite(gy[4 * c + k], "a cell coefficient gy");
    }
    if ((m.cell_flags[c] & ~common::kCellFlagsKnown) != 0) fail("cell " + std::to_string(c) + " has unknown flag bits");
  }
}

/// What the encoder packs: the model's terms, the flat cell terms and the
/// affine index guess fitted to the nodes.
common::TableSource table_source(const CalibrationModel& model, const std::vector<double>& gx, const std::vector<double>& gy) {
  const ZoneMesh& m = model.mesh;
  const PolynomialModel& p = model.polynomial;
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
  src.lookup_steps = static_cast<std::uint8_t>(common::kMaxLookupSteps);
  // The pixel-phase correction, when the fit has one: an S-curve block
  // (format version 2). Without it the table is version 1, byte for byte.
  if (model.scurve) src.scurve = &*model.scurve;
  // The temperature model, when the fit has one: a thermal block.
  if (model.thermal) src.thermal = &*model.thermal;
  return src;
}

}  // namespace

std::vector<std::uint8_t> pack_table(const CalibrationModel& model, common::ScalarKind kind) {
  check_table_shape(model, kind);
  check_finite_terms(model);
  std::vector<double> gx, gy;
  flat_cell_terms(model.mesh, gx, gy);
  const common::TableSource src = table_source(model, gx, gy);

  std::vector<std::uint8_t> bytes(std::max<std::size_t>(common::encoded_table_size(src, kind), 1u));
  std::size_t written = 0;
  const common::EncodeError e = common::encode_table(src, kind, bytes.data(), bytes.size(), written);
  if (e != common::EncodeError::kNone) fail(common::encode_error_name(e));
  bytes.resize(written);

  // The flight decoder is the judge of what is representable.
  require_loads<double>(model, bytes, "double");
  if (kind == common::ScalarKind::kF32) require_loads<float>(model, bytes, "float");
  if (kind == common::ScalarKind::kFixed) require_loads<flight::FixedPx>(model, bytes, "fixed point");
  return bytes;
}

}  // namespace starcal::ground
