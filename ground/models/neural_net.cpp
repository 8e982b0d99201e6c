// BP neural-network baseline: MLP trained by Levenberg–Marquardt (see neural_net.hpp).
#include "starcal/ground/models/neural_net.hpp"
#include "starcal/ground/core/residual_field.hpp"

#include <unsupported/Eigen/LevenbergMarquardt>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <sstream>
#include <stdexcept>

namespace starcal::ground {
namespace {

// Layer sizes [2, h1, (h2), 2].
std::vector<int> layer_sizes(const std::vector<int>& hidden) {
  std::vector<int> s{2};
  s.insert(s.end(), hidden.begin(), hidden.end());
  s.push_back(2);
  return s;
}

void check_shape(const std::vector<int>& hidden) {
  if (hidden.empty() || hidden.size() > 2)
    throw std::invalid_argument("neural net: one or two hidden layers are supported, got " +
                                std::to_string(hidden.size()));
  for (int h : hidden)
    if (h < 1 || h > kNeuralNetMaxHidden)
      throw std::invalid_argument("neural net: hidden layer size " + std::to_string(h) + " outside 1.." +
                                  std::to_string(kNeuralNetMaxHidden));
}

// Activations of every layer for one sample, in fixed buffers (no heap):
// a[0] = input (2), a[l] = tanh(W_l a[l-1] + b_l) for hidden l, last linear.
struct Acts {
  double a[4][kNeuralNetMaxHidden];
};

void forward_all(const std::vector<int>& sizes, const double* p, double xn, double yn, Acts& A) {
  const std::size_t L = sizes.size() - 1;
  A.a[0][0] = xn;
  A.a[0][1] = yn;
  const double* w = p;
  for (std::size_t l = 1; l <= L; ++l) {
    const int nin = sizes[l - 1], nout = sizes[l];
    const double* b = w + nout * nin;
    const double* in = A.a[l - 1];
    double* out = A.a[l];
    for (int r = 0; r < nout; ++r) {
      double z = b[r];
      const double* wr = w + r * nin;
      for (int c = 0; c < nin; ++c) z += wr[c] * in[c];
      out[r] = l < L ? std::tanh(z) : z;
    }
    w = b + nout;
  }
}

// Writes d(out_k)/d(params) into rows of J (2 × P) for one sample.
template <typename Rows>
void backprop(const std::vector<int>& sizes, const double* p, const Acts& A, Rows&& J) {
  const std::size_t L = sizes.size() - 1;
  std::size_t woff[4] = {0, 0, 0, 0};
  std::size_t off = 0;
  for (std::size_t l = 1; l <= L; ++l) {
    woff[l] = off;
    off += static_cast<std::size_t>(sizes[l] * sizes[l - 1] + sizes[l]);
  }
  double delta[kNeuralNetMaxHidden];
  double back[kNeuralNetMaxHidden];
  for (int k = 0; k < 2; ++k) {
    // delta = d out_k / d z_l for the current layer l (z = pre-activation).
    delta[0] = k == 0 ? 1.0 : 0.0;  // output layer is linear
    delta[1] = k == 1 ? 1.0 : 0.0;
    for (std::size_t l = L; l >= 1; --l) {
      const int nin = sizes[l - 1], nout = sizes[l];
      const std::size_t o = woff[l];
      for (int r = 0; r < nout; ++r) {
        for (int c = 0; c < nin; ++c)
          J(k, static_cast<Eigen::Index>(o + static_cast<std::size_t>(r * nin + c))) = delta[r] * A.a[l - 1][c];
        J(k, static_cast<Eigen::Index>(o + static_cast<std::size_t>(nout * nin + r))) = delta[r];
      }
      if (l == 1) break;
      const double* W = p + o;
      for (int c = 0; c < nin; ++c) {
        double s = 0.0;
        for (int r = 0; r < nout; ++r) s += W[r * nin + c] * delta[r];
        back[c] = s * (1.0 - A.a[l - 1][c] * A.a[l - 1][c]);
      }
      for (int c = 0; c < nin; ++c) delta[c] = back[c];
    }
  }
}

// LM functor: residuals (net(x_i) − t_i) over the training samples, in scaled units.
struct NetFunctor : Eigen::DenseFunctor<double> {
  const std::vector<int>* sizes;
  const std::vector<Eigen::Vector2d>* xs;  // scaled inputs
  const std::vector<Eigen::Vector2d>* ts;  // scaled targets
  const std::vector<int>* rows;            // sample indices used for training

