// evaluations.csv of a calibration, the one place that knows its columns: written by the objective after
// every batch (objective.cpp), read by the report (report.cpp).
//
//   eval,purpose,seed_offset,<free key>...,J,status,simulations,cached,wall_s,<case label>:<metric>...
//
// One row per evaluation, in order of request: parameters as toml_number (they read back exactly), J
// %.10g, status ok or failed, wall_s %.1f, each target's output %.10g (empty where its case failed).
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace calib {

struct EvaluationRow {
  static constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
  int index = 0;          // eval: 1-based, in order of request
  std::string purpose;    // a Purpose name (calibration/purpose.hpp); a file may name others
  int seed_offset = 0;    // packing: case.seed = base seed + seed_offset
  std::vector<double> p;  // per free key (NaN where the file has no value)
  double J = kUnset;      // kFailedJ when a case failed
  std::string status;     // "ok" or "failed" ("" in a file without the column)
  double simulations = kUnset, cached = kUnset, wall_s = kUnset;
  std::vector<double> y;  // per output (NaN where the case failed)
};

struct EvaluationsTable {
  std::vector<std::string> free_keys;  // config keys of the free parameters
  std::vector<std::string> outputs;    // "<case label>:<metric>", one per target
  std::vector<EvaluationRow> rows;

  // The value of free key `key` in row r (NaN when the table has no such key).
  double value(std::size_t r, const std::string& key) const;
};

std::string evaluations_csv(const EvaluationsTable& t);
// std::nullopt when the header lacks eval,purpose,seed_offset,...,J (the free keys lie between seed_offset
// and J, the outputs after wall_s).
std::optional<EvaluationsTable> parse_evaluations_csv(const std::string& text);

}  // namespace calib
