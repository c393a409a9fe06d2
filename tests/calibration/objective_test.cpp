// The calibration objective's cases, without running them: what each target case becomes at a parameter
// set (free keys, SP/RF, the packing settings), and target cases the base cannot express (issue #5).
#include "calibration/objective.hpp"

#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "dem/common/toml_input.hpp"
#include "dem/ringshear/config_toml.hpp"

namespace fs = std::filesystem;
namespace rs = dem::ringshear;

namespace {
std::string write_file(const std::string& name, const std::string& body) {
  const fs::path dir = fs::temp_directory_path() / ("ringshear_objective_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << body;
  return path;
}
const char* kTargets =
    "normal_stress_kPa,shear_rate_deg_per_s,specimen,metric,value,sigma\n"
    "200,52.8,SP,peak_q_kPa,70,3\n"
    "500,5.28,RF,residual_q_kPa,200,8\n";

calib::Settings settings(const std::string& base, const std::string& packing) {
  calib::Settings s;
  s.targets_file = write_file("targets.csv", kTargets);
  s.base_file = base;
  s.packing = calib::packing_named(packing, "test");
  s.out_dir = (fs::temp_directory_path() / ("ringshear_objective_test_" + std::to_string(::getpid())) / "out")
                  .string();
  calib::finish_settings(s);  // default free parameters: mu, mu_r
  return s;
}
}  // namespace

TEST_CASE("each target case at a parameter set", "[calibration][objective]") {
  const std::string base = write_file("base.toml", "[contact.ball_ball]\nmu = 0.6\nmu_r = 0.35\n");
  SECTION("packing = specimen: the preparation keeps the base friction") {
    auto s = settings(base, "specimen");
    calib::Evaluator ev(s, calib::read_targets(s.targets_file), {}, false);
    REQUIRE(ev.cases().size() == 2);
    CHECK(ev.cases()[0].label() == "HR-200-SP");
    CHECK(ev.cases()[1].label() == "LR-500-RF");
    CHECK(ev.settings().free[0].start == 0.6);  // the base file's values
    CHECK(ev.settings().free[1].start == 0.35);
    const auto sp = ev.case_config(0, {0.4, 0.2}, 0);
    CHECK(sp.loading.normal_stress == 200e3);
    CHECK(sp.loading.shear_rate == 52.8);
    CHECK(sp.contact.ball_ball.mu == 0.4);
    CHECK(sp.contact.ball_ball.mu_r == 0.0);  // ideal spheres: mu_r is not applied
    CHECK(sp.contact.ball_wall.mu_r == 0.0);
    CHECK(sp.preparation.ball_ball_mu == 0.6);
    CHECK(!sp.preparation.ball_ball_mu_r);
    const auto rf = ev.case_config(1, {0.4, 0.2}, 0);
    CHECK(rf.loading.normal_stress == 500e3);
    CHECK(rf.loading.shear_rate == 5.28);
    CHECK(rf.contact.ball_ball.mu == 0.4);
    CHECK(rf.contact.ball_ball.mu_r == 0.2);
    CHECK(rf.preparation.ball_ball_mu == 0.6);
    CHECK(rf.preparation.ball_ball_mu_r == 0.35);
    // common random numbers: the same specimen at any parameters, and the base's own at the base values
    CHECK(rs::specimen_key(rf) == rs::specimen_key(ev.case_config(1, {0.9, 0.05}, 0)));
    CHECK(rs::config_hash(rf) != rs::config_hash(ev.case_config(1, {0.9, 0.05}, 0)));
    const auto plain = rs::read_config(
        base, rs::parse_overrides({"loading.normal_stress_kPa=500", "loading.shear_rate_deg_per_s=5.28"}));
    CHECK(rs::specimen_key(rf) == rs::specimen_key(plain));
    // a replicate packing: another seed, another specimen
    const auto rep = ev.case_config(1, {0.4, 0.2}, 2);
    CHECK(rep.seed == plain.seed + 2);
    CHECK(rs::specimen_key(rep) != rs::specimen_key(rf));
  }
  SECTION("packing = deposit: only the deposition keeps the base mu") {
    auto s = settings(base, "deposit");
    calib::Evaluator ev(s, calib::read_targets(s.targets_file), {}, false);
    const auto rf = ev.case_config(1, {0.4, 0.2}, 0);
    CHECK(rf.preparation.deposit_ball_ball_mu == 0.6);
    CHECK(!rf.preparation.ball_ball_mu);
    CHECK(!rf.preparation.ball_ball_mu_r);
    CHECK(rs::deposit_key(rf) == rs::deposit_key(ev.case_config(1, {0.9, 0.05}, 0)));
    CHECK(rs::specimen_key(rf) != rs::specimen_key(ev.case_config(1, {0.9, 0.05}, 0)));
  }
  SECTION("packings = 3: every evaluation's packings, disjoint from the replicates'") {
    auto s = settings(base, "deposit");
    CHECK(calib::Evaluator(s, calib::read_targets(s.targets_file), {}, false).packing_offsets(1) ==
          std::vector<int>{1});  // one packing: the offset itself, as before the setting existed
    s.packings = 3;
    calib::Evaluator ev(s, calib::read_targets(s.targets_file), {}, false);
    CHECK(ev.packing_offsets(0) == std::vector<int>{0, 1, 2});
    CHECK(ev.packing_offsets(1) == std::vector<int>{3, 4, 5});  // the first replicate: three other seeds
    CHECK(ev.packing_offsets(2) == std::vector<int>{6, 7, 8});
    const auto p0 = ev.case_config(1, {0.4, 0.2}, ev.packing_offsets(0)[1]);
    CHECK(p0.seed == ev.case_config(1, {0.4, 0.2}, 0).seed + 1);
  }
  SECTION("packing = own: nothing fixed") {
    auto s = settings(base, "own");
    calib::Evaluator ev(s, calib::read_targets(s.targets_file), {}, false);
    const auto rf = ev.case_config(1, {0.4, 0.2}, 0);
    CHECK(!rf.preparation.deposit_ball_ball_mu);
    CHECK(!rf.preparation.ball_ball_mu);
    CHECK(rs::deposit_key(rf) != rs::deposit_key(ev.case_config(1, {0.9, 0.05}, 0)));
  }
}

TEST_CASE("the check: the best point's cases with the check settings on top", "[calibration][objective]") {
  const std::string base = write_file(
      "base_check.toml", "[cell]\nsector_deg = 60.0\n[contact.ball_ball]\nmu = 0.6\nmu_r = 0.35\n");
  auto s = settings(base, "deposit");
  s.check_set = rs::parse_overrides({"cell.sector_deg=360"}, "--check-set");
  calib::Evaluator ev(s, calib::read_targets(s.targets_file), {}, false);
  const auto search = ev.case_config(1, {0.4, 0.2}, 3);
  const auto check = ev.case_config(1, {0.4, 0.2}, 3, true);
  CHECK(search.cell.sector_deg == 60.0);
  CHECK(check.cell.sector_deg == 360.0);  // the check's geometry ...
  CHECK(check.seed == search.seed);       // ... on the same packing
  CHECK(check.contact.ball_ball.mu == 0.4);
  CHECK(check.contact.ball_ball.mu_r == 0.2);
  CHECK(check.preparation.deposit_ball_ball_mu == search.preparation.deposit_ball_ball_mu);
  CHECK(rs::config_hash(check) != rs::config_hash(search));
  // a check setting the config rejects fails when the evaluator is built, before anything runs
  s.check_set = rs::parse_overrides({"cell.sector_deg=400"}, "--check-set");
  try {
    calib::Evaluator bad(s, calib::read_targets(s.targets_file), {}, false);
    FAIL("sector_deg = 400 accepted as a check setting");
  } catch (const common::InputError& e) {
    INFO(e.what());
    CHECK(std::string(e.what()).find("--check-set") != std::string::npos);
    CHECK(std::string(e.what()).find("with the check settings") != std::string::npos);
  }
}

TEST_CASE("target cases the base config cannot express fail with the targets line",
          "[calibration][objective]") {
  auto expect = [](const std::string& base_body, std::vector<std::string> free, int line,
                   const std::string& why) {
    calib::Settings s;
    s.targets_file = write_file("targets.csv", kTargets);
    s.base_file = write_file("bad_base.toml", base_body);
    for (const auto& f : free) s.free.push_back(calib::parse_free(f));
    calib::finish_settings(s);
    try {
      calib::Evaluator ev(s, calib::read_targets(s.targets_file), {}, false);
      FAIL("accepted: " << why);
    } catch (const common::InputError& e) {
      INFO(e.what());
      CHECK(e.file == s.targets_file);
      CHECK(e.line == line);
      CHECK(std::string(e.what()).find(why) != std::string::npos);
    }
  };
  expect("[contact]\nrolling_model = \"none\"\n", {}, 3, "rolling_model = \"none\"");
  expect("[contact.ball_ball]\nmu_r = 0.0\n", {"contact.ball_ball.mu=0.2:1"}, 3,
         "mu_r = 0 in the base config");
  // a base the case cannot be resolved from (here output.sample_strain >= loading.shear_strain_max):
  // reported at the first line of the first target case, with read_config's reason
  expect("[loading]\nshear_strain_max = 0.001\n[output]\nsample_strain = 0.002\n", {}, 2, "cannot express");
}
