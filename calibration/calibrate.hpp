// The calibration procedure: optimise J(p) from the start (NLopt, in unit coordinates over the bounds),
// then at the optimum the noise of every metric from replicate packings, local sensitivities by central
// differences, the Gauss-Newton covariance and its warnings, and, on request, Morris screening over the
// bounds. Every simulation goes through the Evaluator (cached, parallel, resumable).
#pragma once

#include <Eigen/Dense>
#include <limits>
#include <string>
#include <vector>

#include "calibration/morris.hpp"
#include "calibration/objective.hpp"
#include "calibration/sensitivity.hpp"
#include "calibration/surrogate.hpp"

namespace calib {

struct CalibrationResult {
  std::vector<double> start, best;
  double J_start = 0, J_best = 0;
  std::string termination;
  int optimiser_evaluations = 0;
  int restarts = 0;                                  // local restarts from a better central-difference point
  int best_index = 0;                                // evaluation index of the best point
  std::vector<std::string> start_cases, best_cases;  // case ids (per target case) of the start and the best
  // at the optimum (empty when sensitivity = none)
  std::vector<double> y_best;  // per target
  // a synthetic recovery (every free parameter has a truth): the evaluation at the truth, on the fit's own
  // packing (J NaN and y empty when not made or failed)
  double J_truth = std::numeric_limits<double>::quiet_NaN();
  int truth_index = 0;
  std::vector<double> y_truth;  // per target
  // the check (Settings::check_set): the best point simulated again under those settings, on its own
  // packings (J NaN and y empty when not asked for or failed)
  double J_check = std::numeric_limits<double>::quiet_NaN();
  int check_index = 0;
  std::vector<double> y_check;  // per target
  // space mapping (Settings::check_correct): the bias b = y_check - y_best and its sd per target, the
  // shifted targets, the mapped optimum (empty when not made) and its metrics in the check's geometry
  std::vector<double> bias, bias_sd;
  std::vector<SurrogateTarget> mapped_targets;
  std::vector<double> p_mapped;
  double J_mapped = std::numeric_limits<double>::quiet_NaN();
  int mapped_index = 0;
  std::vector<double> y_mapped;
  Noise noise;                  // per target, over the replicate packings
  Eigen::MatrixXd jacobian;     // targets x parameters, physical units
  std::vector<double> fd_step;  // per parameter
  std::vector<bool> one_sided;
  Eigen::MatrixXd sensitivity;      // normalised: dy/dp * p/y
  Eigen::MatrixXd step_over_noise;  // |J h| / noise sd per entry: > 2 means the step is above the noise
  Uncertainty uncertainty;          // with sigma_eff = sqrt(sigma_target² + noise²)
  std::vector<double> sigma_eff;
  std::vector<std::string> warnings;
  // Morris (sensitivity = morris): per output (J first, then every target) per parameter
  std::vector<std::string> morris_outputs;
  std::vector<MorrisResult> morris;
  int morris_trajectories = 0;
  double wall_s = 0;
  int simulations = 0;
  // Evaluations of the optimiser (and the start) whose every case finished. 0: there is no best point
  // (best is the start, J_best NaN) and the calibration failed.
  int successful_evaluations = 0;
  // algorithm = surrogate: the design, rounds, surrogate optimum and posterior (unit coordinates; the
  // tables convert to the parameters' units)
  bool surrogate = false;
  SurrogateResult sur;
};

CalibrationResult run_calibration(Evaluator& ev);

// Writes the result tables into dir (parameters.csv, fit.csv, sensitivity.csv, correlation.csv,
// morris.csv, result.csv), atomically.
void write_result_tables(const Evaluator& ev, const CalibrationResult& r, const std::string& dir);

}  // namespace calib
