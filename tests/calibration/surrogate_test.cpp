// The Gaussian process and the surrogate calibrator on models with known answers (issue #12):
// interpolation of an analytic function, the fitted noise of a noisy one, the likelihood against a direct
// computation, the Latin-hypercube property, the posterior of a linear-Gaussian problem against its
// closed form, and recovery of known parameters of a noisy nonlinear model.
#include "calibration/surrogate.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <random>

#include "calibration/gp.hpp"

namespace {

// Reproducible noise: a hash of (call, index) mapped to N(0, 1) (Box-Muller on two hashed uniforms).
double hashed_normal(std::uint64_t a, std::uint64_t b) {
  auto mix = [](std::uint64_t x) {
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
  };
  const double u1 = (static_cast<double>(mix(a * 1000003ULL + b) >> 11) + 0.5) * 0x1.0p-53;
  const double u2 = static_cast<double>(mix(a * 7919ULL + b + 0x5bd1e995ULL) >> 11) * 0x1.0p-53;
  return std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
}

}  // namespace

TEST_CASE("a GP interpolates sin(6x) + x from 10 points", "[calibration][gp]") {
  const auto X = calib::maximin_lhs(10, 1, 3);
  std::vector<double> y;
  for (const auto& x : X) y.push_back(std::sin(6 * x[0]) + x[0]);
  const auto gp = calib::GaussianProcess::fit(X, y);
  double worst = 0;
  for (int j = 0; j <= 100; ++j) {
    const double x = j / 100.0;
    // the ends lie up to half a stratum (0.05) outside the data: judged separately
    if (x < 0.05 || x > 0.95) continue;
    worst = std::max(worst, std::abs(gp.predict({x}).mean - (std::sin(6 * x) + x)));
  }
  INFO("worst error " << worst << ", length " << gp.length_scales()[0] << ", noise " << gp.noise_sd());
  CHECK(worst < 0.03);  // of a function spanning 2.0
  for (std::size_t i = 0; i < X.size(); ++i) {
    CHECK(std::abs(gp.predict(X[i]).mean - y[i]) < 1e-3);
    CHECK(gp.predict(X[i]).sd < 0.01);
  }
  // far from the data the predicted sd grows
  CHECK(gp.predict({0.5}).sd <= gp.predict({1.5}).sd);
}

TEST_CASE("a GP's fitted nugget is the noise of the data", "[calibration][gp]") {
  // y = 2 u1 - u2 + e, e ~ N(0, 0.1²), 80 points: the ML noise estimate has a relative standard error of
  // about 1/sqrt(2 x 80) = 8 %; the band is 3 of them.
  const auto X = calib::maximin_lhs(80, 2, 11);
  std::vector<double> y;
  for (std::size_t j = 0; j < X.size(); ++j) y.push_back(2 * X[j][0] - X[j][1] + 0.1 * hashed_normal(5, j));
  const auto gp = calib::GaussianProcess::fit(X, y);
  INFO("noise " << gp.noise_sd() << " signal " << gp.signal_sd());
  CHECK(gp.noise_sd() > 0.075);
  CHECK(gp.noise_sd() < 0.125);
  // the latent mean at the centre: 0.5, known to about 0.1 / sqrt(80 / a few)
  CHECK(std::abs(gp.predict({0.5, 0.5}).mean - 0.5) < 0.05);
  CHECK(gp.predict({0.5, 0.5}).sd < 0.05);
}

