// Sections 6-9 of the report: tables, trend checks, provenance; and the Markdown helpers.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "study/report_sections.hpp"
#include "study/trends.hpp"

namespace study::detail {

using common::parse_number;

std::string md_cell(const std::string& s) {
  std::string o;
  for (char ch : s) o += ch == '|' ? std::string("\\|") : ch == '\n' ? std::string(" ") : std::string(1, ch);
  return o.empty() ? " " : o;
}

std::string md_row(const std::vector<std::string>& cells) {
  std::string o = "|";
  for (const auto& c : cells) o += " " + md_cell(c) + " |";
  return o + "\n";
}

std::string md_header(const std::vector<std::string>& cells) {
  std::string o = md_row(cells) + "|";
  for (std::size_t k = 0; k < cells.size(); ++k) o += "---|";
  return o + "\n";
}

std::string file_safe(const std::string& s) {
  std::string o;
  for (char ch : s) o += std::isalnum(static_cast<unsigned char>(ch)) || ch == '.' || ch == '-' ? ch : '_';
  return o;
}

std::string stress_label(double kPa) {
  return fmt::format("{:g} kPa", kPa);
}

namespace {
std::string status_cell(const CaseData& c) {
  return c.reason.empty() ? c.status : c.status + ": " + c.reason;
}

std::vector<std::string> with_axes(const StudyData& s, std::vector<std::string> head,
                                   const std::vector<std::string>& tail) {
  head.insert(head.end(), s.axes.begin(), s.axes.end());
  head.insert(head.end(), tail.begin(), tail.end());
  return head;
}

std::vector<std::string> axis_values(const CaseData& c) {
  std::vector<std::string> v;
  for (const auto& a : c.axes) v.push_back(a.second);
  return v;
}

// A numeric cell to `digits` significant digits; other text unchanged.
std::string short_num(const std::string& cell, int digits = 4) {
  const double v = parse_number(cell);
  return std::isfinite(v) ? fmt_num(v, digits) : cell;
}

std::string join(const std::set<std::string>& v) {
  std::string o;
  for (const auto& x : v) o += (o.empty() ? "" : ", ") + x;
  return o;
}

double series_extreme(const CaseData& c, const std::string& col, bool max) {
  double best = kUnknown;
  for (double x : dem::ringshear::sample_column(c.series, col))
    if (std::isfinite(x) && (!std::isfinite(best) || (max ? x > best : x < best))) best = x;
  return best;
}
// Mean ± seed-to-seed standard deviation of each condition (the cases that differ only in the seed), when
// the study has replicates.
std::vector<std::string> concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

std::string replicate_table(const StudyData& s, const NoiseSource& noise) {
  const std::vector<std::string> metrics{"peak_q_kPa",        "gamma_at_peak_q",  "residual_q_kPa",
                                         "peak_tau_kPa",      "residual_tau_kPa", "final_vol_strain",
                                         "residual_porosity", "residual_cn"};
  const std::vector<std::string> heads{"peak q [kPa]",     "γ at peak q", "residual q [kPa]",  "peak τ [kPa]",
                                       "residual τ [kPa]", "final ε_v",   "residual porosity", "residual CN"};
  const auto conds = condition_stats(s, metrics);
  if (std::none_of(conds.begin(), conds.end(), [](const ConditionStats& c) { return c.seeds >= 2; })) {
    const std::vector<double> sd = noise.study ? pooled_sd(*noise.study, metrics) : std::vector<double>{};
    if (std::none_of(sd.begin(), sd.end(), [](double v) { return std::isfinite(v); }))
      return "\nEvery case has one seed: the seed-to-seed noise is unknown, and the trend verdicts below "
             "rest on the tolerances alone.\n";
    std::string o =
        "\nEvery case has one seed. The seed-to-seed noise is taken from the replicates of `" + noise.label +
        "`: each case takes the sample standard deviation of the source's condition of the same "
        "id (its seeds), or, where the source has none, the pooled one below (over its conditions "
        "with two or more seeds, sqrt(Σ(n−1)s²/Σ(n−1))). The trend verdicts below use it as the "
        "noise of each single case.\n\n";
    o += md_header(concat({"noise source"}, heads));
    std::vector<std::string> row{noise.label};
    for (double v : sd) row.push_back(fmt_num(v, 2));
    return o + md_row(row);
  }
  std::string o =
      "\nReplicate noise: mean ± sample standard deviation over the seeds of each condition (cases that "
      "differ only in `case.seed`). The trend verdicts use these means and this noise.\n\n";
  o += md_header(concat({"condition", "seeds"}, heads));
  for (const auto& c : conds) {
    std::vector<std::string> row{c.id, std::to_string(c.seeds)};
    for (std::size_t k = 0; k < metrics.size(); ++k)
      row.push_back(c.seeds >= 2 ? fmt_num(c.mean[k]) + " ± " + fmt_num(c.sd[k], 2) : fmt_num(c.mean[k]));
    o += md_row(row);
  }
  return o;
}
}  // namespace

std::string section_metrics(const StudyData& s, const NoiseSource& noise) {
  std::string o = "## 6. Metrics\n\n";
  o += "One row per case (metrics.csv definitions: residual = mean over the last residual window of γ; τ "
       "from the "
       "bottom-platen torque; porosity and CN global and final; ε_v contraction positive). Failed cases have "
       "no metrics.\n\n";
  o += md_header(with_axes(s, {"case"},
                           {"peak q [kPa]", "γ at peak q", "residual q [kPa]", "peak τ [kPa]",
                            "residual τ [kPa]", "peak τ/σ_n", "residual τ/σ_n", "final ε_v", "final porosity",
                            "final porosity (RVE)", "final CN", "final CN (RVE)", "mean I", "status"}));
  for (const auto& c : s.cases) {
    std::vector<std::string> row{c.id};
    for (const auto& v : axis_values(c)) row.push_back(v);
    for (const char* m :
         {"peak_q_kPa", "gamma_at_peak_q", "residual_q_kPa", "peak_tau_kPa", "residual_tau_kPa",
          "peak_tau_over_sigma", "residual_tau_over_sigma", "final_vol_strain", "final_porosity",
          "final_porosity_rve", "final_cn", "final_cn_rve", "mean_inertial_number"})
      row.push_back(fmt_num(c.metric(m)));
    row.push_back(status_cell(c));
    o += md_row(row);
  }
  o += replicate_table(s, noise);
  o += "\nSpecimens after preparation (porosity over the settled height between the platens, and over the "
       "nominal cell height as the paper's 53 % most likely is):\n\n";
  o += md_header({"case", "particles", "height after preparation [mm]", "h0 [mm]", "porosity (settled)",
                  "porosity (nominal height; paper 0.53)", "σ_n after preparation [kPa]"});
  for (const auto& c : s.cases)
    o += md_row({c.id, c.info("particles"), fmt_num(c.status_rec.prep_height_mm), fmt_num(c.metric("h0_mm")),
                 fmt_num(c.status_rec.prep_porosity_settled), fmt_num(c.status_rec.prep_porosity_nominal),
                 fmt_num(c.status_rec.prep_sigma_n_kPa)});
  return o + "\n";
}

std::string section_inertial(const StudyData& s) {
  std::string o = "## 7. Inertial number and normal-stress band\n\n";
  o += "Inertial number I = γ̇ d / √(σ_n/ρ) (paper: about 1e-6, quasi-static); σ_n from the vertical force on "
       "the "
       "top platen, band after the first 1 % of γ (the servo holds it; its error grows with rate).\n\n";
  o += md_header({"case", "mean I", "I min", "I max", "target σ_n [kPa]", "σ_n min [kPa]", "σ_n max [kPa]",
                  "σ_n mean [kPa]", "band (max − min) / target", "max |servo error| [kPa]"});
  for (const auto& c : s.cases) {
    const double lo = c.metric("sigma_n_min_kPa"), hi = c.metric("sigma_n_max_kPa");
    const double err = std::max(std::abs(series_extreme(c, "servo_error_kPa", false)),
                                std::abs(series_extreme(c, "servo_error_kPa", true)));
    o += md_row({c.id, fmt_num(c.metric("mean_inertial_number"), 3),
                 fmt_num(series_extreme(c, "inertial_number", false), 3),
                 fmt_num(series_extreme(c, "inertial_number", true), 3), fmt_num(c.sigma_kPa), fmt_num(lo),
                 fmt_num(hi), fmt_num(c.metric("sigma_n_mean_kPa")),
                 std::isfinite((hi - lo) / c.sigma_kPa)
                     ? fmt::format("{:.2f} %", 100.0 * (hi - lo) / c.sigma_kPa)
                     : "—",
                 fmt_num(err, 3)});
  }
  return o + "\n";
}

std::string section_trends(const StudyData& s, const NoiseSource& noise_source) {
  std::string o = "## 8. Paper trends\n\n";
  o +=
      "Each finding of the paper (DESIGN.md \"What the paper found\", items 1–4) as checkable statements. "
      "Cases that differ only in the seed are replicates of one condition and are compared by their means. A "
      "statement compares pairs of conditions that differ in one factor (RF, shear rate or normal stress) "
      "and match in every other factor and sweep axis. **A difference counts only beyond max(the rule's "
      "tolerance, 2 × the noise of that difference)**, the noise of a difference of means being "
      "√(s_a²/n_a + s_b²/n_b) with s the seed-to-seed standard deviation (a condition with one seed takes "
      "the pooled s of the conditions that have seeds); each pair then agrees, contradicts (beyond noise "
      "the other way) or is within noise. The verdict is *agrees* when every pair agrees, *disagrees* when "
      "every pair contradicts, *within noise* when every pair is, *mixed* otherwise, *not applicable* when "
      "the study lacks the cases; without replicates the noise is unknown and the rule says so. Porosity "
      "and CN are the global residual values (`residual_porosity`, `residual_cn`: mean over the residual "
      "window); \"delayed\" compares the time series at an early γ; stiffness is judged on q and on the "
      "torque-based τ (q starts at the consolidated state's deviator and relaxes first).\n\n";
  o += md_header({"#", "statement", "verdict", "numbers (case ids)", "rule"});
  int agree = 0, disagree = 0, noise = 0, mixed = 0, na = 0;
  for (const auto& t : evaluate_trends(s, {}, noise_source)) {
    o += md_row({t.finding, t.statement, to_string(t.verdict), t.evidence, t.rule});
    agree += t.verdict == Verdict::agrees;
    disagree += t.verdict == Verdict::disagrees;
    noise += t.verdict == Verdict::within_noise;
    mixed += t.verdict == Verdict::mixed;
    na += t.verdict == Verdict::not_applicable;
  }
  return o +
         fmt::format("\nSummary: {} agree, {} disagree, {} within noise, {} mixed, {} not applicable.\n\n",
                     agree, disagree, noise, mixed, na);
}

std::string section_provenance(const StudyData& s) {
  std::string o = "## 9. Provenance\n\n";
  o += md_header({"case", "status", "commit", "config hash", "specimen key", "seed", "dt [s]", "threads",
                  "prep wall [s]", "shear wall [s]", "case wall [s]", "shear steps", "µs / particle-step",
                  "local damping deposit / preparation / shear", "stiffness input", "residual window"});
  std::set<std::string> commits;
  for (const auto& c : s.cases) {
    commits.insert(c.info("commit"));
    const auto& k = c.status_rec;
    auto or_unknown = [&](const char* key) {
      const std::string t = k.text(key);
      return t.empty() ? std::string("?") : t;
    };
    o += md_row({c.id, c.status, c.info("commit"), c.info("config_hash"), c.info("specimen_key"),
                 c.info("seed").empty() ? fmt_num(c.seed, 10) : c.info("seed"), short_num(c.info("dt_s")),
                 c.info("threads"), short_num(k.text("prep_wall_s")), short_num(k.text("shear_wall_s")),
                 short_num(c.info("wall_s")), k.text("shear_steps"),
                 short_num(k.text("us_per_particle_step"), 3),
                 fmt::format("{} / {} / {}", or_unknown("local_damping_deposit"),
                             or_unknown("local_damping_preparation"), or_unknown("local_damping_shear")),
                 c.stiffness_input.empty() ? "?" : c.stiffness_input, fmt_num(c.residual_window)});
  }
  commits.erase("");
  o += fmt::format(
      "\nCommits of the cases: {}{}. Contact stiffnesses: `explicit` is Table 1's k_n, k_s (the default); "
      "`deformability` derives them from E* and κ* (Table 1 lists both and they disagree).\n\n",
      commits.empty() ? "unknown" : join(commits),
      commits.size() > 1 ? " (more than one: the cases were not all run by the same build)" : "");
  std::string failed;
  for (const auto& c : s.cases)
    if (!c.complete())
      failed += fmt::format("- `{}`: {}{}\n", c.id, c.status, c.reason.empty() ? "" : " — " + c.reason);
  o += failed.empty() ? "No failed cases.\n\n" : "Cases that did not complete:\n\n" + failed + "\n";
  return o;
}

}  // namespace study::detail