  NetFunctor(const std::vector<int>& s, const std::vector<Eigen::Vector2d>& x, const std::vector<Eigen::Vector2d>& t,
             const std::vector<int>& r, int nparams)
      : Eigen::DenseFunctor<double>(nparams, std::max(nparams, static_cast<int>(2 * r.size()))),
        sizes(&s), xs(&x), ts(&t), rows(&r) {}
  // MINPACK's LM needs at least as many residuals as parameters; trainlm does
  // not (it solves (JᵀJ + μI) δ = −Jᵀe). When the net has more weights than
  // residuals, the vector is padded with zero residuals (zero Jacobian rows):
  // the objective is unchanged and the damping handles the rank deficiency.

  int operator()(const InputType& p, ValueType& f) const {
    Acts acts;
    f.setZero();
    const std::size_t L = sizes->size() - 1;
    for (std::size_t i = 0; i < rows->size(); ++i) {
      const auto& xi = (*xs)[static_cast<std::size_t>((*rows)[i])];
      forward_all(*sizes, p.data(), xi.x(), xi.y(), acts);
      const auto& ti = (*ts)[static_cast<std::size_t>((*rows)[i])];
      f(static_cast<Eigen::Index>(2 * i)) = acts.a[L][0] - ti.x();
      f(static_cast<Eigen::Index>(2 * i + 1)) = acts.a[L][1] - ti.y();
    }
    return 0;
  }
  int df(const InputType& p, JacobianType& J) const {
    Acts acts;
    J.setZero();
    for (std::size_t i = 0; i < rows->size(); ++i) {
      const auto& xi = (*xs)[static_cast<std::size_t>((*rows)[i])];
      forward_all(*sizes, p.data(), xi.x(), xi.y(), acts);
      backprop(*sizes, p.data(), acts, J.middleRows(static_cast<Eigen::Index>(2 * i), 2));
    }
    return 0;
  }
};

double mse_on(const std::vector<int>& sizes, const Eigen::VectorXd& p, const std::vector<Eigen::Vector2d>& xs,
              const std::vector<Eigen::Vector2d>& ts, const std::vector<int>& rows) {
  if (rows.empty()) return 0.0;
  Acts acts;
  const std::size_t L = sizes.size() - 1;
  double s = 0.0;
  for (int r : rows) {
    const auto& xi = xs[static_cast<std::size_t>(r)];
    forward_all(sizes, p.data(), xi.x(), xi.y(), acts);
    s += (Eigen::Vector2d(acts.a[L][0], acts.a[L][1]) - ts[static_cast<std::size_t>(r)]).squaredNorm();
  }
  return s / (2.0 * static_cast<double>(rows.size()));
}

// Nguyen–Widrow initialisation as MATLAB's initnw: for a tanh layer of S
// neurons with R inputs in [-1, 1], random directions of norm 0.7·S^(1/R) and
// biases spread over [-beta, beta]; the linear output layer gets small
// uniform random weights.
Eigen::VectorXd nguyen_widrow(const std::vector<int>& sizes, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const std::size_t L = sizes.size() - 1;
  Eigen::VectorXd p(NeuralNet::param_count(std::vector<int>(sizes.begin() + 1, sizes.end() - 1)));
  Eigen::Index off = 0;
  for (std::size_t l = 1; l <= L; ++l) {
    const int nin = sizes[l - 1], nout = sizes[l];
    if (l < L) {
      const double beta = 0.7 * std::pow(static_cast<double>(nout), 1.0 / nin);
      Eigen::MatrixXd W(nout, nin);
      for (int r = 0; r < nout; ++r) {
        for (int c = 0; c < nin; ++c) W(r, c) = u(rng);
        double n = W.row(r).norm();
        if (n < 1e-12) { W.row(r).setZero(); W(r, 0) = 1.0; n = 1.0; }
        W.row(r) *= beta / n;
      }
      for (int r = 0; r < nout; ++r)
        for (int c = 0; c < nin; ++c) p(off++) = W(r, c);
      for (int r = 0; r < nout; ++r) {
        const double lin = nout == 1 ? 0.0 : -1.0 + 2.0 * r / (nout - 1);
        p(off++) = beta * lin * (W(r, 0) >= 0 ? 1.0 : -1.0);
      }
    } else {
      for (int i = 0; i < nout * nin + nout; ++i) p(off++) = 0.5 * u(rng);
    }
  }
  return p;
}

/// Refuses samples the training cannot use and options out of range.
void check_training_inputs(const std::vector<Eigen::Vector2d>& inputs, const std::vector<Eigen::Vector2d>& targets,
                           const NeuralNetOptions& opt) {
  if (inputs.size() != targets.size())
    throw std::invalid_argument("neural net: " + std::to_string(inputs.size()) + " inputs but " +
                                std::to_string(targets.size()) + " targets");
  if (!(opt.holdout_fraction >= 0.0 && opt.holdout_fraction < 0.5))
    throw std::invalid_argument("neural net: holdout fraction must be in [0, 0.5)");
  if (opt.restarts < 1 || opt.max_epochs < 1 || opt.max_fail < 1)
    throw std::invalid_argument("neural net: restarts, max_epochs and max_fail must be positive");
  for (std::size_t i = 0; i < inputs.size(); ++i)
    if (!inputs[i].allFinite() || !targets[i].allFinite())
      throw std::invalid_argument("neural net: non-finite sample " + std::to_string(i));
}

/// mapminmax scaling over all samples: per coordinate, scaled = (v − off)·gain − 1.
struct MinMaxScaling {
  double in_off[2], in_gain[2], out_off[2], out_gain[2];
};

MinMaxScaling minmax_scaling(const std::vector<Eigen::Vector2d>& inputs, const std::vector<Eigen::Vector2d>& targets) {
  MinMaxScaling sc{};
  const int n = static_cast<int>(inputs.size());
  for (int k = 0; k < 2; ++k) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo, tlo = lo, thi = -lo;
    for (int i = 0; i < n; ++i) {
      lo = std::min(lo, inputs[static_cast<std::size_t>(i)](k));
      hi = std::max(hi, inputs[static_cast<std::size_t>(i)](k));
      tlo = std::min(tlo, targets[static_cast<std::size_t>(i)](k));
      thi = std::max(thi, targets[static_cast<std::size_t>(i)](k));
    }
    sc.in_off[k] = lo;
    sc.in_gain[k] = hi > lo ? 2.0 / (hi - lo) : 1.0;
    sc.out_off[k] = tlo;
    sc.out_gain[k] = thi > tlo ? 2.0 / (thi - tlo) : 1.0;
  }
  return sc;
}

void scale_samples(const MinMaxScaling& sc, const std::vector<Eigen::Vector2d>& inputs,
                   const std::vector<Eigen::Vector2d>& targets, std::vector<Eigen::Vector2d>& xs,
                   std::vector<Eigen::Vector2d>& ts) {
  const int n = static_cast<int>(inputs.size());
  for (int i = 0; i < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    for (int k = 0; k < 2; ++k) {
      xs[u](k) = (inputs[u](k) - sc.in_off[k]) * sc.in_gain[k] - 1.0;
      ts[u](k) = (targets[u](k) - sc.out_off[k]) * sc.out_gain[k] - 1.0;
    }
  }
}

/// The scaled samples and their split, as every restart trains on them.
struct TrainingSet {
  const std::vector<int>& sizes;
  const std::vector<Eigen::Vector2d>& xs;  ///< scaled inputs
  const std::vector<Eigen::Vector2d>& ts;  ///< scaled targets
  const std::vector<int>& train_rows;
  const std::vector<int>& hold;            ///< hold-out rows (early stopping)
  int params = 0;
};

/// One restart (trainlm-like): Levenberg-Marquardt from a Nguyen-Widrow
/// start, one step per epoch, stopped early after max_fail epochs without a
/// better hold-out MSE. Returns the restart's best weights; ri gets its
/// curve, epochs and MSEs.
Eigen::VectorXd train_restart(const TrainingSet& set, const NeuralNetOptions& opt, std::mt19937_64& rng,
                              NeuralNetTrainingInfo& ri) {
  const bool have_hold = !set.hold.empty();
  const auto score_of = [&](const Eigen::VectorXd& w) {
    return have_hold ? mse_on(set.sizes, w, set.xs, set.ts, set.hold) : mse_on(set.sizes, w, set.xs, set.ts, set.train_rows);
  };
  Eigen::VectorXd p = nguyen_widrow(set.sizes, rng);
  NetFunctor functor(set.sizes, set.xs, set.ts, set.train_rows, set.params);
  Eigen::LevenbergMarquardt<NetFunctor> lm(functor);
  lm.setMaxfev(50 * opt.max_epochs);
  lm.setFtol(1e-12);
  lm.setXtol(1e-12);
  lm.setGtol(1e-12);

  ri.holdout_curve.push_back(score_of(p));
  Eigen::VectorXd rbest = p;
  double rbest_score = ri.holdout_curve.back();
  int fails = 0;
  auto status = lm.minimizeInit(p);
  if (status == Eigen::LevenbergMarquardtSpace::ImproperInputParameters)
    throw std::runtime_error("neural net: Levenberg-Marquardt rejected its input");
  for (int epoch = 1; epoch <= opt.max_epochs; ++epoch) {
    status = lm.minimizeOneStep(p);
    ri.epochs = epoch;
    const double score = score_of(p);
    ri.holdout_curve.push_back(score);
    if (std::isfinite(score) && score < rbest_score) {
      rbest_score = score;
      rbest = p;
      ri.best_epoch = epoch;
      fails = 0;
    } else if (have_hold && ++fails >= opt.max_fail) {
      ri.early_stopped = true;
      break;
    }
    if (status != Eigen::LevenbergMarquardtSpace::Running) break;
  }
  ri.holdout_mse = rbest_score;
  ri.train_mse = mse_on(set.sizes, rbest, set.xs, set.ts, set.train_rows);
  return rbest;
}

}  // namespace

