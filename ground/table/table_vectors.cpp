#include "starcal/ground/table/table_vectors.hpp"

#include <stdexcept>

#include "starcal/common/table_layout.hpp"
#include "starcal/flight/runtime.hpp"

namespace starcal::ground {

namespace sf = starcal::flight;

struct TableVectors::Store {
  sf::TableStore<double, common::kMaxMeshDim, common::kMaxMeshDim> store;
};

TableVectors::TableVectors(std::span<const std::uint8_t> bytes, const std::string& path)
    : store_(std::make_unique<Store>()) {
  const common::TableStatus st = store_->store.load_and_activate(bytes.data(), bytes.size());
  if (st != common::TableStatus::kOk) {
    throw std::runtime_error(path + ": the flight runtime refuses the table: " + common::table_status_name(st));
  }
}

TableVectors::~TableVectors() = default;

int TableVectors::detector_width() const { return store_->store.acquire().table()->info.detector_width; }
int TableVectors::detector_height() const { return store_->store.acquire().table()->info.detector_height; }
bool TableVectors::has_temperature_model() const { return store_->store.acquire().table()->thermal.order != 0; }
bool TableVectors::has_scurve() const { return store_->store.acquire().table()->scurve.bins != 0; }

namespace {

template <typename Result>
TableVectors::Star star_of(const Result& r) {
  TableVectors::Star s;
  s.v = Eigen::Vector3d(r.v.x, r.v.y, r.v.z);
  s.status = r.status;
  return s;
}

}  // namespace

TableVectors::Star TableVectors::star(double x_px, double y_px) const {
  auto reader = store_->store.acquire();
  return star_of(sf::correct_star(*reader.table(), x_px, y_px));
}

TableVectors::Star TableVectors::star(double x_px, double y_px, double temperature_c) const {
  auto reader = store_->store.acquire();
  const auto& t = *reader.table();
  if (t.thermal.order == 0) return star_of(sf::correct_star(t, x_px, y_px));
  sf::FrameOptics<double> frame;
  if (sf::optics_at(t, temperature_c, frame) != common::TableStatus::kOk) {
    throw std::invalid_argument("the runtime refuses the temperature " + std::to_string(temperature_c) + " degC");
  }
  return star_of(sf::correct_star(t, frame, x_px, y_px));
}

}  // namespace starcal::ground
