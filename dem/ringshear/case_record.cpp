#include "dem/ringshear/case_record.hpp"

#include <cstdio>
#include <filesystem>
#include <type_traits>
#include <utility>

#include "dem/common/csv.hpp"
#include "dem/common/enum_names.hpp"
#include "dem/common/files.hpp"
#include "dem/common/strings.hpp"

namespace dem::ringshear {

std::string case_path(const std::string& dir, const char* file) {
  return dir + "/" + file;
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
  common::write_file_atomic(case_path(dir, case_files::kStatus), status_csv(s));
}

std::optional<CaseStatus> read_case_status(const std::string& dir) {
  const std::string path = case_path(dir, case_files::kStatus);
  if (!std::filesystem::exists(path)) return std::nullopt;
  return parse_status_csv(common::read_text(path));
}

std::optional<Metrics> read_case_metrics(const std::string& dir, std::vector<std::string>* absent) {
  const std::string path = case_path(dir, case_files::kMetrics);
  if (!std::filesystem::exists(path)) return std::nullopt;
  return parse_metrics_csv(common::read_text(path), absent);
}

}  // namespace dem::ringshear
