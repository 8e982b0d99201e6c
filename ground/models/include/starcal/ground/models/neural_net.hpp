// The BP neural-network baseline of the seed's Table 1 (its reference [7]):
// a small multilayer perceptron that maps a centroid (x, y) to its correction
// Δ = ideal − actual (SPEC eq. 5), fitted on the ground to the residual field of
// the calibration nodes.
//
// Architecture (MATLAB `fitnet` style): 2 inputs → one or two tanh hidden
// layers → 2 linear outputs. Inputs and targets are scaled affinely to
// [-1, 1] over the training data (MATLAB's `mapminmax`); the network works in
// those units and `correction()` undoes the scaling.
//
// Training (MATLAB `trainlm` style): Levenberg–Marquardt on the sum of squared
// errors, Eigen's unsupported LevenbergMarquardt stepped one iteration ("epoch")
// at a time with an analytic Jacobian computed by back-propagation;
// Nguyen–Widrow initialisation from a seeded generator (deterministic);
// early stopping on held-out nodes (default 15 %: training stops when the
// held-out error has not improved for `max_fail` epochs, and the weights of
// the best held-out epoch are restored); several restarts, the one with the
// lowest held-out error wins.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

#include "starcal/ground/core/distortion_model.hpp"

namespace starcal::ground {

struct NeuralNetOptions {
  std::vector<int> hidden{10};   ///< neurons per hidden layer; 1 or 2 layers, each 1..kNeuralNetMaxHidden
  double holdout_fraction = 0.15;  ///< share of the samples held out for early stopping (0: none)
  int max_epochs = 1000;         ///< trainlm's default
  int max_fail = 6;              ///< trainlm's default: epochs without held-out improvement before stopping
  int restarts = 3;              ///< independent initialisations; the best on the held-out samples wins
  std::uint64_t seed = 20170610; ///< initialisation and hold-out split
};

/// What training did (for the report and the tests).
struct NeuralNetTrainingInfo {
  int restarts = 0;
  int best_restart = -1;
  int epochs = 0;              ///< epochs run by the winning restart
  int best_epoch = 0;          ///< epoch whose weights were restored (0 = initial weights)
  bool early_stopped = false;  ///< the winning restart stopped on the held-out criterion
  double train_mse = 0.0;      ///< mean squared error in scaled target units, at the restored weights
  double holdout_mse = 0.0;
  std::vector<double> holdout_curve;  ///< held-out MSE per epoch of the winning restart (index 0 = initial)
  std::vector<int> holdout_indices;   ///< which samples were held out
};

inline constexpr int kNeuralNetMaxHidden = 64;

/// Allocation-free evaluation on raw arrays (what a per-star benchmark or a
/// firmware port would use). `params` holds, layer after layer, the weight
/// matrix row-major (n_out × n_in) followed by the bias vector. `in_offset`,
/// `in_gain`: xn = (x − in_offset[k])·in_gain[k] − 1; `out_offset`,
/// `out_gain`: y = (yn + 1)/out_gain[k] + out_offset[k]. hidden2 = 0 for one
/// hidden layer. Writes the correction to out[0], out[1]. No allocation, no
/// exceptions; hidden sizes must be in 1..kNeuralNetMaxHidden.
void neural_net_eval_raw(const double* params, int hidden1, int hidden2, const double in_offset[2],
                         const double in_gain[2], const double out_offset[2], const double out_gain[2],
                         double x, double y, double out[2]) noexcept;

class NeuralNet {
 public:
  NeuralNet() = default;
  /// An untrained net of the given shape (weights zero, identity scaling).
  explicit NeuralNet(std::vector<int> hidden);

  /// Fits the net to samples (inputs[i] → targets[i]). Throws
  /// std::invalid_argument for a bad shape, too few samples, or non-finite data.
  static NeuralNet train(const std::vector<Eigen::Vector2d>& inputs, const std::vector<Eigen::Vector2d>& targets,
                         const NeuralNetOptions& options = {}, NeuralNetTrainingInfo* info = nullptr);

