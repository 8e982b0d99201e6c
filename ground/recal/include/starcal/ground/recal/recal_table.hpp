// The table a recalibration writes: the base table's bytes with the change of
// optics (optics_change.hpp) folded into its stored f, x0, y0 and polynomial
// coefficients, in the base table's own stored kind, everything else (zone
// mesh and cells, S-curve block, temperature block) byte for byte as it was,
// plus a recalibration block (table_recalibration_block.hpp) naming the base.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "starcal/ground/recal/optics_change.hpp"

namespace starcal::ground {

/// A table of the nominal pinhole (f, x0, y0), no distortion, for a start
/// without a base table: a 2 × 2-node mesh just outside the detector, zero
/// polynomial and cells, f64.
std::vector<std::uint8_t> nominal_table(int width_px, int height_px, double f_px, double x0_px, double y0_px);

/// The recalibrated table. `from_table` false: the base is a nominal_table
/// (the block then names no base table). Throws std::invalid_argument when the
/// change cannot be stored (a fixed-point value beyond its Q format) or any
/// runtime (double, float, fixed point) refuses the result.
std::vector<std::uint8_t> recalibrated_table(std::span<const std::uint8_t> base, const OpticsDelta& change,
                                             bool from_table);

}  // namespace starcal::ground
