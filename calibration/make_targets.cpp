#include "calibration/make_targets.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "calibration/targets.hpp"
#include "dem/common/csv.hpp"
#include "dem/ringshear/config_toml.hpp"
#include "dem/ringshear/provenance.hpp"

namespace calib {

namespace fs = std::filesystem;

std::string make_targets(const MakeTargetsOptions& o) {
  const common::CsvTable sum = common::read_csv(o.study_dir + "/summary.csv");
  const common::KeyValues meta = common::read_key_values(o.study_dir + "/study.csv");
  for (const auto& m : o.metrics)
    if (canonical_metric(m).empty()) throw std::runtime_error("unknown metric '" + m + "'");
  std::string out = "# Targets made by this project's own simulations, not measurements: " + o.command +
                    "\n# from study " + meta.get("name") + " (" + meta.get("sweep_file") + ", commit " +
                    meta.get("commit") + "); calibrate commit " + dem::ringshear::git_commit() +
                    "\n# sigma = max(" + dem::ringshear::toml_number(o.sigma_rel) +
                    " |value|, floor): an assumed uncertainty, not a measured one\n"
                    "normal_stress_kPa,shear_rate_deg_per_s,specimen,metric,value,sigma,source\n";
  int rows = 0;
  for (std::size_t r = 0; r < sum.rows.size(); ++r) {
    if (sum.cell(r, "status") != "complete") continue;
    const std::string id = sum.cell(r, "case_id");
    const auto cfg = dem::ringshear::read_config(o.study_dir + "/" + id + "/config.toml");
    TargetCase c;
    c.normal_stress_kPa = cfg.loading.normal_stress * 1e-3;
    c.shear_rate_deg_per_s = cfg.loading.shear_rate;
    c.specimen =
        cfg.contact.ball_ball.mu_r > 0 && cfg.contact.rolling != dem::RollingModel::none ? "RF" : "SP";
    if (!o.only.empty() && c.label().find(o.only) == std::string::npos) continue;
    for (const auto& m : o.metrics) {
      const double v = sum.number(r, canonical_metric(m));
      if (!std::isfinite(v)) continue;
      double floor = m.find("_kPa") != std::string::npos ? 1.0 : 5e-4;
      for (const auto& [k, f] : o.sigma_floor)
        if (k == m) floor = f;
      const double sigma = std::max(o.sigma_rel * std::abs(v), floor);
      char b[256];
      std::snprintf(b, sizeof b, "%s,%s,%s,%s,%.6g,%.3g,",
                    dem::ringshear::toml_number(c.normal_stress_kPa).c_str(),
                    dem::ringshear::toml_number(c.shear_rate_deg_per_s).c_str(), c.specimen.c_str(),
                    m.c_str(), v, sigma);
      out += b;
      out += "\"ringshear " + meta.get("name") + " case " + id + " (commit " + meta.get("commit") +
             "): simulated at mu = " + dem::ringshear::toml_number(cfg.contact.ball_ball.mu) +
             ", mu_r = " + dem::ringshear::toml_number(cfg.contact.ball_ball.mu_r) + "\"\n";
      ++rows;
    }
  }
  if (rows == 0) throw std::runtime_error("no finished case in " + o.study_dir + " matches");
  return out;
}

}  // namespace calib
