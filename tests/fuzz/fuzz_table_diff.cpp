// libFuzzer target, differential: one input becomes a table in all three
// runtime scalars (double, float, FixedPx), and the three must agree.
// Input: byte 0 is a mode (bit 0: re-seal the CRC, tests/support/table_seal.hpp),
// the rest the packed table (seeds: tests/corpus/table, shared with fuzz_table).
// Findings (each traps):
//  - the load decision (status) differs between runtimes (but for the one
//    documented premise of the fixed-point runtime alone: a detector wider or
//    taller than 8192 px is kOutOfRange there, after the checks of the
//    fields all runtimes make; such a table is not compared further);
//  - for a loaded table, a probe star (cell interiors, and the detector's
//    corners, and two centroids that no scalar holds exactly; each at least
//    kProbeMarginPx from the cell edges, and a probe outside the mesh from
//    the rim rule's thresholds, where a runtime's own rounding may rightly
//    pick the neighbouring cell or no cell: a probe nearer is not compared;
//    but in a table whose mesh has a cell that is not well-conditioned
//    (TableInfo::exact_lookup: folded, nearly straight at a corner, or with
//    an edge shorter than about 1/32 px), which every runtime locates with
//    the one exact integer lookup, every probe is compared, and with an
//    S-curve (which each runtime applies in its own arithmetic before the
//    lookup) every probe but those within the margin of the line through
//    any cell edge, of a rim rule threshold or of a lattice-index guess's
//    cell boundary)
//    gets different status bits, or a vector farther from double's than the
//    documented bounds of the runtimes' own arithmetic (float 0.02″, fixed
//    point 0.005″ plus its cell-term rounding over f, fixed_point_bound.hpp;
//    docs/table-format.md, "The float bound, with an S-curve"):
//    double is fed the centroid the other runtime was fed (float(x), or the
//    Q16 value), so that the input's rounding, amplified by the S-curve's
//    phase slope, is neither excused nor counted, with the table's own optics and with the optics
//    of frames at temperatures inside, at the exact ends of and beyond the
//    usable range (temperatures exact in every scalar: multiples of 2^-16 °C).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "starcal/common/byte_order.hpp"
#include "starcal/common/status.hpp"
#include "starcal/common/table_layout.hpp"
#include "starcal/flight/corrector.hpp"
#include "starcal/flight/fixed_convert.hpp"
#include "starcal/flight/fixed_point_bound.hpp"
#include "starcal/flight/table_decoder.hpp"
#include "starcal/flight/frame_optics.hpp"
#include "support/table_seal.hpp"

namespace {

using namespace starcal;
using common::TableStatus;

constexpr std::size_t kCap = 24;
flight::CoefficientTable<double, kCap, kCap> g_d;
flight::CoefficientTable<float, kCap, kCap> g_f;
flight::CoefficientTable<flight::FixedPx, kCap, kCap> g_x;

constexpr double kFloatBoundArcsec = 0.02;
double g_cell_rounding_px = 0.0;  // the loaded table's fixed_cell_rounding_px

[[noreturn]] void finding(const char* what, double a = 0.0, double b = 0.0, double c = 0.0) {
  std::fprintf(stderr, "fuzz_table_diff: runtimes disagree: %s (%.17g, %.17g, %.17g)\n", what, a, b, c);
  __builtin_trap();
}

double angle_arcsec(const double a[3], const double b[3]) {
  const double cx = a[1] * b[2] - a[2] * b[1], cy = a[2] * b[0] - a[0] * b[2], cz = a[0] * b[1] - a[1] * b[0];
  return std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) *
         206264.80624709636;
}

/// How far a probe keeps from a cell edge and a rim threshold (px): far
/// above each runtime's rounding of a centroid and of an edge test (float
/// at 8192 px: 5e-4 px; Q16: 1.5e-5 px), and above the probes' own 2^-8 px
/// grid, so that a cell thinner than this has no probe at all.
constexpr double kProbeMarginPx = 1.0 / 64.0;

