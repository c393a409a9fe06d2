// Local sensitivities and Gauss-Newton (linearised) uncertainty of calibrated parameters: a finite-difference
// Jacobian of the metrics y(p) at the optimum, normalised sensitivities, the parameter covariance from the
// metrics' noise, and plain-English identifiability warnings for the report. Pure math: the model is a
// callback, the noise comes from replicate runs (replicate_noise).
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <string>
#include <vector>

namespace calib {

using VectorFn = std::function<std::vector<double>(const std::vector<double>&)>;
// Evaluates the model at every point (may run them in parallel); returns one output vector per point, in
// order.
using BatchFn = std::function<std::vector<std::vector<double>>(const std::vector<std::vector<double>>&)>;

// Runs a VectorFn point by point as a BatchFn.
BatchFn sequential_batch(VectorFn f);

struct Jacobian {
  Eigen::MatrixXd J;                        // J(i,j) = dy_i/dp_j, m outputs x n parameters
  std::vector<bool> one_sided;              // per parameter: x_j +- h_j left [lo_j, hi_j]
  std::vector<std::vector<double>> points;  // the points evaluated, in the order passed to the batch
};

// Central differences (y(x + h_j e_j) - y(x - h_j e_j)) / (2 h_j) with absolute steps h_j > 0. Where a
// central point would leave [lo_j, hi_j], a one-sided difference of the same h_j inside the bounds is used
// (forward at the lower bound, backward at the upper) and one_sided[j] is set. Points, all evaluated in one
// batch call: x itself first if any difference is one-sided, then per parameter x + h_j e_j and x - h_j e_j
// (central) or the single inner point (one-sided). Throws std::invalid_argument on bad sizes, h_j <= 0,
// x outside the bounds, a range narrower than h_j on both sides, or non-finite / ragged outputs.
Jacobian central_jacobian(const BatchFn& f, const std::vector<double>& x, const std::vector<double>& h,
                          const std::vector<double>& lo, const std::vector<double>& hi);

// Normalised local sensitivities S(i,j) = J(i,j) p_j / y_i: the % change of y_i per % change of p_j.
// NaN where y_i == 0.
Eigen::MatrixXd normalised_sensitivities(const Eigen::MatrixXd& J, const std::vector<double>& p,
                                         const std::vector<double>& y);

struct Uncertainty {
  Eigen::MatrixXd covariance;         // (Jw^T Jw)^-1, Jw(i,j) = J(i,j)/sigma_i (sigma: absolute noise of y_i)
  Eigen::MatrixXd covariance_scaled;  // times chi2/(m-n) when m > n (reduced chi-square), else = covariance
  std::vector<double> std_error;      // sqrt(diag(covariance))
  Eigen::MatrixXd correlation;        // covariance(i,j)/(se_i se_j); NaN where a se is 0
  double condition_number = 0;        // of Jw^T Jw: (s_max/s_min)^2 of Jw's singular values; inf if singular
  int rank = 0;                       // numerical rank of Jw
  bool singular = false;              // rank < n: covariance is then the Moore-Penrose pseudo-inverse
};

// Linearised covariance from an SVD of Jw (not by forming Jw^T Jw). residual = y - t (m values) gives
// chi2 = sum (residual_i/sigma_i)^2 for covariance_scaled; empty: no scaling. Throws std::invalid_argument
// on bad sizes, sigma_i <= 0 or non-finite input.
Uncertainty gauss_newton_uncertainty(const Eigen::MatrixXd& J, const std::vector<double>& sigma,
                                     const std::vector<double>& residual);

// Warnings in plain English for a report: a parameter within 1 % of the range of a bound; |correlation| > 0.9
// between two parameters ("mu and mu_r trade off: correlation -0.95"); relative standard error > 50 % (not
// checked at p = 0); rank-deficient, or condition number > 1e8. Empty when nothing is suspicious.
std::vector<std::string> identifiability_warnings(const std::vector<std::string>& names,
                                                  const std::vector<double>& p, const std::vector<double>& lo,
                                                  const std::vector<double>& hi, const Uncertainty& u);

// Sample mean and standard deviation (n-1) per column of replicate outputs (rows = replicates): the noise of
// each metric. sd is NaN for a single replicate. Throws std::invalid_argument on no rows, ragged rows or
// non-finite values.
struct Noise {
  std::vector<double> mean, sd;
  int n = 0;
};
Noise replicate_noise(const std::vector<std::vector<double>>& rows);

}  // namespace calib
