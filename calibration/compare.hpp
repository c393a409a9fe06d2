// Calibrations of the same targets side by side (issue #12 item 3: the surrogate against BOBYQA and the
// other NLopt algorithms): one row per calibration directory, read as the report reads it
// (report_sections.hpp), with what each needed to reach its answer and how far the answer is from a
// synthetic recovery's truth. `calibrate compare DIR... --out FILE.md`.
#pragma once

#include <string>
#include <vector>

namespace calib {

struct ComparisonRow {
  std::string dir, name, algorithm, targets_file, commit;
  int evaluations = 0;  // every evaluation of the directory (all purposes)
  int optimiser = 0;    // asked for by the optimiser or the surrogate (start, optimise, design, ...)
  int to_reach = 0;     // optimiser evaluations up to the first within 1 of J_best (0: none)
  int simulations = 0;  // cases simulated over every invocation (result.csv)
  double wall_s = 0;    // wall time over every invocation (result.csv)
  double J_best = 0, J_truth = 0;  // NaN where unknown
  std::vector<std::string> params;
  std::vector<double> best, std_error, truth, range;
};

// Reads one calibration directory. Throws std::runtime_error naming a missing required file.
ComparisonRow read_comparison_row(const std::string& dir);

// The Markdown comparison of rows (in the given order), with the definitions of every column and
// warnings (different targets files, different free parameters) in its text. `command` is quoted in the
// provenance line.
std::string comparison_markdown(const std::vector<ComparisonRow>& rows, const std::string& command);

}  // namespace calib
