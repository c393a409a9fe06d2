// The figures of the calibration report: whole gnuplot scripts (log-scale objective, bar charts, drawn
// by study::Plotter::render_script), section 2 (objective and parameters against the evaluation) and
// section 5 (q-gamma curves of the fitted cases at the start and at the best point).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>

#include "calibration/purpose.hpp"
#include "calibration/report_sections.hpp"
#include "dem/common/files.hpp"
#include "dem/common/gnuplot.hpp"
#include "dem/common/strings.hpp"
#include "dem/ringshear/case_record.hpp"
#include "study/report_sections.hpp"

namespace calib::report_detail {

namespace fs = std::filesystem;
using study::Curve;
using study::Figure;
using study::Panel;
using study::detail::file_safe;
using study::detail::md_header;
using study::detail::md_row;

namespace {
constexpr double kFailedJ = 1e12;  // objective.hpp: J of an evaluation whose case failed
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

// ---- gnuplot scripts -------------------------------------------------------------------------------

std::string log_y_script(const Figure& f, const std::string& svg_path) {
  std::string s = study::gnuplot_script(f, svg_path);
  const auto at = s.find("set multiplot");
  return at == std::string::npos ? s : s.insert(at, "set logscale y\n");
}

std::string bar_script(const BarChart& b, const std::string& svg_path) {
  using common::gnuplot_quote;
  std::string o =
      "set encoding utf8\nset terminal svg size 800,500 dynamic noenhanced font 'Helvetica,11' "
      "background rgb 'white'\nset output " +
      gnuplot_quote(svg_path) + "\nset grid ytics\nset title " + gnuplot_quote(b.title) + "\nset xlabel " +
      gnuplot_quote(b.xlabel) + "\nset ylabel " + gnuplot_quote(b.ylabel) +
      "\nset key top left horizontal noenhanced\nset datafile missing '?'\nset style data histogram\n"
      "set style histogram clustered gap 1\nset style fill solid 0.85 border rgb 'black'\n"
      "set boxwidth 0.9 relative\nset xtics rotate by 20 right nomirror\nset bmargin 8\n";
  double top = 0;  // headroom above the bars for the key
  for (const auto& v : b.values)
    for (double x : v)
      if (std::isfinite(x)) top = std::max(top, x);
  o += top > 0 ? fmt::format("set yrange [0:{:.10g}]\n", 1.25 * top) : std::string("set yrange [0:1]\n");
  o += "$bars << EOD\n";
  for (std::size_t c = 0; c < b.categories.size(); ++c) {
    std::string label = b.categories[c];
    std::replace(label.begin(), label.end(), '"', '\'');
    // a line break would end the data row (and an "EOD" line the block): labels are data, one line each
    for (char& ch : label)
      if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) ch = ' ';
    o += "\"" + label + "\"";
    for (std::size_t s = 0; s < b.series.size(); ++s) {
      const double v = c < b.values[s].size() ? b.values[s][c] : kNaN;
      o += std::isfinite(v) ? fmt::format(" {:.10g}", v) : std::string(" ?");
    }
    o += "\n";
  }
  o += "EOD\nplot ";
  for (std::size_t s = 0; s < b.series.size(); ++s)
    o += fmt::format("{}$bars using {}{} title {} lc rgb {}", s ? ", \\\n     " : "", s + 2,
                     s == 0 ? ":xtic(1)" : "", gnuplot_quote(b.series[s]), gnuplot_quote(study::palette(s)));
  return o + "\nset output\n";
}

// ---- section 2 ---------------------------------------------------------------------------------------

namespace {

bool ok_J(const CalibData& d, std::size_t r) {
  const double J = d.evals.rows[r].J;
  const std::string& st = d.evals.rows[r].status;
  return (st.empty() || st == "ok") && std::isfinite(J) && J < 0.5 * kFailedJ;
}

Curve vertical(double x, double y0, double y1, const std::string& title) {
  Curve v;
  v.title = title;
  v.x = {x, x};
  v.y = {y0, y1};
  v.color = "#7f7f7f";
  v.dash = 3;
  v.width = 1.5;
  return v;
}

}  // namespace

std::string section_objective(const Context& c) {
  const CalibData& d = c.data;
  std::string o = section_headings()[1] + "\n\n";
  const auto rows = d.optimiser_rows();
  bool has_start = false;
  for (std::size_t r : rows) has_start = has_start || d.evals.rows[r].purpose == to_string(Purpose::start);
  o += std::string(
           "The optimiser's objective history: J of every evaluation the optimiser asked for (purpose "
           "`start` and `optimise` in evaluations.csv) and the best J so far. ") +
       (has_start ? "The start point is evaluated first, as given. "
                  : "This run has no `start` evaluation (a calibrate older than that): J_start in result.csv "
                    "is the optimiser's first evaluation, which BOBYQA may have moved inwards from the given "
                    "start. ") +
       "Replicate (`noise`), central-difference (`jacobian`) and `morris` evaluations come after the "
       "optimisation and are only counted in the table below.\n\n";
  const double best_eval = d.result.number("best_eval");
  Curve J{"J", {}, {}, "#1f77b4", 1, 1.5}, best{"best so far", {}, {}, "#d62728", 2, 2.0};
  int failed = 0;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t r : rows) {
    if (!ok_J(d, r)) {
      ++failed;
      continue;
    }
    const double x = d.evals.rows[r].index, y = d.evals.rows[r].J;
    J.x.push_back(x);
    J.y.push_back(y);
    best.x.push_back(x);
    best.y.push_back(best.y.empty() ? y : std::min(best.y.back(), y));
    lo = std::min(lo, y);
    hi = std::max(hi, y);
  }
  if (J.x.empty()) {
    o += "No optimiser evaluation with a finite J: nothing to plot.\n\n";
  } else {
    const bool log = lo > 0;
    Panel p{"objective J against the evaluation",
            "evaluation",
            log ? "J (log scale)" : "J",
            {J, best},
            "top right",
            "",
            ""};
    if (std::isfinite(best_eval))
      p.curves.push_back(vertical(best_eval, lo, hi, fmt::format("best (evaluation {:g})", best_eval)));
    const Figure f{"objective.svg", "Calibration " + d.name + ": objective history", {p}};
    const std::string caption = fmt::format(
        "Objective J (sum of squared normalised residuals) of the {} optimiser evaluations{}, "
        "with the best so far",
        J.x.size(), failed ? fmt::format(" ({} failed, not drawn)", failed) : "");
    o += (log ? c.plotter.render_script(
                    f.file, [&](const std::string& svg) { return log_y_script(f, svg); }, caption, c.warnings)
              : c.plotter.render(f, caption, c.warnings)) +
         "\n";
  }

