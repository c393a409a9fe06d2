// Whole-file input and output shared by every layer: every output of the project is written atomically
// (a reader never sees a half-written file), every input read whole.
#pragma once

#include <stdexcept>
#include <string>

namespace common {

// A file could not be read or written; the message names the file and the system's reason.
class FileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Writes `content` to a temporary file in the same directory, fsyncs it and renames it over `path`.
void write_file_atomic(const std::string& path, const std::string& content);

// The whole file as bytes. Throws FileError when it cannot be read.
std::string read_text(const std::string& path);

}  // namespace common
