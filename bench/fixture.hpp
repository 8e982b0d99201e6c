// Everything the benchmarks share, built once: the paper's simulated sensor,
// its campaign fitted by the ground code (pinhole + polynomial + zone mesh),
// the OpenCV peer models and the neural-network baseline fitted to the same
// campaign, the packed tables, the stars to correct, and every model's
// accuracy on the simulator's validation set (SPEC §2 metric).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "flight_access.hpp"  // kBatch
#include "opencv_peer.hpp"
#include "starcal/ground/core/calibration_model.hpp"
#include "starcal/ground/core/campaign.hpp"
#include "starcal/ground/models/neural_net.hpp"
#include "starcal/ground/sim/simulator.hpp"

namespace starcal::bench {


/// Validation 3σ (arcsec) per axis, SPEC §2.
struct Accuracy {
  double x_3sigma_arcsec = 0.0;
  double y_3sigma_arcsec = 0.0;
  int points = 0;
};

struct BenchData {
  ground::SimulatedCampaign sim;
  ground::Campaign campaign;
  ground::CalibrationModel model;
  std::vector<ground::TurntablePoint> validation;
  std::vector<Eigen::Vector3d> validation_reference;  ///< eq. 9, fitted alignment
  OpenCvModel cv5, cv14;
  ground::NeuralNet nn;
  /// Packed tables, index 0 f64, 1 f32, 2 fixed.
  std::array<std::vector<std::uint8_t>, 3> tables;
  /// kBatch stars, uniform over the whole detector (rim included), seeded.
  std::vector<double> star_x, star_y;
  std::vector<float> star_xf, star_yf;
  nlohmann::json accuracy;  ///< per model, written into summary.json
};

/// Built once; bench_data() also runs the flight checks (bench_starcal.cpp)
/// the first time. bench_data_raw() is for those checks themselves.
const BenchData& bench_data();
BenchData& bench_data_raw();

/// 3σ of the SPEC §2 angle errors of `vector_of(x, y)` on the validation set.
Accuracy validation_accuracy(const BenchData& d,
                             const std::function<Eigen::Vector3d(double, double)>& vector_of);

}  // namespace starcal::bench
