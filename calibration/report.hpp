// The calibration report, reports/calibration-<name>.md, built from a calibration directory alone
// (calibration.csv, evaluations.csv, result.csv, parameters.csv, fit.csv, sensitivity.csv,
// correlation.csv, morris.csv and the cases' time series), with SVG figures in
// reports/calibration-<name>/.
#pragma once

#include <string>

namespace calib {

// Appends figure warnings (gnuplot missing, ...) to *warnings when given.
void write_calibration_report(const std::string& calib_dir, const std::string& report_path,
                              std::string* warnings = nullptr);

}  // namespace calib