  // parameter trajectories, normalised to the bounds
  bool bounds = d.have_params && !d.params.empty();
  for (const auto& p : d.params) bounds = bounds && std::isfinite(p.lo) && std::isfinite(p.hi) && p.hi > p.lo;
  if (!bounds) {
    o += "Parameter trajectories not drawn: parameters.csv (the bounds) is missing.\n\n";
  } else if (!rows.empty()) {
    Panel p{"parameters normalised to their bounds",
            "evaluation",
            "(p − lo) / (hi − lo)",
            {},
            "top right",
            "",
            "[-0.05:1.05]"};
    for (std::size_t k = 0; k < d.params.size(); ++k) {
      Curve cv{d.params[k].name, {}, {}, study::palette(k), 1, 2.0};
      for (std::size_t r : rows) {
        cv.x.push_back(d.evals.rows[r].index);
        cv.y.push_back((d.evals.value(r, d.params[k].key) - d.params[k].lo) /
                       (d.params[k].hi - d.params[k].lo));
      }
      p.curves.push_back(cv);
    }
    if (std::isfinite(best_eval)) p.curves.push_back(vertical(best_eval, 0.0, 1.0, "best"));
    const Figure f{"parameters.svg", "Calibration " + d.name + ": parameter trajectories", {p}};
    o += c.plotter.render(f,
                          "Free parameters at each optimiser evaluation, as fractions of their ranges (0: "
                          "lower bound, 1: upper bound)",
                          c.warnings) +
         "\n";
  }

