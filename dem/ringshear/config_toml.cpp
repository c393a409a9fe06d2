#include "dem/ringshear/config_toml.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <optional>
#include <sstream>

#include "dem/hash.hpp"
#include "dem/ringshear/plausibility.hpp"
#include "dem/scene/names.hpp"
#include "dem/scene/toml_input.hpp"

namespace dem::ringshear {

using input::InputError;
using input::TableReader;

namespace {

// Bump when the preparation protocol changes, so that cached specimens of an older protocol are not
// reused.
const std::string kPreparationVersion = "prep-3\n";

// Allowed range of a number: lo < v (or <=), v < hi (or <=).
struct Range {
  double lo = -1e300;
  double hi = 1e300;
  bool lo_open = false;
  bool hi_open = false;
  std::string describe() const {
    auto num = [](double x) {
      char b[32];
      std::snprintf(b, sizeof b, "%g", x);
      return std::string(b);
    };
    std::string s;
    if (lo > -1e299) s += std::string(lo_open ? "> " : ">= ") + num(lo);
    if (hi < 1e299) s += (s.empty() ? "" : " and ") + std::string(hi_open ? "< " : "<= ") + num(hi);
    return s;
  }
  bool ok(double v) const { return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi); }
};
const Range kPositive{0.0, 1e300, true, false};
const Range kNonNegative{0.0, 1e300, false, false};
const Range kFraction{0.0, 1.0, false, true};  // [0, 1)
Range between(double lo, double hi) {
  return Range{lo, hi, false, false};
}

template <class E>
using Names = std::vector<std::pair<std::string, E>>;
const Names<RollingModel> kRolling{{"none", RollingModel::none},
                                   {"rrlinear", RollingModel::rrlinear},
                                   {"constant_torque", RollingModel::constant_torque}};
const Names<DashpotMode> kDashpot{{"full", DashpotMode::full},
                                  {"no_tension", DashpotMode::no_tension},
                                  {"slip", DashpotMode::slip},
                                  {"no_tension_slip", DashpotMode::no_tension_slip}};
const Names<StiffnessInput> kStiffness{{"explicit", StiffnessInput::explicit_values},
                                       {"deformability", StiffnessInput::deformability}};

// One description of every field, walked by the reader, the writer and the key list (so the three can
// never disagree). `scale` converts the file's unit to SI: value_SI = value_file * scale.
template <class V>
void visit_fields(V& v, RingShearConfig& c) {
  v.section("case");
  v.text("name", c.name);
  v.integer("seed", c.seed, between(0, 1e18));

  v.section("cell");
  v.number("outer_diameter_mm", c.cell.outer_radius, 0.5e-3, kPositive);
  v.number("inner_diameter_mm", c.cell.inner_radius, 0.5e-3, kPositive);
  v.number("height_mm", c.cell.height, 1e-3, kPositive);
  v.integer("flanges", c.cell.flanges, between(0, 360));
  v.number("flange_height_mm", c.cell.flange_height, 1e-3, kNonNegative);
  v.number("flange_thickness_mm", c.cell.flange_thickness, 1e-3, kPositive);

  v.section("specimen");
  v.integer("particles", c.specimen.particles, between(1, 1e8));
  v.number("diameter_mm", c.specimen.diameter, 1e-3, kPositive);
  v.number("radius_spread", c.specimen.radius_spread, 1.0, kFraction);
  v.number("density_kg_per_m3", c.specimen.density, 1.0, kPositive);
  v.number("cloud_solid_fraction", c.specimen.cloud_solid_fraction, 1.0, Range{0.0, 0.35, true, false});

  v.section("contact");
  v.choice("rolling_model", c.contact.rolling, kRolling);
  v.choice("dashpot_mode", c.contact.dashpot_mode, kDashpot);
  v.choice("stiffness_input", c.contact.stiffness_input, kStiffness);
  v.number("emod_ball_ball_Pa", c.contact.emod_ball_ball, 1.0, kPositive);
  v.number("emod_ball_wall_Pa", c.contact.emod_ball_wall, 1.0, kPositive);
  v.number("kratio", c.contact.kratio, 1.0, kPositive);
  for (auto [name, p] : {std::pair{"contact.ball_ball", &c.contact.ball_ball},
                         std::pair{"contact.ball_wall", &c.contact.ball_wall}}) {
    v.section(name);
    v.number("kn_N_per_m", p->kn, 1.0, kPositive);
    v.number("ks_N_per_m", p->ks, 1.0, kNonNegative);
    v.number("mu", p->mu, 1.0, kNonNegative);
    v.number("mu_r", p->mu_r, 1.0, kNonNegative);
    v.number("beta_n", p->beta_n, 1.0, between(0.0, 1.0));
    v.number("beta_s", p->beta_s, 1.0, between(0.0, 1.0));
  }

  v.section("preparation");
  v.number("deposit_local_damping", c.preparation.deposit_local_damping, 1.0, kFraction);
  v.number("local_damping", c.preparation.local_damping, 1.0, kFraction);
  v.number("deposit_ratio", c.preparation.deposit_ratio, 1.0, kPositive);
  v.number("deposit_max_time_s", c.preparation.deposit_max_time, 1.0, kPositive);
  v.number("platen_speed_mm_per_s", c.preparation.platen_speed, 1e-3, kPositive);
  v.number("platen_contact_stress_kPa", c.preparation.platen_contact_stress, 1e3, kPositive);
  v.number("equilibrium_ratio", c.preparation.equilibrium_ratio, 1.0, kPositive);
  v.number("equilibrium_max_time_s", c.preparation.equilibrium_max_time, 1.0, kNonNegative);
  v.number("servo_tolerance", c.preparation.servo_tolerance, 1.0, Range{0.0, 1.0, true, true});
  v.number("servo_ratio", c.preparation.servo_ratio, 1.0, kPositive);
  v.number("servo_max_time_s", c.preparation.servo_max_time, 1.0, kPositive);
  v.number("final_equilibrium_ratio", c.preparation.final_equilibrium_ratio, 1.0, kPositive);
  v.number("final_equilibrium_max_time_s", c.preparation.final_equilibrium_max_time, 1.0, kNonNegative);
  v.optional_number("ball_ball_mu", c.preparation.ball_ball_mu, kNonNegative);
  v.optional_number("ball_ball_mu_r", c.preparation.ball_ball_mu_r, kNonNegative);
  v.optional_number("ball_wall_mu", c.preparation.ball_wall_mu, kNonNegative);
  v.optional_number("ball_wall_mu_r", c.preparation.ball_wall_mu_r, kNonNegative);
  v.optional_number("deposit_ball_ball_mu", c.preparation.deposit_ball_ball_mu, kNonNegative);
  v.optional_number("deposit_ball_wall_mu", c.preparation.deposit_ball_wall_mu, kNonNegative);

  v.section("servo");
  v.number("gain_factor", c.servo.gain_factor, 1.0, Range{0.0, 1.0, true, false});
  v.number("max_speed_mm_per_s", c.servo.max_speed, 1e-3, kPositive);

  v.section("loading");
  v.number("normal_stress_kPa", c.loading.normal_stress, 1e3, kPositive);
  v.number("shear_rate_deg_per_s", c.loading.shear_rate, 1.0, kPositive);
  v.number("shear_strain_max", c.loading.shear_strain_max, 1.0, kPositive);
  v.number("local_damping", c.loading.local_damping, 1.0, kFraction);

  v.section("output");
  v.number("sample_strain", c.output.sample_strain, 1.0, kPositive);
  v.number("residual_strain_window", c.output.residual_window, 1.0, kPositive);
  v.list("profile_strains", c.output.profile_strains, kNonNegative);
  v.integer("profile_bins", c.output.profile_bins, between(1, 1000));
  v.integer("rve_count", c.output.rve_count, between(0, 1000));
  v.number("rve_radius_mm", c.output.rve_radius, 1e-3, kPositive);
  v.number("vtk_strain", c.output.vtk_strain, 1.0, kNonNegative);
  v.number("checkpoint_strain", c.output.checkpoint_strain, 1.0, kPositive);
  v.number("progress_seconds", c.output.progress_seconds, 1.0, kPositive);

  v.section("numerics");
  v.number("timestep_safety", c.numerics.timestep_safety, 1.0, Range{0.0, 1.0, true, false});
  v.number("dt_s", c.numerics.dt, 1.0, kNonNegative);
  v.number("skin_factor", c.numerics.skin_factor, 1.0, Range{0.0, 2.0, true, false});
  v.number("max_overlap_ratio", c.numerics.max_overlap_ratio, 1.0, Range{0.0, 1.0, true, false});
}

// ---------------------------------------------------------------- reader
struct ReadVisitor {
  TableReader root;
  std::map<std::string, std::optional<TableReader>> tables;
  std::optional<TableReader>* cur = nullptr;

