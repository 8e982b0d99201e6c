// The BP neural-network baseline on its own: Jacobian, fitting a known smooth
// field, early stopping, determinism, raw evaluation.
#include "starcal/ground/models/neural_net.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace sg = starcal::ground;

namespace {

// A smooth, non-symmetric 2-D field over a 1024-px detector, a few px in size.
Eigen::Vector2d field(double x, double y) {
  const double u = (x - 512.0) / 512.0, v = (y - 512.0) / 512.0;
  return {2.0 * u * u * u - 0.8 * u * v + 0.6 * std::sin(2.0 * v) + 0.3 * std::exp(-((u - 0.4) * (u - 0.4) + v * v) * 6),
          -1.5 * v * v * v + 0.5 * u * u * v + 0.4 * std::cos(2.5 * u) - 0.2};
}

void grid(int n, std::vector<Eigen::Vector2d>& in, std::vector<Eigen::Vector2d>& out, double noise = 0.0,
          unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = 40.0 + 944.0 * i / (n - 1), y = 40.0 + 944.0 * j / (n - 1);
      in.emplace_back(x, y);
      out.push_back(field(x, y) + noise * Eigen::Vector2d(g(rng), g(rng)));
    }
}

}  // namespace

TEST(NeuralNet, JacobianMatchesNumericalDifferentiation) {
  for (const std::vector<int>& hidden : {std::vector<int>{7}, std::vector<int>{5, 4}}) {
    sg::NeuralNet net(hidden);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (double& p : net.params()) p = u(rng);
    for (double xn : {-0.9, 0.1, 0.7})
      for (double yn : {-0.4, 0.8}) {
        const auto J = net.jacobian_scaled(xn, yn);
        ASSERT_EQ(J.cols(), net.num_params());
        for (int k = 0; k < net.num_params(); ++k) {
          const double h = 1e-6, p0 = net.params()[static_cast<std::size_t>(k)];
          net.params()[static_cast<std::size_t>(k)] = p0 + h;
          const Eigen::Vector2d fp = net.forward_scaled(xn, yn);
          net.params()[static_cast<std::size_t>(k)] = p0 - h;
          const Eigen::Vector2d fm = net.forward_scaled(xn, yn);
          net.params()[static_cast<std::size_t>(k)] = p0;
          const Eigen::Vector2d num = (fp - fm) / (2 * h);
          EXPECT_NEAR(J(0, k), num(0), 1e-7) << "param " << k;
          EXPECT_NEAR(J(1, k), num(1), 1e-7) << "param " << k;
        }
      }
  }
}

TEST(NeuralNet, FitsAKnownSmoothField) {
  std::vector<Eigen::Vector2d> in, out;
  grid(12, in, out);
  sg::NeuralNetOptions opt;
  opt.hidden = {12};
  opt.restarts = 3;
  sg::NeuralNetTrainingInfo info;
  const auto net = sg::NeuralNet::train(in, out, opt, &info);
  EXPECT_EQ(info.holdout_indices.size(), static_cast<std::size_t>(std::lround(0.15 * 144)));
  // Off-grid points: the interpolation error of the smooth field stays small
  // compared with its ~3 px range.
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(60.0, 964.0);
  double worst = 0.0, sum2 = 0.0;
  for (int i = 0; i < 500; ++i) {
    const double x = u(rng), y = u(rng);
    const Eigen::Vector2d e = net.correction(x, y) - field(x, y);
    worst = std::max(worst, e.cwiseAbs().maxCoeff());
    sum2 += e.squaredNorm();
  }
  EXPECT_LT(std::sqrt(sum2 / 1000.0), 0.01) << net.describe();
  EXPECT_LT(worst, 0.06);
}

TEST(NeuralNet, EarlyStoppingStopsAndRestoresTheBestWeights) {
  // Noisy targets and a net with more weights than the data supports: the
  // held-out error turns up, training stops max_fail epochs later, and the
  // weights of the best held-out epoch are the ones returned.
  std::vector<Eigen::Vector2d> in, out;
  grid(7, in, out, 0.3, 5);
  sg::NeuralNetOptions opt;
  opt.hidden = {10, 8};
  opt.restarts = 1;
  opt.holdout_fraction = 0.2;
  sg::NeuralNetTrainingInfo info;
  const auto net = sg::NeuralNet::train(in, out, opt, &info);
  EXPECT_TRUE(info.early_stopped);
  EXPECT_LT(info.epochs, opt.max_epochs);
  EXPECT_EQ(info.epochs, info.best_epoch + opt.max_fail);
  ASSERT_EQ(info.holdout_curve.size(), static_cast<std::size_t>(info.epochs + 1));
  const double best = *std::min_element(info.holdout_curve.begin(), info.holdout_curve.end());
  EXPECT_DOUBLE_EQ(info.holdout_curve[static_cast<std::size_t>(info.best_epoch)], best);
  EXPECT_DOUBLE_EQ(info.holdout_mse, best);
  // Recompute the held-out MSE of the returned net (scaled units).
  double s = 0.0;
  for (int idx : info.holdout_indices) {
    const auto u = static_cast<std::size_t>(idx);
    const Eigen::Vector2d d = net.correction(in[u].x(), in[u].y()) - out[u];
    s += d.cwiseProduct(Eigen::Vector2d(net.out_gain()[0], net.out_gain()[1])).squaredNorm();
  }
  EXPECT_NEAR(s / (2.0 * info.holdout_indices.size()), best, 1e-9 * (1.0 + best));
}

