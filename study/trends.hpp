// The paper's findings (DESIGN.md "What the paper found", items 1-4) as individual checkable
// statements, each decided on the study's own complete cases. Cases that differ only in the seed are
// replicates of one condition: a statement compares pairs of conditions that differ in one factor
// (rolling resistance RF, shear rate, normal stress) and match in every other factor and sweep axis, on
// the replicates' means; or it checks single conditions.
//
// Noise: a difference counts only when it exceeds max(the rule's tolerance, 2 x the noise of that
// difference), where the noise of a difference of means is sqrt(s_a²/n_a + s_b²/n_b) with s the
// sample standard deviation over a condition's seeds (a condition with one seed takes the pooled s of
// that quantity over the conditions that have replicates). Each pair then agrees (beyond noise in the
// paper's direction), contradicts (beyond noise the other way) or is within noise. Without replicates
// anywhere the noise is unknown (the rule says so) and only the tolerance applies.
// Verdict: agrees (every pair agrees), disagrees (every pair contradicts), within noise (every pair is),
// mixed (anything else), not applicable (the study lacks the cases).
#pragma once

#include <string>
#include <vector>

#include "study/report_data.hpp"

namespace study {

enum class Verdict { agrees, disagrees, mixed, within_noise, not_applicable };
std::string to_string(Verdict v);

struct TrendResult {
  std::string finding;    // DESIGN.md item number ("1" .. "4")
  std::string statement;  // e.g. "RF raises peak q at 200 kPa"
  std::string rule;       // how the verdict is decided
  Verdict verdict = Verdict::not_applicable;
  std::string evidence;  // the compared values and case ids
};

// Tolerances of the verdicts.
struct TrendTolerances {
  double strength_rel = 0.02;    // q: a difference must exceed 2 % of the reference value
  double rate_peak_rel = 0.10;   // "rate changes peak q little": |HR - LR| <= 10 % of LR
  double peak_gamma_lo = 0.005;  // "LR peak near 1 % gamma": 0.5 % <= gamma at peak <= 2 %
  double peak_gamma_hi = 0.02;
  double stiffness_gamma = 0.005;  // secant stiffness of q from the start to gamma = 0.5 %
  double drop_abs = 0.01;          // post-peak drop (peak - residual)/peak: difference > 0.01
  double vol_abs = 1e-4;           // eps_v: differences (and "contracts") beyond 1e-4
  double porosity_abs = 5e-4;      // porosity differences beyond 5e-4
  double cn_abs = 0.01;            // CN differences beyond 0.01
  double early_gamma = 0.05;       // "delayed": compared at gamma = min(0.05, half the shorter run)
};

// Where the seed-to-seed noise comes from when every case of the study has one seed: another study of
// replicates (e.g. the 60 degree sector's three packings per case for the full ring's single runs). A
// condition takes the sample standard deviation of the source's condition of the same id, or, without
// one, the source's pooled standard deviation of that quantity (over its conditions with two or more
// seeds). `label` names it in the rules (e.g. its directory).
struct NoiseSource {
  const StudyData* study = nullptr;
  std::string label;
};

std::vector<TrendResult> evaluate_trends(const StudyData& s, const TrendTolerances& tol = {},
                                         const NoiseSource& noise = {});

// The replicate statistics of the study's conditions (complete cases grouped as the trends group them):
// per condition its id (the case id without "-s<seed>"), the number of seeds, and per metric the mean
// and the sample standard deviation (NaN with one seed).
struct ConditionStats {
  std::string id;
  int seeds = 0;
  std::vector<double> mean, sd;  // in the order of the metrics asked for
};
std::vector<ConditionStats> condition_stats(const StudyData& s, const std::vector<std::string>& metrics);

// The pooled seed-to-seed standard deviation of each metric over the conditions with two or more seeds:
// sqrt(sum (n - 1) s² / sum (n - 1)); NaN where no condition has replicates.
std::vector<double> pooled_sd(const StudyData& s, const std::vector<std::string>& metrics);

}  // namespace study