TEST_CASE("the GP likelihood equals its direct computation", "[calibration][gp]") {
  // three points, Matern 5/2 by hand, the mean by GLS, inverse and determinant by Eigen's LU
  Eigen::MatrixXd X(3, 2);
  X << 0.1, 0.2, 0.5, 0.9, 0.8, 0.4;
  Eigen::VectorXd y(3);
  y << 0.3, -1.1, 0.7;
  const std::vector<double> len{0.4, 0.7};
  const double sf = 1.3, sn = 0.2;
  Eigen::MatrixXd K(3, 3);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const double a = (X(i, 0) - X(j, 0)) / len[0], b = (X(i, 1) - X(j, 1)) / len[1];
      const double r = std::sqrt(a * a + b * b);
      K(i, j) = sf * sf * (1 + std::sqrt(5.0) * r + 5 * r * r / 3) * std::exp(-std::sqrt(5.0) * r) +
                (i == j ? sn * sn : 0.0);
    }
  const Eigen::MatrixXd Ki = K.fullPivLu().inverse();
  const Eigen::VectorXd one = Eigen::VectorXd::Ones(3);
  const double m = one.dot(Ki * y) / one.dot(Ki * one);
  const Eigen::VectorXd r = y - m * one;
  const double direct = -0.5 * r.dot(Ki * r) - 0.5 * std::log(K.determinant()) - 1.5 * std::log(2 * M_PI);
  CHECK(calib::GaussianProcess::log_likelihood_at(X, y, len, sf, sn) == Approx(direct).epsilon(1e-12));
}

TEST_CASE("a maximin Latin hypercube fills every stratum once and is reproducible", "[calibration][gp]") {
  const auto a = calib::maximin_lhs(12, 3, 7), b = calib::maximin_lhs(12, 3, 7);
  REQUIRE(a.size() == 12);
  for (int k = 0; k < 3; ++k) {
    std::vector<int> count(12, 0);
    for (const auto& p : a) {
      REQUIRE(p[static_cast<std::size_t>(k)] >= 0.0);
      REQUIRE(p[static_cast<std::size_t>(k)] < 1.0);
      ++count[static_cast<std::size_t>(p[static_cast<std::size_t>(k)] * 12)];
    }
    for (int c : count) CHECK(c == 1);
  }
  CHECK(a == b);
}

TEST_CASE("surrogate calibration of a linear model: the posterior is the closed-form Gaussian",
          "[calibration][surrogate]") {
  // y = A u + c, targets y(u*) with sigma 0.02 each, noise-free model. With a flat prior far wider than the
  // posterior, p(u | t) = N(u*, (A^T W A)^-1), W = diag(1/sigma²).
  Eigen::MatrixXd A(3, 2);
  A << 1.0, 0.5, 0.2, 1.0, 0.7, -0.4;
  const Eigen::Vector3d c(0.1, -0.2, 0.3);
  const Eigen::Vector2d truth(0.45, 0.6);
  const double sigma = 0.02;
  std::vector<calib::SurrogateTarget> t;
  const Eigen::Vector3d yt = A * truth + c;
  for (int i = 0; i < 3; ++i) t.push_back({yt(i), sigma, {}});
  int calls = 0;
  const calib::MetricBatchFn model = [&](const std::vector<std::vector<double>>& pts) {
    std::vector<std::vector<double>> rows;
    for (const auto& u : pts) {
      ++calls;
      const Eigen::Vector3d y = A * Eigen::Vector2d(u[0], u[1]) + c;
      rows.push_back({y(0), y(1), y(2)});
    }
    return rows;
  };
  calib::SurrogateOptions o;
  o.max_evaluations = 16;
  const auto r = calib::surrogate_calibrate(model, t, 2, o);
  const Eigen::Matrix2d cov = (A.transpose() * A / (sigma * sigma)).inverse();
  INFO(r.termination << " after " << calls << " evaluations; u = " << r.u_best[0] << ", " << r.u_best[1]
                     << "; posterior " << r.post_mean[0] << " +- " << r.post_sd[0] << ", " << r.post_mean[1]
                     << " +- " << r.post_sd[1] << " (closed form sd " << std::sqrt(cov(0, 0)) << ", "
                     << std::sqrt(cov(1, 1)) << "), acceptance " << r.acceptance);
  CHECK(calls <= 16);
  CHECK(std::abs(r.u_best[0] - truth(0)) < 2e-3);
  CHECK(std::abs(r.u_best[1] - truth(1)) < 2e-3);
  for (int k = 0; k < 2; ++k) {
    const double sd = std::sqrt(cov(k, k));
    // Monte Carlo error of 20000 correlated samples: a few per cent of sd
    CHECK(std::abs(r.post_mean[static_cast<std::size_t>(k)] - truth(k)) < 0.15 * sd);
    CHECK(r.post_sd[static_cast<std::size_t>(k)] == Approx(sd).epsilon(0.10));
    CHECK(r.ci_lo[static_cast<std::size_t>(k)] < truth(k));
    CHECK(r.ci_hi[static_cast<std::size_t>(k)] > truth(k));
  }
  const double rho = cov(0, 1) / std::sqrt(cov(0, 0) * cov(1, 1));
  CHECK(std::abs(r.post_correlation(0, 1) - rho) < 0.1);
}

