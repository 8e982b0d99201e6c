// Packs a fitted CalibrationModel into the flight table of common/ (the
// layout is documented in docs/table-format.md).
#pragma once

#include <cstdint>
#include <vector>

#include "starcal/common/table_layout.hpp"
#include "starcal/ground/core/calibration_model.hpp"

namespace starcal::ground {

/// The packed, CRC-sealed table for `model` in the given scalar kind.
/// Throws std::invalid_argument (with the reason) when the model cannot be
/// represented (mesh too large for the format, values out of the fixed-point
/// range, non-finite values).
std::vector<std::uint8_t> pack_table(const CalibrationModel& model, common::ScalarKind kind);

}  // namespace starcal::ground
