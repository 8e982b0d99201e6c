// A packed table's star vectors as the flight runtime computes them (double
// scalar, every block applied: S-curve, temperature model at the frame's
// temperature): what `evaluate` scores and `diff` compares, so that both
// judge the table that flies, not the fitter's model of it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>

#include <Eigen/Core>

namespace starcal::ground {

class TableVectors {
 public:
  /// Loads `bytes` (read from `path`, named in messages) into the runtime;
  /// throws std::runtime_error("PATH: the flight runtime refuses the table: STATUS").
  TableVectors(std::span<const std::uint8_t> bytes, const std::string& path);
  TableVectors(const TableVectors&) = delete;
  TableVectors& operator=(const TableVectors&) = delete;
  ~TableVectors();

  int detector_width() const;
  int detector_height() const;
  bool has_temperature_model() const;
  bool has_scurve() const;

  struct Star {
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    std::uint32_t status = 0;  ///< StarStatus bits (common/status.hpp)
  };
  /// The star vector of centroid (x, y): with the table's own optics, or at
  /// `temperature_c` (used only by a table with a temperature model).
  Star star(double x_px, double y_px) const;
  Star star(double x_px, double y_px, double temperature_c) const;

 private:
  struct Store;
  std::unique_ptr<Store> store_;
};

}  // namespace starcal::ground
