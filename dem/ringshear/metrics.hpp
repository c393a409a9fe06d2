// Metrics of one run, computed from its time series (DESIGN.md "Metrics of one run"):
// peak q and gamma at peak, residual q = mean over gamma >= gamma_end - residual_window, the same for
// tau (bottom torque) and tau/sigma_n, eps_v at peak and at the end, final porosity and CN, the sigma_n
// band after the first 1 % of gamma, the mean inertial number.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "dem/ringshear/measure.hpp"

namespace dem::ringshear {

struct Metrics {
  std::vector<std::pair<std::string, double>> values;  // named, in a fixed order
  double get(const std::string& name) const;
};

Metrics compute_metrics(const std::vector<Sample>& series, double residual_window);

// Names of the metric columns, in order (without computing anything).
std::vector<std::string> metric_names();

}  // namespace dem::ringshear
