// Surrogate-based calibration (issue #12), in unit coordinates over the parameter bounds. Pure math: the
// model is a batch callback (the calibrator runs DEM cases behind it).
//
//  1. A space-filling design: a maximin Latin hypercube (the best of many random ones, fixed seed).
//  2. A Gaussian process (gp.hpp) per metric; its fitted nugget is that metric's noise sigma_noise,i.
//  3. The objective on the surrogate, with sigma_eff,i² = sigma_i² + sigma_noise,i²:
//       E[J](u) = sum_i ((mu_i(u) - t_i)² + s_i(u)²) / sigma_eff,i²
//     (mu_i, s_i: the GP's mean and sd of the noise-free metric).
//  4. Infill: the point of largest expected improvement of J over the best predicted J at an evaluated
//     point, EI(u) = E[max(J_ref - J(u), 0)] over the GPs' joint predictive (Monte Carlo with fixed draws),
//     until EI < ei_stop x the noise sd of J at the optimum, sqrt(2 sum sigma_noise,i⁴ / sigma_eff,i⁴)
//     (with a floor of ei_floor), or the evaluation budget is spent.
//  5. The answer: the minimiser of E[J] on the surrogate. The posterior of the parameters (uniform prior
//     over the bounds) from the likelihood t_i ~ N(mu_i(u), sigma_eff,i² + s_i(u)²), sampled with a
//     random-walk Metropolis chain (step adapted in the burn-in, reflected at the bounds, fixed seed):
//     mean, sd and 95 % credible interval of every parameter.
// Everything is deterministic: the same model outputs give the same points, bitwise.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "calibration/gp.hpp"
#include "calibration/morris.hpp"

