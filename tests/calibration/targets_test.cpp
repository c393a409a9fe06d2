// Targets files: a good file reads back exactly; every malformed file fails with the line number and
// the reason, before anything runs (issue #5).
#include "calibration/targets.hpp"

#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "dem/common/toml_input.hpp"

namespace fs = std::filesystem;

namespace {
std::string write_file(const std::string& name, const std::string& body) {
  const fs::path dir = fs::temp_directory_path() / ("ringshear_targets_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << body;
  return path;
}
const char* kHeader = "normal_stress_kPa,shear_rate_deg_per_s,specimen,metric,value,sigma,source\n";
}  // namespace

TEST_CASE("a targets file reads back row by row", "[calibration][targets]") {
  const std::string path = write_file("good.csv", std::string("# comment line\n") + kHeader +
                                                      "200,52.8,RF,peak_q_kPa,95.1,4.8,\"lab, ring A\"\n"
                                                      "\n"
                                                      "500,5.28,SP,gamma_at_peak,0.012,0.002,digitised\n");
  const auto set = calib::read_targets(path);
  REQUIRE(set.targets.size() == 2);
  const auto& a = set.targets[0];
  CHECK(a.c.normal_stress_kPa == 200.0);
  CHECK(a.c.shear_rate_deg_per_s == 52.8);
  CHECK(a.c.specimen == calib::SpecimenKind::RF);
  CHECK(a.metric == "peak_q_kPa");
  CHECK(a.value == 95.1);
  CHECK(a.sigma == 4.8);
  CHECK(a.source == "lab, ring A");
  CHECK(a.line == 3);
  CHECK(a.c.label() == "HR-200-RF");
  const auto& b = set.targets[1];
  CHECK(b.metric == "gamma_at_peak_q");  // alias
  CHECK(b.line == 5);
  CHECK(b.c.label() == "LR-500-SP");
  CHECK(set.cases().size() == 2);
}

TEST_CASE("select_cases: the targets of the named cases, the others listed, bad labels are errors",
          "[calibration][targets]") {
  const std::string path = write_file("four.csv", std::string(kHeader) +
                                                      "200,52.8,RF,peak_q_kPa,95.1,4.8,\n"
                                                      "200,5.28,RF,peak_q_kPa,96.0,4.8,\n"
                                                      "200,52.8,SP,peak_q_kPa,70.0,3.0,\n"
                                                      "200,52.8,RF,residual_q_kPa,90.0,4.0,\n");
  const auto all = calib::read_targets(path);
  REQUIRE(all.cases().size() == 3);
  std::vector<std::string> left;
  const auto hr = calib::select_cases(all, {"HR-200-RF", "HR-200-SP"}, "cal.toml", 4, &left);
  REQUIRE(hr.targets.size() == 3);  // both HR-200-RF rows and the SP one, in file order
  CHECK(hr.targets[0].line == 2);
  CHECK(hr.targets[1].line == 4);
  CHECK(hr.targets[2].line == 5);
  CHECK(left == std::vector<std::string>{"LR-200-RF"});
  CHECK(calib::select_cases(all, {}, "x", 0, &left).targets.size() == 4);
  CHECK(left.empty());
  for (const auto& [labels, why] :
       {std::pair{std::vector<std::string>{"HR-500-RF"}, "(its cases: HR-200-RF, LR-200-RF, HR-200-SP)"},
        std::pair{std::vector<std::string>{"HR-200-RF", "HR-200-RF"}, "given twice"}}) {
    try {
      (void)calib::select_cases(all, labels, "cal.toml", 4);
      FAIL("accepted");
    } catch (const common::InputError& e) {
      INFO(e.what());
      CHECK(e.file == "cal.toml");
      CHECK(e.line == 4);
      CHECK(e.key == "cases");
      CHECK(std::string(e.what()).find(why) != std::string::npos);
    }
  }
}

TEST_CASE("weight instead of sigma: sigma = 1/sqrt(weight)", "[calibration][targets]") {
  const std::string path = write_file("weight.csv",
                                      "normal_stress_kPa,shear_rate_deg_per_s,specimen,metric,value,weight\n"
                                      "200,52.8,SP,residual_q_kPa,80,0.25\n");
  const auto set = calib::read_targets(path);
  REQUIRE(set.targets.size() == 1);
  CHECK(set.targets[0].sigma == Approx(2.0).epsilon(1e-15));
}

namespace {
struct Bad {
  const char* name;
  std::string body;
  int line;
  const char* key;
  const char* reason;
};
}  // namespace

TEST_CASE("malformed targets files name the line and the reason", "[calibration][targets]") {
  const std::string h = kHeader;
  const Bad bad[] = {
      {"unknown_metric", h + "200,52.8,RF,peak_q_kPa,95,4,\n200,52.8,RF,peak_qq_kPa,95,4,\n", 3, "metric",
       "did you mean 'peak_q_kPa'"},
      {"duplicate", h + "200,52.8,RF,peak_q_kPa,95,4,\n200,52.8,RF,peak_q_kPa,96,4,\n", 3, "metric",
       "already given on line 2"},
      {"bad_specimen", h + "200,52.8,XX,peak_q_kPa,95,4,\n", 2, "specimen", "not RF"},
      {"not_a_number", h + "200,52.8,RF,peak_q_kPa,9x5,4,\n", 2, "value", "not a finite number"},
      {"negative_sigma", h + "200,52.8,RF,peak_q_kPa,95,-4,\n", 2, "sigma", "must be > 0"},
      {"zero_stress", h + "0,52.8,RF,peak_q_kPa,95,4,\n", 2, "normal_stress_kPa", "must be > 0"},
      {"missing_value", h + "200,52.8,RF,peak_q_kPa,,4,\n", 2, "value", "missing value"},
      {"no_sigma", h + "200,52.8,RF,peak_q_kPa,95,,\n", 2, "sigma", "give sigma"},
      {"too_few_columns", h + "200,52.8,RF,peak_q_kPa\n", 2, "", "Too few columns in line 2"},
      {"missing_column", "normal_stress_kPa,specimen,metric,value,sigma\n200,RF,peak_q_kPa,95,4\n", 1,
       "shear_rate_deg_per_s", "lacks this column"},
      {"empty", h, 0, "", "no targets"},
  };
  for (const Bad& b : bad) {
    SECTION(b.name) {
      const std::string path = write_file(std::string(b.name) + ".csv", b.body);
      try {
        (void)calib::read_targets(path);
        FAIL("accepted " << b.name);
      } catch (const common::InputError& e) {
        INFO(e.what());
        CHECK(e.file == path);
        CHECK(e.line == b.line);
        CHECK(e.key == b.key);
        CHECK(std::string(e.what()).find(b.reason) != std::string::npos);
      }
    }
  }
}
