#include "study/case_state.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "dem/ringshear/case_record.hpp"
#include "dem/ringshear/provenance.hpp"

namespace study {

namespace fs = std::filesystem;

std::string checksum_hex(const std::string& text) {
  return dem::ringshear::result_checksum(text);
}

namespace {
bool read_all(const std::string& path, std::string& out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::stringstream ss;
  ss << in.rdbuf();
  out = ss.str();
  return true;
}
}  // namespace

CaseState case_state(const std::string& d, const std::string& config_hash, std::string* why,
                     bool verify_series) {
  namespace rs = dem::ringshear;
  std::optional<rs::CaseStatus> st;
  try {
    st = rs::read_case_status(d);
  } catch (const std::exception&) {
    return CaseState::pending;  // unreadable: run it again
  }
  if (!st || !st->complete() || st->config_hash != config_hash) return CaseState::pending;
  // made by code that gives other numbers (dem/ringshear/provenance.hpp): run it again; a case of a build
  // before the versions were recorded is trusted as before
  if (std::isfinite(st->results_version) && st->results_version != rs::kResultsVersion) {
    if (why)
      *why = "made at results version " + std::to_string(static_cast<int>(st->results_version)) +
             ", this code is " + std::to_string(rs::kResultsVersion);
    return CaseState::pending;
  }
  if (!fs::exists(rs::case_path(d, rs::case_files::kMetrics)))
    return CaseState::pending;  // killed before its last write
  const std::pair<const char*, const std::string*> files[] = {
      {rs::case_files::kMetrics, &st->metrics_fnv1a}, {rs::case_files::kTimeseries, &st->timeseries_fnv1a}};
  for (const auto& [file, sum] : files) {
    if (sum->empty()) continue;  // an output of an older build: no checksum to verify
    if (!verify_series && file == std::string(rs::case_files::kTimeseries)) continue;
    std::string text;
    if (!read_all(rs::case_path(d, file), text)) {
      if (why) *why = std::string(file) + " is missing";
      return CaseState::corrupt;
    }
    if (checksum_hex(text) != *sum) {
      if (why)
        *why = std::string(file) + " does not match its checksum in " + rs::case_files::kStatus +
               " (edited, truncated or emptied: " + std::to_string(text.size()) + " bytes)";
      return CaseState::corrupt;
    }
  }
  return CaseState::complete;
}

}  // namespace study
