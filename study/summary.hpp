// summary.csv, the study table: one row per case of the plan, rebuilt from the case directories after
// every case (runner.hpp). Its columns, in order: case_id, status, reason, the sweep's axes (values as
// the sweep gives them), the metrics (dem/ringshear/metrics.hpp, in their order), then the
// machine-dependent provenance (config_hash, specimen_key, seed, dt_s, commit, wall_s, threads), last so
// that results can be compared without them. This module is the only code that knows those columns; the
// runner writes rows, the study report and `calibrate targets` read them.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "dem/ringshear/case_record.hpp"
#include "dem/ringshear/metrics.hpp"

namespace study {

struct SummaryRow {
  static constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
  std::string case_id;
  std::optional<dem::ringshear::RunStatus> status;  // pending, running, complete, failed, stale, corrupt
  std::string reason;
  std::vector<std::pair<std::string, std::string>> axes;  // axis key -> value text (unquoted)
  std::optional<dem::ringshear::Metrics> metrics;         // none: every metric cell empty
  std::vector<std::string> absent;                        // metrics without a cell value (empty cells)
  std::string config_hash, specimen_key;
  std::optional<std::int64_t> seed;
  double dt_s = kUnset;     // the case's timestep (status.csv), %.10g
  std::string commit;       // the build that ran the case
  double wall_s = kUnset;   // preparation (where this case did it) + shear, %.1f
  double threads = kUnset;  // OpenMP threads of the case, %.10g

  // A metric's value; NaN when the row has none for it. Throws std::out_of_range for an unknown name.
  double metric(const std::string& name) const;
  // An axis value as written, "" when the row has no such axis.
  std::string axis(const std::string& key) const;
  // A cell as the file writes it ("" when empty or not a column): the generic access of the report's
  // provenance tables.
  std::string text(const std::string& column) const;
};

struct Summary {
  std::vector<std::string> axes;  // axis keys, in column order
  std::vector<SummaryRow> rows;
};

std::string summary_csv(const Summary& s);
// The reverse, columns by name (a file of another build may lack some or order them differently; the
// axes are the columns between reason and the first metric). Throws std::runtime_error naming the row for
// an unknown status word or a row longer than the header.
Summary parse_summary_csv(const std::string& text);
// parse_summary_csv of a file; errors name the file (common::FileError when it cannot be read).
Summary read_summary(const std::string& path);

}  // namespace study
