#include "calibration/surrogate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <nlopt.hpp>
#include <numeric>
#include <random>
#include <stdexcept>

#include "calibration/halton.hpp"

namespace calib {

namespace {

// Portable random numbers: std::mt19937_64 is specified bit for bit; the distributions are our own
// (the standard library's are not specified), so a seed gives the same draws everywhere.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : g_(seed) {}
  double uniform() { return static_cast<double>(g_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = 0;
    do u1 = uniform();
    while (u1 <= 0.0);
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * M_PI * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * M_PI * u2);
  }
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(uniform() * static_cast<double>(n)); }

 private:
  std::mt19937_64 g_;
  bool has_spare_ = false;
  double spare_ = 0;
};

double distance2(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t k = 0; k < a.size(); ++k) s += (a[k] - b[k]) * (a[k] - b[k]);
  return s;
}

bool finite_row(const std::vector<double>& row) {
  return std::all_of(row.begin(), row.end(), [](double v) { return std::isfinite(v); });
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(pos);
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v.back();
}

}  // namespace

std::vector<std::vector<double>> maximin_lhs(int n, int d, unsigned seed, int tries) {
  if (n < 1 || d < 1) throw std::invalid_argument("maximin_lhs: n and d must be >= 1");
  Rng rng(seed);
  std::vector<std::vector<double>> best;
  double best_min = -1;
  for (int t = 0; t < std::max(1, tries); ++t) {
    std::vector<std::vector<double>> pts(static_cast<std::size_t>(n),
                                         std::vector<double>(static_cast<std::size_t>(d)));
    for (int k = 0; k < d; ++k) {
      std::vector<int> perm(static_cast<std::size_t>(n));
      std::iota(perm.begin(), perm.end(), 0);
      for (std::size_t i = perm.size(); i > 1; --i) std::swap(perm[i - 1], perm[rng.below(i)]);
      for (int i = 0; i < n; ++i)
        pts[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)] =
            (perm[static_cast<std::size_t>(i)] + rng.uniform()) / n;
    }
    double dmin = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < pts.size(); ++i)
      for (std::size_t j = 0; j < i; ++j) dmin = std::min(dmin, distance2(pts[i], pts[j]));
    if (dmin > best_min) {
      best_min = dmin;
      best = pts;
    }
  }
  return best;
}

namespace {
// The coordinates of u that a target's GP sees.
std::vector<double> project(const std::vector<double>& u, const std::vector<int>& inputs) {
  if (inputs.empty()) return u;
  std::vector<double> x;
  for (int k : inputs) x.push_back(u[static_cast<std::size_t>(k)]);
  return x;
}
}  // namespace

GpPrediction SurrogateModel::predict(std::size_t i, const std::vector<double>& u) const {
  return gps[i].predict(project(u, targets[i].inputs));
}

double SurrogateModel::mean_J(const std::vector<double>& u) const {
  double J = 0;
  for (std::size_t i = 0; i < gps.size(); ++i) {
    const double r = (predict(i, u).mean - targets[i].value) / sigma_eff[i];
    J += r * r;
  }
  return J;
}

double SurrogateModel::expected_J(const std::vector<double>& u) const {
  double J = 0;
  for (std::size_t i = 0; i < gps.size(); ++i) {
    const GpPrediction p = predict(i, u);
    const double r = p.mean - targets[i].value;
    J += (r * r + p.sd * p.sd) / (sigma_eff[i] * sigma_eff[i]);
  }
  return J;
}

double SurrogateModel::log_likelihood(const std::vector<double>& u) const {
  double ll = 0;
  for (std::size_t i = 0; i < gps.size(); ++i) {
    const GpPrediction p = predict(i, u);
    const double v = sigma_eff[i] * sigma_eff[i] + p.sd * p.sd;
    const double r = p.mean - targets[i].value;
    ll -= 0.5 * (r * r / v + std::log(v));
  }
  return ll;
}

