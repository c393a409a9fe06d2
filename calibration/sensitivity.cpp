#include "calibration/sensitivity.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace calib {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string num(double v, int digits = 3) {
  std::ostringstream s;
  s << std::setprecision(digits) << v;
  return s.str();
}

void check_size(const char* what, std::size_t got, std::size_t want) {
  if (got != want)
    throw std::invalid_argument(std::string(what) + " has " + std::to_string(got) + " values, expected " +
                                std::to_string(want));
}

}  // namespace

BatchFn sequential_batch(VectorFn f) {
  return [f = std::move(f)](const std::vector<std::vector<double>>& points) {
    std::vector<std::vector<double>> out;
    out.reserve(points.size());
    for (const auto& x : points) out.push_back(f(x));
    return out;
  };
}

Jacobian central_jacobian(const BatchFn& f, const std::vector<double>& x, const std::vector<double>& h,
                          const std::vector<double>& lo, const std::vector<double>& hi) {
  const std::size_t n = x.size();
  if (n == 0) throw std::invalid_argument("central_jacobian: no parameters");
  check_size("central_jacobian: h", h.size(), n);
  check_size("central_jacobian: lower bounds", lo.size(), n);
  check_size("central_jacobian: upper bounds", hi.size(), n);

  // direction per parameter: 0 central, +1 forward (x, x+h), -1 backward (x-h, x)
  std::vector<int> side(n, 0);
  for (std::size_t j = 0; j < n; ++j) {
    const std::string par = "central_jacobian: parameter " + std::to_string(j);
    if (!(h[j] > 0) || !std::isfinite(h[j])) throw std::invalid_argument(par + ": step must be > 0");
    if (!(lo[j] <= x[j] && x[j] <= hi[j])) throw std::invalid_argument(par + " is outside its bounds");
    const bool up = x[j] + h[j] <= hi[j], down = x[j] - h[j] >= lo[j];
    if (!up && !down)
      throw std::invalid_argument(par + ": step " + num(h[j]) + " does not fit inside [" + num(lo[j]) + ", " +
                                  num(hi[j]) + "] on either side");
    side[j] = up && down ? 0 : (up ? 1 : -1);
  }

  Jacobian jac;
  const bool need_base = std::any_of(side.begin(), side.end(), [](int s) { return s != 0; });
  if (need_base) jac.points.push_back(x);
  // index of the upper / lower point of each difference in jac.points (the base point for one-sided ones)
  std::vector<std::size_t> plus(n), minus(n);
  auto shifted = [&](std::size_t j, double d) {
    std::vector<double> p = x;
    p[j] += d;
    jac.points.push_back(std::move(p));
    return jac.points.size() - 1;
  };
  for (std::size_t j = 0; j < n; ++j) {
    plus[j] = side[j] >= 0 ? shifted(j, h[j]) : 0;
    minus[j] = side[j] <= 0 ? shifted(j, -h[j]) : 0;
  }

  const auto y = f(jac.points);
  if (y.size() != jac.points.size())
    throw std::invalid_argument("central_jacobian: batch returned " + std::to_string(y.size()) +
                                " results for " + std::to_string(jac.points.size()) + " points");
  const std::size_t m = y[0].size();
  if (m == 0) throw std::invalid_argument("central_jacobian: model returned no outputs");
  for (std::size_t k = 0; k < y.size(); ++k) {
    if (y[k].size() != m)
      throw std::invalid_argument("central_jacobian: point " + std::to_string(k) + " gave " +
                                  std::to_string(y[k].size()) + " outputs, point 0 gave " +
                                  std::to_string(m));
    for (double v : y[k])
      if (!std::isfinite(v))
        throw std::invalid_argument("central_jacobian: non-finite output at point " + std::to_string(k));
  }

  jac.J.resize(static_cast<Eigen::Index>(m), static_cast<Eigen::Index>(n));
  jac.one_sided.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    jac.one_sided[j] = side[j] != 0;
    const double width = side[j] == 0 ? 2 * h[j] : h[j];
    for (std::size_t i = 0; i < m; ++i)
      jac.J(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
          (y[plus[j]][i] - y[minus[j]][i]) / width;
  }
  return jac;
}

