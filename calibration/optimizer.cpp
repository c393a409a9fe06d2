#include "calibration/optimizer.hpp"

#include <algorithm>
#include <cmath>
#include <nlopt.hpp>
#include <stdexcept>
#include <utility>

#include "calibration/halton.hpp"

namespace calib {

namespace {

const std::vector<std::pair<std::string, nlopt::algorithm>> kAlgorithms{
    {"bobyqa", nlopt::LN_BOBYQA},     {"neldermead", nlopt::LN_NELDERMEAD}, {"cobyla", nlopt::LN_COBYLA},
    {"direct_l", nlopt::GN_DIRECT_L}, {"crs2", nlopt::GN_CRS2_LM},
};

bool is_global(nlopt::algorithm a) {
  return a == nlopt::GN_DIRECT_L || a == nlopt::GN_CRS2_LM;
}

std::string reason(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS:
      return "success";
    case nlopt::STOPVAL_REACHED:
      return "stopval reached";
    case nlopt::FTOL_REACHED:
      return "ftol reached";
    case nlopt::XTOL_REACHED:
      return "xtol reached";
    case nlopt::MAXEVAL_REACHED:
      return "maxeval reached";
    case nlopt::MAXTIME_REACHED:
      return "maxtime reached";
    default:
      return "failure (" + std::to_string(static_cast<int>(r)) + ")";
  }
}

OptimizerResult run_once(const Objective& f, std::vector<double> x0, const std::vector<double>& lo,
                         const std::vector<double>& hi, const OptimizerOptions& opt, nlopt::algorithm algo,
                         int max_evals) {
  const unsigned n = static_cast<unsigned>(x0.size());
  nlopt::opt o(algo, n);
  o.set_lower_bounds(lo);
  o.set_upper_bounds(hi);
  o.set_maxeval(max_evals);
  if (opt.xtol_rel > 0) o.set_xtol_rel(opt.xtol_rel);
  if (opt.xtol_abs > 0) o.set_xtol_abs(opt.xtol_abs);
  if (opt.ftol_abs > 0) o.set_ftol_abs(opt.ftol_abs);
  if (opt.max_seconds > 0) o.set_maxtime(opt.max_seconds);
  if (!is_global(algo)) {
    std::vector<double> step = opt.initial_step;
    if (step.empty())
      for (unsigned k = 0; k < n; ++k) step.push_back(0.1 * (hi[k] - lo[k]));
    o.set_initial_step(step);
  }
  OptimizerResult res;
  auto thunk = [](unsigned, const double* x, double*, void* data) -> double {
    auto* p = static_cast<std::pair<const Objective*, OptimizerResult*>*>(data);
    ++p->second->evaluations;
    return (*p->first)(std::vector<double>(x, x + p->second->x.size()));
  };
  res.x = x0;
  std::pair<const Objective*, OptimizerResult*> data{&f, &res};
  o.set_min_objective(thunk, &data);
  double fmin = 0.0;
  try {
    res.termination = reason(o.optimize(x0, fmin));
  } catch (const nlopt::roundoff_limited&) {
    res.termination = "roundoff limited";
  }
  res.x = x0;
  res.f = fmin;
  return res;
}

}  // namespace

std::vector<std::string> algorithm_names() {
  std::vector<std::string> n;
  for (const auto& [k, v] : kAlgorithms) n.push_back(k);
  return n;
}

OptimizerResult minimize(const Objective& f, std::vector<double> x0, const std::vector<double>& lower,
                         const std::vector<double>& upper, const OptimizerOptions& opt) {
  const auto it = std::find_if(kAlgorithms.begin(), kAlgorithms.end(),
                               [&](const auto& p) { return p.first == opt.algorithm; });
  if (it == kAlgorithms.end()) throw std::invalid_argument("unknown algorithm '" + opt.algorithm + "'");
  if (x0.size() != lower.size() || x0.size() != upper.size() || x0.empty())
    throw std::invalid_argument("minimize: x0, lower and upper must have the same, non-zero size");
  for (std::size_t k = 0; k < x0.size(); ++k) {
    if (!(lower[k] < upper[k])) throw std::invalid_argument("minimize: lower bound not below upper bound");
    x0[k] = std::clamp(x0[k], lower[k], upper[k]);
  }
  if (is_global(it->second)) nlopt::srand(opt.seed);
  const int starts = is_global(it->second) ? 1 : std::max(1, opt.starts);
  OptimizerResult best;
  int used = 0;
  for (int s = 0; s < starts; ++s) {
    std::vector<double> start = x0;
    if (s > 0)
      for (std::size_t k = 0; k < x0.size(); ++k)
        start[k] = lower[k] + (upper[k] - lower[k]) * halton_coordinate(s, k);
    const int budget = std::max(1, (opt.max_evaluations - used) / (starts - s));
    OptimizerResult r = run_once(f, start, lower, upper, opt, it->second, budget);
    used += r.evaluations;
    if (s == 0 || r.f < best.f) best = r;
  }
  best.evaluations = used;
  return best;
}

}  // namespace calib
