#include "study/trends.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <optional>

namespace study {

namespace {

enum class Factor { rate, stress, rf };

// A condition: the complete cases that differ only in the seed (replicates); a trend compares conditions.
struct Condition {
  std::string id;                        // the case id without its "-s<seed>" suffix
  std::vector<const CaseData*> members;  // in summary order
  const CaseData& first() const { return *members.front(); }
};

// Mean and sample standard deviation of one quantity over a condition's replicates.
struct Stat {
  double mean = kUnknown, sd = kUnknown;
  int n = 0;
};

using Quantity = std::function<double(const CaseData&)>;

enum class Outcome { agrees, contradicts, within_noise, missing };

struct Check {
  Outcome outcome = Outcome::missing;
  std::string text;
};

using PairFn = std::function<Check(const Condition& a, const Condition& b)>;  // a: RF / faster / higher σ
using CondFn = std::function<Check(const Condition& c)>;
using Scope = std::function<bool(const CaseData& c)>;

bool same(double a, double b) {
  return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b));
}

bool is_seed_axis(const std::string& k) {
  return k == "case.seed";
}

// Everything a case is, except the factor under comparison and the seed.
std::map<std::string, std::string> signature(const CaseData& c, std::optional<Factor> f) {
  std::map<std::string, std::string> m;
  if (f != Factor::rate) m["rate"] = fmt_num(c.rate_deg_s, 10);
  if (f != Factor::stress) m["sigma"] = fmt_num(c.sigma_kPa, 10);
  if (f != Factor::rf) {
    m["mu_r"] = fmt_num(c.mu_r, 10);
    m["rolling"] = c.rolling_model;
    m["rf"] = c.rf ? "1" : "0";
  }
  for (const auto& [k, v] : c.axes)
    if (k != kRateKey && k != kStressKey && k != kMuRKey && k != kRollingKey && !is_seed_axis(k)) m[k] = v;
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

std::string condition_id(const CaseData& c) {
  // replicates of a sweep are named <id>-s<seed>
  const auto p = c.id.rfind("-s");
  if (p == std::string::npos || p + 2 >= c.id.size()) return c.id;
  for (std::size_t k = p + 2; k < c.id.size(); ++k)
    if (!std::isdigit(static_cast<unsigned char>(c.id[k]))) return c.id;
  return c.id.substr(0, p);
}

std::vector<Condition> conditions_of(const StudyData& s) {
  std::vector<Condition> out;
  std::vector<std::map<std::string, std::string>> keys;
  for (const auto& c : s.cases) {
    if (!c.complete()) continue;
    const auto key = signature(c, std::nullopt);
    const auto it = std::find(keys.begin(), keys.end(), key);
    if (it == keys.end()) {
      keys.push_back(key);
      out.push_back({condition_id(c), {&c}});
    } else {
      out[static_cast<std::size_t>(it - keys.begin())].members.push_back(&c);
    }
  }
  return out;
}

Stat stat_of(const Condition& c, const Quantity& q) {
  Stat st;
  double sum = 0.0;
  std::vector<double> v;
  for (const CaseData* m : c.members) {
    const double x = q(*m);
    if (std::isfinite(x)) v.push_back(x);
  }
  st.n = static_cast<int>(v.size());
  if (v.empty()) return st;
  for (double x : v) sum += x;
  st.mean = sum / st.n;
  if (st.n >= 2) {
    double ss = 0.0;
    for (double x : v) ss += (x - st.mean) * (x - st.mean);
    st.sd = std::sqrt(ss / (st.n - 1));
  }
  return st;
}

// Noise of the mean of a condition: its own sd / sqrt(n), or (one seed) the pooled sd of the quantity
// over every condition with replicates; NaN when the study has no replicates at all.
double noise_of(const Stat& st, double pooled_sd) {
  if (st.n == 0) return kUnknown;
  const double sd = st.n >= 2 ? st.sd : pooled_sd;
  return std::isfinite(sd) ? sd / std::sqrt(double(st.n)) : kUnknown;
}

constexpr double kNoiseFactor = 2.0;  // a difference counts when it exceeds twice its noise

std::string value_text(const std::string& id, const Stat& st) {
  if (st.n >= 2) return fmt::format("{} {} ± {} (n = {})", id, fmt_num(st.mean), fmt_num(st.sd, 2), st.n);
  return fmt::format("{} {}", id, fmt_num(st.mean));
}

// Expects a > b by more than max(tol, 2 x the noise of the difference) (tol relative to |b| when rel);
// a difference beyond the noise the other way contradicts; anything between is within noise.
Check greater(const std::string& ida, const Stat& a, double noise_a, const std::string& idb, const Stat& b,
              double noise_b, double tol, bool rel) {
  Check c;
  if (!std::isfinite(a.mean) || !std::isfinite(b.mean)) {
    c.text = fmt::format("{} {} vs {} {} (missing value)", ida, fmt_num(a.mean), idb, fmt_num(b.mean));
    return c;
  }
  const double d = a.mean - b.mean;
  const double noise = std::hypot(noise_a, noise_b);
  const bool known = std::isfinite(noise);
  const double margin = std::max(rel ? tol * std::abs(b.mean) : tol, known ? kNoiseFactor * noise : 0.0);
  const double against = known ? kNoiseFactor * noise : 0.0;
  c.outcome = d > margin ? Outcome::agrees : d <= -against ? Outcome::contradicts : Outcome::within_noise;
  const std::string delta = rel && b.mean != 0.0 ? fmt::format("{:+.1f} %", 100.0 * d / std::abs(b.mean))
                                                 : fmt::format("Δ {:+.3g}", d);
  const std::string noise_text = known && (a.n >= 2 || b.n >= 2 || noise > 0.0)
                                     ? fmt::format(", noise {}", fmt_num(noise, 2))
                                     : std::string();
  c.text = fmt::format(
      "{} vs {} ({}{}{})", value_text(ida, a), value_text(idb, b), delta, noise_text,
      c.outcome == Outcome::within_noise ? (known ? ", within noise" : ", within tolerance") : "");
  return c;
}

// Expects lo <= value <= hi: agrees when value +- 2 noise lies inside, contradicts when outside.
Check within(const std::string& id, const std::string& name, const Stat& v, double noise, double lo,
             double hi) {
  Check c;
  c.text = fmt::format("{} {} = {}", id, name, fmt_num(v.mean)) +
           (v.n >= 2 ? fmt::format(" ± {} (n = {})", fmt_num(v.sd, 2), v.n) : std::string());
  if (!std::isfinite(v.mean)) return c;
  const double e = std::isfinite(noise) ? kNoiseFactor * noise : 0.0;
  c.outcome = v.mean - e >= lo && v.mean + e <= hi ? Outcome::agrees
              : v.mean + e < lo || v.mean - e > hi ? Outcome::contradicts
                                                   : Outcome::within_noise;
  return c;
}

double final_gamma(const CaseData& c) {
  const double g = c.metric("final_shear_strain");
  if (std::isfinite(g) || c.series.empty()) return g;
  return c.series.back().shear_strain;
}

double first(const CaseData& c, const std::string& col) {
  return c.series.empty() ? kUnknown : c.series.front().get(col);
}

double post_peak_drop(const CaseData& c) {
  const double p = c.metric("peak_q_kPa");
  return (p - c.metric("residual_q_kPa")) / p;
}

Quantity metric_q(const std::string& m) {
  return [m](const CaseData& c) { return c.metric(m); };
}

Verdict combine(const std::vector<Check>& checks, int& n, int& agree, int& noise) {
  n = agree = noise = 0;
  int against = 0;
  for (const auto& c : checks) {
    if (c.outcome == Outcome::missing) continue;
    ++n;
    agree += c.outcome == Outcome::agrees;
    against += c.outcome == Outcome::contradicts;
    noise += c.outcome == Outcome::within_noise;
  }
  if (n == 0) return Verdict::not_applicable;
  if (agree == n) return Verdict::agrees;
  if (against == n) return Verdict::disagrees;
  if (noise == n) return Verdict::within_noise;
  return Verdict::mixed;
}

// sqrt(sum (n - 1) s² / sum (n - 1)) of a quantity over the conditions with two or more seeds (NaN: none).
double pooled_sd_of(const std::vector<Condition>& conds, const Quantity& q) {
  double ss = 0.0;
  int dof = 0;
  for (const auto& c : conds) {
    const Stat st = stat_of(c, q);
    if (st.n >= 2 && std::isfinite(st.sd)) {
      ss += (st.n - 1) * st.sd * st.sd;
      dof += st.n - 1;
    }
  }
  return dof > 0 ? std::sqrt(ss / dof) : kUnknown;
}

class Evaluator {
 public:
  Evaluator(const StudyData& s, const TrendTolerances& t, const NoiseSource& noise)
      : t_(t), conds_(conditions_of(s)), noise_label_(noise.label) {
    for (const auto& c : conds_) replicated_ = replicated_ || c.members.size() >= 2;
    if (!replicated_ && noise.study) noise_conds_ = conditions_of(*noise.study);
  }

  // Pooled sd of a quantity over the conditions with replicates (NaN when there are none); a study
  // without replicates takes it from the noise source's conditions, if it has one.
  double pooled_sd(const Quantity& q) const { return pooled_sd_of(replicated_ ? conds_ : noise_conds_, q); }

  // Pairs of conditions (a, b) with a at the higher level of f, alike in everything else.
  std::vector<std::pair<const Condition*, const Condition*>> pairs(Factor f, const Scope& scope) const {
    std::vector<std::pair<const Condition*, const Condition*>> out;
    for (const auto& a : conds_)
      for (const auto& b : conds_)
        if (scope(a.first()) && scope(b.first()) && level(a.first(), f) > level(b.first(), f) &&
            signature(a.first(), f) == signature(b.first(), f))
          out.emplace_back(&a, &b);
    return out;
  }

  // a's quantity greater than b's (a_larger), or b's greater than a's.
  PairFn greater_fn(const Quantity& q, double tol, bool rel, bool a_larger) const {
    return [this, q, tol, rel, a_larger](const Condition& a, const Condition& b) {
      const Stat sa = stat_of(a, q), sb = stat_of(b, q);
      const double na = noise(a, sa, q), nb = noise(b, sb, q);
      return a_larger ? greater(a.id, sa, na, b.id, sb, nb, tol, rel)
                      : greater(b.id, sb, nb, a.id, sa, na, tol, rel);
    };
  }

  // The seed-to-seed sd that stands for a condition's own when it has one seed: the pooled sd of the
  // study's replicates; without any, the sd of the noise source's condition of the same id (e.g. the
  // sector's LR-200 for the full ring's LR-200) when it has two or more seeds, else the source's pooled sd.
  double sd_for(const Condition& c, const Quantity& q) const {
    if (!replicated_)
      for (const auto& nc : noise_conds_)
        if (nc.id == c.id) {
          const Stat st = stat_of(nc, q);
          if (st.n >= 2 && std::isfinite(st.sd)) return st.sd;
        }
    return pooled_sd(q);
  }
  // Noise of the mean of condition c (its statistics st of quantity q).
  double noise(const Condition& c, const Stat& st, const Quantity& q) const {
    return noise_of(st, sd_for(c, q));
  }

  void pair(const std::string& finding, const std::string& statement, const std::string& rule, Factor f,
            const Scope& scope, const PairFn& fn, const std::string& needs) {
    std::vector<Check> checks;
    for (const auto& [a, b] : pairs(f, scope)) checks.push_back(fn(*a, *b));
    out_.push_back(result(finding, statement, rule, checks, needs));
  }

  void each(const std::string& finding, const std::string& statement, const std::string& rule,
            const Scope& scope, const CondFn& fn, const std::string& needs) {
    std::vector<Check> checks;
    for (const auto& c : conds_)
      if (scope(c.first())) checks.push_back(fn(c));
    out_.push_back(result(finding, statement, rule, checks, needs));
  }

  // HR-LR CN loss with RF against the same loss without RF (four conditions matching in everything else).
  void cn_loss_interaction(const std::string& statement) {
    std::vector<Check> checks;
    const Quantity cn = metric_q("residual_cn");
    const auto all = pairs(Factor::rate, [](const CaseData&) { return true; });
    for (const auto& [a, b] : all) {
      if (!a->first().rf || !b->first().rf) continue;
      for (const auto& [c, d] : all)
        if (!c->first().rf && !d->first().rf &&
            signature(a->first(), Factor::rf) == signature(c->first(), Factor::rf) &&
            signature(b->first(), Factor::rf) == signature(d->first(), Factor::rf)) {
          const Stat sa = stat_of(*a, cn), sb = stat_of(*b, cn), sc = stat_of(*c, cn), sd = stat_of(*d, cn);
          Stat with{sb.mean - sa.mean, kUnknown, 1}, without{sd.mean - sc.mean, kUnknown, 1};
          const double nw = std::hypot(noise(*a, sa, cn), noise(*b, sb, cn)),
                       nwo = std::hypot(noise(*c, sc, cn), noise(*d, sd, cn));
          checks.push_back(greater(fmt::format("{}−{}", b->id, a->id), with, nw,
                                   fmt::format("{}−{}", d->id, c->id), without, nwo, t_.cn_abs, false));
        }
    }
    out_.push_back(result("4", statement,
                          fmt::format("CN loss (LR − HR residual CN) larger with RF by > {}", t_.cn_abs),
                          checks, "LR and HR cases with and without RF at the same σ_n"));
  }

  bool replicated() const { return replicated_; }
  std::vector<TrendResult> take() { return std::move(out_); }

 private:
  TrendResult result(const std::string& finding, const std::string& statement, const std::string& rule,
                     const std::vector<Check>& checks, const std::string& needs) const {
    const std::string noise_note = replicated_ ? ""
                                   : noise_conds_.empty()
                                       ? " (one seed per case: noise unknown)"
                                       : " (one seed per case: noise s from " + noise_label_ + ")";
    TrendResult r{finding, statement, rule + noise_note, Verdict::not_applicable, ""};
    int n = 0, agree = 0, noise = 0;
    r.verdict = combine(checks, n, agree, noise);
    for (const auto& c : checks) r.evidence += (r.evidence.empty() ? "" : "; ") + c.text;
    if (r.verdict == Verdict::mixed)
      r.evidence =
          fmt::format("{} of {} agree{}: {}", agree, n,
                      noise > 0 ? fmt::format(", {} within noise", noise) : std::string(), r.evidence);
    if (r.verdict == Verdict::not_applicable && r.evidence.empty()) r.evidence = "needs " + needs;
    return r;
  }

  const TrendTolerances& t_;
  std::vector<Condition> conds_;
  std::vector<Condition> noise_conds_;  // of the noise source (only when the study has no replicates)
  std::string noise_label_;
  bool replicated_ = false;
  std::vector<TrendResult> out_;
};

Scope any() {
  return [](const CaseData&) { return true; };
}
Scope at_stress(double kPa) {
  return [kPa](const CaseData& c) { return same(c.sigma_kPa, kPa); };
}

double early_gamma(const Condition& a, const Condition& b, const TrendTolerances& t) {
  double g = t.early_gamma;
  for (const Condition* c : {&a, &b})
    for (const CaseData* m : c->members) g = std::min(g, 0.5 * final_gamma(*m));
  return g;
}

// A pair check on a quantity computed at a strain chosen from both conditions (the "delayed" findings).
PairFn at_early_gamma(const Evaluator& e, const TrendTolerances& t, double tol,
                      std::function<double(const CaseData&, double)> q) {
  return [&e, t, tol, q](const Condition& a, const Condition& b) {
    const double g = early_gamma(a, b, t);
    const Quantity qg = [q, g](const CaseData& c) { return q(c, g); };
    Check c = e.greater_fn(qg, tol, false, false)(a, b);  // LR (b) larger than HR (a)
    c.text += fmt::format(" at γ = {}", fmt_num(g, 3));
    return c;
  };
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
           e.greater_fn(metric_q("peak_q_kPa"), t.strength_rel, true, true), needs);
    e.pair("1", "RF raises residual q " + at, rule, Factor::rf, at_stress(x),
           e.greater_fn(metric_q("residual_q_kPa"), t.strength_rel, true, true), needs);
  }
}