Eigen::MatrixXd normalised_sensitivities(const Eigen::MatrixXd& J, const std::vector<double>& p,
                                         const std::vector<double>& y) {
  check_size("normalised_sensitivities: p", p.size(), static_cast<std::size_t>(J.cols()));
  check_size("normalised_sensitivities: y", y.size(), static_cast<std::size_t>(J.rows()));
  Eigen::MatrixXd S(J.rows(), J.cols());
  for (Eigen::Index i = 0; i < J.rows(); ++i)
    for (Eigen::Index j = 0; j < J.cols(); ++j) S(i, j) = y[i] == 0 ? kNaN : J(i, j) * p[j] / y[i];
  return S;
}

Uncertainty gauss_newton_uncertainty(const Eigen::MatrixXd& J, const std::vector<double>& sigma,
                                     const std::vector<double>& residual) {
  const Eigen::Index m = J.rows(), n = J.cols();
  if (m == 0 || n == 0) throw std::invalid_argument("gauss_newton_uncertainty: empty Jacobian");
  if (!J.allFinite()) throw std::invalid_argument("gauss_newton_uncertainty: non-finite Jacobian");
  check_size("gauss_newton_uncertainty: sigma", sigma.size(), static_cast<std::size_t>(m));
  if (!residual.empty())
    check_size("gauss_newton_uncertainty: residual", residual.size(), static_cast<std::size_t>(m));

  // Jw = diag(1/sigma) J; chi2 = sum (residual_i/sigma_i)^2
  Eigen::MatrixXd Jw = J;
  double chi2 = 0;
  for (Eigen::Index i = 0; i < m; ++i) {
    if (!(sigma[i] > 0) || !std::isfinite(sigma[i]))
      throw std::invalid_argument("gauss_newton_uncertainty: sigma " + std::to_string(i) +
                                  " must be finite and > 0, got " + num(sigma[i]));
    Jw.row(i) /= sigma[i];
    if (!residual.empty()) {
      if (!std::isfinite(residual[i]))
        throw std::invalid_argument("gauss_newton_uncertainty: non-finite residual " + std::to_string(i));
      chi2 += (residual[i] / sigma[i]) * (residual[i] / sigma[i]);
    }
  }

  // Jw = U S V^T  =>  (Jw^T Jw)^+ = V S^-2 V^T over the singular values above the usual numerical-rank
  // threshold max(m, n) eps s_max.
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Jw, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& s = svd.singularValues();  // descending, min(m, n) of them
  const double s_max = s.size() > 0 ? s(0) : 0.0;
  const double tol = static_cast<double>(std::max(m, n)) * std::numeric_limits<double>::epsilon() * s_max;
  Uncertainty u;
  u.rank = 0;
  for (Eigen::Index k = 0; k < s.size(); ++k)
    if (s(k) > tol) ++u.rank;
  u.singular = u.rank < n;
  u.condition_number =
      u.singular ? std::numeric_limits<double>::infinity() : (s_max / s(n - 1)) * (s_max / s(n - 1));

  const Eigen::MatrixXd V = svd.matrixV().leftCols(u.rank);
  const Eigen::VectorXd inv_s2 = s.head(u.rank).array().square().inverse();
  u.covariance = V * inv_s2.asDiagonal() * V.transpose();
  u.covariance = 0.5 * (u.covariance + u.covariance.transpose()).eval();  // exactly symmetric

  u.covariance_scaled = u.covariance;
  if (!residual.empty() && m > n) u.covariance_scaled *= chi2 / static_cast<double>(m - n);

  u.std_error.resize(n);
  for (Eigen::Index j = 0; j < n; ++j) u.std_error[j] = std::sqrt(std::max(0.0, u.covariance(j, j)));
  u.correlation.resize(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) {
      const double d = u.std_error[i] * u.std_error[j];
      u.correlation(i, j) = d > 0 ? u.covariance(i, j) / d : kNaN;
    }
  return u;
}

