// A case directory of the ring-shear test, the one place that knows its file names and the fields of its
// status.csv. `study run`, `calibrate` and both reports read and write a case through this module: a whole
// case as a CaseRecord (read_case_dir, write_case_dir), or its status or metrics alone.
//
//   <dir>/config.toml             the resolved configuration (to_toml)
//   <dir>/status.csv              CaseStatus, key,value (one row per field, in the order of visit_fields)
//   <dir>/metrics.csv             metrics_csv (dem/ringshear/metrics.hpp), written last: a case is complete
//                                 only once it exists and status.csv says so
//   <dir>/timeseries.csv          series_csv (dem/ringshear/measure.hpp); timeseries.partial.csv for a
//                                 shear that failed or is still running (rewritten at every checkpoint)
//   <dir>/profile.csv             profile_csv: the velocity profiles
//   <dir>/log.txt                 the case's log
//   <dir>/shear.ckpt              the shear checkpoint while the case runs
#pragma once

#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "dem/common/visit.hpp"
#include "dem/ringshear/config.hpp"
#include "dem/ringshear/measure.hpp"
#include "dem/ringshear/metrics.hpp"

namespace dem::ringshear {

namespace case_files {
inline constexpr const char* kConfig = "config.toml";
inline constexpr const char* kStatus = "status.csv";
inline constexpr const char* kMetrics = "metrics.csv";
inline constexpr const char* kTimeseries = "timeseries.csv";
inline constexpr const char* kPartialTimeseries = "timeseries.partial.csv";
inline constexpr const char* kProfile = "profile.csv";
inline constexpr const char* kLog = "log.txt";
inline constexpr const char* kShearCheckpoint = "shear.ckpt";
}  // namespace case_files

// dir + "/" + file
std::string case_path(const std::string& dir, const char* file);

// A directory holds a case once it has a status.csv.
bool is_case_dir(const std::string& dir);

// The state of a case, one name table: what its status.csv says (running while it runs, then complete or
// failed), what run_case returns (complete, failed, or stopped: cut short as if killed, a testing aid), and
// what the readers add (pending: not finished; stale: finished for another configuration; corrupt: a result
// file that fails its checksum; missing: no status.csv).
enum class RunStatus { running, complete, failed, stopped, pending, stale, corrupt, missing };
inline constexpr std::array<std::pair<std::string_view, RunStatus>, 8> kRunStatusNames{{
    {"running", RunStatus::running},
    {"complete", RunStatus::complete},
    {"failed", RunStatus::failed},
    {"stopped", RunStatus::stopped},
    {"pending", RunStatus::pending},
    {"stale", RunStatus::stale},
    {"corrupt", RunStatus::corrupt},
    {"missing", RunStatus::missing},
}};
std::string to_string(RunStatus s);

// status.csv. Numbers are NaN and strings empty when a file does not carry them (a failure recorded
// before the case ran, or an older build); unknown keys are ignored.
struct CaseStatus {
  static constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
  std::optional<RunStatus> status;  // running, complete, failed (always written; empty when unset)
  std::string reason;
  std::string case_id, config_hash, specimen_key, deposit_key, commit;
  double results_version = kUnset;  // provenance.hpp's kResultsVersion of the code that ran the case
  double threads = kUnset, dt_s = kUnset, particles = kUnset, particles_simulated = kUnset,
         sector_deg = kUnset;
  double prep_wall_s = kUnset, prep_steps = kUnset, prep_from_cache = kUnset, prep_height_mm = kUnset,
         prep_porosity_settled = kUnset, prep_porosity_nominal = kUnset, prep_sigma_n_kPa = kUnset,
         prep_unbalanced_ratio = kUnset, prep_final_equilibrium_converged = kUnset;
  double shear_wall_s = kUnset, shear_steps = kUnset, us_per_particle_step = kUnset;
  double local_damping_deposit = kUnset, local_damping_preparation = kUnset, local_damping_shear = kUnset;
  // FNV-1a of the result files (complete cases only), verified before a rerun trusts them
  std::string timeseries_fnv1a, metrics_fnv1a;

  bool complete() const { return status == RunStatus::complete; }

  // Every field once, in file order: v(name, field) with field a std::optional<RunStatus>& (status), a
  // std::string& or a double&.
  template <class V>
  void visit_fields(V&& v) {
    v("status", status);
    v("reason", reason);
    v("case_id", case_id);
    v("config_hash", config_hash);
    v("specimen_key", specimen_key);
    v("deposit_key", deposit_key);
    v("commit", commit);
    v("results_version", results_version);
    v("threads", threads);
    v("dt_s", dt_s);
    v("particles", particles);
    v("particles_simulated", particles_simulated);
    v("sector_deg", sector_deg);
    v("prep_wall_s", prep_wall_s);
    v("prep_steps", prep_steps);
    v("prep_from_cache", prep_from_cache);
    v("prep_height_mm", prep_height_mm);
    v("prep_porosity_settled", prep_porosity_settled);
    v("prep_porosity_nominal", prep_porosity_nominal);
    v("prep_sigma_n_kPa", prep_sigma_n_kPa);
    v("prep_unbalanced_ratio", prep_unbalanced_ratio);
    v("prep_final_equilibrium_converged", prep_final_equilibrium_converged);
    v("shear_wall_s", shear_wall_s);
    v("shear_steps", shear_steps);
    v("us_per_particle_step", us_per_particle_step);
    v("local_damping_deposit", local_damping_deposit);
    v("local_damping_preparation", local_damping_preparation);
    v("local_damping_shear", local_damping_shear);
    v("timeseries_fnv1a", timeseries_fnv1a);
    v("metrics_fnv1a", metrics_fnv1a);
  }
  template <class V>
  void visit_fields(V&& v) const {
    common::visit_fields_const(*this, v);
  }