void finding2(Evaluator& e, const TrendTolerances& t) {
  const std::string needs = "LR and HR cases otherwise alike";
  const Quantity peak = metric_q("peak_q_kPa");
  e.pair(
      "2", "Rate changes peak q little",
      fmt::format("|HR − LR| + 2 noise ≤ {:g} % of LR (agrees), |HR − LR| − 2 noise > {:g} % (disagrees)",
                  100.0 * t.rate_peak_rel, 100.0 * t.rate_peak_rel),
      Factor::rate, any(),
      [&e, tol = t.rate_peak_rel, peak](const Condition& a, const Condition& b) {
        const Stat sa = stat_of(a, peak), sb = stat_of(b, peak);
        const double na = e.noise(a, sa, peak), nb = e.noise(b, sb, peak);
        Check c = greater(a.id, sa, na, b.id, sb, nb, 0.0, true);
        if (c.outcome == Outcome::missing) return c;
        const double noise = std::hypot(na, nb);
        const double e2 = std::isfinite(noise) ? kNoiseFactor * noise : 0.0;
        const double d = std::abs(sa.mean - sb.mean), lim = tol * std::abs(sb.mean);
        c.outcome = d + e2 <= lim  ? Outcome::agrees
                    : d - e2 > lim ? Outcome::contradicts
                                   : Outcome::within_noise;
        const auto cut = c.text.find(", within");
        if (cut != std::string::npos) c.text = c.text.substr(0, cut) + ")";
        return c;
      },
      needs);
  // on q and on the torque-based tau (the paper plots q; tau is what the platens measure)
  for (const char* metric : {"gamma_at_peak_q", "gamma_at_peak_tau"}) {
    const std::string name = std::string(metric) == "gamma_at_peak_q" ? "q" : "τ";
    e.each(
        "2", "LR peak " + name + " near 1 % γ",
        fmt::format("{:g} % ≤ γ at peak {} ≤ {:g} % (± 2 noise)", 100.0 * t.peak_gamma_lo, name,
                    100.0 * t.peak_gamma_hi),
        [](const CaseData& c) { return c.rate_label() == "LR"; },
        [&e, t, metric](const Condition& c) {
          const Quantity g = metric_q(metric);
          const Stat st = stat_of(c, g);
          return within(c.id, "γ_peak", st, e.noise(c, st, g), t.peak_gamma_lo, t.peak_gamma_hi);
        },
        "an LR case");
  }
  // judged on q and on the torque-based tau: q starts at the consolidated deviator and relaxes first, so
  // its secant near gamma = 0 measures relaxation as much as stiffness
  for (const char* col : {"q_kPa", "tau_bottom_kPa"}) {
    const std::string name = std::string(col) == "q_kPa" ? "q" : "τ";
    const Quantity secant = [col, g = t.stiffness_gamma](const CaseData& c) {
      const double g0 = first(c, "shear_strain");
      return (value_at(c.series, "shear_strain", col, g) - first(c, col)) / (g - g0);
    };
    e.pair("2", "LR is stiffer than HR (" + name + ")",
           fmt::format("secant ({0}(γ={1:g}) − {0}(0))/γ: LR − HR > {2:g} % of HR", name, t.stiffness_gamma,
                       100.0 * t.strength_rel),
           Factor::rate, any(), e.greater_fn(secant, t.strength_rel, true, false), needs);
  }
  e.pair("2", "LR drops more sharply after the peak than HR",
         fmt::format("(peak − residual q)/peak: LR − HR > {:g}", t.drop_abs), Factor::rate, any(),
         e.greater_fn(post_peak_drop, t.drop_abs, false, false), needs);
  // a peak at the very end of both runs is no evidence either way: the difference must exceed 0.002
  // (two samples of the default sample_strain of a quick study)
  e.pair("2", "HR rises gradually: γ at peak q later for HR", "γ at peak q: HR − LR > 0.002", Factor::rate,
         any(), e.greater_fn(metric_q("gamma_at_peak_q"), 0.002, false, true), needs);
}