std::vector<std::string> identifiability_warnings(const std::vector<std::string>& names,
                                                  const std::vector<double>& p, const std::vector<double>& lo,
                                                  const std::vector<double>& hi, const Uncertainty& u) {
  const std::size_t n = names.size();
  check_size("identifiability_warnings: p", p.size(), n);
  check_size("identifiability_warnings: lower bounds", lo.size(), n);
  check_size("identifiability_warnings: upper bounds", hi.size(), n);
  check_size("identifiability_warnings: standard errors", u.std_error.size(), n);
  if (u.correlation.rows() != static_cast<Eigen::Index>(n) ||
      u.correlation.cols() != static_cast<Eigen::Index>(n))
    throw std::invalid_argument("identifiability_warnings: correlation matrix is not " + std::to_string(n) +
                                " x " + std::to_string(n));

  std::vector<std::string> w;
  if (u.singular)
    w.push_back(
        "the metrics do not determine all parameters (Jacobian rank " + std::to_string(u.rank) + " of " +
        std::to_string(n) +
        "): the covariance is a pseudo-inverse (the undetermined combination has no finite uncertainty)");
  else if (u.condition_number > 1e8)
    w.push_back("the parameters are nearly unidentifiable from these metrics (condition number " +
                num(u.condition_number) + " > 1e8)");

  for (std::size_t j = 0; j < n; ++j) {
    const double margin = 0.01 * (hi[j] - lo[j]);
    if (p[j] - lo[j] <= margin)
      w.push_back(names[j] + " = " + num(p[j], 6) + " is at its lower bound " + num(lo[j], 6) +
                  " (within 1 % of the range): the optimum may lie outside the range");
    else if (hi[j] - p[j] <= margin)
      w.push_back(names[j] + " = " + num(p[j], 6) + " is at its upper bound " + num(hi[j], 6) +
                  " (within 1 % of the range): the optimum may lie outside the range");
  }

  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const double c = u.correlation(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
      if (std::abs(c) > 0.9) {  // false for NaN
        std::ostringstream s;
        s << names[i] << " and " << names[j] << " trade off: correlation " << std::fixed
          << std::setprecision(2) << c;
        w.push_back(s.str());
      }
    }

  for (std::size_t j = 0; j < n; ++j) {
    // relative to the value; undefined at p = 0 (a parameter there is usually on its bound, reported above)
    const double se = u.std_error[j];
    if (p[j] != 0 && se > 0.5 * std::abs(p[j]))
      w.push_back(names[j] + " is poorly determined: standard error " + num(se) + " is " +
                  std::to_string(std::lround(100 * se / std::abs(p[j]))) + " % of its value " + num(p[j]));
  }
  return w;
}

Noise replicate_noise(const std::vector<std::vector<double>>& rows) {
  if (rows.empty()) throw std::invalid_argument("replicate_noise: no replicates");
  const std::size_t m = rows[0].size();
  for (std::size_t r = 0; r < rows.size(); ++r) {
    check_size(("replicate_noise: replicate " + std::to_string(r)).c_str(), rows[r].size(), m);
    for (double v : rows[r])
      if (!std::isfinite(v))
        throw std::invalid_argument("replicate_noise: non-finite value in replicate " + std::to_string(r));
  }
  Noise out;
  out.n = static_cast<int>(rows.size());
  out.mean.assign(m, 0.0);
  out.sd.assign(m, 0.0);
  for (std::size_t c = 0; c < m; ++c) {
    double sum = 0;
    for (const auto& row : rows) sum += row[c];
    const double mean = sum / out.n;
    double ss = 0;  // two-pass: no cancellation
    for (const auto& row : rows) ss += (row[c] - mean) * (row[c] - mean);
    out.mean[c] = mean;
    out.sd[c] = out.n > 1 ? std::sqrt(ss / (out.n - 1)) : kNaN;
  }
  return out;
}

}  // namespace calib