int NeuralNet::param_count(const std::vector<int>& hidden) {
  const auto s = layer_sizes(hidden);
  int n = 0;
  for (std::size_t l = 1; l < s.size(); ++l) n += s[l] * s[l - 1] + s[l];
  return n;
}

NeuralNet::NeuralNet(std::vector<int> hidden) : hidden_(std::move(hidden)) {
  check_shape(hidden_);
  params_.assign(static_cast<std::size_t>(param_count(hidden_)), 0.0);
}

void NeuralNet::set_scaling(const double in_offset[2], const double in_gain[2], const double out_offset[2],
                            const double out_gain[2]) {
  for (int k = 0; k < 2; ++k) {
    in_offset_[k] = in_offset[k];
    in_gain_[k] = in_gain[k];
    out_offset_[k] = out_offset[k];
    out_gain_[k] = out_gain[k];
  }
}

Eigen::Vector2d NeuralNet::forward_scaled(double xn, double yn) const {
  Acts acts;
  const auto sizes = layer_sizes(hidden_);
  forward_all(sizes, params_.data(), xn, yn, acts);
  const std::size_t L = sizes.size() - 1;
  return {acts.a[L][0], acts.a[L][1]};
}

Eigen::Matrix<double, 2, Eigen::Dynamic> NeuralNet::jacobian_scaled(double xn, double yn) const {
  const auto sizes = layer_sizes(hidden_);
  Acts acts;
  forward_all(sizes, params_.data(), xn, yn, acts);
  Eigen::Matrix<double, 2, Eigen::Dynamic> J = Eigen::Matrix<double, 2, Eigen::Dynamic>::Zero(2, num_params());
  backprop(sizes, params_.data(), acts, J);
  return J;
}