  void section(const std::string& path) {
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
  void number(const std::string& key, double& field, double scale, const Range& r) {
    if (!*cur || !(*cur)->has(key)) return;
    const double v = (*cur)->number(key, 0.0);
    check(v, key, r);
    field = v * scale;
  }
  void optional_number(const std::string& key, std::optional<double>& field, const Range& r) {
    if (!*cur || !(*cur)->has(key)) return;
    const double v = (*cur)->number(key, 0.0);
    check(v, key, r);
    field = v;
  }
  template <class I>
  void integer(const std::string& key, I& field, const Range& r) {
    if (!*cur || !(*cur)->has(key)) return;
    const auto v = (*cur)->integer(key, 0);
    check(static_cast<double>(v), key, r);
    field = static_cast<I>(v);
  }
  void text(const std::string& key, std::string& field) {
    if (!*cur || !(*cur)->has(key)) return;
    field = (*cur)->string(key, field);
    const std::string why = input::name_problem(field);
    (*cur)->require(why.empty(), key, why);
  }
  template <class E>
  void choice(const std::string& key, E& field, const Names<E>& names) {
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
  void list(const std::string& key, std::vector<double>& field, const Range& r) {
    if (!*cur || !(*cur)->has(key)) return;
    field = (*cur)->numbers(key);
    for (double v : field) check(v, key, r);
  }
};

// ---------------------------------------------------------------- writer
struct WriteVisitor {
  std::ostringstream out;
  std::function<bool(const std::string&, const std::string&)> include;
  std::string sec;
  bool sec_written = false;
  void section(const std::string& s) {
    sec = s;
    sec_written = false;
  }
  bool want(const std::string& key) {
    if (include && !include(sec, key)) return false;
    if (!sec_written) {
      out << "\n[" << sec << "]\n";
      sec_written = true;
    }
    return true;
  }
  static std::string num(double v) { return toml_number(v); }
  void number(const std::string& key, double& field, double scale, const Range&) {
    if (want(key)) out << key << " = " << num(field / scale) << "\n";
  }
  void optional_number(const std::string& key, std::optional<double>& field, const Range&) {
    if (field && want(key)) out << key << " = " << num(*field) << "\n";  // unset: not written
  }
  template <class I>
  void integer(const std::string& key, I& field, const Range&) {
    if (want(key)) out << key << " = " << static_cast<long long>(field) << "\n";
  }
  void text(const std::string& key, std::string& field) {
    if (want(key)) out << key << " = \"" << field << "\"\n";
  }
  template <class E>
  void choice(const std::string& key, E& field, const Names<E>& names) {
    if (!want(key)) return;
    for (const auto& [n, e] : names)
      if (e == field) out << key << " = \"" << n << "\"\n";
  }
  void list(const std::string& key, std::vector<double>& field, const Range&) {
    if (!want(key)) return;
    out << key << " = [";
    for (std::size_t k = 0; k < field.size(); ++k) out << (k ? ", " : "") << num(field[k]);
    out << "]\n";
  }
};

struct KeyVisitor {
  std::vector<std::string> keys;
  std::string sec;
  void section(const std::string& s) { sec = s; }
  void add(const std::string& k) { keys.push_back(sec + "." + k); }
  void number(const std::string& k, double&, double, const Range&) { add(k); }
  void optional_number(const std::string& k, std::optional<double>&, const Range&) { add(k); }
  template <class I>
  void integer(const std::string& k, I&, const Range&) {
    add(k);
  }
  void text(const std::string& k, std::string&) { add(k); }
  template <class E>
  void choice(const std::string& k, E&, const Names<E>&) {
    add(k);
  }
  void list(const std::string& k, std::vector<double>&, const Range&) { add(k); }
};

std::string hex_hash(const std::string& s) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(fnv1a(s)));
  return b;
}

std::string filtered_toml(const RingShearConfig& c,
                          std::function<bool(const std::string&, const std::string&)> include) {
  RingShearConfig copy = c;
  WriteVisitor w;
  w.include = std::move(include);
  visit_fields(w, copy);
  return w.out.str();
}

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

Overrides parse_overrides(const std::vector<std::string>& set_args) {
  Overrides o;
  for (const auto& a : set_args) {
    const auto eq = a.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError("command line --set", 0, a,
                       "expected key=value, e.g. --set loading.normal_stress_kPa=500");
    o.push_back({a.substr(0, eq), a.substr(eq + 1)});
  }
  return o;
}

std::vector<std::string> valid_keys() {
  RingShearConfig c;
  KeyVisitor k;
  visit_fields(k, c);
  return k.keys;
}

RingShearConfig read_config(const std::string& path, const Overrides& overrides) {
  toml::table root = input::parse_file(path);
  const auto keys = valid_keys();
  for (const Override& o : overrides) {
    if (std::find(keys.begin(), keys.end(), o.key) == keys.end()) {
      const std::string hint = input::closest_key(o.key, keys);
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

std::string config_hash(const RingShearConfig& c) {
  // the name and the output cadence of progress lines do not change results
  return hex_hash(kPreparationVersion + filtered_toml(c, [](const std::string& s, const std::string& k) {
                    return !(s == "case" && k == "name") && !(s == "output" && k == "progress_seconds");
                  }));
}

std::string deposit_key(const RingShearConfig& case_config) {
  const RingShearConfig c = deposit_view(case_config);
  return hex_hash(kPreparationVersion + filtered_toml(c, [](const std::string& s, const std::string& k) {
                    if (s == "case") return k == "seed";
                    if (s == "numerics") return k != "max_overlap_ratio";  // a guard of the shear phase only
                    if (s == "cell" || s == "specimen") return true;
                    if (s == "contact") return k != "rolling_model";
                    if (s == "contact.ball_ball" || s == "contact.ball_wall") return k != "mu_r";
                    if (s == "preparation")
                      return k == "deposit_local_damping" || k == "deposit_ratio" ||
                             k == "deposit_max_time_s";
                    return false;
                  }));
}

std::string specimen_key(const RingShearConfig& case_config) {
  const RingShearConfig c = preparation_view(case_config);
  return hex_hash(kPreparationVersion + filtered_toml(c, [](const std::string& s, const std::string& k) {
                    if (s == "case") return k == "seed";
                    if (s == "numerics") return k != "max_overlap_ratio";
                    if (s == "cell" || s == "specimen" || s == "contact" || s == "contact.ball_ball" ||
                        s == "contact.ball_wall" || s == "preparation" || s == "servo")
                      return true;
                    if (s == "loading") return k == "normal_stress_kPa";
                    return false;
                  }));
}

std::string physical_check(const RingShearConfig& c, std::string& key) {
  auto fail = [&](const std::string& k, const std::string& why) {
    key = k;
    return why;
  };
  const double r = 0.5 * c.specimen.diameter * (1.0 + c.specimen.radius_spread);
  const double gap = c.cell.outer_radius - c.cell.inner_radius;
  if (!(c.cell.inner_radius < c.cell.outer_radius))
    return fail("cell.inner_diameter_mm", "must be smaller than cell.outer_diameter_mm");
  if (2.0 * r >= gap)
    return fail("specimen.diameter_mm", "particles do not fit between the inner and outer cylinders (gap " +
                                            std::to_string(gap * 1e3) + " mm)");
  if (2.0 * c.cell.flange_height >= c.cell.height - 2.0 * r)
    return fail("cell.flange_height_mm",
                "bottom and top flanges together are taller than the cell height minus one particle");
  if (c.cell.flanges > 0 && c.cell.flange_thickness * c.cell.flanges >= 2.0 * kPi * c.cell.inner_radius)
    return fail("cell.flange_thickness_mm", "flanges overlap each other at the inner cylinder");
  const double rm = 0.5 * c.specimen.diameter;
  const double vs = static_cast<double>(c.specimen.particles) * 4.0 / 3.0 * kPi * rm * rm * rm *
                    (1.0 + c.specimen.radius_spread * c.specimen.radius_spread);
  const double vcell = c.annulus_area() * c.cell.height;
  if (vs > 0.64 * vcell)
    return fail("specimen.particles", "particles cannot fit: solid volume " + std::to_string(vs * 1e9) +
                                          " mm^3 exceeds a random close packing (0.64) of the cell (" +
                                          std::to_string(vcell * 1e9) + " mm^3)");
  if (c.output.sample_strain >= c.loading.shear_strain_max)
    return fail("output.sample_strain", "must be smaller than loading.shear_strain_max");
  if (c.output.residual_window > c.loading.shear_strain_max)
    return fail("output.residual_strain_window", "is longer than the whole shear (loading.shear_strain_max)");
  if (c.output.rve_count > 0 && 2.0 * c.output.rve_radius > gap)
    return fail("output.rve_radius_mm", "measurement spheres wider than the annulus gap");
  if (c.numerics.dt > 0.0) {
    const double m =
        c.specimen.density * 4.0 / 3.0 * kPi * std::pow(rm * (1.0 - c.specimen.radius_spread), 3);
    // a quarter of the undamped single-contact limit 2 sqrt(m/k), or the dashpot limit
    const double limit = stable_timestep(m, c.contact_model(true), 0.5);
    if (c.numerics.dt > limit) {
      char msg[200];
      std::snprintf(
          msg, sizeof msg,
          "timestep %.4g s is above the stability limit %.4g s; omit dt_s for the automatic timestep",
          c.numerics.dt, limit);
      return fail("numerics.dt_s", msg);
    }
  }
  for (const LinearParams* p : {&c.contact.ball_ball, &c.contact.ball_wall})
    if (p->beta_n >= 1.0 || p->beta_s >= 1.0) {
      key = p == &c.contact.ball_ball ? "contact.ball_ball.beta_n" : "contact.ball_wall.beta_n";
      return "damping ratio must be below 1 (critically damped contacts do not rebound)";
    }
  return plausibility_check(c, key);
}

// ---------------------------------------------------------------- derived quantities
double RingShearConfig::annulus_area() const {
  return kPi * (cell.outer_radius * cell.outer_radius - cell.inner_radius * cell.inner_radius);
}
double RingShearConfig::mean_radius() const {
  return 0.5 * (cell.outer_radius + cell.inner_radius);
}
double RingShearConfig::omega() const {
  return loading.shear_rate * kPi / 180.0;
}

RingShearConfig preparation_view(const RingShearConfig& c) {
  RingShearConfig v = c;
  auto take = [](std::optional<double>& from, double& to) {
    if (from) to = *from;
    from.reset();
  };
  take(v.preparation.ball_ball_mu, v.contact.ball_ball.mu);
  take(v.preparation.ball_ball_mu_r, v.contact.ball_ball.mu_r);
  take(v.preparation.ball_wall_mu, v.contact.ball_wall.mu);
  take(v.preparation.ball_wall_mu_r, v.contact.ball_wall.mu_r);
  // a deposit friction equal to the friction of the later phases says nothing: drop it, so that the
  // specimen key is that of the plain protocol
  auto& p = v.preparation;
  if (p.deposit_ball_ball_mu && *p.deposit_ball_ball_mu == v.contact.ball_ball.mu)
    p.deposit_ball_ball_mu.reset();
  if (p.deposit_ball_wall_mu && *p.deposit_ball_wall_mu == v.contact.ball_wall.mu)
    p.deposit_ball_wall_mu.reset();
  return v;
}

RingShearConfig deposit_view(const RingShearConfig& c) {
  RingShearConfig v = preparation_view(c);
  auto take = [](std::optional<double>& from, double& to) {
    if (from) to = *from;
    from.reset();
  };
  take(v.preparation.deposit_ball_ball_mu, v.contact.ball_ball.mu);
  take(v.preparation.deposit_ball_wall_mu, v.contact.ball_wall.mu);
  return v;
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
