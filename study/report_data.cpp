#include "study/report_data.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "dem/common/strings.hpp"
#include "dem/ringshear/config_toml.hpp"
#include "dem/ringshear/metrics.hpp"
#include "dem/ringshear/paper_label.hpp"

namespace study {

using common::parse_number;
using common::read_key_values;

namespace fs = std::filesystem;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

CaseData case_from_summary(const SummaryRow& row, const std::vector<std::string>& axes) {
  CaseData c;
  c.id = row.case_id;
  c.status = row.text("status");
  c.reason = row.reason;
  for (const auto& a : axes) c.axes.emplace_back(a, row.axis(a));
  for (const auto& name : dem::ringshear::metric_names())
    if (const double x = row.metric(name); std::isfinite(x)) c.metrics[name] = x;
  c.summary = row;
  return c;
}

// The factors and the report's settings from a case's configuration, in the keys' units.
void factors_from_config(const dem::ringshear::RingShearConfig& cfg, CaseData& c) {
  auto num = [&](const char* key) { return dem::ringshear::config_number(cfg, key).value_or(kNaN); };
  c.rate_deg_s = num(kRateKey);
  c.sigma_kPa = num(kStressKey);
  c.mu_r = num(kMuRKey);
  c.residual_window = num("output.residual_strain_window");
  c.seed = num("case.seed");
  for (const auto& [key, value] : dem::ringshear::config_entries(cfg)) {
    if (key == kRollingKey) c.rolling_model = common::unquote(value);
    if (key == "contact.stiffness_input") c.stiffness_input = common::unquote(value);
  }
}

double axis_number(const CaseData& c, const std::string& key) {
  for (const auto& [k, v] : c.axes)
    if (k == key) return parse_number(v);
  return kNaN;
}

// Missing factor values from the axes, then from the case id ("LR-200-RF", "HR-500", "R10-200").
void fill_factors(CaseData& c) {
  auto fill = [](double& v, double alt) {
    if (!std::isfinite(v)) v = alt;
  };
  fill(c.rate_deg_s, axis_number(c, kRateKey));
  fill(c.sigma_kPa, axis_number(c, kStressKey));
  fill(c.mu_r, axis_number(c, kMuRKey));
  fill(c.seed, axis_number(c, "case.seed"));
  if (c.summary && c.summary->seed) fill(c.seed, static_cast<double>(*c.summary->seed));
  for (const auto& [k, v] : c.axes)
    if (k == kRollingKey) c.rolling_model = v;
  const auto tok = common::split_nonempty(c.id, '-');
  const bool id_rf = std::find(tok.begin(), tok.end(), "RF") != tok.end();
  if (!tok.empty()) {
    if (tok[0] == "LR") fill(c.rate_deg_s, 5.28);
    if (tok[0] == "HR") fill(c.rate_deg_s, 52.8);
    if (tok[0].size() > 1 && tok[0][0] == 'R') fill(c.rate_deg_s, parse_number(tok[0].substr(1)));
  }
  if (tok.size() > 1) fill(c.sigma_kPa, parse_number(tok[1]));
  c.rf = std::isfinite(c.mu_r) ? (c.mu_r > 0.0 && c.rolling_model != "none") : id_rf;
}

void load_case_files(const fs::path& dir, CaseData& c, std::vector<std::string>& warnings) {
  auto warn = [&](const std::string& w) { warnings.push_back("case " + c.id + ": " + w); };
  if (!fs::is_directory(dir)) {
    warn("no case directory " + dir.string());
  }
  std::vector<std::string> problems;
  dem::ringshear::CaseRecord r = dem::ringshear::read_case_dir(
      dir.string(), &problems,
      dem::ringshear::case_parts::kAll & ~dem::ringshear::case_parts::kPartialTimeseries);
  for (const auto& p : problems) warn(p);
  if (r.status) c.status_rec = *r.status;
  if (c.metrics.empty() && r.metrics)
    r.metrics->visit_fields([&](const char* name, const double& x, const char*) {
      if (std::isfinite(x)) c.metrics[name] = x;
    });
  if (r.timeseries) c.series = std::move(*r.timeseries);
  if (r.profile) c.profile = std::move(*r.profile);
  if (r.config) {
    factors_from_config(*r.config, c);
    c.config = std::move(r.config);
  }
  if (c.status.empty()) c.status = c.status_rec.status ? to_string(*c.status_rec.status) : "unknown";
  if (c.reason.empty()) c.reason = c.status_rec.reason;
  if (c.complete() && c.series.empty()) warn("complete but no timeseries.csv");
  fill_factors(c);
  if (!std::isfinite(c.sigma_kPa)) warn("normal stress unknown (no config.toml, axis or id)");
}

CaseData blank_case(const std::string& id) {
  CaseData c;
  c.id = id;
  return c;
}
}  // namespace

