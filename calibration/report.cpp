// The calibration report: loading the calibration directory, the summary, warnings, tolerances and
// provenance sections, and the assembly (figures: report_figures.cpp; tables: report_tables.cpp).
#include "calibration/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "calibration/purpose.hpp"
#include "calibration/report_sections.hpp"
#include "dem/common/enum_names.hpp"
#include "dem/common/files.hpp"
#include "dem/common/strings.hpp"
#include "dem/ringshear/case_record.hpp"
#include "dem/ringshear/provenance.hpp"
#include "study/report_sections.hpp"

namespace calib {

namespace fs = std::filesystem;
using study::detail::md_header;
using study::detail::md_row;

namespace report_detail {

const std::vector<std::string>& section_headings() {
  static const std::vector<std::string> h{"## 1. Summary",
                                          "## 2. Objective and parameters against the evaluation",
                                          "## 3. Parameters",
                                          "## 4. Fit at the best point",
                                          "## 5. Curves of the fitted cases",
                                          "## 6. Local sensitivity",
                                          "## 7. Correlation and standard errors",
                                          "## 8. Morris screening",
                                          "## 9. Warnings",
                                          "## 10. How the tolerances were chosen",
                                          "## 11. Provenance"};
  return h;
}

std::string num(double v, int digits) {
  return study::fmt_num(v, digits);
}

std::string code(const std::string& s) {
  return s.empty() ? "—" : "`" + s + "`";
}

std::string case_label(const std::string& case_id) {
  const auto dash = case_id.rfind('-');
  return dash == std::string::npos ? case_id : case_id.substr(0, dash);
}

std::vector<std::string> CalibData::all(const std::string& key) const {
  std::vector<std::string> v;
  for (const auto& [k, x] : meta.items)
    if (k == key) v.push_back(x);
  return v;
}

std::vector<std::size_t> CalibData::optimiser_rows() const {
  std::vector<std::size_t> rows;
  for (std::size_t r = 0; r < evals.rows.size(); ++r) {
    const auto p = common::value_named(kPurposeNames, evals.rows[r].purpose);
    if (p && is_optimiser(*p)) rows.push_back(r);
  }
  return rows;
}

namespace {

std::string required(const std::string& dir, const std::string& file) {
  const std::string path = (fs::path(dir) / file).string();
  if (!fs::is_regular_file(path))
    throw std::runtime_error("calibration report: required file " + path + " is missing");
  return path;
}

// An optional table: empty when absent; a warning when present but unreadable.
bool optional_table(const std::string& dir, const std::string& file, common::CsvTable& t,
                    std::vector<std::string>& warnings) {
  const std::string path = (fs::path(dir) / file).string();
  if (!fs::is_regular_file(path)) return false;
  try {
    t = common::read_csv(path);
    return !t.header.empty();
  } catch (const std::exception& e) {
    warnings.push_back(file + " could not be read: " + e.what());
    return false;
  }
}

}  // namespace

CalibData load_calibration(const std::string& dir, std::vector<std::string>& warnings) {
  CalibData d;
  d.dir = dir;
  d.meta = common::read_key_values(required(dir, "calibration.csv"));
  const std::string evals_path = required(dir, "evaluations.csv");
  const auto evals = parse_evaluations_csv(common::read_text(evals_path));
  d.result = common::read_key_values(required(dir, "result.csv"));
  d.name = d.meta.get("name", fs::path(dir).filename().string());

  if (!evals)
    throw std::runtime_error("calibration report: " + (fs::path(dir) / "evaluations.csv").string() +
                             " has no eval,purpose,seed_offset,...,J header");
  d.evals = *evals;

  common::CsvTable p;
  d.have_params = optional_table(dir, "parameters.csv", p, warnings) && p.has("key");
  if (d.have_params) {
    for (std::size_t r = 0; r < p.rows.size(); ++r)
      d.params.push_back({p.cell(r, "key"), p.cell(r, "name").empty() ? p.cell(r, "key") : p.cell(r, "name"),
                          p.number(r, "lo"), p.number(r, "hi"), p.number(r, "start"),
                          p.has("value") ? p.number(r, "value") : p.number(r, "best"),  // "best": older files
                          p.number(r, "std_error"), p.number(r, "truth")});
  } else {
    const double nan = std::nan("");
    for (const auto& k : d.evals.free_keys) d.params.push_back({k, k, nan, nan, nan, nan, nan});
  }
  if (fs::is_directory(fs::path(dir) / "cases")) {
    std::set<std::string> specimens;
    for (const auto& e : fs::directory_iterator(fs::path(dir) / "cases")) {
      const auto st = dem::ringshear::read_case_status(e.path().string());
      if (!st || !st->complete()) continue;
      ++d.cases_complete;
      if (std::isfinite(st->shear_wall_s)) d.shear_wall_s += st->shear_wall_s;
      if (std::isfinite(st->prep_wall_s) && specimens.insert(st->specimen_key).second)
        d.prep_wall_s += st->prep_wall_s;
    }
  }
  d.have_fit = optional_table(dir, "fit.csv", d.fit, warnings);
  d.have_sens = optional_table(dir, "sensitivity.csv", d.sens, warnings);
  d.have_corr = optional_table(dir, "correlation.csv", d.corr, warnings);
  d.have_morris = optional_table(dir, "morris.csv", d.morris, warnings);
  if (d.meta.get("algorithm") == "surrogate") {
    d.have_posterior = optional_table(dir, "posterior.csv", d.posterior, warnings) &&
                       optional_table(dir, "posterior_samples.csv", d.samples, warnings);
    optional_table(dir, "surrogate_rounds.csv", d.rounds, warnings);
    optional_table(dir, "surrogate_metrics.csv", d.sur_metrics, warnings);
    optional_table(dir, "surrogate_identification.csv", d.sur_ident, warnings);
    if (!d.have_posterior) warnings.push_back("algorithm = surrogate but posterior.csv is missing");
  }
  const std::string sens = d.sensitivity();
  if (sens != "none" && sens != "?") {
    if (!d.have_sens) warnings.push_back("sensitivity = " + sens + " but sensitivity.csv is missing");
    if (!d.have_corr) warnings.push_back("sensitivity = " + sens + " but correlation.csv is missing");
  }
  if (sens == "morris" && !d.have_morris)
    warnings.push_back("sensitivity = morris but morris.csv is missing");
  if (!d.have_params) warnings.push_back("parameters.csv is missing: bounds, start and best not known");
  if (!d.have_fit) warnings.push_back("fit.csv is missing: no fit table");

  const fs::path wf = fs::path(dir) / "warnings.txt";
  if (fs::is_regular_file(wf)) {
    d.have_warnings_file = true;
    std::istringstream in(common::read_text(wf.string()));
    std::string line;
    while (std::getline(in, line)) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.find_first_not_of(" \t") != std::string::npos) d.calib_warnings.push_back(line);
    }
  }
  return d;
}

