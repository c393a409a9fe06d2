#include "study/trends.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

namespace study {

namespace {

enum class Factor { rate, stress, rf };

struct Check {
  bool applicable = false;
  bool agrees = false;
  std::string text;
};

using PairFn = std::function<Check(const CaseData& a, const CaseData& b)>;  // a: RF / faster / higher sigma
using CaseFn = std::function<Check(const CaseData& c)>;
using Scope = std::function<bool(const CaseData& c)>;

bool same(double a, double b) {
  return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b));
}

// Everything a case is, except the factor under comparison.
std::map<std::string, std::string> signature(const CaseData& c, Factor f) {
  std::map<std::string, std::string> m;
  if (f != Factor::rate) m["rate"] = fmt_num(c.rate_deg_s, 10);
  if (f != Factor::stress) m["sigma"] = fmt_num(c.sigma_kPa, 10);
  if (f != Factor::rf) {
    m["mu_r"] = fmt_num(c.mu_r, 10);
    m["rolling"] = c.rolling_model;
    m["rf"] = c.rf ? "1" : "0";
  }
  m["seed"] = fmt_num(c.seed, 10);
  for (const auto& [k, v] : c.axes)
    if (k != kRateKey && k != kStressKey && k != kMuRKey && k != kRollingKey) m[k] = v;
  return m;
}

double level(const CaseData& c, Factor f) {
  switch (f) {
    case Factor::rate:
      return c.rate_deg_s;
    case Factor::stress:
      return c.sigma_kPa;
    case Factor::rf:
      return c.rf ? 1.0 : 0.0;
  }
  return 0.0;
}

std::vector<std::pair<const CaseData*, const CaseData*>> pairs(const StudyData& s, Factor f,
                                                               const Scope& scope) {
  std::vector<std::pair<const CaseData*, const CaseData*>> out;
  for (const auto& a : s.cases)
    for (const auto& b : s.cases)
      if (a.complete() && b.complete() && scope(a) && scope(b) && level(a, f) > level(b, f) &&
          signature(a, f) == signature(b, f))
        out.emplace_back(&a, &b);
  return out;
}

// Expects va > vb by more than tol (relative to |vb| when rel).
Check greater(const std::string& ida, double va, const std::string& idb, double vb, double tol, bool rel) {
  Check c;
  if (!std::isfinite(va) || !std::isfinite(vb)) {
    c.text = fmt::format("{} {} vs {} {} (missing value)", ida, fmt_num(va), idb, fmt_num(vb));
    return c;
  }
  c.applicable = true;
  const double margin = rel ? tol * std::abs(vb) : tol;
  c.agrees = va - vb > margin;
  const std::string delta = rel && vb != 0.0 ? fmt::format("{:+.1f} %", 100.0 * (va - vb) / std::abs(vb))
                                             : fmt::format("Δ {:+.3g}", va - vb);
  c.text = fmt::format("{} {} vs {} {} ({}{})", ida, fmt_num(va), idb, fmt_num(vb), delta,
                       c.agrees ? "" : (va > vb ? ", within tolerance" : ""));
  return c;
}

PairFn metric_greater(const std::string& m, double tol, bool rel, bool a_larger) {
  return [=](const CaseData& a, const CaseData& b) {
    return a_larger ? greater(a.id, a.metric(m), b.id, b.metric(m), tol, rel)
                    : greater(b.id, b.metric(m), a.id, a.metric(m), tol, rel);
  };
}

double final_gamma(const CaseData& c) {
  const double g = c.metric("final_shear_strain");
  if (std::isfinite(g) || c.series.empty()) return g;
  return c.series.number(c.series.rows.size() - 1, "shear_strain");
}

double early_gamma(const CaseData& a, const CaseData& b, const TrendTolerances& t) {
  return std::min(t.early_gamma, 0.5 * std::min(final_gamma(a), final_gamma(b)));
}

double first(const CaseData& c, const std::string& col) {
  return c.series.empty() ? kUnknown : c.series.number(0, col);
}

