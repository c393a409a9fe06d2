// The sector section of the report (only for a study with a cell.sector_deg axis): every sector case
// against the full ring (sector_deg = 360) that matches it in every other axis, on the replicates'
// means: each metric's difference against the noise of that difference (2 x sqrt(s_f²/n_f + s_s²/n_s)),
// and the cost of a case.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>

#include "study/report_sections.hpp"

namespace study::detail {

using common::parse_number;

namespace {
constexpr const char* kSectorKey = "cell.sector_deg";

struct Group {
  std::map<std::string, std::string> key;                    // every axis but the sector and the seed
  std::map<double, std::vector<const CaseData*>> by_sector;  // complete cases per sector angle
};

double sector_of(const CaseData& c) {
  for (const auto& [k, v] : c.axes)
    if (k == kSectorKey) return parse_number(v);
  return 360.0;
}

struct Stat {
  double mean = kUnknown, sd = kUnknown;
  int n = 0;
};
Stat stat(const std::vector<const CaseData*>& cs, const std::function<double(const CaseData&)>& f) {
  std::vector<double> v;
  for (const CaseData* c : cs)
    if (const double x = f(*c); std::isfinite(x)) v.push_back(x);
  Stat s;
  s.n = static_cast<int>(v.size());
  if (v.empty()) return s;
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / s.n;
  if (s.n >= 2) {
    double ss = 0;
    for (double x : v) ss += (x - s.mean) * (x - s.mean);
    s.sd = std::sqrt(ss / (s.n - 1));
  }
  return s;
}
std::string text(const Stat& s) {
  return s.n >= 2 ? fmt_num(s.mean) + " ± " + fmt_num(s.sd, 2) : fmt_num(s.mean);
}
double case_wall_s(const CaseData& c) {
  return c.status_rec.prep_wall_s + c.status_rec.shear_wall_s;
}
}  // namespace

bool has_sector_axis(const StudyData& s) {
  return std::find(s.axes.begin(), s.axes.end(), kSectorKey) != s.axes.end();
}

std::string section_sector(const StudyData& s) {
  std::vector<Group> groups;
  for (const auto& c : s.cases) {
    if (!c.complete()) continue;
    std::map<std::string, std::string> key;
    for (const auto& [k, v] : c.axes)
      if (k != kSectorKey && k != "case.seed") key[k] = v;
    auto it = std::find_if(groups.begin(), groups.end(), [&](const Group& g) { return g.key == key; });
    if (it == groups.end()) {
      groups.push_back({key, {}});
      it = groups.end() - 1;
    }
    it->by_sector[sector_of(c)].push_back(&c);
  }
  std::string o = "## 10. Sector against the full ring\n\n";
  o +=
      "Each sector case (`cell.sector_deg` < 360, angular-periodic faces) against the full ring that matches "
      "it "
      "in every other axis, on the means over the seeds (± the seed-to-seed standard deviation). A sector "
      "metric is **within the band** when its difference from the full ring's mean is at most 2 × "
      "√(s_full²/n_full + s_sector²/n_sector); with fewer than two seeds on either side the band is unknown. "
      "Every measurement is already scaled to the full ring (σ_n over the sector's area, τ from the torque "
      "× 360/sector).\n\n";
  const std::vector<std::pair<const char*, const char*>> metrics{{"peak_q_kPa", "peak q [kPa]"},
                                                                 {"residual_q_kPa", "residual q [kPa]"},
                                                                 {"peak_tau_kPa", "peak τ [kPa]"},
                                                                 {"residual_tau_kPa", "residual τ [kPa]"},
                                                                 {"gamma_at_peak_q", "γ at peak q"},
                                                                 {"final_vol_strain", "final ε_v"},
                                                                 {"final_porosity", "final porosity"},
                                                                 {"final_cn", "final CN"},
                                                                 {"residual_porosity", "residual porosity"},
                                                                 {"residual_cn", "residual CN"}};
  bool any = false;
  for (const Group& g : groups) {
    const auto full = g.by_sector.find(360.0);
    if (full == g.by_sector.end() || g.by_sector.size() < 2) continue;
    any = true;
    std::string title;
    for (const auto& [k, v] : g.key) title += (title.empty() ? "" : ", ") + k + " = " + v;
    o += "### " + (title.empty() ? std::string("all cases") : title) + "\n\n";
    std::vector<std::string> head{"metric", fmt::format("full ring (n = {})", full->second.size())};
    for (const auto& [deg, cs] : g.by_sector)
      if (deg != 360.0) head.push_back(fmt::format("{:g}° sector (n = {})", deg, cs.size()));
    o += md_header(head);
    int in = 0, out = 0, unknown = 0;
    for (const auto& [m, label] : metrics) {
      const auto f = [m = std::string(m)](const CaseData& c) { return c.metric(m); };
      const Stat sf = stat(full->second, f);
      std::vector<std::string> row{label, text(sf)};
      for (const auto& [deg, cs] : g.by_sector) {
        if (deg == 360.0) continue;
        const Stat ss = stat(cs, f);
        const double d = ss.mean - sf.mean;
        const double band = 2.0 * std::sqrt(sf.sd * sf.sd / sf.n + ss.sd * ss.sd / ss.n);
        std::string verdict;
        if (!std::isfinite(d)) {
          verdict = "missing";
        } else if (!std::isfinite(band)) {
          verdict = "band unknown";
          ++unknown;
        } else if (std::abs(d) <= band) {
          verdict = "within band";
          ++in;
        } else {
          verdict = "**outside band**";
          ++out;
        }
        const std::string rel = std::isfinite(d) && sf.mean != 0.0
                                    ? fmt::format(" ({:+.1f} %)", 100.0 * d / std::abs(sf.mean))
                                    : "";
        row.push_back(fmt::format("{}{}; Δ {} vs band {}: {}", text(ss), rel, fmt_num(d, 3), fmt_num(band, 2),
                                  verdict));
      }
      o += md_row(row);
    }
    // cost: wall-clock per case (preparation + shear) and per particle
    std::string cost = "\nCost per case (preparation + shear wall-clock, mean over the seeds): full ring " +
                       fmt_num(stat(full->second, case_wall_s).mean, 3) + " s";
    for (const auto& [deg, cs] : g.by_sector)
      if (deg != 360.0) {
        const double ratio = stat(full->second, case_wall_s).mean / stat(cs, case_wall_s).mean;
        cost += fmt::format("; {:g}° sector {} s ({}× cheaper)", deg, fmt_num(stat(cs, case_wall_s).mean, 3),
                            fmt_num(ratio, 3));
      }
    o += cost + ".\n\n";
    o += fmt::format(
        "Verdict: {} metric comparisons within the band, {} outside, {} with an unknown band.\n\n", in, out,
        unknown);
  }
  if (!any) o += "No sector case has a full-ring case that matches it in every other axis.\n\n";
  return o;
}

}  // namespace study::detail
