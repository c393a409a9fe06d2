#include "calibration/gp.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <nlopt.hpp>
#include <stdexcept>

#include "calibration/halton.hpp"

namespace calib {

namespace {

constexpr double kSqrt5 = 2.23606797749978969640917;
constexpr double kLog2Pi = 1.83787706640934548356066;

double matern52(const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Ref<const Eigen::VectorXd>& b,
                const std::vector<double>& length, double sigma_f) {
  double r2 = 0;
  for (Eigen::Index k = 0; k < a.size(); ++k) {
    const double d = (a(k) - b(k)) / length[static_cast<std::size_t>(k)];
    r2 += d * d;
  }
  const double r = std::sqrt(r2);
  return sigma_f * sigma_f * (1.0 + kSqrt5 * r + 5.0 * r2 / 3.0) * std::exp(-kSqrt5 * r);
}

Eigen::MatrixXd covariance(const Eigen::MatrixXd& X, const std::vector<double>& length, double sigma_f,
                           double sigma_n) {
  const Eigen::Index n = X.rows();
  Eigen::MatrixXd K(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < i; ++j) K(i, j) = K(j, i) = matern52(X.row(i), X.row(j), length, sigma_f);
    K(i, i) = sigma_f * sigma_f + sigma_n * sigma_n;
  }
  return K;
}

}  // namespace

double GaussianProcess::log_likelihood_at(const Eigen::MatrixXd& X, const Eigen::VectorXd& ys,
                                          const std::vector<double>& length, double sigma_f, double sigma_n) {
  const Eigen::LLT<Eigen::MatrixXd> llt(covariance(X, length, sigma_f, sigma_n));
  if (llt.info() != Eigen::Success) return -std::numeric_limits<double>::infinity();
  const Eigen::VectorXd one = Eigen::VectorXd::Ones(ys.size());
  const Eigen::VectorXd k1 = llt.solve(one);
  const double m = k1.dot(ys) / k1.dot(one);
  const Eigen::VectorXd r = ys - m * one;
  const double quad = r.dot(llt.solve(r));
  double logdet = 0;
  const Eigen::MatrixXd& L = llt.matrixLLT();
  for (Eigen::Index i = 0; i < L.rows(); ++i) logdet += std::log(L(i, i));
  const double v = -0.5 * quad - logdet - 0.5 * static_cast<double>(ys.size()) * kLog2Pi;
  return std::isfinite(v) ? v : -std::numeric_limits<double>::infinity();
}

