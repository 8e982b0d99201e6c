// The models the fitter compares, in report order, listed in one place
// (model_list.cpp): fit_calibration() fits, evaluates and reports each one
// under methods.<name()>. A new model implements DistortionModel and
// ModelFitter (core/distortion_model.hpp) in its own file here and adds one
// line to the list.
#pragma once

#include <memory>
#include <vector>

#include "starcal/ground/core/distortion_model.hpp"

namespace starcal::ground {

/// radial, polynomial, zone, neural_net.
std::vector<std::shared_ptr<const ModelFitter>> model_fitters();

}  // namespace starcal::ground
