// `calibrate targets` on a synthetic finished study: the value of each target is the mean over the
// case's replicates and, with sigma_from, sigma is their sample standard deviation (known by
// construction); a case without replicates, or two cases with one label, are errors.
#include "calibration/make_targets.hpp"

#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "calibration/targets.hpp"
#include "dem/ringshear/config_toml.hpp"

namespace fs = std::filesystem;

namespace {

struct Case {
  std::string id;
  double mu_r;
  int seed;
  double peak_q;
  double rate = 52.8;
};

// A study directory holding summary.csv, study.csv and each case's config.toml (sweeps/smoke.toml with
// the case's mu_r, seed and rate).
std::string make_study(const std::string& name, const std::vector<Case>& cases) {
  const fs::path dir =
      fs::temp_directory_path() / ("ringshear_make_targets_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "study.csv") << "key,value\nname," << name << "\nsweep_file,sweeps/" << name
                                   << ".toml\ncommit,0123456789ab\n";
  std::ofstream sum(dir / "summary.csv");
  sum << "case_id,status,peak_q_kPa,residual_q_kPa\n";
  for (const Case& c : cases) {
    auto cfg = dem::ringshear::read_config(std::string(RINGSHEAR_SOURCE_DIR) + "/sweeps/smoke.toml");
    cfg.contact.ball_ball.mu_r = c.mu_r;
    cfg.seed = c.seed;
    cfg.loading.shear_rate = c.rate;
    fs::create_directories(dir / c.id);
    std::ofstream(dir / c.id / "config.toml") << dem::ringshear::to_toml(cfg);
    sum << c.id << ",complete," << c.peak_q << "," << 0.9 * c.peak_q << "\n";
  }
  return dir.string();
}

// The rows of a targets text, parsed by the project's own reader.
std::vector<calib::Target> parse(const std::string& text) {
  const fs::path p =
      fs::temp_directory_path() / ("ringshear_make_targets_" + std::to_string(::getpid())) / "t.csv";
  std::ofstream(p) << text;
  return calib::read_targets(p.string()).targets;
}

}  // namespace

TEST_CASE("calibrate targets: mean over replicates, sigma from their seed-to-seed spread",
          "[calibration][targets]") {
  // RF: 100, 110, 120 -> mean 110, sample sd 10; SP: 80, 84 -> mean 82, sd 2.828427
  const std::string dir = make_study("reps", {{"rf-s1", 0.35, 1, 100.0},
                                              {"rf-s2", 0.35, 2, 110.0},
                                              {"rf-s3", 0.35, 3, 120.0},
                                              {"sp-s1", 0.0, 1, 80.0},
                                              {"sp-s2", 0.0, 2, 84.0}});
  calib::MakeTargetsOptions o;
  o.study_dir = dir;
  o.metrics = {"peak_q_kPa"};
  o.sigma_from = dir;
  o.command = "calibrate targets --study reps --sigma-from reps";
  const std::string text = calib::make_targets(o);
  CHECK(text.find("sample sd over the replicates") != std::string::npos);
  const auto t = parse(text);
  REQUIRE(t.size() == 2);
  CHECK(t[0].c.specimen == calib::SpecimenKind::RF);
  CHECK(t[0].value == Approx(110.0).epsilon(1e-9));
  CHECK(t[0].sigma == Approx(10.0).epsilon(1e-3));
  CHECK(t[1].c.specimen == calib::SpecimenKind::SP);
  CHECK(t[1].value == Approx(82.0).epsilon(1e-9));
  CHECK(t[1].sigma == Approx(std::sqrt(8.0)).epsilon(1e-3));

  // the assumed sigma instead: 5 % of the mean
  o.sigma_from.clear();
  const auto a = parse(calib::make_targets(o));
  REQUIRE(a.size() == 2);
  CHECK(a[0].sigma == Approx(5.5).epsilon(1e-3));
}

TEST_CASE("calibrate targets: a case without replicates, or two cases with one label, are errors",
          "[calibration][targets]") {
  const std::string one = make_study("single", {{"rf-s1", 0.35, 1, 100.0}});
  calib::MakeTargetsOptions o;
  o.study_dir = one;
  o.metrics = {"peak_q_kPa"};
  o.sigma_from = one;
  CHECK_THROWS_WITH(calib::make_targets(o),
                    Catch::Contains("1 complete replicate(s)") && Catch::Contains("needs at least 2"));
  // two RF cases at the same stress and rate that differ in mu_r, not only in the seed
  const std::string mixed = make_study("mixed", {{"a", 0.35, 1, 100.0}, {"b", 0.5, 1, 120.0}});
  o.study_dir = mixed;
  o.sigma_from.clear();
  CHECK_THROWS_WITH(calib::make_targets(o), Catch::Contains("differ in more than case.seed"));
}
