#include "study/case_state.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "dem/hash.hpp"

namespace study {

namespace fs = std::filesystem;

std::string checksum_hex(const std::string& text) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(dem::fnv1a(text)));
  return b;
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
  std::string status_text;
  if (!read_all(d + "/status.csv", status_text)) return CaseState::pending;
  std::map<std::string, std::string> kv;
  std::stringstream ss(status_text);
  std::string line;
  std::getline(ss, line);  // header
  while (std::getline(ss, line)) {
    const auto c = line.find(',');
    if (c != std::string::npos) kv[line.substr(0, c)] = line.substr(c + 1);
  }
  if (kv["status"] != "complete" || kv["config_hash"] != config_hash) return CaseState::pending;
  if (!fs::exists(d + "/metrics.csv")) return CaseState::pending;  // killed before its last write
  for (const char* file : {"metrics.csv", "timeseries.csv"}) {
    const std::string stem = std::string(file).substr(0, std::string(file).find('.'));
    const auto it = kv.find(stem + "_fnv1a");
    if (it == kv.end()) continue;  // an output of an older build: no checksum to verify
    if (!verify_series && stem == "timeseries") continue;
    std::string text;
    if (!read_all(d + "/" + file, text)) {
      if (why) *why = std::string(file) + " is missing";
      return CaseState::corrupt;
    }
    if (checksum_hex(text) != it->second) {
      if (why)
        *why = std::string(file) +
               " does not match its checksum in status.csv (edited, truncated or emptied: " +
               std::to_string(text.size()) + " bytes)";
      return CaseState::corrupt;
    }
  }
  return CaseState::complete;
}

}  // namespace study
