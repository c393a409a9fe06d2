// status.csv through its one module (dem/ringshear/case_record.hpp): the text it writes, a round trip of
// every field, reasons with commas and quotes, files of older builds, and the generic by-key access; the
// schemas of metrics.csv, timeseries.csv and profile.csv, checked byte for byte on a committed case; the
// whole case directory as a CaseRecord (read_case_dir / write_case_dir): a committed case written back
// byte for byte, missing files, malformed files named in the error.
#include "dem/ringshear/case_record.hpp"

#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/common/files.hpp"
#include "dem/common/toml_input.hpp"
#include "dem/ringshear/config_toml.hpp"
#include "dem/ringshear/provenance.hpp"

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
  CHECK(k == 30);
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

TEST_CASE("time series: columns by name, a file of another build, malformed rows",
          "[ringshear][case_record]") {
  using namespace dem::ringshear;
  std::vector<std::string> absent;
  const auto s = parse_series_csv("q_kPa,extra,shear_strain\n120,1,0.01\n,2,nan\n", &absent);
  REQUIRE(s.size() == 2);
  CHECK(s[0].q_kPa == 120.0);
  CHECK(s[0].shear_strain == 0.01);
  CHECK(std::isnan(s[0].time_s));  // a column the file lacks
  CHECK(std::isnan(s[1].q_kPa));   // an empty cell
  CHECK(std::isnan(s[1].shear_strain));
  CHECK(absent.size() == sample_columns().size() - 2);
  CHECK(s[0].get("q_kPa") == 120.0);
  CHECK(sample_column(s, "shear_strain")[0] == 0.01);
  CHECK_THROWS_AS(s[0].get("q"), std::out_of_range);
  CHECK_THROWS_WITH(parse_series_csv("q_kPa,shear_strain\n1,2\n3\n"), "row 2 has 1 cells, the header 2");
  CHECK_THROWS_WITH(parse_series_csv("q_kPa,shear_strain\n1,2x\n"),
                    "row 1, column shear_strain: '2x' is not a number");
  CHECK_THROWS_WITH(parse_series_csv(""), "empty (no header)");
}

TEST_CASE("velocity profiles: one schema, grouped by strain, read back byte for byte",
          "[ringshear][case_record]") {
  using namespace dem::ringshear;
  const std::vector<VelocityProfile> p{{0.01, {{1.5, 0.25, 3.0, 0.5, 12}, {4.5, 0.75, 0.0, 0.0, 0}}},
                                       {0.05, {{1.5, 0.25, 2.5, 0.4, 11}}}};
  const std::string text = profile_csv(p);
  CHECK(text ==
        "shear_strain,z_mm,z_over_h,v_theta_mm_per_s,v_theta_over_wall,count\n"
        "0.01,1.5,0.25,3,0.5,12\n0.01,4.5,0.75,0,0,0\n0.05,1.5,0.25,2.5,0.4,11\n");
  const auto back = parse_profile_csv(text);
  REQUIRE(back.size() == 2);
  CHECK(back[0].rows.size() == 2);
  CHECK(back[1].rows[0].count == 11);
  CHECK(profile_csv(back) == text);
  CHECK_THROWS_WITH(parse_profile_csv("shear_strain,z_mm\n0.01,1\n"), "no column z_over_h");
  CHECK_THROWS_WITH(parse_profile_csv("shear_strain,z_mm,z_over_h,v_theta_mm_per_s,v_theta_over_wall,count\n"
                                      "0.01,1,0.5,2,0.3,1.5\n"),
                    "row 1: count '1.5' is not an integer");
}

// ---------------------------------------------------------------- the whole case directory
namespace {
namespace fs = std::filesystem;

// every file of a case record, in a committed case of the 60-degree sector
const std::string kSectorCase =
    std::string(RINGSHEAR_SOURCE_DIR) + "/reports/rate_sweep_sector/data/HR-200-s1";
const char* const kRecordFiles[] = {"config.toml", "status.csv", "metrics.csv", "timeseries.csv",
                                    "profile.csv"};

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& tag)
      : path(fs::temp_directory_path() /
             ("ringshear_case_record_test_" + std::to_string(::getpid()) + "_" + tag)) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string str() const { return path.string(); }
  void put(const std::string& file, const std::string& text) const { std::ofstream(path / file) << text; }
};
}  // namespace