/// Whether (x, y) lies within kProbeMarginPx of the segment from (ax, ay)
/// to (bx, by) (its bounding box first: most segments are far).
bool near_segment(double ax, double ay, double bx, double by, double x, double y) {
  const double m = kProbeMarginPx;
  if (x < (ax < bx ? ax : bx) - m || x > (ax > bx ? ax : bx) + m || y < (ay < by ? ay : by) - m ||
      y > (ay > by ? ay : by) + m) {
    return false;
  }
  const double dx = bx - ax, dy = by - ay, len2 = dx * dx + dy * dy;
  double t = len2 > 0.0 ? ((x - ax) * dx + (y - ay) * dy) / len2 : 0.0;
  t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
  const double ex = x - (ax + t * dx), ey = y - (ay + t * dy);
  return ex * ex + ey * ey < m * m;
}

/// Whether (x, y) lies within kProbeMarginPx of an edge of cell (i, j) (double's nodes).
bool near_cell_edge(std::size_t i, std::size_t j, double x, double y) {
  const std::size_t nx = static_cast<std::size_t>(g_d.info.nx);
  const std::size_t a = j * nx + i, ring[4] = {a, a + 1, a + nx + 1, a + nx};
  for (int k = 0; k < 4; ++k) {
    const std::size_t p = ring[k], q = ring[(k + 1) % 4];
    if (near_segment(g_d.node_x[p], g_d.node_y[p], g_d.node_x[q], g_d.node_y[q], x, y)) return true;
  }
  return false;
}

/// Whether (x, y) lies within kProbeMarginPx of any cell edge or of a rim
/// rule threshold (a column or row mean of the nodes).
bool near_any_boundary(double x, double y) {
  const std::size_t nx = static_cast<std::size_t>(g_d.info.nx), ny = static_cast<std::size_t>(g_d.info.ny);
  for (std::size_t j = 0; j + 1 < ny; ++j) {
    for (std::size_t i = 0; i + 1 < nx; ++i) {
      if (near_cell_edge(i, j, x, y)) return true;
    }
  }
  for (std::size_t i = 0; i < nx; ++i) {
    if (std::fabs(x - g_d.col_mean_x[i]) < kProbeMarginPx) return true;
  }
  for (std::size_t j = 0; j < ny; ++j) {
    if (std::fabs(y - g_d.row_mean_y[j]) < kProbeMarginPx) return true;
  }
  return false;
}

/// Whether edge(a, b) holds for some edge of the mesh (a node and its right
/// or upper neighbour, as node indices).
template <typename Edge>
bool any_edge(Edge edge) {
  const std::size_t nx = static_cast<std::size_t>(g_d.info.nx), ny = static_cast<std::size_t>(g_d.info.ny);
  for (std::size_t j = 0; j < ny; ++j) {
    for (std::size_t i = 0; i < nx; ++i) {
      const std::size_t a = j * nx + i;
      if ((i + 1 < nx && edge(a, a + 1)) || (j + 1 < ny && edge(a, a + nx))) return true;
    }
  }
  return false;
}

/// Whether (x, y) lies within kProbeMarginPx of the line (not only the
/// segment) through some cell edge, or of a lattice-index guess's cell
/// boundary. The walk steps by the sides of those lines: in a mesh of
/// well-conditioned cells a point near a line but far from its segment is
/// far from any decision, but with a folded cell the line of one of its
/// edges runs through a cell's inside. Such a mesh is located exactly, the
/// same in every runtime (TableInfo::exact_lookup), at the point each is
/// given; with an S-curve that point is each runtime's own rounding of the
/// corrected centroid, so a probe this near a decision is not compared there.
bool near_walk_decision(double x, double y) {
  const bool near_line = any_edge([x, y](std::size_t a, std::size_t b) {
    const double dx = g_d.node_x[b] - g_d.node_x[a], dy = g_d.node_y[b] - g_d.node_y[a];
    return std::fabs(dx * (y - g_d.node_y[a]) - dy * (x - g_d.node_x[a])) < kProbeMarginPx * std::hypot(dx, dy);
  });
  if (near_line) return true;
  const double u = g_d.ux * x + g_d.uy * y + g_d.u0, v = g_d.vx * x + g_d.vy * y + g_d.v0;
  constexpr double kGuessMarginCells = 1.0 / 256.0;  // float's and Q16's guess rounding: below 10^-4 cell
  return std::fabs(u - std::round(u)) < kGuessMarginCells || std::fabs(v - std::round(v)) < kGuessMarginCells;
}