void finding3(Evaluator& e, const TrendTolerances& t) {
  const Quantity eps = metric_q("final_vol_strain");
  e.each(
      "3", "Specimens contract (final ε_v > 0)", fmt::format("final ε_v > {:g}", t.vol_abs), any(),
      [&e, t, eps](const Condition& c) {
        const Stat st = stat_of(c, eps);
        Check k = within(c.id, "final ε_v", st, e.noise(c, st, eps), t.vol_abs, 1e300);
        k.text = st.n >= 2 ? value_text(c.id, st) : fmt::format("{} {}", c.id, fmt_num(st.mean));
        return k;
      },
      "a complete case");
  e.pair("3", "500 kPa contracts more than 200 kPa",
         fmt::format("final ε_v: higher σ_n − lower σ_n > {:g}", t.vol_abs), Factor::stress, any(),
         e.greater_fn(eps, t.vol_abs, false, true), "cases at two normal stresses otherwise alike");
  e.pair("3", "High rate delays contraction",
         fmt::format("ε_v at γ = min({:g}, half the shorter run): LR − HR > {:g}", t.early_gamma, t.vol_abs),
         Factor::rate, any(),
         at_early_gamma(
             e, t, t.vol_abs,
             [](const CaseData& c, double g) { return value_at(c.series, "shear_strain", "vol_strain", g); }),
         "LR and HR cases otherwise alike, with time series");
  e.pair("3", "RF contracts more", fmt::format("final ε_v: RF − SP > {:g}", t.vol_abs), Factor::rf, any(),
         e.greater_fn(eps, t.vol_abs, false, true), "cases with and without RF otherwise alike");
}

