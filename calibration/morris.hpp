// Morris elementary effects (screening) in SALib's convention: r random one-at-a-time trajectories in the
// unit cube [0,1]^k on a p-level grid (Morris 1991), EE measured in unit-cube scale. Pure math: the caller
// maps the rows to physical parameters (scale_to_bounds), runs the model and passes the outputs back.
#pragma once

#include <cstdint>
#include <vector>

namespace calib {

struct MorrisOptions {
  int levels = 4;         // p: grid values 0, 1/(p-1), ..., 1; must be even (Delta then lies on the grid)
  int trajectories = 10;  // r
  std::uint64_t seed = 1;
};

// Step of every move, Delta = p/(2(p-1)) (2/3 for p = 4). Throws std::invalid_argument for p < 2 or odd p.
double morris_delta(int levels);

// r trajectories of k+1 points each: rows t*(k+1) .. t*(k+1)+k belong to trajectory t. Consecutive points of
// a trajectory differ in exactly one coordinate by +-Delta and every factor moves once per trajectory.
// Construction (Morris 1991, as SALib): a random base point x* on the grid with x* + Delta <= 1, a random
// direction per factor (+1: start at x*_j and step up; -1: start at x*_j + Delta and step down) and a random
// order of the factors. Random numbers come from std::mt19937_64 with an own unbiased integer mapping, so a
// seed gives the same design with every standard library.
std::vector<std::vector<double>> morris_design(int k, const MorrisOptions& opt);

struct MorrisResult {
  std::vector<double> mu;          // mean of EE_j
  std::vector<double> mu_star;     // mean of |EE_j|
  std::vector<double> sigma;       // sample standard deviation (n-1) of EE_j; NaN for r = 1
  std::vector<double> mu_star_se;  // standard error of mu*: sd(|EE_j|)/sqrt(r); NaN for r = 1
  int trajectories = 0;
};

// y[i] = model output at design row i. EE_j = (y(after) - y(before)) / (+-Delta) in unit-cube scale (NOT
// divided by the physical step: multiply by 1/(hi_j - lo_j) for physical units). The design must have
// opt.trajectories * (k+1) rows of k values with the structure above (each step is checked); throws
// std::invalid_argument on bad sizes or structure and on non-finite outputs.
MorrisResult morris_analyze(const std::vector<std::vector<double>>& design, const std::vector<double>& y,
                            int k, const MorrisOptions& opt);

// Maps a unit-cube point to the box [lo, hi]: x_j = lo_j + u_j (hi_j - lo_j).
std::vector<double> scale_to_bounds(const std::vector<double>& u, const std::vector<double>& lo,
                                    const std::vector<double>& hi);

}  // namespace calib