  // evaluations by purpose
  struct Tally {
    int n = 0, failed = 0;
    double sims = 0, cached = 0, wall = 0;
  };
  std::vector<std::string> order;
  std::map<std::string, Tally> t;
  for (std::size_t r = 0; r < d.evals.rows.size(); ++r) {
    const EvaluationRow& e = d.evals.rows[r];
    if (!t.count(e.purpose)) order.push_back(e.purpose);
    Tally& x = t[e.purpose];
    ++x.n;
    x.failed += e.status == "failed";
    auto add = [&](double v, double& acc) {
      if (std::isfinite(v)) acc += v;
    };
    add(e.simulations, x.sims);
    add(e.cached, x.cached);
    add(e.wall_s, x.wall);
  }
  o += md_header({"purpose", "evaluations", "failed", "simulations run", "cases cached", "wall [s]"});
  for (const auto& p : order)
    o += md_row({p, std::to_string(t[p].n), std::to_string(t[p].failed), num(t[p].sims, 6),
                 num(t[p].cached, 6), num(t[p].wall, 4)});
  o += fmt::format("\nresult.csv: {} simulations in all, wall time {} s.\n\n",
                   d.result.get("simulations", "?"), num(d.result.number("wall_s")));

  // the history itself
  if (!rows.empty()) {
    std::vector<std::string> head{"eval", "purpose"};
    for (const auto& p : d.params) head.push_back(p.name);
    head.insert(head.end(), {"J", "best so far", "status"});
    o += "Optimiser history (evaluations.csv):\n\n" + md_header(head);
    double so_far = std::numeric_limits<double>::infinity();
    for (std::size_t r : rows) {
      const EvaluationRow& e = d.evals.rows[r];
      std::vector<std::string> row{std::to_string(e.index), e.purpose};
      for (const auto& p : d.params) row.push_back(num(d.evals.value(r, p.key)));
      const double Jv = e.J;
      if (ok_J(d, r)) so_far = std::min(so_far, Jv);
      row.push_back(ok_J(d, r) ? num(Jv) : "failed");
      row.push_back(std::isfinite(so_far) ? num(so_far) : "—");
      row.push_back(e.status);
      if (std::to_string(e.index) == d.result.get("best_eval")) row[0] = "**" + row[0] + "** (best)";
      o += md_row(row);
    }
    o += "\n";
  }
  return o;
}

// ---- section 5 ---------------------------------------------------------------------------------------

namespace {

struct CaseSeries {
  std::string id;
  std::vector<dem::ringshear::Sample> ts;
  double residual_window = kNaN;  // the case's output.residual_strain_window
  bool found = false;
};

CaseSeries load_case(const CalibData& d, const std::string& id, std::vector<std::string>& warnings) {
  namespace rs = dem::ringshear;
  CaseSeries s;
  s.id = id;
  if (id.empty()) return s;
  const std::string dir = (fs::path(d.dir) / "cases" / id).string();
  std::vector<std::string> problems;
  rs::CaseRecord r =
      rs::read_case_dir(dir, &problems, rs::case_parts::kTimeseries, rs::case_parts::kTimeseries);
  for (const auto& p : problems) warnings.push_back("case " + id + ": " + p);
  if (r.timeseries) {
    s.ts = std::move(*r.timeseries);
    auto any = [&](double rs::Sample::*f) {
      return std::any_of(s.ts.begin(), s.ts.end(), [&](const rs::Sample& x) { return !std::isnan(x.*f); });
    };
    s.found = any(&rs::Sample::shear_strain) && any(&rs::Sample::q_kPa);
    if (!s.found) warnings.push_back("case " + id + ": timeseries.csv has no shear_strain or q_kPa column");
  }
  // the window only places the residual target line: a configuration that cannot be read leaves it out
  std::vector<std::string> ignored;
  if (const auto cfg = rs::read_case_dir(dir, &ignored, rs::case_parts::kConfig).config)
    s.residual_window = cfg->output.residual_window;
  return s;
}

Curve q_curve(const CaseSeries& s, const std::string& title, const std::string& color, int dash) {
  Curve k{title, {}, {}, color, dash, 2.0};
  if (!s.found) return k;
  for (const auto& x : s.ts) {
    k.x.push_back(100.0 * x.shear_strain);
    k.y.push_back(x.q_kPa);
  }
  return k;
}

double last_finite(const std::vector<double>& v) {
  for (auto it = v.rbegin(); it != v.rend(); ++it)
    if (std::isfinite(*it)) return *it;
  return kNaN;
}

Curve hline(double x0, double x1, double y, const std::string& title, const std::string& color, int dash,
            double width) {
  return Curve{title, {x0, x1}, {y, y}, color, dash, width};
}

// Labels of the target cases in target order, and the case ids of the start and of the best per label.
struct CasePoint {
  std::string label, start_id, best_id;
};

std::vector<CasePoint> case_points(const CalibData& d) {
  std::vector<CasePoint> out;
  auto find = [&](const std::string& label) -> CasePoint& {
    for (auto& c : out)
      if (c.label == label) return c;
    out.push_back({label, "", ""});
    return out.back();
  };
  for (const auto& o : d.evals.outputs) find(o.substr(0, o.rfind(':')));
  for (const auto& id : common::split(d.result.get("start_cases"), ';')) find(case_label(id)).start_id = id;
  for (const auto& id : common::split(d.result.get("best_cases"), ';')) find(case_label(id)).best_id = id;
  return out;
}

}  // namespace

