// Provenance recorded in every output.
#pragma once

#include <string>
#include <vector>

namespace dem::ringshear {

// The commit this binary was built from (12 hex digits, "-dirty" when built with local changes).
const char* git_commit();

// The results version: which numbers this code gives for a case. Bump it in the commit that changes any
// result file of a case (timeseries.csv, metrics.csv, profile.csv: the physics, the preparation, the
// measurement, the summation order, the file format), never otherwise. Every case records it in
// status.csv and every report names the versions of its cases, so a committed report made by other
// numbers is visible as such. The smoke fingerprint test (tests/ringshear/fingerprint.sh) fails when the
// smoke case's files change without a bump, and when reports/quick.md (the README's main job) is of
// another version than this code.
//   1: the numbers of every report made since dbdf561 (the timestep for 12 contacts per ball, servo
//      gain 0.5); reports made before it record no version.
inline constexpr int kResultsVersion = 1;

// The results versions of a set of cases (NaN: a case of a build before the versions were recorded), as
// a report states them: "results version 1, this code's", "results versions 1, 2; this code's is 2",
// "results version unrecorded". The words "results version N" are what the fingerprint test reads.
std::string results_versions_text(const std::vector<double>& versions);

}  // namespace dem::ringshear