TEST_CASE("case record: a committed case read and written back byte for byte", "[ringshear][case_record]") {
  using namespace dem::ringshear;
  std::vector<std::string> problems;
  const CaseRecord r = read_case_dir(kSectorCase, &problems);
  CHECK(problems.empty());
  REQUIRE(r.config);
  REQUIRE(r.status);
  REQUIRE(r.metrics);
  REQUIRE(r.timeseries);
  REQUIRE(r.profile);
  CHECK_FALSE(r.partial_timeseries);  // a complete case has none
  CHECK(r.config->cell.sector_deg == 60.0);
  CHECK(r.status->complete());
  CHECK(r.status->case_id == "HR-200-s1");
  CHECK(r.timeseries->size() > 100);
  CHECK(r.profile->size() == 5);  // output.profile_strains = [0.01, 0.05, 0.1, 0.2, 0.4]
  CHECK(std::isfinite(r.metrics->peak_q_kPa));
  // the checksums status.csv keeps are those of the texts written back
  CHECK(result_checksum(series_csv(*r.timeseries)) == r.status->timeseries_fnv1a);
  CHECK(result_checksum(metrics_csv(*r.metrics)) == r.status->metrics_fnv1a);

  const TempDir out("roundtrip");
  write_case_dir(out.str(), r);
  for (const char* f : kRecordFiles) {
    INFO(f);
    CHECK(common::read_text(out.str() + "/" + f) == common::read_text(kSectorCase + "/" + f));
  }
  CHECK_FALSE(fs::exists(out.path / "timeseries.partial.csv"));
  // and read again: the same record
  const CaseRecord again = read_case_dir(out.str());
  CHECK(config_hash(*again.config) == config_hash(*r.config));
  CHECK(status_csv(*again.status) == status_csv(*r.status));
  CHECK(series_csv(*again.timeseries) == series_csv(*r.timeseries));
}

TEST_CASE("case record: missing files are empty members, a malformed file is named",
          "[ringshear][case_record]") {
  using namespace dem::ringshear;
  const TempDir dir("missing");
  std::vector<std::string> problems;
  // nothing there: every member empty, no problem, unless it is required
  CaseRecord r = read_case_dir(dir.str(), &problems);
  CHECK(problems.empty());
  CHECK_FALSE(r.config);
  CHECK_FALSE(r.status);
  CHECK_FALSE(r.metrics);
  CHECK_FALSE(r.timeseries);
  CHECK_FALSE(r.profile);
  CHECK_FALSE(is_case_dir(dir.str()));
  r = read_case_dir(dir.str(), &problems, case_parts::kAll, case_parts::kTimeseries);
  REQUIRE(problems.size() == 1);
  CHECK(problems[0] == dir.str() + "/timeseries.csv is missing");
  CHECK_THROWS_AS(read_case_dir(dir.str(), nullptr, case_parts::kAll, case_parts::kTimeseries),
                  common::FileError);

  // only some files: those members are set
  CaseStatus st;
  st.status = RunStatus::failed;
  st.reason = "preparation: servo";
  write_case_status(dir.str(), st);
  CHECK(is_case_dir(dir.str()));
  r = read_case_dir(dir.str());
  REQUIRE(r.status);
  CHECK(r.status->reason == "preparation: servo");
  CHECK_FALSE(r.metrics);

  // malformed files: each named in its problem, the other members still read
  dir.put("timeseries.csv", series_csv({Sample{}}) + "1,2,3\n");
  dir.put("profile.csv", "shear_strain,z_mm\n0.01,1\n");
  dir.put("config.toml", "[loading]\nnormal_stress_kPa = 200\nshear_rate = 5\n");
  problems.clear();
  r = read_case_dir(dir.str(), &problems);
  REQUIRE(problems.size() == 3);
  CHECK(problems[0].find(dir.str() + "/config.toml") == 0);
  CHECK(problems[0].find("loading.shear_rate") != std::string::npos);  // the key, with the closest valid one
  CHECK(problems[1] == dir.str() + "/timeseries.csv: row 2 has 3 cells, the header 24");
  CHECK(problems[2] == dir.str() + "/profile.csv: no column z_over_h");
  CHECK_FALSE(r.config);
  CHECK_FALSE(r.timeseries);
  CHECK_FALSE(r.profile);
  REQUIRE(r.status);
  // without a list of problems the first one throws, naming its file
  try {
    read_case_dir(dir.str(), nullptr, case_parts::kTimeseries);
    FAIL("no exception");
  } catch (const common::FileError& e) {
    CHECK(std::string(e.what()) == dir.str() + "/timeseries.csv: row 2 has 3 cells, the header 24");
  }
}