double SurrogateModel::expected_improvement(const std::vector<double>& u, double J_ref,
                                            const std::vector<std::vector<double>>& z) const {
  std::vector<GpPrediction> p;
  for (std::size_t i = 0; i < gps.size(); ++i) p.push_back(predict(i, u));
  double sum = 0;
  for (const auto& zs : z) {
    double J = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double r = (p[i].mean + p[i].sd * zs[i] - targets[i].value) / sigma_eff[i];
      J += r * r;
    }
    sum += std::max(0.0, J_ref - J);
  }
  return z.empty() ? 0.0 : sum / static_cast<double>(z.size());
}

SurrogateModel fit_surrogate(const std::vector<std::vector<double>>& points,
                             const std::vector<std::vector<double>>& metrics,
                             const std::vector<SurrogateTarget>& targets) {
  std::vector<std::vector<double>> X, Y;
  for (std::size_t j = 0; j < points.size(); ++j)
    if (metrics[j].size() == targets.size() && finite_row(metrics[j])) {
      X.push_back(points[j]);
      Y.push_back(metrics[j]);
    }
  if (X.size() < 3)
    throw std::runtime_error("the surrogate needs at least 3 evaluated points whose every case finished; " +
                             std::to_string(X.size()) + " did");
  SurrogateModel m;
  m.targets = targets;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    std::vector<double> y;
    std::vector<std::vector<double>> Xi;
    for (std::size_t j = 0; j < Y.size(); ++j) {
      y.push_back(Y[j][i]);
      Xi.push_back(project(X[j], targets[i].inputs));
    }
    m.gps.push_back(GaussianProcess::fit(Xi, y));
    const double sn = m.gps.back().noise_sd();
    m.sigma_eff.push_back(std::sqrt(targets[i].sigma * targets[i].sigma + sn * sn));
  }
  return m;
}

