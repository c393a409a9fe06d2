#include "study/sweep.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "dem/common/names.hpp"
#include "dem/common/strings.hpp"
#include "dem/common/toml_input.hpp"
#include "dem/common/work_limits.hpp"
#include "dem/ringshear/plausibility.hpp"
#include "dem/ringshear/run_case.hpp"

namespace study {

namespace fs = std::filesystem;
using common::InputError;
using dem::ringshear::Override;
using dem::ringshear::Overrides;

namespace {

std::string toml_text(const toml::node& n, const std::string& file) {
  std::ostringstream o;
  if (const toml::array* a = n.as_array()) {
    o << "[";
    for (std::size_t k = 0; k < a->size(); ++k) o << (k ? ", " : "") << toml_text(*a->get(k), file);
    o << "]";
  } else if (auto s = n.value_exact<std::string>()) {
    o << '"' << *s << '"';
  } else if (auto d = n.value_exact<double>()) {
    o << dem::ringshear::toml_number(*d);
  } else if (auto i = n.value_exact<std::int64_t>()) {
    o << *i;
  } else if (auto b = n.value_exact<bool>()) {
    o << (*b ? "true" : "false");
  } else {
    throw InputError(file, static_cast<int>(n.source().begin.line), "",
                     "sweep values must be numbers, strings, booleans or arrays of them");
  }
  return o.str();
}

// Display form of a value for ids: strings unquoted, numbers as written.
std::string plain(const std::string& v) {
  if (const std::string u = common::unquote(v); u.size() != v.size()) return u;
  std::string s = v;
  if (s.size() > 2 && s.substr(s.size() - 2) == ".0") s.resize(s.size() - 2);
  return s;
}

// [A-Za-z0-9._-], no ".."; not shortened (a too long id is an error that says so)
std::string sanitize(std::string s) {
  for (char& c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_')) c = '_';
  for (std::size_t k; (k = s.find("..")) != std::string::npos;) s.replace(k, 2, "_");
  return s;
}

// The value of an axis entry for duplicate detection: numbers by value (200 and 200.0 are the same).
std::string value_key(const std::string& text) {
  char* end = nullptr;
  const double d = std::strtod(text.c_str(), &end);
  if (!text.empty() && *end == '\0') return dem::ringshear::toml_number(d);
  return text;
}

const std::set<std::string> kPaperAxes{"loading.shear_rate_deg_per_s", "loading.normal_stress_kPa",
                                       "contact.ball_ball.mu_r"};

struct AxisSpec {
  std::string key;
  int line;
  std::vector<std::string> values;
};

}  // namespace

Plan make_plan(const std::string& path, const Overrides& cli) {
  Plan plan;
  plan.sweep_file = path;
  plan.name = fs::path(path).stem().string();
  const toml::table root = common::parse_file(path);
  const toml::node* sweep_node = root.get("sweep");
  const auto keys = dem::ringshear::valid_keys();

  std::vector<AxisSpec> axes;
  Overrides common;
  std::vector<std::pair<std::string, Overrides>> explicit_cases;
  struct VariantSpec {
    std::string id;
    Overrides set;
    std::vector<std::pair<std::string, std::string>> where;  // axis key -> value text (value_key form)
  };
  std::vector<VariantSpec> variants;
  std::string mode = "grid";
  std::int64_t replicates = 1;

  if (!sweep_node) {
    plan.base_file = path;  // a plain case file: the study is named after its [case] name
    if (const std::string why = dem::ringshear::empty_case_file_problem(path); !why.empty())
      throw InputError(path, 0, "", why);
    plan.name = dem::ringshear::read_config(path, cli).name;
  } else {
    const toml::table* st = sweep_node->as_table();
    if (!st)
      throw InputError(path, static_cast<int>(sweep_node->source().begin.line), "sweep",
                       "expected a table [sweep]");
    // every other top-level table of a sweep file would be ignored: refuse it
    for (const auto& [k, v] : root)
      if (k.str() != "sweep")
        throw InputError(path, static_cast<int>(v.source().begin.line), std::string(k.str()),
                         "a sweep file holds only [sweep]; put case keys in the base file or in [sweep.set]");
    common::TableReader sr(*st, path, "sweep");
    const bool named = sr.has("name");
    plan.name = sr.string("name", plan.name);
    if (const std::string why = common::name_problem(plan.name); !why.empty())
      sr.require(false, "name",
                 named ? why
                       : "the study is named after the file, and its name \"" + plan.name + "\" " + why +
                             "; give [sweep] name = \"...\"");
    const std::string base = sr.string("base", "");
    sr.require(!base.empty(), "base",
               "missing: the case file the sweep starts from, e.g. base = \"paper.toml\"");
    plan.base_file = (fs::path(path).parent_path() / base).lexically_normal().string();
    sr.require(fs::exists(plan.base_file), "base", "not found (no such file): " + plan.base_file);
    sr.require(!fs::is_directory(plan.base_file), "base",
               plan.base_file + " is a directory; expected a case file (TOML)");
    {
      const std::string why = dem::ringshear::empty_case_file_problem(plan.base_file);
      sr.require(why.empty(), "base", plan.base_file + ": " + why);
    }
    mode = sr.string("mode", "grid");
    sr.require(mode == "grid" || mode == "zip", "mode", "expected \"grid\" or \"zip\"");
    replicates = sr.integer("replicates", 1);
    sr.require(replicates >= 1 && replicates <= 1000, "replicates", "must be in 1..1000");
    auto check_key = [&](const std::string& k, int line) {
      if (std::find(keys.begin(), keys.end(), k) != keys.end()) return;
      const std::string hint = common::closest_key(k, keys);
      throw InputError(
          path, line, k,
          "not a config key" + (hint.empty() ? std::string() : "; did you mean '" + hint + "'?"));
    };
    auto read_set = [&](const toml::table& t) {
      Overrides o;
      for (const auto& [k, v] : t) {
        const int line = static_cast<int>(v.source().begin.line);
        check_key(std::string(k.str()), line);
        o.push_back({std::string(k.str()), toml_text(v, path), path, line});
      }
      return o;
    };
    if (sr.has("set")) {
      auto t = st->get("set")->as_table();
      sr.require(t != nullptr, "set", "expected a table of key = value");
      common = read_set(*t);
    }
    if (sr.has("axes")) {
      auto t = st->get("axes")->as_table();
      sr.require(t != nullptr, "axes", "expected a table of key = [values]");
      for (const auto& [k, v] : *t) {
        const int line = static_cast<int>(v.source().begin.line);
        check_key(std::string(k.str()), line);
        const toml::array* a = v.as_array();
        if (!a || a->empty())
          throw InputError(path, line, std::string(k.str()), "an axis needs a non-empty list of values");
        AxisSpec ax{std::string(k.str()), line, {}};
        std::set<std::string> seen_values;
        for (const auto& e : *a) {
          ax.values.push_back(toml_text(e, path));
          if (!seen_values.insert(value_key(ax.values.back())).second)
            throw InputError(path, static_cast<int>(e.source().begin.line), ax.key,
                             "the value " + ax.values.back() +
                                 " is given twice (every case would run twice under one id)");
        }
        axes.push_back(std::move(ax));
      }
    }
    if (sr.has("case")) {
      const toml::array* a = st->get("case")->as_array();
      sr.require(a != nullptr, "case", "expected an array of tables [[sweep.case]]");
      for (std::size_t k = 0; k < a->size(); ++k) {
        const toml::table* ct = a->get(k)->as_table();
        sr.require(ct != nullptr, "case", "expected an array of tables [[sweep.case]]");
        common::TableReader cr(*ct, path, "sweep.case[" + std::to_string(k) + "]");
        const std::string id = cr.string("id", "");
        if (cr.has("id")) {
          const std::string why = common::name_problem(id);
          cr.require(why.empty(), "id", "case id " + why);
          for (const auto& [other, unused] : explicit_cases)
            cr.require(other != id, "id", "case id \"" + id + "\" is given twice");
        }
        Overrides o;
        if (cr.has("set")) {
          auto t = ct->get("set")->as_table();
          cr.require(t != nullptr, "set", "expected an inline table { key = value, ... }");
          o = read_set(*t);
        }
        cr.finish();
        explicit_cases.emplace_back(id, std::move(o));
      }
    }
    if (sr.has("variant")) {
      const toml::array* a = st->get("variant")->as_array();
      sr.require(a != nullptr, "variant", "expected an array of tables [[sweep.variant]]");
      for (std::size_t k = 0; k < a->size(); ++k) {
        const toml::table* vt = a->get(k)->as_table();
        sr.require(vt != nullptr, "variant", "expected an array of tables [[sweep.variant]]");
        common::TableReader vr(*vt, path, "sweep.variant[" + std::to_string(k) + "]");
        VariantSpec v;
        v.id = vr.string("id", "");
        vr.require(!v.id.empty(), "id", "missing: a variant needs an id (it ends the case ids: HR-200.<id>)");
        const std::string why = common::name_problem(v.id);
        vr.require(why.empty(), "id", "variant id " + why);
        vr.require(v.id != "base", "id", "\"base\" names the cases without a variant; choose another id");
        for (const VariantSpec& other : variants)
          vr.require(other.id != v.id, "id", "variant id \"" + v.id + "\" is given twice");
        vr.require(vr.has("set"), "set", "missing: the keys this variant changes, set = { key = value }");
        auto t = vt->get("set")->as_table();
        vr.require(t != nullptr && !t->empty(), "set",
                   "expected a non-empty inline table { key = value, ... }");
        v.set = read_set(*t);
        for (const Override& o : v.set)
          if (std::any_of(axes.begin(), axes.end(), [&](const AxisSpec& ax) { return ax.key == o.key; }))
            throw InputError(
                path, o.line, o.key,
                "is a sweep axis; a variant changes other keys (to restrict it to some axis values, "
                "use where = { key = value })");
        if (vr.has("where")) {
          auto w = vt->get("where")->as_table();
          vr.require(w != nullptr, "where", "expected an inline table { axis key = value, ... }");
          for (const auto& [wk, wv] : *w) {
            const std::string key(wk.str());
            const int line = static_cast<int>(wv.source().begin.line);
            const bool is_axis =
                std::any_of(axes.begin(), axes.end(), [&](const AxisSpec& ax) { return ax.key == key; });
            if (!is_axis)
              throw InputError(path, line, key,
                               "a variant's where names sweep axes only (this is not one of [sweep.axes])");
            v.where.emplace_back(key, value_key(toml_text(wv, path)));
          }
        }
        vr.finish();
        variants.push_back(std::move(v));
      }
      sr.require(!axes.empty(), "variant", "variants are crossed with the axes: give [sweep.axes] as well");
    }
    sr.finish();
    if (mode == "zip")
      for (const AxisSpec& a : axes)
        if (a.values.size() != axes.front().values.size())
          throw InputError(path, a.line, a.key,
                           "zip mode needs axes of equal length (" +
                               std::to_string(axes.front().values.size()) + " vs " +
                               std::to_string(a.values.size()) + ")");
  }
  for (const AxisSpec& a : axes) plan.axes.push_back(a.key);
  if (!variants.empty()) plan.axes.push_back(kVariantAxis);
  if (replicates > 1) plan.axes.push_back("case.seed");

  // the number of cases, before expanding anything (a 1e7-case grid would exhaust the memory)
  {
    double n = axes.empty() ? (explicit_cases.empty() ? 1.0 : 0.0) : 1.0;
    if (!axes.empty()) {
      if (mode == "zip") {
        n = static_cast<double>(axes.front().values.size());
      } else {
        for (const AxisSpec& a : axes) n *= static_cast<double>(a.values.size());
      }
    }
    n = (n * static_cast<double>(1 + variants.size()) + static_cast<double>(explicit_cases.size())) *
        static_cast<double>(replicates);
    const double limit = common::work_limits().cases;
    if (n > limit) {
      std::string shape;
      for (const AxisSpec& a : axes)
        shape += (shape.empty() ? "" : mode == "zip" ? " zip " : " x ") + std::to_string(a.values.size());
      throw InputError(path, axes.empty() ? 0 : axes.front().line, axes.empty() ? "sweep.case" : "sweep.axes",
                       "the plan has " + common::g3(n) + " cases (" + (shape.empty() ? "explicit" : shape) +
                           (replicates > 1 ? ", x " + std::to_string(replicates) + " replicates" : "") + ")" +
                           common::limit_note(limit));
    }
  }

  // combinations of axis values (indices)
  std::vector<std::vector<std::size_t>> combos;
  if (!axes.empty()) {
    if (mode == "zip") {
      for (std::size_t i = 0; i < axes.front().values.size(); ++i)
        combos.push_back(std::vector<std::size_t>(axes.size(), i));
    } else {
      combos.push_back({});
      for (const AxisSpec& a : axes) {
        std::vector<std::vector<std::size_t>> next;
        for (const auto& c : combos)
          for (std::size_t i = 0; i < a.values.size(); ++i) {
            auto d = c;
            d.push_back(i);
            next.push_back(std::move(d));
          }
        combos = std::move(next);
      }
    }
  } else if (explicit_cases.empty()) {
    combos.push_back({});  // the base case alone
  }

  struct Raw {
    std::string id;
    std::string variant;  // appended to an id built from the axis values
    Overrides o;
    std::vector<std::pair<std::string, std::string>> values;
  };
  std::vector<Raw> raws;
  for (const auto& c : combos) {
    Raw r;
    r.o = common;
    for (std::size_t k = 0; k < axes.size(); ++k) {
      r.o.push_back({axes[k].key, axes[k].values[c[k]], path, axes[k].line});
      r.values.emplace_back(axes[k].key, axes[k].values[c[k]]);
    }
    // each variant that applies to this combination, after the combination itself (the variant's
    // keys come last, so they win over sweep.set)
    std::vector<Raw> crossed;
    for (const VariantSpec& v : variants) {
      const bool applies = std::all_of(v.where.begin(), v.where.end(), [&](const auto& w) {
        for (std::size_t k = 0; k < axes.size(); ++k)
          if (axes[k].key == w.first) return value_key(axes[k].values[c[k]]) == w.second;
        return false;
      });
      if (!applies) continue;
      Raw x = r;
      x.variant = v.id;
      x.o.insert(x.o.end(), v.set.begin(), v.set.end());
      x.values.emplace_back(kVariantAxis, v.id);
      crossed.push_back(std::move(x));
    }
    if (!variants.empty()) r.values.emplace_back(kVariantAxis, "base");
    raws.push_back(std::move(r));
    for (Raw& x : crossed) raws.push_back(std::move(x));
  }
  for (auto& [id, o] : explicit_cases) {
    Raw r;
    r.id = id;
    r.o = common;
    r.o.insert(r.o.end(), o.begin(), o.end());
    for (const Override& x : o) r.values.emplace_back(x.key, x.value);
    raws.push_back(std::move(r));
  }

  const bool paper_ids =
      std::all_of(axes.begin(), axes.end(), [](const AxisSpec& a) { return kPaperAxes.count(a.key) > 0; });
  for (Raw& r : raws)
    for (std::int64_t rep = 0; rep < replicates; ++rep) {
      Case c;
      c.overrides = r.o;
      c.axis_values = r.values;
      c.config =
          dem::ringshear::read_config(plan.base_file, c.overrides);  // validates (throws with location)
      if (replicates > 1) {
        const std::int64_t seed = c.config.seed + rep;
        c.overrides.push_back({"case.seed", std::to_string(seed), path, 0});
        c.axis_values.emplace_back("case.seed", std::to_string(seed));
        c.config.seed = seed;
      }
      for (const Override& o : cli) c.overrides.push_back(o);
      c.config = dem::ringshear::read_config(plan.base_file, c.overrides);
      c.config.name = plan.name;
      if (!r.id.empty()) {
        c.id = sanitize(r.id);
      } else if (paper_ids) {
        c.id = dem::ringshear::case_id(c.config);
      } else {
        std::string id;
        for (const auto& [k, v] : r.values) {
          if (k == kVariantAxis) continue;  // appended below
          const auto dot = k.rfind('.');
          id += (id.empty() ? "" : "_") + k.substr(dot + 1) + "-" + plain(v);
        }
        c.id = sanitize(id.empty() ? dem::ringshear::case_id(c.config) : id);
      }
      if (!r.variant.empty()) c.id += "." + r.variant;
      if (replicates > 1) c.id += "-s" + std::to_string(c.config.seed);
      if (const std::string why = common::name_problem(c.id); !why.empty())
        throw InputError(path, axes.empty() ? 0 : axes.front().line, "sweep.axes",
                         "the case id \"" + c.id + "\" built from the axis values " + why +
                             "; give the cases explicit ids ([[sweep.case]] id = \"...\")");
      c.config_hash = dem::ringshear::config_hash(c.config);
      c.specimen_key = dem::ringshear::specimen_key(c.config);
      plan.cases.push_back(std::move(c));
    }

  // ids must be unique: an explicit id may not repeat another case's; ids built from the axis values
  // (the paper's nomenclature can give two cases one id) are numbered
  std::map<std::string, int> seen;
  std::map<std::string, std::string> by_hash;
  std::set<std::string> explicit_ids;
  for (const auto& [id, o] : explicit_cases)
    if (!id.empty()) explicit_ids.insert(id);
  for (Case& c : plan.cases) {
    if (seen[c.id]++ > 0) {
      if (explicit_ids.count(c.id))
        throw InputError(path, 0, "sweep.case", "case id \"" + c.id + "\" is also the id of another case");
      c.id += "-" + std::to_string(seen[c.id]);
    }
    auto [it, fresh] = by_hash.emplace(c.config_hash, c.id);
    if (!fresh)
      throw InputError(path, 0, "sweep",
                       "cases " + it->second + " and " + c.id + " have the same configuration (" +
                           c.config_hash + "): the same case would run twice");
  }
  return plan;
}

std::string describe(const Plan& p) {
  std::ostringstream o;
  std::set<std::string> specimens;
  for (const Case& c : p.cases) specimens.insert(c.specimen_key);
  double work = 0.0, biggest = 0.0;
  for (const Case& c : p.cases) {
    const double w = dem::ringshear::estimate_work(c.config).particle_steps();
    work += w;
    biggest = std::max(biggest, w);
  }
  o << "study " << p.name << ": " << p.cases.size() << " case(s), " << specimens.size()
    << " distinct specimen(s); base " << p.base_file << "\n";
  o << "  estimated work at most " << common::g3(work) << " particle-steps (largest case "
    << common::g3(biggest) << "; preparation counted in full for every case)\n";
  for (std::size_t k = 0; k < p.cases.size(); ++k) {
    const Case& c = p.cases[k];
    o << "  " << (k + 1) << ". " << c.id << "  [config " << c.config_hash << ", specimen " << c.specimen_key
      << "]";
    for (const auto& [key, v] : c.axis_values) o << "  " << key << "=" << plain(v);
    o << "\n";
  }
  return o.str();
}

}  // namespace study
