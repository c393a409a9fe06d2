// The ring shear in an angular-periodic sector (cell.sector_deg): the smoke case in a 120 degree sector
// (a third of the ring: 333 of 1000 balls, 4 of 12 flanges per platen) runs the whole protocol, keeps
// its balls, holds sigma_n, is in force balance, gives full-ring measurements, and resumes bitwise.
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
}  // namespace

TEST_CASE("sector ring shear: smoke case in a 120 degree sector, measurements and resume",
          "[ringshear][sector]") {
  const fs::path root = fs::temp_directory_path() / "ringshear_sector_test";
  fs::remove_all(root);
  const auto cfg = read_config(std::string(RINGSHEAR_SOURCE_DIR) + "/sweeps/smoke.toml",
                               parse_overrides({"cell.sector_deg=120", "loading.shear_strain_max=0.05",
                                                "output.profile_strains=[0.01, 0.05]"}));
  REQUIRE(cfg.simulated_particles() == 333);
  CaseOptions opt;
  opt.out_root = (root / "a").string();
  opt.cache_dir = (root / "specimens").string();
  const CaseResult a = run_case(cfg, opt);
  REQUIRE(a.status == RunStatus::complete);
  CHECK(a.particles_in_cell == 333);  // none lost through the faces
  const auto series = read_series_csv(a.case_dir + "/timeseries.csv");
  REQUIRE(series.size() >= 45);
  // sigma_n over the sector's area, held by the servo; the contact stress in force balance with it
  for (const Sample& s : series)
    if (s.shear_strain >= 0.01) CHECK(std::abs(s.sigma_n_kPa - 200.0) < 0.03 * 200.0);
  const Sample& s0 = series.front();
  CHECK(std::abs(s0.sigma_zz_kPa - s0.sigma_n_kPa) < 0.03 * s0.sigma_n_kPa);
  // tau scaled to the full ring: of the order of the full smoke ring's (33 kPa residual at gamma 0.1)
  const double tb = a.metrics.get("residual_tau_kPa"), tt = a.metrics.get("residual_tau_top_kPa");
  INFO("tau bottom " << tb << " top " << tt);
  CHECK(tb > 10.0);
  CHECK(tb < 80.0);
  CHECK(std::abs(tb - tt) < 0.15 * tb);
  // the porosity over the sector: a packing, not a sixth of one
  CHECK(series.back().porosity > 0.35);
  CHECK(series.back().porosity < 0.6);
  CHECK(slurp(a.case_dir + "/status.csv").find("particles_simulated,333") != std::string::npos);

  // stop mid-shear, rerun: bitwise-identical time series
  CaseOptions ob = opt;
  ob.out_root = (root / "b").string();
  ob.stop_after_steps = 9000;
  REQUIRE(run_case(cfg, ob).status == RunStatus::stopped);
  ob.stop_after_steps = -1;
  const CaseResult b = run_case(cfg, ob);
  REQUIRE(b.status == RunStatus::complete);
  CHECK(b.resumed);
  CHECK(slurp(b.case_dir + "/timeseries.csv") == slurp(a.case_dir + "/timeseries.csv"));
  fs::remove_all(root);
}
