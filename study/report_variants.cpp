// The controlled experiments of a study with [[sweep.variant]]s (study/sweep.hpp): every condition again
// with one factor changed. Each variant is judged against the base cases of the same conditions: what it
// does to the metrics that carry the paper's findings (beyond the seed-to-seed noise or not), and which
// trend verdicts it changes (the trends of section 8 evaluated on that variant's cases alone).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "dem/ringshear/case_record.hpp"
#include "study/report_sections.hpp"
#include "study/sweep.hpp"

namespace study::detail {

namespace {

constexpr const char* kBaseVariant = "base";
constexpr const char* kPrepPorosity = "prep_porosity_settled";

std::string variant_of(const CaseData& c) {
  for (const auto& [k, v] : c.axes)
    if (k == kVariantAxis) return v;
  return "";
}

// The case id of the base case of the same condition: "HR-200-RF.slip-s2" -> "HR-200-RF-s2".
std::string base_id(const CaseData& c) {
  const std::string v = variant_of(c);
  if (v.empty() || v == kBaseVariant) return c.id;
  std::string id = c.id;
  const auto p = id.find("." + v);
  if (p != std::string::npos) id.erase(p, v.size() + 1);
  return id;
}

// The variant ids in order of first appearance, "base" first.
std::vector<std::string> variants_of(const StudyData& s) {
  std::vector<std::string> out{kBaseVariant};
  for (const auto& c : s.cases) {
    const std::string v = variant_of(c);
    if (!v.empty() && std::find(out.begin(), out.end(), v) == out.end()) out.push_back(v);
  }
  return out;
}

// The preparation's porosity is a property of the specimen (status.csv), not a shear metric: it joins the
// metrics here so that the noise statistics treat it alike.
void add_prep_porosity(StudyData& s) {
  for (auto& c : s.cases)
    if (std::isfinite(c.status_rec.prep_porosity_settled))
      c.metrics[kPrepPorosity] = c.status_rec.prep_porosity_settled;
}

// "section.key" -> value as config.toml writes it, of a case's configuration (empty without one).
std::map<std::string, std::string> config_values(const CaseData& c) {
  std::map<std::string, std::string> out;
  if (c.config)
    for (auto& [k, v] : dem::ringshear::config_entries(*c.config)) out.emplace(std::move(k), std::move(v));
  return out;
}

// What a variant changes: the keys whose value differs between its cases' configurations and their base
// cases' in any pair (a pair without both configurations is not compared).
std::string changed_keys(const StudyData& s, const std::string& v,
                         const std::map<std::string, const CaseData*>& base) {
  std::map<std::string, std::set<std::string>> diff;
  for (const auto& c : s.cases) {
    if (variant_of(c) != v) continue;
    const auto b = base.find(base_id(c));
    if (b == base.end() || !c.config || !b->second->config) continue;
    auto cv = config_values(c);
    auto bv = config_values(*b->second);
    // the keys that cannot change a result (they name the outputs, or pace the log)
    for (const char* k : {"case.name", "output.progress_seconds"}) {
      cv.erase(k);
      bv.erase(k);
    }
    for (const auto& [k, x] : cv) {
      const auto it = bv.find(k);
      if (it == bv.end() || it->second != x)
        diff[k].insert(x + (it == bv.end() ? " (unset in base)" : " (base " + it->second + ")"));
    }
    for (const auto& [k, x] : bv)
      if (!cv.count(k)) diff[k].insert("unset (base " + x + ")");
  }
  std::string o;
  for (const auto& [k, xs] : diff) {
    std::string vals;
    for (const auto& x : xs) vals += (vals.empty() ? "" : " / ") + x;
    o += (o.empty() ? "" : "; ") + fmt::format("`{}` = {}", k, vals);
  }
  return o.empty() ? "(no config.toml difference found)" : o;
}

// The cases of variant v, with the base cases of the conditions that v does not cover (a variant with
// `where` changes some conditions only), renamed to their base ids and all marked as variant v, so that
// the trends pair them as they pair the base cases.
StudyData subset(const StudyData& s, const std::string& v) {
  StudyData out = s;
  out.cases.clear();
  std::set<std::string> covered;
  for (const auto& c : s.cases)
    if (variant_of(c) == v) covered.insert(base_id(c));
  for (const auto& c : s.cases) {
    const std::string cv = variant_of(c);
    const bool take = cv == v || (cv == kBaseVariant && !covered.count(c.id));
    if (!take) continue;
    CaseData k = c;
    k.id = base_id(c);
    for (auto& [key, value] : k.axes)
      if (key == kVariantAxis) value = v;
    out.cases.push_back(std::move(k));
  }
  return out;
}

struct Shown {
  const char* metric;
  const char* label;
  int digits;
};
const Shown kShown[] = {
    {kPrepPorosity, "porosity after preparation", 4},
    {"peak_q_kPa", "peak q [kPa]", 4},
    {"gamma_at_peak_q", "γ at peak q", 3},
    {"gamma_at_peak_tau", "γ at peak τ", 3},
    {"residual_q_kPa", "residual q [kPa]", 4},
    {"final_vol_strain", "final ε_v", 3},
};

std::string short_verdict(Verdict v) {
  return v == Verdict::not_applicable ? "n/a" : to_string(v);
}

}  // namespace

bool has_variant_axis(const StudyData& s) {
  return std::find(s.axes.begin(), s.axes.end(), kVariantAxis) != s.axes.end();
}

StudyData base_cases(const StudyData& s) {
  if (!has_variant_axis(s)) return s;
  StudyData out = s;
  out.cases.clear();
  for (const auto& c : s.cases)
    if (variant_of(c) == kBaseVariant) out.cases.push_back(c);
  return out;
}

std::string section_variants(const Context& ctx, const NoiseSource& noise, const std::string& heading) {
  StudyData s = ctx.study;
  add_prep_porosity(s);
  const auto variants = variants_of(s);
  std::map<std::string, const CaseData*> base;  // base case id -> case
  std::vector<const CaseData*> base_order;
  for (const auto& c : s.cases)
    if (variant_of(c) == kBaseVariant && c.complete()) {
      base[c.id] = &c;
      base_order.push_back(&c);
    }

  // seed-to-seed sd of each shown metric per condition id: from the noise source, else this study's
  // own replicates (pooled when a condition has one seed)
  std::vector<std::string> metrics;
  for (const Shown& m : kShown) metrics.emplace_back(m.metric);
  StudyData noise_study;
  const StudyData* ns = nullptr;
  if (noise.study) {
    noise_study = *noise.study;
    add_prep_porosity(noise_study);
    ns = &noise_study;
  } else {
    ns = &s;
  }
  std::map<std::string, std::vector<double>> sd_of;
  for (const auto& cs : condition_stats(*ns, metrics)) sd_of[cs.id] = cs.sd;
  const auto pooled = pooled_sd(*ns, metrics);
  auto sd_for = [&](const std::string& condition, std::size_t m) {
    const auto it = sd_of.find(condition);
    if (it != sd_of.end() && std::isfinite(it->second[m])) return it->second[m];
    return pooled[m];
  };
  auto condition = [](const std::string& id) {  // without "-s<seed>"
    const auto p = id.rfind("-s");
    if (p == std::string::npos || p + 2 >= id.size()) return id;
    for (std::size_t k = p + 2; k < id.size(); ++k)
      if (!std::isdigit(static_cast<unsigned char>(id[k]))) return id;
    return id.substr(0, p);
  };

  std::string o = heading + "\n\n";
  o += fmt::format(
      "The study has {} variants besides the base cases: each is every condition it applies to again, "
      "with one factor changed (the keys below, read from the cases' `config.toml` against their base "
      "cases'). A variant case and its base case have one seed each, the same seed, but a different "
      "packing wherever the factor acts in the preparation, so their difference carries the seed-to-seed "
      "noise of both: **a difference counts only beyond 2 √2 s**, with s the seed-to-seed standard "
      "deviation of that metric for that condition ({}). Values beyond it are marked **bold**.\n\n",
      variants.size() - 1,
      noise.study ? "the sample sd over the seeds of the condition of the same id in " + noise.label +
                        ", else that study's pooled sd"
                  : "this study's own replicates; without them the noise is unknown and nothing is bold");

  o += md_header({"variant", "what it changes", "conditions"});
  for (std::size_t k = 1; k < variants.size(); ++k) {
    std::string conds;
    for (const auto& c : s.cases)
      if (variant_of(c) == variants[k]) conds += (conds.empty() ? "" : ", ") + base_id(c);
    o += md_row({"`" + variants[k] + "`", changed_keys(s, variants[k], base), conds});
  }
  o += "\n";

  // the metrics per condition and variant
  std::map<std::pair<std::string, std::string>, const CaseData*> cell;  // (base id, variant) -> case
  for (const auto& c : s.cases)
    if (c.complete()) cell[{base_id(c), variant_of(c)}] = &c;
  for (std::size_t m = 0; m < std::size(kShown); ++m) {
    o += fmt::format(
        "**{}** (`{}`); in brackets the difference from the base case, 2 √2 s below the "
        "condition's name:\n\n",
        kShown[m].label, kShown[m].metric);
    std::vector<std::string> head{"variant"};
    for (const CaseData* b : base_order) {
      const double sd = sd_for(condition(b->id), m);
      head.push_back(b->id + (std::isfinite(sd) ? " (±" + fmt_num(2.0 * std::sqrt(2.0) * sd, 2) + ")" : ""));
    }
    o += md_header(head);
    for (const auto& v : variants) {
      std::vector<std::string> row{v == kBaseVariant ? "base" : "`" + v + "`"};
      for (const CaseData* b : base_order) {
        const auto it = cell.find({b->id, v});
        if (it == cell.end()) {
          row.push_back(v == kBaseVariant ? "—" : "(base)");
          continue;
        }
        const double x = it->second->metric(kShown[m].metric);
        std::string t = fmt_num(x, kShown[m].digits);
        if (v != kBaseVariant) {
          const double d = x - b->metric(kShown[m].metric);
          const double sd = sd_for(condition(b->id), m);
          const bool beyond =
              std::isfinite(d) && std::isfinite(sd) && std::abs(d) > 2.0 * std::sqrt(2.0) * sd;
          t += fmt::format(" ({}{})", d >= 0 ? "+" : "", fmt_num(d, 2));
          if (beyond) t = "**" + t + "**";
        }
        row.push_back(t);
      }
      o += md_row(row);
    }
    o += "\n";
  }

  // the trend verdicts per variant
  std::vector<std::vector<TrendResult>> results;
  for (const auto& v : variants) results.push_back(evaluate_trends(subset(s, v), {}, noise));
  o += "**The paper's findings per variant** (the trends of section 8 on each variant's cases; a variant "
       "that applies to some conditions only takes the base cases for the others):\n\n";
  std::vector<std::string> head{"finding", "statement"};
  for (const auto& v : variants) head.push_back(v == kBaseVariant ? "base" : "`" + v + "`");
  o += md_header(head);
  std::vector<std::size_t> shown_rows;
  for (std::size_t r = 0; r < results[0].size(); ++r) {
    bool any = false;
    for (const auto& res : results)
      any = any || (r < res.size() && res[r].verdict != Verdict::not_applicable);
    if (!any) continue;
    shown_rows.push_back(r);
    std::vector<std::string> row{results[0][r].finding, results[0][r].statement};
    for (std::size_t k = 0; k < variants.size(); ++k) {
      const std::string t = r < results[k].size() ? short_verdict(results[k][r].verdict) : "—";
      row.push_back(k > 0 && r < results[k].size() && results[k][r].verdict != results[0][r].verdict
                        ? "**" + t + "**"
                        : t);
    }
    o += md_row(row);
  }
  o += "\n";

  // what the table says, statement by statement (generated from the verdicts above)
  o += "**What the experiments show** (generated from the table: a change of verdict is in bold above):\n\n";
  for (std::size_t r : shown_rows) {
    const TrendResult& b = results[0][r];
    std::vector<std::string> to_agree, away, other, lacking;
    for (std::size_t k = 1; k < variants.size(); ++k) {
      if (r >= results[k].size() || results[k][r].verdict == b.verdict) continue;
      const Verdict v = results[k][r].verdict;
      if (v == Verdict::not_applicable) {  // the variant lacks the cases (not run, or failed)
        lacking.push_back("`" + variants[k] + "`");
        continue;
      }
      const std::string name = "`" + variants[k] + "` (" + short_verdict(v) + ")";
      if (v == Verdict::agrees)
        to_agree.push_back(name);
      else if (b.verdict == Verdict::agrees)
        away.push_back(name);
      else
        other.push_back(name);
    }
    auto list = [](const std::vector<std::string>& xs) {
      std::string t;
      for (const auto& x : xs) t += (t.empty() ? "" : ", ") + x;
      return t;
    };
    std::string line = fmt::format("- {} *{}*: base {}. ", b.finding, b.statement, short_verdict(b.verdict));
    if (b.verdict == Verdict::agrees) {
      line += away.empty() ? "Reproduced under every tested factor."
                           : "Reproduced, but not with " + list(away) + ".";
    } else if (!to_agree.empty()) {
      line += "Reproduced only with " + list(to_agree) + ".";
    } else {
      line += b.verdict == Verdict::disagrees ? "Not reproduced by any tested factor"
                                              : "Not reproduced beyond noise by any tested factor";
      line += other.empty() ? "." : "; the verdict moves with " + list(other) + ".";
    }
    if (!lacking.empty()) line += " Not judged for " + list(lacking) + " (its cases are missing).";
    o += line + "\n";
  }
  o += "\nThe evidence behind each variant's verdicts (the values compared), for the findings the base "
       "does not reproduce:\n\n";
  for (std::size_t r : shown_rows) {
    if (results[0][r].verdict == Verdict::agrees) continue;
    o += fmt::format("- *{}*\n", results[0][r].statement);
    for (std::size_t k = 0; k < variants.size(); ++k)
      if (r < results[k].size())
        o += fmt::format("  - {}: {} — {}\n", variants[k], short_verdict(results[k][r].verdict),
                         md_cell(results[k][r].evidence));
  }
  o += "\n";

  // q and eps_v against gamma per condition, every variant
  for (const CaseData* b : base_order) {
    Figure f{"variants_" + file_safe(b->id) + ".svg", b->id + ": base and variants", {}};
    Panel pq{"q", "shear strain γ [%]", "q [kPa]", {}, "bottom right", "", ""};
    Panel pv{"ε_v", "shear strain γ [%]", "ε_v (contraction +)", {}, "bottom left", "", ""};
    for (std::size_t k = 0; k < variants.size(); ++k) {
      const auto it = cell.find({b->id, variants[k]});
      if (it == cell.end() || it->second->series.empty()) continue;
      Curve cq{variants[k], {}, {}, palette(k), k == 0 ? 1 : 1 + static_cast<int>(k % 4), k == 0 ? 3.0 : 1.5};
      for (const auto& x : it->second->series) cq.x.push_back(100.0 * x.shear_strain);
      Curve cv = cq;
      for (const auto& x : it->second->series) {
        cq.y.push_back(x.q_kPa);
        cv.y.push_back(x.vol_strain);
      }
      pq.curves.push_back(std::move(cq));
      pv.curves.push_back(std::move(cv));
    }
    f.panels = {pq, pv};
    o += ctx.plotter.render(f, b->id + ": q and ε_v against γ, the base case (thick) and each variant.",
                            ctx.warnings) +
         "\n";
  }
  return o;
}

}  // namespace study::detail
