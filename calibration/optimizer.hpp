// The NLopt wrapper of the calibrator: bounded minimisation of f(x) with a named algorithm, stopping on
// evaluations, tolerances or time; optional multi-start. Knows nothing of DEM: the calibrator passes the
// objective (issue #5 builds the DEM objective on it).
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace calib {

struct OptimizerOptions {
  std::string algorithm = "bobyqa";  // bobyqa, neldermead, cobyla (local); direct_l, crs2 (global)
  int max_evaluations = 200;
  double xtol_rel = 1e-6;            // relative change of x between steps
  double xtol_abs = 0.0;             // absolute change of every x_i between steps (0: off)
  double ftol_abs = 0.0;             // absolute change of f between steps (0: off)
  double max_seconds = 0.0;          // 0: no limit
  std::vector<double> initial_step;  // per parameter; empty: 10 % of each bound range (local methods)
  int starts = 1;     // > 1: multi-start from a fixed quasi-random set of points (local methods)
  unsigned seed = 1;  // for stochastic global methods (crs2)
};

struct OptimizerResult {
  std::vector<double> x;
  double f = 0.0;
  int evaluations = 0;
  std::string termination;  // NLopt's reason: "xtol reached", "maxeval reached", ...
};

using Objective = std::function<double(const std::vector<double>&)>;

// Throws std::invalid_argument for an unknown algorithm or inconsistent bounds.
OptimizerResult minimize(const Objective& f, std::vector<double> x0, const std::vector<double>& lower,
                         const std::vector<double>& upper, const OptimizerOptions& opt);

std::vector<std::string> algorithm_names();

}  // namespace calib
