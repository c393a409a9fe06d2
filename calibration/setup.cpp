#include "calibration/setup.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "dem/common/enum_names.hpp"
#include "dem/common/names.hpp"
#include "dem/common/toml_input.hpp"

namespace calib {

namespace fs = std::filesystem;
using common::InputError;

std::string FreeParam::name() const {
  if (key == "contact.ball_ball.mu") return "mu";
  if (key == "contact.ball_ball.mu_r") return "mu_r";
  if (key.rfind("contact.", 0) == 0) return key.substr(8);
  const auto dot = key.rfind('.');
  return dot == std::string::npos ? key : key.substr(dot + 1);
}

bool FreeParam::is_rolling() const {
  return key.size() >= 5 && key.compare(key.size() - 5, 5, ".mu_r") == 0;
}

FreeParam parse_free(const std::string& arg, const std::string& origin, int line) {
  FreeParam f;
  f.origin = origin;
  f.line = line;
  const auto eq = arg.find('=');
  auto bad = [&](const std::string& why) {
    return InputError(origin, line, eq == std::string::npos ? arg : arg.substr(0, eq),
                      why + " (expected key=lo:hi or key=lo:hi:start, e.g. contact.ball_ball.mu=0.2:1.0)");
  };
  if (eq == std::string::npos || eq == 0) throw bad("no '='");
  f.key = arg.substr(0, eq);
  std::vector<double> v;
  std::string rest = arg.substr(eq + 1);
  std::size_t pos = 0;
  for (;;) {
    const auto colon = rest.find(':', pos);
    const std::string part = rest.substr(pos, colon == std::string::npos ? std::string::npos : colon - pos);
    char* end = nullptr;
    const double x = std::strtod(part.c_str(), &end);
    if (part.empty() || *end != '\0' || !std::isfinite(x)) throw bad("'" + part + "' is not a number");
    v.push_back(x);
    if (colon == std::string::npos) break;
    pos = colon + 1;
  }
  if (v.size() < 2 || v.size() > 3) throw bad("give two or three numbers");
  f.lo = v[0];
  f.hi = v[1];
  if (v.size() == 3) {
    f.start = v[2];
    f.start_given = true;
  }
  return f;
}

std::string to_string(Packing p) {
  return std::string(common::name_of(kPackingNames, p));
}
std::string to_string(Sensitivity s) {
  return std::string(common::name_of(kSensitivityNames, s));
}

namespace {
template <class E, std::size_t N>
E named(const common::NameTable<E, N>& table, const char* key, const std::string& name,
        const std::string& origin, int line) {
  if (const auto e = common::value_named(table, name)) return *e;
  throw InputError(origin, line, key, "'" + name + "' is not one of " + common::name_list(table));
}
// [calibration.<name>]: config keys and their values (numbers, strings, booleans) as overrides, in the
// file's order; a key given twice keeps the later value (the overrides are applied in order).
void read_overrides_table(const toml::table& root, common::TableReader& cal, const char* name,
                          const std::string& path, dem::ringshear::Overrides& out) {
  auto t = cal.table(name);
  if (!t) return;
  for (const auto& [k, node] : *root["calibration"][name].as_table()) {
    const std::string key(k.str());
    std::string text;
    if (auto d = node.value<double>()) {
      text = dem::ringshear::toml_number(*d);
      if (node.is_integer()) text = std::to_string(*node.value<long long>());
    } else if (auto str = node.value<std::string>()) {
      text = "\"" + *str + "\"";
    } else if (auto b = node.value<bool>()) {
      text = *b ? "true" : "false";
    } else {
      throw InputError(path, t->line_of(key), std::string("calibration.") + name + "." + key,
                       "expected a number, string or boolean");
    }
    out.push_back({key, text, path, t->line_of(key)});
    (void)t->has(key);  // mark as read
  }
  t->finish();
}

}  // namespace

Packing packing_named(const std::string& name, const std::string& origin, int line) {
  return named(kPackingNames, "packing", name, origin, line);
}
Sensitivity sensitivity_named(const std::string& name, const std::string& origin, int line) {
  return named(kSensitivityNames, "sensitivity", name, origin, line);
}

std::vector<FreeParam> default_free() {
  FreeParam mu, mr;
  mu.key = "contact.ball_ball.mu";
  mu.lo = 0.2;
  mu.hi = 1.0;
  mr.key = "contact.ball_ball.mu_r";
  mr.lo = 0.0;
  mr.hi = 0.7;
  mu.origin = mr.origin = "default free parameters";
  return {mu, mr};
}

void read_settings_file(const std::string& path, Settings& s) {
  const toml::table root = common::parse_file(path);
  common::TableReader top(root, path, "");
  auto cal = top.table("calibration");
  if (!cal) throw InputError(path, 0, "calibration", "missing [calibration] table");
  const fs::path dir = fs::path(path).parent_path();
  auto rel = [&](const std::string& p) {
    return fs::path(p).is_absolute() ? p : (dir / p).lexically_normal().string();
  };
  s.config_file = path;
  if (cal->has("targets")) s.targets_file = rel(cal->string("targets", ""));
  if (cal->has("reference_targets")) {
    s.reference_targets_file = rel(cal->string("reference_targets", ""));
    cal->require(fs::is_regular_file(s.reference_targets_file), "reference_targets",
                 "no such file " + s.reference_targets_file + " (the path is relative to this file)");
  }
  if (cal->has("base")) s.base_file = rel(cal->string("base", ""));
  if (cal->has("name")) {
    s.name = cal->string("name", "");
    const std::string why = common::name_problem(s.name);
    cal->require(why.empty(), "name", why);
  }
  s.optimizer.algorithm = cal->string("algorithm", s.optimizer.algorithm);
  s.optimizer.max_evaluations =
      static_cast<int>(cal->integer("max_evaluations", s.optimizer.max_evaluations));
  s.optimizer.starts = static_cast<int>(cal->integer("starts", s.optimizer.starts));
  s.optimizer.max_seconds = cal->number("max_seconds", s.optimizer.max_seconds);
  s.optimizer.ftol_abs = cal->number("ftol_abs", s.optimizer.ftol_abs);
  s.xtol = cal->number("xtol", s.xtol);
  s.initial_step = cal->number("initial_step", s.initial_step);
  if (cal->has("packing"))
    s.packing = packing_named(cal->string("packing", ""), path, cal->line_of("packing"));
  if (cal->has("sensitivity"))
    s.sensitivity = sensitivity_named(cal->string("sensitivity", ""), path, cal->line_of("sensitivity"));
  s.replicates = static_cast<int>(cal->integer("replicates", s.replicates));
  s.packings = static_cast<int>(cal->integer("packings", s.packings));
  cal->require(s.packings >= 1, "packings", "must be >= 1 (the packings every evaluation averages over)");
  s.fd_step = cal->number("fd_step", s.fd_step);
  s.restarts = static_cast<int>(cal->integer("restarts", s.restarts));
  s.morris_trajectories = static_cast<int>(cal->integer("morris_trajectories", s.morris_trajectories));
  s.morris_levels = static_cast<int>(cal->integer("morris_levels", s.morris_levels));
  s.surrogate.initial_points = static_cast<int>(cal->integer("initial_points", s.surrogate.initial_points));
  s.surrogate.batch = static_cast<int>(cal->integer("batch", s.surrogate.batch));
  s.surrogate.ei_stop = cal->number("ei_stop", s.surrogate.ei_stop);
  if (cal->has("cases")) {
    const toml::array* a = root["calibration"]["cases"].as_array();
    cal->require(a != nullptr && !a->empty(), "cases",
                 "expected a non-empty list of case labels, e.g. [\"HR-200-RF\"]");
    s.cases.clear();
    for (const auto& e : *a) {
      const auto v = e.value<std::string>();
      cal->require(v.has_value(), "cases", "expected strings (case labels such as \"HR-200-RF\")");
      s.cases.push_back(*v);
    }
    s.cases_origin = path;
    s.cases_line = cal->line_of("cases");
  }
  read_overrides_table(root, *cal, "set", path, s.set);
  read_overrides_table(root, *cal, "check", path, s.check_set);
  s.check_correct = cal->boolean("check_correct", s.check_correct);
  if (cal->has("check_correct")) {
    s.check_correct_origin = path;
    s.check_correct_line = cal->line_of("check_correct");
  }
  auto frees = cal->tables("free");
  if (!frees.empty()) s.free.clear();
  for (auto& t : frees) {
    FreeParam f;
    f.origin = path;
    f.line = t.line_of("key");
    f.key = t.string("key", "");
    if (f.key.empty()) throw InputError(path, f.line, "calibration.free.key", "missing key");
    f.lo = t.required_number("lo");
    f.hi = t.required_number("hi");
    if (t.has("truth")) f.truth = t.number("truth", 0.0);
    if (t.has("start")) {
      f.start = t.number("start", 0.0);
      f.start_given = true;
    }
    t.finish();
    s.free.push_back(f);
  }
  cal->finish();
  top.finish();
}

void finish_settings(Settings& s) {
  if (s.targets_file.empty())
    throw InputError("command line", 0, "--target",
                     "no targets file: give --target FILE (see targets/README.md)");
  if (s.free.empty()) s.free = default_free();
  if (s.name.empty()) {
    s.name = fs::path(s.targets_file).stem().string();
    if (const std::string why = common::name_problem(s.name); !why.empty())
      throw InputError("command line", 0, "--target",
                       "the calibration is named after the targets file, and \"" + s.name + "\" " + why +
                           "; rename the file or set [calibration] name in a --config file");
  }
  if (s.out_dir.empty()) s.out_dir = "runs/calibration-" + s.name;
  if (s.check_correct && s.check_set.empty())
    throw InputError(s.check_correct_origin, s.check_correct_line, "check_correct",
                     "the space mapping needs the check's settings: give [calibration.check] (or --check-set "
                     "KEY=VALUE), e.g. \"cell.sector_deg\" = 360.0");
  if (s.check_correct && s.optimizer.algorithm != "surrogate")
    throw InputError(s.check_correct_origin, s.check_correct_line, "check_correct",
                     "the space mapping refits the surrogate: it needs algorithm = \"surrogate\" (not '" +
                         s.optimizer.algorithm + "')");
  const auto keys = dem::ringshear::valid_keys();
  for (std::size_t i = 0; i < s.free.size(); ++i) {
    const FreeParam& f = s.free[i];
    if (std::find(keys.begin(), keys.end(), f.key) == keys.end()) {
      const std::string hint = common::closest_key(f.key, keys);
      throw InputError(
          f.origin, f.line, f.key,
          "not a config key" + (hint.empty() ? std::string() : "; did you mean '" + hint + "'?"));
    }
    if (f.key.rfind("preparation.", 0) == 0 || f.key.rfind("case.", 0) == 0 || f.key.rfind("output.", 0) == 0)
      throw InputError(f.origin, f.line, f.key,
                       "cannot be a free parameter (a preparation, case or output setting)");
    if (!(f.lo < f.hi))
      throw InputError(f.origin, f.line, f.key, "lower bound must be below the upper bound");
    if (f.start_given && (f.start < f.lo || f.start > f.hi))
      throw InputError(f.origin, f.line, f.key, "start lies outside [lo, hi]");
    for (std::size_t j = 0; j < i; ++j)
      if (s.free[j].key == f.key)
        throw InputError(f.origin, f.line, f.key, "given twice as a free parameter");
  }
  auto names = algorithm_names();
  names.push_back("surrogate");
  if (std::find(names.begin(), names.end(), s.optimizer.algorithm) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw InputError(s.config_file.empty() ? "command line" : s.config_file, 0, "algorithm",
                     "'" + s.optimizer.algorithm + "' is not one of " + list);
  }
  auto need = [&](bool ok, const std::string& key, const std::string& why) {
    if (!ok) throw InputError(s.config_file.empty() ? "command line" : s.config_file, 0, key, why);
  };
  need(s.optimizer.max_evaluations >= 1, "max_evaluations", "must be >= 1");
  need(s.optimizer.starts >= 1, "starts", "must be >= 1");
  need(s.optimizer.max_seconds >= 0, "max_seconds", "must be >= 0 (0: no limit)");
  need(s.xtol > 0 && s.xtol < 1, "xtol", "must be in (0, 1): a fraction of each parameter's range");
  need(s.initial_step > 0 && s.initial_step <= 0.5, "initial_step",
       "must be in (0, 0.5]: a fraction of each range");
  need(s.replicates >= 2, "replicates", "must be >= 2 (the noise needs at least two packings)");
  need(s.fd_step > 0 && s.fd_step <= 0.5, "fd_step", "must be in (0, 0.5]: a fraction of each range");
  need(s.restarts >= 0, "restarts", "must be >= 0");
  need(s.surrogate.initial_points == 0 || s.surrogate.initial_points >= 3, "initial_points",
       "must be >= 3 (the surrogate needs three points), or 0 for the default max(5 n, 6)");
  need(s.surrogate.batch >= 1, "batch", "must be >= 1");
  need(s.packings >= 1, "packings", "must be >= 1 (the packings every evaluation averages over)");
  need(s.surrogate.ei_stop >= 0, "ei_stop", "must be >= 0");
  need(s.morris_trajectories >= 2, "morris_trajectories", "must be >= 2");
  need(s.morris_levels >= 2 && s.morris_levels % 2 == 0, "morris_levels", "must be an even number >= 2");
  s.optimizer.xtol_rel = 0.0;
  s.optimizer.xtol_abs = s.xtol;
  s.optimizer.initial_step.assign(s.free.size(), s.initial_step);
}

}  // namespace calib
