// The paper's findings (DESIGN.md "What the paper found", items 1-4) as individual checkable
// statements, each decided on the study's own complete cases. A statement compares pairs of cases
// that differ in one factor (rolling resistance RF, shear rate, normal stress) and match in every
// other factor and every other sweep axis (e.g. the seed); or it checks single cases.
// Verdict: agrees (every pair agrees), disagrees (none does), mixed (some do), not applicable (the
// study lacks the cases). Tolerances (below) keep differences within noise from counting as a trend.
#pragma once

#include <string>
#include <vector>

#include "study/report_data.hpp"

namespace study {

enum class Verdict { agrees, disagrees, mixed, not_applicable };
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

std::vector<TrendResult> evaluate_trends(const StudyData& s, const TrendTolerances& tol = {});

}  // namespace study
