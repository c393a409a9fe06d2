#include "dem/ringshear/cache_file.hpp"

#include <filesystem>

#include "dem/checkpoint.hpp"

namespace dem::ringshear {

namespace fs = std::filesystem;

std::optional<World> load_or_set_aside(const std::string& path, const std::string& what, std::string* user,
                                       const Hooks& hooks,
                                       const std::function<void(World&, const std::string&)>& check) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return std::nullopt;
  try {
    std::string u;
    World w = load_checkpoint(path, &u);
    if (check) check(w, u);
    if (user) *user = std::move(u);
    return w;
  } catch (const std::exception& e) {
    const std::string aside = path + ".corrupt";
    fs::rename(path, aside, ec);
    hooks.info(
        "warning: " + what + " " + path + " does not load (" + e.what() + "); " +
        (ec ? "it could not be moved aside either (" + ec.message() + ")" : "moved aside to " + aside) +
        "; recomputing it");
    if (ec) fs::remove(path, ec);
    return std::nullopt;
  }
}

}  // namespace dem::ringshear