namespace {

std::string seconds(double s) {
  if (!std::isfinite(s)) return "unknown";
  if (s < 120) return fmt::format("{:.3g} s", s);
  if (s < 7200) return fmt::format("{:.0f} s ({:.1f} min)", s, s / 60.0);
  return fmt::format("{:.0f} s ({:.2f} h)", s, s / 3600.0);
}

std::string param_list(const CalibData& d) {
  std::string o;
  for (const auto& p : d.params) {
    o += o.empty() ? "" : ", ";
    o += fmt::format("`{}`", p.name);
    if (p.name != p.key) o += fmt::format(" = `{}`", p.key);
    if (std::isfinite(p.lo) && std::isfinite(p.hi)) o += fmt::format(" ∈ [{}, {}]", num(p.lo), num(p.hi));
  }
  return o.empty() ? "none" : o;
}

}  // namespace

std::string section_summary(const CalibData& d) {
  const auto& r = d.result;
  std::map<std::string, int> by_purpose;
  for (std::size_t k = 0; k < d.evals.rows.size(); ++k) ++by_purpose[d.evals.rows[k].purpose];
  std::set<std::string> cases;
  for (const auto& o : d.evals.outputs) cases.insert(o.substr(0, o.rfind(':')));
  std::string purposes;
  for (const auto& [p, e] : kPurposeNames)  // in the table's order, then any other purpose a file names
    if (by_purpose.count(std::string(p)))
      purposes += fmt::format("{}{} {}", purposes.empty() ? "" : ", ", by_purpose[std::string(p)], p);
  for (const auto& [p, n] : by_purpose)
    if (!common::value_named(kPurposeNames, p)) purposes += fmt::format(", {} {}", n, p);

  std::string o = fmt::format("# Calibration `{}`\n\n{}\n\n", d.name, section_headings()[0]);
  std::string base = code(d.meta.get("base_file"));
  if (!d.meta.get("config_file").empty()) base += " with the settings of " + code(d.meta.get("config_file"));
  const auto sets = d.all("set");
  if (!sets.empty()) {
    std::string s;
    for (const auto& x : sets) s += (s.empty() ? "" : ", ") + code(x);
    base += " and the overrides " + s;
  }
  std::string best;
  for (const auto& p : d.params) {
    if (!std::isfinite(p.best)) continue;
    best += fmt::format("{}{} = {}", best.empty() ? "" : ", ", p.name, num(p.best));
    if (std::isfinite(p.std_error)) best += fmt::format(" ± {}", num(p.std_error, 3));
  }
  o += fmt::format(
      "Calibration of {} free parameter{} ({}) of the DEM ring-shear model against the {} target "
      "value{} ({} case{}) of {}, starting from the base configuration {}. The objective is "
      "J = Σ ((y_i − t_i)/σ_i)² over the targets (simulated metric y_i, target t_i, its uncertainty σ_i). "
      "The optimiser `{}` (at most {} evaluations, {} start{}) worked in unit coordinates over the bounds; "
      "{} evaluations were made ({}), running {} simulations in the invocation(s) that finished (the others "
      "were found in "
      "the cache) in a wall time of {} over {} invocation(s) of calibrate; in all, {} cases were simulated "
      "({} of shear and {} of preparation, wall-clock, each specimen counted once, killed invocations "
      "included). J went from {} at the start to {} at evaluation {} "
      "(termination: `{}`, {} optimiser "
      "evaluations, {} restart(s) from a better central-difference point){}. Sensitivity analysis: `{}`.\n\n",
      d.params.size(), d.params.size() == 1 ? "" : "s", param_list(d), d.evals.outputs.size(),
      d.evals.outputs.size() == 1 ? "" : "s", cases.size(), cases.size() == 1 ? "" : "s",
      code(d.meta.get("targets_file")), base, d.meta.get("algorithm", "?"),
      d.meta.get("max_evaluations", "?"), d.meta.get("starts", "?"), d.meta.get("starts") == "1" ? "" : "s",
      d.evals.rows.size(), purposes.empty() ? "none" : purposes, r.get("simulations", "?"),
      seconds(r.number("wall_s")), r.get("invocations", "1"), d.cases_complete, seconds(d.shear_wall_s),
      seconds(d.prep_wall_s), num(r.number("J_start")), num(r.number("J_best")), r.get("best_eval", "?"),
      r.get("termination", "?"), r.get("optimiser_evaluations", "?"), r.get("restarts", "0"),
      best.empty() ? "" : "; best point " + best, d.sensitivity());
  return o;
}

