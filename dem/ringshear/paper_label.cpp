#include "dem/ringshear/paper_label.hpp"

#include <cmath>
#include <cstdio>

namespace dem::ringshear {

namespace {
std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}
}  // namespace

std::string rate_label(double deg_per_s) {
  if (std::abs(deg_per_s - 5.28) < 1e-9) return "LR";
  if (std::abs(deg_per_s - 52.8) < 1e-9) return "HR";
  return "R" + num(deg_per_s);
}

std::string paper_label(double deg_per_s, double sigma_kPa, bool rolling_resistance) {
  return rate_label(deg_per_s) + "-" + num(sigma_kPa) + (rolling_resistance ? "-RF" : "");
}

}  // namespace dem::ringshear