TEST_CASE("space mapping: a bias between the searched model and the targets' model is measured and removed",
          "[calibration][surrogate]") {
  // the targets' ("fine") model y = A u + c; the searched ("coarse") one is the same plus a constant bias,
  // as a sector that reads every metric a little high: its own optimum misses the truth, and the targets
  // shifted by the bias measured at that optimum give the truth back without a new coarse simulation
  Eigen::MatrixXd A(3, 2);
  A << 1.0, 0.5, 0.2, 1.0, 0.7, -0.4;
  const Eigen::Vector3d c(0.1, -0.2, 0.3), bias(0.05, -0.03, 0.04);
  const Eigen::Vector2d truth(0.45, 0.6);
  auto fine = [&](const std::vector<double>& u) {
    const Eigen::Vector3d y = A * Eigen::Vector2d(u[0], u[1]) + c;
    return std::vector<double>{y(0), y(1), y(2)};
  };
  auto coarse = [&](const std::vector<double>& u) {
    auto y = fine(u);
    for (int i = 0; i < 3; ++i) y[static_cast<std::size_t>(i)] += bias(i);
    return y;
  };
  std::vector<calib::SurrogateTarget> t;
  const auto yt = fine({truth(0), truth(1)});
  for (double v : yt) t.push_back({v, 0.02, {}});
  const calib::MetricBatchFn model = [&](const std::vector<std::vector<double>>& pts) {
    std::vector<std::vector<double>> rows;
    for (const auto& u : pts) rows.push_back(coarse(u));
    return rows;
  };
  calib::SurrogateOptions o;
  o.max_evaluations = 16;
  auto r = calib::surrogate_calibrate(model, t, 2, o);
  const double miss = std::hypot(r.u_best[0] - truth(0), r.u_best[1] - truth(1));
  INFO("coarse optimum " << r.u_best[0] << ", " << r.u_best[1] << " (miss " << miss << ")");
  CHECK(miss > 0.02);  // the bias moves the coarse model's optimum
  // the bias at the coarse optimum, both models there; its sd 0.01 widens every sigma to sqrt(0.02² + 0.01²)
  const auto mapped = calib::space_mapped_targets(t, coarse(r.u_best), fine(r.u_best), {0.01, 0.01, 0.01});
  for (std::size_t i = 0; i < 3; ++i) {
    CHECK(mapped[i].value == Approx(t[i].value + bias(static_cast<Eigen::Index>(i))).margin(1e-12));
    CHECK(mapped[i].sigma == Approx(std::sqrt(0.02 * 0.02 + 0.01 * 0.01)));
  }
  const std::size_t points = r.points.size();
  calib::surrogate_refit(r, mapped, o);
  CHECK(r.points.size() == points);  // no new simulation
  INFO("mapped optimum " << r.u_best[0] << ", " << r.u_best[1]);
  CHECK(std::abs(r.u_best[0] - truth(0)) < 2e-3);
  CHECK(std::abs(r.u_best[1] - truth(1)) < 2e-3);
  CHECK_THROWS_AS(calib::space_mapped_targets(t, {1.0, std::nan(""), 1.0}, {1.0, 1.0, 1.0}, {0.1, 0.1, 0.1}),
                  std::invalid_argument);
}

