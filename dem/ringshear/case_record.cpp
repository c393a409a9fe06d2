#include "dem/ringshear/case_record.hpp"

#include <cstdio>
#include <filesystem>
#include <type_traits>
#include <utility>

#include "dem/common/csv.hpp"
#include "dem/common/files.hpp"

namespace dem::ringshear {

std::string case_path(const std::string& dir, const char* file) {
  return dir + "/" + file;
}

namespace {
std::string number_text(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}
}  // namespace

std::string CaseStatus::text(const std::string& key) const {
  std::string out;
  visit_fields([&](const char* k, const auto& f) {
    if (key != k) return;
    if constexpr (std::is_same_v<std::decay_t<decltype(f)>, std::string>)
      out = f;
    else if (!std::isnan(f))
      out = number_text(f);
  });
  return out;
}

std::string status_csv(const CaseStatus& s) {
  std::string o = "key,value\n";
  s.visit_fields([&](const char* k, const auto& f) {
    if constexpr (std::is_same_v<std::decay_t<decltype(f)>, std::string>) {
      // status and reason always (a reason may be empty); the others when set
      if (f.empty() && std::string(k) != "status" && std::string(k) != "reason") return;
      o += std::string(k) + "," + common::csv_cell(f) + "\n";
    } else {
      if (std::isnan(f)) return;
      o += std::string(k) + "," + number_text(f) + "\n";
    }
  });
  return o;
}

CaseStatus parse_status_csv(const std::string& text) {
  CaseStatus s;
  common::KeyValues kv;
  const auto recs = common::parse_csv(text);
  for (std::size_t r = 0; r < recs.size(); ++r) {
    const auto& rec = recs[r];
    if (rec.empty() || (r == 0 && rec.size() == 2 && rec[0] == "key" && rec[1] == "value")) continue;
    std::string value;
    for (std::size_t k = 1; k < rec.size(); ++k) value += (k > 1 ? "," : "") + rec[k];
    kv.items.emplace_back(rec[0], value);
  }
  s.visit_fields([&](const char* k, auto& f) {
    if (!kv.has(k)) return;
    if constexpr (std::is_same_v<std::decay_t<decltype(f)>, std::string>)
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

}  // namespace dem::ringshear