std::vector<double> minimise_on_unit_cube(const std::function<double(const std::vector<double>&)>& f, int d,
                                          int candidates, int polish) {
  const auto D = static_cast<std::size_t>(d);
  std::vector<std::pair<double, std::vector<double>>> c;
  for (int j = 1; j <= candidates; ++j) {
    std::vector<double> u(D);
    for (std::size_t k = 0; k < D; ++k) u[k] = halton_coordinate(j, k);
    c.emplace_back(f(u), u);
  }
  std::stable_sort(c.begin(), c.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<double> best = c.front().second;
  double best_f = c.front().first;
  using Fn = std::function<double(const std::vector<double>&)>;
  for (int s = 0; s < std::min<int>(polish, static_cast<int>(c.size())); ++s) {
    nlopt::opt o(nlopt::LN_BOBYQA, static_cast<unsigned>(d));
    o.set_lower_bounds(std::vector<double>(D, 0.0));
    o.set_upper_bounds(std::vector<double>(D, 1.0));
    o.set_maxeval(100 * d + 50);
    o.set_xtol_abs(1e-7);
    o.set_initial_step(std::vector<double>(D, 0.02));
    o.set_min_objective(
        [](unsigned n, const double* x, double*, void* p) -> double {
          return (*static_cast<const Fn*>(p))(std::vector<double>(x, x + n));
        },
        const_cast<Fn*>(&f));
    std::vector<double> u = c[static_cast<std::size_t>(s)].second;
    double fu = c[static_cast<std::size_t>(s)].first;
    try {
      o.optimize(u, fu);
    } catch (const nlopt::roundoff_limited&) {
      fu = f(u);
    }
    if (fu < best_f) {
      best_f = fu;
      best = u;
    }
  }
  return best;
}

void sample_posterior(const SurrogateModel& m, const std::vector<double>& u0, const SurrogateOptions& opt,
                      SurrogateResult& r) {
  const std::size_t d = u0.size();
  Rng rng(opt.seed * 7919u + 17u);
  std::vector<double> step(d, 0.05), x = u0;
  double ll = m.log_likelihood(x);
  std::vector<std::vector<double>> chain;
  int accepted = 0, window_acc = 0, window = 0;
  const int total = opt.mcmc_burn_in + opt.mcmc_samples;
  for (int it = 0; it < total; ++it) {
    std::vector<double> y = x;
    for (std::size_t k = 0; k < d; ++k) {
      double v = x[k] + step[k] * rng.normal();
      for (int guard = 0; guard < 8 && (v < 0 || v > 1); ++guard) v = v < 0 ? -v : 2.0 - v;  // reflect
      y[k] = std::clamp(v, 0.0, 1.0);
    }
    const double lly = m.log_likelihood(y);
    const bool accept = std::log(std::max(rng.uniform(), 1e-300)) < lly - ll;
    if (accept) {
      x = y;
      ll = lly;
    }
    if (it < opt.mcmc_burn_in) {  // adapt the step towards 20-40 % acceptance
      window_acc += accept;
      if (++window == 200) {
        const double a = window_acc / 200.0;
        for (double& s : step) s = std::clamp(s * (a > 0.4 ? 1.4 : (a < 0.2 ? 0.7 : 1.0)), 1e-5, 0.5);
        window = window_acc = 0;
      }
    } else {
      accepted += accept;
      chain.push_back(x);
    }
  }
  r.acceptance = chain.empty() ? 0.0 : static_cast<double>(accepted) / static_cast<double>(chain.size());
  r.post_mean.assign(d, 0.0);
  r.post_sd.assign(d, 0.0);
  r.ci_lo.assign(d, 0.0);
  r.ci_hi.assign(d, 0.0);
  r.post_correlation = Eigen::MatrixXd::Identity(static_cast<Eigen::Index>(d), static_cast<Eigen::Index>(d));
  if (chain.size() < 2) return;
  const double n = static_cast<double>(chain.size());
  for (const auto& s : chain)
    for (std::size_t k = 0; k < d; ++k) r.post_mean[k] += s[k] / n;
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(d), static_cast<Eigen::Index>(d));
  for (const auto& s : chain)
    for (std::size_t a = 0; a < d; ++a)
      for (std::size_t b = 0; b < d; ++b)
        cov(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)) +=
            (s[a] - r.post_mean[a]) * (s[b] - r.post_mean[b]) / (n - 1);
  for (std::size_t k = 0; k < d; ++k) {
    r.post_sd[k] = std::sqrt(cov(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(k)));
    std::vector<double> col;
    for (const auto& s : chain) col.push_back(s[k]);
    r.ci_lo[k] = quantile(col, 0.025);
    r.ci_hi[k] = quantile(col, 0.975);
  }
  for (std::size_t a = 0; a < d; ++a)
    for (std::size_t b = 0; b < d; ++b)
      if (r.post_sd[a] > 0 && r.post_sd[b] > 0)
        r.post_correlation(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)) =
            cov(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)) / (r.post_sd[a] * r.post_sd[b]);
  const std::size_t stride = std::max<std::size_t>(1, chain.size() / 2000);
  r.samples.clear();
  for (std::size_t j = 0; j < chain.size(); j += stride) r.samples.push_back(chain[j]);
}

namespace {
// The answer of a fitted surrogate: E[J] and every metric at its optimum (r.u_best, found here unless
// keep_optimum), the fitted noise, and the posterior.
}  // namespace

std::vector<std::vector<double>> response_swing(const SurrogateModel& m, const std::vector<double>& u,
                                                int steps) {
  std::vector<std::vector<double>> sw(m.gps.size(), std::vector<double>(u.size(), 0.0));
  for (std::size_t k = 0; k < u.size(); ++k)
    for (std::size_t i = 0; i < m.gps.size(); ++i) {
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      std::vector<double> x = u;
      for (int j = 0; j <= steps; ++j) {
        x[k] = static_cast<double>(j) / static_cast<double>(steps);
        const double y = m.predict(i, x).mean;
        lo = std::min(lo, y);
        hi = std::max(hi, y);
      }
      sw[i][k] = hi - lo;
    }
  return sw;
}

