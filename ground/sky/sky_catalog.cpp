// Synthetic star catalogue (see sky_catalog.hpp).
#include "starcal/ground/sky/sky_catalog.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

namespace starcal::ground {
namespace {
constexpr double kLiebeA = 6.57;
constexpr double kLiebeB = 1.08;
constexpr double kFourPi = 4.0 * 3.14159265358979323846;
}  // namespace

double stars_brighter_than(double m) { return kLiebeA * std::exp(kLiebeB * m); }

double magnitude_for_star_count(double n) {
  if (!(n > 0.0)) throw std::invalid_argument("sky catalogue: star count must be positive");
  return std::log(n / kLiebeA) / kLiebeB;
}

double rectangular_fov_solid_angle(double wx, double wy) {
  // Solid angle of a rectangular pyramid: 4·asin(sin(a/2)·sin(b/2)).
  return 4.0 * std::asin(std::sin(wx / 2.0) * std::sin(wy / 2.0));
}

SyntheticSky synthetic_sky(double mean_stars_in_fov, double fov_sr, std::uint64_t seed) {
  if (!(mean_stars_in_fov > 0.0) || !(fov_sr > 0.0) || fov_sr >= kFourPi)
    throw std::invalid_argument("sky catalogue: mean star count and field solid angle must be positive");
  SyntheticSky sky;
  const double total = mean_stars_in_fov * kFourPi / fov_sr;
  if (total > 5e6) throw std::invalid_argument("sky catalogue: more than 5 million stars requested");
  sky.limiting_magnitude = magnitude_for_star_count(total);
  sky.expected_stars_in_fov = mean_stars_in_fov;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::poisson_distribution<long> count(total);
  const long n = count(rng);
  sky.stars.reserve(static_cast<std::size_t>(n));
  for (long i = 0; i < n; ++i) {
    // Uniform on the sphere: z uniform in [-1, 1], azimuth uniform.
    const double z = 2.0 * u01(rng) - 1.0;
    const double phi = 2.0 * 3.14159265358979323846 * u01(rng);
    const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
    CatalogStar s;
    s.direction = Eigen::Vector3d(rho * std::cos(phi), rho * std::sin(phi), z);
    // Inverse CDF of N(<m) ∝ e^(b m) truncated at m_lim: m = m_lim + ln(u)/b.
    double uu = u01(rng);
    if (uu <= 1e-300) uu = 1e-300;
    s.magnitude = sky.limiting_magnitude + std::log(uu) / kLiebeB;
    sky.stars.push_back(s);
  }
  return sky;
}

}  // namespace starcal::ground
