// Recalibration from identified stars end to end: an observations CSV of N
// rows (50 stars a frame, N/50 frames, 1 % misidentified) → reading →
// apparent places → the base table's vectors → screening → the fit of the
// change (every frame's attitude re-solved) → the 5-fold hold-out by frame →
// the new table (the target: 10^5 rows in under 2 s on one core, cost linear
// in the rows: the Complexity line fits O(N)).
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <unistd.h>

#include "starcal/flight/runtime.hpp"
#include "starcal/ground/recal/recal_table.hpp"
#include "starcal/ground/recal/recalibrate.hpp"

namespace {

namespace g = starcal::ground;
constexpr std::size_t kCap = starcal::common::kMaxMeshDim;

/// The stars of a 1024 × 1024, f = 3000 px tracker after a +250 ppm change of
/// focal length, at random attitudes, 0.05 px of centroid noise.
std::filesystem::path observations(int rows) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("starcal-bench-recal-" + std::to_string(::getpid()) + "-" + std::to_string(rows) + ".csv");
  const auto base = g::nominal_table(1024, 1024, 3000.0, 511.5, 511.5);
  auto t = std::make_unique<starcal::flight::CoefficientTable<double, kCap, kCap>>();
  starcal::flight::decode_table(base.data(), base.size(), *t);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1023.0), u01(0.0, 1.0);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::ofstream out(path);
  out << "frame,x_px,y_px,ra_deg,dec_deg\n";
  const g::OpticsDelta truth{0.75, 0.0, 0.0, 0.0};
  for (int r = 0; r < rows; ++r) {
    static Eigen::Matrix3d c;
    if (r % 50 == 0) c = Eigen::Quaterniond(Eigen::Vector4d(n01(rng), n01(rng), n01(rng), n01(rng)).normalized()).toRotationMatrix();
    const double x = u(rng), y = u(rng);
    const g::BaseStar b{x, y, t->f, t->x0, t->y0, x * t->inv_scale - t->centre_xs, y * t->inv_scale - t->centre_ys};
    Eigen::Vector3d d = c.transpose() * g::recalibrated_vector(b, truth);
    if (u01(rng) < 0.01) d = Eigen::AngleAxisd(0.005, d.unitOrthogonal()) * d;  // misidentified
    const double ra = std::atan2(d.y(), d.x()) * 180.0 / M_PI;
    char buf[160];
    std::snprintf(buf, sizeof buf, "%d,%.5f,%.5f,%.12f,%.12f\n", r / 50, x + 0.05 * n01(rng), y + 0.05 * n01(rng),
                  ra < 0 ? ra + 360.0 : ra, std::asin(d.z()) * 180.0 / M_PI);
    out << buf;
  }
  return path;
}

void BM_Recalibrate(benchmark::State& state) {
  const int rows = static_cast<int>(state.range(0));
  const auto path = observations(rows);
  g::RecalibrateOptions o;
  o.observations = {path};
  o.focal_px = 3000.0;
  o.detector_width = o.detector_height = 1024;
  for (auto _ : state) {
    const g::RecalibrationResult r = g::recalibrate(o);
    benchmark::DoNotOptimize(r.new_table.data());
  }
  std::filesystem::remove(path);
  state.SetComplexityN(rows);
  state.counters["rows"] = rows;
}
BENCHMARK(BM_Recalibrate)->Arg(25000)->Arg(50000)->Arg(100000)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oN);

}  // namespace