  /// The correction at centroid (x, y), in target units (pixels).
  Eigen::Vector2d correction(double x, double y) const;
  /// Same, without touching the heap (forwards to neural_net_eval_raw).
  void correction_raw(double x, double y, double out[2]) const noexcept;

  const std::vector<int>& hidden() const { return hidden_; }
  int num_params() const { return static_cast<int>(params_.size()); }
  const std::vector<double>& params() const { return params_; }
  std::vector<double>& params() { return params_; }
  const double* in_offset() const { return in_offset_; }
  const double* in_gain() const { return in_gain_; }
  const double* out_offset() const { return out_offset_; }
  const double* out_gain() const { return out_gain_; }
  void set_scaling(const double in_offset[2], const double in_gain[2], const double out_offset[2],
                   const double out_gain[2]);

  /// Net output in scaled units for scaled input (xn, yn).
  Eigen::Vector2d forward_scaled(double xn, double yn) const;
  /// Jacobian (2 × num_params) of the scaled output with respect to the
  /// parameters at scaled input (xn, yn), by back-propagation.
  Eigen::Matrix<double, 2, Eigen::Dynamic> jacobian_scaled(double xn, double yn) const;

  /// Multiply-adds and tanh calls per evaluation (for the cost comparison).
  int multiply_adds() const;
  int tanh_calls() const;
  std::string describe() const;  ///< e.g. "2-10-2 tanh MLP, 52 weights"

  static int param_count(const std::vector<int>& hidden);

 private:
  std::vector<int> hidden_;
  std::vector<double> params_;
  double in_offset_[2] = {0.0, 0.0};
  double in_gain_[2] = {1.0, 1.0};
  double out_offset_[2] = {0.0, 0.0};
  double out_gain_[2] = {1.0, 1.0};
};

}  // namespace starcal::ground

// ---------------------------------------------------------------------------
// The net as one of the fitter's models (distortion_model.hpp): fitted to the
// residual field Δ of SPEC eq. 5 at the present nodes; inputs are the
// measured centroids, targets Δ, both scaled to [-1, 1] by the net.
// Registered with register_model_fitter() by neural_net.cpp, so every
// fit_calibration() reports it under methods.neural_net.
// ---------------------------------------------------------------------------

namespace starcal::ground {

class NeuralNetDistortion final : public DistortionModel {
 public:
  explicit NeuralNetDistortion(NeuralNet net, NeuralNetTrainingInfo info = {})
      : net_(std::move(net)), info_(std::move(info)) {}
  std::string_view name() const override { return "neural_net"; }
  Eigen::Vector2d correction(double x, double y) const override { return net_.correction(x, y); }
  const NeuralNet& net() const { return net_; }
  const NeuralNetTrainingInfo& training() const { return info_; }

 private:
  NeuralNet net_;
  NeuralNetTrainingInfo info_;
};

/// The default options of the Table 1 baseline (one hidden layer of 10 tanh
/// neurons, trainlm-style LM, 15 % held out, 3 restarts).
NeuralNetOptions default_table1_neural_net_options();

class NeuralNetFitter final : public ModelFitter {
 public:
  explicit NeuralNetFitter(NeuralNetOptions options = default_table1_neural_net_options())
      : options_(std::move(options)) {}
  std::string_view name() const override { return "neural_net"; }
  std::string_view description() const override;
  std::unique_ptr<DistortionModel> fit(const ResidualField& field) const override;
  const NeuralNetOptions& options() const { return options_; }

 private:
  NeuralNetOptions options_;
};

/// True once the NeuralNetFitter is registered (it registers itself during
/// static initialisation of neural_net.cpp). Calling this from code that is
/// always linked (the sky pipeline does) also makes sure the linker keeps
/// that object file out of the static library, so `fit` lists the net.
bool neural_net_model_registered();

/// Fits the net to the present nodes of a residual field.
NeuralNetDistortion fit_neural_net(const ResidualField& field, const NeuralNetOptions& options);

}  // namespace starcal::ground
