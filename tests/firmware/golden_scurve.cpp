// Host helper of make-golden.sh: adds a known pixel-phase (S-curve)
// correction to a packed table as an S-curve block (format version 2),
// through the one encoder (common/table_encoder.hpp). The shape is analytic
// and fixed, so that the golden data are reproducible before any S-curve
// has been fitted: per axis, over 12 bins of the phase p,
//   c(p) = -A·(sin 2πp + 0.3·sin 4πp)·(1 + 0.5·rho2),
// A = 0.05 px in x and 0.04 px in y, centred on the detector's centre with
// rho2 = 1 at its corners.
//
// usage: golden_scurve IN.bin OUT.bin
#include <cmath>

#include "starcal/common/byte_order.hpp"
#include "starcal/common/scurve_model.hpp"
#include "golden_block_tool.hpp"

int main(int argc, char** argv) {
  namespace sc = starcal::common;
  return append_block_to_table_file(argc, argv, [](std::uint8_t* bytes, std::size_t& size, std::size_t capacity) {
    const double w = sc::get_u16(bytes + sc::hdr::kDetWidth), h = sc::get_u16(bytes + sc::hdr::kDetHeight);
    sc::ScurveModel m;
    m.bins = 12;
    m.centre_x_px = (w - 1.0) / 2.0;
    m.centre_y_px = (h - 1.0) / 2.0;
    m.inv_radius2 = 4.0 / (w * w + h * h);
    for (int k = 0; k < m.bins; ++k) {
      const double p = static_cast<double>(k) / m.bins;
      const double shape = -(std::sin(2.0 * M_PI * p) + 0.3 * std::sin(4.0 * M_PI * p));
      m.x_base[static_cast<std::size_t>(k)] = 0.05 * shape;
      m.x_slope[static_cast<std::size_t>(k)] = 0.025 * shape;
      m.y_base[static_cast<std::size_t>(k)] = 0.04 * shape;
      m.y_slope[static_cast<std::size_t>(k)] = 0.02 * shape;
    }
    return sc::append_scurve_block(bytes, size, capacity, m);
  });
}
