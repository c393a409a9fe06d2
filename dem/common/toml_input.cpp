#include "dem/common/toml_input.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "dem/common/names.hpp"

namespace common {

namespace {
std::string format_message(const std::string& file, int line, const std::string& key,
                           const std::string& what) {
  std::string m = file;
  if (line > 0) m += ":" + std::to_string(line);
  m += ": ";
  if (!key.empty()) m += key + ": ";
  return printable(m + what);  // a hostile name or a binary file never reaches the terminal raw
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}
}  // namespace

InputError::InputError(const std::string& f, int l, const std::string& k, const std::string& what)
    : std::runtime_error(format_message(f, l, k, what)), file(f), line(l), key(k), reason(what) {}

std::string closest_key(const std::string& key, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = static_cast<std::size_t>(-1);
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(key, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  // accept when at most about a third of the characters differ, or the key is a prefix/suffix
  const std::size_t limit = std::max<std::size_t>(2, std::max(key.size(), best.size()) / 3);
  if (best_d <= limit) return best;
  for (const auto& c : candidates)
    if (c.find(key) != std::string::npos || key.find(c) != std::string::npos) return c;
  return {};
}

toml::table parse_file(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (!fs::exists(st)) throw InputError(path, 0, "", "not found");
  if (fs::is_directory(st)) throw InputError(path, 0, "", "is a directory; expected a TOML file");
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  if (in) ss << in.rdbuf();
  if (!in) throw InputError(path, 0, "", "cannot be read (permission denied?)");
  const std::string text = ss.str();
  if (!is_text(text))
    throw InputError(path, 0, "", "is not a text file (binary content); expected a TOML file");
  try {
    return toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    const int line = static_cast<int>(e.source().begin.line);
    throw InputError(path, line, "", std::string("TOML syntax error: ") + std::string(e.description()));
  }
}

TableReader::TableReader(const toml::table& t, std::string file, std::string prefix)
    : t_(&t), file_(std::move(file)), prefix_(std::move(prefix)) {}

const toml::node* TableReader::get(const std::string& key) {
  if (std::find(known_.begin(), known_.end(), key) == known_.end()) known_.push_back(key);
  return t_->get(key);
}

bool TableReader::has(const std::string& key) {
  return get(key) != nullptr;
}

int TableReader::line_of(const std::string& key) const {
  if (const toml::node* n = t_->get(key)) return static_cast<int>(n->source().begin.line);
  return static_cast<int>(t_->source().begin.line);
}

void TableReader::fail(const std::string& key, const std::string& what) const {
  throw InputError(file_, line_of(key), full_key(key), what);
}

void TableReader::require(bool ok, const std::string& key, const std::string& what) const {
  if (!ok) fail(key, what);
}

double TableReader::number(const std::string& key, double def) {
  const toml::node* n = get(key);
  if (!n) return def;
  double v = 0.0;
  if (auto d = n->value_exact<double>()) {
    v = *d;
  } else if (auto i = n->value_exact<std::int64_t>()) {
    v = static_cast<double>(*i);
  } else {
    fail(key, "expected a number");
  }
  if (!std::isfinite(v)) fail(key, "must be a finite number");
  return v;
}

double TableReader::required_number(const std::string& key) {
  if (!has(key)) {
    // a misspelt required key would otherwise only be reported as missing
    std::vector<std::string> unread;
    for (const auto& [k, v] : *t_)
      if (std::find(known_.begin(), known_.end(), std::string(k.str())) == known_.end())
        unread.emplace_back(k.str());
    const std::string near = closest_key(key, unread);
    std::string what = "missing (required number)";
    if (!near.empty())
      what += "; is '" + full_key(near) + "' (line " + std::to_string(line_of(near)) +
              ") a misspelling of '" + full_key(key) + "'?";
    fail(key, what);
  }
  return number(key, 0.0);
}

std::int64_t TableReader::integer(const std::string& key, std::int64_t def) {
  const toml::node* n = get(key);
  if (!n) return def;
  auto i = n->value_exact<std::int64_t>();
  if (!i) fail(key, "expected an integer");
  return *i;
}

bool TableReader::boolean(const std::string& key, bool def) {
  const toml::node* n = get(key);
  if (!n) return def;
  auto b = n->value_exact<bool>();
  if (!b) fail(key, "expected true or false");
  return *b;
}

std::string TableReader::string(const std::string& key, const std::string& def) {
  const toml::node* n = get(key);
  if (!n) return def;
  auto s = n->value_exact<std::string>();
  if (!s) fail(key, "expected a string");
  return *s;
}

std::array<double, 3> TableReader::triple(const std::string& key, const std::array<double, 3>& def) {
  const toml::node* n = get(key);
  if (!n) return def;
  const toml::array* a = n->as_array();
  if (!a || a->size() != 3) fail(key, "expected an array of 3 numbers, e.g. [0.0, 0.0, 1.0]");
  std::array<double, 3> v{};
  for (std::size_t k = 0; k < 3; ++k) {
    const toml::node& e = *a->get(k);
    if (auto d = e.value_exact<double>()) {
      v[k] = *d;
    } else if (auto i = e.value_exact<std::int64_t>()) {
      v[k] = static_cast<double>(*i);
    } else {
      fail(key, "expected an array of 3 numbers");
    }
  }
  for (double x : v)
    if (!std::isfinite(x)) fail(key, "must be finite");
  return v;
}

std::vector<std::int64_t> TableReader::integers(const std::string& key) {
  const toml::node* n = get(key);
  std::vector<std::int64_t> out;
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a) fail(key, "expected an array of integers");
  for (const auto& e : *a) {
    auto i = e.value_exact<std::int64_t>();
    if (!i) fail(key, "expected an array of integers");
    out.push_back(*i);
  }
  return out;
}

std::vector<double> TableReader::numbers(const std::string& key) {
  const toml::node* n = get(key);
  std::vector<double> out;
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a) fail(key, "expected an array of numbers, e.g. [0.01, 0.05]");
  for (const auto& e : *a) {
    if (auto d = e.value_exact<double>()) {
      out.push_back(*d);
    } else if (auto i = e.value_exact<std::int64_t>()) {
      out.push_back(static_cast<double>(*i));
    } else {
      fail(key, "expected an array of numbers");
    }
    if (!std::isfinite(out.back())) fail(key, "must be finite");
  }
  return out;
}