std::string section_curves(const Context& c) {
  const CalibData& d = c.data;
  std::string o = section_headings()[4] + "\n\n";
  o += "Deviatoric stress q against shear strain γ of every target case, at the start point (dashed, the "
       "cases of `start_cases` in result.csv) and at the best point (solid, `best_cases`), from the cases' "
       "timeseries.csv. The case's q targets are drawn as horizontal lines (dashed: the target, dotted: "
       "± σ; black: peak, grey dash-dotted: residual): a peak target across the whole test, a residual "
       "target across the residual window "
       "(the last `residual_strain_window` of γ, over which the residual is averaged); a target γ at peak "
       "as a vertical line.\n\n";
  const auto points = case_points(d);
  if (points.empty()) return o + "No target cases (no target columns in evaluations.csv).\n\n";
  o += md_header({"target case", "start case", "best case", "targets drawn", "targets not drawn"});
  std::string figs;
  for (const auto& cp : points) {
    const CaseSeries s0 = load_case(d, cp.start_id, c.warnings), s1 = load_case(d, cp.best_id, c.warnings);
    Panel p{cp.label, "shear strain γ [%]", "q [kPa]", {}, "bottom right", "", ""};
    p.curves.push_back(q_curve(s0, "start " + cp.start_id, "#1f77b4", 2));
    p.curves.push_back(q_curve(s1, "best " + cp.best_id, "#d62728", 1));
    double gmax = kNaN;
    for (const auto* s : {&s0, &s1})
      if (s->found) {
        const double g = 100.0 * last_finite(dem::ringshear::sample_column(s->ts, "shear_strain"));
        if (std::isfinite(g) && !(g <= gmax)) gmax = g;
      }
    const double window = std::isfinite(s1.residual_window) ? s1.residual_window : s0.residual_window;
    double ylo = std::numeric_limits<double>::infinity(), yhi = -ylo;
    for (const auto& k : p.curves)
      for (double y : k.y)
        if (std::isfinite(y)) {
          ylo = std::min(ylo, y);
          yhi = std::max(yhi, y);
        }
    std::string drawn, not_drawn;
    std::vector<Curve> vlines;
    for (std::size_t r = 0; r < d.fit.rows.size(); ++r) {
      if (d.fit.cell(r, "case") != cp.label) continue;
      const std::string& m = d.fit.cell(r, "metric");
      const double t = d.fit.number(r, "target"), sg = d.fit.number(r, "sigma");
      const bool is_q = m.size() > 5 && m.compare(m.size() - 5, 5, "q_kPa") == 0;
      const bool residual = m.rfind("residual", 0) == 0;
      std::string& list =
          (std::isfinite(gmax) && std::isfinite(t) && (is_q || m == "gamma_at_peak_q")) ? drawn : not_drawn;
      list += (list.empty() ? "" : ", ") + m;
      if (&list == &not_drawn) continue;
      if (m == "gamma_at_peak_q") {
        vlines.push_back(Curve{
            fmt::format("target {} = {}", m, num(t)), {100.0 * t, 100.0 * t}, {0.0, 0.0}, "#000000", 4, 1.5});
        continue;
      }
      const double x0 = residual && std::isfinite(window) ? std::max(0.0, gmax - 100.0 * window) : 0.0;
      p.curves.push_back(hline(
          x0, gmax, t,
          fmt::format("target {} = {}{}", m, num(t), std::isfinite(sg) ? " ± " + num(sg, 3) : std::string()),
          residual ? "#555555" : "#000000", residual ? 4 : 2, 1.5));
      ylo = std::min(ylo, t);
      yhi = std::max(yhi, t);
      if (std::isfinite(sg)) {
        for (double y : {t - sg, t + sg})
          p.curves.push_back(hline(x0, gmax, y, "", residual ? "#555555" : "#000000", 3, 1.0));
      }
    }
    for (auto& v : vlines) {
      v.y = {std::isfinite(ylo) ? ylo : 0.0, std::isfinite(yhi) ? yhi : 1.0};
      p.curves.push_back(v);
    }
    o += md_row({cp.label, code(cp.start_id), code(cp.best_id), drawn.empty() ? "none" : drawn,
                 not_drawn.empty() ? "none" : not_drawn});
    figs += "### " + cp.label + "\n\n";
    if (!s0.found && !s1.found) {
      figs += "No time series of this case at the start or at the best point.\n\n";
      continue;
    }
    const Figure f{"case_" + file_safe(cp.label) + ".svg", "Calibration " + d.name + ": " + cp.label, {p}};
    figs += c.plotter.render(f,
                             fmt::format("q–γ of {} at the start (dashed) and at the best point (solid), "
                                         "with its targets",
                                         cp.label),
                             c.warnings) +
            "\n";
  }
  if (!d.have_fit) o += "\nfit.csv is missing: the targets are not drawn.\n";
  return o + "\n" + figs;
}

