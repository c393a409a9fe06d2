// Local sensitivities and Gauss-Newton uncertainty on models with known answers: a linear model y = A p + b
// (Jacobian A, covariance (A^T W A)^-1 by the 2x2 closed form), a quadratic (central differences exact,
// one-sided ones off by h), duplicated columns (singular), and replicate noise of known data.
#include "calibration/sensitivity.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

namespace {

// y = A p + b, 4 outputs, 2 parameters
const double kA[4][2] = {{1.5, -0.7}, {0.3, 2.2}, {-1.1, 0.4}, {0.9, 0.05}};
const double kB[4] = {0.5, -1.0, 2.0, 3.0};

std::vector<double> linear(const std::vector<double>& p) {
  std::vector<double> y(4);
  for (int i = 0; i < 4; ++i) y[i] = kA[i][0] * p[0] + kA[i][1] * p[1] + kB[i];
  return y;
}

Eigen::MatrixXd a_matrix() {
  Eigen::MatrixXd A(4, 2);
  for (int i = 0; i < 4; ++i) A.row(i) << kA[i][0], kA[i][1];
  return A;
}

bool contains(const std::vector<std::string>& w, const std::string& part) {
  for (const auto& s : w)
    if (s.find(part) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST_CASE("central_jacobian of a linear model is its matrix, one batch call", "[calibration][sensitivity]") {
  int calls = 0;
  const auto seq = calib::sequential_batch(linear);
  const calib::BatchFn f = [&](const std::vector<std::vector<double>>& pts) {
    ++calls;
    return seq(pts);
  };
  const std::vector<double> lo{0.0, 0.5}, hi{2.0, 3.0}, h{0.01, 0.02};

  SECTION("interior: central differences") {
    const auto jac = calib::central_jacobian(f, {0.8, 1.3}, h, lo, hi);
    CHECK(calls == 1);
    CHECK(jac.one_sided == std::vector<bool>{false, false});
    REQUIRE(jac.points.size() == 4);  // x +- h_0, x +- h_1
    CHECK(jac.points[0] == std::vector<double>{0.8 + 0.01, 1.3});
    CHECK(jac.points[1] == std::vector<double>{0.8 - 0.01, 1.3});
    CHECK(jac.points[2] == std::vector<double>{0.8, 1.3 + 0.02});
    CHECK(jac.points[3] == std::vector<double>{0.8, 1.3 - 0.02});
    REQUIRE(jac.J.rows() == 4);
    REQUIRE(jac.J.cols() == 2);
    CHECK((jac.J - a_matrix()).cwiseAbs().maxCoeff() < 1e-10);
  }
  SECTION("on the bounds: one-sided, flagged, still exact") {
    const auto jac = calib::central_jacobian(f, {0.0, 3.0}, h, lo, hi);  // lower bound, upper bound
    CHECK(calls == 1);
    CHECK(jac.one_sided == std::vector<bool>{true, true});
    REQUIRE(jac.points.size() == 3);  // x, x + h_0 e_0, x - h_1 e_1
    CHECK(jac.points[0] == std::vector<double>{0.0, 3.0});
    CHECK(jac.points[1] == std::vector<double>{0.01, 3.0});
    CHECK(jac.points[2] == std::vector<double>{0.0, 3.0 - 0.02});
    CHECK((jac.J - a_matrix()).cwiseAbs().maxCoeff() < 1e-10);
  }
  SECTION("one parameter near a bound, the other central") {
    const auto jac = calib::central_jacobian(f, {1.995, 1.3}, h, lo, hi);
    CHECK(jac.one_sided == std::vector<bool>{true, false});
    CHECK(jac.points.size() == 4);  // x, x - h_0 e_0, x +- h_1 e_1
    CHECK((jac.J - a_matrix()).cwiseAbs().maxCoeff() < 1e-10);
  }
}

TEST_CASE("central differences are exact on a quadratic, one-sided ones are off by h",
          "[calibration][sensitivity]") {
  const auto f =
      calib::sequential_batch([](const std::vector<double>& p) { return std::vector<double>{p[0] * p[0]}; });
  const double h = 0.1;
  const auto c = calib::central_jacobian(f, {1.5}, {h}, {0.0}, {3.0});
  CHECK(!c.one_sided[0]);
  CHECK(c.J(0, 0) == Approx(3.0).margin(1e-12));
  const auto fwd = calib::central_jacobian(f, {1.5}, {h}, {1.5}, {3.0});  // at the lower bound: forward
  CHECK(fwd.one_sided[0]);
  CHECK(fwd.J(0, 0) == Approx(3.0 + h).margin(1e-12));
  const auto bwd = calib::central_jacobian(f, {1.5}, {h}, {0.0}, {1.5});  // at the upper bound: backward
  CHECK(bwd.one_sided[0]);
  CHECK(bwd.J(0, 0) == Approx(3.0 - h).margin(1e-12));
}

TEST_CASE("normalised sensitivities are J(i,j) p_j / y_i, NaN where y_i = 0", "[calibration][sensitivity]") {
  const std::vector<double> p{0.8, 1.3};
  const auto y = linear(p);
  const auto A = a_matrix();
  const auto S = calib::normalised_sensitivities(A, p, y);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 2; ++j) CHECK(S(i, j) == Approx(kA[i][j] * p[j] / y[i]).epsilon(1e-14));
  const auto Z = calib::normalised_sensitivities(A.topRows(2), p, {0.0, 2.0});
  CHECK(std::isnan(Z(0, 0)));
  CHECK(std::isnan(Z(0, 1)));
  CHECK(Z(1, 1) == Approx(2.2 * 1.3 / 2.0).epsilon(1e-14));
  CHECK_THROWS_AS(calib::normalised_sensitivities(A, {1.0}, y), std::invalid_argument);
  CHECK_THROWS_AS(calib::normalised_sensitivities(A, p, {1.0}), std::invalid_argument);
}

TEST_CASE("Gauss-Newton covariance of a linear model matches (A^T W A)^-1 by hand",
          "[calibration][sensitivity]") {
  const std::vector<double> sigma{0.1, 0.2, 0.05, 0.3};
  const std::vector<double> res{0.05, -0.1, 0.02, 0.4};
  // F = A^T W A, W = diag(1/sigma^2): [[a, b], [b, c]]; F^-1 = [[c, -b], [-b, a]] / (ac - b^2)
  double a = 0, b = 0, c = 0, chi2 = 0;
  for (int i = 0; i < 4; ++i) {
    const double w = 1.0 / (sigma[i] * sigma[i]);
    a += w * kA[i][0] * kA[i][0];
    b += w * kA[i][0] * kA[i][1];
    c += w * kA[i][1] * kA[i][1];
    chi2 += res[i] * res[i] * w;
  }
  const double det = a * c - b * b;
  const double c00 = c / det, c01 = -b / det, c11 = a / det;
  const double tr = a + c, disc = std::sqrt(tr * tr / 4 - det);
  const double cond = (tr / 2 + disc) / (tr / 2 - disc);

  const auto u = calib::gauss_newton_uncertainty(a_matrix(), sigma, res);
  CHECK(!u.singular);
  CHECK(u.rank == 2);
  CHECK(u.covariance(0, 0) == Approx(c00).epsilon(1e-12));
  CHECK(u.covariance(0, 1) == Approx(c01).epsilon(1e-12));
  CHECK(u.covariance(1, 0) == Approx(c01).epsilon(1e-12));
  CHECK(u.covariance(1, 1) == Approx(c11).epsilon(1e-12));
  CHECK(u.std_error[0] == Approx(std::sqrt(c00)).epsilon(1e-12));
  CHECK(u.std_error[1] == Approx(std::sqrt(c11)).epsilon(1e-12));
  CHECK(u.correlation(0, 1) == Approx(-b / std::sqrt(a * c)).epsilon(1e-12));
  CHECK(u.correlation(1, 0) == Approx(-b / std::sqrt(a * c)).epsilon(1e-12));
  CHECK(u.correlation(0, 0) == Approx(1.0).epsilon(1e-14));
  CHECK(u.condition_number == Approx(cond).epsilon(1e-9));
  // reduced chi-square with m - n = 2 degrees of freedom
  CHECK(u.covariance_scaled(0, 0) == Approx(c00 * chi2 / 2).epsilon(1e-12));
  CHECK(u.covariance_scaled(0, 1) == Approx(c01 * chi2 / 2).epsilon(1e-12));
  CHECK(u.covariance_scaled(1, 1) == Approx(c11 * chi2 / 2).epsilon(1e-12));

  // no residuals, or m == n: no scaling
  const auto v = calib::gauss_newton_uncertainty(a_matrix(), sigma, {});
  CHECK(v.covariance_scaled == v.covariance);
  const auto sq = calib::gauss_newton_uncertainty(a_matrix().topRows(2), {0.1, 0.2}, {0.05, -0.1});
  CHECK(sq.covariance_scaled == sq.covariance);
  CHECK(!sq.singular);

  CHECK_THROWS_AS(calib::gauss_newton_uncertainty(a_matrix(), {0.1, 0.2, 0.0, 0.3}, res),
                  std::invalid_argument);
  CHECK_THROWS_AS(calib::gauss_newton_uncertainty(a_matrix(), {0.1, 0.2}, res), std::invalid_argument);
  CHECK_THROWS_AS(calib::gauss_newton_uncertainty(a_matrix(), sigma, {0.1}), std::invalid_argument);
}

TEST_CASE("identical columns: singular, pseudo-inverse, correlation warning", "[calibration][sensitivity]") {
  Eigen::MatrixXd J(4, 2);
  J << 1, 1, 2, 2, 3, 3, -1, -1;
  const auto u = calib::gauss_newton_uncertainty(J, {0.1, 0.1, 0.1, 0.1}, {});
  CHECK(u.singular);
  CHECK(u.rank == 1);
  CHECK(std::isinf(u.condition_number));
  CHECK(u.correlation(0, 1) == Approx(1.0).epsilon(1e-12));
  // pseudo-inverse of Jw^T Jw = s [[1, 1], [1, 1]], s = 15/0.01: [[1, 1], [1, 1]] / (4 s)
  CHECK(u.covariance(0, 0) == Approx(0.01 / 60).epsilon(1e-12));
  CHECK(u.covariance(0, 1) == Approx(0.01 / 60).epsilon(1e-12));
  const auto w = calib::identifiability_warnings({"mu", "mu_r"}, {0.5, 0.1}, {0.0, 0.0}, {1.0, 1.0}, u);
  CAPTURE(w);
  CHECK(contains(w, "mu and mu_r trade off: correlation 1.00"));
  CHECK(contains(w, "rank 1 of 2"));
  CHECK(contains(w, "pseudo-inverse"));
}

TEST_CASE("identifiability warnings: bounds, correlation, relative error, conditioning",
          "[calibration][sensitivity]") {
  Eigen::MatrixXd J(3, 2);
  J << 1, 0, 0, 1, 1, 1;  // covariance [[2, -1], [-1, 2]]/3 sigma^2, correlation -0.5
  const std::vector<std::string> names{"mu", "mu_r"};
  const std::vector<double> lo{0.0, 0.0}, hi{1.0, 2.0};

  SECTION("a well-determined interior optimum gives no warnings") {
    const auto u = calib::gauss_newton_uncertainty(J, {0.01, 0.01, 0.01}, {});
    const auto w = calib::identifiability_warnings(names, {0.5, 1.0}, lo, hi, u);
    CAPTURE(w);
    CHECK(w.empty());
  }
  SECTION("parameters on or within 1 % of a bound") {
    const auto u = calib::gauss_newton_uncertainty(J, {0.001, 0.001, 0.001}, {});
    const auto w = calib::identifiability_warnings(names, {0.0, 2.0}, lo, hi, u);
    CAPTURE(w);
    CHECK(contains(w, "mu = 0 is at its lower bound 0"));
    CHECK(contains(w, "mu_r = 2 is at its upper bound 2"));
    const auto near = calib::identifiability_warnings(names, {0.5, 1.985}, lo, hi, u);  // 0.75 % of range
    CAPTURE(near);
    CHECK(near.size() == 1);
    CHECK(contains(near, "mu_r = 1.985 is at its upper bound"));
    CHECK(calib::identifiability_warnings(names, {0.5, 1.97}, lo, hi, u).empty());  // 1.5 %
  }
  SECTION("relative standard error above 50 %") {
    const auto u = calib::gauss_newton_uncertainty(J, {1.0, 1.0, 1.0}, {});  // se = sqrt(2/3) = 0.816
    const auto w = calib::identifiability_warnings(names, {0.5, 1.9}, {0.0, 0.0}, {1.0, 4.0}, u);
    CAPTURE(w);
    CHECK(w.size() == 1);
    CHECK(contains(w, "mu is poorly determined: standard error 0.816 is 163 % of its value 0.5"));
  }
  SECTION("strong correlation, message as in the report") {
    calib::Uncertainty u;
    u.covariance = Eigen::MatrixXd::Identity(2, 2) * 1e-6;
    u.covariance_scaled = u.covariance;
    u.std_error = {1e-3, 1e-3};
    u.correlation.resize(2, 2);
    u.correlation << 1.0, -0.95, -0.95, 1.0;
    u.condition_number = 39;
    u.rank = 2;
    const auto w = calib::identifiability_warnings(names, {0.5, 1.0}, lo, hi, u);
    REQUIRE(w.size() == 1);
    CHECK(w[0] == "mu and mu_r trade off: correlation -0.95");
  }
  SECTION("nearly collinear columns: condition number above 1e8") {
    Eigen::MatrixXd K(2, 2);
    K << 1, 1, 1, 1 + 1e-5;
    const auto u = calib::gauss_newton_uncertainty(K, {1e-9, 1e-9}, {});
    CHECK(!u.singular);
    CHECK(u.condition_number > 1e8);
    const auto w = calib::identifiability_warnings(names, {0.5, 1.0}, lo, hi, u);
    CAPTURE(w);
    CHECK(contains(w, "condition number"));
    CHECK(contains(w, "mu and mu_r trade off: correlation -1.00"));
  }
}

TEST_CASE("replicate_noise: column means and sample standard deviations", "[calibration][sensitivity]") {
  const auto n = calib::replicate_noise({{1, 2}, {3, 4}, {5, 9}});
  CHECK(n.n == 3);
  CHECK(n.mean == std::vector<double>{3.0, 5.0});
  CHECK(n.sd[0] == Approx(2.0).epsilon(1e-15));
  CHECK(n.sd[1] == Approx(std::sqrt(13.0)).epsilon(1e-15));
  const auto one = calib::replicate_noise({{1.5, 2.5}});
  CHECK(one.mean == std::vector<double>{1.5, 2.5});
  CHECK(std::isnan(one.sd[0]));
  CHECK_THROWS_AS(calib::replicate_noise({}), std::invalid_argument);
  CHECK_THROWS_AS(calib::replicate_noise({{1, 2}, {3}}), std::invalid_argument);
  CHECK_THROWS_AS(calib::replicate_noise({{1, std::numeric_limits<double>::quiet_NaN()}}),
                  std::invalid_argument);
}

TEST_CASE("central_jacobian rejects bad steps, bounds and batch results", "[calibration][sensitivity]") {
  const auto f = calib::sequential_batch(linear);
  const std::vector<double> lo{0.0, 0.5}, hi{2.0, 3.0};
  CHECK_THROWS_AS(calib::central_jacobian(f, {0.8, 1.3}, {0.01, 0.0}, lo, hi), std::invalid_argument);
  CHECK_THROWS_AS(calib::central_jacobian(f, {0.8, 1.3}, {0.01}, lo, hi), std::invalid_argument);
  CHECK_THROWS_AS(calib::central_jacobian(f, {2.5, 1.3}, {0.01, 0.01}, lo, hi), std::invalid_argument);
  CHECK_THROWS_AS(calib::central_jacobian(f, {0.8, 1.3}, {0.01, 5.0}, lo, hi), std::invalid_argument);
  const calib::BatchFn short_batch = [](const std::vector<std::vector<double>>& pts) {
    return std::vector<std::vector<double>>(pts.size() - 1, std::vector<double>{1.0});
  };
  CHECK_THROWS_AS(calib::central_jacobian(short_batch, {0.8, 1.3}, {0.01, 0.01}, lo, hi),
                  std::invalid_argument);
  const calib::BatchFn nan_batch = [](const std::vector<std::vector<double>>& pts) {
    return std::vector<std::vector<double>>(pts.size(), std::vector<double>{std::nan("")});
  };
  CHECK_THROWS_AS(calib::central_jacobian(nan_batch, {0.8, 1.3}, {0.01, 0.01}, lo, hi),
                  std::invalid_argument);
}
