// One measured frame of a turntable campaign or validation set, and the CSV
// text the simulator and `starcal demo` write: the same columns the campaign
// reader (core/campaign.hpp) requires, plus the sensor temperature when the
// rows carry one.
#pragma once

#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace starcal::ground {

/// One CSV row of a campaign or validation set: turntable pose and centroid,
/// and the sensor temperature when it was recorded.
struct TurntableRow {
  double azimuth_deg = 0.0;
  double elevation_deg = 0.0;
  double x_px = 0.0;
  double y_px = 0.0;
  /// Sensor temperature of the frame, °C; NaN when not recorded (a campaign
  /// at one, unknown temperature, as every campaign was before thermal tests).
  double temperature_c = std::numeric_limits<double>::quiet_NaN();
};

/// CSV text of rows: a comment line, then the header
/// azimuth_deg,elevation_deg,x_px,y_px and one line per row. When the rows
/// carry a temperature the header gains a last column, temperature_c, and
/// the text is otherwise the same; rows without one give exactly the text
/// they gave before the column existed. Throws std::invalid_argument when
/// some rows carry a temperature and others do not, or a temperature is
/// infinite (such a file could not be read back as it was meant).
std::string rows_to_csv(const std::vector<TurntableRow>& rows, std::string_view comment);

}  // namespace starcal::ground