std::string section_warnings(const CalibData& d, const std::vector<std::string>& report_warnings) {
  std::string o = section_headings()[8] + "\n\n";
  if (!d.have_warnings_file) {
    o += "The calibration directory has no warnings.txt (written by a calibrate older than the report): the "
         "procedure's own warnings (identifiability, noise-dominated steps) are not known here; see the "
         "calibrate console output.\n\n";
  } else if (d.calib_warnings.empty()) {
    o += "The calibration reported no warnings (warnings.txt is empty).\n\n";
  } else {
    o += "From the calibration (warnings.txt):\n\n";
    for (const auto& w : d.calib_warnings) o += "- " + w + "\n";
    o += "\n";
  }
  if (report_warnings.empty()) return o + "The report itself raised no warnings.\n\n";
  o += "From this report (missing files, figures not drawn):\n\n";
  for (const auto& w : report_warnings) o += "- " + w + "\n";
  return o + "\n";
}

std::string section_tolerances(const CalibData& d) {
  const auto& m = d.meta;
  std::string o = section_headings()[9] + "\n\n";
  const double xtol = m.number("xtol"), step = m.number("initial_step"), fd = m.number("fd_step");
  auto pct = [](double f) {
    return std::isfinite(f) ? fmt::format("{:.3g} %", 100.0 * f) : std::string("?");
  };
  o += fmt::format(
      "The optimiser (`{}`) works in unit coordinates u = (p − lo)/(hi − lo) over the bounds, so every "
      "tolerance is a fraction of each parameter's range. It stops when a step changes every u by less than "
      "xtol = {} ({} of each range) or after {} evaluations. Its first step is large, initial_step = {} ({} "
      "of each range), so that the first moves change the metrics well beyond the noise of the objective "
      "(each J comes from DEM runs on random packings) instead of following it. ",
      m.get("algorithm", "?"), num(xtol), pct(xtol), m.get("max_evaluations", "?"), num(step), pct(step));
  o += fmt::format(
      "The local sensitivities at the best point are central differences with steps fd_step = {} ({} of "
      "each range); each step is checked against the replicate noise of the metrics from {} replicate "
      "packings: step_over_noise = |∂y/∂p · h| / sd_noise must exceed 2, else the derivative is "
      "noise-dominated and the report warns{}. Common random numbers: {}.\n\n",
      num(fd), pct(fd), m.get("replicates", "?"),
      d.sensitivity() == "none" ? " (not run here: sensitivity = none)" : "",
      m.get("packing") == "deposit" ? "packing = deposit (every parameter set starts from the same deposited "
                                      "bed and consolidates it at "
                                      "its own friction)"
      : m.get("packing") == "specimen" ? "packing = specimen (every parameter set shears the same prepared "
                                         "specimens; the friction changes "
                                         "when shear starts)"
      : m.get("packing") == "own"      ? "off (packing = own: every parameter set prepares its own specimen)"
                                       : "unknown");
  if (d.have_sens && d.sens.has("step_over_noise")) {
    // per parameter, the largest ratio over the targets
    std::vector<std::string> names;
    std::map<std::string, double> best;
    for (std::size_t r = 0; r < d.sens.rows.size(); ++r) {
      const std::string& p = d.sens.cell(r, "parameter");
      const double x = d.sens.number(r, "step_over_noise");
      if (!best.count(p)) {
        names.push_back(p);
        best[p] = std::nan("");
      }
      if (std::isfinite(x) && !(x <= best[p])) best[p] = x;
    }
    std::string s;
    for (const auto& p : names)
      s += fmt::format("{}`{}` {}{}", s.empty() ? "" : ", ", p, num(best[p], 3),
                       std::isfinite(best[p]) && best[p] < 2.0 ? " (below 2)" : "");
    o += "Largest step_over_noise over the targets, per parameter: " + s + ".\n\n";
  } else {
    o += "The step-over-noise check was not computed (no sensitivity.csv).\n\n";
  }
  const auto notes = d.all("note");
  if (notes.empty()) return o + "Notes of the calibration: none.\n\n";
  o += "Notes of the calibration (calibration.csv):\n\n";
  for (const auto& n : notes) o += "- " + n + "\n";
  return o + "\n";
}

