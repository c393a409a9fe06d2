// Loading a cached or resumable checkpoint (prepared specimen, deposited bed, shear checkpoint) that may
// have been damaged since it was written (truncated, bytes flipped, wrong magic, an older format): a file
// that does not load is moved aside to <path>.corrupt with a warning, and the caller recomputes it,
// instead of failing on every rerun until someone finds and deletes the file.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "dem/ringshear/specimen.hpp"
#include "dem/world.hpp"

namespace dem::ringshear {

// The world in `path` (and its user blob), or nullopt when the file is not there or does not load; a
// file that does not load (or that `check` rejects by throwing) is renamed to <path>.corrupt and a
// warning goes to hooks.log. `what` names the file in the warning ("cached specimen", ...).
std::optional<World> load_or_set_aside(const std::string& path, const std::string& what, std::string* user,
                                       const Hooks& hooks,
                                       const std::function<void(World&, const std::string&)>& check = {});

}  // namespace dem::ringshear
