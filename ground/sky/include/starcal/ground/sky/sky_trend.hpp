// The low-frequency part of an attitude-error series (seed §2.2 and its
// reference [10], Schmidt et al., ASTRO 15/APS flight experience): the trend
// of the total error, extracted with a sliding window.
//
// Our trend is a centred moving average over a window of `window_s` seconds
// (time-based, so dropped frames are handled): trend(t_k) = mean of the samples
// with |t_i − t_k| ≤ window_s/2. Near the ends the window is truncated to the
// samples that exist. A window much longer than the noise correlation time
// (one frame) and the S-curve period of a moving star (1 px of drift), but
// much shorter than the time a star takes to cross a calibration cell, keeps
// the optical (field-dependent) error and removes the temporal noise; the
// residual noise in the trend is σ_frame/√(frames per window).
#pragma once

#include <span>
#include <vector>

namespace starcal::ground {

/// Centred moving average of v over |Δt| ≤ window_s/2. t must be non-decreasing.
std::vector<double> moving_average_trend(std::span<const double> t, std::span<const double> v, double window_s);

/// Mean and (population) standard deviation.
double mean_of(std::span<const double> v);
double std_of(std::span<const double> v);

}  // namespace starcal::ground
