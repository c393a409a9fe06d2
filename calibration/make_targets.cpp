#include "calibration/make_targets.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "calibration/targets.hpp"
#include "dem/common/csv.hpp"
#include "dem/ringshear/case_record.hpp"
#include "dem/ringshear/config_toml.hpp"
#include "dem/ringshear/provenance.hpp"
#include "study/summary.hpp"

namespace calib {

namespace fs = std::filesystem;

namespace {

struct CaseValues {
  TargetCase c;
  std::string key;                          // config hash without the seed
  std::vector<std::string> ids;             // case ids of its replicates, in summary order
  std::vector<std::vector<double>> values;  // per metric, per replicate (finite ones)
  double mu = 0, mu_r = 0;
};

// The complete cases of a study grouped by (normal stress, rate, specimen), in order of first appearance.
std::vector<CaseValues> read_cases(const std::string& dir, const std::vector<std::string>& metrics,
                                   const std::string& only) {
  const study::Summary sum = study::read_summary(dir + "/summary.csv");
  std::vector<CaseValues> out;
  for (const study::SummaryRow& row : sum.rows) {
    if (row.status != dem::ringshear::RunStatus::complete) continue;
    const std::string& id = row.case_id;
    const auto cfg =
        *dem::ringshear::read_case_dir(dir + "/" + id, nullptr, dem::ringshear::case_parts::kConfig,
                                       dem::ringshear::case_parts::kConfig)
             .config;
    const bool rf = cfg.contact.ball_ball.mu_r > 0 && cfg.contact.rolling != dem::RollingModel::none;
    TargetCase c{cfg.loading.normal_stress * 1e-3, cfg.loading.shear_rate,
                 rf ? SpecimenKind::RF : SpecimenKind::SP};
    if (!only.empty() && c.label().find(only) == std::string::npos) continue;
    // replicates: the same config but for the seed
    auto no_seed = cfg;
    no_seed.seed = 0;
    const std::string key = dem::ringshear::config_hash(no_seed);
    auto it =
        std::find_if(out.begin(), out.end(), [&](const CaseValues& v) { return v.c.label() == c.label(); });
    if (it != out.end() && it->key != key)
      throw std::runtime_error(dir + ": cases " + it->ids.front() + " and " + id + " are both " + c.label() +
                               " but differ in more than case.seed; a targets file holds one case per normal "
                               "stress, rate and specimen (select with --only)");
    if (it == out.end()) {
      CaseValues v;
      v.c = std::move(c);
      v.key = key;
      v.values.resize(metrics.size());
      v.mu = cfg.contact.ball_ball.mu;
      v.mu_r = cfg.contact.ball_ball.mu_r;
      out.push_back(std::move(v));
      it = out.end() - 1;
    }
    it->ids.push_back(id);
    for (std::size_t k = 0; k < metrics.size(); ++k)
      if (const double v = row.metric(canonical_metric(metrics[k])); std::isfinite(v))
        it->values[k].push_back(v);
  }
  return out;
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / double(v.size());
}
double sample_sd(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / double(v.size() - 1));
}

}  // namespace

std::string make_targets(const MakeTargetsOptions& o) {
  const common::KeyValues meta = common::read_key_values(o.study_dir + "/study.csv");
  for (const auto& m : o.metrics)
    if (canonical_metric(m).empty()) throw std::runtime_error("unknown metric '" + m + "'");
  const auto cases = read_cases(o.study_dir, o.metrics, o.only);
  std::vector<CaseValues> noise;
  std::string noise_line;
  if (!o.sigma_from.empty()) {
    const common::KeyValues nm = common::read_key_values(o.sigma_from + "/study.csv");
    noise = read_cases(o.sigma_from, o.metrics, o.only);
    noise_line = "\n# sigma = max(sample sd over the replicates (packings) of the same case in study " +
                 nm.get("name") + " (" + nm.get("sweep_file") + ", commit " + nm.get("commit") +
                 "), floor): the measured noise of one packing";
  } else {
    noise_line = "\n# sigma = max(" + dem::ringshear::toml_number(o.sigma_rel) +
                 " |value|, floor): an assumed uncertainty, not a measured one";
  }
  std::string out = "# Targets made by this project's own simulations, not measurements: " + o.command +
                    "\n# from study " + meta.get("name") + " (" + meta.get("sweep_file") + ", commit " +
                    meta.get("commit") + "); calibrate commit " + dem::ringshear::git_commit() +
                    "\n# value = mean over the study's replicates of the case" + noise_line +
                    "\nnormal_stress_kPa,shear_rate_deg_per_s,specimen,metric,value,sigma,source\n";
  int rows = 0;
  for (const CaseValues& cv : cases) {
    for (std::size_t k = 0; k < o.metrics.size(); ++k) {
      const std::string& m = o.metrics[k];
      if (cv.values[k].empty()) continue;
      const double v = mean(cv.values[k]);
      double floor = m.find("_kPa") != std::string::npos ? 1.0 : 5e-4;
      for (const auto& [key, f] : o.sigma_floor)
        if (key == m) floor = f;
      double sigma = std::max(o.sigma_rel * std::abs(v), floor);
      std::string how;
      if (!o.sigma_from.empty()) {
        const auto n = std::find_if(noise.begin(), noise.end(),
                                    [&](const CaseValues& x) { return x.c.label() == cv.c.label(); });
        if (n == noise.end() || n->values[k].size() < 2)
          throw std::runtime_error("--sigma-from " + o.sigma_from + ": case " + cv.c.label() + " has " +
                                   std::to_string(n == noise.end() ? 0 : n->values[k].size()) +
                                   " complete replicate(s) with " + m +
                                   "; the seed-to-seed spread needs at least 2 (run the study with "
                                   "replicates = 3, or use --sigma-rel)");
        sigma = std::max(sample_sd(n->values[k]), floor);
        how = ", sigma from " + std::to_string(n->values[k].size()) + " packings";
      }
      char b[256];
      std::snprintf(b, sizeof b, "%s,%s,%s,%s,%.6g,%.3g,",
                    dem::ringshear::toml_number(cv.c.normal_stress_kPa).c_str(),
                    dem::ringshear::toml_number(cv.c.shear_rate_deg_per_s).c_str(),
                    to_string(cv.c.specimen).c_str(), m.c_str(), v, sigma);
      out += b;
      std::string ids;
      for (const auto& id : cv.ids) ids += (ids.empty() ? "" : " ") + id;
      out += "\"ringshear " + meta.get("name") + " case" + (cv.ids.size() > 1 ? "s " : " ") + ids +
             " (commit " + meta.get("commit") + "): simulated at mu = " + dem::ringshear::toml_number(cv.mu) +
             ", mu_r = " + dem::ringshear::toml_number(cv.mu_r) + how + "\"\n";
      ++rows;
    }
  }
  if (rows == 0) throw std::runtime_error("no finished case in " + o.study_dir + " matches");
  return out;
}

}  // namespace calib