double secant_stiffness(const CaseData& c, double g) {
  const double g0 = first(c, "shear_strain");
  return (value_at(c.series, "shear_strain", "q_kPa", g) - first(c, "q_kPa")) / (g - g0);
}

double post_peak_drop(const CaseData& c) {
  const double p = c.metric("peak_q_kPa");
  return (p - c.metric("residual_q_kPa")) / p;
}

Verdict combine(const std::vector<Check>& checks, int& n, int& k) {
  n = k = 0;
  for (const auto& c : checks)
    if (c.applicable) {
      ++n;
      k += c.agrees;
    }
  if (n == 0) return Verdict::not_applicable;
  return k == n ? Verdict::agrees : k == 0 ? Verdict::disagrees : Verdict::mixed;
}

TrendResult result(const std::string& finding, const std::string& statement, const std::string& rule,
                   const std::vector<Check>& checks, const std::string& needs) {
  TrendResult r{finding, statement, rule, Verdict::not_applicable, ""};
  int n = 0, k = 0;
  r.verdict = combine(checks, n, k);
  for (const auto& c : checks) r.evidence += (r.evidence.empty() ? "" : "; ") + c.text;
  if (r.verdict == Verdict::mixed) r.evidence = fmt::format("{} of {} agree: {}", k, n, r.evidence);
  if (r.verdict == Verdict::not_applicable && r.evidence.empty()) r.evidence = "needs " + needs;
  return r;
}

class Evaluator {
 public:
  Evaluator(const StudyData& s, const TrendTolerances& t) : s_(s), t_(t) {}

  void pair(const std::string& finding, const std::string& statement, const std::string& rule, Factor f,
            const Scope& scope, const PairFn& fn, const std::string& needs) {
    std::vector<Check> checks;
    for (const auto& [a, b] : pairs(s_, f, scope)) checks.push_back(fn(*a, *b));
    out_.push_back(result(finding, statement, rule, checks, needs));
  }

  void each(const std::string& finding, const std::string& statement, const std::string& rule,
            const Scope& scope, const CaseFn& fn, const std::string& needs) {
    std::vector<Check> checks;
    for (const auto& c : s_.cases)
      if (c.complete() && scope(c)) checks.push_back(fn(c));
    out_.push_back(result(finding, statement, rule, checks, needs));
  }

  // HR-LR CN loss with RF against the same loss without RF (four cases matching in everything else).
  void cn_loss_interaction(const std::string& statement) {
    std::vector<Check> checks;
    const auto all = pairs(s_, Factor::rate, [](const CaseData&) { return true; });
    for (const auto& [a, b] : all) {
      if (!a->rf || !b->rf) continue;
      for (const auto& [c, d] : all)
        if (!c->rf && !d->rf && signature(*a, Factor::rf) == signature(*c, Factor::rf) &&
            signature(*b, Factor::rf) == signature(*d, Factor::rf)) {
          const double with = b->metric("residual_cn") - a->metric("residual_cn");
          const double without = d->metric("residual_cn") - c->metric("residual_cn");
          checks.push_back(greater(fmt::format("{}−{}", b->id, a->id), with,
                                   fmt::format("{}−{}", d->id, c->id), without, t_.cn_abs, false));
        }
    }
    out_.push_back(result("4", statement,
                          fmt::format("CN loss (LR − HR residual CN) larger with RF by > {}", t_.cn_abs),
                          checks, "LR and HR cases with and without RF at the same σ_n"));
  }

  std::vector<TrendResult> take() { return std::move(out_); }

 private:
  const StudyData& s_;
  const TrendTolerances& t_;
  std::vector<TrendResult> out_;
};

Scope any() {
  return [](const CaseData&) { return true; };
}
Scope at_stress(double kPa) {
  return [kPa](const CaseData& c) { return same(c.sigma_kPa, kPa); };
}

