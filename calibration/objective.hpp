// The calibration objective J(p) = sum_i ((y_i(p) - t_i) / sigma_i)², evaluated through the study
// runner: every target case of a batch of parameter sets is one case of a study plan, run in parallel
// (threads or MPI ranks), cached by its resolved config (a rerun, or a killed calibration restarted,
// recomputes nothing that finished; a case cut off mid-shear resumes from its checkpoint).
//
// Common random numbers (Settings::packing): every parameter set starts from the same deposited bed
// ("deposit", the default: each consolidates it at its own friction, as the paper's protocol does) or
// shears the same prepared specimen ("specimen": the friction switches when shear starts). Only
// friction coefficients (contact.*.mu, mu_r) can be fixed for the preparation; free keys that change
// the packing itself (stiffness, particle size, ...) cannot share it: each parameter set then prepares
// its own, and the notes (and the report) say so.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "calibration/purpose.hpp"
#include "calibration/setup.hpp"
#include "calibration/targets.hpp"
#include "dem/ringshear/config.hpp"
#include "study/runner.hpp"
#include "study/sweep.hpp"

namespace calib {

struct Evaluation {
  int index = 0;  // 1-based, in order of request
  Purpose purpose = Purpose::optimise;
  int seed_offset = 0;    // packing: case.seed = base seed + seed_offset
  std::vector<double> p;  // parameter values (physical units of the keys)
  std::vector<double> y;  // per target (NaN where the case failed)
  double J = 0;           // objective (kFailedJ when a case failed)
  bool ok = true;
  std::string failure;
  double wall_s = 0;                  // wall-clock of the batch this evaluation was part of, shared evenly
  int simulations = 0;                // cases run (not cached) for this evaluation
  int cached = 0;                     // cases found finished
  std::vector<std::string> case_ids;  // per target case (its first packing's, when packings > 1)
  int case_runs = 0;                  // case directories this evaluation needs (target cases x packings)
};

// J of an evaluation with a failed case: large and finite, so the optimiser moves away.
constexpr double kFailedJ = 1e12;

class Evaluator {
 public:
  // Builds the reference cases (base + set + target case, no free parameters) and checks that every
  // target case can be expressed; throws InputError naming the targets file and line otherwise.
  Evaluator(Settings s, TargetSet targets, study::RunOptions run, bool mpi);

  // The seed offsets of the packings an evaluation at seed_offset averages over (settings' packings):
  // seed_offset * packings + j for j < packings.
  std::vector<int> packing_offsets(int seed_offset) const;

  // The resolved config of target case c at parameters p and packing seed_offset (check: with
  // Settings::check_set on top, as the check evaluation runs it).
  dem::ringshear::RingShearConfig case_config(std::size_t c, const std::vector<double>& p, int seed_offset,
                                              bool check = false) const;

  // Evaluates a batch (all its cases run together). Appends to history() and rewrites evaluations.csv.
  std::vector<Evaluation> evaluate(const std::vector<std::vector<double>>& ps, Purpose purpose,
                                   int seed_offset = 0);
  // Same, one set of parameters per seed offset (the replicate packings at one point).
  std::vector<Evaluation> evaluate_seeds(const std::vector<double>& p, const std::vector<int>& seed_offsets,
                                         Purpose purpose);

  const Settings& settings() const { return s_; }
  const TargetSet& targets() const { return t_; }
  const std::vector<TargetCase>& cases() const { return cases_; }
  const std::vector<Evaluation>& history() const { return history_; }
  std::vector<double> base_values() const;                   // the free keys' values in the base config
  std::vector<std::string> notes() const { return notes_; }  // choices made, for the report
  int simulations() const { return sims_; }
  double wall_s() const { return wall_; }
  std::function<void(const std::string&)> log;  // one line per evaluation
  bool write_files = true;                      // false on MPI ranks other than 0

 private:
  // check: Settings::check_set on top (Purpose::check)
  dem::ringshear::Overrides case_overrides(std::size_t c, const std::vector<double>& p, int seed_offset,
                                           bool check = false) const;
  std::vector<Evaluation> run_batch(const std::vector<std::pair<std::vector<double>, int>>& points,
                                    Purpose purpose);
  void write_csv() const;
  Settings s_;
  TargetSet t_;
  std::vector<TargetCase> cases_;
  std::vector<dem::ringshear::RingShearConfig> reference_;  // per case, at the base values
  std::vector<std::vector<double>> reference_free_;         // per case, the free keys' values there
  study::RunOptions run_;
  bool mpi_ = false;
  std::vector<Evaluation> history_;
  std::vector<std::string> notes_;
  int sims_ = 0;
  double wall_ = 0;
};

}  // namespace calib
