#include "dem/ringshear/provenance.hpp"

#include "ringshear_commit.h"  // generated at build time by cmake/git_commit.cmake

namespace dem::ringshear {

const char* git_commit() {
  return RINGSHEAR_GIT_COMMIT;
}

}  // namespace dem::ringshear