std::vector<MorrisResult> surrogate_morris(const SurrogateModel& m, int d, int trajectories) {
  MorrisOptions mo;
  mo.trajectories = trajectories;
  mo.seed = 20261224u;  // fixed: the same surrogate gives the same screening
  const auto design = morris_design(d, mo);
  std::vector<MorrisResult> out;
  for (std::size_t i = 0; i < m.gps.size(); ++i) {
    std::vector<double> y;
    y.reserve(design.size());
    for (const auto& u : design) y.push_back(m.predict(i, u).mean);
    out.push_back(morris_analyze(design, y, d, mo));
  }
  return out;
}

namespace {

void finish_surrogate(const SurrogateModel& m, const SurrogateOptions& opt, SurrogateResult& r) {
  r.J_pred = m.expected_J(r.u_best);
  r.y_pred.clear();
  r.y_sd.clear();
  r.noise_sd.clear();
  r.sigma_eff.clear();
  for (std::size_t i = 0; i < m.gps.size(); ++i) {
    const GpPrediction p = m.predict(i, r.u_best);
    r.y_pred.push_back(p.mean);
    r.y_sd.push_back(p.sd);
    r.noise_sd.push_back(m.gps[i].noise_sd());
    r.sigma_eff.push_back(m.sigma_eff[i]);
  }
  r.length_scales_first = m.gps.front().length_scales();
  r.swing = response_swing(m, r.u_best);
  r.morris = surrogate_morris(m, static_cast<int>(r.u_best.size()));
  sample_posterior(m, r.u_best, opt, r);
}
}  // namespace

std::vector<SurrogateTarget> space_mapped_targets(const std::vector<SurrogateTarget>& targets,
                                                  const std::vector<double>& y_coarse,
                                                  const std::vector<double>& y_fine,
                                                  const std::vector<double>& bias_sd) {
  if (y_coarse.size() != targets.size() || y_fine.size() != targets.size() ||
      bias_sd.size() != targets.size())
    throw std::invalid_argument("space_mapped_targets: one coarse value, fine value and bias sd per target");
  std::vector<SurrogateTarget> out = targets;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double b = y_fine[i] - y_coarse[i];
    if (!std::isfinite(b) || !std::isfinite(bias_sd[i]))
      throw std::invalid_argument("space_mapped_targets: target " + std::to_string(i) +
                                  " has no finite bias (a failed case?)");
    out[i].value = targets[i].value - b;
    out[i].sigma = std::sqrt(targets[i].sigma * targets[i].sigma + bias_sd[i] * bias_sd[i]);
  }
  return out;
}

void surrogate_refit(SurrogateResult& r, const std::vector<SurrogateTarget>& targets,
                     const SurrogateOptions& opt) {
  if (r.points.empty()) throw std::invalid_argument("surrogate_refit: no points");
  const SurrogateModel m = fit_surrogate(r.points, r.metrics, targets);
  const int d = static_cast<int>(r.points.front().size());
  r.u_best = minimise_on_unit_cube([&](const std::vector<double>& u) { return m.expected_J(u); }, d);
  finish_surrogate(m, opt, r);
}

