// Command-line range checks with readable messages ("--max-evals: must be an integer >= 1, got -1"),
// shared by the dem, study and calibrate commands. CLI11's own ranges print their bounds as
// "2.225074e-308 to 179769313486231570814527423731704356798070567...": these print the rule.
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace cli_checks {

namespace detail {
inline std::string num(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", x);
  return b;
}
// lo/hi inclusive unless *_open; integer: the value must be a whole number
inline CLI::Validator range(double lo, bool lo_open, double hi, bool hi_open, bool integer) {
  std::string rule = integer ? "an integer" : "a number";
  if (std::isfinite(lo)) rule += std::string(lo_open ? " > " : " >= ") + num(lo);
  if (std::isfinite(hi))
    rule += std::string(std::isfinite(lo) ? " and" : "") + (hi_open ? " < " : " <= ") + num(hi);
  return CLI::Validator(
      [=](std::string& in) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(in.c_str(), &end);
        const bool ok = !in.empty() && *end == '\0' && std::isfinite(v) && (!integer || v == std::floor(v)) &&
                        (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
        return ok ? std::string() : "must be " + rule + ", got '" + in + "'";
      },
      rule, "");
}
}  // namespace detail

constexpr double kInf = HUGE_VAL;

// integer >= lo
inline CLI::Validator at_least(long long lo) {
  return detail::range(static_cast<double>(lo), false, kInf, false, true);
}
// number > 0
inline CLI::Validator positive() {
  return detail::range(0.0, true, kInf, false, false);
}
// number >= 0
inline CLI::Validator non_negative() {
  return detail::range(0.0, false, kInf, false, false);
}
// lo < x < hi, or with inclusive bounds
inline CLI::Validator between(double lo, bool lo_open, double hi, bool hi_open) {
  return detail::range(lo, lo_open, hi, hi_open, false);
}
// a path that must not be empty (--out "" would write into the current folder)
inline CLI::Validator non_empty_path() {
  return CLI::Validator(
      [](std::string& in) -> std::string {
        return in.empty() ? std::string("must not be empty (give a folder, e.g. runs)") : std::string();
      },
      "PATH", "");
}

// an existing regular file: "not found" or "is a directory" otherwise
inline CLI::Validator existing_file() {
  return CLI::Validator(
      [](std::string& in) -> std::string {
        std::error_code ec;
        const auto st = std::filesystem::status(in, ec);
        if (!std::filesystem::exists(st)) return "not found: " + in;
        if (std::filesystem::is_directory(st)) return in + " is a directory; expected a file";
        return std::string();
      },
      "FILE", "");
}

}  // namespace cli_checks
