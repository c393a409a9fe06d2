// Strict reading of TOML input files (toml++). Every value read is checked for type and range; every
// key not read is an error that names the file, the line and the key and suggests the closest valid
// key. Used by every layer that reads input files (scene runner, ring-shear configuration, sweeps,
// calibration settings); knows nothing of DEM.
#pragma once

#include <toml++/toml.h>

#include <array>
#include <cstdint>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace common {

// "file:line: key: what" — the message of every input error.
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& file, int line, const std::string& key, const std::string& what);
  std::string file;
  int line;
  std::string key;
  std::string reason;
};

// Levenshtein-closest candidate, or "" if none is reasonably close.
std::string closest_key(const std::string& key, const std::vector<std::string>& candidates);

// Parses a file; parse errors become InputError with the line.
toml::table parse_file(const std::string& path);

class TableReader {
 public:
  TableReader(const toml::table& t, std::string file, std::string prefix);

  bool has(const std::string& key);
  double number(const std::string& key, double def);
  double required_number(const std::string& key);
  std::int64_t integer(const std::string& key, std::int64_t def);
  bool boolean(const std::string& key, bool def);
  std::string string(const std::string& key, const std::string& def);
  std::array<double, 3> triple(const std::string& key, const std::array<double, 3>& def);  // [x, y, z]
  std::vector<std::int64_t> integers(const std::string& key);
  std::vector<double> numbers(const std::string& key);
  std::optional<TableReader> table(const std::string& key);
  std::vector<TableReader> tables(const std::string& key);  // array of tables [[key]]

  // Range checks on a value already read (error at the key's line).
  void require(bool ok, const std::string& key, const std::string& what) const;
  int line_of(const std::string& key) const;
  std::string full_key(const std::string& key) const { return prefix_.empty() ? key : prefix_ + "." + key; }
  const std::string& file() const { return file_; }

  // Throws on the first key that was never asked for.
  void finish() const;

 private:
  const toml::node* get(const std::string& key);
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;
  const toml::table* t_;
  std::string file_;
  std::string prefix_;
  std::vector<std::string> known_;
};

}  // namespace common