namespace {

struct TargetsFile {
  bool found = false;
  std::vector<std::string> comments;  // the '#' lines, without '#'
  std::vector<std::string> sources;   // distinct values of the source column, in order
};

TargetsFile read_targets_file(const std::string& path) {
  TargetsFile t;
  if (path.empty() || !fs::is_regular_file(path)) return t;
  try {
    std::istringstream in(common::read_text(path));
    std::string line, body;
    while (std::getline(in, line)) {
      const auto first = line.find_first_not_of(" \t");
      if (first != std::string::npos && line[first] == '#') {
        std::string c = line.substr(first + 1);
        if (!c.empty() && c.back() == '\r') c.pop_back();
        t.comments.push_back(
            c.substr(c.find_first_not_of(' ') == std::string::npos ? c.size() : c.find_first_not_of(' ')));
      } else {
        body += line + "\n";
      }
    }
    const auto recs = common::parse_csv(body);
    if (!recs.empty()) {
      const auto& h = recs[0];
      const auto it = std::find(h.begin(), h.end(), "source");
      if (it != h.end()) {
        const auto col = static_cast<std::size_t>(it - h.begin());
        for (std::size_t r = 1; r < recs.size(); ++r)
          if (col < recs[r].size() && !recs[r][col].empty() &&
              std::find(t.sources.begin(), t.sources.end(), recs[r][col]) == t.sources.end())
            t.sources.push_back(recs[r][col]);
      }
    }
    t.found = true;
  } catch (const std::exception&) {
    t.found = false;
  }
  return t;
}

// The results versions (dem/ringshear/provenance.hpp) of the complete cases under DIR/cases.
std::string cases_results_versions(const std::string& dir) {
  std::vector<double> versions;
  std::error_code ec;
  for (fs::directory_iterator it(fs::path(dir) / "cases", ec), end; !ec && it != end; it.increment(ec)) {
    try {
      if (const auto st = dem::ringshear::read_case_status(it->path().string()); st && st->complete())
        versions.push_back(st->results_version);
    } catch (const std::exception&) {
    }
  }
  return versions.empty() ? "no complete cases" : dem::ringshear::results_versions_text(versions);
}

}  // namespace

