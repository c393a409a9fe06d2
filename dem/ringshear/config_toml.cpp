// Reading and writing case files through the schema (config_schema.hpp): --set overrides, the strict
// reader (unknown keys, ranges, then the cross-field checks of config_checks.cpp), the resolved TOML.
#include "dem/ringshear/config_toml.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <optional>
#include <sstream>

#include "dem/common/names.hpp"
#include "dem/common/toml_input.hpp"
#include "dem/ringshear/config_schema.hpp"

namespace dem::ringshear {

using common::InputError;
using common::TableReader;
using namespace schema;

namespace {

// ---------------------------------------------------------------- reader
struct ReadVisitor {
  TableReader root;
  std::map<std::string, std::optional<TableReader>> tables;
  std::optional<TableReader>* cur = nullptr;

  void section(const std::string& path, Phase) {
    auto it = tables.find(path);
    if (it == tables.end()) {
      std::optional<TableReader> t;
      const auto dot = path.find('.');
      if (dot == std::string::npos) {
        t = root.table(path);
      } else {
        auto& parent = tables.at(path.substr(0, dot));
        if (parent) t = parent->table(path.substr(dot + 1));
      }
      it = tables.emplace(path, std::move(t)).first;
    }
    cur = &it->second;
  }
  void check(double v, const std::string& key, const Range& r) {
    (*cur)->require(r.ok(v), key, "must be " + r.describe());
  }
  void number(const std::string& key, double& field, double scale, const Range& r, Tag = {}) {
    if (!*cur || !(*cur)->has(key)) return;
    const double v = (*cur)->number(key, 0.0);
    check(v, key, r);
    field = v * scale;
  }
  void optional_number(const std::string& key, std::optional<double>& field, const Range& r, Tag = {}) {
    if (!*cur || !(*cur)->has(key)) return;
    const double v = (*cur)->number(key, 0.0);
    check(v, key, r);
    field = v;
  }
  template <class I>
  void integer(const std::string& key, I& field, const Range& r, Tag = {}) {
    if (!*cur || !(*cur)->has(key)) return;
    const auto v = (*cur)->integer(key, 0);
    check(static_cast<double>(v), key, r);
    field = static_cast<I>(v);
  }
  void text(const std::string& key, std::string& field, Tag = {}) {
    if (!*cur || !(*cur)->has(key)) return;
    field = (*cur)->string(key, field);
    const std::string why = common::name_problem(field);
    (*cur)->require(why.empty(), key, why);
  }
  template <class E>
  void choice(const std::string& key, E& field, const Names<E>& names, Tag = {}) {
    if (!*cur || !(*cur)->has(key)) return;
    const std::string s = (*cur)->string(key, "");
    for (const auto& [n, e] : names)
      if (n == s) {
        field = e;
        return;
      }
    std::string valid;
    for (const auto& [n, e] : names) valid += (valid.empty() ? "" : ", ") + ("\"" + n + "\"");
    (*cur)->require(false, key, "\"" + s + "\" is not one of " + valid);
  }
  void list(const std::string& key, std::vector<double>& field, const Range& r, Tag = {}) {
    if (!*cur || !(*cur)->has(key)) return;
    field = (*cur)->numbers(key);
    for (double v : field) check(v, key, r);
  }
};

// ---------------------------------------------------------------- writer
struct WriteVisitor {
  std::ostringstream out;
  std::function<bool(Phase)> include;
  std::string sec;
  Phase sec_phase = Phase::shear;
  bool sec_written = false;
  void section(const std::string& s, Phase p) {
    sec = s;
    sec_phase = p;
    sec_written = false;
  }
  bool want(Tag t) {
    if (include && !include(t.value_or(sec_phase))) return false;
    if (!sec_written) {
      out << "\n[" << sec << "]\n";
      sec_written = true;
    }
    return true;
  }
  static std::string num(double v) { return toml_number(v); }
  void number(const std::string& key, double& field, double scale, const Range&, Tag t = {}) {
    if (want(t)) out << key << " = " << num(field / scale) << "\n";
  }
  void optional_number(const std::string& key, std::optional<double>& field, const Range&, Tag t = {}) {
    if (field && want(t)) out << key << " = " << num(*field) << "\n";  // unset: not written
  }
  template <class I>
  void integer(const std::string& key, I& field, const Range&, Tag t = {}) {
    if (want(t)) out << key << " = " << static_cast<long long>(field) << "\n";
  }
  void text(const std::string& key, std::string& field, Tag t = {}) {
    if (want(t)) out << key << " = \"" << field << "\"\n";
  }
  template <class E>
  void choice(const std::string& key, E& field, const Names<E>& names, Tag t = {}) {
    if (!want(t)) return;
    for (const auto& [n, e] : names)
      if (e == field) out << key << " = \"" << n << "\"\n";
  }
  void list(const std::string& key, std::vector<double>& field, const Range&, Tag t = {}) {
    if (!want(t)) return;
    out << key << " = [";
    for (std::size_t k = 0; k < field.size(); ++k) out << (k ? ", " : "") << num(field[k]);
    out << "]\n";
  }
};

struct KeyVisitor {
  std::vector<std::string> keys;
  std::string sec;
  void section(const std::string& s, Phase) { sec = s; }
  void add(const std::string& k) { keys.push_back(sec + "." + k); }
  void number(const std::string& k, double&, double, const Range&, Tag = {}) { add(k); }
  void optional_number(const std::string& k, std::optional<double>&, const Range&, Tag = {}) { add(k); }
  template <class I>
  void integer(const std::string& k, I&, const Range&, Tag = {}) {
    add(k);
  }
  void text(const std::string& k, std::string&, Tag = {}) { add(k); }
  template <class E>
  void choice(const std::string& k, E&, const Names<E>&, Tag = {}) {
    add(k);
  }
  void list(const std::string& k, std::vector<double>&, const Range&, Tag = {}) { add(k); }
};

// One number of the configuration by its key, in the key's unit: what to_toml writes for it (field / scale),
// and what read_config stores for it (value x scale). Texts, choices and lists are not numbers.
struct NumberVisitor {
  std::string key;               // "section.key"
  std::optional<double> set_to;  // set: the value in the key's unit; empty: get
  std::optional<double> got;     // get: the value, when the key is a number that is set
  bool found = false, numeric = false;
  std::string sec;
  void section(const std::string& s, Phase) { sec = s; }
  bool is(const std::string& k) {
    const bool hit = !found && key.size() == sec.size() + 1 + k.size() &&
                     key.compare(0, sec.size(), sec) == 0 && key[sec.size()] == '.' &&
                     key.compare(sec.size() + 1, k.size(), k) == 0;
    found = found || hit;
    return hit;
  }
  void check(const Range& r) {
    if (!r.ok(*set_to))
      throw InputError("set_config_number", 0, key,
                       "must be " + r.describe() + " (given as " + toml_number(*set_to) + ")");
  }
  void number(const std::string& k, double& field, double scale, const Range& r, Tag = {}) {
    if (!is(k)) return;
    numeric = true;
    if (!set_to) {
      got = field / scale;
      return;
    }
    check(r);
    field = *set_to * scale;
  }
  void optional_number(const std::string& k, std::optional<double>& field, const Range& r, Tag = {}) {
    if (!is(k)) return;
    numeric = true;
    if (!set_to) {
      got = field;
      return;
    }
    check(r);
    field = *set_to;
  }
  template <class I>
  void integer(const std::string& k, I& field, const Range& r, Tag = {}) {
    if (!is(k)) return;
    numeric = true;
    if (!set_to) {
      got = static_cast<double>(field);
      return;
    }
    check(r);
    if (std::trunc(*set_to) != *set_to) throw InputError("set_config_number", 0, key, "must be an integer");
    field = static_cast<I>(*set_to);
  }
  void text(const std::string& k, std::string&, Tag = {}) { (void)is(k); }
  template <class E>
  void choice(const std::string& k, E&, const Names<E>&, Tag = {}) {
    (void)is(k);
  }
  void list(const std::string& k, std::vector<double>&, const Range&, Tag = {}) { (void)is(k); }
};

// Applies one --set override to the parsed document, creating tables as needed.
void apply_override(toml::table& root, const Override& o) {
  const std::string& key = o.key;
  const std::string& value = o.value;
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const auto dot = key.find('.', start);
    parts.push_back(key.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  toml::table* t = &root;
  for (std::size_t k = 0; k + 1 < parts.size(); ++k) {
    toml::node* n = t->get(parts[k]);
    if (!n) {
      t->insert(parts[k], toml::table{});
      n = t->get(parts[k]);
    }
    t = n->as_table();
    if (!t) throw InputError(o.origin, o.line, key, "'" + parts[k] + "' is not a table");
  }
  toml::table parsed;
  try {
    parsed = toml::parse(parts.back() + " = " + value, std::string_view("--set " + key));
  } catch (const toml::parse_error&) {
    // a bare word: take it as a string
    try {
      parsed = toml::parse(parts.back() + " = \"" + value + "\"", std::string_view("--set " + key));
    } catch (const toml::parse_error& e) {
      throw InputError(o.origin, o.line, key,
                       "cannot parse value '" + value + "': " + std::string(e.description()));
    }
  }
  t->insert_or_assign(parts.back(), *parsed.get(parts.back()));
}

}  // namespace

std::string schema::filtered_toml(const RingShearConfig& c, std::function<bool(Phase)> include) {
  RingShearConfig copy = c;
  WriteVisitor w;
  w.include = std::move(include);
  visit_fields(w, copy);
  return w.out.str();
}

std::string toml_number(double v) {
  // shortest of %.15g / %.16g / %.17g that reads back exactly
  char b[40];
  for (int prec = 15; prec <= 17; ++prec) {
    std::snprintf(b, sizeof b, "%.*g", prec, v);
    if (std::strtod(b, nullptr) == v) break;
  }
  std::string s(b);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

Overrides parse_overrides(const std::vector<std::string>& set_args, const std::string& option) {
  Overrides o;
  for (const auto& a : set_args) {
    const auto eq = a.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError("command line " + option, 0, a,
                       "expected key=value, e.g. " + option + " loading.normal_stress_kPa=500");
    o.push_back({a.substr(0, eq), a.substr(eq + 1), "command line " + option});
  }
  return o;
}

std::vector<std::string> valid_keys() {
  RingShearConfig c;
  KeyVisitor k;
  visit_fields(k, c);
  return k.keys;
}

std::optional<double> config_number(const RingShearConfig& c, const std::string& key) {
  RingShearConfig copy = c;
  NumberVisitor v;
  v.key = key;
  visit_fields(v, copy);
  return v.got;
}

void set_config_number(RingShearConfig& c, const std::string& key, double value) {
  NumberVisitor v;
  v.key = key;
  v.set_to = value;
  RingShearConfig copy = c;
  visit_fields(v, copy);
  if (!v.found) {
    const std::string hint = common::closest_key(key, valid_keys());
    throw InputError("set_config_number", 0, key,
                     "unknown key" + (hint.empty() ? std::string() : "; did you mean '" + hint + "'?"));
  }
  if (!v.numeric) throw InputError("set_config_number", 0, key, "not a number (a text, a choice or a list)");
  c = std::move(copy);
}

RingShearConfig read_config(const std::string& path, const Overrides& overrides) {
  toml::table root = common::parse_file(path);
  const auto keys = valid_keys();
  for (const Override& o : overrides) {
    if (std::find(keys.begin(), keys.end(), o.key) == keys.end()) {
      const std::string hint = common::closest_key(o.key, keys);
      throw InputError(o.origin, o.line, o.key,
                       "unknown key" + (hint.empty() ? std::string() : "; did you mean '" + hint + "'?"));
    }
    apply_override(root, o);
  }
  RingShearConfig c;
  ReadVisitor r{TableReader(root, path, ""), {}, nullptr};
  try {
    visit_fields(r, c);
  } catch (const InputError& e) {
    // a bad value given with --set: say so instead of pointing into the file
    for (auto it = overrides.rbegin(); it != overrides.rend(); ++it)  // the last one given wins
      if (it->key == e.key)
        throw InputError(it->origin, it->line, it->key, e.reason + " (given as " + it->value + ")");
    throw;
  }
  for (auto& [name, t] : r.tables)
    if (t) t->finish();
  r.root.finish();
  // profile strains given beyond the shear given (at the same or a later place: a base file's profiles
  // beyond a shear that an override shortened are simply not reached)
  {
    int rank_profiles = root["output"]["profile_strains"] ? 1 : 0,
        rank_shear = root["loading"]["shear_strain_max"] ? 1 : 0;
    const Override* from = nullptr;
    for (std::size_t k = 0; k < overrides.size(); ++k) {
      if (overrides[k].key == "output.profile_strains") {
        rank_profiles = static_cast<int>(k) + 2;
        from = &overrides[k];
      }
      if (overrides[k].key == "loading.shear_strain_max") rank_shear = static_cast<int>(k) + 2;
    }
    for (double g : c.output.profile_strains)
      if (rank_profiles > 0 && rank_profiles >= rank_shear && g > c.loading.shear_strain_max) {
        const std::string why =
            "profile strain " + toml_number(g) +
            " lies beyond the shear (loading.shear_strain_max = " + toml_number(c.loading.shear_strain_max) +
            "): it would never be taken";
        if (from) throw InputError(from->origin, from->line, from->key, why);
        auto it = r.tables.find("output");
        throw InputError(path,
                         it != r.tables.end() && it->second ? it->second->line_of("profile_strains") : 0,
                         "output.profile_strains", why);
      }
  }
  std::string key;
  const std::string why = physical_check(c, key);
  if (!why.empty()) {
    // a value given with --set or by a sweep: say so; otherwise point at the key's line in the file
    for (auto it = overrides.rbegin(); it != overrides.rend(); ++it)
      if (it->key == key) throw InputError(it->origin, it->line, key, why + " (given as " + it->value + ")");
    int line = 0;
    const auto dot = key.rfind('.');
    if (dot != std::string::npos) {
      auto it = r.tables.find(key.substr(0, dot));
      if (it != r.tables.end() && it->second) line = it->second->line_of(key.substr(dot + 1));
    }
    throw InputError(path, line, key, why);
  }
  return c;
}

std::string to_toml(const RingShearConfig& c) {
  return "# resolved ring-shear case configuration: every key, in the unit its name gives\n" +
         filtered_toml(c, nullptr);
}

// ---------------------------------------------------------------- derived quantities
double RingShearConfig::annulus_area() const {
  return kPi * (cell.outer_radius * cell.outer_radius - cell.inner_radius * cell.inner_radius);
}
std::int64_t RingShearConfig::simulated_particles() const {
  if (cell.sector_deg >= 360.0) return specimen.particles;
  return std::llround(static_cast<double>(specimen.particles) * ring_fraction());
}
double RingShearConfig::mean_radius() const {
  return 0.5 * (cell.outer_radius + cell.inner_radius);
}
double RingShearConfig::omega() const {
  return loading.shear_rate * kPi / 180.0;
}

ContactModel RingShearConfig::contact_model(bool rolling_resistance) const {
  ContactModel m;
  m.ball_ball = contact.ball_ball;
  m.ball_wall = contact.ball_wall;
  if (contact.stiffness_input == StiffnessInput::deformability) {
    const double r = 0.5 * specimen.diameter;
    m.ball_ball = from_deformability(contact.emod_ball_ball, contact.kratio, r, r, m.ball_ball);
    m.ball_wall = from_deformability(contact.emod_ball_wall, contact.kratio, r, 0.0, m.ball_wall);
  }
  m.dashpot_mode = contact.dashpot_mode;
  m.rolling = rolling_resistance ? contact.rolling : RollingModel::none;
  return m;
}

}  // namespace dem::ringshear
