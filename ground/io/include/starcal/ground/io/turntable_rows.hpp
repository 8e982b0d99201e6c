// One measured frame of a turntable campaign or validation set, and the CSV
// text the simulator and `starcal demo` write: the same columns the campaign
// reader (core/campaign.hpp) requires.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace starcal::ground {

/// One CSV row of a campaign or validation set: turntable pose and centroid.
struct TurntableRow {
  double azimuth_deg = 0.0;
  double elevation_deg = 0.0;
  double x_px = 0.0;
  double y_px = 0.0;
};

/// CSV text of rows (header azimuth_deg,elevation_deg,x_px,y_px, a comment line first).
std::string rows_to_csv(const std::vector<TurntableRow>& rows, std::string_view comment);

}  // namespace starcal::ground