/// Probe centroids: inside each enabled cell at (u, v) in {0.3, 0.7}² of its
/// corners (double's nodes), and the detector's corners and centre. In a
/// table located exactly (TableInfo::exact_lookup) without an S-curve every
/// probe is compared: each runtime walks the same integers from the same
/// point. Otherwise none nearer a boundary than kProbeMarginPx (with the
/// exact lookup and an S-curve, nor a walk decision).
void probes(std::vector<double>& xs, std::vector<double>& ys) {
  const bool exact = g_d.info.exact_lookup != 0u;
  const bool all = exact && g_d.scurve.bins == 0;
  const bool folded = exact && !all;
  const double W = g_d.info.detector_width, H = g_d.info.detector_height;
  const double fixed_pts[][2] = {{0.25, 0.25}, {W / 2 + 0.125, H / 2 + 0.375}, {W - 0.75, H - 0.75},
                                 {W - 0.75, 0.25}, {0.25, H - 0.75}, {W / 3.0, H / 3.0},
                                 {2.0 * W / 3.0 + 1.0 / 7.0, 2.0 * H / 3.0 - 1.0 / 9.0}};
  for (const auto& p : fixed_pts) {
    if (!all && (near_any_boundary(p[0], p[1]) || (folded && near_walk_decision(p[0], p[1])))) continue;
    xs.push_back(p[0]);
    ys.push_back(p[1]);
  }
  const std::size_t nx = static_cast<std::size_t>(g_d.info.nx), ny = static_cast<std::size_t>(g_d.info.ny);
  for (std::size_t j = 0; j + 1 < ny && j < 8; ++j) {
    for (std::size_t i = 0; i + 1 < nx && i < 8; ++i) {
      const std::size_t a = j * nx + i, b = a + 1, c = a + nx, d = c + 1;
      for (double u : {0.3, 0.7}) {
        for (double v : {0.3, 0.7}) {
          const double x = (1 - u) * (1 - v) * g_d.node_x[a] + u * (1 - v) * g_d.node_x[b] +
                           (1 - u) * v * g_d.node_x[c] + u * v * g_d.node_x[d];
          const double y = (1 - u) * (1 - v) * g_d.node_y[a] + u * (1 - v) * g_d.node_y[b] +
                           (1 - u) * v * g_d.node_y[c] + u * v * g_d.node_y[d];
          // On a 2^-8 px grid: exact in float and in Q16 as well.
          const double xr = std::round(x * 256.0) / 256.0, yr = std::round(y * 256.0) / 256.0;
          if (!all && near_cell_edge(i, j, xr, yr)) continue;
          if (folded && (near_any_boundary(xr, yr) || near_walk_decision(xr, yr))) continue;
          xs.push_back(xr);
          ys.push_back(yr);
        }
      }
    }
  }
}

/// Compares the three runtimes' answers for every probe with the given optics.
template <typename FrameD, typename FrameF, typename FrameX>
void compare(const std::vector<double>& xs, const std::vector<double>& ys, const FrameD* od, const FrameF* of,
             const FrameX* ox, double tc) {
  for (std::size_t k = 0; k < xs.size(); ++k) {
    const double x = xs[k], y = ys[k];
    const float xf = static_cast<float>(x), yf = static_cast<float>(y);
    const flight::FixedPx xq = flight::fixed_from_double<16>(x), yq = flight::fixed_from_double<16>(y);
    const double xdf = xf, ydf = yf, xdq = flight::to_double(xq), ydq = flight::to_double(yq);
    const auto rdf = od ? flight::correct_star(g_d, *od, xdf, ydf) : flight::correct_star(g_d, xdf, ydf);
    const auto rdq = od ? flight::correct_star(g_d, *od, xdq, ydq) : flight::correct_star(g_d, xdq, ydq);
    const auto rf = of ? flight::correct_star(g_f, *of, xf, yf) : flight::correct_star(g_f, xf, yf);
    const auto rx = ox ? flight::correct_star(g_x, *ox, xq, yq) : flight::correct_star(g_x, xq, yq);
    if (rdf.status != rf.status) finding("status bits, double vs float", rdf.status, rf.status, tc);
    if (rdq.status != rx.status) finding("status bits, double vs fixed", rdq.status, rx.status, tc);
    const double vdf[3] = {rdf.v.x, rdf.v.y, rdf.v.z}, vdq[3] = {rdq.v.x, rdq.v.y, rdq.v.z};
    const double vf[3] = {rf.v.x, rf.v.y, rf.v.z};
    const double vx[3] = {flight::to_double(rx.v.x), flight::to_double(rx.v.y), flight::to_double(rx.v.z)};
    const double af = angle_arcsec(vdf, vf), ax = angle_arcsec(vdq, vx);
    const double fixed_bound = flight::fixed_arithmetic_bound_arcsec(g_cell_rounding_px, od ? od->f : g_d.f);
    if (!(af <= kFloatBoundArcsec)) finding("vector, float vs double (arcsec; x, y)", af, x, y);
    if (!(ax <= fixed_bound)) finding("vector, fixed vs double (arcsec; x, y)", ax, x, y);
  }
}

