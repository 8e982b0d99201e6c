// Sliding-window trend (see sky_trend.hpp).
#include "starcal/ground/sky/sky_trend.hpp"

#include <cmath>
#include <stdexcept>

namespace starcal::ground {

std::vector<double> moving_average_trend(std::span<const double> t, std::span<const double> v, double window_s) {
  if (t.size() != v.size()) throw std::invalid_argument("trend: time and value counts differ");
  if (!(window_s >= 0.0)) throw std::invalid_argument("trend: window must be non-negative");
  const std::size_t n = v.size();
  std::vector<double> out(n, 0.0);
  // Two pointers over a prefix-free running sum (Kahan-free is fine for ~1e4 samples of arcsec size).
  std::size_t lo = 0, hi = 0;
  double sum = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    if (k > 0 && t[k] < t[k - 1]) throw std::invalid_argument("trend: times must be non-decreasing");
    while (hi < n && t[hi] <= t[k] + window_s / 2.0) sum += v[hi++];
    while (lo < hi && t[lo] < t[k] - window_s / 2.0) sum -= v[lo++];
    out[k] = sum / static_cast<double>(hi - lo);
  }
  return out;
}

double mean_of(std::span<const double> v) {
  if (v.empty()) return 0.0;
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double std_of(std::span<const double> v) {
  if (v.empty()) return 0.0;
  const double m = mean_of(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size()));
}

}  // namespace starcal::ground