std::string section_posterior(const Context& c) {
  const CalibData& d = c.data;
  if (d.meta.get("algorithm") != "surrogate") return "";
  std::string o = "### The surrogate and the posterior\n\n";
  o += "`--algorithm surrogate` (calibration/surrogate.hpp): a maximin Latin-hypercube design over the "
       "bounds, "
       "one Gaussian process (Matérn 5/2, one length scale per parameter, constant mean, hyperparameters by "
       "maximum likelihood) per target metric, whose fitted nugget is that metric's packing noise σ_noise; "
       "infill at the largest expected improvement of J on the surrogate, where J uses "
       "σ_eff² = σ_target² + σ_noise², until the expected improvement falls below the noise sd of J "
       "(√(2 Σ σ_noise⁴/σ_eff⁴)) at an optimum that has been simulated (within 0.02 of each range; if it "
       "has not, that round simulates it instead, so that no stop trusts an unchecked prediction) or the "
       "budget is spent; the best point is the minimiser of the surrogate's "
       "E[J], then simulated (`confirm`). The posterior of the parameters (uniform prior over the bounds, "
       "likelihood t_i ~ N(μ_i(p), σ_eff,i² + s_i(p)²), μ_i and s_i the GP's mean and sd) is sampled with a "
       "random-walk Metropolis chain on the surrogate (no simulations).\n\n";
  if (!d.rounds.rows.empty()) {
    o += md_header({"round", "evaluations so far", "largest expected improvement", "stop threshold",
                    "E[J] at the surrogate optimum", "then"});
    for (std::size_t r = 0; r < d.rounds.rows.size(); ++r) {
      const std::string next = d.rounds.cell(r, "next");
      o += md_row({d.rounds.cell(r, "round"), d.rounds.cell(r, "evaluations"),
                   num(d.rounds.number(r, "expected_improvement"), 3),
                   num(d.rounds.number(r, "threshold"), 3), num(d.rounds.number(r, "J_pred"), 4),
                   next == "verify" ? "simulate the optimum (below the threshold, unchecked)"
                   : next.empty()   ? "–"
                                    : next});
    }
    o += fmt::format("\nTermination: `{}`.\n\n", d.result.get("termination", "?"));
  }
  if (!d.sur_metrics.rows.empty()) {
    o +=
        "Every target with its noise: the sd over the replicate packings at the surrogate's first optimum "
        "(the between-packing noise, which the targets' own packings also carry), the GP's nugget (the noise "
        "within the one shared packing of the common random numbers), the σ_eff that the surrogate's J "
        "uses (√(σ² + replicate sd² + nugget²)), and the surrogate's prediction at its optimum (± its own "
        "sd):\n\n";
    o += md_header(
        {"case", "metric", "target ± σ", "replicate sd", "GP nugget", "σ_eff", "surrogate prediction"});
    for (std::size_t r = 0; r < d.sur_metrics.rows.size(); ++r) {
      const double rep = d.have_fit && r < d.fit.rows.size() ? d.fit.number(r, "noise_sd") : std::nan("");
      o += md_row({d.sur_metrics.cell(r, "case"), d.sur_metrics.cell(r, "metric"),
                   fmt::format("{} ± {}", num(d.sur_metrics.number(r, "target")),
                               num(d.sur_metrics.number(r, "sigma"), 3)),
                   num(rep, 3), num(d.sur_metrics.number(r, "noise_sd"), 3),
                   num(d.sur_metrics.number(r, "sigma_eff"), 3),
                   fmt::format("{} ± {}", num(d.sur_metrics.number(r, "predicted")),
                               num(d.sur_metrics.number(r, "predicted_sd"), 3))});
    }
    o += "\n";
  }
  if (!d.have_posterior) return o + "posterior.csv is missing: no posterior.\n\n";
  o += "Posterior of every parameter against the Gauss–Newton standard error at the confirmed best point "
       "(— when the sensitivities were not computed):\n\n";
  o += md_header({"parameter", "surrogate optimum", "posterior mean ± sd", "95 % credible interval",
                  "Gauss–Newton ±1σ"});
  for (std::size_t r = 0; r < d.posterior.rows.size(); ++r)
    o += md_row(
        {d.posterior.cell(r, "name"), num(d.posterior.number(r, "surrogate_optimum")),
         fmt::format("{} ± {}", num(d.posterior.number(r, "mean")), num(d.posterior.number(r, "sd"), 3)),
         fmt::format("[{}, {}]", num(d.posterior.number(r, "ci_lo")), num(d.posterior.number(r, "ci_hi"))),
         num(d.posterior.number(r, "gauss_newton_std_error"), 3)});
  o += "\n";
  const auto& names = d.samples.header;
  if (names.size() < 2 || d.samples.rows.empty()) return o;
  // pairwise scatter of the samples, one panel per pair (at most 3 pairs side by side)
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t a = 0; a < names.size(); ++a)
    for (std::size_t b = a + 1; b < names.size() && pairs.size() < 3; ++b) pairs.emplace_back(a, b);
  const auto script = [&](const std::string& svg) {
    using common::gnuplot_quote;
    std::string s = fmt::format(
        "set encoding utf8\nset terminal svg size {},450 dynamic noenhanced font 'Helvetica,11' background "
        "rgb 'white'\nset output {}\nset grid\n$post << EOD\n",
        400 * pairs.size() + 100, gnuplot_quote(svg));
    for (std::size_t r = 0; r < d.samples.rows.size(); ++r) {
      for (std::size_t k = 0; k < names.size(); ++k)
        s += fmt::format("{}{:.8g}", k ? " " : "", d.samples.number(r, names[k]));
      s += "\n";
    }
    s += fmt::format("EOD\nset multiplot layout 1,{} title {}\n", pairs.size(),
                     gnuplot_quote("posterior samples of the parameters (surrogate)"));
    for (const auto& [a, b] : pairs)
      s += "set xlabel " + gnuplot_quote(names[a]) + "\nset ylabel " + gnuplot_quote(names[b]) +
           fmt::format("\nplot $post using {}:{} with dots lc rgb '#1f77b4' notitle\n", a + 1, b + 1);
    return s + "unset multiplot\n";
  };
  o += c.plotter.render_script("posterior.svg", script,
                               fmt::format("{} posterior samples (thinned chain) of every pair of parameters",
                                           d.samples.rows.size()),
                               c.warnings) +
       "\n";
  return o;
}

}  // namespace calib::report_detail
