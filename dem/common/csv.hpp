// CSV tables of every layer (a study's summary.csv and study.csv, each case's timeseries.csv,
// metrics.csv, profile.csv, status.csv, a calibration's evaluations.csv ...): one quoting rule for
// writing (csv_cell), a small RFC 4180 reader (quoted fields, doubled quotes, CRLF), tables addressed
// by column name so that the column set may vary, and key,value files. (fast-cpp-csv-parser needs the
// column count at compile time, so it reads only the fixed-column targets files, calibration/targets.cpp.)
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace common {

// A field as written: quoted (with doubled quotes) when it contains a comma, a quote or a newline.
std::string csv_cell(const std::string& s);

// Every record of a CSV text; fields unquoted. Empty lines are skipped.
std::vector<std::vector<std::string>> parse_csv(std::string_view text);

// A number from a cell; NaN for an empty or unparsable cell.
double parse_number(const std::string& cell);

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  bool empty() const { return rows.empty(); }
  int column(std::string_view name) const;  // -1 when absent
  bool has(std::string_view name) const { return column(name) >= 0; }
  // "" when the column or cell is absent.
  const std::string& cell(std::size_t row, std::string_view name) const;
  double number(std::size_t row, std::string_view name) const;  // NaN when absent or empty
  std::vector<double> numbers(std::string_view name) const;     // a whole column (NaN where absent)
};

// The first record is the header. Throws FileError (dem/common/files.hpp) naming the file when it cannot
// be read.
CsvTable read_csv(const std::string& path);

// key,value files: the first field is the key, the rest of the record (re-joined with commas, so an
// unquoted value may contain commas) the value. A header record "key,value" is skipped.
class KeyValues {
 public:
  std::vector<std::pair<std::string, std::string>> items;
  std::string get(std::string_view key, const std::string& fallback = "") const;
  double number(std::string_view key) const;  // NaN when absent
  bool has(std::string_view key) const;
};
KeyValues read_key_values(const std::string& path);  // throws FileError when unreadable
KeyValues parse_key_values(std::string_view text);   // the same from a text

}  // namespace common