TEST_CASE("surrogate calibration recovers the parameters of a noisy nonlinear model",
          "[calibration][surrogate]") {
  // three metrics, each with N(0, 0.01²) noise on every evaluation (the packing noise of a DEM metric);
  // targets are the noise-free values at u* with sigma 0.02
  const std::vector<double> truth{0.62, 0.35};
  auto f = [](const std::vector<double>& u) {
    return std::vector<double>{std::exp(u[0]) + u[1] * u[1], u[0] * u[1] + std::sin(3 * u[1]),
                               u[0] - 0.5 * u[1] * u[1]};
  };
  std::vector<calib::SurrogateTarget> t;
  for (double v : f(truth)) t.push_back({v, 0.02, {}});
  std::uint64_t call = 0;
  const calib::MetricBatchFn model = [&](const std::vector<std::vector<double>>& pts) {
    std::vector<std::vector<double>> rows;
    for (const auto& u : pts) {
      auto y = f(u);
      for (std::size_t i = 0; i < y.size(); ++i) y[i] += 0.01 * hashed_normal(call, i);
      ++call;
      rows.push_back(y);
    }
    return rows;
  };
  calib::SurrogateOptions o;
  o.max_evaluations = 40;
  const auto r = calib::surrogate_calibrate(model, t, 2, o);
  INFO(r.termination << " after " << call << " evaluations; u = " << r.u_best[0] << ", " << r.u_best[1]
                     << "; posterior sd " << r.post_sd[0] << ", " << r.post_sd[1] << "; noise "
                     << r.noise_sd[0] << ", " << r.noise_sd[1] << ", " << r.noise_sd[2]);
  for (std::size_t k = 0; k < 2; ++k) {
    CHECK(std::abs(r.u_best[k] - truth[k]) < 2.5 * r.post_sd[k]);
    CHECK(std::abs(r.post_mean[k] - truth[k]) < 2.5 * r.post_sd[k]);
    CHECK(r.post_sd[k] < 0.05);  // informative: a twentieth of the range
  }
  CHECK(call <= 40);
  // the nugget: with the design alone (10 points for 4 hyperparameters per metric) the noise is poorly
  // identified and one GP may take it for signal; on 30 points every fitted nugget is the noise within a
  // factor of 2
  calib::SurrogateOptions all = o;
  all.max_evaluations = 30;
  all.ei_stop = 0;
  all.ei_floor = 0;
  call = 1000;
  const auto r30 = calib::surrogate_calibrate(model, t, 2, all);
  CHECK(r30.points.size() == 30);
  for (double sn : r30.noise_sd) {
    INFO("noise on 30 points: " << sn << " (truth 0.01)");
    CHECK(sn > 0.005);
    CHECK(sn < 0.02);
  }
  for (std::size_t k = 0; k < 2; ++k) CHECK(std::abs(r30.u_best[k] - truth[k]) < 2.5 * r30.post_sd[k]);
  // a stop below the noise only at a simulated optimum: with a threshold nothing reaches, the design
  // alone would stop at once; instead the optimum is simulated (verify rounds) until it holds still
  calib::SurrogateOptions eager = o;
  eager.ei_stop = 1e9;
  call = 2000;
  const auto re = calib::surrogate_calibrate(model, t, 2, eager);
  REQUIRE(re.termination == "expected improvement below the noise");
  REQUIRE(re.rounds.size() >= 2);
  CHECK(re.rounds.front().verify);
  CHECK(!re.rounds.back().verify);
  CHECK(re.points.size() == 10 + re.rounds.size() - 1);  // one point per verify round (batch 1)
  double nearest = 1e9;
  for (const auto& p : re.points)
    nearest = std::min(nearest, std::hypot(p[0] - re.u_best[0], p[1] - re.u_best[1]));
  CHECK(nearest <= eager.verify_radius);
  // deterministic: the same model outputs give the same answer bitwise
  call = 0;
  o.max_evaluations = 40;
  const auto again = calib::surrogate_calibrate(model, t, 2, o);
  CHECK(again.u_best == r.u_best);
  CHECK(again.post_mean == r.post_mean);
}

