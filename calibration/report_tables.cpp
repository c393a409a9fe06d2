// The tables of the calibration report: parameters (3), fit (4), local sensitivity (6, with its bar
// chart), correlation and standard errors (7) and Morris screening (8, with its bar chart).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "calibration/report_sections.hpp"
#include "calibration/targets.hpp"
#include "study/report_sections.hpp"

namespace calib::report_detail {

using study::detail::md_header;
using study::detail::md_row;

namespace {

std::string rel_error(double se, double best) {
  if (!std::isfinite(se) || !std::isfinite(best) || best == 0.0) return "—";
  return fmt::format("{:.3g} %", 100.0 * se / std::abs(best));
}

// Values in order of first appearance.
std::vector<std::string> distinct(const common::CsvTable& t, const std::string& col) {
  std::vector<std::string> v;
  for (std::size_t r = 0; r < t.rows.size(); ++r)
    if (std::find(v.begin(), v.end(), t.cell(r, col)) == v.end()) v.push_back(t.cell(r, col));
  return v;
}

std::string not_computed(const CalibData& d, const std::string& file) {
  const std::string s = d.sensitivity();
  if (s == "none")
    return "Not computed: the calibration ran with `sensitivity = none` (rerun with `--sensitivity local` or "
           "`--sensitivity morris`).\n\n";
  return "Not computed: " + file + " is not in the calibration directory (sensitivity = `" + s + "`).\n\n";
}

}  // namespace

std::string section_parameters(const CalibData& d) {
  std::string o = section_headings()[2] + "\n\n";
  if (!d.have_params)
    o += "parameters.csv is missing: only the free keys (from evaluations.csv) are known.\n\n";
  o += "Bounds, start and best point of every free parameter (parameters.csv). ±1σ is the linearised "
       "(Gauss–Newton) standard error at the best point (section 7), — when the sensitivities were not "
       "computed; the relative error is σ/|best|.\n\n";
  bool truths = false;
  for (const auto& p : d.params) truths = truths || std::isfinite(p.truth);
  std::vector<std::string> head{"parameter", "key", "lower bound",    "upper bound", "start",
                                "best",      "±1σ", "relative error", "σ / range"};
  if (truths) head.insert(head.end(), {"truth", "(best − truth)/σ"});
  o += md_header(head);
  for (const auto& p : d.params) {
    const double range = p.hi - p.lo;
    std::vector<std::string> row{
        p.name,
        code(p.key),
        num(p.lo),
        num(p.hi),
        num(p.start),
        num(p.best),
        num(p.std_error, 3),
        rel_error(p.std_error, p.best),
        std::isfinite(p.std_error) && range > 0 ? fmt::format("{:.1f} %", 100.0 * p.std_error / range) : "—"};
    if (truths) {
      row.push_back(num(p.truth));
      row.push_back(std::isfinite(p.truth) && p.std_error > 0
                        ? fmt::format("{:+.2f}", (p.best - p.truth) / p.std_error)
                        : "—");
    }
    o += md_row(row);
  }
  if (truths) {
    // the synthetic recovery's criteria (issue #12): the truth within 2 standard errors, and each standard
    // error at most 10 % of its range; stated, not tuned
    std::string within, sharp;
    bool all_within = true, all_sharp = true;
    for (const auto& p : d.params) {
      if (!std::isfinite(p.truth)) continue;
      const bool w = std::isfinite(p.std_error) && std::abs(p.best - p.truth) <= 2.0 * p.std_error;
      const bool s = std::isfinite(p.std_error) && p.std_error <= 0.1 * (p.hi - p.lo);
      all_within = all_within && w;
      all_sharp = all_sharp && s;
      within += fmt::format("{}{} {}", within.empty() ? "" : ", ", p.name, w ? "yes" : "no");
      sharp += fmt::format("{}{} {}", sharp.empty() ? "" : ", ", p.name, s ? "yes" : "no");
    }
    o += fmt::format(
        "\n**Recovery** (the targets were made by the model at the truth): the truth within 2 standard "
        "errors "
        "of the best point: {} ({}); each standard error at most 10 % of its range: {} ({}).\n",
        all_within ? "**yes**" : "**no**", within, all_sharp ? "**yes**" : "**no**", sharp);
    // the surrogate's posterior: the truth inside each 95 % credible interval, and its sd against the range
    if (d.have_posterior && d.posterior.has("ci_lo")) {
      std::string inside, sharp_post;
      bool all_in = true, all_sharp_post = true;
      for (const auto& p : d.params) {
        if (!std::isfinite(p.truth)) continue;
        for (std::size_t r = 0; r < d.posterior.rows.size(); ++r) {
          if (d.posterior.cell(r, "name") != p.name) continue;
          const double lo = d.posterior.number(r, "ci_lo"), hi = d.posterior.number(r, "ci_hi"),
                       sd = d.posterior.number(r, "sd");
          const bool in = lo <= p.truth && p.truth <= hi, sh = sd <= 0.1 * (p.hi - p.lo);
          all_in = all_in && in;
          all_sharp_post = all_sharp_post && sh;
          inside += fmt::format("{}{} {}", inside.empty() ? "" : ", ", p.name, in ? "yes" : "no");
          sharp_post += fmt::format("{}{} {}", sharp_post.empty() ? "" : ", ", p.name, sh ? "yes" : "no");
        }
      }
      if (!inside.empty())
        o += fmt::format(
            "\nBy the surrogate's posterior instead (below): the truth inside "
            "the 95 % credible interval: {} ({}); each posterior sd at most 10 % of its range: {} ({}).\n",
            all_in ? "**yes**" : "**no**", inside, all_sharp_post ? "**yes**" : "**no**", sharp_post);
    }
    // the evaluation at the truth on the fit's own packing: whose miss it is, the search's, the objective's,
    // or the noise's (the difference against the spread of J over the replicate packings of one point)
    const double jt = d.result.number("J_truth"), jb = d.result.number("J_best");
    std::vector<double> jn;
    for (const auto& e : d.evals.rows)
      if (e.purpose == "noise" && e.status != "failed" && std::isfinite(e.J)) jn.push_back(e.J);
    double sd_j = std::nan("");
    if (jn.size() >= 2) {
      double m = 0, v = 0;
      for (double x : jn) m += x / static_cast<double>(jn.size());
      for (double x : jn) v += (x - m) * (x - m) / static_cast<double>(jn.size() - 1);
      sd_j = std::sqrt(v);
    }
    if (std::isfinite(jt) && std::isfinite(jb)) {
      std::string verdict;
      if (std::isfinite(sd_j) && std::abs(jt - jb) <= 2.0 * sd_j)
        verdict = fmt::format(
            "The two differ by less than twice the sd of J over the replicate packings of one point ({}, {} "
            "packings): the objective cannot tell the truth from the best point, so the miss is the packing "
            "noise's.",
            num(sd_j, 3), jn.size());
      else if (jt < jb)
        verdict = "The truth scores lower: the search stopped short of the objective's minimum" +
                  (std::isfinite(sd_j) ? fmt::format(" (by more than twice the sd of J over the replicate "
                                                     "packings, {})",
                                                     num(sd_j, 3))
                                       : std::string()) +
                  ".";
      else
        verdict =
            "The best point scores lower" +
            (std::isfinite(sd_j) ? fmt::format(", by more than twice the sd of J over the replicate "
                                               "packings ({})",
                                               num(sd_j, 3))
                                 : std::string()) +
            ": the search found a lower J than the truth's, so the miss is the objective's (the targets' "
            "bias against the cell that fits them, or the noise of the one packing it fits on), not the "
            "search's.";
      o += fmt::format(
          "\nJ at the truth, simulated on the fit's own packing (evaluation {}): {}; at the best "
          "point: {}. {}\n",
          d.result.get("truth_eval", "?"), num(jt), num(jb), verdict);
    } else if (d.result.has("J_truth"))
      o += "\nThe simulation at the truth failed (warnings, section 9).\n";
  }
  return o + "\n";
}

namespace {
// The check's settings as the report quotes them: `key=value`, comma-separated ("" when none).
std::string check_settings(const CalibData& d) {
  std::string s;
  for (const auto& x : d.all("check")) s += (s.empty() ? "" : ", ") + code(x);
  return s;
}
}  // namespace

std::string section_fit(const CalibData& d) {
  std::string o = section_headings()[3] + "\n\n";
  if (!d.have_fit) return o + "Not computed: fit.csv is not in the calibration directory.\n\n";
  o += "Every target (row `line` of the targets file) against the simulated metric at the best point: "
       "residual = simulated − target, and residual/σ (its square summed over the targets is J). The "
       "replicate noise is the standard deviation of the metric over the replicate packings at the best "
       "point (— when the sensitivities were not computed).\n\n";
  const bool at_truth = d.fit.has("simulated_at_truth"), checked = d.fit.has("simulated_check");
  if (checked) {
    const std::string settings = check_settings(d);
    o += fmt::format(
        "**Check:** the best point simulated once more with {} on top of the search's settings, on the "
        "same packings (evaluation {}): J = {} there against {} in the search; the last columns give its "
        "metrics and residuals. A check J far above the search's says the search's geometry or settings "
        "bias the metrics the targets were made in.\n\n",
        settings.empty() ? "the check settings" : settings, d.result.get("check_eval", "?"),
        num(d.result.number("J_check")), num(d.result.number("J_best")));
  }
  std::vector<std::string> head{"line",
                                "case",
                                "metric",
                                "target ± σ",
                                "simulated at best",
                                "residual",
                                "residual/σ",
                                "replicate noise sd"};
  if (at_truth) head.insert(head.end(), {"simulated at truth", "residual/σ at truth"});
  if (checked) head.insert(head.end(), {"check", "residual/σ in the check"});
  o += md_header(head);
  double chi2 = 0;
  bool all = true;
  for (std::size_t r = 0; r < d.fit.rows.size(); ++r) {
    const double t = d.fit.number(r, "target"), s = d.fit.number(r, "sigma"),
                 y = d.fit.number(r, "simulated");
    double res = y - t, z = res / s;
    if (!std::isfinite(res)) res = d.fit.number(r, "residual");
    if (!std::isfinite(z)) z = d.fit.number(r, "normalised_residual");
    if (std::isfinite(z))
      chi2 += z * z;
    else
      all = false;
    std::vector<std::string> row{d.fit.cell(r, "line"),
                                 d.fit.cell(r, "case"),
                                 d.fit.cell(r, "metric"),
                                 fmt::format("{} ± {}", num(t), num(s, 3)),
                                 num(y),
                                 num(res, 3),
                                 num(z, 3),
                                 num(d.fit.number(r, "noise_sd"), 3)};
    if (at_truth) {
      const double yt = d.fit.number(r, "simulated_at_truth");
      row.push_back(num(yt));
      row.push_back(num((yt - t) / s, 3));
    }
    if (checked) {
      const double yc = d.fit.number(r, "simulated_check");
      row.push_back(num(yc));
      row.push_back(num((yc - t) / s, 3));
    }
    o += md_row(row);
  }
  o +=
      fmt::format("\nΣ (residual/σ)² = {}{}; J_best in result.csv = {}.\n\n", num(chi2),
                  all ? "" : " (targets without a simulated value left out)", num(d.result.number("J_best")));
  if (!d.fit.has("simulated_mapped")) return o;
  // the space mapping: the bias the check measured, the shifted targets, and the answer in the check geometry
  const std::string settings = check_settings(d);
  o += fmt::format(
      "**Space mapping** (`check_correct`): the check measured the bias of the search's settings against {} "
      "at the search's best point, b = check − search (same point, same packings); its sd is √2 × the "
      "replicate noise (two means of as many packings, the check's noise taken as the search's). The "
      "targets shifted by it, t − b, with σ widened by that sd, refitted the surrogate without a new "
      "simulation; its optimum (parameters.csv `value`; the search's best is `search_value`), simulated with "
      "{} (evaluation {}), is the answer: J = {} there against the unshifted targets. This removes a bias "
      "that is the same near the optimum (first-order space mapping); what is left of it shows in that "
      "J.\n\n",
      settings.empty() ? "the check settings" : settings, settings.empty() ? "the check settings" : settings,
      d.result.get("mapped_eval", "?"), num(d.result.number("J_mapped")));
  o += md_header({"line", "case", "metric", "target ± σ", "bias b ± sd", "shifted target ± σ",
                  "answer, check settings", "residual/σ there"});
  for (std::size_t r = 0; r < d.fit.rows.size(); ++r) {
    const double t = d.fit.number(r, "target"), s = d.fit.number(r, "sigma"),
                 ym = d.fit.number(r, "simulated_mapped");
    o += md_row({d.fit.cell(r, "line"), d.fit.cell(r, "case"), d.fit.cell(r, "metric"),
                 fmt::format("{} ± {}", num(t), num(s, 3)),
                 fmt::format("{} ± {}", num(d.fit.number(r, "bias"), 3), num(d.fit.number(r, "bias_sd"), 3)),
                 fmt::format("{} ± {}", num(d.fit.number(r, "mapped_target")),
                             num(d.fit.number(r, "mapped_sigma"), 3)),
                 num(ym), num((ym - t) / s, 3)});
  }
  return o + "\n";
}

std::string section_reference(const Context& c) {
  const CalibData& d = c.data;
  const std::string ref_file = d.meta.get("reference_targets");
  if (ref_file.empty() || !d.have_fit) return "";
  TargetSet ref;
  try {
    ref = read_targets(ref_file);
  } catch (const std::exception& e) {
    c.warnings.push_back("reference targets " + ref_file + " could not be read: " + e.what());
    return "";
  }
  std::string o = "### The targets against `" + ref_file + "`\n\n";
  o += "The same cases' values in another targets file (`reference_targets`, not fitted): target − reference "
       "in units of the target's σ, and the simulated value at the best point against the reference. Where "
       "the two files were made by the same model at the same parameters in different cells (or from "
       "different packings), the first column is the bias of one against the other, which the fit inherits "
       "in full.\n\n";
  o += md_header({"case", "metric", "target ± σ", "reference ± σ", "(target − reference)/σ",
                  "(simulated − reference)/σ"});
  double j_target = 0, j_ref = 0;
  int n = 0;
  for (std::size_t r = 0; r < d.fit.rows.size(); ++r) {
    const std::string label = d.fit.cell(r, "case"), metric = d.fit.cell(r, "metric");
    const auto it = std::find_if(ref.targets.begin(), ref.targets.end(),
                                 [&](const Target& t) { return t.c.label() == label && t.metric == metric; });
    if (it == ref.targets.end()) {
      o += md_row({label, metric, num(d.fit.number(r, "target")), "—", "—", "—"});
      continue;
    }
    const double t = d.fit.number(r, "target"), s = d.fit.number(r, "sigma"),
                 y = d.fit.number(r, "simulated");
    const double zt = (t - it->value) / s, zy = (y - it->value) / s, zs = (y - t) / s;
    o += md_row({label, metric, fmt::format("{} ± {}", num(t), num(s, 3)),
                 fmt::format("{} ± {}", num(it->value), num(it->sigma, 3)), num(zt, 3), num(zy, 3)});
    if (std::isfinite(zy) && std::isfinite(zs)) {
      j_ref += zy * zy;
      j_target += zs * zs;
      ++n;
    }
  }
  o += fmt::format(
      "\nThe best point scores Σ ((simulated − reference)/σ)² = {} against the reference and {} against the "
      "targets, over the {} targets both files hold.\n\n",
      num(j_ref), num(j_target), n);
  return o;
}

std::string section_sensitivity(const Context& c) {
  const CalibData& d = c.data;
  std::string o = section_headings()[5] + "\n\n";
  if (!d.have_sens) return o + not_computed(d, "sensitivity.csv") + identification(d);
  const auto params = distinct(d.sens, "parameter");
  std::vector<std::string> outputs;
  std::map<std::pair<std::string, std::string>, std::size_t> row;
  for (std::size_t r = 0; r < d.sens.rows.size(); ++r) {
    const std::string out = d.sens.cell(r, "case") + ":" + d.sens.cell(r, "metric");
    if (std::find(outputs.begin(), outputs.end(), out) == outputs.end()) outputs.push_back(out);
    row[{out, d.sens.cell(r, "parameter")}] = r;
  }
  auto value = [&](const std::string& out, const std::string& p, const char* col) {
    const auto it = row.find({out, p});
    return it == row.end() ? std::nan("") : d.sens.number(it->second, col);
  };
  o += "Local sensitivities at the best point by central differences (one-sided at a bound) with the step h "
       "= fd_step × range of each parameter (sensitivity.csv). Normalised sensitivity S = (∂y/∂p)·p/y: the "
       "% change of the target metric y per % change of the parameter p. step/noise = |∂y/∂p · h| / "
       "replicate noise sd: above 2 the difference is clear of the packing noise, below it the derivative "
       "is noise-dominated.\n\n";
  o += "Normalised sensitivities S (rows: target, columns: parameter):\n\n";
  std::vector<std::string> head{"target"};
  head.insert(head.end(), params.begin(), params.end());
  o += md_header(head);
  for (const auto& out : outputs) {
    std::vector<std::string> cells{out};
    for (const auto& p : params) cells.push_back(num(value(out, p, "normalised"), 3));
    o += md_row(cells);
  }
  o += "\n" + md_header({"target", "parameter", "∂y/∂p", "S", "step h", "step/noise", "one-sided"});
  for (const auto& out : outputs)
    for (const auto& p : params) {
      const double ratio = value(out, p, "step_over_noise");
      const auto it = row.find({out, p});
      const std::string one = it == row.end() ? "" : d.sens.cell(it->second, "one_sided");
      o += md_row({out, p, num(value(out, p, "dy_dp")), num(value(out, p, "normalised"), 3),
                   num(value(out, p, "step")),
                   num(ratio, 3) + (std::isfinite(ratio) && ratio < 2.0 ? " (below 2)" : ""),
                   one == "1"   ? "yes"
                   : one == "0" ? "no"
                                : "—"});
    }
  o += "\n";
  BarChart b{"sensitivity.svg",
             "Calibration " + d.name + ": |normalised sensitivity| at the best point",
             "target",
             "|S| = |dy/dp · p/y|",
             outputs,
             params,
             {}};
  for (const auto& p : params) {
    std::vector<double> v;
    for (const auto& out : outputs) v.push_back(std::abs(value(out, p, "normalised")));
    b.values.push_back(v);
  }
  o += c.plotter.render_script(
           b.file, [&](const std::string& svg) { return bar_script(b, svg); },
           "|Normalised sensitivity| of each target to each parameter at the best point", c.warnings) +
       "\n";
  return o + identification(d);
}

std::string identification(const CalibData& d) {
  if (d.sur_ident.rows.empty()) return "";
  const auto params = distinct(d.sur_ident, "parameter");
  std::vector<std::string> outputs;
  std::map<std::pair<std::string, std::string>, double> ratio;
  for (std::size_t r = 0; r < d.sur_ident.rows.size(); ++r) {
    const std::string out = d.sur_ident.cell(r, "case") + ":" + d.sur_ident.cell(r, "metric");
    if (std::find(outputs.begin(), outputs.end(), out) == outputs.end()) outputs.push_back(out);
    ratio[{out, d.sur_ident.cell(r, "parameter")}] = d.sur_ident.number(r, "swing_over_sigma");
  }
  std::string o = "### What identifies what (the surrogate)\n\n";
  o += "From the surrogate, over the whole range rather than at one point: how far each target's GP mean "
       "moves when one parameter alone crosses its range through the surrogate's optimum (the others held), "
       "in units of that target's σ_eff (surrogate_identification.csv). A target that moves by s σ_eff pins "
       "the parameter, alone, to about 1/s of its range (for a monotone response); below 2 it does not tell "
       "the ends of the range apart from its noise. The last row combines all targets, 1/√Σ s², as if they "
       "were independent and the response linear: the fraction of the range the targets together leave "
       "open.\n\n";
  std::vector<std::string> head{"target"};
  head.insert(head.end(), params.begin(), params.end());
  o += md_header(head);
  std::map<std::string, double> sum2;
  for (const auto& out : outputs) {
    std::vector<std::string> cells{out};
    for (const auto& p : params) {
      const auto it = ratio.find({out, p});
      const double s = it == ratio.end() ? std::nan("") : it->second;
      cells.push_back(num(s, 3) + (std::isfinite(s) && s < 2.0 ? " (below 2)" : ""));
      if (std::isfinite(s)) sum2[p] += s * s;
    }
    o += md_row(cells);
  }
  std::vector<std::string> last{"all targets: fraction of the range left open"};
  std::string identified;
  for (const auto& p : params) {
    const double f = sum2[p] > 0 ? 1.0 / std::sqrt(sum2[p]) : std::nan("");
    last.push_back(std::isfinite(f) ? fmt::format("{:.1f} %", 100.0 * f) : "—");
    // the identifying targets of p: those that move by at least 2 sigma_eff, largest first
    std::vector<std::pair<double, std::string>> by;
    for (const auto& out : outputs)
      if (const auto it = ratio.find({out, p}); it != ratio.end() && it->second >= 2.0)
        by.emplace_back(it->second, out);
    std::sort(by.begin(), by.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    std::string names;
    for (const auto& [v, out] : by)
      names += (names.empty() ? "" : ", ") + fmt::format("{} ({})", out, num(v, 3));
    identified +=
        fmt::format("- `{}`: {}\n", p, names.empty() ? "no target moves by 2 σ_eff across the range" : names);
  }
  o += md_row(last);
  o += "\nThe targets that identify each parameter (moving by at least 2 σ_eff across its range, largest "
       "first):\n\n" +
       identified + "\n";
  if (!d.sur_ident.has("morris_mu_star")) return o;
  // Morris on the surrogate: the same question averaged over the whole box
  std::map<std::pair<std::string, std::string>, std::pair<double, double>> mo;  // (mu*, sigma) / sigma_eff
  for (std::size_t r = 0; r < d.sur_ident.rows.size(); ++r) {
    const double se = d.sur_ident.number(r, "sigma_eff");
    mo[{d.sur_ident.cell(r, "case") + ":" + d.sur_ident.cell(r, "metric"),
        d.sur_ident.cell(r, "parameter")}] = {d.sur_ident.number(r, "morris_mu_star") / se,
                                              d.sur_ident.number(r, "morris_sigma") / se};
  }
  o += fmt::format(
      "Morris screening of the surrogate's GP means over the whole box ({} trajectories of 4 levels, no "
      "simulation: surrogate_identification.csv): μ* is the mean |elementary effect| per unit of the "
      "parameter's range and σ the sd of the elementary effects, both in units of the target's σ_eff. μ* ≥ 2 "
      "says the target moves by more than twice its noise across the range on average over the box, not "
      "only through the optimum as the swing above; a σ comparable to μ* says the effect depends on where in "
      "the box one stands (non-linearity or interaction with the other parameter).\n\n",
      d.sur_ident.cell(0, "morris_trajectories").empty() ? "?" : d.sur_ident.cell(0, "morris_trajectories"));
  std::vector<std::string> mh{"target"};
  for (const auto& p : params) {
    mh.push_back("μ*/σ_eff " + p);
    mh.push_back("σ/σ_eff " + p);
  }
  o += md_header(mh);
  for (const auto& out : outputs) {
    std::vector<std::string> cells{out};
    for (const auto& p : params) {
      const auto it = mo.find({out, p});
      const double ms = it == mo.end() ? std::nan("") : it->second.first;
      const double sd = it == mo.end() ? std::nan("") : it->second.second;
      cells.push_back(num(ms, 3) + (std::isfinite(ms) && ms < 2.0 ? " (below 2)" : ""));
      cells.push_back(num(sd, 3));
    }
    o += md_row(cells);
  }
  return o + "\n";
}

std::string section_correlation(const CalibData& d) {
  std::string o = section_headings()[6] + "\n\n";
  o += "The standard errors are linearised (Gauss–Newton): with the Jacobian J = ∂y/∂p at the best point "
       "and the weights W = diag(1/σ_eff,i²), the covariance of the parameters is C = (Jᵀ W J)⁻¹ (from an "
       "SVD of W^½ J; the pseudo-inverse when J is rank-deficient), σ_p = √C_pp (not rescaled by the "
       "reduced χ²) and the correlation C_ab / (σ_a σ_b). Each target's effective uncertainty adds its "
       "replicate noise to the target's own: σ_eff = √(σ_target² + sd_noise²). The estimate holds while "
       "the metrics are close to linear in the parameters over ±σ_p; a |correlation| near 1 means the "
       "targets constrain only a combination of the two parameters.\n\n";
  if (!d.have_corr) return o + not_computed(d, "correlation.csv");
  if (d.have_fit && d.fit.has("noise_sd")) {
    o += md_header({"target", "σ target", "replicate noise sd", "σ_eff"});
    for (std::size_t r = 0; r < d.fit.rows.size(); ++r) {
      const double s = d.fit.number(r, "sigma"), n = d.fit.number(r, "noise_sd");
      o += md_row({d.fit.cell(r, "case") + ":" + d.fit.cell(r, "metric"), num(s, 3), num(n, 3),
                   num(std::sqrt(s * s + (std::isfinite(n) ? n * n : 0.0)), 3)});
    }
    o += "\n";
  }
  o += md_header({"parameter", "best", "σ_p", "relative error"});
  for (const auto& p : d.params)
    o += md_row({p.name, num(p.best), num(p.std_error, 3), rel_error(p.std_error, p.best)});
  o += "\nCorrelation matrix (correlation.csv):\n\n";
  std::vector<std::string> head{"parameter"};
  for (std::size_t k = 1; k < d.corr.header.size(); ++k) head.push_back(d.corr.header[k]);
  o += md_header(head);
  for (const auto& r : d.corr.rows) {
    std::vector<std::string> cells{r.empty() ? "" : r[0]};
    for (std::size_t k = 1; k < d.corr.header.size(); ++k)
      cells.push_back(num(k < r.size() ? common::parse_number(r[k]) : std::nan(""), 3));
    o += md_row(cells);
  }
  return o + "\n";
}

std::string section_morris(const Context& c) {
  const CalibData& d = c.data;
  std::string o = section_headings()[7] + "\n\n";
  if (!d.have_morris) {
    if (d.sensitivity() == "morris")
      return o + "Not computed: morris.csv is not in the calibration directory.\n\n";
    return o + "Not requested (`--sensitivity morris`).\n\n";
  }
  o += fmt::format(
      "Morris elementary-effects screening over the whole box of bounds: {} one-at-a-time trajectories on a "
      "{}-level grid (calibration.csv). An elementary effect is the change of an output for a move of Δ of "
      "the parameter's range divided by Δ (unit-cube scale: roughly the change over the whole range); μ* "
      "is the mean of its absolute value (importance), μ its mean (sign), σ its standard deviation "
      "(non-linearity or interaction with the other parameter when comparable to μ*), SE the standard "
      "error of μ*. Outputs: J and every target metric, each in its own unit.\n\n",
      d.meta.get("morris_trajectories", "?"), d.meta.get("morris_levels", "?"));
  o += md_header({"output", "parameter", "μ*", "μ", "σ", "SE(μ*)", "σ/μ*"});
  const auto outputs = distinct(d.morris, "output"), params = distinct(d.morris, "parameter");
  std::map<std::pair<std::string, std::string>, double> mu_star;
  for (std::size_t r = 0; r < d.morris.rows.size(); ++r) {
    const double ms = d.morris.number(r, "mu_star"), sg = d.morris.number(r, "sigma");
    mu_star[{d.morris.cell(r, "output"), d.morris.cell(r, "parameter")}] = ms;
    o += md_row({d.morris.cell(r, "output"), d.morris.cell(r, "parameter"), num(ms),
                 num(d.morris.number(r, "mu")), num(sg), num(d.morris.number(r, "mu_star_se"), 3),
                 num(ms > 0 ? sg / ms : std::nan(""), 3)});
  }
  o += "\n";
  BarChart b{"morris.svg",
             "Calibration " + d.name + ": Morris μ* relative to the largest μ* of each output",
             "output",
             "μ* / largest μ* of the output",
             outputs,
             params,
             {}};
  for (const auto& p : params) {
    std::vector<double> v;
    for (const auto& out : outputs) {
      double top = 0;
      for (const auto& q : params) {
        const auto it = mu_star.find({out, q});
        if (it != mu_star.end() && std::isfinite(it->second)) top = std::max(top, it->second);
      }
      const auto it = mu_star.find({out, p});
      v.push_back(it != mu_star.end() && top > 0 ? it->second / top : std::nan(""));
    }
    b.values.push_back(v);
  }
  o += c.plotter.render_script(
           b.file, [&](const std::string& svg) { return bar_script(b, svg); },
           "Morris screening: mean absolute elementary effect of each output per parameter, relative to the "
           "largest of that output",
           c.warnings) +
       "\n";
  return o;
}

}  // namespace calib::report_detail