  // A field as it appears in the file ("" when unset or unknown): the generic access of the reports'
  // provenance tables.
  std::string text(const std::string& key) const;
};

// The file's text: "key,value" then one row per set field (strings CSV-quoted when needed, numbers
// %.10g; unset ones left out).
std::string status_csv(const CaseStatus& s);
CaseStatus parse_status_csv(const std::string& text);

// Atomic write of <dir>/status.csv.
void write_case_status(const std::string& dir, const CaseStatus& s);
// std::nullopt when <dir>/status.csv does not exist; throws common::FileError when it cannot be read.
std::optional<CaseStatus> read_case_status(const std::string& dir);

// <dir>/metrics.csv (parse_metrics_csv, dem/ringshear/metrics.hpp): std::nullopt when it does not exist;
// throws common::FileError when it cannot be read. Whether the case is complete is status.csv's to say.
std::optional<Metrics> read_case_metrics(const std::string& dir, std::vector<std::string>* absent = nullptr);

// ---------------------------------------------------------------- the whole case directory

// Everything a case directory records, typed; a member is empty when its file does not exist.
struct CaseRecord {
  std::optional<RingShearConfig> config;                  // config.toml
  std::optional<CaseStatus> status;                       // status.csv
  std::optional<Metrics> metrics;                         // metrics.csv
  std::optional<std::vector<Sample>> timeseries;          // timeseries.csv
  std::optional<std::vector<Sample>> partial_timeseries;  // timeseries.partial.csv
  std::optional<std::vector<VelocityProfile>> profile;    // profile.csv
};

// Which members of a CaseRecord to read (or'ed together).
namespace case_parts {
inline constexpr unsigned kConfig = 1u << 0, kStatus = 1u << 1, kMetrics = 1u << 2, kTimeseries = 1u << 3,
                          kPartialTimeseries = 1u << 4, kProfile = 1u << 5, kAll = (1u << 6) - 1;
}  // namespace case_parts

// Reads the `parts` of <dir>. A file that does not exist leaves its member empty; a part in `required` that
// does not exist is a problem ("<dir>/timeseries.csv is missing"). A file that cannot be read or is
// malformed is a problem whose message names the file ("<dir>/profile.csv: row 3 has 5 cells, the header
// 6"; a config.toml error gives its file, line and key). With `problems` given, each problem is added there
// and leaves its member empty; without it, the first problem throws common::FileError with that message.
//
// config.toml is read with read_config (dem/ringshear/config_toml.hpp), the schema's checks included but
// for one: the profile strains beyond the shear are not refused, since to_toml writes the default profile
// strains of a case whose shear an override shortened (the case ran; those profiles were not reached).
// Columns of timeseries.csv that the file lacks (an older build) read as NaN; metrics.csv as
// parse_metrics_csv reads it.
CaseRecord read_case_dir(const std::string& dir, std::vector<std::string>* problems = nullptr,
                         unsigned parts = case_parts::kAll, unsigned required = 0);

// Writes the members that are set, each atomically, in the order config, profile, timeseries,
// partial_timeseries, status, metrics (metrics.csv last: a case looks complete only once it exists); the
// files of empty members are left as they are. Throws common::FileError naming the file that could not be
// written.
void write_case_dir(const std::string& dir, const CaseRecord& r);
// The files write_case_dir writes, (path, text) in its order, for a caller that writes them itself (e.g.
// with common::BackgroundWriter).
std::vector<std::pair<std::string, std::string>> case_dir_files(const std::string& dir, const CaseRecord& r);

// Removes <dir>/metrics.csv (a case that starts again must not look complete before it is) or
// <dir>/timeseries.partial.csv (once the complete series is written); nothing when absent.
void remove_case_metrics(const std::string& dir);
void remove_partial_timeseries(const std::string& dir);

// The checksum status.csv keeps of a result file (timeseries_fnv1a, metrics_fnv1a): hex FNV-1a of the
// text that write_case_dir writes for it.
std::string result_checksum(const std::string& text);

// ---------------------------------------------------------------- two cases' configurations

// Every key of a configuration with its value as to_toml (and so config.toml) writes it, in schema order:
// {"loading.normal_stress_kPa", "200.0"}, {"contact.rolling_model", "\"rrlinear\""},
// {"output.profile_strains", "[0.01, 0.05]"}; an unset optional number is left out.
std::vector<std::pair<std::string, std::string>> config_entries(const RingShearConfig& c);

}  // namespace dem::ringshear
