// The data of one study directory, as the report sees it: summary.csv (one row per case: case_id, status,
// reason, the sweep axes, the metrics, provenance), study.csv (key,value), and per case its record
// (dem/ringshear/case_record.hpp: configuration, status, metrics, time series, velocity profiles). Only
// these files are read.
#pragma once

#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "dem/common/csv.hpp"
#include "dem/ringshear/case_record.hpp"
#include "study/summary.hpp"

namespace study {

// Config keys of the three factors of the paper (the sweep axes that carry them).
inline constexpr const char* kRateKey = "loading.shear_rate_deg_per_s";
inline constexpr const char* kStressKey = "loading.normal_stress_kPa";
inline constexpr const char* kMuRKey = "contact.ball_ball.mu_r";
inline constexpr const char* kRollingKey = "contact.rolling_model";
inline constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();

struct CaseData {
  std::string id, status, reason;
  std::vector<std::pair<std::string, std::string>> axes;  // study axis order, values as written
  std::map<std::string, double> metrics;                  // NaN-free: only metrics with a value
  std::optional<SummaryRow> summary;                      // its summary.csv row
  dem::ringshear::CaseStatus status_rec;                  // status.csv
  std::optional<dem::ringshear::RingShearConfig> config;  // config.toml (empty if absent or unreadable)
  std::vector<dem::ringshear::Sample> series;             // timeseries.csv (empty if absent)
  std::vector<dem::ringshear::VelocityProfile> profile;   // profile.csv (empty if absent)
  // From the configuration, else the axes, else the case id; NaN when unknown.
  double rate_deg_s = kUnknown, sigma_kPa = kUnknown, mu_r = kUnknown, residual_window = kUnknown,
         seed = kUnknown;
  std::string rolling_model = "rrlinear", stiffness_input;
  bool rf = false;  // rolling resistance active: mu_r > 0 and a rolling model (or "RF" in the id)

  bool complete() const { return status == to_string(dem::ringshear::RunStatus::complete); }
  std::string rate_label() const;                // "LR" (5.28 deg/s), "HR" (52.8 deg/s), else "R<rate>"
  double metric(const std::string& name) const;  // NaN when absent
  // Summary cell, else status.csv value, else "".
  std::string info(const std::string& key) const;
};

struct StudyData {
  std::string dir, name;
  common::KeyValues info;                     // study.csv
  std::vector<std::string> axes;              // sweep axis keys
  std::vector<CaseData> cases;                // summary.csv order
  std::vector<double> stress_levels() const;  // sorted distinct sigma_n of the cases [kPa]
};

// Reads the study directory; what is missing or malformed becomes a line in `warnings`.
// Throws std::runtime_error only when the directory has neither a readable summary.csv nor case directories
// (an unreadable one is a warning, and the cases are then found from their directories).
StudyData load_study(const std::string& dir, std::vector<std::string>& warnings);

// Linear interpolation of column y at x in column x (sorted ascending); NaN outside or absent.
double value_at(const std::vector<dem::ringshear::Sample>& series, const std::string& xcol,
                const std::string& ycol, double x);

// Finite-value formatting for tables: "—" for NaN.
std::string fmt_num(double v, int digits = 4);

}  // namespace study
