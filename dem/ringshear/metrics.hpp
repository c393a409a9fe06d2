// Metrics of one run, computed from its time series (DESIGN.md "Metrics of one run"):
// peak q and gamma at peak, residual q = mean over gamma >= gamma_end - residual_window, the same for
// tau (bottom torque) and tau/sigma_n, eps_v at peak and at the end, final porosity and CN, the sigma_n
// band after the first 1 % of gamma, the mean inertial number. One visit_fields schema (name, field,
// unit) drives metrics.csv, its reader, metric_names() and get(name).
#pragma once

#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "dem/common/visit.hpp"
#include "dem/ringshear/measure.hpp"

namespace dem::ringshear {

struct Metrics {
  static constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
  double peak_q_kPa = kUnset, gamma_at_peak_q = kUnset, residual_q_kPa = kUnset;
  double peak_tau_kPa = kUnset, gamma_at_peak_tau = kUnset, residual_tau_kPa = kUnset,
         residual_tau_top_kPa = kUnset, residual_tau_thetaz_kPa = kUnset, residual_sigma_zz_kPa = kUnset;
  double peak_tau_over_sigma = kUnset, residual_tau_over_sigma = kUnset;
  double vol_strain_at_peak_q = kUnset, final_vol_strain = kUnset;
  double final_porosity = kUnset, final_porosity_rve = kUnset, final_cn = kUnset, final_cn_rve = kUnset,
         final_cn_mech = kUnset, residual_porosity = kUnset, residual_cn = kUnset;
  double sigma_n_min_kPa = kUnset, sigma_n_max_kPa = kUnset, sigma_n_mean_kPa = kUnset;
  double mean_inertial_number = kUnset, h0_mm = kUnset, final_shear_strain = kUnset;

  // Every metric once, in file order: v(name, field, unit) with field a double& ("-": dimensionless).
  template <class V>
  void visit_fields(V&& v) {
    v("peak_q_kPa", peak_q_kPa, "kPa");
    v("gamma_at_peak_q", gamma_at_peak_q, "-");
    v("residual_q_kPa", residual_q_kPa, "kPa");
    v("peak_tau_kPa", peak_tau_kPa, "kPa");
    v("gamma_at_peak_tau", gamma_at_peak_tau, "-");
    v("residual_tau_kPa", residual_tau_kPa, "kPa");
    v("residual_tau_top_kPa", residual_tau_top_kPa, "kPa");
    v("residual_tau_thetaz_kPa", residual_tau_thetaz_kPa, "kPa");
    v("residual_sigma_zz_kPa", residual_sigma_zz_kPa, "kPa");
    v("peak_tau_over_sigma", peak_tau_over_sigma, "-");
    v("residual_tau_over_sigma", residual_tau_over_sigma, "-");
    v("vol_strain_at_peak_q", vol_strain_at_peak_q, "-");
    v("final_vol_strain", final_vol_strain, "-");
    v("final_porosity", final_porosity, "-");
    v("final_porosity_rve", final_porosity_rve, "-");
    v("final_cn", final_cn, "-");
    v("final_cn_rve", final_cn_rve, "-");
    v("final_cn_mech", final_cn_mech, "-");
    v("residual_porosity", residual_porosity, "-");
    v("residual_cn", residual_cn, "-");
    v("sigma_n_min_kPa", sigma_n_min_kPa, "kPa");
    v("sigma_n_max_kPa", sigma_n_max_kPa, "kPa");
    v("sigma_n_mean_kPa", sigma_n_mean_kPa, "kPa");
    v("mean_inertial_number", mean_inertial_number, "-");
    v("h0_mm", h0_mm, "mm");
    v("final_shear_strain", final_shear_strain, "-");
  }
  template <class V>
  void visit_fields(V&& v) const {
    common::visit_fields_const(*this, v);
  }

  double get(const std::string& name) const;  // throws std::out_of_range for an unknown name
};

Metrics compute_metrics(const std::vector<Sample>& series, double residual_window);

// Names of the metric columns, in order (without computing anything).
std::vector<std::string> metric_names();

// metrics.csv: a header of the names and one row of values (%.10g, "nan" where a metric is undefined).
std::string metrics_csv(const Metrics& m);
// The reverse: columns by name, unknown ones ignored. A metric the text lacks (no such column, or no row)
// stays kUnset and, if `absent` is given, is listed there; an empty or unparsable cell reads as NaN.
Metrics parse_metrics_csv(const std::string& text, std::vector<std::string>* absent = nullptr);

}  // namespace dem::ringshear
