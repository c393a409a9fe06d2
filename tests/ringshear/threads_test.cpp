// The whole ring-shear pipeline (cloud, deposit, top platen, equilibration, servo, shear, measurements)
// bitwise identical on 1 and 2 OpenMP threads. The smoke cell with 1100 balls: above the 1024 balls
// below which dem/world.cpp steps on one thread (kParallelMin), so the thread teams really split the
// work; every phase cut short: both runs together take 35-48 s of CPU (55-75 s of wall time on a
// loaded 2-core machine). Compared bit for bit: every field of every sample and every metric in memory,
// and byte for byte timeseries.csv, metrics.csv and profile.csv (which keep 10 significant digits). The run
// is checked to be non-trivial (contacts, a loaded servo, a sheared specimen), so the comparison can fail.
#include <omp.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "dem/ringshear/config_toml.hpp"
#include "dem/ringshear/run_case.hpp"
#include "dem/thread_governor.hpp"

namespace fs = std::filesystem;
using namespace dem::ringshear;

namespace {

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

RingShearConfig short_1100_ball_case() {
  // a wider annulus (80/30 mm) so that the cloud is thin and settles in 0.04 s; a light load (20 kPa)
  // that the short servo phase can reach; each equilibration cut to 2 ms
  const Overrides o = parse_overrides({
      "specimen.particles=1100",
      "cell.outer_diameter_mm=80.0",
      "specimen.cloud_solid_fraction=0.35",
      "preparation.deposit_max_time_s=0.04",
      "preparation.platen_speed_mm_per_s=500",
      "preparation.equilibrium_max_time_s=0.002",
      "preparation.servo_max_time_s=0.004",
      "preparation.final_equilibrium_max_time_s=0.002",
      "servo.max_speed_mm_per_s=200",
      "loading.normal_stress_kPa=20",
      "loading.shear_strain_max=0.006",
      "output.residual_strain_window=0.002",
      "output.profile_strains=[0.005]",
      "output.checkpoint_strain=0.002",
  });
  return read_config(std::string(RINGSHEAR_SOURCE_DIR) + "/sweeps/smoke.toml", o);
}

CaseResult run_on(int threads, const RingShearConfig& cfg, const fs::path& root) {
  const int old = omp_get_max_threads();
  omp_set_num_threads(threads);
  // exactly `threads` threads, whatever the machine's load (the adaptive count would start lower beside
  // the other tests ctest runs)
  const bool adaptive = dem::ThreadGovernor::default_adaptive();
  dem::ThreadGovernor::set_default_adaptive(false);
  CaseOptions opt;
  opt.out_root = (root / "out").string();
  opt.cache_dir = (root / "specimens").string();  // each run prepares its own specimen
  CaseResult r = run_case(cfg, opt);
  dem::ThreadGovernor::set_default_adaptive(adaptive);
  omp_set_num_threads(old);
  return r;
}

}  // namespace

TEST_CASE("ring-shear pipeline on 1100 balls: 1 and 2 threads give identical outputs",
          "[ringshear][threads]") {
  const RingShearConfig cfg = short_1100_ball_case();
  REQUIRE(cfg.specimen.particles >= 1024);
  // per process: other checkouts on the machine run the same test at the same time
  const fs::path root = fs::temp_directory_path() / ("ringshear_threads_test_" + std::to_string(::getpid()));
  fs::remove_all(root);
  const CaseResult one = run_on(1, cfg, root / "t1");
  const CaseResult two = run_on(2, cfg, root / "t2");
  INFO("1 thread: " << to_string(one.status) << " " << one.reason << "; 2 threads: " << to_string(two.status)
                    << " " << two.reason);
  REQUIRE(one.status == RunStatus::complete);
  REQUIRE(two.status == RunStatus::complete);

  // non-trivial: every ball in the cell, a consolidated specimen under the servo, a sheared one
  CHECK(one.particles_in_cell == 1100);
  REQUIRE(one.series.size() >= 5);
  CHECK(one.shear_steps > 1000);
  const Sample& last = one.series.back();
  CHECK(last.shear_strain >= 0.006);
  // measured at gamma 0.006 (prep-3, 1494 shear steps): cn 2.03, sigma_n 13.5 kPa, q 20.6 kPa
  CHECK(last.cn > 1.0);           // a contact network, not a gas
  CHECK(last.sigma_n_kPa > 5.0);  // the top platen carries load
  CHECK(last.q_kPa > 0.5);

  // every double, bit for bit (the files below keep only 10 significant digits)
  REQUIRE(one.series.size() == two.series.size());
  for (std::size_t k = 0; k < one.series.size(); ++k) {
    INFO("sample " << k);
    CHECK(std::memcmp(&one.series[k], &two.series[k], sizeof(Sample)) == 0);
  }
  std::vector<double> m1, m2;
  one.metrics.visit_fields([&](const char*, const double& v, const char*) { m1.push_back(v); });
  two.metrics.visit_fields([&](const char*, const double& v, const char*) { m2.push_back(v); });
  REQUIRE(m1.size() == m2.size());
  CHECK(std::memcmp(m1.data(), m2.data(), m1.size() * sizeof(double)) == 0);
  for (const char* f : {"timeseries.csv", "metrics.csv", "profile.csv"}) {
    INFO(f);
    const std::string a = slurp(one.case_dir + "/" + f), b = slurp(two.case_dir + "/" + f);
    CHECK(a.size() > 100);
    CHECK(a == b);
  }
  CHECK(one.shear_steps == two.shear_steps);
  CHECK(one.prep.steps == two.prep.steps);
  fs::remove_all(root);
}
