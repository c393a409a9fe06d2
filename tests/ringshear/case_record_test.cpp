// status.csv through its one module (dem/ringshear/case_record.hpp): the text it writes, a round trip of
// every field, reasons with commas and quotes, files of older builds, and the generic by-key access; the
// schemas of metrics.csv and timeseries.csv, checked byte for byte on a committed case.
#include "dem/ringshear/case_record.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/common/files.hpp"

using dem::ringshear::CaseStatus;

TEST_CASE("case status: the file's text, field by field", "[ringshear][case_record]") {
  CaseStatus s;
  s.status = dem::ringshear::RunStatus::complete;
  s.case_id = "HR-200-s1";
  s.config_hash = "bc2a9567159f5e31";
  s.threads = 2;
  s.dt_s = 1.219752378e-06;
  s.shear_steps = 154620;
  s.metrics_fnv1a = "42c8fa4628fafade";
  // set fields only, in schema order; the reason line is kept even when empty
  CHECK(dem::ringshear::status_csv(s) ==
        "key,value\nstatus,complete\nreason,\ncase_id,HR-200-s1\nconfig_hash,bc2a9567159f5e31\nthreads,2\n"
        "dt_s,1.219752378e-06\nshear_steps,154620\nmetrics_fnv1a,42c8fa4628fafade\n");
}

TEST_CASE("case status: every field survives a round trip", "[ringshear][case_record]") {
  CaseStatus s;
  int k = 0;
  s.visit_fields([&](const char* name, auto& f) {
    ++k;
    if constexpr (std::is_same_v<std::decay_t<decltype(f)>, std::optional<dem::ringshear::RunStatus>>)
      f = dem::ringshear::RunStatus::failed;
    else if constexpr (std::is_same_v<std::decay_t<decltype(f)>, std::string>)
      f = std::string(name) + "-value";
    else
      f = 0.1 * k + 1e-7;  // not representable in %.6g: the file keeps 10 significant digits
  });
  CHECK(k == 29);
  const CaseStatus r = dem::ringshear::parse_status_csv(dem::ringshear::status_csv(s));
  CHECK(r.status == dem::ringshear::RunStatus::failed);
  s.visit_fields([&](const char* name, const auto& f) {
    INFO(name);
    if constexpr (std::is_same_v<std::decay_t<decltype(f)>, std::optional<dem::ringshear::RunStatus>>)
      CHECK(r.text(name) == "failed");
    else if constexpr (std::is_same_v<std::decay_t<decltype(f)>, std::string>)
      CHECK(r.text(name) == f);
    else
      CHECK(std::stod(r.text(name)) == Approx(f).epsilon(1e-9));
  });
  // every status by its one name; an unset one is written empty and read back unset, an unknown word unset
  for (const auto& [name, v] : dem::ringshear::kRunStatusNames) {
    CaseStatus x;
    x.status = v;
    CHECK(dem::ringshear::to_string(v) == name);
    CHECK(dem::ringshear::parse_status_csv(dem::ringshear::status_csv(x)).status == v);
  }
  CHECK(dem::ringshear::status_csv(CaseStatus{}) == "key,value\nstatus,\nreason,\n");
  CHECK_FALSE(dem::ringshear::parse_status_csv("key,value\nstatus,\n").status);
  CHECK_FALSE(dem::ringshear::parse_status_csv("key,value\nstatus,finished\n").status);
}

TEST_CASE("case status: reasons with commas and quotes, older files, unknown keys",
          "[ringshear][case_record]") {
  CaseStatus s;
  s.status = dem::ringshear::RunStatus::failed;
  s.reason = "preparation: servo, then \"non-finite\" state";
  const std::string text = dem::ringshear::status_csv(s);
  CHECK(text.find("reason,\"preparation: servo, then \"\"non-finite\"\" state\"\n") != std::string::npos);
  CHECK(dem::ringshear::parse_status_csv(text).reason == s.reason);
  // a file of an older build: the reason unquoted with a comma, a key this build does not know, no
  // checksums, a number missing
  const CaseStatus old = dem::ringshear::parse_status_csv(
      "key,value\nstatus,failed\nreason,shear: overlap 0.6 R, ball 12\nfuture_key,7\nprep_wall_s,12.5\n");
  CHECK(old.status == dem::ringshear::RunStatus::failed);
  CHECK(old.reason == "shear: overlap 0.6 R, ball 12");
  CHECK(old.prep_wall_s == 12.5);
  CHECK(std::isnan(old.shear_wall_s));
  CHECK(old.metrics_fnv1a.empty());
  CHECK(old.text("shear_wall_s").empty());
  CHECK(old.text("no_such_key").empty());
  CHECK(old.text("prep_wall_s") == "12.5");
}

