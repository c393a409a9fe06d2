// Morris elementary effects: the design's structure, exact effects of a linear function, and the Ishigami
// reference values of VALIDATION.md section 4.3 (4 levels, Delta = 2/3, EE in unit-cube scale as SALib).
#include "calibration/morris.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

namespace {

const double kPi = 3.14159265358979323846;

// Checks every trajectory: k+1 rows, each step moves one factor by exactly +-Delta, all values on the
// p-level grid, every factor moved exactly once.
void check_structure(const std::vector<std::vector<double>>& d, int k, const calib::MorrisOptions& o) {
  const double delta = o.levels / (2.0 * (o.levels - 1));
  REQUIRE(d.size() == static_cast<std::size_t>(o.trajectories) * (k + 1));
  for (const auto& row : d) {
    REQUIRE(row.size() == static_cast<std::size_t>(k));
    for (double u : row) {
      CHECK(u >= 0.0);
      CHECK(u <= 1.0);
      CHECK(std::abs(u * (o.levels - 1) - std::round(u * (o.levels - 1))) < 1e-12);
    }
  }
  for (int t = 0; t < o.trajectories; ++t) {
    std::vector<int> moves(k, 0);
    for (int s = 0; s < k; ++s) {
      const auto& a = d[t * (k + 1) + s];
      const auto& b = d[t * (k + 1) + s + 1];
      int changed = 0;
      for (int j = 0; j < k; ++j)
        if (a[j] != b[j]) {
          ++changed;
          ++moves[j];
          CHECK(std::abs(std::abs(b[j] - a[j]) - delta) < 1e-12);
        }
      CHECK(changed == 1);
    }
    for (int j = 0; j < k; ++j) CHECK(moves[j] == 1);
  }
}

double ishigami(const std::vector<double>& x) {
  return std::sin(x[0]) + 7.0 * std::sin(x[1]) * std::sin(x[1]) + 0.1 * std::pow(x[2], 4) * std::sin(x[0]);
}

}  // namespace

TEST_CASE("Morris design: one factor per step by Delta, on the grid, each factor once per trajectory",
          "[calibration][morris]") {
  calib::MorrisOptions o;
  o.levels = 4;
  o.trajectories = 200;
  o.seed = 42;
  CHECK(calib::morris_delta(4) == Approx(2.0 / 3.0).margin(1e-15));
  const auto d = calib::morris_design(5, o);
  check_structure(d, 5, o);

  // every factor starts at each of the 4 levels in some trajectory, and both directions occur
  for (int j = 0; j < 5; ++j) {
    std::vector<int> seen(4, 0);
    for (int t = 0; t < o.trajectories; ++t) ++seen[static_cast<int>(std::lround(d[t * 6][j] * 3))];
    for (int c : seen) CHECK(c > 0);
  }

  // other level counts: Delta = 1 for p = 2, 3/5 for p = 6
  for (int p : {2, 6}) {
    calib::MorrisOptions q = o;
    q.levels = p;
    q.trajectories = 30;
    check_structure(calib::morris_design(3, q), 3, q);
  }
  // a single factor: trajectories of two points
  calib::MorrisOptions one = o;
  one.trajectories = 5;
  check_structure(calib::morris_design(1, one), 1, one);
}

TEST_CASE("Morris design is deterministic for a seed", "[calibration][morris]") {
  calib::MorrisOptions o;
  o.trajectories = 20;
  o.seed = 7;
  const auto a = calib::morris_design(4, o), b = calib::morris_design(4, o);
  CHECK(a == b);
  o.seed = 8;
  CHECK(calib::morris_design(4, o) != a);
}

TEST_CASE("Morris on a linear function: mu* = |c|, mu = c, sigma = 0", "[calibration][morris]") {
  const std::vector<double> c{2.5, -1.25, 0.0, 7.0};
  calib::MorrisOptions o;
  o.trajectories = 25;
  o.seed = 3;
  const auto d = calib::morris_design(4, o);
  std::vector<double> y;
  for (const auto& u : d) {
    double s = 0.3;
    for (int j = 0; j < 4; ++j) s += c[j] * u[j];
    y.push_back(s);
  }
  const auto r = calib::morris_analyze(d, y, 4, o);
  CHECK(r.trajectories == 25);
  for (int j = 0; j < 4; ++j) {
    CHECK(r.mu_star[j] == Approx(std::abs(c[j])).margin(1e-12));
    CHECK(r.mu[j] == Approx(c[j]).margin(1e-12));
    CHECK(r.sigma[j] < 1e-12);
    CHECK(r.mu_star_se[j] < 1e-12);
  }
}