void finding1(Evaluator& e, const StudyData& s, const TrendTolerances& t) {
  std::vector<double> levels{200.0, 500.0};
  for (double x : s.stress_levels())
    if (std::none_of(levels.begin(), levels.end(), [&](double y) { return same(x, y); })) levels.push_back(x);
  std::sort(levels.begin(), levels.end());
  const std::string rule = fmt::format("RF − SP > {:g} % of SP", 100.0 * t.strength_rel);
  for (double x : levels) {
    const std::string at = fmt::format("at {:g} kPa", x),
                      needs = fmt::format("cases with and without RF {}", at);
    e.pair("1", "RF raises peak q " + at, rule, Factor::rf, at_stress(x),
           metric_greater("peak_q_kPa", t.strength_rel, true, true), needs);
    e.pair("1", "RF raises residual q " + at, rule, Factor::rf, at_stress(x),
           metric_greater("residual_q_kPa", t.strength_rel, true, true), needs);
  }
}

void finding2(Evaluator& e, const TrendTolerances& t) {
  const std::string needs = "LR and HR cases otherwise alike";
  e.pair(
      "2", "Rate changes peak q little", fmt::format("|HR − LR| ≤ {:g} % of LR", 100.0 * t.rate_peak_rel),
      Factor::rate, any(),
      [tol = t.rate_peak_rel](const CaseData& a, const CaseData& b) {
        Check c = greater(a.id, a.metric("peak_q_kPa"), b.id, b.metric("peak_q_kPa"), 0.0, true);
        c.agrees = c.applicable && std::abs(a.metric("peak_q_kPa") - b.metric("peak_q_kPa")) <=
                                       tol * std::abs(b.metric("peak_q_kPa"));
        return c;
      },
      needs);
  e.each(
      "2", "LR peak q near 1 % γ",
      fmt::format("{:g} % ≤ γ at peak q ≤ {:g} %", 100.0 * t.peak_gamma_lo, 100.0 * t.peak_gamma_hi),
      [](const CaseData& c) { return c.rate_label() == "LR"; },
      [t](const CaseData& c) {
        const double g = c.metric("gamma_at_peak_q");
        Check k{std::isfinite(g), g >= t.peak_gamma_lo && g <= t.peak_gamma_hi,
                fmt::format("{} γ_peak = {}", c.id, fmt_num(g))};
        return k;
      },
      "an LR case");
  e.pair(
      "2", "LR is stiffer than HR",
      fmt::format("secant (q(γ={:g}) − q(0))/γ: LR − HR > {:g} % of HR", t.stiffness_gamma,
                  100.0 * t.strength_rel),
      Factor::rate, any(),
      [t](const CaseData& a, const CaseData& b) {
        return greater(b.id, secant_stiffness(b, t.stiffness_gamma), a.id,
                       secant_stiffness(a, t.stiffness_gamma), t.strength_rel, true);
      },
      needs);
  e.pair(
      "2", "LR drops more sharply after the peak than HR",
      fmt::format("(peak − residual q)/peak: LR − HR > {:g}", t.drop_abs), Factor::rate, any(),
      [t](const CaseData& a, const CaseData& b) {
        return greater(b.id, post_peak_drop(b), a.id, post_peak_drop(a), t.drop_abs, false);
      },
      needs);
  // a peak at the very end of both runs is no evidence either way: the difference must exceed 0.002
  // (two samples of the default sample_strain of a quick study)
  e.pair("2", "HR rises gradually: γ at peak q later for HR", "γ at peak q: HR − LR > 0.002", Factor::rate,
         any(), metric_greater("gamma_at_peak_q", 0.002, false, true), needs);
}