TEST_CASE("the expected improvement equals its quadrature for one metric", "[calibration][surrogate]") {
  // one metric with GP mean mu and sd s at a point, target t, sigma_eff 1: the improvement over J_ref is
  // max(J_ref - (mu + s z - t)², 0), z ~ N(0, 1). Reference: the integral by the midpoint rule over z.
  const auto X = calib::maximin_lhs(8, 1, 5);
  std::vector<double> y;
  for (const auto& x : X) y.push_back(std::cos(4 * x[0]));
  calib::SurrogateModel m;
  m.gps.push_back(calib::GaussianProcess::fit(X, y));
  m.targets.push_back({0.2, 1.0, {}});
  m.sigma_eff.push_back(1.0);
  std::vector<std::vector<double>> z;
  // many draws, so that the Monte Carlo error (~ sd / sqrt(n)) is small against the tolerance
  for (int k = 0; k < 20000; ++k) z.push_back({hashed_normal(99, static_cast<std::uint64_t>(k))});
  double largest = 0;
  const double J_ref = 0.05;
  for (double x : {0.05, 0.37, 0.81, 1.3}) {
    const auto p = m.gps[0].predict({x});
    double quad = 0;
    const int n = 200000;
    for (int k = 0; k < n; ++k) {
      const double zz = -8 + 16 * (k + 0.5) / n;
      const double r = p.mean + p.sd * zz - 0.2;
      quad += std::max(0.0, J_ref - r * r) * std::exp(-0.5 * zz * zz) / std::sqrt(2 * M_PI) * 16.0 / n;
    }
    const double ei = m.expected_improvement({x}, J_ref, z);
    INFO("x " << x << " mean " << p.mean << " sd " << p.sd << " EI " << ei << " quadrature " << quad);
    CHECK(std::abs(ei - quad) < 0.02 * J_ref);  // Monte Carlo error <= 0.5 J_ref / sqrt(20000)
    largest = std::max(largest, quad);
  }
  CHECK(largest > 0.2 * J_ref);  // the comparison is not of zeros
}

namespace {
// A 16-point GP surrogate of two metrics of two parameters: y0 = 3 u0 (u1 plays no part) and
// y1 = 2 u1^2 - u0 / 2 (non-linear in u1).
calib::SurrogateModel two_metric_surrogate() {
  const auto pts = calib::maximin_lhs(16, 2, 7u);
  std::vector<std::vector<double>> rows;
  for (const auto& u : pts) rows.push_back({3.0 * u[0], 2.0 * u[1] * u[1] - 0.5 * u[0]});
  const std::vector<calib::SurrogateTarget> t{{1.5, 0.1, {}}, {0.5, 0.1, {}}};
  return calib::fit_surrogate(pts, rows, t);
}
}  // namespace

TEST_CASE("what identifies what: the surrogate's swing of each metric across each parameter's range",
          "[calibration][surrogate]") {
  // two metrics of two parameters: y0 = 3 u0 (u1 plays no part), y1 = 2 u1^2 - u0 / 2 (a non-linear
  // response: its swing over u1 through any point is 2, over u0 it is 0.5)
  const calib::SurrogateModel m = two_metric_surrogate();
  const auto sw = calib::response_swing(m, {0.4, 0.6});
  REQUIRE(sw.size() == 2);
  REQUIRE(sw[0].size() == 2);
  // the exact swings, to the accuracy of a 16-point GP of a smooth function (2 % of the largest)
  CHECK(sw[0][0] == Approx(3.0).margin(0.06));
  CHECK(sw[0][1] == Approx(0.0).margin(0.06));
  CHECK(sw[1][0] == Approx(0.5).margin(0.04));
  CHECK(sw[1][1] == Approx(2.0).margin(0.04));
}

