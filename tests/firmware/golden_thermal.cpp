// Host helper of make-golden.sh: adds a known temperature model to a packed
// table as a thermal block (format version 2), through the one encoder
// (common/table_encoder.hpp). The model is fixed, so that the golden data
// are reproducible before any temperature model has been fitted: calibrated
// over [-20, 60] °C around 20 °C, quadratic, with the paper's kind of lens
// drift: focal length +0.075 px/°C (25 ppm/°C of a 3000-px lens), principal
// point +0.04 / -0.03 px/°C, the polynomial's linear terms 0.002 px/°C and
// the others 0.0005 px/°C, each with a small curvature.
//
// usage: golden_thermal IN.bin OUT.bin

#include "golden_block_tool.hpp"
#include "starcal/common/thermal_model.hpp"

int main(int argc, char** argv) {
  namespace sc = starcal::common;
  return append_block_to_table_file(argc, argv, [](std::uint8_t* bytes, std::size_t& size, std::size_t capacity) {
    sc::ThermalModel m;
    m.reference_c = 20.0;
    m.lo_c = -20.0;
    m.hi_c = 60.0;
    m.order = 2;
    m.d1[sc::thp::kF] = 0.075;
    m.d2[sc::thp::kF] = 2e-4;
    m.d1[sc::thp::kX0] = 0.04;
    m.d2[sc::thp::kX0] = -3e-4;
    m.d1[sc::thp::kY0] = -0.03;
    m.d2[sc::thp::kY0] = 2e-4;
    for (std::size_t k = 0; k < 9u; ++k) {
      const double slope = k < 2u ? 0.002 : 0.0005;
      m.d1[sc::thp::kRx + k] = slope;
      m.d1[sc::thp::kRy + k] = -slope;
      m.d2[sc::thp::kRx + k] = 1e-5;
      m.d2[sc::thp::kRy + k] = -1e-5;
    }
    return sc::append_thermal_block(bytes, size, capacity, m);
  });
}
