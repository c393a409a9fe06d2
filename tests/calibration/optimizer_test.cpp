// The NLopt wrapper on functions with known minima (VALIDATION.md section 5): |x - x*| < 1e-4 and
// |f - f*| < 1e-6 for the local methods; the global methods find the basin of the global minimum.
#include "calibration/optimizer.hpp"

#include <catch2/catch.hpp>
#include <cmath>

namespace {
double rosenbrock(const std::vector<double>& x) {
  return 100.0 * (x[1] - x[0] * x[0]) * (x[1] - x[0] * x[0]) + (1.0 - x[0]) * (1.0 - x[0]);
}
double branin(const std::vector<double>& x) {
  const double pi = 3.14159265358979323846;
  const double b = 5.1 / (4 * pi * pi), c = 5 / pi, t = 1 / (8 * pi);
  const double u = x[1] - b * x[0] * x[0] + c * x[0] - 6;
  return u * u + 10 * (1 - t) * std::cos(x[0]) + 10;
}
double himmelblau(const std::vector<double>& x) {
  const double a = x[0] * x[0] + x[1] - 11, b = x[0] + x[1] * x[1] - 7;
  return a * a + b * b;
}
}  // namespace

TEST_CASE("BOBYQA finds the Rosenbrock minimum from (-1.2, 1)", "[calibration][optimizer]") {
  calib::OptimizerOptions o;
  o.max_evaluations = 2000;
  o.xtol_rel = 1e-10;
  const auto r = calib::minimize(rosenbrock, {-1.2, 1.0}, {-5, -5}, {5, 5}, o);
  INFO(r.termination << " after " << r.evaluations << " evaluations");
  CHECK(std::abs(r.x[0] - 1.0) < 1e-4);
  CHECK(std::abs(r.x[1] - 1.0) < 1e-4);
  CHECK(r.f < 1e-6);
  CHECK(r.evaluations <= 2000);
}

TEST_CASE("Nelder-Mead finds a Himmelblau minimum (f = 0 at (3, 2))", "[calibration][optimizer]") {
  calib::OptimizerOptions o;
  o.algorithm = "neldermead";
  o.max_evaluations = 2000;
  o.xtol_rel = 1e-10;
  const auto r = calib::minimize(himmelblau, {2.5, 2.5}, {-5, -5}, {5, 5}, o);
  CHECK(std::abs(r.x[0] - 3.0) < 1e-4);
  CHECK(std::abs(r.x[1] - 2.0) < 1e-4);
  CHECK(r.f < 1e-6);
}

TEST_CASE("Branin: DIRECT-L then BOBYQA reach f* = 0.397887 at one of its three minima",
          "[calibration][optimizer]") {
  calib::OptimizerOptions g;
  g.algorithm = "direct_l";
  g.max_evaluations = 400;
  const auto coarse = calib::minimize(branin, {2.5, 7.5}, {-5, 0}, {10, 15}, g);
  CHECK(coarse.f < 0.397887 + 0.05);  // in the basin of a global minimum
  calib::OptimizerOptions l;
  l.max_evaluations = 500;
  l.xtol_rel = 1e-10;
  const auto r = calib::minimize(branin, coarse.x, {-5, 0}, {10, 15}, l);
  CHECK(std::abs(r.f - 0.397887) < 1e-6);
  const double pi = 3.14159265358979323846;
  const double d =
      std::min({std::hypot(r.x[0] + pi, r.x[1] - 12.275), std::hypot(r.x[0] - pi, r.x[1] - 2.275),
                std::hypot(r.x[0] - 9.42478, r.x[1] - 2.475)});
  CHECK(d < 1e-4);
}

TEST_CASE("multi-start and bad input", "[calibration][optimizer]") {
  calib::OptimizerOptions o;
  o.starts = 4;
  o.max_evaluations = 800;
  const auto r = calib::minimize(branin, {10, 15}, {-5, 0}, {10, 15}, o);
  CHECK(std::abs(r.f - 0.397887) < 1e-6);
  CHECK(r.evaluations <= 800);
  o.algorithm = "simplex";
  CHECK_THROWS_AS(calib::minimize(branin, {0, 0}, {-5, 0}, {10, 15}, o), std::invalid_argument);
  o.algorithm = "bobyqa";
  CHECK_THROWS_AS(calib::minimize(branin, {0, 0}, {10, 0}, {-5, 15}, o), std::invalid_argument);
}