TEST_CASE("Morris on the surrogate: the elementary effects of every metric's GP mean over the box",
          "[calibration][surrogate]") {
  // the functions of the swing test: y0 = 3 u0 has elementary effects 3 in u0 and 0 in u1 everywhere;
  // y1 = 2 u1^2 - u0 / 2 has -1/2 in u0 everywhere, and in u1 (steps of Delta = 2/3 from u in {0, 1/3},
  // 4 levels) 2 (2u + Delta) = 4/3 or 8/3, mean 2 and sd 2/3 over equally likely starts
  const calib::SurrogateModel m = two_metric_surrogate();
  const auto mo = calib::surrogate_morris(m, 2);
  REQUIRE(mo.size() == 2);
  CHECK(mo[0].trajectories == calib::kSurrogateMorrisTrajectories);
  // to the accuracy of a 16-point GP of a smooth function (as the swing test) and of 200 random starts
  CHECK(mo[0].mu_star[0] == Approx(3.0).margin(0.06));
  CHECK(mo[0].mu_star[1] == Approx(0.0).margin(0.06));
  CHECK(mo[0].sigma[0] == Approx(0.0).margin(0.06));
  CHECK(mo[1].mu_star[0] == Approx(0.5).margin(0.04));
  CHECK(mo[1].mu[0] == Approx(-0.5).margin(0.04));
  CHECK(mo[1].mu_star[1] == Approx(2.0).margin(0.15));
  CHECK(mo[1].sigma[1] == Approx(2.0 / 3.0).margin(0.1));
  // deterministic: the same surrogate, the same screening
  CHECK(calib::surrogate_morris(m, 2)[1].mu_star[1] == mo[1].mu_star[1]);
}

TEST_CASE("a target's GP sees only the parameters its case depends on", "[calibration][surrogate]") {
  // metric 0 depends on u0 alone but carries noise that a GP over (u0, u1) may take for a trend in u1
  const auto pts = calib::maximin_lhs(12, 2, 3u);
  std::vector<std::vector<double>> rows;
  for (std::size_t j = 0; j < pts.size(); ++j)
    rows.push_back({2.0 * pts[j][0] + 0.05 * std::sin(37.0 * static_cast<double>(j)), pts[j][1]});
  const std::vector<calib::SurrogateTarget> t{{1.0, 0.1, {0}}, {0.5, 0.1, {}}};
  const calib::SurrogateModel m = calib::fit_surrogate(pts, rows, t);
  // metric 0's GP is the GP of the one-dimensional data, whatever u1 is
  std::vector<std::vector<double>> x0;
  std::vector<double> y0;
  for (std::size_t j = 0; j < pts.size(); ++j) {
    x0.push_back({pts[j][0]});
    y0.push_back(rows[j][0]);
  }
  const calib::GaussianProcess one = calib::GaussianProcess::fit(x0, y0);
  for (const double u1 : {0.0, 0.3, 0.9}) {
    CHECK(m.predict(0, {0.25, u1}).mean == one.predict({0.25}).mean);
    CHECK(m.predict(0, {0.25, u1}).sd == one.predict({0.25}).sd);
  }
  const auto sw = calib::response_swing(m, {0.5, 0.5});
  CHECK(sw[0][1] == 0.0);  // no swing at all across u1
  CHECK(sw[0][0] == Approx(2.0).margin(0.1));
  CHECK(sw[1][1] == Approx(1.0).margin(0.05));  // the other metric still sees both
}
