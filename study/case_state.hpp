// Whether a case directory holds a finished result that can be trusted: status.csv says complete, for
// this configuration hash, and metrics.csv and timeseries.csv still match the FNV-1a checksums that
// run_case stored in status.csv (an edited, truncated or emptied output is not a result). Outputs of
// older builds carry no checksums and are trusted as before.
#pragma once

#include <string>

namespace study {

enum class CaseState {
  pending,   // not finished (no status, running, failed, another configuration)
  complete,  // finished, outputs verified
  corrupt,   // says complete, but an output does not match its checksum (or is missing)
};

// `why` receives the reason for `corrupt` (and for a case made at another results version, pending:
// dem/ringshear/provenance.hpp). verify_series: also check timeseries.csv (read in full).
CaseState case_state(const std::string& case_dir, const std::string& config_hash, std::string* why,
                     bool verify_series = true);

// Hex FNV-1a of a text, as stored in status.csv (dem::ringshear::result_checksum).
std::string checksum_hex(const std::string& text);

}  // namespace study