void finding3(Evaluator& e, const TrendTolerances& t) {
  e.each(
      "3", "Specimens contract (final ε_v > 0)", fmt::format("final ε_v > {:g}", t.vol_abs), any(),
      [t](const CaseData& c) {
        const double v = c.metric("final_vol_strain");
        return Check{std::isfinite(v), v > t.vol_abs, fmt::format("{} {}", c.id, fmt_num(v))};
      },
      "a complete case");
  e.pair("3", "500 kPa contracts more than 200 kPa",
         fmt::format("final ε_v: higher σ_n − lower σ_n > {:g}", t.vol_abs), Factor::stress, any(),
         metric_greater("final_vol_strain", t.vol_abs, false, true),
         "cases at two normal stresses otherwise alike");
  e.pair(
      "3", "High rate delays contraction",
      fmt::format("ε_v at γ = min({:g}, half the shorter run): LR − HR > {:g}", t.early_gamma, t.vol_abs),
      Factor::rate, any(),
      [t](const CaseData& a, const CaseData& b) {
        const double g = early_gamma(a, b, t);
        Check c = greater(b.id, value_at(b.series, "shear_strain", "vol_strain", g), a.id,
                          value_at(a.series, "shear_strain", "vol_strain", g), t.vol_abs, false);
        c.text += fmt::format(" at γ = {}", fmt_num(g, 3));
        return c;
      },
      "LR and HR cases otherwise alike, with time series");
  e.pair("3", "RF contracts more", fmt::format("final ε_v: RF − SP > {:g}", t.vol_abs), Factor::rf, any(),
         metric_greater("final_vol_strain", t.vol_abs, false, true),
         "cases with and without RF otherwise alike");
}

void finding4(Evaluator& e, const TrendTolerances& t) {
  const std::string n_rule = fmt::format("residual porosity difference > {:g}", t.porosity_abs);
  const std::string cn_rule = fmt::format("residual CN difference > {:g}", t.cn_abs);
  const std::string stress = "cases at two normal stresses otherwise alike";
  const std::string rf = "cases with and without RF otherwise alike",
                    rate = "LR and HR cases otherwise alike";
  e.pair("4", "500 kPa has lower porosity than 200 kPa", n_rule, Factor::stress, any(),
         metric_greater("residual_porosity", t.porosity_abs, false, false), stress);
  e.pair("4", "500 kPa has higher CN than 200 kPa", cn_rule, Factor::stress, any(),
         metric_greater("residual_cn", t.cn_abs, false, true), stress);
  e.pair("4", "RF has higher residual porosity", n_rule, Factor::rf, any(),
         metric_greater("residual_porosity", t.porosity_abs, false, true), rf);
  e.pair("4", "RF has lower residual CN", cn_rule, Factor::rf, any(),
         metric_greater("residual_cn", t.cn_abs, false, false), rf);
  e.pair(
      "4", "High rate delays the porosity drop",
      fmt::format("porosity drop from the start to γ = min({:g}, half the shorter run): LR − HR > {:g}",
                  t.early_gamma, t.porosity_abs),
      Factor::rate, any(),
      [t](const CaseData& a, const CaseData& b) {
        const double g = early_gamma(a, b, t);
        auto drop = [g](const CaseData& c) {
          return first(c, "porosity") - value_at(c.series, "shear_strain", "porosity", g);
        };
        Check c = greater(b.id, drop(b), a.id, drop(a), t.porosity_abs, false);
        c.text += fmt::format(" at γ = {}", fmt_num(g, 3));
        return c;
      },
      rate + ", with time series");
  e.pair("4", "HR has slightly higher residual porosity", n_rule, Factor::rate, any(),
         metric_greater("residual_porosity", t.porosity_abs, false, true), rate);
  e.pair("4", "HR has lower residual CN", cn_rule, Factor::rate, any(),
         metric_greater("residual_cn", t.cn_abs, false, false), rate);
  e.cn_loss_interaction("The CN loss at high rate is larger with RF");
}

}  // namespace

std::string to_string(Verdict v) {
  switch (v) {
    case Verdict::agrees:
      return "agrees";
    case Verdict::disagrees:
      return "disagrees";
    case Verdict::mixed:
      return "mixed";
    case Verdict::not_applicable:
      return "not applicable";
  }
  return "?";
}

std::vector<TrendResult> evaluate_trends(const StudyData& s, const TrendTolerances& tol) {
  Evaluator e(s, tol);
  finding1(e, s, tol);
  finding2(e, tol);
  finding3(e, tol);
  finding4(e, tol);
  return e.take();
}

}  // namespace study
