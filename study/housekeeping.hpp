// Housekeeping of output folders, shared by the study runners and calibrate:
//   * one process per folder: DirLock takes an exclusive flock(2) on <dir>/.lock for as long as it
//     lives and writes who holds it (pid, host, start time, command) into the file; a second process on
//     the same folder does not wait: it fails at once with FolderInUse, naming the holder (the kernel
//     releases the lock when the holder exits or is killed, so a lock is never stale);
//   * temporary files of writes that were killed (<file>.tmp.<pid>, see dem::write_file_atomic) are
//     removed on the next run once their writer is gone.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>

namespace study {

class FolderInUse : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class DirLock {
 public:
  // Creates dir if needed. Throws FolderInUse when another process holds it.
  explicit DirLock(const std::string& dir);
  ~DirLock();
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;

 private:
  int fd_ = -1;
};

// Removes <name>.tmp.<pid> files below dir (down to `depth` levels of folders) whose writer process is
// no longer running on this host and that are older than min_age_s; one log line per removed file.
// Returns the number removed.
int remove_stale_temporaries(const std::string& dir, int depth, double min_age_s,
                             const std::function<void(const std::string&)>& log);

}  // namespace study