TEST(NeuralNet, DeterministicForASeedAndRawEvaluationAgrees) {
  std::vector<Eigen::Vector2d> in, out;
  grid(8, in, out, 0.01, 2);
  sg::NeuralNetOptions opt;
  opt.hidden = {6, 5};
  opt.restarts = 2;
  const auto a = sg::NeuralNet::train(in, out, opt);
  const auto b = sg::NeuralNet::train(in, out, opt);
  EXPECT_EQ(a.params(), b.params());
  opt.seed += 1;
  const auto c = sg::NeuralNet::train(in, out, opt);
  EXPECT_NE(a.params(), c.params());
  for (double x : {0.0, 300.5, 1023.0}) {
    double o[2];
    sg::neural_net_eval_raw(a.params().data(), 6, 5, a.in_offset(), a.in_gain(), a.out_offset(), a.out_gain(), x,
                            x * 0.7, o);
    const auto e = a.correction(x, x * 0.7);
    EXPECT_EQ(o[0], e.x());
    EXPECT_EQ(o[1], e.y());
  }
}

TEST(NeuralNet, RejectsBadShapesAndData) {
  std::vector<Eigen::Vector2d> in, out;
  grid(6, in, out);
  sg::NeuralNetOptions opt;
  opt.hidden = {};
  EXPECT_THROW(sg::NeuralNet::train(in, out, opt), std::invalid_argument);
  opt.hidden = {4, 4, 4};
  EXPECT_THROW(sg::NeuralNet::train(in, out, opt), std::invalid_argument);
  opt.hidden = {4};
  out[3].x() = std::nan("");
  EXPECT_THROW(sg::NeuralNet::train(in, out, opt), std::invalid_argument);
  out.pop_back();
  EXPECT_THROW(sg::NeuralNet::train(in, out, opt), std::invalid_argument);
}

// ---------------------------------------------------------------------------
// In the fitted pipeline: the paper preset's validation set ranks the models
// as the paper's Table 1 does: radial > polynomial > neural net ≳ zone division.
// ---------------------------------------------------------------------------
#include "starcal/ground/fit/calibration_fit.hpp"
#include "starcal/ground/sim/simulator.hpp"

TEST(NeuralNetPipeline, RanksAsTable1OnThePaperPresetValidationSet) {
  const sg::SimulatedCampaign sim = sg::simulate(sg::preset_sensor("paper"), sg::preset_config("paper"));
  std::vector<std::size_t> lines(sim.campaign.size()), vlines(sim.validation.size());
  for (std::size_t i = 0; i < lines.size(); ++i) lines[i] = i + 3;
  for (std::size_t i = 0; i < vlines.size(); ++i) vlines[i] = i + 3;
  const sg::Campaign c = sg::build_campaign(sim.campaign, lines, "paper");
  const auto val = sg::group_points(sim.validation, vlines);
  const sg::CalibrationFit fit = sg::fit_calibration(c, &val);
  const auto* radial = fit.method("radial");
  const auto* poly = fit.method("polynomial");
  const auto* zone = fit.method("zone");
  const auto* nn = fit.method("neural_net");
  ASSERT_TRUE(radial && poly && zone && nn);
  const auto& r = radial->validation;
  const auto& p = poly->validation;
  const auto& z = zone->validation;
  const auto& n = nn->validation;
  EXPECT_GT(r.x_3sigma_arcsec, p.x_3sigma_arcsec);
  EXPECT_GT(r.y_3sigma_arcsec, p.y_3sigma_arcsec);
  EXPECT_GT(p.x_3sigma_arcsec, n.x_3sigma_arcsec);
  EXPECT_GT(p.y_3sigma_arcsec, n.y_3sigma_arcsec);
  // "≳": the net comes close to zone division but does not beat it overall.
  EXPECT_GE(n.x_3sigma_arcsec + n.y_3sigma_arcsec, 0.97 * (z.x_3sigma_arcsec + z.y_3sigma_arcsec));
  EXPECT_LT(n.x_3sigma_arcsec + n.y_3sigma_arcsec, 1.25 * (z.x_3sigma_arcsec + z.y_3sigma_arcsec));
  // The net's training figure is not zero (it smooths, unlike the zone term).
  EXPECT_GT(nn->train.x_3sigma_arcsec, 1.0);
  // The fitted model is the registered net, with a per-star evaluation.
  const auto* model = dynamic_cast<const sg::NeuralNetDistortion*>(fit.fitted("neural_net"));
  ASSERT_NE(model, nullptr);
  double o[2];
  model->net().correction_raw(512.0, 300.0, o);
  const Eigen::Vector2d e = model->correction(512.0, 300.0);
  EXPECT_EQ(o[0], e.x());
  EXPECT_EQ(o[1], e.y());
}
