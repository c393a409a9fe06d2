#include "dem/common/gnuplot.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "dem/common/files.hpp"

extern char** environ;

namespace common {

namespace fs = std::filesystem;

std::string find_on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (!path) return "";
  std::stringstream ss(path);
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) dir = ".";
    const std::string candidate = dir + "/" + name;
    if (::access(candidate.c_str(), X_OK) == 0 && !fs::is_directory(candidate)) return candidate;
  }
  return "";
}

std::string gnuplot_quote(const std::string& s) {
  // A single-quoted gnuplot string interprets nothing but '' inside; what could still end it is a line
  // break (gnuplot reads the rest as the next command): every control character becomes a space, so a
  // title or label is always data, never a command.
  std::string o = "'";
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\'')
      o += "''";
    else if (u < 0x20 || u == 0x7f)
      o += ' ';
    else
      o += c;
  }
  return o + "'";
}

bool run_gnuplot(const std::string& gnuplot, const std::string& svg,
                 const std::function<std::string(const std::string&)>& script, std::string& error) {
  fs::create_directories(fs::path(svg).parent_path());
  const std::string tmp = svg + ".tmp", gp = svg + ".gp.tmp", log = svg + ".log.tmp";
  write_file_atomic(gp, script(tmp));
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  std::string exe = gnuplot;
  std::vector<char*> argv{exe.data(), const_cast<char*>(gp.c_str()), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  int status = 0;
  const bool ran = rc == 0 && waitpid(pid, &status, 0) == pid;
  std::error_code ec;
  const bool ok = ran && WIFEXITED(status) && WEXITSTATUS(status) == 0 && fs::file_size(tmp, ec) > 0 && !ec;
  if (ok) {
    fs::rename(tmp, svg);
  } else {
    std::ifstream in(log);
    std::string first;
    std::getline(in, first);
    error = !ran ? "could not start " + exe
                 : fmt::format("gnuplot failed (exit {}){}", WIFEXITED(status) ? WEXITSTATUS(status) : -1,
                               first.empty() ? "" : ": " + first);
  }
  fs::remove(tmp, ec);
  fs::remove(gp, ec);
  fs::remove(log, ec);
  return ok;
}

}  // namespace common
