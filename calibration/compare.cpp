#include "calibration/compare.hpp"

#include <fmt/format.h>

#include <cmath>
#include <set>

#include "calibration/purpose.hpp"
#include "calibration/report_sections.hpp"
#include "dem/common/enum_names.hpp"
#include "dem/ringshear/provenance.hpp"
#include "study/report_sections.hpp"

namespace calib {

using report_detail::num;
using study::detail::md_header;
using study::detail::md_row;

ComparisonRow read_comparison_row(const std::string& dir) {
  std::vector<std::string> warnings;
  const report_detail::CalibData d = report_detail::load_calibration(dir, warnings);
  ComparisonRow r;
  r.dir = dir;
  r.name = d.name;
  r.algorithm = d.meta.get("algorithm", "?");
  r.targets_file = d.meta.get("targets_file");
  r.commit = d.meta.get("commit");
  r.evaluations = static_cast<int>(d.evals.rows.size());
  r.J_best = d.result.number("J_best");
  r.J_truth = d.result.number("J_truth");
  r.simulations = static_cast<int>(d.result.number("simulations"));
  r.wall_s = d.result.number("wall_s");
  // "to reach the answer": the optimiser's evaluations, in the order asked, up to the first whose J is
  // within 1 of the final J_best (ΔJ = 1: the one-parameter 1σ contour of a χ² objective)
  int k = 0;
  for (const std::size_t row : d.optimiser_rows()) {
    ++k;
    const auto& e = d.evals.rows[row];
    if (r.to_reach == 0 && e.status == "ok" && std::isfinite(e.J) && e.J <= r.J_best + 1.0) r.to_reach = k;
  }
  r.optimiser = k;
  for (const auto& p : d.params) {
    r.params.push_back(p.name);
    r.best.push_back(p.best);
    r.std_error.push_back(p.std_error);
    r.truth.push_back(p.truth);
    r.range.push_back(p.hi - p.lo);
  }
  return r;
}

std::string comparison_markdown(const std::vector<ComparisonRow>& rows, const std::string& command) {
  std::string o = "# Calibration algorithms on the same targets\n\n";
  std::set<std::string> targets, params;
  for (const auto& r : rows) {
    targets.insert(r.targets_file);
    std::string p;
    for (const auto& x : r.params) p += x + ",";
    params.insert(p);
  }
  o += fmt::format(
      "{} calibrations of the targets {}, one row each. *Evaluations* counts every evaluation of the "
      "directory (the search, the replicate packings for the noise, the central differences, the truth); "
      "*search* those the optimiser or the surrogate asked for (start, optimise, design, infill, confirm); "
      "*to reach* the search's evaluations, in the order asked, up to the first whose J is within 1 of the "
      "final J_best (ΔJ = 1: the one-parameter 1σ contour of a χ² objective); *simulations* the cases run "
      "over every invocation. For each free parameter: the best point ± its Gauss–Newton standard error, "
      "and where the calibration is a synthetic recovery, (best − truth)/SE and SE/range.\n\n",
      rows.size(), targets.size() == 1 ? report_detail::code(*targets.begin()) : "(see the warnings)");
  if (targets.size() > 1)
    o += "**Warning:** the calibrations name different targets files; their J are not comparable.\n\n";
  if (params.size() > 1)
    o += "**Warning:** the calibrations free different parameters; the columns follow the first row's.\n\n";
  if (rows.empty()) return o;
  std::vector<std::string> head{"calibration", "algorithm", "evaluations", "search",    "to reach",
                                "simulations", "wall [s]",  "J_best",      "J at truth"};
  for (const auto& p : rows.front().params) {
    head.push_back(p + " ± SE");
    head.push_back("(" + p + " − truth)/SE");
    head.push_back("SE/range " + p);
  }
  head.push_back("truth within 2 SE, every SE ≤ 10 % of its range");
  o += md_header(head);
  for (const auto& r : rows) {
    std::vector<std::string> row{report_detail::code(r.dir),
                                 r.algorithm,
                                 std::to_string(r.evaluations),
                                 std::to_string(r.optimiser),
                                 r.to_reach > 0 ? std::to_string(r.to_reach) : "—",
                                 std::to_string(r.simulations),
                                 num(r.wall_s, 3),
                                 num(r.J_best),
                                 num(r.J_truth)};
    bool known = true, pass = true;
    for (std::size_t k = 0; k < rows.front().params.size(); ++k) {
      const bool have = k < r.params.size();
      const double b = have ? r.best[k] : std::nan(""), se = have ? r.std_error[k] : std::nan("");
      const double t = have ? r.truth[k] : std::nan(""), range = have ? r.range[k] : std::nan("");
      row.push_back(num(b) + " ± " + num(se, 3));
      const double z = (b - t) / se, rel = se / range;
      row.push_back(std::isfinite(z) ? fmt::format("{:+.2f}", z) : "—");
      row.push_back(std::isfinite(rel) ? fmt::format("{:.1f} %", 100.0 * rel) : "—");
      known = known && std::isfinite(z) && std::isfinite(rel);
      pass = pass && std::abs(z) <= 2.0 && rel <= 0.10;
    }
    row.push_back(!known ? "—" : pass ? "yes" : "no");
    o += md_row(row);
  }
  // the verdict in words: which recover the truth, and what each of the others misses
  std::string met, missed;
  for (const auto& r : rows) {
    std::string why;
    bool known = !r.params.empty();
    for (std::size_t k = 0; k < r.params.size(); ++k) {
      const double z = (r.best[k] - r.truth[k]) / r.std_error[k], rel = r.std_error[k] / r.range[k];
      known = known && std::isfinite(z) && std::isfinite(rel);
      if (std::isfinite(z) && std::abs(z) > 2.0)
        why += fmt::format("{}{} at {:+.2f} SE", why.empty() ? "" : ", ", r.params[k], z);
      if (std::isfinite(rel) && rel > 0.10)
        why +=
            fmt::format("{}{}'s SE {:.1f} % of its range", why.empty() ? "" : ", ", r.params[k], 100.0 * rel);
    }
    if (!known) continue;
    if (why.empty())
      met += (met.empty() ? "" : ", ") + r.algorithm;
    else
      missed += fmt::format("{}{} ({})", missed.empty() ? "" : "; ", r.algorithm, why);
  }
  if (!met.empty() || !missed.empty())
    o += fmt::format(
        "\nThe truth within 2 standard errors with every standard error at most 10 % of its range: "
        "{}. Missed: {}.\n",
        met.empty() ? "none" : met, missed.empty() ? "none" : missed);
  o += "\nCommits of the calibrations: ";
  std::set<std::string> commits;
  for (const auto& r : rows) commits.insert(r.commit.empty() ? "unrecorded" : r.commit);
  std::string c;
  for (const auto& x : commits) c += (c.empty() ? "" : ", ") + report_detail::code(x);
  o += c + ".\n\n";
  o += fmt::format(
      "Generated by `{}` (calibrate at commit `{}`) from the directories' files only; do not "
      "edit, rerun the command.\n",
      command, dem::ringshear::git_commit());
  return o;
}

}  // namespace calib
