// Provenance recorded in every output.
#pragma once

namespace dem::ringshear {

// The commit this binary was built from (12 hex digits, "-dirty" when built with local changes).
const char* git_commit();

}  // namespace dem::ringshear