/// Frame temperatures: the reference, the calibrated ends, the usable range's
/// exact ends and one step of 2^-16 °C beyond each, and far outside; all exact
/// in double, float and Q16.
void frame_temperatures(std::vector<double>& out) {
  const auto& m = g_x.thermal;  // Q16 °C
  const double q = 1.0 / 65536.0;
  const double ref = m.reference * q, lo = m.lo * q, hi = m.hi * q;
  for (double t : {ref, lo, hi, lo - q, hi + q, lo + q, hi - q, -2000.0, 2000.0, 0.5 * (lo + ref)}) {
    if (std::fabs(t) < 256.0 || t == std::round(t)) out.push_back(t);  // exact in float (24 bits)
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  std::vector<std::uint8_t> t(data + 1, data + size);
  if ((data[0] & 1u) != 0u) testing::reseal(t);
  const TableStatus sd = flight::decode_table(t.data(), t.size(), g_d);
  const TableStatus sf = flight::decode_table(t.data(), t.size(), g_f);
  const TableStatus sx = flight::decode_table(t.data(), t.size(), g_x);
  if (sd != sf) finding("load status, double vs float", double(sd), double(sf));
  const std::int64_t fixed_max = flight::TableRepr<flight::FixedPx>::kMaxDetector;
  const bool wide = t.size() >= common::kHeaderSize && (common::get_u16(t.data() + common::hdr::kDetWidth) > fixed_max ||
                                                        common::get_u16(t.data() + common::hdr::kDetHeight) > fixed_max);
  if (wide && sx == TableStatus::kOutOfRange) return 0;  // documented: the fixed-point runtime's own premise
  if (sd != sx) finding("load status, double vs fixed", double(sd), double(sx));
  if (sd != TableStatus::kOk) return 0;
  if (g_d.info.exact_lookup != g_f.info.exact_lookup || g_d.info.exact_lookup != g_x.info.exact_lookup) {
    finding("exact lookup, double / float / fixed", g_d.info.exact_lookup, g_f.info.exact_lookup, g_x.info.exact_lookup);
  }
  g_cell_rounding_px = flight::fixed_cell_rounding_px(t.data(), t.size());
  if (!(g_cell_rounding_px >= 0.0)) finding("a table that loads has no fixed-point bound", g_cell_rounding_px);
  std::vector<double> xs, ys;
  probes(xs, ys);
  compare<flight::FrameOptics<double>, flight::FrameOptics<float>, flight::FrameOptics<flight::FixedPx>>(
      xs, ys, nullptr, nullptr, nullptr, 0.0);
  std::vector<double> temps;
  frame_temperatures(temps);
  for (double tc : temps) {
    flight::FrameOptics<double> od;
    flight::FrameOptics<float> of;
    flight::FrameOptics<flight::FixedPx> ox;
    const TableStatus fd = flight::optics_at(g_d, tc, od);
    const TableStatus ff = flight::optics_at(g_f, static_cast<float>(tc), of);
    const TableStatus fq = flight::optics_at(g_x, flight::fixed_from_double<16>(tc), ox);
    if (fd != ff || fd != fq) finding("frame optics status", double(fd), double(ff), double(fq));
    if (od.status != of.status || od.status != ox.status) finding("frame status", od.status, of.status, tc);
    compare(xs, ys, &od, &of, &ox, tc);
  }
  return 0;
}