// ---------------------------------------------------------------- metrics.csv and timeseries.csv
namespace {
const std::string kCommittedCase = std::string(RINGSHEAR_SOURCE_DIR) + "/reports/rate_sweep/data/HR-200";
}  // namespace

TEST_CASE("metrics: one schema for the names, the file and get()", "[ringshear][case_record]") {
  using namespace dem::ringshear;
  // the file's columns, in order (a change here changes every metrics.csv and summary.csv)
  const std::vector<std::string> names{"peak_q_kPa",
                                       "gamma_at_peak_q",
                                       "residual_q_kPa",
                                       "peak_tau_kPa",
                                       "gamma_at_peak_tau",
                                       "residual_tau_kPa",
                                       "residual_tau_top_kPa",
                                       "residual_tau_thetaz_kPa",
                                       "residual_sigma_zz_kPa",
                                       "peak_tau_over_sigma",
                                       "residual_tau_over_sigma",
                                       "vol_strain_at_peak_q",
                                       "final_vol_strain",
                                       "final_porosity",
                                       "final_porosity_rve",
                                       "final_cn",
                                       "final_cn_rve",
                                       "final_cn_mech",
                                       "residual_porosity",
                                       "residual_cn",
                                       "sigma_n_min_kPa",
                                       "sigma_n_max_kPa",
                                       "sigma_n_mean_kPa",
                                       "mean_inertial_number",
                                       "h0_mm",
                                       "final_shear_strain"};
  CHECK(metric_names() == names);
  Metrics m;
  int k = 0;
  m.visit_fields([&](const char* name, double& f, const char* unit) {
    f = 0.25 * ++k;
    CHECK(std::string(unit).size() > 0);
    CHECK(m.get(name) == f);
  });
  m.sigma_n_min_kPa = std::nan("");  // undefined metrics are written as nan
  const std::string text = metrics_csv(m);
  CHECK(text.find(",nan,") != std::string::npos);
  std::vector<std::string> absent;
  const Metrics back = parse_metrics_csv(text, &absent);
  CHECK(absent.empty());
  CHECK(metrics_csv(back) == text);
  CHECK(back.get("h0_mm") == m.h0_mm);  // %.10g: exact for these values
  CHECK_THROWS_AS(m.get("peak_q"), std::out_of_range);
  // a file of another build: a column missing, one unknown, another order
  const Metrics old = parse_metrics_csv("final_cn,extra,peak_q_kPa\n4.5,1,120\n", &absent);
  CHECK(old.peak_q_kPa == 120.0);
  CHECK(old.final_cn == 4.5);
  CHECK(std::isnan(old.residual_q_kPa));
  CHECK(absent.size() == names.size() - 2);
  // a committed case: read and written again, byte for byte
  const std::string committed = common::read_text(kCommittedCase + "/metrics.csv");
  REQUIRE(!committed.empty());
  CHECK(metrics_csv(parse_metrics_csv(committed)) == committed);
  const auto read = read_case_metrics(kCommittedCase);
  REQUIRE(read);
  CHECK(metrics_csv(*read) == committed);
  CHECK_FALSE(read_case_metrics(std::string(RINGSHEAR_SOURCE_DIR) + "/reports"));
}

TEST_CASE("time series: one schema for the columns, the writer and the reader", "[ringshear][case_record]") {
  using namespace dem::ringshear;
  CHECK(sample_columns().size() == sizeof(Sample) / sizeof(double));  // every field is a column
  CHECK(sample_columns().front() == "time_s");
  CHECK(sample_columns().back() == "q_bb_kPa");
  // a committed case's timeseries.csv: read and written again, byte for byte
  const std::string path = kCommittedCase + "/timeseries.csv";
  const std::string committed = common::read_text(path);
  const auto series = read_series_csv(path);
  REQUIRE(series.size() > 100);
  CHECK(series_csv(series) == committed);
  CHECK(series.back().shear_strain == Approx(0.4).epsilon(0.01));
}
