// Calibration settings: --free arguments and calibration TOML files, good and malformed.
#include "calibration/setup.hpp"

#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "dem/common/toml_input.hpp"

namespace fs = std::filesystem;
using common::InputError;

namespace {
std::string write_file(const std::string& name, const std::string& body) {
  const fs::path dir = fs::temp_directory_path() / ("ringshear_setup_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << body;
  return path;
}
}  // namespace

TEST_CASE("free parameters: key=lo:hi[:start] as given to --free", "[calibration][setup]") {
  const auto f = calib::parse_free("contact.ball_ball.mu=0.2:1.0:0.3");
  CHECK(f.key == "contact.ball_ball.mu");
  CHECK(f.lo == 0.2);
  CHECK(f.hi == 1.0);
  CHECK(f.start == 0.3);
  CHECK(f.start_given);
  CHECK(f.name() == "mu");
  CHECK(!f.is_rolling());
  const auto r = calib::parse_free("contact.ball_wall.mu_r=0:0.5");
  CHECK(!r.start_given);
  CHECK(r.name() == "ball_wall.mu_r");
  CHECK(r.is_rolling());
  CHECK_THROWS_AS(calib::parse_free("contact.ball_ball.mu"), InputError);
  CHECK_THROWS_AS(calib::parse_free("contact.ball_ball.mu=0.2"), InputError);
  CHECK_THROWS_AS(calib::parse_free("contact.ball_ball.mu=a:1"), InputError);
}

TEST_CASE("settings are checked before anything runs", "[calibration][setup]") {
  calib::Settings s;
  s.targets_file = "targets/x.csv";
  calib::finish_settings(s);  // defaults: mu and mu_r
  REQUIRE(s.free.size() == 2);
  CHECK(s.free[0].key == "contact.ball_ball.mu");
  CHECK(s.free[1].key == "contact.ball_ball.mu_r");
  CHECK(s.name == "x");
  CHECK(s.out_dir == "runs/calibration-x");
  CHECK(s.optimizer.xtol_abs == 0.01);
  auto bad = [](auto edit, const std::string& key, const std::string& reason) {
    calib::Settings t;
    t.targets_file = "targets/x.csv";
    edit(t);
    try {
      calib::finish_settings(t);
      FAIL("accepted: " << reason);
    } catch (const InputError& e) {
      INFO(e.what());
      CHECK(e.key == key);
      CHECK(std::string(e.what()).find(reason) != std::string::npos);
    }
  };
  bad([](calib::Settings& t) { t.free = {calib::parse_free("contact.ball_ball.muu=0:1")}; },
      "contact.ball_ball.muu", "did you mean 'contact.ball_ball.mu'");
  bad([](calib::Settings& t) { t.free = {calib::parse_free("contact.ball_ball.mu=1:0.2")}; },
      "contact.ball_ball.mu", "lower bound must be below");
  bad([](calib::Settings& t) { t.free = {calib::parse_free("contact.ball_ball.mu=0.2:1:1.5")}; },
      "contact.ball_ball.mu", "outside");
  bad([](calib::Settings& t) { t.free = {calib::parse_free("case.seed=1:9")}; }, "case.seed",
      "cannot be a free");
  bad([](calib::Settings& t) { t.optimizer.algorithm = "newton"; }, "algorithm", "is not one of");
  bad([](calib::Settings& t) { t.replicates = 1; }, "replicates", "must be >= 2");
  CHECK(s.optimizer.algorithm == "surrogate");  // the default (reports/calibration-algorithms.md)
  // the space mapping needs the check settings and the surrogate
  bad([](calib::Settings& t) { t.check_correct = true; }, "check_correct", "needs the check's settings");
  bad(
      [](calib::Settings& t) {
        t.check_correct = true;
        t.check_set = dem::ringshear::parse_overrides({"cell.sector_deg=360"}, "--check-set");
        t.optimizer.algorithm = "bobyqa";
      },
      "check_correct", "needs algorithm = \"surrogate\" (not 'bobyqa')");
}

TEST_CASE("a calibration TOML file", "[calibration][setup]") {
  const std::string path = write_file("cal.toml",
                                      "[calibration]\n"
                                      "targets = \"t.csv\"\n"
                                      "base = \"b.toml\"\n"
                                      "max_evaluations = 12\n"
                                      "packing = \"specimen\"\n"
                                      "cases = [\"HR-200-SP\", \"HR-200-RF\"]\n"
                                      "[calibration.set]\n"
                                      "\"loading.shear_strain_max\" = 0.1\n"
                                      "[[calibration.free]]\n"
                                      "key = \"contact.ball_ball.mu\"\n"
                                      "lo = 0.3\n"
                                      "hi = 0.9\n"
                                      "[calibration.check]\n"
                                      "\"cell.sector_deg\" = 360\n");
  calib::Settings s;
  calib::read_settings_file(path, s);
  const std::string dir = fs::path(path).parent_path().string();
  CHECK(s.targets_file == dir + "/t.csv");
  CHECK(s.base_file == dir + "/b.toml");
  CHECK(s.optimizer.max_evaluations == 12);
  CHECK(s.packing == calib::Packing::specimen);
  REQUIRE(s.set.size() == 1);
  CHECK(s.set[0].key == "loading.shear_strain_max");
  CHECK(s.set[0].value == "0.1");
  CHECK(s.set[0].line == 8);
  REQUIRE(s.free.size() == 1);
  CHECK(s.free[0].lo == 0.3);
  CHECK(s.free[0].line == 10);
  CHECK(s.cases == std::vector<std::string>{"HR-200-SP", "HR-200-RF"});
  CHECK(s.cases_line == 6);
  REQUIRE(s.check_set.size() == 1);  // the check: its own overrides, not applied to the search
  CHECK(s.check_set[0].key == "cell.sector_deg");
  CHECK(s.check_set[0].value == "360");
  CHECK(s.check_set[0].line == 14);
  CHECK_FALSE(s.check_correct);
  try {
    calib::Settings t;
    calib::read_settings_file(
        write_file("badcheck.toml", "[calibration]\ntargets = \"t.csv\"\n[calibration.check]\nx = [1]\n"), t);
    FAIL("a list as a check value accepted");
  } catch (const InputError& e) {
    INFO(e.what());
    CHECK(e.line == 4);
    CHECK(std::string(e.what()).find("calibration.check.x") != std::string::npos);
  }

  const std::string typo =
      write_file("typo.toml", "[calibration]\ntargets = \"t.csv\"\nmax_evaluation = 12\n");
  try {
    calib::Settings t;
    calib::read_settings_file(typo, t);
    FAIL("typo accepted");
  } catch (const InputError& e) {
    INFO(e.what());
    CHECK(e.line == 3);
    CHECK(std::string(e.what()).find("did you mean 'calibration.max_evaluations'") != std::string::npos);
  }

  // packings: at least 1, named with its line
  {
    calib::Settings t;
    calib::read_settings_file(write_file("pk.toml", "[calibration]\ntargets = \"t.csv\"\npackings = 3\n"), t);
    CHECK(t.packings == 3);
  }
  try {
    calib::Settings t;
    calib::read_settings_file(write_file("pk0.toml", "[calibration]\ntargets = \"t.csv\"\npackings = 0\n"),
                              t);
    FAIL("packings = 0 accepted");
  } catch (const InputError& e) {
    INFO(e.what());
    CHECK(e.line == 3);
    CHECK(std::string(e.what()).find("packings") != std::string::npos);
  }
  // reference_targets: relative to the file, and it must exist (named with its line)
  write_file("ref.csv", "normal_stress_kPa,shear_rate_deg_per_s,specimen,metric,value,sigma\n");
  const std::string with_ref =
      write_file("ref.toml", "[calibration]\ntargets = \"t.csv\"\nreference_targets = \"ref.csv\"\n");
  calib::Settings r;
  calib::read_settings_file(with_ref, r);
  CHECK(r.reference_targets_file == dir + "/ref.csv");
  const std::string missing =
      write_file("noref.toml", "[calibration]\ntargets = \"t.csv\"\nreference_targets = \"nope.csv\"\n");
  try {
    calib::Settings t;
    calib::read_settings_file(missing, t);
    FAIL("a missing reference_targets file accepted");
  } catch (const InputError& e) {
    INFO(e.what());
    CHECK(e.line == 3);
    CHECK(std::string(e.what()).find("no such file " + dir + "/nope.csv") != std::string::npos);
  }
}

TEST_CASE("packing and sensitivity: one name table each", "[calibration][setup]") {
  for (const auto& [name, p] : calib::kPackingNames) {
    CHECK(calib::to_string(p) == name);
    CHECK(calib::packing_named(std::string(name), "x") == p);
  }
  for (const auto& [name, v] : calib::kSensitivityNames) {
    CHECK(calib::to_string(v) == name);
    CHECK(calib::sensitivity_named(std::string(name), "x") == v);
  }
  try {
    (void)calib::packing_named("shared", "command line --packing");
    FAIL("accepted packing = shared");
  } catch (const InputError& e) {
    CHECK(e.key == "packing");
    CHECK(std::string(e.what()).find("'shared' is not one of deposit, specimen, own") != std::string::npos);
  }
  // in a file: the file and the line of the key
  const std::string path = write_file("cal_bad_sensitivity.toml",
                                      "[calibration]\ntargets = \"t.csv\"\nsensitivity = \"global\"\n");
  calib::Settings s;
  try {
    calib::read_settings_file(path, s);
    FAIL("accepted sensitivity = global");
  } catch (const InputError& e) {
    CHECK(e.key == "sensitivity");
    CHECK(e.line == 3);
    CHECK(std::string(e.what()).find("'global' is not one of local, morris, none") != std::string::npos);
  }
}
