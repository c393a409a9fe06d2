// Internal to the calibration report (report.cpp assembles it): the data of a calibration directory as
// the report sees it, the sections, each returning its Markdown text, and the figures that the study
// plotting layer cannot draw (log-scale objective, bar charts).
#pragma once

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "calibration/evaluations.hpp"
#include "dem/common/csv.hpp"
#include "study/plots.hpp"

namespace calib::report_detail {

// The report's section headings ("## 1. Summary", ...), in order.
const std::vector<std::string>& section_headings();

struct Param {
  std::string key, name;
  double lo, hi, start, best, std_error;                    // NaN where unknown
  double truth = std::numeric_limits<double>::quiet_NaN();  // a synthetic recovery's known answer
};

// A calibration directory (see calibrate.hpp and objective.hpp for the writers).
struct CalibData {
  std::string dir, name;
  common::KeyValues meta;     // calibration.csv (repeated keys `set` and `note`)
  common::KeyValues result;   // result.csv
  EvaluationsTable evals;     // evaluations.csv (its free keys and its outputs "LABEL:metric")
  std::vector<Param> params;  // parameters.csv, else the free keys without bounds
  bool have_params = false;
  common::CsvTable fit, sens, corr, morris;  // empty when the file is absent
  bool have_fit = false, have_sens = false, have_corr = false, have_morris = false;
  // algorithm = surrogate (calibrate.cpp write_result_tables)
  common::CsvTable posterior, samples, rounds, sur_metrics, sur_ident;
  bool have_posterior = false;
  bool have_warnings_file = false;
  std::vector<std::string> calib_warnings;  // warnings.txt, one per non-empty line
  // totals over the case directories (every invocation, killed ones too): finished cases, the sum of their
  // shear wall times, and the preparation wall time of each distinct specimen once
  int cases_complete = 0;
  double shear_wall_s = 0, prep_wall_s = 0;

  std::vector<std::string> all(const std::string& key) const;  // every value of a repeated meta key
  std::string sensitivity() const { return meta.get("sensitivity", "?"); }
  // The optimiser's evaluations (purpose start or optimise), row indices into evals.
  std::vector<std::size_t> optimiser_rows() const;
};

// Throws std::runtime_error naming the file when calibration.csv, evaluations.csv or result.csv is
// missing or unreadable; other problems become lines in `warnings`.
CalibData load_calibration(const std::string& dir, std::vector<std::string>& warnings);

struct BarChart {
  std::string file, title, xlabel, ylabel;
  std::vector<std::string> categories;      // groups along x
  std::vector<std::string> series;          // one bar per series in each group
  std::vector<std::vector<double>> values;  // values[series][category]; NaN: no bar
};
std::string bar_script(const BarChart& b, const std::string& svg_path);
// The study layer's script of `f` with a logarithmic y axis (every panel).
std::string log_y_script(const study::Figure& f, const std::string& svg_path);

struct Context {
  const CalibData& data;
  const study::Plotter& plotter;
  std::vector<std::string>& warnings;
};

std::string section_summary(const CalibData& d);     // 1 (with the title)
std::string section_objective(const Context& c);     // 2: J and parameters against the evaluation
std::string section_parameters(const CalibData& d);  // 3
// 3, continued, for algorithm = surrogate: its rounds, the noise it fitted per metric, the posterior
// (credible intervals next to the Gauss-Newton errors) and a pairwise plot of the posterior samples
std::string section_posterior(const Context& c);
std::string section_fit(const CalibData& d);          // 4
std::string section_reference(const Context& c);      // 4, continued: the targets against reference_targets
std::string section_curves(const Context& c);         // 5: q-gamma of the fitted cases, start and best
std::string section_sensitivity(const Context& c);    // 6
std::string identification(const CalibData& d);       // 6, continued: what identifies what (the surrogate)
std::string section_correlation(const CalibData& d);  // 7
std::string section_morris(const Context& c);         // 8
std::string section_warnings(const CalibData& d, const std::vector<std::string>& report_warnings);  // 9
std::string section_tolerances(const CalibData& d);                                                 // 10
std::string section_provenance(const CalibData& d);                                                 // 11

// Helpers.
std::string num(double v, int digits = 4);           // "—" for NaN
std::string code(const std::string& s);              // `s`, or "—" when empty
std::string case_label(const std::string& case_id);  // "HR-200-RF-2c0a87a0a8" -> "HR-200-RF"

}  // namespace calib::report_detail
