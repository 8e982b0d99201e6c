#include "starcal/ground/models/standard_models.hpp"

#include <mutex>

#include "starcal/ground/models/polynomial_model.hpp"
#include "starcal/ground/models/zone_model.hpp"

namespace starcal::ground {

Eigen::Vector2d RadialDistortion::correction(double x, double y) const { return radial_correction(model_, x, y); }
Eigen::Vector2d PolynomialDistortion::correction(double x, double y) const { return polynomial_correction(model_, x, y); }
Eigen::Vector2d ZoneDistortion::correction(double x, double y) const {
  const ZoneCorrection z = zone_correction(model_, x, y);
  return {z.dx, z.dy};
}

CalibrationModel fit_zone_model(const ResidualField& field, MeshBuild* info) {
  CalibrationModel m;
  m.intrinsics = field.intrinsics;
  m.alignment = field.alignment;
  m.polynomial = fit_polynomial(field);
  m.mesh = build_zone_mesh(field, m.polynomial, info);
  return m;
}

namespace {

class RadialFitter final : public ModelFitter {
 public:
  std::string_view name() const override { return "radial"; }
  std::string_view description() const override { return "radial distortion formula (k1..k3, odd radial terms)"; }
  std::unique_ptr<DistortionModel> fit(const ResidualField& f) const override {
    return std::make_unique<RadialDistortion>(fit_radial(f));
  }
};

class PolynomialFitter final : public ModelFitter {
 public:
  std::string_view name() const override { return "polynomial"; }
  std::string_view description() const override { return "global 3rd-order polynomial (eq. 7)"; }
  std::unique_ptr<DistortionModel> fit(const ResidualField& f) const override {
    return std::make_unique<PolynomialDistortion>(fit_polynomial(f));
  }
};

class ZoneFitter final : public ModelFitter {
 public:
  std::string_view name() const override { return "zone"; }
  std::string_view description() const override { return "net zone division: polynomial + per-cell bilinear (eqs. 7-8)"; }
  std::unique_ptr<DistortionModel> fit(const ResidualField& f) const override {
    return std::make_unique<ZoneDistortion>(fit_zone_model(f));
  }
};

std::mutex& registry_mutex() {
  static std::mutex m;
  return m;
}
std::vector<std::shared_ptr<const ModelFitter>>& extra_fitters() {
  static std::vector<std::shared_ptr<const ModelFitter>> v;
  return v;
}

}  // namespace

std::vector<std::shared_ptr<const ModelFitter>> model_fitters() {
  std::vector<std::shared_ptr<const ModelFitter>> out{std::make_shared<RadialFitter>(), std::make_shared<PolynomialFitter>(),
                                                      std::make_shared<ZoneFitter>()};
  const std::lock_guard<std::mutex> lock(registry_mutex());
  for (const auto& f : extra_fitters()) out.push_back(f);
  return out;
}

void register_model_fitter(std::shared_ptr<const ModelFitter> fitter) {
  const std::lock_guard<std::mutex> lock(registry_mutex());
  extra_fitters().push_back(std::move(fitter));
}

}  // namespace starcal::ground