std::optional<TableReader> TableReader::table(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  const toml::table* t = n->as_table();
  if (!t) fail(key, "expected a table [" + full_key(key) + "]");
  return TableReader(*t, file_, full_key(key));
}

std::vector<TableReader> TableReader::tables(const std::string& key) {
  const toml::node* n = get(key);
  std::vector<TableReader> out;
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a) fail(key, "expected an array of tables [[" + full_key(key) + "]]");
  for (std::size_t k = 0; k < a->size(); ++k) {
    const toml::table* t = a->get(k)->as_table();
    if (!t) fail(key, "expected an array of tables [[" + full_key(key) + "]]");
    out.emplace_back(*t, file_, full_key(key) + "[" + std::to_string(k) + "]");
  }
  return out;
}

void TableReader::finish() const {
  for (const auto& [k, v] : *t_) {
    const std::string key(k.str());
    if (std::find(known_.begin(), known_.end(), key) != known_.end()) continue;
    const std::string hint = closest_key(key, known_);
    std::string what = "unknown key";
    if (!hint.empty())
      what += "; did you mean '" + full_key(hint) + "'?";
    else if (!known_.empty()) {
      what += "; valid keys here:";
      for (const auto& c : known_) what += " " + c;
    }
    throw InputError(file_, static_cast<int>(v.source().begin.line), full_key(key), what);
  }
}

}  // namespace common
