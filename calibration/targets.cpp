#include "calibration/targets.hpp"

#include <libfccp/csv.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>

#include "dem/common/enum_names.hpp"
#include "dem/common/toml_input.hpp"
#include "dem/ringshear/metrics.hpp"
#include "dem/ringshear/paper_label.hpp"

namespace calib {

using common::InputError;

namespace {

const std::vector<std::pair<std::string, std::string>> kAliases{{"gamma_at_peak", "gamma_at_peak_q"}};

// A number cell; NaN when empty. Throws on text that is not a number.
double number_cell(const std::string& file, int line, const std::string& column, const std::string& s,
                   bool required) {
  if (s.empty()) {
    if (required) throw InputError(file, line, column, "missing value");
    return std::nan("");
  }
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0' || !std::isfinite(v))
    throw InputError(file, line, column, "'" + s + "' is not a finite number");
  return v;
}

}  // namespace

std::string to_string(SpecimenKind k) {
  return std::string(common::name_of(kSpecimenNames, k));
}

std::string TargetCase::label() const {
  return dem::ringshear::paper_label(shear_rate_deg_per_s, normal_stress_kPa, false) + "-" +
         to_string(specimen);
}

TargetSet select_cases(const TargetSet& all, const std::vector<std::string>& labels,
                       const std::string& origin, int line, std::vector<std::string>* left_out) {
  if (left_out) left_out->clear();
  if (labels.empty()) return all;
  std::string available;
  for (const auto& c : all.cases()) available += (available.empty() ? "" : ", ") + c.label();
  std::set<std::string> wanted;
  for (const auto& l : labels) {
    if (!wanted.insert(l).second)
      throw common::InputError(origin, line, "cases", "case " + l + " is given twice");
    bool found = false;
    for (const auto& c : all.cases()) found = found || c.label() == l;
    if (!found)
      throw common::InputError(origin, line, "cases",
                               "no target case " + l + " in " + all.file + " (its cases: " + available + ")");
  }
  TargetSet out;
  out.file = all.file;
  for (const Target& t : all.targets)
    if (wanted.count(t.c.label())) out.targets.push_back(t);
  if (left_out)
    for (const auto& c : all.cases())
      if (!wanted.count(c.label())) left_out->push_back(c.label());
  return out;
}

std::vector<TargetCase> TargetSet::cases() const {
  std::vector<TargetCase> out;
  for (const Target& t : targets) {
    bool seen = false;
    for (const auto& c : out) seen = seen || c == t.c;
    if (!seen) out.push_back(t.c);
  }
  return out;
}

std::vector<std::string> target_metric_names() {
  std::vector<std::string> n = dem::ringshear::metric_names();
  for (const auto& [alias, name] : kAliases) n.push_back(alias);
  return n;
}

std::string canonical_metric(const std::string& name) {
  for (const auto& m : dem::ringshear::metric_names())
    if (m == name) return m;
  for (const auto& [alias, m] : kAliases)
    if (alias == name) return m;
  return "";
}

TargetSet read_targets(const std::string& path) {
  if (!std::filesystem::exists(path))
    throw InputError(path, 0, "", "targets file not found (see targets/README.md for the format)");
  TargetSet set;
  set.file = path;
  using Reader = io::CSVReader<8, io::trim_chars<' ', '\t'>, io::double_quote_escape<',', '"'>,
                               io::throw_on_overflow, io::single_and_empty_line_comment<'#'>>;
  std::string stress, rate, specimen, metric, value, sigma, weight, source;
  try {
    Reader in(path);
    in.read_header(io::ignore_missing_column, "normal_stress_kPa", "shear_rate_deg_per_s", "specimen",
                   "metric", "value", "sigma", "weight", "source");
    for (const char* required : {"normal_stress_kPa", "shear_rate_deg_per_s", "specimen", "metric", "value"})
      if (!in.has_column(required))
        throw InputError(path, 1, required,
                         "the header lacks this column; expected normal_stress_kPa,shear_rate_deg_per_s,"
                         "specimen,metric,value,sigma[,weight][,source]");
    if (!in.has_column("sigma") && !in.has_column("weight"))
      throw InputError(path, 1, "sigma", "the header needs a sigma or a weight column");
    while (in.read_row(stress, rate, specimen, metric, value, sigma, weight, source)) {
      const int line = static_cast<int>(in.get_file_line());
      Target t;
      t.line = line;
      t.c.normal_stress_kPa = number_cell(path, line, "normal_stress_kPa", stress, true);
      if (!(t.c.normal_stress_kPa > 0)) throw InputError(path, line, "normal_stress_kPa", "must be > 0");
      t.c.shear_rate_deg_per_s = number_cell(path, line, "shear_rate_deg_per_s", rate, true);
      if (!(t.c.shear_rate_deg_per_s > 0))
        throw InputError(path, line, "shear_rate_deg_per_s", "must be > 0");
      const auto kind = common::value_named(kSpecimenNames, specimen);
      if (!kind)
        throw InputError(path, line, "specimen",
                         "'" + specimen + "' is not RF (rolling resistance) or SP (ideal spheres, mu_r = 0)");
      t.c.specimen = *kind;
      t.metric = canonical_metric(metric);
      if (t.metric.empty()) {
        const std::string hint = common::closest_key(metric, target_metric_names());
        throw InputError(path, line, "metric",
                         "unknown metric '" + metric + "'" +
                             (hint.empty() ? std::string() : "; did you mean '" + hint + "'?"));
      }
      t.value = number_cell(path, line, "value", value, true);
      const double s = number_cell(path, line, "sigma", sigma, false);
      const double w = number_cell(path, line, "weight", weight, false);
      if (std::isnan(s) && std::isnan(w))
        throw InputError(path, line, "sigma",
                         "give sigma (the value's standard deviation) or weight (1/sigma^2)");
      if (!std::isnan(s) && !(s > 0)) throw InputError(path, line, "sigma", "must be > 0");
      if (!std::isnan(w) && !(w > 0)) throw InputError(path, line, "weight", "must be > 0");
      if (!std::isnan(s) && !std::isnan(w) && std::abs(w * s * s - 1.0) > 1e-6)
        throw InputError(path, line, "weight",
                         "disagrees with sigma (weight must be 1/sigma^2); give one of them");
      t.sigma = !std::isnan(s) ? s : 1.0 / std::sqrt(w);
      t.source = source;
      for (const Target& o : set.targets)
        if (o.c == t.c && o.metric == t.metric)
          throw InputError(path, line, "metric",
                           "duplicate target: " + t.c.label() + " " + t.metric +
                               " is already given on line " + std::to_string(o.line));
      set.targets.push_back(std::move(t));
    }
  } catch (const io::error::base& e) {
    // the parser's own errors (too few/many columns, unbalanced quotes) carry the line in the text
    int line = 0;
    if (const auto* fl = dynamic_cast<const io::error::with_file_line*>(&e)) line = fl->file_line;
    throw InputError(path, line, "", e.what());
  }
  if (set.targets.empty()) throw InputError(path, 0, "", "no targets in the file");
  return set;
}

}  // namespace calib
