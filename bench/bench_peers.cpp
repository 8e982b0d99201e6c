// The peers, in the same binary as starcal's own rows:
//   (a) cv::undistortPoints with the 5- and 14-coefficient models fitted by our
//       ground code to the same sensor (fixture.cpp), 1024 points per call and
//       one point per call;
//   (b) the naive eqs. 7-10 (naive.hpp);
//   (c) the neural-network baseline (ground/neural_net.hpp), per star.
// Every benchmark processes the same kBatch stars per iteration; the summary
// divides by the "stars" counter. cv::undistortPoints returns normalised
// coordinates: its rows do NOT include forming and normalising the star vector
// (eq. 10), which starcal's rows do — a small advantage given to the peer.
#include <benchmark/benchmark.h>

#include <opencv2/calib3d.hpp>

#include <cmath>

#include "fixture.hpp"
#include "naive.hpp"

namespace starcal::bench {
namespace {

void set_stars(benchmark::State& state) {
  state.counters["stars"] = kBatch;
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * kBatch);
}

const OpenCvModel& cv_model(int coefficients) {
  return coefficients == 5 ? bench_data().cv5 : bench_data().cv14;
}

template <class T>
void opencv_batch(benchmark::State& state) {
  const BenchData& d = bench_data();
  const OpenCvModel& m = cv_model(static_cast<int>(state.range(0)));
  constexpr int kType = sizeof(T) == 8 ? CV_64FC2 : CV_32FC2;
  cv::Mat src(1, kBatch, kType), dst(1, kBatch, kType);
  for (int k = 0; k < kBatch; ++k) {
    src.at<cv::Vec<T, 2>>(0, k) = cv::Vec<T, 2>(static_cast<T>(d.star_x[static_cast<std::size_t>(k)]),
                                                 static_cast<T>(d.star_y[static_cast<std::size_t>(k)]));
  }
  for (auto _ : state) {
    cv::undistortPoints(src, dst, m.camera, m.dist);
    benchmark::DoNotOptimize(dst.data);
    benchmark::ClobberMemory();
  }
  set_stars(state);
}

void opencv_call(benchmark::State& state) {
  const BenchData& d = bench_data();
  const OpenCvModel& m = cv_model(static_cast<int>(state.range(0)));
  // The most favourable single-point use: a Mat header over a stack point, an
  // output Mat that is created once and reused (no allocation per call).
  cv::Point2d p;
  cv::Mat src(1, 1, CV_64FC2, &p), dst(1, 1, CV_64FC2);
  for (auto _ : state) {
    for (int k = 0; k < kBatch; ++k) {
      p = cv::Point2d(d.star_x[static_cast<std::size_t>(k)], d.star_y[static_cast<std::size_t>(k)]);
      cv::undistortPoints(src, dst, m.camera, m.dist);
      benchmark::DoNotOptimize(dst.data);
      benchmark::ClobberMemory();
    }
  }
  set_stars(state);
}

void naive_call(benchmark::State& state) {
  const BenchData& d = bench_data();
  for (auto _ : state) {
    for (int k = 0; k < kBatch; ++k) {
      NaiveVector v = naive_correct(d.model, d.star_x[static_cast<std::size_t>(k)], d.star_y[static_cast<std::size_t>(k)]);
      benchmark::DoNotOptimize(v);
    }
  }
  set_stars(state);
}

void neural_net_call(benchmark::State& state) {
  const BenchData& d = bench_data();
  const auto& nn = d.nn;
  const auto& in = d.model.intrinsics;
  for (auto _ : state) {
    for (int k = 0; k < kBatch; ++k) {
      const double x = d.star_x[static_cast<std::size_t>(k)], y = d.star_y[static_cast<std::size_t>(k)];
      double c[2];
      ground::neural_net_eval_raw(nn.params().data(), nn.hidden()[0], nn.hidden().size() > 1 ? nn.hidden()[1] : 0,
                                  nn.in_offset(), nn.in_gain(), nn.out_offset(), nn.out_gain(), x, y, c);
      // eq. 10, as starcal's rows do.
      const double lx = -(x + c[0] - in.x0_px), ly = -(y + c[1] - in.y0_px), lz = in.f_px;
      const double r = 1.0 / std::sqrt(lx * lx + ly * ly + lz * lz);
      double v[3] = {lx * r, ly * r, lz * r};
      benchmark::DoNotOptimize(v);
    }
  }
  set_stars(state);
}

}  // namespace
}  // namespace starcal::bench

using namespace starcal::bench;
BENCHMARK(opencv_batch<double>)->Name("opencv/batch/f64")->ArgName("k")->Arg(5)->Arg(14);
BENCHMARK(opencv_batch<float>)->Name("opencv/batch/f32")->ArgName("k")->Arg(5)->Arg(14);
BENCHMARK(opencv_call)->Name("opencv/call/f64")->ArgName("k")->Arg(5)->Arg(14);
BENCHMARK(naive_call)->Name("naive/call/f64");
BENCHMARK(neural_net_call)->Name("neural_net/call/f64");
