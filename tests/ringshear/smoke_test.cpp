// The smoke case (sweeps/smoke.toml: the paper's protocol and Table 1 on a reduced cell, 1000 balls,
// high rate to gamma = 0.1), run in-process: outputs, conservation, servo, torque consistency,
// contact stress in force balance (sigma_zz = sigma_n) and vs torque, friction level, and restart after a
// stop.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "dem/ringshear/config_toml.hpp"
#include "dem/ringshear/run_case.hpp"

namespace fs = std::filesystem;
using namespace dem::ringshear;

namespace {
std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
template <class F>
double mean_residual(const std::vector<Sample>& s, double g_from, F f) {
  double sum = 0;
  int n = 0;
  for (const Sample& x : s)
    if (x.shear_strain >= g_from) {
      sum += f(x);
      ++n;
    }
  return sum / n;
}
}  // namespace

TEST_CASE("smoke ring shear: outputs, servo band, torque and stress consistency, restart",
          "[ringshear][smoke]") {
  const fs::path root = fs::temp_directory_path() / ("ringshear_smoke_test_" + std::to_string(::getpid()));
  fs::remove_all(root);
  const auto cfg = read_config(std::string(RINGSHEAR_SOURCE_DIR) + "/sweeps/smoke.toml");
  CaseOptions opt;
  opt.out_root = (root / "a").string();
  opt.cache_dir = (root / "specimens").string();
  const CaseResult a = run_case(cfg, opt);
  REQUIRE(a.status == RunStatus::complete);

  // every output is there; the time series has the required columns
  for (const char* f :
       {"config.toml", "status.csv", "timeseries.csv", "metrics.csv", "profile.csv", "log.txt"})
    CHECK(fs::exists(fs::path(a.case_dir) / f));
  CHECK_FALSE(fs::exists(fs::path(a.case_dir) / "shear.ckpt"));
  const std::string header = slurp(a.case_dir + "/timeseries.csv").substr(0, 600);
  for (const char* col : {"time_s",
                          "theta_deg",
                          "shear_strain",
                          "vol_strain",
                          "height_mm",
                          "sigma_n_kPa",
                          "tau_bottom_kPa",
                          "tau_top_kPa",
                          "q_kPa",
                          "p_kPa",
                          "tau_thetaz_kPa",
                          "porosity",
                          "porosity_rve",
                          "cn",
                          "cn_rve",
                          "cn_mech",
                          "kinetic_energy_J",
                          "unbalanced_ratio",
                          "inertial_number",
                          "sigma_zz_kPa",
                          "q_bb_kPa"})
    CHECK(header.find(col) != std::string::npos);
  CHECK(slurp(a.case_dir + "/status.csv").find("status,complete") != std::string::npos);
  const auto series = read_series_csv(a.case_dir + "/timeseries.csv");
  REQUIRE(series.size() >= 90);
  CHECK(series.back().shear_strain >= cfg.loading.shear_strain_max);

  // no ball lost or escaped
  CHECK(a.particles_in_cell == cfg.simulated_particles());

  // servo: sigma_n within 2 % of the target after the first 1 % of gamma
  for (const Sample& s : series)
    if (s.shear_strain >= 0.01) CHECK(std::abs(s.sigma_n_kPa - 200.0) < 0.02 * 200.0);

  // residual state: the last residual_window of gamma
  const double g_res = series.back().shear_strain - cfg.output.residual_window;
  const double tb = mean_residual(series, g_res, [](const Sample& s) { return s.tau_bottom_kPa; });
  const double tt = mean_residual(series, g_res, [](const Sample& s) { return s.tau_top_kPa; });
  const double tz = mean_residual(series, g_res, [](const Sample& s) { return s.tau_thetaz_kPa; });
  const double ratio = mean_residual(series, g_res, [](const Sample& s) { return s.tau_over_sigma; });
  INFO("tau_bottom " << tb << " kPa, tau_top " << tt << " kPa, tau_thetaz " << tz << " kPa, tau/sigma "
                     << ratio);
  // force balance: the contact stress average (ball-ball and ball-wall contacts over the volume between
  // the platens) carries the platen's sigma_n, at the start of shear (the specimen equilibrated at
  // sigma_n) and on average over the residual state
  const Sample& s0 = series.front();
  INFO("start of shear: sigma_zz " << s0.sigma_zz_kPa << " kPa, sigma_n " << s0.sigma_n_kPa << " kPa");
  CHECK(std::abs(s0.sigma_zz_kPa - s0.sigma_n_kPa) < 0.03 * s0.sigma_n_kPa);
  const double szz = mean_residual(series, g_res, [](const Sample& s) { return s.sigma_zz_kPa; });
  const double sn = mean_residual(series, g_res, [](const Sample& s) { return s.sigma_n_kPa; });
  INFO("residual: sigma_zz " << szz << " kPa, sigma_n " << sn << " kPa");
  CHECK(std::abs(szz - sn) < 0.03 * sn);
  // bottom and top torques: the specimen's angular momentum changes little in the residual state
  CHECK(std::abs(tb - tt) < 0.05 * std::abs(tb));
  // contact stress tau_theta_z in the shear zone: the torque's shear load crosses every plane there, so
  // it is the torque-based tau up to the radial weighting (tau = 3T/(2 pi (R2³ - R1³)) assumes a uniform
  // tau; the plane sum weighs every contact alike) and the dynamics: measured 0.95
  CHECK(tz > 0.0);
  CHECK(tb > 0.0);
  CHECK(tz / tb > 0.8);
  CHECK(tz / tb < 1.2);
  CHECK(ratio > 0.1);
  CHECK(ratio < 1.0);
  // metrics.csv agrees with the series
  CHECK(a.metrics.get("residual_tau_kPa") == Approx(tb).epsilon(1e-9));  // the CSV keeps 10 digits

  // stop mid-shear (as if killed: no final write), rerun: bitwise-identical time series
  CaseOptions ob = opt;
  ob.out_root = (root / "b").string();
  ob.stop_after_steps = 20000;
  const CaseResult b1 = run_case(cfg, ob);
  REQUIRE(b1.status == RunStatus::stopped);
  CHECK(fs::exists(fs::path(b1.case_dir) / "shear.ckpt"));
  CHECK_FALSE(fs::exists(fs::path(b1.case_dir) / "metrics.csv"));
  CHECK(slurp(b1.case_dir + "/status.csv").find("status,running") != std::string::npos);
  ob.stop_after_steps = -1;
  const CaseResult b2 = run_case(cfg, ob);
  REQUIRE(b2.status == RunStatus::complete);
  CHECK(b2.resumed);
  CHECK(slurp(b2.case_dir + "/timeseries.csv") == slurp(a.case_dir + "/timeseries.csv"));
  CHECK(slurp(b2.case_dir + "/metrics.csv") == slurp(a.case_dir + "/metrics.csv"));
  fs::remove_all(root);  // per process (1.5 MB): not left behind
}
