#include "dem/ringshear/paper_label.hpp"

#include <cmath>
#include <cstdio>

#include "dem/common/strings.hpp"

namespace dem::ringshear {

std::string rate_label(double deg_per_s) {
  if (std::abs(deg_per_s - 5.28) < 1e-9) return "LR";
  if (std::abs(deg_per_s - 52.8) < 1e-9) return "HR";
  return "R" + common::number_text(deg_per_s);
}

std::string paper_label(double deg_per_s, double sigma_kPa, bool rolling_resistance) {
  return rate_label(deg_per_s) + "-" + common::number_text(sigma_kPa) + (rolling_resistance ? "-RF" : "");
}

}  // namespace dem::ringshear