GaussianProcess GaussianProcess::fit(const std::vector<std::vector<double>>& X, const std::vector<double>& y,
                                     const GpOptions& opt) {
  const std::size_t n = X.size();
  if (n < 2 || y.size() != n)
    throw std::invalid_argument("GaussianProcess::fit: needs >= 2 points and one y each");
  const std::size_t d = X[0].size();
  if (d == 0) throw std::invalid_argument("GaussianProcess::fit: points have no coordinates");
  GaussianProcess gp;
  gp.X_.resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(d));
  double mean = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (X[i].size() != d) throw std::invalid_argument("GaussianProcess::fit: points of different dimensions");
    for (std::size_t k = 0; k < d; ++k) {
      if (!std::isfinite(X[i][k]))
        throw std::invalid_argument("GaussianProcess::fit: a non-finite coordinate");
      gp.X_(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) = X[i][k];
    }
    if (!std::isfinite(y[i])) throw std::invalid_argument("GaussianProcess::fit: a non-finite response");
    mean += y[i];
  }
  mean /= static_cast<double>(n);
  double var = 0;
  for (double v : y) var += (v - mean) * (v - mean);
  var /= static_cast<double>(n - 1);
  gp.y_shift_ = mean;
  // a constant response: any scale will do (the fit then has sigma_f at its lower bound)
  gp.y_scale_ = var > 0 ? std::sqrt(var) : (std::abs(mean) > 0 ? std::abs(mean) : 1.0);
  Eigen::VectorXd ys(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) ys(static_cast<Eigen::Index>(i)) = (y[i] - gp.y_shift_) / gp.y_scale_;

  // hyperparameters, as logarithms: d length scales, sigma_f, sigma_n (standardised units)
  const double noise_floor = std::max(1e-4, opt.noise_sd / gp.y_scale_);
  std::vector<double> lo, hi;
  for (std::size_t k = 0; k < d; ++k) {
    lo.push_back(std::log(opt.min_length));
    hi.push_back(std::log(opt.max_length));
  }
  lo.push_back(std::log(1e-2));  // sigma_f
  hi.push_back(std::log(1e2));
  const bool fit_noise = opt.fit_noise;
  if (fit_noise) {
    lo.push_back(std::log(noise_floor));
    hi.push_back(std::log(std::max(2.0, 2 * noise_floor)));
  }
  const std::size_t nh = lo.size();
  const double fixed_noise = std::max(1e-4, opt.noise_sd / gp.y_scale_);
  auto unpack = [&](const double* h, std::vector<double>& len, double& sf, double& sn) {
    len.assign(h, h + d);
    for (double& l : len) l = std::exp(l);
    sf = std::exp(h[d]);
    sn = fit_noise ? std::exp(h[d + 1]) : fixed_noise;
  };
  std::function<double(const double*)> negll = [&](const double* h) {
    std::vector<double> len;
    double sf = 0, sn = 0;
    unpack(h, len, sf, sn);
    const double ll = log_likelihood_at(gp.X_, ys, len, sf, sn);
    return std::isfinite(ll) ? -ll : 1e300;
  };
  std::vector<double> best_h;
  double best = std::numeric_limits<double>::infinity();
  for (int s = 0; s < std::max(1, opt.starts); ++s) {
    std::vector<double> h(nh);
    for (std::size_t k = 0; k < nh; ++k) {
      if (s == 0) {  // length 0.3 of the range, sigma_f 1, sigma_n 0.1 (or the floor)
        const double mid = k < d ? std::log(0.3) : (k == d ? 0.0 : std::log(std::max(0.1, noise_floor)));
        h[k] = std::clamp(mid, lo[k], hi[k]);
      } else {  // then a Halton set over the bounds
        h[k] = lo[k] + halton_coordinate(s, k) * (hi[k] - lo[k]);
      }
    }
    nlopt::opt o(nlopt::LN_BOBYQA, static_cast<unsigned>(nh));
    o.set_lower_bounds(lo);
    o.set_upper_bounds(hi);
    o.set_maxeval(400);
    o.set_xtol_abs(1e-4);
    o.set_initial_step(std::vector<double>(nh, 0.5));
    o.set_min_objective(
        [](unsigned, const double* x, double*, void* f) -> double {
          return (*static_cast<std::function<double(const double*)>*>(f))(x);
        },
        &negll);
    double f = 0;
    try {
      o.optimize(h, f);
    } catch (const nlopt::roundoff_limited&) {
      f = negll(h.data());
    }
    if (f < best) {
      best = f;
      best_h = h;
    }
  }
  unpack(best_h.data(), gp.length_, gp.sigma_f_, gp.sigma_n_);
  gp.log_likelihood_ = -best;
  gp.ys_ = ys;
  gp.factorise();
  return gp;
}

void GaussianProcess::factorise() {
  llt_.compute(covariance(X_, length_, sigma_f_, sigma_n_));
  if (llt_.info() != Eigen::Success)
    throw std::runtime_error("GaussianProcess: covariance not positive definite");
  const Eigen::VectorXd one = Eigen::VectorXd::Ones(X_.rows());
  kinv1_ = llt_.solve(one);
  one_kinv1_ = kinv1_.sum();
  m_ = kinv1_.dot(ys_) / one_kinv1_;
  alpha_ = llt_.solve(ys_ - m_ * one);
}

GpPrediction GaussianProcess::predict(const std::vector<double>& x) const {
  const Eigen::Index n = X_.rows();
  if (static_cast<Eigen::Index>(x.size()) != X_.cols())
    throw std::invalid_argument("GaussianProcess::predict: wrong dimension");
  const Eigen::Map<const Eigen::VectorXd> xv(x.data(), X_.cols());
  Eigen::VectorXd k(n);
  for (Eigen::Index i = 0; i < n; ++i) k(i) = matern52(X_.row(i).transpose(), xv, length_, sigma_f_);
  GpPrediction p;
  p.mean = (m_ + k.dot(alpha_)) * y_scale_ + y_shift_;
  const Eigen::VectorXd v = llt_.solve(k);
  const double u = 1.0 - kinv1_.dot(k);  // the mean's uncertainty (ordinary Kriging)
  const double var = sigma_f_ * sigma_f_ - k.dot(v) + u * u / one_kinv1_;
  p.sd = std::sqrt(std::max(0.0, var)) * y_scale_;
  return p;
}

}  // namespace calib
