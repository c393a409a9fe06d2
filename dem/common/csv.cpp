#include "dem/common/csv.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "dem/common/files.hpp"

namespace common {

namespace {
const std::string kEmpty;

bool blank(const std::vector<std::string>& rec) {
  return rec.size() == 1 && rec[0].empty();
}
}  // namespace

std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char ch : s) o += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return o + "\"";
}

std::vector<std::vector<std::string>> parse_csv(std::string_view text) {
  std::vector<std::vector<std::string>> out;
  std::vector<std::string> rec;
  std::string field;
  bool quoted = false;
  auto end_record = [&] {
    rec.push_back(std::move(field));
    field.clear();
    if (!blank(rec)) out.push_back(std::move(rec));
    rec.clear();
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c != '"') {
        field += c;
      } else if (i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else {
        quoted = false;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      rec.push_back(std::move(field));
      field.clear();
    } else if (c == '\n') {
      end_record();
    } else if (c != '\r') {
      field += c;
    }
  }
  if (!field.empty() || !rec.empty()) end_record();
  return out;
}

double parse_number(const std::string& cell) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::size_t b = cell.find_first_not_of(" \t");
  if (b == std::string::npos) return nan;
  const char* start = cell.c_str() + b;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(start, &end);
  if (end == start) return nan;
  while (*end == ' ' || *end == '\t') ++end;
  return *end == '\0' ? v : nan;
}

int CsvTable::column(std::string_view name) const {
  for (std::size_t k = 0; k < header.size(); ++k)
    if (header[k] == name) return static_cast<int>(k);
  return -1;
}

const std::string& CsvTable::cell(std::size_t row, std::string_view name) const {
  const int c = column(name);
  if (c < 0 || row >= rows.size() || static_cast<std::size_t>(c) >= rows[row].size()) return kEmpty;
  return rows[row][static_cast<std::size_t>(c)];
}

double CsvTable::number(std::size_t row, std::string_view name) const {
  return parse_number(cell(row, name));
}

std::vector<double> CsvTable::numbers(std::string_view name) const {
  std::vector<double> v(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) v[r] = number(r, name);
  return v;
}

CsvTable read_csv(const std::string& path) {
  auto recs = parse_csv(read_text(path));
  CsvTable t;
  if (recs.empty()) return t;
  t.header = std::move(recs.front());
  t.rows.assign(std::make_move_iterator(recs.begin() + 1), std::make_move_iterator(recs.end()));
  return t;
}

std::string KeyValues::get(std::string_view key, const std::string& fallback) const {
  for (const auto& [k, v] : items)
    if (k == key) return v;
  return fallback;
}

double KeyValues::number(std::string_view key) const {
  return has(key) ? parse_number(get(key)) : std::nan("");
}

bool KeyValues::has(std::string_view key) const {
  for (const auto& kv : items)
    if (kv.first == key) return true;
  return false;
}

KeyValues read_key_values(const std::string& path) {
  return parse_key_values(read_text(path));
}

KeyValues parse_key_values(std::string_view text) {
  KeyValues kv;
  const auto recs = parse_csv(text);
  for (std::size_t r = 0; r < recs.size(); ++r) {
    const auto& rec = recs[r];
    if (r == 0 && rec.size() == 2 && rec[0] == "key" && rec[1] == "value") continue;
    std::string value;
    for (std::size_t k = 1; k < rec.size(); ++k) value += (k > 1 ? "," : "") + rec[k];
    kv.items.emplace_back(rec[0], value);
  }
  return kv;
}

}  // namespace common
