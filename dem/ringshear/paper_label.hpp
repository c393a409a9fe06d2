// The paper's case names, the one place they are made: LR / HR for its two rates 5.28 / 52.8 deg/s (any
// other rate "R" and the rate), the normal stress in kPa, "-RF" with rolling resistance: "LR-200-RF",
// "HR-500", "R10-200". Numbers as %.10g. Used for case ids, calibration target labels and the reports.
#pragma once

#include <string>

namespace dem::ringshear {

std::string rate_label(double deg_per_s);  // "LR", "HR" or "R<rate>"
std::string paper_label(double deg_per_s, double sigma_kPa, bool rolling_resistance);

}  // namespace dem::ringshear
