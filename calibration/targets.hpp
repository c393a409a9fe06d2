// Calibration targets: one CSV row per target value (format in targets/README.md).
//
//   normal_stress_kPa,shear_rate_deg_per_s,specimen,metric,value,sigma,weight,source
//   200,52.8,RF,peak_q_kPa,95.1,4.8,,"ringshear quick study at Table 1 (commit ..., command ...)"
//
// `specimen` is RF (rolling resistance: mu_r from the base config or the free parameter) or SP (ideal
// spheres: mu_r = 0). `metric` is a column of the case metrics (dem/ringshear/metrics.hpp);
// `gamma_at_peak` is accepted for gamma_at_peak_q. Either `sigma` (the value's standard deviation, in
// its unit) or `weight` (1/sigma²) must be given; `weight` and `source` columns are optional. Lines
// starting with '#' are comments. Every error names the file, the line and the column.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace calib {

// The specimen of a target case: RF (rolling resistance: mu_r from the base config or the free parameter)
// or SP (ideal spheres, mu_r = 0); the targets file's words, and the suffix of the case label.
enum class SpecimenKind { RF, SP };
inline constexpr std::array<std::pair<std::string_view, SpecimenKind>, 2> kSpecimenNames{{
    {"RF", SpecimenKind::RF},
    {"SP", SpecimenKind::SP},
}};
std::string to_string(SpecimenKind k);

struct TargetCase {
  double normal_stress_kPa = 0;
  double shear_rate_deg_per_s = 0;
  SpecimenKind specimen = SpecimenKind::RF;
  std::string label() const;  // paper nomenclature: HR-200-RF (LR/HR by the paper's two rates, else the rate)
  bool operator==(const TargetCase&) const = default;
};

struct Target {
  TargetCase c;
  std::string metric;  // canonical metric name
  double value = 0;
  double sigma = 0;  // > 0
  std::string source;
  int line = 0;  // in the targets file
};

struct TargetSet {
  std::string file;
  std::vector<Target> targets;
  std::vector<TargetCase> cases() const;  // distinct cases, in order of first appearance
};

// Throws common::InputError (file, line, column, reason) on a malformed file.
TargetSet read_targets(const std::string& path);

// The targets of the cases named by `labels` (TargetCase::label(), e.g. "HR-200-RF"); all of them when
// `labels` is empty. `left_out` gets the labels of the other cases. A label that names no case of the
// file, or a label given twice, throws common::InputError(origin, line, "cases", ...) listing the cases.
TargetSet select_cases(const TargetSet& all, const std::vector<std::string>& labels,
                       const std::string& origin, int line, std::vector<std::string>* left_out = nullptr);

// Metric names a target may use (the case metrics plus aliases), and the canonical name of one ("" if
// unknown).
std::vector<std::string> target_metric_names();
std::string canonical_metric(const std::string& name);

}  // namespace calib