TEST_CASE("case record: a resolved configuration whose shear an override shortened reads back",
          "[ringshear][case_record]") {
  using namespace dem::ringshear;
  // the default profile strains reach 0.2: read_config refuses them beside a shear of 0.1 in one file, but a
  // case resolved from a base file and --set loading.shear_strain_max=0.1 records exactly that
  RingShearConfig c;
  c.loading.shear_strain_max = 0.1;
  REQUIRE(c.output.profile_strains.back() > 0.1);
  const TempDir dir("resolved");
  CaseRecord r;
  r.config = c;
  write_case_dir(dir.str(), r);
  CHECK_THROWS_AS(read_config(dir.str() + "/config.toml"), common::InputError);
  const CaseRecord back = read_case_dir(dir.str());
  REQUIRE(back.config);
  CHECK(to_toml(*back.config) == to_toml(c));
  // every other check still applies
  dir.put("config.toml", to_toml(c) + "\n[extra]\nkey = 1\n");
  CHECK_THROWS_AS(read_case_dir(dir.str()), common::FileError);
}

TEST_CASE("config entries: every key with its value as config.toml writes it", "[ringshear][case_record]") {
  using namespace dem::ringshear;
  RingShearConfig c;
  const auto e = config_entries(c);
  auto value = [&](const std::string& key) {
    for (const auto& [k, v] : e)
      if (k == key) return v;
    return std::string("(absent)");
  };
  CHECK(e.size() + 7 == valid_keys().size());  // the 7 optional numbers of [preparation] are unset
  CHECK(e.front().first == "case.name");
  CHECK(value("loading.normal_stress_kPa") == toml_number(*config_number(c, "loading.normal_stress_kPa")));
  CHECK(value("contact.rolling_model") == "\"rrlinear\"");
  CHECK(value("contact.ball_ball.mu_r") == "0.35");
  CHECK(value("output.profile_strains") == "[0.01, 0.05, 0.1, 0.2]");
  CHECK(value("preparation.deposit_ball_ball_mu_r") == "(absent)");
  c.preparation.deposit_ball_ball_mu_r = 0.35;
  const auto set = config_entries(c);
  REQUIRE(set.size() == e.size() + 1);
  CHECK(std::find(set.begin(), set.end(),
                  std::pair<std::string, std::string>{"preparation.deposit_ball_ball_mu_r", "0.35"}) !=
        set.end());
}

TEST_CASE("a report states the results versions of its cases", "[ringshear]") {
  using dem::ringshear::kResultsVersion;
  using dem::ringshear::results_versions_text;
  const double v = kResultsVersion, nan = std::numeric_limits<double>::quiet_NaN();
  const std::string now = std::to_string(kResultsVersion), next = std::to_string(kResultsVersion + 1);
  CHECK(results_versions_text({v, v}) == "results version " + now + ", this code's");
  CHECK(results_versions_text({v + 1}) == "results version " + next + "; this code's is " + now);
  CHECK(results_versions_text({v + 1, v}) ==
        "results versions " + now + ", " + next + "; this code's is " + now);
  CHECK(results_versions_text({v, nan}) ==
        "results version " + now + ", some unrecorded; this code's is " + now);
  CHECK(results_versions_text({nan}) == "results version unrecorded");
  CHECK(results_versions_text({}) == "results version unrecorded");
}
