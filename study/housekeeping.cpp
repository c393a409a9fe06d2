#include "study/housekeeping.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "dem/common/names.hpp"

namespace study {

namespace fs = std::filesystem;

namespace {
std::string command_line() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (char& c : all)
    if (c == '\0') c = ' ';
  while (!all.empty() && all.back() == ' ') all.pop_back();
  return all;
}
}  // namespace

DirLock::DirLock(const std::string& dir) {
  fs::create_directories(dir);
  const std::string path = dir + "/.lock";
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error("cannot open the lock file " + path + ": " + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int e = errno;
    std::string holder;
    {
      std::ifstream in(path);
      std::getline(in, holder);
    }
    ::close(fd_);
    fd_ = -1;
    if (e == EWOULDBLOCK)
      throw FolderInUse(dir + " is in use by another process (" +
                        (holder.empty() ? std::string("unknown holder") : common::printable(holder, 300)) +
                        "): two processes on one folder would redo every case and mix their logs; wait for "
                        "it to finish, stop it, or give this run another --out");
    throw std::runtime_error("cannot lock " + path + ": " + std::strerror(e));
  }
  char host[256] = "?";
  ::gethostname(host, sizeof host - 1);
  const std::time_t t = std::time(nullptr);
  char when[64];
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  const std::string info = "pid " + std::to_string(::getpid()) + " on host " + host + " since " + when +
                           ": " + command_line() + "\n";
  // best effort: the lock itself is the flock, the text only says who holds it
  if (::ftruncate(fd_, 0) == 0) {
    const ssize_t n = ::pwrite(fd_, info.data(), info.size(), 0);
    (void)n;
  }
}

DirLock::~DirLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock; the file stays (removing it would race)
}

int remove_stale_temporaries(const std::string& dir, int depth, double min_age_s,
                             const std::function<void(const std::string&)>& log) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  int removed = 0;
  const auto now = fs::file_time_type::clock::now();
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path p = it->path();
    if (it->is_directory(ec)) {
      if (depth > 0) removed += remove_stale_temporaries(p.string(), depth - 1, min_age_s, log);
      continue;
    }
    const std::string name = p.filename().string();
    const auto at = name.rfind(".tmp.");
    if (at == std::string::npos || at == 0) continue;
    const std::string pid_text = name.substr(at + 5);
    if (pid_text.empty() || pid_text.find_first_not_of("0123456789") != std::string::npos) continue;
    const long pid = std::strtol(pid_text.c_str(), nullptr, 10);
    if (pid <= 0 || (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH)) continue;  // writer alive
    const auto mtime = fs::last_write_time(p, ec);
    if (ec) continue;
    if (std::chrono::duration<double>(now - mtime).count() < min_age_s) continue;
    if (fs::remove(p, ec) && !ec) {
      ++removed;
      if (log) log("removed " + p.string() + " (left by an interrupted write of process " + pid_text + ")");
    }
  }
  return removed;
}

}  // namespace study
