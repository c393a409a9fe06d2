// Gaussian-process regression (ordinary Kriging) of one response over the unit cube, for the surrogate
// calibrator (issue #12). Pure math: knows nothing of DEM.
//
// Model: y(x) = m + f(x) + e, f ~ GP(0, k), e ~ N(0, sigma_n²) independent per observation (the packing
// noise of a DEM metric is this nugget), m an unknown constant (estimated by generalised least squares,
// and its uncertainty included in the predicted variance: ordinary Kriging). Kernel: Matern 5/2 with one
// length scale per input (ARD),
//   k(x, x') = sigma_f² (1 + sqrt5 r + 5 r²/3) exp(-sqrt5 r),   r² = sum_k ((x_k - x'_k) / l_k)²,
// which is twice differentiable (DEM responses are smooth but not analytic in the parameters; the squared
// exponential over-smooths them). Hyperparameters (l_k, sigma_f, sigma_n) by maximum likelihood (the
// likelihood concentrated over m), maximised with NLopt (BOBYQA on their logarithms from several
// deterministic starts). Inputs are expected in [0, 1]^d; outputs are standardised internally.
#pragma once

#include <Eigen/Dense>
#include <vector>

namespace calib {

struct GpOptions {
  bool fit_noise = true;     // false: sigma_n fixed at noise_sd (physical units of y)
  double noise_sd = 0.0;     // the fixed noise, or (fit_noise) the lower bound of the fitted one
  double min_length = 0.03;  // bounds of the length scales in unit coordinates
  double max_length = 30.0;
  int starts = 6;  // hyperparameter starts (the first at mid values, then a Halton set)
};

struct GpPrediction {
  double mean = 0;  // of the latent response m + f(x) (the noise-free DEM metric)
  double sd = 0;    // its standard deviation (excludes the observation noise sigma_n)
};

class GaussianProcess {
 public:
  // Fits the model to points X (rows, each of size d, in [0, 1]^d) and responses y. Needs >= 2 points and
  // finite values; throws std::invalid_argument otherwise.
  static GaussianProcess fit(const std::vector<std::vector<double>>& X, const std::vector<double>& y,
                             const GpOptions& opt = {});

  GpPrediction predict(const std::vector<double>& x) const;

  double noise_sd() const { return sigma_n_ * y_scale_; }   // sigma_n, physical units of y
  double signal_sd() const { return sigma_f_ * y_scale_; }  // sigma_f, physical units of y
  double mean_constant() const { return m_ * y_scale_ + y_shift_; }
  const std::vector<double>& length_scales() const { return length_; }
  double log_likelihood() const { return log_likelihood_; }  // of the standardised data, at the optimum
  int size() const { return static_cast<int>(X_.rows()); }

  // The concentrated log marginal likelihood of standardised responses ys at the given hyperparameters
  // (exposed for tests): -0.5 (ys - m)^T K^-1 (ys - m) - sum log L_ii - n/2 log 2 pi, m by GLS.
  static double log_likelihood_at(const Eigen::MatrixXd& X, const Eigen::VectorXd& ys,
                                  const std::vector<double>& length, double sigma_f, double sigma_n);

 private:
  void factorise();
  Eigen::MatrixXd X_;
  Eigen::VectorXd ys_;  // standardised responses
  std::vector<double> length_;
  double sigma_f_ = 1, sigma_n_ = 1e-3;  // standardised units
  double y_shift_ = 0, y_scale_ = 1;
  double m_ = 0;
  double log_likelihood_ = 0;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::VectorXd alpha_;  // K^-1 (ys - m)
  Eigen::VectorXd kinv1_;  // K^-1 1
  double one_kinv1_ = 1;   // 1^T K^-1 1
};

}  // namespace calib
