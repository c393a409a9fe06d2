#include "dem/ringshear/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "dem/common/csv.hpp"
#include "dem/common/strings.hpp"

namespace dem::ringshear {

double Metrics::get(const std::string& name) const {
  const double* found = nullptr;
  visit_fields([&](const char* k, const double& f, const char*) {
    if (!found && name == k) found = &f;
  });
  if (!found) throw std::out_of_range("no metric " + name);
  return *found;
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
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (s.empty()) return m;  // every metric NaN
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
  m.peak_q_kPa = q_peak;
  m.gamma_at_peak_q = s[iq].shear_strain;
  m.residual_q_kPa = mean_from(s, g_res, [](const Sample& x) { return x.q_kPa; });
  m.peak_tau_kPa = t_peak;
  m.gamma_at_peak_tau = s[it].shear_strain;
  m.residual_tau_kPa = mean_from(s, g_res, [](const Sample& x) { return x.tau_bottom_kPa; });
  m.residual_tau_top_kPa = mean_from(s, g_res, [](const Sample& x) { return x.tau_top_kPa; });
  m.residual_tau_thetaz_kPa = mean_from(s, g_res, [](const Sample& x) { return x.tau_thetaz_kPa; });
  m.residual_sigma_zz_kPa = mean_from(s, g_res, [](const Sample& x) { return x.sigma_zz_kPa; });
  m.peak_tau_over_sigma = r_peak;
  m.residual_tau_over_sigma = mean_from(s, g_res, [](const Sample& x) { return x.tau_over_sigma; });
  m.vol_strain_at_peak_q = s[iq].vol_strain;
  m.final_vol_strain = s.back().vol_strain;
  m.final_porosity = s.back().porosity;
  m.final_porosity_rve = s.back().porosity_rve;
  m.final_cn = s.back().cn;
  m.final_cn_rve = s.back().cn_rve;
  m.final_cn_mech = s.back().cn_mech;
  m.residual_porosity = mean_from(s, g_res, [](const Sample& x) { return x.porosity; });
  m.residual_cn = mean_from(s, g_res, [](const Sample& x) { return x.cn; });
  m.sigma_n_min_kPa = ns ? smin : nan;
  m.sigma_n_max_kPa = ns ? smax : nan;
  m.sigma_n_mean_kPa = ns ? smean / ns : nan;
  m.mean_inertial_number = mean_from(s, 0.0, [](const Sample& x) { return x.inertial_number; });
  m.h0_mm = s.front().height_mm;
  m.final_shear_strain = g_end;
  return m;
}

std::vector<std::string> metric_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    Metrics{}.visit_fields([&](const char* k, const double&, const char*) { n.emplace_back(k); });
    return n;
  }();
  return names;
}

std::string metrics_csv(const Metrics& m) {
  std::string head, row;
  m.visit_fields([&](const char* k, const double& v, const char*) {
    head += (head.empty() ? "" : ",") + std::string(k);
    row += (row.empty() ? "" : ",") + common::number_text(v);
  });
  return head + "\n" + row + "\n";
}

Metrics parse_metrics_csv(const std::string& text, std::vector<std::string>* absent) {
  const auto records = common::parse_csv(text);
  Metrics m;
  m.visit_fields([&](const char* k, double& f, const char*) {
    bool have = false;
    if (records.size() >= 2)
      for (std::size_t c = 0; c < records[0].size() && c < records[1].size(); ++c)
        if (records[0][c] == k) {
          f = common::parse_number(records[1][c]);
          have = true;
          break;
        }
    if (!have && absent) absent->emplace_back(k);
  });
  return m;
}

}  // namespace dem::ringshear