SurrogateResult surrogate_calibrate(const MetricBatchFn& model, const std::vector<SurrogateTarget>& targets,
                                    int d, const SurrogateOptions& opt) {
  if (d < 1 || targets.empty())
    throw std::invalid_argument("surrogate_calibrate: no parameters or no targets");
  SurrogateResult r;
  const int n0 =
      std::min(opt.max_evaluations, opt.initial_points > 0 ? opt.initial_points : std::max(5 * d, 6));
  auto run = [&](const std::vector<std::vector<double>>& pts) {
    const auto rows = model(pts);
    if (rows.size() != pts.size())
      throw std::runtime_error("surrogate_calibrate: the model returned the wrong count");
    for (std::size_t j = 0; j < pts.size(); ++j) {
      r.points.push_back(pts[j]);
      r.metrics.push_back(rows[j]);
    }
  };
  run(maximin_lhs(n0, d, opt.seed));
  r.design_points = n0;
  Rng zr(opt.seed * 104729u + 3u);
  std::vector<std::vector<double>> z(static_cast<std::size_t>(std::max(1, opt.mc_draws)),
                                     std::vector<double>(targets.size()));
  for (auto& row : z)
    for (double& v : row) v = zr.normal();
  SurrogateModel m;
  for (;;) {
    m = fit_surrogate(r.points, r.metrics, targets);
    r.u_best = minimise_on_unit_cube([&](const std::vector<double>& u) { return m.expected_J(u); }, d);
    SurrogateRound round;
    round.evaluations = static_cast<int>(r.points.size());
    round.J_pred = m.expected_J(r.u_best);
    double noise4 = 0;
    for (std::size_t i = 0; i < targets.size(); ++i) {
      const double q = m.gps[i].noise_sd() / m.sigma_eff[i];
      noise4 += q * q * q * q;
    }
    round.threshold = std::max(opt.ei_floor, opt.ei_stop * std::sqrt(2.0 * noise4));
    if (static_cast<int>(r.points.size()) >= opt.max_evaluations) {
      r.rounds.push_back(round);
      r.termination = "evaluation budget spent";
      break;
    }
    double J_ref = m.mean_J(r.u_best);
    for (std::size_t j = 0; j < r.points.size(); ++j)
      if (finite_row(r.metrics[j])) J_ref = std::min(J_ref, m.mean_J(r.points[j]));
    const auto negEI = [&](const std::vector<double>& u) { return -m.expected_improvement(u, J_ref, z); };
    std::vector<std::vector<double>> infill{minimise_on_unit_cube(negEI, d, 1000, 3)};
    round.ei = -negEI(infill[0]);
    r.rounds.push_back(round);
    if (round.ei < round.threshold) {
      const double rr = opt.verify_radius * opt.verify_radius;
      bool simulated = false;
      for (std::size_t j = 0; j < r.points.size() && !simulated; ++j)
        simulated = finite_row(r.metrics[j]) && distance2(r.points[j], r.u_best) <= rr;
      if (simulated) {
        r.termination = "expected improvement below the noise";
        break;
      }
      // the prediction is unchecked: simulate the optimum (and, with a batch, the largest EI beside it)
      infill.insert(infill.begin(), r.u_best);
      if (opt.batch < 2 || distance2(infill[0], infill[1]) < 0.05 * 0.05) infill.resize(1);
      infill.resize(std::min<std::size_t>(
          infill.size(), static_cast<std::size_t>(opt.max_evaluations - static_cast<int>(r.points.size()))));
      r.rounds.back().verify = true;
      run(infill);
      continue;
    }
    // more points per round: the next-best EI candidates (a Halton set), each at least 0.05 from every
    // point chosen before it
    const int want = std::min(opt.batch, opt.max_evaluations - static_cast<int>(r.points.size()));
    if (want > 1) {
      std::vector<std::pair<double, std::vector<double>>> cand;
      for (int j = 1; j <= 1000; ++j) {
        std::vector<double> u(static_cast<std::size_t>(d));
        for (std::size_t k = 0; k < u.size(); ++k) u[k] = halton_coordinate(j, k);
        cand.emplace_back(-negEI(u), u);
      }
      std::stable_sort(cand.begin(), cand.end(),
                       [](const auto& x, const auto& y) { return x.first > y.first; });
      for (const auto& [ei, u] : cand) {
        if (static_cast<int>(infill.size()) >= want || ei < round.threshold) break;
        bool far = true;
        for (const auto& c : infill) far = far && distance2(u, c) >= 0.05 * 0.05;
        if (far) infill.push_back(u);
      }
    }
    run(infill);
  }
  finish_surrogate(m, opt, r);
  return r;
}

}  // namespace calib