TEST_CASE("Morris on Ishigami (VALIDATION.md 4.3): mu*_2 = 7.875 exactly, mu*_1, mu*_3 within 3 SE",
          "[calibration][morris]") {
  calib::MorrisOptions o;
  o.levels = 4;
  o.trajectories = 1000;
  o.seed = 1;
  const auto d = calib::morris_design(3, o);
  const std::vector<double> lo(3, -kPi), hi(3, kPi);
  std::vector<double> y;
  for (const auto& u : d) y.push_back(ishigami(calib::scale_to_bounds(u, lo, hi)));
  const auto r = calib::morris_analyze(d, y, 3, o);
  const double sqrt_r = std::sqrt(1000.0);
  INFO("mu* = " << r.mu_star[0] << ", " << r.mu_star[1] << ", " << r.mu_star[2]
                << "; se = " << r.mu_star_se[0] << ", " << r.mu_star_se[1] << ", " << r.mu_star_se[2]
                << "; mu = " << r.mu[0] << ", " << r.mu[1] << ", " << r.mu[2] << "; sigma = " << r.sigma[0]
                << ", " << r.sigma[1] << ", " << r.sigma[2]);

  // x2: every |EE| = 7 * 0.75 / (2/3)
  CHECK(std::abs(r.mu_star[1] - 7.875) < 1e-9);
  CHECK(r.mu_star_se[1] < 1e-9);
  CHECK(std::abs(r.mu[1]) < 4 * r.sigma[1] / sqrt_r);
  CHECK(r.sigma[1] == Approx(7.875).epsilon(0.02));  // EE_2 = +-7.875 with balanced signs

  // x1: EE_1 = 1.29904 (1 + 0.1 x3^4) > 0, balanced value 7.70405; the spread of |EE| is about 6.25
  CHECK(r.mu[0] == r.mu_star[0]);
  CHECK(std::abs(r.mu_star[0] - 7.70405) < 3 * r.mu_star_se[0]);
  CHECK(r.mu_star_se[0] == Approx(6.25 / sqrt_r).epsilon(0.05));

  // x3: |EE| = 12.4976 when x1 = +-pi/3, 0 when x1 = +-pi; balanced 6.2488
  CHECK(std::abs(r.mu_star[2] - 6.2488) < 3 * r.mu_star_se[2]);
  CHECK(r.mu_star_se[2] == Approx(6.25 / sqrt_r).epsilon(0.05));
  CHECK(std::abs(r.mu[2]) < 4 * r.sigma[2] / sqrt_r);
}

TEST_CASE("scale_to_bounds maps the unit cube onto the box", "[calibration][morris]") {
  const auto x = calib::scale_to_bounds({0.0, 0.5, 1.0}, {-1.0, 2.0, 0.0}, {1.0, 4.0, 10.0});
  CHECK(x == std::vector<double>{-1.0, 3.0, 10.0});
  CHECK_THROWS_AS(calib::scale_to_bounds({0.5}, {0.0, 0.0}, {1.0, 1.0}), std::invalid_argument);
  CHECK_THROWS_AS(calib::scale_to_bounds({0.5}, {1.0}, {0.0}), std::invalid_argument);
}

TEST_CASE("Morris rejects bad options, sizes, structure and non-finite outputs", "[calibration][morris]") {
  calib::MorrisOptions o;
  o.trajectories = 3;
  o.levels = 1;
  CHECK_THROWS_AS(calib::morris_design(2, o), std::invalid_argument);
  o.levels = 3;  // odd: Delta = 3/4 is off the grid {0, 1/2, 1}
  CHECK_THROWS_AS(calib::morris_design(2, o), std::invalid_argument);
  o.levels = 4;
  CHECK_THROWS_AS(calib::morris_design(0, o), std::invalid_argument);
  o.trajectories = 0;
  CHECK_THROWS_AS(calib::morris_design(2, o), std::invalid_argument);
  o.trajectories = 3;

  const auto d = calib::morris_design(2, o);
  const std::vector<double> y(d.size(), 1.0);
  CHECK_NOTHROW(calib::morris_analyze(d, y, 2, o));
  CHECK_THROWS_AS(calib::morris_analyze(d, std::vector<double>(d.size() - 1, 1.0), 2, o),
                  std::invalid_argument);
  CHECK_THROWS_AS(calib::morris_analyze(d, y, 3, o), std::invalid_argument);  // wrong k
  auto y_nan = y;
  y_nan[4] = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS(calib::morris_analyze(d, y_nan, 2, o), std::invalid_argument);
  auto y_inf = y;
  y_inf[0] = std::numeric_limits<double>::infinity();
  CHECK_THROWS_AS(calib::morris_analyze(d, y_inf, 2, o), std::invalid_argument);

  calib::MorrisOptions six = o;
  six.levels = 6;  // Delta = 0.6: the 4-level design's steps of 2/3 do not match
  CHECK_THROWS_AS(calib::morris_analyze(d, y, 2, six), std::invalid_argument);
  calib::MorrisOptions more = o;
  more.trajectories = 4;
  CHECK_THROWS_AS(calib::morris_analyze(d, y, 2, more), std::invalid_argument);

  auto two_moves = d;  // second point differs from the first in both factors
  two_moves[1] = {1.0 - d[0][0], 1.0 - d[0][1]};
  CHECK_THROWS_AS(calib::morris_analyze(two_moves, y, 2, o), std::invalid_argument);
  auto no_move = d;
  no_move[1] = d[0];
  CHECK_THROWS_AS(calib::morris_analyze(no_move, y, 2, o), std::invalid_argument);
}
