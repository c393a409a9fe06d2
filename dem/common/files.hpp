// Whole-file input and output shared by every layer: every output of the project is written atomically
// (a reader never sees a half-written file), every input read whole.
#pragma once

#include <exception>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace common {

// A file could not be read or written; the message names the file and the system's reason.
class FileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Writes `content` to a temporary file in the same directory, fsyncs it and renames it over `path`.
void write_file_atomic(const std::string& path, const std::string& content);

// Writes batches of files with write_file_atomic on a thread of its own, so that a long run goes on while
// the disk takes its time (an fsync of a 10 MB checkpoint measured 0.1-0.25 s on these machines). One batch
// at a time, its files in the given order; submit() first waits for the batch before it. A failed write
// throws its FileError from the next submit() or wait(). The destructor waits too, but swallows an error:
// call wait() where a write has to have landed.
class BackgroundWriter {
 public:
  using File = std::pair<std::string, std::string>;  // path, content
  BackgroundWriter() = default;
  BackgroundWriter(const BackgroundWriter&) = delete;
  BackgroundWriter& operator=(const BackgroundWriter&) = delete;
  ~BackgroundWriter();
  void submit(std::vector<File> files);
  void wait();

 private:
  std::thread thread_;
  std::exception_ptr error_;
};

// The whole file as bytes. Throws FileError when it cannot be read.
std::string read_text(const std::string& path);

}  // namespace common
