#include "dem/ringshear/case_record.hpp"

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <type_traits>
#include <utility>

#include "dem/common/csv.hpp"
#include "dem/common/enum_names.hpp"
#include "dem/common/files.hpp"
#include "dem/common/strings.hpp"
#include "dem/common/toml_input.hpp"
#include "dem/hash.hpp"
#include "dem/ringshear/config_toml.hpp"

namespace dem::ringshear {

std::string case_path(const std::string& dir, const char* file) {
  return dir + "/" + file;
}

bool is_case_dir(const std::string& dir) {
  return std::filesystem::exists(case_path(dir, case_files::kStatus));
}

std::string to_string(RunStatus s) {
  return std::string(common::name_of(kRunStatusNames, s));
}

namespace {
template <class F>
constexpr bool is_status = std::is_same_v<std::decay_t<F>, std::optional<RunStatus>>;
template <class F>
constexpr bool is_text = std::is_same_v<std::decay_t<F>, std::string>;
}  // namespace

std::string CaseStatus::text(const std::string& key) const {
  std::string out;
  visit_fields([&](const char* k, const auto& f) {
    if (key != k) return;
    if constexpr (is_status<decltype(f)>) {
      if (f) out = to_string(*f);
    } else if constexpr (is_text<decltype(f)>) {
      out = f;
    } else if (!std::isnan(f)) {
      out = common::number_text(f);
    }
  });
  return out;
}

std::string status_csv(const CaseStatus& s) {
  std::string o = "key,value\n";
  s.visit_fields([&](const char* k, const auto& f) {
    if constexpr (is_status<decltype(f)>) {
      o += std::string(k) + "," + (f ? to_string(*f) : std::string()) + "\n";  // always, as the reason
    } else if constexpr (is_text<decltype(f)>) {
      // reason always (a reason may be empty); the others when set
      if (f.empty() && std::string(k) != "reason") return;
      o += std::string(k) + "," + common::csv_cell(f) + "\n";
    } else {
      if (std::isnan(f)) return;
      o += std::string(k) + "," + common::number_text(f) + "\n";
    }
  });
  return o;
}

CaseStatus parse_status_csv(const std::string& text) {
  CaseStatus s;
  const common::KeyValues kv = common::parse_key_values(text);
  s.visit_fields([&](const char* k, auto& f) {
    if (!kv.has(k)) return;
    if constexpr (is_status<decltype(f)>)
      f = common::value_named(kRunStatusNames, kv.get(k));  // unset for an empty or unknown word
    else if constexpr (is_text<decltype(f)>)
      f = kv.get(k);
    else
      f = kv.number(k);
  });
  return s;
}

void write_case_status(const std::string& dir, const CaseStatus& s) {
  CaseRecord r;
  r.status = s;
  write_case_dir(dir, r);
}

std::optional<CaseStatus> read_case_status(const std::string& dir) {
  return read_case_dir(dir, nullptr, case_parts::kStatus).status;
}

std::optional<Metrics> read_case_metrics(const std::string& dir, std::vector<std::string>* absent) {
  const std::string path = case_path(dir, case_files::kMetrics);
  if (!std::filesystem::exists(path)) return std::nullopt;
  return parse_metrics_csv(common::read_text(path), absent);
}

// ---------------------------------------------------------------- the whole case directory

namespace {

// config.toml through read_config, with the file's own loading.shear_strain_max given again as an override:
// read_config refuses profile strains beyond the shear only when the profiles were given at the same place
// as the shear or later, so that a base file's profiles beyond a shear that an override shortened are
// accepted. A resolved file has both in one place; the override puts the shear after the profiles, as they
// were when the case was resolved (the value is the file's own, read back exactly).
RingShearConfig read_recorded_config(const std::string& path) {
  const toml::table root = common::parse_file(path);
  Overrides again;
  const auto g = root["loading"]["shear_strain_max"];
  if (const auto v = g.value<double>())
    again.push_back(
        {"loading.shear_strain_max", toml_number(*v), path, static_cast<int>(g.node()->source().begin.line)});
  return read_config(path, again);
}

}  // namespace

CaseRecord read_case_dir(const std::string& dir, std::vector<std::string>* problems, unsigned parts,
                         unsigned required) {
  CaseRecord r;
  // reads member `part` from `file` with `read(text or path)` when asked for and present
  auto take = [&](unsigned part, const char* file, auto& member, auto read) {
    if (!(parts & part)) return;
    const std::string path = case_path(dir, file);
    std::string message;
    if (!std::filesystem::exists(path)) {
      if (!(required & part)) return;
      message = path + " is missing";
    } else {
      try {
        member = read(path);
        return;
      } catch (const std::exception& e) {
        message = e.what();  // a config's InputError names its file; the others get it here
        if (message.find(path) == std::string::npos) message = path + ": " + message;
      }
    }
    if (!problems) throw common::FileError(message);
    problems->push_back(message);
  };
  take(case_parts::kConfig, case_files::kConfig, r.config, read_recorded_config);
  take(case_parts::kStatus, case_files::kStatus, r.status,
       [](const std::string& p) { return parse_status_csv(common::read_text(p)); });
  take(case_parts::kMetrics, case_files::kMetrics, r.metrics,
       [](const std::string& p) { return parse_metrics_csv(common::read_text(p)); });
  take(case_parts::kTimeseries, case_files::kTimeseries, r.timeseries,
       [](const std::string& p) { return parse_series_csv(common::read_text(p)); });
  take(case_parts::kPartialTimeseries, case_files::kPartialTimeseries, r.partial_timeseries,
       [](const std::string& p) { return parse_series_csv(common::read_text(p)); });
  take(case_parts::kProfile, case_files::kProfile, r.profile,
       [](const std::string& p) { return parse_profile_csv(common::read_text(p)); });
  return r;
}

std::vector<std::pair<std::string, std::string>> case_dir_files(const std::string& dir, const CaseRecord& r) {
  std::vector<std::pair<std::string, std::string>> files;
  auto put = [&](const char* file, std::string text) {
    files.emplace_back(case_path(dir, file), std::move(text));
  };
  if (r.config) put(case_files::kConfig, to_toml(*r.config));
  if (r.profile) put(case_files::kProfile, profile_csv(*r.profile));
  if (r.timeseries) put(case_files::kTimeseries, series_csv(*r.timeseries));
  if (r.partial_timeseries) put(case_files::kPartialTimeseries, series_csv(*r.partial_timeseries));
  if (r.status) put(case_files::kStatus, status_csv(*r.status));
  if (r.metrics) put(case_files::kMetrics, metrics_csv(*r.metrics));
  return files;
}

void write_case_dir(const std::string& dir, const CaseRecord& r) {
  for (const auto& [path, text] : case_dir_files(dir, r)) common::write_file_atomic(path, text);
}

void remove_case_metrics(const std::string& dir) {
  std::error_code ec;
  std::filesystem::remove(case_path(dir, case_files::kMetrics), ec);
}

void remove_partial_timeseries(const std::string& dir) {
  std::error_code ec;
  std::filesystem::remove(case_path(dir, case_files::kPartialTimeseries), ec);
}

std::string result_checksum(const std::string& text) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(fnv1a(text)));
  return b;
}

// ---------------------------------------------------------------- two cases' configurations

std::vector<std::pair<std::string, std::string>> config_entries(const RingShearConfig& c) {
  // to_toml's lines: "[section]", then "key = value" (comments and blank lines between)
  std::vector<std::pair<std::string, std::string>> out;
  std::istringstream in(to_toml(c));
  std::string line, section;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (line[0] == '[') {
      section = line.substr(1, line.find(']') - 1);
      continue;
    }
    const auto eq = line.find(" = ");
    if (eq != std::string::npos) out.emplace_back(section + "." + line.substr(0, eq), line.substr(eq + 3));
  }
  return out;
}

}  // namespace dem::ringshear
