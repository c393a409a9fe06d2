// Sections 2-5 of the report: the figures.
#include <fmt/format.h>

#include <cmath>
#include <functional>
#include <set>

#include "study/report_sections.hpp"

namespace study::detail {

using common::parse_number;

namespace {

bool at_stress(const CaseData& c, double kPa) {
  return std::abs(c.sigma_kPa - kPa) <= 1e-9 * std::max(1.0, kPa);
}

std::vector<const CaseData*> plotted_cases(const StudyData& s, double kPa) {
  std::vector<const CaseData*> out;
  for (const auto& c : s.cases)
    if (at_stress(c, kPa) && !c.series.empty()) out.push_back(&c);
  return out;
}

// The paper's styles (colour: RF red, without RF blue; dash: LR solid, HR dashed) when they tell the
// cases of a panel apart, else one palette colour per case.
bool paper_styles_unique(const std::vector<const CaseData*>& cs) {
  std::set<std::string> seen;
  for (const auto* c : cs)
    if (!seen.insert(c->rate_label() + (c->rf ? "RF" : "")).second) return false;
  return true;
}

Curve curve(const CaseData& c, const std::string& ycol, double yscale, std::size_t i, bool paper) {
  Curve k;
  k.title = c.id;
  for (const auto& x : c.series) {
    k.x.push_back(100.0 * x.shear_strain);
    k.y.push_back(yscale * x.get(ycol));
  }
  if (paper) {
    k.color = c.rf ? "#d62728" : "#1f77b4";
    k.dash = c.rate_label() == "LR" ? 1 : c.rate_label() == "HR" ? 2 : 4;
  } else {
    k.color = palette(i);
  }
  return k;
}

Panel panel(const std::vector<const CaseData*>& cs, const std::string& ycol, double yscale,
            const std::string& title, const std::string& ylabel, const std::string& key) {
  Panel p{title, "shear strain γ [%]", ylabel, {}, key, "", ""};
  const bool paper = paper_styles_unique(cs);
  for (std::size_t i = 0; i < cs.size(); ++i) p.curves.push_back(curve(*cs[i], ycol, yscale, i, paper));
  return p;
}

std::string per_stress(const Context& c, const std::string& what,
                       const std::function<std::string(double, const std::vector<const CaseData*>&)>& fig) {
  std::string o;
  const auto levels = c.study.stress_levels();
  if (levels.empty()) return "No case with a known normal stress.\n\n";
  for (double kPa : levels) {
    const auto cs = plotted_cases(c.study, kPa);
    o += fmt::format("### σ_n = {}\n\n", stress_label(kPa));
    o += cs.empty() ? fmt::format("No time series at {} ({}).\n\n", stress_label(kPa), what)
                    : fig(kPa, cs) + "\n";
  }
  return o;
}

const char* kStyleNote =
    "Curves are labelled by case id (the paper's nomenclature: LR/HR = 5.28/52.8 deg/s, RF = rolling "
    "resistance μ_r > 0); where those labels tell the cases apart, RF is red, without RF blue, LR solid, HR "
    "dashed.";

}  // namespace

std::string section_fig3(const Context& c) {
  std::string o = "## 2. Deviatoric stress and volumetric strain (Fig. 3 analogue)\n\n";
  o += std::string(
           "q = √(3 J₂) of the contact stress tensor (paper Eq. 4 over ball–ball and ball–wall contacts, "
           "each contact rotated into its local cylindrical frame; standard J₂), averaged over the shear "
           "zone between the flange tips, where every horizontal plane carries the whole load: there the "
           "contact σ_zz equals the platen's σ_n in a quasi-static state (force balance; the table in "
           "section 4 shows it). Shear strain γ = θ R_m / h0; volumetric strain "
           "ε_v = (h0 − h)/h0, **contraction positive**. ") +
       kStyleNote + "\n\n";
  return o + per_stress(c, "q, ε_v", [&](double kPa, const std::vector<const CaseData*>& cs) {
           Figure f{fmt::format("fig3_{:g}kPa.svg", kPa),
                    fmt::format("Fig. 3 analogue, σ_n = {}", stress_label(kPa)),
                    {panel(cs, "q_kPa", 1.0, "(a) deviatoric stress", "q [kPa]", "bottom right"),
                     panel(cs, "vol_strain", 100.0, "(b) volumetric strain (contraction positive)", "ε_v [%]",
                           "top left")}};
           return c.plotter.render(f,
                                   fmt::format("Fig. 3 analogue at σ_n = {}: q–γ (left) and ε_v–γ (right, "
                                               "contraction positive)",
                                               stress_label(kPa)),
                                   c.warnings);
         });
}

std::string section_fig4(const Context& c) {
  std::string o = "## 3. Coordination number and porosity (Fig. 4 analogue)\n\n";
  o += std::string(
           "CN = 2 N_c / N_p over all balls (column `cn`) and the porosity of the whole specimen between "
           "the platens, flange volume excluded (column `porosity`). The paper averages measurement "
           "spheres (RVEs); the RVE values (`cn_rve`, `porosity_rve`) are in each timeseries.csv and "
           "their final values in the metrics table; the global values are plotted because they "
           "average every ball. ") +
       kStyleNote + "\n\n";
  return o + per_stress(c, "CN, porosity", [&](double kPa, const std::vector<const CaseData*>& cs) {
           Figure f{fmt::format("fig4_{:g}kPa.svg", kPa),
                    fmt::format("Fig. 4 analogue, σ_n = {}", stress_label(kPa)),
                    {panel(cs, "cn", 1.0, "(a) coordination number", "CN [-]", "top right"),
                     panel(cs, "porosity", 1.0, "(b) porosity (global)", "porosity [-]", "top right")}};
           return c.plotter.render(
               f,
               fmt::format("Fig. 4 analogue at σ_n = {}: CN–γ (left) and porosity–γ (right)",
                           stress_label(kPa)),
               c.warnings);
         });
}

std::string section_tau(const Context& c) {
  std::string o = "## 4. Torque-based shear stress\n\n";
  o += "Wall-based shear stress as a laboratory ring shear reports it, τ = 3T / (2π (R₂³ − R₁³)), from the "
       "torque T on the rotating bottom platen (solid) and on the fixed top platen (dashed), beside the "
       "contact-stress q. The two measures should agree in trend.\n\n";
  o += per_stress(c, "τ", [&](double kPa, const std::vector<const CaseData*>& cs) {
    Panel q = panel(cs, "q_kPa", 1.0, "(a) deviatoric stress q", "q [kPa]", "bottom right");
    Panel t{"(b) torque-based τ (bottom solid, top dashed)",
            "shear strain γ [%]",
            "τ [kPa]",
            {},
            "bottom right",
            "",
            ""};
    for (std::size_t i = 0; i < cs.size(); ++i) {
      q.curves[i].color = palette(i);
      q.curves[i].dash = 1;
      Curve bottom = curve(*cs[i], "tau_bottom_kPa", 1.0, i, false),
            top = curve(*cs[i], "tau_top_kPa", 1.0, i, false);
      bottom.title += " bottom";
      top.title += " top";
      top.dash = 2;
      t.curves.push_back(bottom);
      t.curves.push_back(top);
    }
    Figure f{fmt::format("fig_tau_{:g}kPa.svg", kPa),
             fmt::format("q and torque-based τ, σ_n = {}", stress_label(kPa)),
             {q, t}};
    return c.plotter.render(
        f, fmt::format("q–γ (left) and torque-based τ–γ (right) at σ_n = {}", stress_label(kPa)), c.warnings);
  });
  o += "Residual values (mean over the residual window):\n\n";
  o += md_header({"case", "residual q [kPa]", "residual τ bottom [kPa]", "residual τ top [kPa]",
                  "residual τ_θz contact [kPa]", "τ bottom / top", "residual σ_zz contact / σ_n"});
  for (const auto& k : c.study.cases) {
    const double b = k.metric("residual_tau_kPa"), t = k.metric("residual_tau_top_kPa");
    o += md_row({k.id, fmt_num(k.metric("residual_q_kPa")), fmt_num(b), fmt_num(t),
                 fmt_num(k.metric("residual_tau_thetaz_kPa")), fmt_num(b / t, 3),
                 fmt_num(k.metric("residual_sigma_zz_kPa") / k.metric("sigma_n_mean_kPa"), 3)});
  }
  return o + "\n";
}

namespace {
// z/h at which v/v_wall first falls below 0.5 going up from the rotating bottom platen.
double half_speed_height(const std::vector<double>& z, const std::vector<double>& v) {
  for (std::size_t k = 1; k < z.size(); ++k)
    if (v[k - 1] >= 0.5 && v[k] < 0.5)
      return z[k - 1] + (v[k - 1] - 0.5) / (v[k - 1] - v[k]) * (z[k] - z[k - 1]);
  return kUnknown;
}

struct ProfileSet {
  std::vector<double> gammas;
  std::vector<Curve> curves;  // x = v/v_wall, y = z/h
};

ProfileSet profiles_of(const CaseData& c) {
  ProfileSet p;
  for (const auto& profile : c.profile)
    for (const auto& r : profile.rows) {
      if (r.count == 0) continue;  // empty slice: no velocity
      const double g = profile.shear_strain;
      if (p.gammas.empty() || std::abs(p.gammas.back() - g) > 1e-12) {
        p.gammas.push_back(g);
        Curve k;
        k.title = fmt::format("γ = {:.3g} %", 100.0 * g);
        k.color = palette(p.curves.size());
        p.curves.push_back(k);
      }
      p.curves.back().x.push_back(r.v_over_wall);
      p.curves.back().y.push_back(r.z_over_h);
    }
  return p;
}
}  // namespace

std::string section_profiles(const Context& c) {
  std::string o = "## 5. Velocity profiles\n\n";
  o += "Mean tangential velocity v_θ of the balls in slices across the height, divided by the bottom platen "
       "speed ω r at each ball's radius, against the height z/h above the bottom platen (0: rotating bottom, "
       "1: fixed top), at the recorded shear strains. The paper argues that at the high rate the velocity "
       "concentrates near the rotating flanges. The table gives the height at which v_θ/v_wall falls below "
       "0.5 (centre of the shear zone).\n\n";
  std::string table = md_header({"case", "γ [%]", "z/h at v_θ/v_wall = 0.5"});
  bool any = false;
  for (const auto& k : c.study.cases) {
    if (k.profile.empty()) continue;
    any = true;
    const ProfileSet p = profiles_of(k);
    o += fmt::format("### {}\n\n", k.id);
    Figure f{"fig5_profile_" + file_safe(k.id) + ".svg",
             "Velocity profile, " + k.id,
             {Panel{k.id, "v_θ / v_wall [-]", "z / h [-] (0: rotating bottom platen)", p.curves, "top right",
                    "", "[0:1]"}}};
    o += c.plotter.render(f, "Velocity profiles of " + k.id + " (v_θ/v_wall against z/h)", c.warnings) + "\n";
    for (std::size_t i = 0; i < p.gammas.size(); ++i)
      table += md_row({k.id, fmt::format("{:.3g}", 100.0 * p.gammas[i]),
                       fmt_num(half_speed_height(p.curves[i].y, p.curves[i].x), 3)});
  }
  if (!any) return o + "No case has a profile.csv.\n\n";
  return o + table + "\n";
}

}  // namespace study::detail
