#include "starcal/ground/models/model_list.hpp"

#include "starcal/ground/models/neural_net.hpp"
#include "starcal/ground/models/polynomial_model.hpp"
#include "starcal/ground/models/radial_model.hpp"
#include "starcal/ground/models/zone_model.hpp"

namespace starcal::ground {

std::vector<std::shared_ptr<const ModelFitter>> model_fitters() {
  return {
      std::make_shared<RadialFitter>(),
      std::make_shared<PolynomialFitter>(),
      std::make_shared<ZoneFitter>(),
      std::make_shared<NeuralNetFitter>(),
  };
}

}  // namespace starcal::ground
