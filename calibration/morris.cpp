#include "calibration/morris.hpp"

#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>

namespace calib {

namespace {

// Uniform integer in [0, n) by rejection (unbiased): std::uniform_int_distribution is implementation-defined,
// this is not, so designs are reproducible across standard libraries.
std::uint64_t uniform_below(std::mt19937_64& rng, std::uint64_t n) {
  const std::uint64_t max = std::numeric_limits<std::uint64_t>::max();
  const std::uint64_t limit =
      max - (max % n + 1) % n;  // accept draws <= limit: (limit + 1) is a multiple of n
  std::uint64_t v = rng();
  while (v > limit) v = rng();
  return v % n;
}

void check_options(int k, const MorrisOptions& opt) {
  if (k < 1) throw std::invalid_argument("morris: need at least one factor (k = " + std::to_string(k) + ")");
  if (opt.trajectories < 1)
    throw std::invalid_argument(
        "morris: need at least one trajectory (trajectories = " + std::to_string(opt.trajectories) + ")");
  morris_delta(opt.levels);  // throws on bad levels
}

}  // namespace

double morris_delta(int levels) {
  if (levels < 2) throw std::invalid_argument("morris: levels must be >= 2, got " + std::to_string(levels));
  if (levels % 2 != 0)
    throw std::invalid_argument(
        "morris: levels must be even (Delta = p/(2(p-1)) is off the grid otherwise), got " +
        std::to_string(levels));
  return levels / (2.0 * (levels - 1));
}

std::vector<std::vector<double>> morris_design(int k, const MorrisOptions& opt) {
  check_options(k, opt);
  const int p = opt.levels;
  const int jump = p / 2;  // Delta in grid levels
  const double step = 1.0 / (p - 1);
  std::mt19937_64 rng(opt.seed);
  std::vector<std::vector<double>> design;
  design.reserve(static_cast<std::size_t>(opt.trajectories) * (k + 1));
  std::vector<int> level(k), dir(k), order(k);
  for (int t = 0; t < opt.trajectories; ++t) {
    // draws per trajectory, in this order: k base levels, k directions, k-1 for the shuffle of the factors
    for (int j = 0; j < k; ++j)
      level[j] = static_cast<int>(uniform_below(rng, static_cast<std::uint64_t>(jump)));
    for (int j = 0; j < k; ++j) dir[j] = uniform_below(rng, 2) == 0 ? 1 : -1;
    std::iota(order.begin(), order.end(), 0);
    for (int i = k - 1; i > 0; --i)
      std::swap(order[i], order[uniform_below(rng, static_cast<std::uint64_t>(i) + 1)]);
    // start on the low end of a factor's move when it steps up, on the high end when it steps down
    for (int j = 0; j < k; ++j)
      if (dir[j] < 0) level[j] += jump;
    // grid values as level/(p-1) from integers: every value is exactly the grid's
    auto point = [&] {
      std::vector<double> u(k);
      for (int j = 0; j < k; ++j) u[j] = level[j] * step;
      return u;
    };
    design.push_back(point());
    for (int s = 0; s < k; ++s) {
      level[order[s]] += dir[order[s]] * jump;
      design.push_back(point());
    }
  }
  return design;
}

MorrisResult morris_analyze(const std::vector<std::vector<double>>& design, const std::vector<double>& y,
                            int k, const MorrisOptions& opt) {
  check_options(k, opt);
  const double delta = morris_delta(opt.levels);
  const std::size_t rows = static_cast<std::size_t>(opt.trajectories) * (k + 1);
  if (design.size() != rows)
    throw std::invalid_argument("morris_analyze: design has " + std::to_string(design.size()) +
                                " rows, expected trajectories*(k+1) = " + std::to_string(rows));
  if (y.size() != rows)
    throw std::invalid_argument("morris_analyze: " + std::to_string(y.size()) + " outputs for " +
                                std::to_string(rows) + " design rows");
  for (std::size_t i = 0; i < rows; ++i) {
    if (design[i].size() != static_cast<std::size_t>(k))
      throw std::invalid_argument("morris_analyze: design row " + std::to_string(i) + " has " +
                                  std::to_string(design[i].size()) +
                                  " values, expected k = " + std::to_string(k));
    if (!std::isfinite(y[i]))
      throw std::invalid_argument("morris_analyze: output " + std::to_string(i) + " is not finite");
  }

  // ee[j][t]: elementary effect of factor j in trajectory t
  const int r = opt.trajectories;
  std::vector<std::vector<double>> ee(k, std::vector<double>(r));
  const double tol = 1e-9;
  for (int t = 0; t < r; ++t) {
    std::vector<bool> moved(k, false);
    for (int s = 0; s < k; ++s) {
      const std::size_t a = static_cast<std::size_t>(t) * (k + 1) + s, b = a + 1;
      int changed = -1;
      for (int j = 0; j < k; ++j) {
        if (std::abs(design[b][j] - design[a][j]) <= tol) continue;
        if (changed >= 0)
          throw std::invalid_argument("morris_analyze: rows " + std::to_string(a) + " and " +
                                      std::to_string(b) + " differ in more than one factor");
        changed = j;
      }
      if (changed < 0)
        throw std::invalid_argument("morris_analyze: rows " + std::to_string(a) + " and " +
                                    std::to_string(b) + " are equal");
      const double d = design[b][changed] - design[a][changed];
      if (std::abs(std::abs(d) - delta) > tol)
        throw std::invalid_argument("morris_analyze: step between rows " + std::to_string(a) + " and " +
                                    std::to_string(b) + " is " + std::to_string(d) + ", not +-Delta = " +
                                    std::to_string(delta) + " (levels = " + std::to_string(opt.levels) + ")");
      if (moved[changed])
        throw std::invalid_argument("morris_analyze: factor " + std::to_string(changed) +
                                    " moves twice in trajectory " + std::to_string(t));
      moved[changed] = true;
      ee[changed][t] = (y[b] - y[a]) / (d > 0 ? delta : -delta);
    }
  }

  MorrisResult res;
  res.trajectories = r;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int j = 0; j < k; ++j) {
    double sum = 0, sum_abs = 0;
    for (double e : ee[j]) {
      sum += e;
      sum_abs += std::abs(e);
    }
    const double mu = sum / r, mu_star = sum_abs / r;
    double ss = 0, ss_abs = 0;  // two-pass sums of squared deviations
    for (double e : ee[j]) {
      ss += (e - mu) * (e - mu);
      ss_abs += (std::abs(e) - mu_star) * (std::abs(e) - mu_star);
    }
    res.mu.push_back(mu);
    res.mu_star.push_back(mu_star);
    res.sigma.push_back(r > 1 ? std::sqrt(ss / (r - 1)) : nan);
    res.mu_star_se.push_back(r > 1 ? std::sqrt(ss_abs / (r - 1)) / std::sqrt(static_cast<double>(r)) : nan);
  }
  return res;
}

std::vector<double> scale_to_bounds(const std::vector<double>& u, const std::vector<double>& lo,
                                    const std::vector<double>& hi) {
  if (lo.size() != u.size() || hi.size() != u.size())
    throw std::invalid_argument("scale_to_bounds: point has " + std::to_string(u.size()) +
                                " values, bounds " + std::to_string(lo.size()) + " and " +
                                std::to_string(hi.size()));
  std::vector<double> x(u.size());
  for (std::size_t j = 0; j < u.size(); ++j) {
    if (!(lo[j] <= hi[j]))
      throw std::invalid_argument("scale_to_bounds: lower bound above upper bound for factor " +
                                  std::to_string(j));
    x[j] = lo[j] + u[j] * (hi[j] - lo[j]);
  }
  return x;
}

}  // namespace calib