void finding4(Evaluator& e, const TrendTolerances& t) {
  const std::string n_rule = fmt::format("residual porosity difference > {:g}", t.porosity_abs);
  const std::string cn_rule = fmt::format("residual CN difference > {:g}", t.cn_abs);
  const std::string stress = "cases at two normal stresses otherwise alike";
  const std::string rf = "cases with and without RF otherwise alike",
                    rate = "LR and HR cases otherwise alike";
  const Quantity n_res = metric_q("residual_porosity"), cn_res = metric_q("residual_cn");
  e.pair("4", "500 kPa has lower porosity than 200 kPa", n_rule, Factor::stress, any(),
         e.greater_fn(n_res, t.porosity_abs, false, false), stress);
  e.pair("4", "500 kPa has higher CN than 200 kPa", cn_rule, Factor::stress, any(),
         e.greater_fn(cn_res, t.cn_abs, false, true), stress);
  e.pair("4", "RF has higher residual porosity", n_rule, Factor::rf, any(),
         e.greater_fn(n_res, t.porosity_abs, false, true), rf);
  e.pair("4", "RF has lower residual CN", cn_rule, Factor::rf, any(),
         e.greater_fn(cn_res, t.cn_abs, false, false), rf);
  e.pair("4", "High rate delays the porosity drop",
         fmt::format("porosity drop from the start to γ = min({:g}, half the shorter run): LR − HR > {:g}",
                     t.early_gamma, t.porosity_abs),
         Factor::rate, any(),
         at_early_gamma(e, t, t.porosity_abs,
                        [](const CaseData& c, double g) {
                          return first(c, "porosity") - value_at(c.series, "shear_strain", "porosity", g);
                        }),
         rate + ", with time series");
  e.pair("4", "HR has slightly higher residual porosity", n_rule, Factor::rate, any(),
         e.greater_fn(n_res, t.porosity_abs, false, true), rate);
  e.pair("4", "HR has lower residual CN", cn_rule, Factor::rate, any(),
         e.greater_fn(cn_res, t.cn_abs, false, false), rate);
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
    case Verdict::within_noise:
      return "within noise";
    case Verdict::not_applicable:
      return "not applicable";
  }
  return "?";
}

std::vector<ConditionStats> condition_stats(const StudyData& s, const std::vector<std::string>& metrics) {
  std::vector<ConditionStats> out;
  for (const Condition& c : conditions_of(s)) {
    ConditionStats cs{c.id, static_cast<int>(c.members.size()), {}, {}};
    for (const auto& m : metrics) {
      const Stat st = stat_of(c, metric_q(m));
      cs.mean.push_back(st.mean);
      cs.sd.push_back(st.sd);
    }
    out.push_back(std::move(cs));
  }
  return out;
}

std::vector<double> pooled_sd(const StudyData& s, const std::vector<std::string>& metrics) {
  std::vector<double> out;
  const auto conds = conditions_of(s);
  for (const auto& m : metrics) out.push_back(pooled_sd_of(conds, metric_q(m)));
  return out;
}

std::vector<TrendResult> evaluate_trends(const StudyData& s, const TrendTolerances& tol,
                                         const NoiseSource& noise) {
  Evaluator e(s, tol, noise);
  finding1(e, s, tol);
  finding2(e, tol);
  finding3(e, tol);
  finding4(e, tol);
  return e.take();
}

}  // namespace study
