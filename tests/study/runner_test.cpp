// What run_study returns: each plan case as its directory records it (study::read_outcomes), so that the
// calibration's objective takes status and metrics from records instead of opening files. Checked on a
// hand-made study directory with one case in each state the objective must tell apart.
#include "study/runner.hpp"

#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "dem/common/files.hpp"
#include "dem/ringshear/case_record.hpp"

namespace fs = std::filesystem;
namespace rs = dem::ringshear;

namespace {

study::Case plan_case(const std::string& id, const std::string& hash) {
  study::Case c;
  c.id = id;
  c.config_hash = hash;
  return c;
}

void write_case(const std::string& dir, rs::RunStatus status, const std::string& hash, double peak,
                const std::string& reason = "") {
  rs::CaseRecord r;
  rs::CaseStatus st;
  st.status = status;
  st.reason = reason;
  st.config_hash = hash;
  r.status = st;
  if (status == rs::RunStatus::complete) {
    rs::Metrics m;
    m.peak_q_kPa = peak;
    r.metrics = m;
  }
  fs::create_directories(dir);
  rs::write_case_dir(dir, r);
}

}  // namespace

TEST_CASE("run_study's records: status and metrics of every plan case, in plan order", "[study][runner]") {
  const std::string root =
      (fs::temp_directory_path() / ("runner_test." + std::to_string(::getpid()))).string();
  fs::remove_all(root);
  study::Plan plan;
  plan.name = "records";
  plan.cases = {plan_case("done", "aaaa"),    plan_case("failed", "bbbb"), plan_case("stale", "cccc"),
                plan_case("missing", "dddd"), plan_case("broken", "eeee"), plan_case("running", "ffff")};
  const std::string dir = root + "/records";
  write_case(dir + "/done", rs::RunStatus::complete, "aaaa", 123.25);
  write_case(dir + "/failed", rs::RunStatus::failed, "bbbb", 0.0, "servo did not converge, 3 tries");
  write_case(dir + "/stale", rs::RunStatus::complete, "0000", 99.0);  // finished with another configuration
  write_case(dir + "/broken", rs::RunStatus::complete, "eeee", 1.0);
  // a metrics.csv that cannot be read (a directory in its place)
  fs::remove(dir + "/broken/metrics.csv");
  fs::create_directories(dir + "/broken/metrics.csv");
  write_case(dir + "/running", rs::RunStatus::running, "ffff", 0.0);
  // an older metrics.csv beside a case that runs again is not its result
  common::write_file_atomic(dir + "/running/metrics.csv", "peak_q_kPa\n7.5\n");

  const auto v = study::read_outcomes(plan, dir);
  REQUIRE(v.size() == plan.cases.size());
  for (std::size_t k = 0; k < v.size(); ++k) {
    CHECK(v[k].id == plan.cases[k].id);
    CHECK(v[k].dir == dir + "/" + plan.cases[k].id);
  }
  CHECK(v[0].complete());
  CHECK(v[0].state_text() == "complete");
  REQUIRE(v[0].record.metrics);
  CHECK(v[0].record.metrics->peak_q_kPa == 123.25);

  CHECK_FALSE(v[1].complete());
  CHECK(v[1].state_text() == "failed: servo did not converge, 3 tries");

  CHECK_FALSE(v[2].complete());
  CHECK(v[2].state_text() == "stale (finished with config 0000, the plan's is cccc)");

  CHECK_FALSE(v[3].complete());
  CHECK(v[3].state_text() == "missing");

  CHECK_FALSE(v[4].complete());
  CHECK(v[4].state_text().find(dir + "/broken/metrics.csv") != std::string::npos);

  CHECK_FALSE(v[5].complete());
  CHECK_FALSE(v[5].record.metrics);
  CHECK(v[5].state_text() == "running");
  fs::remove_all(root);
}

TEST_CASE("core budget: the machine's cores, or OMP_NUM_THREADS of them when set", "[study][runner]") {
  const char* old = std::getenv("OMP_NUM_THREADS");
  const std::string saved = old ? old : "";
  const int machine = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  unsetenv("OMP_NUM_THREADS");
  CHECK(study::core_budget() == machine);
  setenv("OMP_NUM_THREADS", "1", 1);
  CHECK(study::core_budget() == 1);
  setenv("OMP_NUM_THREADS", "1,3", 1);  // a nested list: its first level
  CHECK(study::core_budget() == 1);
  setenv("OMP_NUM_THREADS", "100000", 1);  // never more than the machine has
  CHECK(study::core_budget() == machine);
  setenv("OMP_NUM_THREADS", "zero", 1);  // not a number: ignored
  CHECK(study::core_budget() == machine);
  setenv("OMP_NUM_THREADS", "0", 1);
  CHECK(study::core_budget() == machine);
  if (old)
    setenv("OMP_NUM_THREADS", saved.c_str(), 1);
  else
    unsetenv("OMP_NUM_THREADS");
}