namespace calib {

struct SurrogateOptions {
  int initial_points = 0;    // design size; 0: max(5 d, 6)
  int max_evaluations = 40;  // design + infill
  int batch = 1;             // infill points per round (the k best EI maxima, kept apart by 0.05)
  double ei_stop = 1.0;      // stop when EI < ei_stop x noise sd of J ...
  double ei_floor = 1e-3;    // ... or below this absolute value,
  // ... but only once the surrogate's optimum has been simulated (a point within verify_radius of it, in
  // unit coordinates); until then the optimum itself is the next infill point. A design of a few points
  // per parameter can model J smoothly and wrongly, with a large nugget that makes every expected
  // improvement small: the stop then trusts a prediction no simulation has checked.
  double verify_radius = 0.02;
  unsigned seed = 1;
  int mc_draws = 256;  // Monte Carlo draws of the GPs for the expected improvement
  int mcmc_samples = 20000;
  int mcmc_burn_in = 4000;
};

struct SurrogateTarget {
  double value = 0, sigma = 1;  // t_i and its (target) sigma_i
  // The parameters the metric can depend on (by index; empty: all). Its GP sees only these, so that it
  // cannot fit the packing noise as a trend in a parameter the case does not have (an SP case's mu_r).
  std::vector<int> inputs;
};

// Metrics at each point (unit coordinates): one row per point, one value per target, NaN where a point
// failed (the whole point is then left out of the surrogate).
using MetricBatchFn =
    std::function<std::vector<std::vector<double>>(const std::vector<std::vector<double>>&)>;

struct SurrogateRound {
  int evaluations = 0;   // model evaluations so far
  double ei = 0;         // the largest expected improvement found this round
  double threshold = 0;  // the stop threshold this round
  double J_pred = 0;     // E[J] at the surrogate optimum after this round
  bool verify = false;   // the expected improvement was below the threshold, but the optimum had not
                         // been simulated: this round simulates it (SurrogateOptions::verify_radius)
};

struct SurrogateResult {
  std::vector<std::vector<double>> points;   // every evaluated point, unit coordinates, in order
  std::vector<std::vector<double>> metrics;  // their rows
  int design_points = 0;
  std::vector<SurrogateRound> rounds;
  std::string termination;           // "expected improvement below the noise" | "evaluation budget spent"
  std::vector<double> u_best;        // minimiser of E[J] on the final surrogate
  double J_pred = 0;                 // E[J] there
  std::vector<double> y_pred, y_sd;  // per metric at u_best (GP mean and sd)
  std::vector<double> noise_sd, sigma_eff;  // per metric: the GP's nugget, sqrt(sigma² + noise²)
  std::vector<double> length_scales_first;  // of the first metric's GP (diagnostics)
  // what identifies what: per metric per parameter, how far the GP mean moves when that parameter alone
  // crosses its range through u_best (response_swing), in the metric's units
  std::vector<std::vector<double>> swing;
  // and globally: Morris screening of every metric's GP mean over the whole box (surrogate_morris), per
  // metric, elementary effects in the metric's units per unit of each parameter's range
  std::vector<MorrisResult> morris;
  // posterior (unit coordinates)
  std::vector<std::vector<double>> samples;  // thinned chain (at most 2000 samples)
  std::vector<double> post_mean, post_sd, ci_lo, ci_hi;
  Eigen::MatrixXd post_correlation;
  double acceptance = 0;
};

// Maximin Latin hypercube of n points in [0, 1]^d (best of `tries` random ones by their smallest pairwise
// distance), deterministic in seed.
std::vector<std::vector<double>> maximin_lhs(int n, int d, unsigned seed, int tries = 200);

// The surrogate quantities at a point, for a set of fitted GPs and targets.
struct SurrogateModel {
  std::vector<GaussianProcess> gps;
  std::vector<SurrogateTarget> targets;
  std::vector<double> sigma_eff;  // per metric
  // Metric i's GP at the point u of the whole parameter space (its inputs taken from u).
  GpPrediction predict(std::size_t i, const std::vector<double>& u) const;
  double expected_J(const std::vector<double>& u) const;
  double mean_J(const std::vector<double>& u) const;  // sum (mu_i - t_i)² / sigma_eff,i²
  double log_likelihood(const std::vector<double>& u) const;
  // EI over J_ref with standard normal draws z (draws x metrics)
  double expected_improvement(const std::vector<double>& u, double J_ref,
                              const std::vector<std::vector<double>>& z) const;
};

// The swing of every metric's GP mean along each parameter through u: max - min of the mean as parameter k
// alone goes over [0, 1] in `steps` equal steps, the others held at u. Metrics x parameters, in the metrics'
// units. Divided by a target's sigma it says how many sigma the whole range of k moves that target: alone,
// the target pins k to about (range) x sigma / swing (for a monotone response).
std::vector<std::vector<double>> response_swing(const SurrogateModel& m, const std::vector<double>& u,
                                                int steps = 51);

// Morris screening of every metric's GP mean over [0, 1]^d (no model evaluation: the surrogate is cheap, so
// many trajectories): per metric, mu* and sigma of the elementary effects in the metric's units per unit of
// the (scaled) range. Where the swing looks along one line through a point, this averages over the box.
inline constexpr int kSurrogateMorrisTrajectories = 200;
std::vector<MorrisResult> surrogate_morris(const SurrogateModel& m, int d,
                                           int trajectories = kSurrogateMorrisTrajectories);

// Fits one GP per metric to the rows without NaN. Throws std::runtime_error with fewer than 3 such rows.
SurrogateModel fit_surrogate(const std::vector<std::vector<double>>& points,
                             const std::vector<std::vector<double>>& metrics,
                             const std::vector<SurrogateTarget>& targets);

// Minimises f over [0, 1]^d: the best of a Halton candidate set, polished with BOBYQA from the best few.
std::vector<double> minimise_on_unit_cube(const std::function<double(const std::vector<double>&)>& f, int d,
                                          int candidates = 2000, int polish = 4);

// The whole procedure (design, infill, optimum, posterior). d >= 1 parameters.
SurrogateResult surrogate_calibrate(const MetricBatchFn& model, const std::vector<SurrogateTarget>& targets,
                                    int d, const SurrogateOptions& opt = {});

// Refits the surrogate of a finished run on its points with other targets (their sigma widened by the
// packing noise measured on replicates, say): a new optimum, its predictions and the posterior; no model
// evaluation. The rounds and the termination are kept.
void surrogate_refit(SurrogateResult& r, const std::vector<SurrogateTarget>& targets,
                     const SurrogateOptions& opt = {});

// Output space mapping (Bandler et al. 2004; Koziel, Bandler & Madsen 2006): when the searched model (the
// "coarse" one: an angular sector, say) differs from the model the targets describe (the "fine" one: the
// full ring) by a bias, b_i = y_fine,i - y_coarse,i measured at one point (the search's optimum, the same
// packings in both), the coarse model's optimum against the shifted targets t_i - b_i is the fine
// model's to first order (exactly for a bias that does not depend on the parameters). b_i carries the
// packing noise of both measurements: its sd `bias_sd` (per target) widens sigma_i in quadrature. The
// metrics the surrogate models do not change, so a refit (surrogate_refit) needs no new simulation.
std::vector<SurrogateTarget> space_mapped_targets(const std::vector<SurrogateTarget>& targets,
                                                  const std::vector<double>& y_coarse,
                                                  const std::vector<double>& y_fine,
                                                  const std::vector<double>& bias_sd);

// Posterior sampling alone, on a fitted surrogate (used by surrogate_calibrate).
void sample_posterior(const SurrogateModel& m, const std::vector<double>& u0, const SurrogateOptions& opt,
                      SurrogateResult& r);

}  // namespace calib
