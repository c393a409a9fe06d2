#include "dem/ringshear/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace dem::ringshear {

double Metrics::get(const std::string& name) const {
  for (const auto& [k, v] : values)
    if (k == name) return v;
  throw std::out_of_range("no metric " + name);
}

namespace {
template <class F>
std::pair<double, std::size_t> peak_of(const std::vector<Sample>& s, F f) {
  double best = -std::numeric_limits<double>::infinity();
  std::size_t at = 0;
  for (std::size_t k = 0; k < s.size(); ++k)
    if (f(s[k]) > best) {
      best = f(s[k]);
      at = k;
    }
  return {best, at};
}
template <class F>
double mean_from(const std::vector<Sample>& s, double gamma_from, F f) {
  double sum = 0.0;
  int n = 0;
  for (const Sample& x : s)
    if (x.shear_strain >= gamma_from) {
      sum += f(x);
      ++n;
    }
  return n ? sum / n : std::numeric_limits<double>::quiet_NaN();
}
}  // namespace

Metrics compute_metrics(const std::vector<Sample>& s, double window) {
  Metrics m;
  auto add = [&](const std::string& k, double v) { m.values.emplace_back(k, v); };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (s.empty()) {
    for (const auto& k : metric_names()) add(k, nan);
    return m;
  }
  const double g_end = s.back().shear_strain;
  const double g_res = g_end - window;
  const auto [q_peak, iq] = peak_of(s, [](const Sample& x) { return x.q_kPa; });
  const auto [t_peak, it] = peak_of(s, [](const Sample& x) { return x.tau_bottom_kPa; });
  const auto [r_peak, ir] = peak_of(s, [](const Sample& x) { return x.tau_over_sigma; });
  (void)ir;
  double smin = std::numeric_limits<double>::infinity(), smax = -smin, smean = 0.0;
  int ns = 0;
  for (const Sample& x : s)
    if (x.shear_strain >= 0.01) {
      smin = std::min(smin, x.sigma_n_kPa);
      smax = std::max(smax, x.sigma_n_kPa);
      smean += x.sigma_n_kPa;
      ++ns;
    }
  add("peak_q_kPa", q_peak);
  add("gamma_at_peak_q", s[iq].shear_strain);
  add("residual_q_kPa", mean_from(s, g_res, [](const Sample& x) { return x.q_kPa; }));
  add("peak_tau_kPa", t_peak);
  add("gamma_at_peak_tau", s[it].shear_strain);
  add("residual_tau_kPa", mean_from(s, g_res, [](const Sample& x) { return x.tau_bottom_kPa; }));
  add("residual_tau_top_kPa", mean_from(s, g_res, [](const Sample& x) { return x.tau_top_kPa; }));
  add("residual_tau_thetaz_kPa", mean_from(s, g_res, [](const Sample& x) { return x.tau_thetaz_kPa; }));
  add("residual_sigma_zz_kPa", mean_from(s, g_res, [](const Sample& x) { return x.sigma_zz_kPa; }));
  add("peak_tau_over_sigma", r_peak);
  add("residual_tau_over_sigma", mean_from(s, g_res, [](const Sample& x) { return x.tau_over_sigma; }));
  add("vol_strain_at_peak_q", s[iq].vol_strain);
  add("final_vol_strain", s.back().vol_strain);
  add("final_porosity", s.back().porosity);
  add("final_porosity_rve", s.back().porosity_rve);
  add("final_cn", s.back().cn);
  add("final_cn_rve", s.back().cn_rve);
  add("final_cn_mech", s.back().cn_mech);
  add("residual_porosity", mean_from(s, g_res, [](const Sample& x) { return x.porosity; }));
  add("residual_cn", mean_from(s, g_res, [](const Sample& x) { return x.cn; }));
  add("sigma_n_min_kPa", ns ? smin : nan);
  add("sigma_n_max_kPa", ns ? smax : nan);
  add("sigma_n_mean_kPa", ns ? smean / ns : nan);
  add("mean_inertial_number", mean_from(s, 0.0, [](const Sample& x) { return x.inertial_number; }));
  add("h0_mm", s.front().height_mm);
  add("final_shear_strain", g_end);
  return m;
}

std::vector<std::string> metric_names() {
  static const std::vector<std::string> names = [] {
    Sample a{};
    a.shear_strain = 0.0;
    std::vector<std::string> n;
    for (const auto& [k, v] : compute_metrics({a}, 0.1).values) n.push_back(k);
    return n;
  }();
  return names;
}

}  // namespace dem::ringshear