void neural_net_eval_raw(const double* p, int h1, int h2, const double in_offset[2], const double in_gain[2],
                         const double out_offset[2], const double out_gain[2], double x, double y,
                         double out[2]) noexcept {
  const double xn = (x - in_offset[0]) * in_gain[0] - 1.0;
  const double yn = (y - in_offset[1]) * in_gain[1] - 1.0;
  double a1[kNeuralNetMaxHidden];
  double a2[kNeuralNetMaxHidden];
  // Layer 1: W1 (h1 × 2), b1.
  const double* W = p;
  const double* b = p + 2 * h1;
  for (int r = 0; r < h1; ++r) a1[r] = std::tanh(W[2 * r] * xn + W[2 * r + 1] * yn + b[r]);
  p = b + h1;
  const double* last = a1;
  int nlast = h1;
  if (h2 > 0) {
    W = p;
    b = p + h2 * h1;
    for (int r = 0; r < h2; ++r) {
      double z = b[r];
      const double* w = W + r * h1;
      for (int c = 0; c < h1; ++c) z += w[c] * a1[c];
      a2[r] = std::tanh(z);
    }
    p = b + h2;
    last = a2;
    nlast = h2;
  }
  W = p;
  b = p + 2 * nlast;
  for (int k = 0; k < 2; ++k) {
    double z = b[k];
    const double* w = W + k * nlast;
    for (int c = 0; c < nlast; ++c) z += w[c] * last[c];
    out[k] = (z + 1.0) / out_gain[k] + out_offset[k];
  }
}

void NeuralNet::correction_raw(double x, double y, double out[2]) const noexcept {
  neural_net_eval_raw(params_.data(), hidden_.empty() ? 0 : hidden_[0], hidden_.size() > 1 ? hidden_[1] : 0,
                      in_offset_, in_gain_, out_offset_, out_gain_, x, y, out);
}

Eigen::Vector2d NeuralNet::correction(double x, double y) const {
  if (hidden_.empty()) throw std::logic_error("neural net: evaluated before training");
  double o[2];
  correction_raw(x, y, o);
  return {o[0], o[1]};
}

