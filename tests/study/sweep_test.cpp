// Sweep plans: expansion counts, case ids, override order, errors with file, line and key.
#include "study/sweep.hpp"

#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <map>

#include "dem/common/toml_input.hpp"

namespace fs = std::filesystem;

namespace {
std::string write(const std::string& name, const std::string& body) {
  const fs::path dir = fs::temp_directory_path() / ("ringshear_sweep_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string p = (dir / name).string();
  std::ofstream(p) << body;
  return p;
}
const std::string kBase = write("base.toml", "[case]\nname = \"b\"\nseed = 5\n");
}  // namespace

TEST_CASE("grid sweep over the paper's axes: 8 cases with paper ids, 4 specimens", "[study][sweep]") {
  const auto p = study::make_plan(write("grid.toml", R"([sweep]
name = "g"
base = "base.toml"
[sweep.axes]
"loading.shear_rate_deg_per_s" = [5.28, 52.8]
"loading.normal_stress_kPa" = [200, 500]
"contact.ball_ball.mu_r" = [0.0, 0.35]
)"));
  REQUIRE(p.cases.size() == 8u);
  std::set<std::string> ids, specimens;
  for (const auto& c : p.cases) {
    ids.insert(c.id);
    specimens.insert(c.specimen_key);
    CHECK(c.config.name == "g");
  }
  CHECK(ids == std::set<std::string>{"LR-200", "LR-500", "HR-200", "HR-500", "LR-200-RF", "LR-500-RF",
                                     "HR-200-RF", "HR-500-RF"});
  CHECK(specimens.size() == 4u);  // the rate does not change the specimen
  for (const auto& c : p.cases)
    if (c.id == "HR-500-RF") {
      CHECK(c.config.loading.shear_rate == Approx(52.8).epsilon(1e-15));
      CHECK(c.config.loading.normal_stress == Approx(5e5).epsilon(1e-15));
      CHECK(c.config.contact.ball_ball.mu_r == Approx(0.35).epsilon(1e-15));
    }
}

TEST_CASE("zip sweep, explicit cases, replicates and common settings", "[study][sweep]") {
  const auto p = study::make_plan(write("zip.toml", R"([sweep]
name = "z"
base = "base.toml"
mode = "zip"
replicates = 2
[sweep.set]
"loading.shear_strain_max" = 0.05
[sweep.axes]
"contact.ball_ball.mu" = [0.3, 0.5, 0.7]
"contact.ball_ball.mu_r" = [0.1, 0.2, 0.3]
[[sweep.case]]
id = "special"
set = { "contact.ball_ball.mu" = 0.9 }
)"));
  // (3 zipped + 1 explicit) x 2 replicates
  REQUIRE(p.cases.size() == 8u);
  CHECK(p.cases[0].id == "mu-0.3_mu_r-0.1-s5");
  CHECK(p.cases[1].id == "mu-0.3_mu_r-0.1-s6");
  CHECK(p.cases[1].config.seed == 6);
  CHECK(p.cases[4].config.contact.ball_ball.mu == Approx(0.7).epsilon(1e-15));
  CHECK(p.cases[4].config.contact.ball_ball.mu_r == Approx(0.3).epsilon(1e-15));
  CHECK(p.cases[6].id == "special-s5");
  for (const auto& c : p.cases) CHECK(c.config.loading.shear_strain_max == Approx(0.05).epsilon(1e-15));
  // the command line comes last and wins
  const auto q = study::make_plan(write("zip2.toml", R"([sweep]
base = "base.toml"
[sweep.axes]
"loading.normal_stress_kPa" = [100, 300]
)"),
                                  dem::ringshear::parse_overrides({"loading.shear_strain_max=0.07"}));
  REQUIRE(q.cases.size() == 2u);
  CHECK(q.name == "zip2");
  CHECK(q.cases[1].config.loading.shear_strain_max == Approx(0.07).epsilon(1e-15));
}

TEST_CASE("a plain case file is a one-case plan named after its [case] name", "[study][sweep]") {
  const auto p = study::make_plan(kBase);
  REQUIRE(p.cases.size() == 1u);
  CHECK(p.name == "b");
  CHECK(p.cases[0].id == "LR-200-RF");
}

TEST_CASE("sweep errors name the file, line and key before anything runs", "[study][sweep]") {
  struct Bad {
    const char* body;
    int line;
    const char* key;
    const char* contains;
  };
  const Bad bad[] = {
      {"[sweep]\nbase = \"base.toml\"\n[sweep.axes]\n\"loading.normal_stres_kPa\" = [200]\n", 4,
       "loading.normal_stres_kPa", "did you mean 'loading.normal_stress_kPa'"},
      {"[sweep]\nbase = \"base.toml\"\n[sweep.axes]\n\"loading.normal_stress_kPa\" = [200, -5]\n", 4,
       "loading.normal_stress_kPa", "must be > 0 (given as -5)"},
      {"[sweep]\nbase = \"base.toml\"\nmode = \"zip\"\n[sweep.axes]\n\"contact.ball_ball.mu\" = [0.1, 0.2]\n"
       "\"contact.ball_ball.mu_r\" = [0.1]\n",
       6, "contact.ball_ball.mu_r", "equal length"},
      {"[sweep]\nbase = \"nothere.toml\"\n", 2, "sweep.base", "no such file"},
      {"[sweep]\nbase = \"base.toml\"\nmodee = \"grid\"\n", 3, "sweep.modee", "did you mean 'sweep.mode'"},
      {"[sweep]\nbase = \"base.toml\"\n[loading]\nnormal_stress_kPa = 3\n", 3, "loading", "only [sweep]"},
      // a variant may not change an axis, nor restrict itself by a key that is not one
      {"[sweep]\nbase = \"base.toml\"\n[sweep.axes]\n\"contact.ball_ball.mu_r\" = [0.0, 0.35]\n"
       "[[sweep.variant]]\nid = \"v\"\nset = { \"contact.ball_ball.mu_r\" = 0.2 }\n",
       7, "contact.ball_ball.mu_r", "is a sweep axis"},
      {"[sweep]\nbase = \"base.toml\"\n[sweep.axes]\n\"contact.ball_ball.mu_r\" = [0.0, 0.35]\n"
       "[[sweep.variant]]\nid = \"v\"\nset = { \"contact.ball_ball.mu\" = 0.2 }\n"
       "where = { \"contact.ball_ball.mu\" = 0.5 }\n",
       8, "contact.ball_ball.mu", "sweep axes only"},
      {"[sweep]\nbase = \"base.toml\"\n[sweep.axes]\n\"contact.ball_ball.mu_r\" = [0.0]\n"
       "[[sweep.variant]]\nid = \"base\"\nset = { \"contact.ball_ball.mu\" = 0.2 }\n",
       6, "sweep.variant[0].id", "names the cases without a variant"},
  };
  int k = 0;
  for (const Bad& b : bad) {
    const std::string path = write("bad" + std::to_string(k++) + ".toml", b.body);
    INFO(b.body);
    try {
      (void)study::make_plan(path);
      FAIL("accepted");
    } catch (const common::InputError& e) {
      INFO(e.what());
      CHECK(e.file == path);
      CHECK(e.line == b.line);
      CHECK(e.key == b.key);
      CHECK(std::string(e.what()).find(b.contains) != std::string::npos);
    }
  }
}

TEST_CASE("variants: every axis combination again with some keys changed, optionally where axes match",
          "[study][sweep]") {
  const auto p = study::make_plan(write("variants.toml", R"([sweep]
base = "base.toml"
[sweep.set]
"loading.normal_stress_kPa" = 200
[sweep.axes]
"loading.shear_rate_deg_per_s" = [52.8, 5.28]
"contact.ball_ball.mu_r" = [0.0, 0.35]
[[sweep.variant]]
id = "slip"
set = { "contact.dashpot_mode" = "slip" }
[[sweep.variant]]
id = "rr"
set = { "preparation.deposit_ball_ball_mu_r" = 0.35 }
where = { "contact.ball_ball.mu_r" = 0.35 }
)"));
  // 4 combinations x (base + slip) + rr on the 2 with mu_r 0.35
  REQUIRE(p.cases.size() == 10u);
  CHECK(p.axes.back() == study::kVariantAxis);
  std::map<std::string, const study::Case*> by_id;
  for (const auto& c : p.cases) by_id[c.id] = &c;
  for (const char* id : {"HR-200", "HR-200.slip", "HR-200-RF", "HR-200-RF.slip", "HR-200-RF.rr", "LR-200",
                         "LR-200.slip", "LR-200-RF", "LR-200-RF.slip", "LR-200-RF.rr"})
    CHECK(by_id.count(id) == 1);
  auto variant_of = [](const study::Case& c) {
    for (const auto& [k, v] : c.axis_values)
      if (k == study::kVariantAxis) return v;
    return std::string("(none)");
  };
  CHECK(variant_of(*by_id["HR-200"]) == "base");
  CHECK(variant_of(*by_id["LR-200-RF.rr"]) == "rr");
  // the variant's keys on top of the combination's, nothing else changed
  const auto& slip = by_id["LR-200-RF.slip"]->config;
  CHECK(slip.contact.dashpot_mode == dem::DashpotMode::slip);
  CHECK(slip.contact.ball_ball.mu_r == 0.35);
  CHECK(slip.loading.shear_rate == 5.28);
  CHECK(by_id["LR-200-RF"]->config.contact.dashpot_mode == dem::DashpotMode::full);
  CHECK(by_id["LR-200-RF.rr"]->config.preparation.deposit_ball_ball_mu_r == 0.35);
  CHECK(!by_id["LR-200-RF"]->config.preparation.deposit_ball_ball_mu_r);
  // a base case is the same case as without variants (same configuration hash)
  const auto plain = study::make_plan(write("novariants.toml", R"([sweep]
base = "base.toml"
[sweep.set]
"loading.normal_stress_kPa" = 200
[sweep.axes]
"loading.shear_rate_deg_per_s" = [52.8]
"contact.ball_ball.mu_r" = [0.35]
)"));
  REQUIRE(plain.cases.size() == 1u);
  CHECK(plain.cases[0].config_hash == by_id["HR-200-RF"]->config_hash);
  CHECK(plain.cases[0].config_hash != by_id["HR-200-RF.slip"]->config_hash);
}