std::string section_provenance(const CalibData& d) {
  const auto& m = d.meta;
  std::string o = section_headings()[10] + "\n\n";
  o += md_header({"", "value"});
  o += md_row({"command", code(m.get("command"))});
  o += md_row({"calibration commit", code(m.get("commit", "unknown"))});
  o += md_row({"created", m.get("created", "unknown")});
  o += md_row({"report generator commit", code(dem::ringshear::git_commit())});
  o += md_row({"results version of the cases", cases_results_versions(d.dir)});
  o += md_row({"calibration directory", code(d.dir)});
  o += md_row({"targets file", code(m.get("targets_file"))});
  o += md_row({"base file", code(m.get("base_file"))});
  o += md_row({"config file", code(m.get("config_file"))});
  std::string sets;
  for (const auto& s : d.all("set")) sets += (sets.empty() ? "" : ", ") + code(s);
  o += md_row({"overrides (--set)", sets.empty() ? "none" : sets});
  o += "\n";

  const std::string tf = m.get("targets_file");
  const TargetsFile t = read_targets_file(tf);
  if (!t.found) {
    o += fmt::format(
        "The targets file {} was not found from the working directory of the report: its "
        "sources are not listed.\n\n",
        code(tf));
  } else {
    if (!t.comments.empty()) {
      o += "Header of the targets file:\n\n";
      for (const auto& c : t.comments) o += "> " + c + "  \n";
      o += "\n";
    }
    if (t.sources.empty()) {
      o += "The targets file has no `source` column values.\n\n";
    } else {
      o += "Sources of the target values (`source` column of the targets file):\n\n";
      for (const auto& s : t.sources) o += "- " + s + "\n";
      o += "\n";
    }
  }

  // the cases drawn in section 5: their own provenance
  std::string rows;
  for (const char* role : {"start", "best"})
    for (const auto& id : common::split(d.result.get(std::string(role) + "_cases"), ';')) {
      dem::ringshear::CaseStatus st;
      st.status = dem::ringshear::RunStatus::missing;
      try {
        if (const auto r = dem::ringshear::read_case_status((fs::path(d.dir) / "cases" / id).string()))
          st = *r;
      } catch (const std::exception&) {
      }
      rows += md_row({role, code(id), st.text("status"), code(st.commit), code(st.config_hash),
                      code(st.specimen_key), study::fmt_num(st.shear_wall_s, 3)});
    }
  if (!rows.empty())
    o += md_header({"point", "case", "status", "commit", "config hash", "specimen key", "shear wall [s]"}) +
         rows + "\n";

  o += fmt::format(
      "This report was made by `{}` (report generator at commit `{}`) from the files of the calibration "
      "directory {} only, never edited by hand; to change it, rerun the command.\n\n",
      m.get("command", "calibrate"), dem::ringshear::git_commit(), code(d.dir));
  return o;
}

}  // namespace report_detail

void write_calibration_report(const std::string& calib_dir, const std::string& report_path,
                              std::string* warnings) {
  using namespace report_detail;
  std::vector<std::string> warn;
  const CalibData d = load_calibration(calib_dir, warn);
  const fs::path report(report_path);
  const fs::path parent = report.parent_path();
  const std::string stem = report.stem().string();
  if (!parent.empty()) fs::create_directories(parent);
  const study::PlotSettings settings = study::detect_gnuplot(false);
  const std::string fig_dir = (parent / stem).string();
  const study::Plotter plotter(settings, fig_dir, stem);
  const Context ctx{d, plotter, warn};
  std::string md = section_summary(d);
  md += section_objective(ctx);
  md += section_parameters(d);
  md += section_posterior(ctx);
  md += section_fit(d);
  md += section_reference(ctx);
  md += section_curves(ctx);
  md += section_sensitivity(ctx);
  md += section_correlation(d);
  md += section_morris(ctx);
  const std::string tail = section_tolerances(d) + section_provenance(d);
  md += section_warnings(d, warn) + tail;
  common::write_file_atomic(report_path, md);
  // the report's numbers beside it (reports/<name>/parameters.csv, fit.csv): a committed report carries
  // the data it was made from
  for (const char* f : {"parameters.csv", "fit.csv"}) {
    const fs::path from = fs::path(calib_dir) / f;
    if (!fs::exists(from)) continue;
    fs::create_directories(fig_dir);
    common::write_file_atomic((fs::path(fig_dir) / f).string(), common::read_text(from.string()));
  }
  if (warnings)
    for (const auto& w : warn) *warnings += w + "\n";
}

}  // namespace calib