int NeuralNet::multiply_adds() const {
  const auto s = layer_sizes(hidden_);
  int n = 0;
  for (std::size_t l = 1; l < s.size(); ++l) n += s[l] * s[l - 1];
  return n + 4;  // plus the input/output scaling
}

int NeuralNet::tanh_calls() const {
  int n = 0;
  for (int h : hidden_) n += h;
  return n;
}

std::string NeuralNet::describe() const {
  std::ostringstream os;
  os << "2";
  for (int h : hidden_) os << "-" << h;
  os << "-2 tanh MLP, " << num_params() << " weights";
  return os.str();
}

NeuralNet NeuralNet::train(const std::vector<Eigen::Vector2d>& inputs, const std::vector<Eigen::Vector2d>& targets,
                           const NeuralNetOptions& opt, NeuralNetTrainingInfo* info) {
  check_shape(opt.hidden);
  check_training_inputs(inputs, targets, opt);
  const int n = static_cast<int>(inputs.size());
  const int P = param_count(opt.hidden);
  const int n_hold = static_cast<int>(std::lround(opt.holdout_fraction * n));
  const int n_train = n - n_hold;
  if (2 * n_train < P / 2 || n_train < 4)
    throw std::invalid_argument("neural net: " + std::to_string(n_train) + " training samples are too few for " +
                                std::to_string(P) + " weights");

  MinMaxScaling sc = minmax_scaling(inputs, targets);
  std::vector<Eigen::Vector2d> xs(inputs.size()), ts(targets.size());
  scale_samples(sc, inputs, targets, xs, ts);

  // Hold-out split (dividerand-like), deterministic in the seed.
  std::mt19937_64 rng(opt.seed);
  std::vector<int> perm(static_cast<std::size_t>(n));
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), rng);
  std::vector<int> hold(perm.begin(), perm.begin() + n_hold), train_rows(perm.begin() + n_hold, perm.end());
  std::sort(hold.begin(), hold.end());
  std::sort(train_rows.begin(), train_rows.end());

  // Restarts from fresh random weights (the one generator, continued): the
  // restart with the best hold-out score wins.
  const auto sizes = layer_sizes(opt.hidden);
  const TrainingSet set{sizes, xs, ts, train_rows, hold, P};
  Eigen::VectorXd best_p;
  double best_score = std::numeric_limits<double>::infinity();
  NeuralNetTrainingInfo best_info;
  for (int r = 0; r < opt.restarts; ++r) {
    NeuralNetTrainingInfo ri;
    const Eigen::VectorXd rbest = train_restart(set, opt, rng, ri);
    if (ri.holdout_mse < best_score) {
      best_score = ri.holdout_mse;
      best_p = rbest;
      best_info = ri;
      best_info.best_restart = r;
    }
  }
  if (!std::isfinite(best_score)) throw std::runtime_error("neural net: training diverged in every restart");

  NeuralNet net(opt.hidden);
  std::copy(best_p.data(), best_p.data() + P, net.params_.begin());
  net.set_scaling(sc.in_off, sc.in_gain, sc.out_off, sc.out_gain);
  if (info) {
    *info = std::move(best_info);
    info->restarts = opt.restarts;
    info->holdout_indices = hold;
  }
  return net;
}

}  // namespace starcal::ground

// ---------------------------------------------------------------------------
// The net as a fitter model.
// ---------------------------------------------------------------------------

namespace starcal::ground {

NeuralNetOptions default_table1_neural_net_options() {
  NeuralNetOptions o;
  o.hidden = {10};
  o.holdout_fraction = 0.15;
  o.restarts = 3;
  return o;
}

std::string_view NeuralNetFitter::description() const {
  return "BP neural network: 2-H-2 tanh MLP on the residual field, Levenberg-Marquardt (trainlm-style), "
         "Nguyen-Widrow init, early stopping on 15% held-out nodes, best of several restarts";
}

NeuralNetDistortion fit_neural_net(const ResidualField& field, const NeuralNetOptions& options) {
  std::vector<Eigen::Vector2d> in, out;
  for (const auto& n : field.nodes) {
    if (!n.present) continue;
    in.emplace_back(n.x_px, n.y_px);
    out.emplace_back(n.dx_px, n.dy_px);
  }
  NeuralNetTrainingInfo info;
  NeuralNet net = NeuralNet::train(in, out, options, &info);
  return NeuralNetDistortion(std::move(net), std::move(info));
}

std::unique_ptr<DistortionModel> NeuralNetFitter::fit(const ResidualField& field) const {
  return std::make_unique<NeuralNetDistortion>(fit_neural_net(field, options_));
}

}  // namespace starcal::ground
