#include "dem/ringshear/provenance.hpp"

#include <cmath>
#include <set>

#include "ringshear_commit.h"  // generated at build time by cmake/git_commit.cmake

namespace dem::ringshear {

const char* git_commit() {
  return RINGSHEAR_GIT_COMMIT;
}

std::string results_versions_text(const std::vector<double>& versions) {
  std::set<int> known;
  bool unrecorded = false;
  for (double v : versions) {
    if (std::isfinite(v))
      known.insert(static_cast<int>(v));
    else
      unrecorded = true;
  }
  if (known.empty()) return "results version unrecorded";
  std::string list;
  for (int v : known) list += (list.empty() ? "" : ", ") + std::to_string(v);
  const bool current = known.size() == 1 && *known.begin() == kResultsVersion && !unrecorded;
  return std::string(known.size() == 1 ? "results version " : "results versions ") + list +
         (unrecorded ? ", some unrecorded" : "") +
         (current ? ", this code's" : "; this code's is " + std::to_string(kResultsVersion));
}

}  // namespace dem::ringshear
