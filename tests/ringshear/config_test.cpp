// Malformed ring-shear configs: each must be rejected with an error that names the file, the line and
// the key (and, for unknown keys, the closest valid key), before anything runs.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "dem/common/toml_input.hpp"
#include "dem/ringshear/config_toml.hpp"

namespace fs = std::filesystem;
using dem::ringshear::read_config;

namespace {
std::string write_case(const std::string& name, const std::string& body) {
  const fs::path dir = fs::temp_directory_path() / ("ringshear_config_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / (name + ".toml")).string();
  std::ofstream(path) << body;
  return path;
}

struct Bad {
  const char* name;
  const char* body;
  int line;              // expected line (0: not checked, e.g. cross-field errors without a line)
  const char* key;       // expected full key in the message
  const char* contains;  // expected fragment of the reason
};

const Bad kBad[] = {
    {"unknown_key", "[loading]\nnormal_stres_kPa = 200\n", 2, "loading.normal_stres_kPa",
     "did you mean 'loading.normal_stress_kPa'"},
    {"unknown_section", "[laoding]\nnormal_stress_kPa = 200\n", 1, "laoding", "did you mean 'loading'"},
    {"negative_stiffness", "[contact.ball_ball]\nkn_N_per_m = -6.3e4\n", 2, "contact.ball_ball.kn_N_per_m",
     "must be > 0"},
    {"negative_friction", "[contact.ball_ball]\nmu = -0.1\n", 2, "contact.ball_ball.mu", "must be >= 0"},
    {"negative_rolling", "[contact.ball_ball]\nmu_r = -0.35\n", 2, "contact.ball_ball.mu_r", "must be >= 0"},
    {"zero_rate", "[loading]\nshear_rate_deg_per_s = 0\n", 2, "loading.shear_rate_deg_per_s", "must be > 0"},
    {"string_for_number", "[loading]\nnormal_stress_kPa = \"200\"\n", 2, "loading.normal_stress_kPa",
     "expected a number"},
    {"too_many_particles", "[specimen]\nparticles = 100000\n", 2, "specimen.particles", "cannot fit"},
    {"particle_wider_than_gap", "[cell]\ninner_diameter_mm = 140\n[specimen]\ndiameter_mm = 6\n", 4,
     "specimen.diameter_mm", "do not fit"},
    {"flange_taller_than_cell", "[cell]\nheight_mm = 25\nflange_height_mm = 12\n", 3, "cell.flange_height_mm",
     "taller"},
    {"inner_outside_outer", "[cell]\ninner_diameter_mm = 160\n", 2, "cell.inner_diameter_mm", "smaller than"},
    {"dt_above_limit", "[numerics]\ndt_s = 1e-4\n", 2, "numerics.dt_s", "stability limit"},
    {"damping_ratio_one", "[contact.ball_ball]\nbeta_n = 1.5\n", 2, "contact.ball_ball.beta_n", "<= 1"},
    {"bad_enum", "[contact]\nrolling_model = \"rr_linear\"\n", 2, "contact.rolling_model", "is not one of"},
    {"negative_stress", "[loading]\nnormal_stress_kPa = -200\n", 2, "loading.normal_stress_kPa",
     "must be > 0"},
    {"toml_syntax", "[loading\nnormal_stress_kPa = 200\n", 1, "", "TOML syntax error"},
    {"sample_longer_than_shear", "[loading]\nshear_strain_max = 0.01\n[output]\nsample_strain = 0.02\n", 4,
     "output.sample_strain", "smaller than"},
    {"integer_expected", "[specimen]\nparticles = 12.5\n", 2, "specimen.particles", "expected an integer"},
    {"table_expected", "loading = 5\n", 1, "loading", "expected a table"},
    {"rve_wider_than_gap", "[output]\nrve_radius_mm = 40\n", 2, "output.rve_radius_mm",
     "wider than the annulus"},
    {"sector_not_whole_pitches", "[cell]\nsector_deg = 50\n", 2, "cell.sector_deg",
     "allowed: 360, 180, 120, 60, 40, 20"},
    {"sector_not_dividing_ring", "[cell]\nflanges = 16\nsector_deg = 40\n", 3, "cell.sector_deg",
     "whole flange pitches (360/flanges = 22.5 deg)"},
    {"sector_too_narrow", "[cell]\nflanges = 36\nsector_deg = 10\ninner_diameter_mm = 40\n", 3,
     "cell.sector_deg", "too narrow at the inner cylinder"},
    {"sector_zero", "[cell]\nsector_deg = 0\n", 2, "cell.sector_deg", "must be > 0"},
};
}  // namespace

TEST_CASE("malformed ring-shear configs are rejected with file, line, key and reason",
          "[ringshear][config]") {
  for (const Bad& b : kBad) {
    INFO("case " << b.name);
    const std::string path = write_case(b.name, b.body);
    try {
      (void)read_config(path);
      FAIL("accepted a malformed config: " << b.name);
    } catch (const common::InputError& e) {
      const std::string msg = e.what();
      INFO("message: " << msg);
      CHECK(e.file == path);
      CHECK(msg.find(path) == 0);
      if (b.line > 0) CHECK(e.line == b.line);
      CHECK(e.key == b.key);
      CHECK(msg.find(b.contains) != std::string::npos);
    }
  }
}

TEST_CASE("command-line overrides are checked like file keys", "[ringshear][config]") {
  const std::string path = write_case("ok", "[loading]\nnormal_stress_kPa = 200\n");
  const auto c = read_config(path, dem::ringshear::parse_overrides({"loading.normal_stress_kPa=500",
                                                                    "loading.shear_rate_deg_per_s=52.8"}));
  CHECK(c.loading.normal_stress == Approx(5.0e5).epsilon(1e-15));
  CHECK(c.loading.shear_rate == Approx(52.8).epsilon(1e-15));
  try {
    (void)read_config(path, dem::ringshear::parse_overrides({"loading.shear_rate_deg_per_sec=52.8"}));
    FAIL("accepted an unknown override key");
  } catch (const common::InputError& e) {
    CHECK(std::string(e.what()).find("did you mean 'loading.shear_rate_deg_per_s'") != std::string::npos);
  }
  try {
    (void)read_config(path, dem::ringshear::parse_overrides({"loading.normal_stress_kPa=-5"}));
    FAIL("accepted a negative override");
  } catch (const common::InputError& e) {
    CHECK(std::string(e.what()).find("command line --set") == 0);
    CHECK(e.key == "loading.normal_stress_kPa");
  }
}

TEST_CASE("units are converted once: resolved config round-trips", "[ringshear][config]") {
  const std::string path =
      write_case("units", "[cell]\nouter_diameter_mm = 150\n[loading]\nnormal_stress_kPa = 200\n");
  const auto c = read_config(path);
  CHECK(c.cell.outer_radius == Approx(0.075).epsilon(1e-15));
  CHECK(c.loading.normal_stress == Approx(2.0e5).epsilon(1e-15));
  CHECK(c.annulus_area() == Approx(dem::kPi * (0.075 * 0.075 - 0.025 * 0.025)).epsilon(1e-15));
  const std::string again = write_case("units_resolved", dem::ringshear::to_toml(c));
  const auto c2 = read_config(again);
  CHECK(dem::ringshear::config_hash(c2) == dem::ringshear::config_hash(c));
  CHECK(dem::ringshear::to_toml(c2) == dem::ringshear::to_toml(c));
}

TEST_CASE("specimen keys ignore shear-only settings, deposit keys also mu_r and sigma_n",
          "[ringshear][config]") {
  const std::string path = write_case("keys", "");
  const auto base = read_config(path);
  const auto hr = read_config(path, dem::ringshear::parse_overrides({"loading.shear_rate_deg_per_s=52.8"}));
  const auto sp = read_config(path, dem::ringshear::parse_overrides({"contact.ball_ball.mu_r=0"}));
  const auto s500 = read_config(path, dem::ringshear::parse_overrides({"loading.normal_stress_kPa=500"}));
  CHECK(dem::ringshear::specimen_key(hr) == dem::ringshear::specimen_key(base));
  CHECK(dem::ringshear::config_hash(hr) != dem::ringshear::config_hash(base));
  CHECK(dem::ringshear::specimen_key(sp) != dem::ringshear::specimen_key(base));
  CHECK(dem::ringshear::deposit_key(sp) == dem::ringshear::deposit_key(base));
  CHECK(dem::ringshear::deposit_key(s500) == dem::ringshear::deposit_key(base));
  CHECK(dem::ringshear::specimen_key(s500) != dem::ringshear::specimen_key(base));
}

TEST_CASE("fixed preparation friction: a case shearing at other friction shares the specimen",
          "[ringshear][config]") {
  using dem::ringshear::parse_overrides;
  const std::string path = write_case("prep_friction", "");
  const auto base = read_config(path);  // Table 1: mu = 0.6, mu_r = 0.35
  // shears at mu = 0.4, mu_r = 0.1 but prepares at the base values
  const auto crn =
      read_config(path, parse_overrides({"contact.ball_ball.mu=0.4", "contact.ball_ball.mu_r=0.1",
                                         "preparation.ball_ball_mu=0.6", "preparation.ball_ball_mu_r=0.35"}));
  const auto own =
      read_config(path, parse_overrides({"contact.ball_ball.mu=0.4", "contact.ball_ball.mu_r=0.1"}));
  CHECK(dem::ringshear::specimen_key(crn) == dem::ringshear::specimen_key(base));
  CHECK(dem::ringshear::deposit_key(crn) == dem::ringshear::deposit_key(base));
  CHECK(dem::ringshear::config_hash(crn) != dem::ringshear::config_hash(base));
  CHECK(dem::ringshear::specimen_key(own) != dem::ringshear::specimen_key(base));
  const auto view = dem::ringshear::preparation_view(crn);
  CHECK(view.contact.ball_ball.mu == 0.6);
  CHECK(view.contact.ball_ball.mu_r == 0.35);
  CHECK(!view.preparation.ball_ball_mu);
  CHECK(crn.contact.ball_ball.mu == 0.4);
  // unset preparation friction is not written, so configs without it keep their hashes; set, it round-trips
  CHECK(dem::ringshear::to_toml(base).find("ball_ball_mu") == std::string::npos);
  const auto again = read_config(write_case("prep_friction_resolved", dem::ringshear::to_toml(crn)));
  CHECK(dem::ringshear::config_hash(again) == dem::ringshear::config_hash(crn));
  CHECK(again.preparation.ball_ball_mu == 0.6);
}

TEST_CASE("fixed deposit friction: the deposited bed is shared, the specimen is consolidated at the case's",
          "[ringshear][config]") {
  using dem::ringshear::parse_overrides;
  const std::string path = write_case("deposit_friction", "");
  const auto base = read_config(path);  // mu = 0.6
  const auto dep = read_config(
      path, parse_overrides({"contact.ball_ball.mu=0.4", "preparation.deposit_ball_ball_mu=0.6"}));
  CHECK(dem::ringshear::deposit_key(dep) == dem::ringshear::deposit_key(base));
  CHECK(dem::ringshear::specimen_key(dep) != dem::ringshear::specimen_key(base));
  CHECK(dem::ringshear::deposit_view(dep).contact.ball_ball.mu == 0.6);
  CHECK(dem::ringshear::preparation_view(dep).contact.ball_ball.mu == 0.4);
  // a deposit friction equal to the case's own changes nothing
  const auto same = read_config(path, parse_overrides({"preparation.deposit_ball_ball_mu=0.6"}));
  CHECK(dem::ringshear::specimen_key(same) == dem::ringshear::specimen_key(base));
}

TEST_CASE("typed access by key: the value to_toml writes, set like an override", "[ringshear][config]") {
  using namespace dem::ringshear;
  const std::string base_file = std::string(RINGSHEAR_SOURCE_DIR) + "/sweeps/smoke.toml";
  RingShearConfig c = read_config(base_file);
  c.preparation.ball_ball_mu = 0.3;  // one optional number set, the others unset
  const toml::table t = toml::parse(to_toml(c));
  int numbers = 0, set = 0;
  for (const std::string& key : valid_keys()) {
    INFO("key " << key);
    // the value through the TOML text, as the calibration read it before the typed access
    const auto dot = key.rfind('.');
    const toml::table* sec = t.at_path(key.substr(0, dot)).as_table();
    const toml::node* n = sec ? sec->get(key.substr(dot + 1)) : nullptr;
    const std::optional<double> via_toml = n ? n->value<double>() : std::nullopt;
    const std::optional<double> typed = config_number(c, key);
    REQUIRE(typed.has_value() == via_toml.has_value());
    if (!typed) continue;
    ++numbers;
    CHECK(std::memcmp(&*typed, &*via_toml, sizeof(double)) == 0);  // bit for bit
    // a changed value: the same config as the override key=value
    const bool integer = n->is_integer();
    const double v = integer ? *typed + 1.0 : (*typed == 0.0 ? 0.01 : *typed * 1.05);
    RingShearConfig by_override;
    try {
      by_override = read_config(
          base_file, {{"preparation.ball_ball_mu", "0.3"},
                      {key, integer ? std::to_string(static_cast<long long>(v)) : toml_number(v)}});
    } catch (const common::InputError&) {
      continue;  // not a valid change of this case (a cross-field check)
    }
    RingShearConfig typed_set = c;
    set_config_number(typed_set, key, v);
    CHECK(to_toml(typed_set) == to_toml(by_override));
    CHECK(config_hash(typed_set) == config_hash(by_override));
    ++set;
  }
  CHECK(numbers > 60);
  CHECK(set > 55);
  CHECK_FALSE(config_number(c, "contact.rolling_model"));
  CHECK_FALSE(config_number(c, "preparation.ball_wall_mu"));  // unset
  CHECK_FALSE(config_number(c, "loading.normal_stress"));
  CHECK_THROWS_AS(set_config_number(c, "loading.normal_stress", 1.0), common::InputError);
  CHECK_THROWS_AS(set_config_number(c, "contact.rolling_model", 1.0), common::InputError);
  CHECK_THROWS_AS(set_config_number(c, "contact.ball_ball.mu", -1.0), common::InputError);
  CHECK_THROWS_AS(set_config_number(c, "specimen.particles", 10.5), common::InputError);
  set_config_number(c, "loading.normal_stress_kPa", 500.0);
  CHECK(c.loading.normal_stress == 500e3);
  CHECK(*config_number(c, "loading.normal_stress_kPa") == 500.0);
}
