// Unit tests of the hardening of issue 14: names, printable messages, gnuplot strings, locks, stale
// temporary files, result checksums, damaged checkpoints, work estimates.
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "dem/checkpoint.hpp"
#include "dem/common/gnuplot.hpp"
#include "dem/common/names.hpp"
#include "dem/common/toml_input.hpp"
#include "dem/ringshear/cache_file.hpp"
#include "dem/ringshear/config_toml.hpp"
#include "dem/ringshear/plausibility.hpp"
#include "dem/ringshear/provenance.hpp"
#include "study/case_state.hpp"
#include "study/housekeeping.hpp"
#include "study/plots.hpp"

namespace fs = std::filesystem;

namespace {
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& tag) {
    path = fs::temp_directory_path() / ("ringshear_hardening_" + tag + "_" + std::to_string(::getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};
void put(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}
std::string get(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

TEST_CASE("names: [A-Za-z0-9._-], not empty, no '..', at most 100 characters", "[hardening]") {
  using common::name_problem;
  for (const char* ok : {"smoke", "LR-200-RF", "quick_hr", "R105.6-200-RF", "a.b", "x"})
    CHECK(name_problem(ok).empty());
  CHECK(name_problem("").find("must not be empty") != std::string::npos);
  CHECK(name_problem("..").find("must not contain \"..\"") != std::string::npos);
  CHECK(name_problem("a..b").find("..") != std::string::npos);
  CHECK(name_problem("a/b").find("contains '/'") != std::string::npos);
  CHECK(name_problem("a\nsystem('x')").find("contains \\x0A") != std::string::npos);
  CHECK(name_problem("a b").find("e.g. \"a_b\"") != std::string::npos);  // with a suggestion
  CHECK(name_problem(std::string(100, 'x')).empty());
  CHECK(name_problem(std::string(101, 'x')).find("101 characters") != std::string::npos);
  CHECK(common::name_problem(common::suggest_name("../x y")).empty());  // the suggestion is valid
}

TEST_CASE("messages: control characters and invalid UTF-8 are escaped, text is recognised", "[hardening]") {
  using common::is_text;
  using common::printable;
  CHECK(printable("a\nb\x1b[31m") == "a\\x0Ab\\x1B[31m");
  CHECK(printable("σ_n ≥ 0") == "σ_n ≥ 0");  // valid UTF-8 stays
  CHECK(printable(std::string("x\0y", 3)) == "x\\x00y");
  CHECK(printable("\xff\xfe") == "\\xFF\\xFE");
  CHECK(printable(std::string(50, 'a'), 10) == std::string(10, 'a') + "...");
  CHECK(is_text("[case]\nname = \"σ\"\r\n\tx = 1\n"));
  CHECK_FALSE(is_text(std::string("RSHRCKPT\0\1", 10)));
  CHECK_FALSE(is_text("ok \xc3"));  // truncated UTF-8 sequence
  // an InputError never carries raw control characters
  const common::InputError e("f.toml", 3, "case.name", "bad \"a\nb\"");
  CHECK(std::string(e.what()) == "f.toml:3: case.name: bad \"a\\x0Ab\"");
}

TEST_CASE("input files: not found, a directory, binary", "[hardening]") {
  TempDir d("files");
  auto message = [](const std::string& path) {
    try {
      (void)common::parse_file(path);
    } catch (const common::InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  CHECK(message((d.path / "nothere.toml").string()).find("not found") != std::string::npos);
  CHECK(message(d.path.string()).find("is a directory") != std::string::npos);
  put(d.path / "bin.toml", std::string("RSHRCKPT\0\x01\xff", 11));
  const std::string m = message((d.path / "bin.toml").string());
  CHECK(m.find("binary content") != std::string::npos);
  CHECK(m.find("RSHRCKPT") == std::string::npos);  // the content is not echoed
}

TEST_CASE("gnuplot strings: a line break cannot end a title and start a command", "[hardening]") {
  CHECK(common::gnuplot_quote("a'b") == "'a''b'");
  const std::string q = common::gnuplot_quote("x\nsystem(\"touch /tmp/pwned\")\r\x1b");
  CHECK(q.find('\n') == std::string::npos);
  CHECK(q.find('\r') == std::string::npos);
  CHECK(q == "'x system(\"touch /tmp/pwned\")  '");
  study::Figure f{
      "f.svg", "t\nsystem('id')", {study::Panel{"p\nq", "x\ny", "y", {}, "bottom right", "", ""}}};
  f.panels[0].curves.push_back(study::Curve{"c\nunset output", {0, 1}, {0, 1}});
  const std::string script = study::gnuplot_script(f, "out.svg");
  CHECK(script.find("\nsystem(") == std::string::npos);
  CHECK(script.find("\nunset output") == std::string::npos);
  CHECK(script.find("\nq'") == std::string::npos);
}

TEST_CASE("one process per folder: a second lock names the holder, the lock goes with its holder",
          "[hardening]") {
  TempDir d("lock");
  const std::string dir = (d.path / "study").string();
  {
    const study::DirLock first(dir);
    // a second lock (another open file description, as another process has) is refused at once
    try {
      const study::DirLock second(dir);
      FAIL("second lock taken");
    } catch (const study::FolderInUse& e) {
      const std::string m = e.what();
      CHECK(m.find("is in use by another process") != std::string::npos);
      CHECK(m.find("pid " + std::to_string(::getpid())) != std::string::npos);
      CHECK(m.find("since 20") != std::string::npos);
    }
    // and from a child process too
    const pid_t child = ::fork();
    if (child == 0) {
      try {
        const study::DirLock other(dir);
        std::_Exit(0);
      } catch (const study::FolderInUse&) {
        std::_Exit(3);
      } catch (...) {
        std::_Exit(4);
      }
    }
    int status = 0;
    ::waitpid(child, &status, 0);
    CHECK(WEXITSTATUS(status) == 3);
  }
  const study::DirLock again(dir);  // released with the first
}

TEST_CASE("stale temporary files of killed writes are removed, a live writer's are kept", "[hardening]") {
  TempDir d("tmp");
  fs::create_directories(d.path / "case");
  // a pid that is not running: a child that has exited
  const pid_t child = ::fork();
  if (child == 0) std::_Exit(0);
  ::waitpid(child, nullptr, 0);
  const auto dead = d.path / "case" / ("status.csv.tmp." + std::to_string(child));
  const auto live = d.path / "case" / ("status.csv.tmp." + std::to_string(::getpid()));
  const auto other = d.path / "case" / "notes.tmp.txt";
  put(dead, "x");
  put(live, "x");
  put(other, "x");
  std::vector<std::string> lines;
  const int n = study::remove_stale_temporaries(d.path.string(), 2, 0.0,
                                                [&](const std::string& s) { lines.push_back(s); });
  CHECK(n == 1);
  CHECK(!fs::exists(dead));
  CHECK(fs::exists(live));
  CHECK(fs::exists(other));
  REQUIRE(lines.size() == 1);
  CHECK(lines[0].find("interrupted write") != std::string::npos);
  // too young for the age limit: kept
  put(dead, "x");
  CHECK(study::remove_stale_temporaries(d.path.string(), 2, 3600.0, {}) == 0);
  CHECK(fs::exists(dead));
}

TEST_CASE("a finished case is trusted only while its outputs match their checksums", "[hardening]") {
  TempDir d("checksum");
  const auto dir = d.path / "LR-200";
  fs::create_directories(dir);
  const std::string series = "shear_strain,q\n0,1\n0.001,2\n", metrics = "peak_q_kPa\n2\n";
  put(dir / "timeseries.csv", series);
  put(dir / "metrics.csv", metrics);
  put(dir / "status.csv", "key,value\nstatus,complete\nconfig_hash,abc\ntimeseries_fnv1a," +
                              study::checksum_hex(series) + "\nmetrics_fnv1a," +
                              study::checksum_hex(metrics) + "\n");
  std::string why;
  CHECK(study::case_state(dir.string(), "abc", &why) == study::CaseState::complete);
  CHECK(study::case_state(dir.string(), "other", &why) == study::CaseState::pending);
  put(dir / "metrics.csv", "peak_q_kPa\n9\n");  // edited
  CHECK(study::case_state(dir.string(), "abc", &why) == study::CaseState::corrupt);
  CHECK(why.find("metrics.csv does not match its checksum") != std::string::npos);
  put(dir / "metrics.csv", metrics);
  put(dir / "timeseries.csv", series.substr(0, 20));  // truncated
  CHECK(study::case_state(dir.string(), "abc", &why) == study::CaseState::corrupt);
  CHECK(why.find("timeseries.csv") != std::string::npos);
  CHECK(study::case_state(dir.string(), "abc", &why, false) == study::CaseState::complete);  // metrics only
  put(dir / "timeseries.csv", "");                                                           // emptied
  CHECK(study::case_state(dir.string(), "abc", &why) == study::CaseState::corrupt);
  // an older build's status without checksums is trusted as before
  put(dir / "status.csv", "key,value\nstatus,complete\nconfig_hash,abc\n");
  CHECK(study::case_state(dir.string(), "abc", &why) == study::CaseState::complete);
  // made at this code's results version: trusted; at another: run again (pending), with the reason
  const std::string v = std::to_string(dem::ringshear::kResultsVersion);
  put(dir / "status.csv", "key,value\nstatus,complete\nconfig_hash,abc\nresults_version," + v + "\n");
  CHECK(study::case_state(dir.string(), "abc", &why) == study::CaseState::complete);
  put(dir / "status.csv", "key,value\nstatus,complete\nconfig_hash,abc\nresults_version," +
                              std::to_string(dem::ringshear::kResultsVersion + 1) + "\n");
  why.clear();
  CHECK(study::case_state(dir.string(), "abc", &why) == study::CaseState::pending);
  CHECK(why == "made at results version " + std::to_string(dem::ringshear::kResultsVersion + 1) +
                   ", this code is " + v);
}

TEST_CASE("a damaged checkpoint is moved aside with a warning instead of failing every rerun",
          "[hardening]") {
  TempDir d("ckpt");
  dem::World w;
  w.particles.add_sphere(dem::Vec3(0, 0, 0.01), 0.001, 2600.0);
  w.dt = 1e-6;
  const std::string path = (d.path / "x.specimen.ckpt").string();
  dem::save_checkpoint(path, w, "blob");
  const std::string good = get(path);
  std::vector<std::string> lines;
  dem::ringshear::Hooks h;
  h.log = [&](const std::string& s) { lines.push_back(s); };
  std::string user;
  REQUIRE(dem::ringshear::load_or_set_aside(path, "cached specimen", &user, h));
  CHECK(user == "blob");
  CHECK(lines.empty());
  struct Damage {
    const char* what;
    std::string bytes;
  };
  std::string flipped = good;
  flipped[flipped.size() / 2] ^= 0x40;
  const Damage damages[] = {{"truncated", good.substr(0, good.size() - 9)},
                            {"flipped byte", flipped},
                            {"bad magic", "XXXXXXXX" + good.substr(8)},
                            {"empty", ""}};
  for (const Damage& dmg : damages) {
    INFO(dmg.what);
    lines.clear();
    put(path, dmg.bytes);
    CHECK_FALSE(dem::ringshear::load_or_set_aside(path, "cached specimen", &user, h));
    CHECK(!fs::exists(path));
    CHECK(get(path + ".corrupt") == dmg.bytes);
    REQUIRE(lines.size() == 1);
    CHECK(lines[0].find("warning: cached specimen") != std::string::npos);
    CHECK(lines[0].find("moved aside to") != std::string::npos);
  }
  // a check of the contents that throws counts as damage too
  put(path, good);
  CHECK_FALSE(dem::ringshear::load_or_set_aside(
      path, "shear checkpoint", &user, h,
      [](dem::World&, const std::string&) { throw dem::DemError("wrong cell"); }));
  CHECK(lines.back().find("wrong cell") != std::string::npos);
  CHECK_FALSE(dem::ringshear::load_or_set_aside(path, "x", &user, h));  // not there: nothing to say
}

TEST_CASE("work estimate: the paper's full-scale low-rate case passes, absurd values do not", "[hardening]") {
  TempDir d("work");
  const std::string src = RINGSHEAR_SOURCE_DIR;
  const auto paper = dem::ringshear::read_config(src + "/sweeps/paper.toml");
  const auto e = dem::ringshear::estimate_work(paper);
  // DESIGN.md practical notes: dt ~ 1.5e-6 s from the wall stiffness, a low-rate shear to gamma 0.2 ~
  // 0.6-0.9 M steps; the shear dashpots' limit for a ball with 12 contacts (stable_timestep) is lower,
  // 1.22e-6 s (the root of lambda dt + omega^2 dt^2 / 2 = 2 with lambda = 40 c_s / m, omega^2 = 40 k_s / m)
  CHECK(e.dt == Approx(1.22e-6).epsilon(0.01));
  CHECK(e.shear_steps > 0.5e6);
  CHECK(e.shear_steps < 0.9e6);
  CHECK(e.particles == 12880);
  CHECK(e.particle_steps() < 1e-2 * 1e13);  // 100x below the limit
  // a slower rate (0.0528 deg/s, 100x the paper's steps) is still accepted
  CHECK_NOTHROW(dem::ringshear::read_config(
      src + "/sweeps/paper.toml", dem::ringshear::parse_overrides({"loading.shear_rate_deg_per_s=0.0528"})));
  auto message = [&](const std::string& set) {
    try {
      (void)dem::ringshear::read_config(src + "/sweeps/smoke.toml", dem::ringshear::parse_overrides({set}));
    } catch (const common::InputError& e2) {
      return std::string(e2.what());
    }
    return std::string("accepted");
  };
  CHECK(message("specimen.density_kg_per_m3=1e-30").find("2.39e-23 s") != std::string::npos);  // the estimate
  CHECK(message("loading.normal_stress_kPa=1e9").find("presses the balls") != std::string::npos);
  CHECK(message("output.checkpoint_strain=1e-12").find("1e+11 checkpoints") != std::string::npos);
  CHECK(message("loading.shear_strain_max=0.05").find("accepted") != std::string::npos);
  // the limit is overridable: RINGSHEAR_WORK_LIMIT raises it
  ::setenv("RINGSHEAR_WORK_LIMIT", "1e20", 1);
  CHECK(message("output.checkpoint_strain=1e-12") == "accepted");
  ::setenv("RINGSHEAR_WORK_LIMIT", "-1", 1);
  CHECK_THROWS_WITH(dem::ringshear::read_config(src + "/sweeps/smoke.toml"),
                    Catch::Contains("expected a positive factor"));
  ::unsetenv("RINGSHEAR_WORK_LIMIT");
}