std::string CaseData::rate_label() const {
  return dem::ringshear::rate_label(rate_deg_s);
}

double CaseData::metric(const std::string& name) const {
  const auto it = metrics.find(name);
  return it == metrics.end() ? kNaN : it->second;
}

std::string CaseData::info(const std::string& key) const {
  if (summary)
    if (std::string v = summary->text(key); !v.empty()) return v;
  return status_rec.text(key);
}

std::vector<double> StudyData::stress_levels() const {
  std::vector<double> s;
  for (const auto& c : cases)
    if (std::isfinite(c.sigma_kPa) &&
        std::none_of(s.begin(), s.end(), [&](double x) { return std::abs(x - c.sigma_kPa) < 1e-9; }))
      s.push_back(c.sigma_kPa);
  std::sort(s.begin(), s.end());
  return s;
}

StudyData load_study(const std::string& dir, std::vector<std::string>& warnings) {
  StudyData s;
  s.dir = dir;
  const fs::path d = fs::path(dir).lexically_normal();
  if (fs::exists(d / "study.csv")) {
    s.info = read_key_values((d / "study.csv").string());
  } else {
    warnings.push_back("no study.csv in " + dir);
  }
  std::string base = d.filename().string();
  if (base.empty()) base = d.parent_path().filename().string();
  s.name = s.info.get("name", base);
  s.axes = common::split_nonempty(s.info.get("axes"), ';');
  std::optional<Summary> table;
  if (fs::exists(d / "summary.csv")) {
    try {
      table = read_summary((d / "summary.csv").string());
    } catch (const std::exception& e) {
      warnings.push_back(std::string(e.what()) + ": cases found from their directories");
    }
  } else {
    warnings.push_back("no summary.csv in " + dir + ": cases found from their directories");
  }
  if (table) {
    if (s.axes.empty()) s.axes = table->axes;
    for (const SummaryRow& row : table->rows) s.cases.push_back(case_from_summary(row, s.axes));
  } else {
    std::vector<std::string> ids;
    if (fs::is_directory(d))
      for (const auto& e : fs::directory_iterator(d))
        if (e.is_directory() && dem::ringshear::is_case_dir(e.path().string()))
          ids.push_back(e.path().filename().string());
    std::sort(ids.begin(), ids.end());
    for (const auto& id : ids) s.cases.push_back(blank_case(id));
    if (ids.empty()) throw std::runtime_error("no readable summary.csv and no case directories in " + dir);
  }
  for (auto& c : s.cases) load_case_files(d / c.id, c, warnings);
  return s;
}

double value_at(const std::vector<dem::ringshear::Sample>& series, const std::string& xcol,
                const std::string& ycol, double x) {
  const auto xs = dem::ringshear::sample_column(series, xcol),
             ys = dem::ringshear::sample_column(series, ycol);
  for (std::size_t k = 1; k < xs.size(); ++k)
    if (xs[k - 1] <= x && x <= xs[k]) {
      const double span = xs[k] - xs[k - 1];
      const double w = span > 0.0 ? (x - xs[k - 1]) / span : 0.0;
      return ys[k - 1] + w * (ys[k] - ys[k - 1]);
    }
  return xs.size() == 1 && xs[0] == x ? ys[0] : kNaN;
}

std::string fmt_num(double v, int digits) {
  if (!std::isfinite(v)) return "—";
  return fmt::format("{:.{}g}", v, digits);
}

}  // namespace study
