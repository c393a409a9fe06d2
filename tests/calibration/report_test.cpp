// The calibration report on a synthetic calibration directory with known numbers: two free parameters
// (mu, mu_r), two targets in two cases (HR-200-RF peak q, HR-200-SP residual q), hand-written result
// tables and a tiny time series per case.
#include "calibration/report.hpp"

#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "calibration/compare.hpp"
#include "calibration/report_sections.hpp"
#include "dem/common/gnuplot.hpp"
#include "dem/ringshear/provenance.hpp"
#include "study/plots.hpp"

namespace fs = std::filesystem;

namespace {

void put(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path temp_root(const std::string& tag) {
  return fs::temp_directory_path() /
         ("ringshear_calib_report_test_" + std::to_string(::getpid()) + "_" + tag);
}

// q rises linearly to `peak` at 2 % shear strain, then falls linearly to `residual` at 5 %.
std::string timeseries(double peak, double residual) {
  std::string o = "time_s,shear_strain,vol_strain,sigma_n_kPa,tau_bottom_kPa,q_kPa\n";
  for (int k = 0; k <= 10; ++k) {
    const double g = 0.005 * k;
    const double q =
        g <= 0.02 ? 10.0 + (peak - 10.0) * g / 0.02 : peak + (residual - peak) * (g - 0.02) / 0.03;
    o += std::to_string(0.01 * k) + "," + std::to_string(g) + "," + std::to_string(0.1 * g) + ",200," +
         std::to_string(0.5 * q) + "," + std::to_string(q) + "\n";
  }
  return o;
}

void put_case(const fs::path& dir, const std::string& id, double peak, double residual) {
  put(dir / "cases" / id / "timeseries.csv", timeseries(peak, residual));
  put(dir / "cases" / id / "status.csv", "key,value\nstatus,complete\nreason,\ncase_id," + id +
                                             "\nconfig_hash,hash-" + id +
                                             "\nspecimen_key,spec\ncommit,abc123\nshear_wall_s,4.5\n");
  put(dir / "cases" / id / "config.toml", "[output]\nresidual_strain_window = 0.02\n");
}

// The synthetic calibration directory (sensitivity = morris: every table present). Returns its path.
fs::path make_calibration(const fs::path& root) {
  fs::remove_all(root);
  const fs::path dir = root / "runs" / "calibration-synth";
  const fs::path targets = root / "targets" / "synth.csv";
  put(targets,
      "# Targets made by hand for the report test, not measurements\n"
      "# sigma = 4 % of the value\n"
      "normalized_stress_kPa,shear_rate_deg_per_s,specimen,metric,value,sigma,source\n"
      "200,52.8,RF,peak_q_kPa,50,2,\"lab sheet 7, test 3\"\n"
      "200,52.8,SP,residual_q_kPa,30,1.5,simulated reference run\n");
  put(dir / "calibration.csv",
      "key,value\nname,synth\ncommand,calibrate --target " + targets.string() +
          " --base sweeps/synth_base.toml --sensitivity "
          "morris\ncommit,abc123def456\ncreated,2026-01-02T03:04:05Z\n"
          "targets_file," +
          targets.string() +
          "\nbase_file,sweeps/synth_base.toml\nconfig_file,\nalgorithm,bobyqa\nmax_evaluations,20\nstarts,1\n"
          "xtol,0.010000\ninitial_step,0.250000\nsensitivity,morris\nreplicates,3\nfd_step,0.100000\n"
          "morris_trajectories,10\nmorris_levels,4\npacking,deposit\nset,case.seed=3\n"
          "note,\"common random numbers: every specimen is prepared at the base friction, so all parameter "
          "sets shear the same packings\"\nnote,second note\n");
  put(dir / "evaluations.csv",
      "eval,purpose,seed_offset,contact.ball_ball.mu,contact.ball_ball.mu_r,J,status,simulations,cached,wall_"
      "s,"
      "HR-200-RF:peak_q_kPa,HR-200-SP:residual_q_kPa\n"
      "1,start,0,0.3,0.05,20,ok,2,0,5.0,45,25\n"
      "2,optimise,0,0.4,0.1,8,ok,2,0,5.0,47,26\n"
      "3,optimise,0,0.55,0.25,1.25,ok,2,0,5.0,51,28.5\n"
      "4,optimise,0,0.6,0.3,3,ok,2,0,5.0,53,29\n"
      "5,optimise,0,0.7,0.35,1000000000000,failed,1,0,5.0,,\n"
      "6,noise,1,0.55,0.25,2,ok,2,0,5.0,51.5,29.1\n"
      "7,jacobian,0,0.63,0.25,1.6,ok,2,0,5.0,52,29.3\n");
  put(dir / "result.csv",
      "key,value\nJ_start,20\nJ_best,1.25\nbest_eval,3\ntermination,xtol reached\noptimiser_evaluations,4\n"
      "simulations,13\nwall_s,42.5\nstart_cases,HR-200-RF-aaaaaaaaaa;HR-200-SP-bbbbbbbbbb\n"
      "best_cases,HR-200-RF-cccccccccc;HR-200-SP-dddddddddd\n");
  put(dir / "parameters.csv",
      "key,name,lo,hi,start,best,std_error\ncontact.ball_ball.mu,mu,0.2,1,0.3,0.55,0.05\n"
      "contact.ball_ball.mu_r,mu_r,0,0.7,0.05,0.25,0.02\n");
  // residual columns left empty: the report computes them from target, sigma and simulated
  put(dir / "fit.csv",
      "line,case,metric,target,sigma,simulated,residual,normalised_residual,noise_sd\n"
      "5,HR-200-RF,peak_q_kPa,50,2,51,,,0.8\n"
      "6,HR-200-SP,residual_q_kPa,30,1.5,28.5,,,0.6\n");
  put(dir / "sensitivity.csv",
      "case,metric,parameter,dy_dp,normalised,step,step_over_noise,one_sided\n"
      "HR-200-RF,peak_q_kPa,mu,20,0.2157,0.08,2.5,0\n"
      "HR-200-RF,peak_q_kPa,mu_r,-30,-0.147,0.07,1.5,0\n"
      "HR-200-SP,residual_q_kPa,mu,12,0.2316,0.08,3.2,0\n"
      "HR-200-SP,residual_q_kPa,mu_r,0,0,0.07,0,1\n");
  put(dir / "correlation.csv", "parameter,mu,mu_r\nmu,1,-0.42\nmu_r,-0.42,1\n");
  put(dir / "morris.csv",
      "output,parameter,mu,mu_star,sigma,mu_star_se\nJ,mu,-12.5,40,20,6.3\nJ,mu_r,5,10,4,1.2\n"
      "HR-200-RF:peak_q_kPa,mu,15,15,1,0.3\nHR-200-RF:peak_q_kPa,mu_r,18,18,2,0.6\n"
      "HR-200-SP:residual_q_kPa,mu,12,12,0.1,0.04\nHR-200-SP:residual_q_kPa,mu_r,0,0,0,0\n");
  put(dir / "warnings.txt", "mu_r: the central-difference step 0.07 is noise-dominated\n\n");
  put_case(dir, "HR-200-RF-aaaaaaaaaa", 45, 40);
  put_case(dir, "HR-200-SP-bbbbbbbbbb", 28, 25);
  put_case(dir, "HR-200-RF-cccccccccc", 51, 45);
  put_case(dir, "HR-200-SP-dddddddddd", 33, 28.5);
  return dir;
}

std::vector<std::string> image_links(const std::string& report) {
  std::vector<std::string> links;
  const std::regex re(R"(!\[[^\]]*\]\(([^)]+)\))");
  for (auto it = std::sregex_iterator(report.begin(), report.end(), re); it != std::sregex_iterator(); ++it)
    links.push_back((*it)[1]);
  return links;
}

bool has(const std::string& md, const std::string& s) {
  return md.find(s) != std::string::npos;
}

// Writes the calibration report of dir as root/reports/calibration-synth.md (no figures) and returns its
// text.
std::string render(const fs::path& dir, const fs::path& root, std::string* warnings = nullptr) {
  ::setenv("RINGSHEAR_NO_GNUPLOT", "1", 1);
  const fs::path report = root / "reports" / "calibration-synth.md";
  calib::write_calibration_report(dir.string(), report.string(), warnings);
  ::unsetenv("RINGSHEAR_NO_GNUPLOT");
  return slurp(report);
}

// The text of a section: from its heading to the next "## ".
std::string section(const std::string& md, std::size_t i) {
  const std::string& h = calib::report_detail::section_headings()[i];
  const auto a = md.find("\n" + h + "\n");
  if (a == std::string::npos) return "";
  const auto b = md.find("\n## ", a + h.size() + 1);
  return md.substr(a, b == std::string::npos ? std::string::npos : b - a);
}

}  // namespace

TEST_CASE("calibration report: sections and numbers from a synthetic directory", "[report]") {
  ::setenv("RINGSHEAR_NO_GNUPLOT", "1", 1);
  const fs::path root = temp_root("full");
  const fs::path dir = make_calibration(root);
  const fs::path report = root / "reports" / "calibration-synth.md";
  std::string warnings;
  calib::write_calibration_report(dir.string(), report.string(), &warnings);
  ::unsetenv("RINGSHEAR_NO_GNUPLOT");
  REQUIRE(fs::exists(report));
  const std::string md = slurp(report);
  INFO(md);
  CHECK(md.rfind("# Calibration `synth`\n", 0) == 0);
  for (const auto& h : calib::report_detail::section_headings()) CHECK(has(md, "\n" + h + "\n"));

  // 1. summary
  const std::string s1 = section(md, 0);
  CHECK(has(s1, "sweeps/synth_base.toml"));
  CHECK(has(s1, "targets/synth.csv"));
  CHECK(has(s1, "`bobyqa`"));
  CHECK(has(s1, "7 evaluations were made (1 start, 4 optimise, 1 noise, 1 jacobian)"));
  CHECK(has(s1, "running 13 simulations"));
  CHECK(has(s1, "42.5 s"));
  CHECK(has(s1, "J went from 20 at the start to 1.25 at evaluation 3"));
  CHECK(has(s1, "termination: `xtol reached`"));
  CHECK(has(s1, "mu = 0.55 ± 0.05, mu_r = 0.25 ± 0.02"));
  // 2. objective: the history with the best so far; the failed evaluation
  const std::string s2 = section(md, 1);
  CHECK(has(s2, "| **3** (best) | optimise | 0.55 | 0.25 | 1.25 | 1.25 | ok |"));
  CHECK(has(s2, "| 4 | optimise | 0.6 | 0.3 | 3 | 1.25 | ok |"));
  CHECK(has(s2, "| 5 | optimise | 0.7 | 0.35 | failed | 1.25 | failed |"));
  CHECK(has(s2, "| optimise | 4 | 1 | 7 | 0 | 20 |"));
  // 3. parameters: relative error = std_error / best
  CHECK(has(md, "| mu | `contact.ball_ball.mu` | 0.2 | 1 | 0.3 | 0.55 | 0.05 | 9.09 % |"));
  CHECK(has(md, "| mu_r | `contact.ball_ball.mu_r` | 0 | 0.7 | 0.05 | 0.25 | 0.02 | 8 % |"));
  // 4. fit: residual = simulated - target, residual/sigma, computed by the report; their chi2 = J_best
  CHECK(has(md, "| 5 | HR-200-RF | peak_q_kPa | 50 ± 2 | 51 | 1 | 0.5 | 0.8 |"));
  CHECK(has(md, "| 6 | HR-200-SP | residual_q_kPa | 30 ± 1.5 | 28.5 | -1.5 | -1 | 0.6 |"));
  CHECK(has(md, "Σ (residual/σ)² = 1.25; J_best in result.csv = 1.25."));
  // 5. curves: one per target case, from the start and best cases
  const std::string s5 = section(md, 4);
  CHECK(has(s5, "| HR-200-RF | `HR-200-RF-aaaaaaaaaa` | `HR-200-RF-cccccccccc` | peak_q_kPa | none |"));
  CHECK(has(s5, "| HR-200-SP | `HR-200-SP-bbbbbbbbbb` | `HR-200-SP-dddddddddd` | residual_q_kPa | none |"));
  CHECK(has(s5, "case_HR-200-RF.svg"));
  CHECK(has(s5, "case_HR-200-SP.svg"));
  // 6. sensitivity: normalised matrix and the step/noise check
  const std::string s6 = section(md, 5);
  CHECK(has(s6, "| HR-200-RF:peak_q_kPa | 0.216 | -0.147 |"));
  CHECK(has(s6, "| HR-200-SP:residual_q_kPa | 0.232 | 0 |"));
  CHECK(has(s6, "| HR-200-RF:peak_q_kPa | mu_r | -30 | -0.147 | 0.07 | 1.5 (below 2) | no |"));
  CHECK(has(s6, "| HR-200-SP:residual_q_kPa | mu_r | 0 | 0 | 0.07 | 0 (below 2) | yes |"));
  CHECK(has(s6, "sensitivity.svg"));
  // 7. correlation and sigma_eff = sqrt(sigma^2 + noise^2): sqrt(4 + 0.64) = 2.154, sqrt(2.25 + 0.36) = 1.616
  const std::string s7 = section(md, 6);
  CHECK(has(s7, "| mu | 1 | -0.42 |"));
  CHECK(has(s7, "| mu_r | -0.42 | 1 |"));
  CHECK(has(s7, "| HR-200-RF:peak_q_kPa | 2 | 0.8 | 2.15 |"));
  CHECK(has(s7, "| HR-200-SP:residual_q_kPa | 1.5 | 0.6 | 1.62 |"));
  CHECK(has(s7, "(Jᵀ W J)⁻¹"));
  CHECK(has(s7, "σ_eff = √(σ_target² + sd_noise²)"));
  // 8. Morris
  const std::string s8 = section(md, 7);
  CHECK(has(s8, "| J | mu | 40 | -12.5 | 20 | 6.3 | 0.5 |"));
  CHECK(has(s8, "| HR-200-RF:peak_q_kPa | mu_r | 18 | 18 | 2 | 0.6 | 0.111 |"));
  CHECK(has(s8, "10 one-at-a-time trajectories on a 4-level grid"));
  // 9. warnings: the calibration's (warnings.txt) and the report's (figures not drawn)
  const std::string s9 = section(md, 8);
  CHECK(has(s9, "- mu_r: the central-difference step 0.07 is noise-dominated\n"));
  CHECK(has(s9, "figure objective.svg not drawn: figures disabled by RINGSHEAR_NO_GNUPLOT"));
  // 10. tolerances and notes
  const std::string s10 = section(md, 9);
  CHECK(has(s10, "xtol = 0.01 (1 % of each range)"));
  CHECK(has(s10, "initial_step = 0.25 (25 % of each range)"));
  CHECK(has(s10, "fd_step = 0.1 (10 % of each range)"));
  CHECK(has(s10, "from 3 replicate packings"));
  CHECK(has(s10, "packing = deposit (every parameter set starts from the same deposited bed"));
  CHECK(has(s10, "`mu` 3.2, `mu_r` 1.5 (below 2)"));
  CHECK(has(s10, "- common random numbers: every specimen is prepared at the base friction, so all"));
  CHECK(has(s10, "- second note\n"));
  // 11. provenance
  const std::string s11 = section(md, 10);
  CHECK(has(s11, "| calibration commit | `abc123def456` |"));
  CHECK(has(s11, "| created | 2026-01-02T03:04:05Z |"));
  CHECK(has(s11, std::string("| report generator commit | `") + dem::ringshear::git_commit() + "` |"));
  CHECK(has(s11, "| overrides (--set) | `case.seed=3` |"));
  CHECK(has(s11, "> Targets made by hand for the report test, not measurements"));
  CHECK(has(s11, "- lab sheet 7, test 3\n- simulated reference run\n"));
  CHECK(has(s11, "| best | `HR-200-SP-dddddddddd` | complete | `abc123` | `hash-HR-200-SP-dddddddddd` |"));
  CHECK(has(s11, "never edited by hand"));
  CHECK(has(s11, "made by `calibrate --target "));

  // no gnuplot: a warning per figure (objective, parameters, 2 cases, sensitivity, Morris), no links
  CHECK(image_links(md).empty());
  CHECK(std::count(warnings.begin(), warnings.end(), '\n') == 6);
  std::size_t n = 0;
  for (auto p = md.find("**Warning: figure"); p != std::string::npos; p = md.find("**Warning: figure", p + 1))
    ++n;
  CHECK(n == 6);
  fs::remove_all(root);
}

TEST_CASE("calibration report: sensitivity none says not computed", "[report]") {
  const fs::path root = temp_root("none");
  const fs::path dir = make_calibration(root);
  for (const char* f : {"sensitivity.csv", "correlation.csv", "morris.csv", "warnings.txt"})
    fs::remove(dir / f);
  std::string meta = slurp(dir / "calibration.csv");
  meta.replace(meta.find("sensitivity,morris"), 18, "sensitivity,none");
  put(dir / "calibration.csv", meta);
  std::string warnings;
  const std::string md = render(dir, root, &warnings);
  INFO(md);
  for (const auto& h : calib::report_detail::section_headings()) CHECK(has(md, "\n" + h + "\n"));
  CHECK(has(section(md, 5), "Not computed: the calibration ran with `sensitivity = none`"));
  CHECK(has(section(md, 6), "Not computed: the calibration ran with `sensitivity = none`"));
  CHECK(has(section(md, 7), "Not requested (`--sensitivity morris`)."));
  CHECK(has(section(md, 8), "has no warnings.txt"));
  CHECK(has(section(md, 9), "The step-over-noise check was not computed"));
  // the rest is still there
  CHECK(has(md, "| 5 | HR-200-RF | peak_q_kPa | 50 ± 2 | 51 | 1 | 0.5 | 0.8 |"));
  CHECK(warnings.find("sensitivity") == std::string::npos);  // none requested: nothing is missing
  fs::remove_all(root);
}

TEST_CASE("calibration report: a missing required file throws naming it", "[report]") {
  const fs::path root = temp_root("missing");
  for (const char* f : {"evaluations.csv", "calibration.csv", "result.csv"}) {
    const fs::path dir = make_calibration(root);
    fs::remove(dir / f);
    const fs::path report = root / "reports" / "calibration-synth.md";
    try {
      calib::write_calibration_report(dir.string(), report.string());
      FAIL("no exception without " << f);
    } catch (const std::runtime_error& e) {
      CHECK(std::string(e.what()).find(f) != std::string::npos);
    }
    CHECK(!fs::exists(report));
  }
  fs::remove_all(root);
}

TEST_CASE("calibration report: figures drawn by gnuplot", "[report]") {
  ::unsetenv("RINGSHEAR_NO_GNUPLOT");
  if (common::find_on_path("gnuplot").empty()) {
    WARN("gnuplot not on PATH: figure files not checked");
    return;
  }
  const fs::path root = temp_root("figures");
  const fs::path dir = make_calibration(root);
  const fs::path report = root / "reports" / "calibration-synth.md";
  std::string warnings;
  calib::write_calibration_report(dir.string(), report.string(), &warnings);
  const std::string md = slurp(report);
  INFO(warnings);
  CHECK(warnings.empty());
  const auto links = image_links(md);
  CHECK(links.size() == 6);
  for (const auto& l : links) {
    INFO(l);
    CHECK(fs::path(l).is_relative());
    CHECK(l.rfind("calibration-synth/", 0) == 0);
    const fs::path f = report.parent_path() / l;
    REQUIRE(fs::exists(f));
    const std::string svg = slurp(f);
    CHECK(svg.find("<svg") != std::string::npos);
    CHECK(svg.find("</svg>") != std::string::npos);
  }
  for (const char* f : {"objective.svg", "parameters.svg", "case_HR-200-RF.svg", "case_HR-200-SP.svg",
                        "sensitivity.svg", "morris.svg"})
    CHECK(fs::exists(report.parent_path() / "calibration-synth" / f));
  for (const auto& e : fs::directory_iterator(report.parent_path() / "calibration-synth"))
    CHECK((e.path().extension() == ".svg" || e.path().filename() == "parameters.csv" ||
           e.path().filename() == "fit.csv"));  // no temporary files left behind (the data beside them)
  fs::remove_all(root);
}

TEST_CASE("calibration report: a failing gnuplot becomes a warning per figure", "[report]") {
  ::unsetenv("RINGSHEAR_NO_GNUPLOT");
  const fs::path root = temp_root("brokengnuplot");
  const fs::path dir = make_calibration(root);
  const fs::path bin = root / "bin";
  put(bin / "gnuplot", "#!/bin/sh\necho 'fake gnuplot: broken' >&2\nexit 3\n");
  fs::permissions(bin / "gnuplot", fs::perms::owner_all);
  const std::string path = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("PATH", (bin.string() + ":" + path).c_str(), 1);
  const fs::path report = root / "reports" / "calibration-synth.md";
  std::string warnings;
  calib::write_calibration_report(dir.string(), report.string(), &warnings);
  ::setenv("PATH", path.c_str(), 1);
  const std::string md = slurp(report);
  CHECK(std::count(warnings.begin(), warnings.end(), '\n') == 6);
  CHECK(has(warnings, "figure sensitivity.svg not drawn: gnuplot failed (exit 3): fake gnuplot: broken"));
  CHECK(has(warnings, "figure objective.svg not drawn: gnuplot failed (exit 3): fake gnuplot: broken"));
  CHECK(image_links(md).empty());
  CHECK(has(section(md, 8), "- figure morris.svg not drawn: gnuplot failed (exit 3)"));
  // no temporary files left by a failed gnuplot: only the data the report copies beside it
  for (const auto& e : fs::directory_iterator(root / "reports" / "calibration-synth"))
    CHECK((e.path().filename() == "parameters.csv" || e.path().filename() == "fit.csv"));
  fs::remove_all(root);
}

TEST_CASE("evaluations.csv: one module writes and reads it", "[report]") {
  calib::EvaluationsTable t;
  t.free_keys = {"contact.ball_ball.mu", "contact.ball_ball.mu_r"};
  t.outputs = {"HR-200-RF:peak_q_kPa", "HR-200-SP:residual_q_kPa"};
  calib::EvaluationRow a;
  a.index = 1;
  a.purpose = "start";
  a.p = {0.3, 0.1};
  a.J = 20.0 / 3.0;
  a.status = "ok";
  a.simulations = 2;
  a.cached = 0;
  a.wall_s = 5.04;
  a.y = {45.25, 1.0 / 3.0};
  calib::EvaluationRow b = a;
  b.index = 2;
  b.purpose = "noise";
  b.seed_offset = 1;
  b.J = 1e12;
  b.status = "failed";
  b.y = {std::nan(""), 26.0};
  t.rows = {a, b};
  const std::string text = calib::evaluations_csv(t);
  CHECK(text ==
        "eval,purpose,seed_offset,contact.ball_ball.mu,contact.ball_ball.mu_r,J,status,simulations,cached,"
        "wall_s,"
        "HR-200-RF:peak_q_kPa,HR-200-SP:residual_q_kPa\n"
        "1,start,0,0.3,0.1,6.666666667,ok,2,0,5.0,45.25,0.3333333333\n"
        "2,noise,1,0.3,0.1,1e+12,failed,2,0,5.0,,26\n");
  const auto back = calib::parse_evaluations_csv(text);
  REQUIRE(back);
  CHECK(back->free_keys == t.free_keys);
  CHECK(back->outputs == t.outputs);
  REQUIRE(back->rows.size() == 2);
  CHECK(back->rows[1].purpose == "noise");
  CHECK(back->rows[1].seed_offset == 1);
  CHECK(std::isnan(back->rows[1].y[0]));
  CHECK(back->value(0, "contact.ball_ball.mu_r") == 0.1);  // toml_number: exact
  CHECK(std::isnan(back->value(0, "contact.ball_wall.mu")));
  CHECK(calib::evaluations_csv(*back) == text);
  CHECK_FALSE(calib::parse_evaluations_csv("eval,purpose,J\n1,start,3\n"));
}

TEST_CASE("calibration report: a recovery's truth, the criteria of issue #12, the data beside the report",
          "[report]") {
  ::setenv("RINGSHEAR_NO_GNUPLOT", "1", 1);
  const fs::path root = temp_root("truth");
  const fs::path dir = make_calibration(root);
  // this build's columns: value is the best point; mu recovered within 2 sigma (0.55 vs 0.5, sigma 0.05:
  // +1.00), mu_r not (0.25 vs 0.35, sigma 0.02: -5.00); sigma / range 6.25 % and 2.86 %
  put(dir / "parameters.csv",
      "key,name,value,std_error,truth,lo,hi,start\ncontact.ball_ball.mu,mu,0.55,0.05,0.5,0.2,1,0.3\n"
      "contact.ball_ball.mu_r,mu_r,0.25,0.02,0.35,0,0.7,0.05\n");
  const fs::path report = root / "reports" / "calibration-synth.md";
  calib::write_calibration_report(dir.string(), report.string(), nullptr);
  ::unsetenv("RINGSHEAR_NO_GNUPLOT");
  const std::string md = slurp(report);
  INFO(section(md, 2));
  CHECK(has(md,
            "| mu | `contact.ball_ball.mu` | 0.2 | 1 | 0.3 | 0.55 | 0.05 | 9.09 % | 6.2 % | 0.5 | +1.00 |"));
  CHECK(has(md, "| 0.35 | -5.00 |"));
  CHECK(has(md,
            "the truth within 2 standard errors of the best point: **no** (mu yes, mu_r no); each standard "
            "error at most 10 % of its range: **yes** (mu yes, mu_r yes)"));
  // parameters.csv and fit.csv copied beside the report, unchanged
  CHECK(slurp(root / "reports" / "calibration-synth" / "parameters.csv") == slurp(dir / "parameters.csv"));
  CHECK(slurp(root / "reports" / "calibration-synth" / "fit.csv") == slurp(dir / "fit.csv"));

  // the evaluation at the truth: its J against the best point's, and each target's value there
  CHECK_FALSE(has(md, "J at the truth"));  // not made: no sentence
  put(dir / "result.csv", slurp(dir / "result.csv") + "J_truth,0.75\ntruth_eval,8\n");
  put(dir / "fit.csv",
      "line,case,metric,target,sigma,simulated,residual,normalised_residual,noise_sd,simulated_at_truth\n"
      "5,HR-200-RF,peak_q_kPa,50,2,51,,,0.8,49\n"
      "6,HR-200-SP,residual_q_kPa,30,1.5,28.5,,,0.6,30.3\n");
  calib::write_calibration_report(dir.string(), report.string(), nullptr);
  const std::string md2 = slurp(report);
  CHECK(has(md2,
            "J at the truth, simulated on the fit's own packing (evaluation 8): 0.75; at the best point: "
            "1.25. The truth scores lower: the search stopped short"));
  // (49 - 50) / 2 = -0.5 and (30.3 - 30) / 1.5 = 0.2
  CHECK(has(md2, "| 5 | HR-200-RF | peak_q_kPa | 50 ± 2 | 51 | 1 | 0.5 | 0.8 | 49 | -0.5 |"));
  CHECK(has(md2, "| 6 | HR-200-SP | residual_q_kPa | 30 ± 1.5 | 28.5 | -1.5 | -1 | 0.6 | 30.3 | 0.2 |"));
  std::string res = slurp(dir / "result.csv");
  res.replace(res.find("J_truth,0.75"), 12, "J_truth,3");
  put(dir / "result.csv", res);
  calib::write_calibration_report(dir.string(), report.string(), nullptr);
  CHECK(has(slurp(report), "(evaluation 8): 3; at the best point: 1.25. The best point scores lower"));
  // a second replicate packing (J 2 and 4: sd 1.41): |3 - 1.25| is within twice it, the noise's miss
  put(dir / "evaluations.csv",
      slurp(dir / "evaluations.csv") + "8,noise,2,0.55,0.25,4,ok,2,0,5.0,50.5,28.9\n");
  calib::write_calibration_report(dir.string(), report.string(), nullptr);
  CHECK(has(slurp(report),
            "1.25. The two differ by less than twice the sd of J over the replicate packings of "
            "one point (1.41, 2 packings)"));

  // the check (another geometry at the best point): its J beside the search's, its values and residuals
  CHECK_FALSE(has(slurp(report), "**Check:**"));  // none made: no sentence
  put(dir / "calibration.csv", slurp(dir / "calibration.csv") + "check,cell.sector_deg=360\n");
  put(dir / "result.csv", slurp(dir / "result.csv") + "J_check,6.5\ncheck_eval,9\n");
  put(dir / "fit.csv",
      "line,case,metric,target,sigma,simulated,residual,normalised_residual,noise_sd,simulated_check\n"
      "5,HR-200-RF,peak_q_kPa,50,2,51,,,0.8,45\n"
      "6,HR-200-SP,residual_q_kPa,30,1.5,28.5,,,0.6,30.6\n");
  calib::write_calibration_report(dir.string(), report.string(), nullptr);
  const std::string md3 = slurp(report);
  CHECK(has(
      md3,
      "**Check:** the best point simulated once more with `cell.sector_deg=360` on top of the "
      "search's settings, on the same packings (evaluation 9): J = 6.5 there against 1.25 in the search"));
  // (45 - 50) / 2 = -2.5 and (30.6 - 30) / 1.5 = 0.4
  CHECK(has(md3, "| 5 | HR-200-RF | peak_q_kPa | 50 ± 2 | 51 | 1 | 0.5 | 0.8 | 45 | -2.5 |"));
  CHECK(has(md3, "| 6 | HR-200-SP | residual_q_kPa | 30 ± 1.5 | 28.5 | -1.5 | -1 | 0.6 | 30.6 | 0.4 |"));
  CHECK_FALSE(has(md3, "**Space mapping**"));
  // the space mapping: bias = check - search (45 - 51 = -6, 30.6 - 28.5 = 2.1), the shifted targets 56 and
  // 27.9, and the answer in the check geometry (49 and 30.3: residuals -0.5 and 0.2)
  put(dir / "result.csv", slurp(dir / "result.csv") + "J_mapped,0.29\nmapped_eval,10\n");
  put(dir / "fit.csv",
      "line,case,metric,target,sigma,simulated,residual,normalised_residual,noise_sd,simulated_check,bias,"
      "bias_sd,"
      "mapped_target,mapped_sigma,simulated_mapped\n"
      "5,HR-200-RF,peak_q_kPa,50,2,51,,,0.8,45,-6,1.13,56,2.5,49\n"
      "6,HR-200-SP,residual_q_kPa,30,1.5,28.5,,,0.6,30.6,2.1,0.85,27.9,1.8,30.3\n");
  calib::write_calibration_report(dir.string(), report.string(), nullptr);
  const std::string md4 = slurp(report);
  CHECK(has(md4, "simulated with `cell.sector_deg=360` (evaluation 10), is the answer: J = 0.29 there"));
  CHECK(has(md4, "| 5 | HR-200-RF | peak_q_kPa | 50 ± 2 | -6 ± 1.13 | 56 ± 2.5 | 49 | -0.5 |"));
  CHECK(has(md4, "| 6 | HR-200-SP | residual_q_kPa | 30 ± 1.5 | 2.1 ± 0.85 | 27.9 ± 1.8 | 30.3 | 0.2 |"));

  // a surrogate's posterior: the truth inside each 95 % credible interval (mu 0.5 in [0.4, 0.7]; mu_r 0.35
  // not in [0.1, 0.3]), and the posterior sd against 10 % of the range (0.06 of 0.8 yes, 0.1 of 0.7 no)
  std::string meta = slurp(dir / "calibration.csv");
  meta.replace(meta.find("algorithm,bobyqa"), 16, "algorithm,surrogate");
  put(dir / "calibration.csv", meta);
  put(dir / "posterior.csv",
      "name,surrogate_optimum,mean,sd,ci_lo,ci_hi,gauss_newton_std_error\nmu,0.55,0.55,0.06,0.4,0.7,0.05\n"
      "mu_r,0.25,0.2,0.1,0.1,0.3,0.02\n");
  put(dir / "posterior_samples.csv", "mu,mu_r\n0.5,0.2\n0.6,0.25\n");
  // what identifies what: the swings in sigma_eff (mu: 10 and 3, together 1/sqrt(109) = 9.6 % of the range
  // left open; mu_r: 1.5 and 0, 1/1.5 = 66.7 %, no target above 2)
  put(dir / "surrogate_identification.csv",
      "case,metric,parameter,swing,sigma_eff,swing_over_sigma\nHR-200-RF,peak_q_kPa,mu,20,2,10\n"
      "HR-200-RF,peak_q_kPa,mu_r,3,2,1.5\nHR-200-SP,residual_q_kPa,mu,4.5,1.5,3\n"
      "HR-200-SP,residual_q_kPa,mu_r,0,1.5,0\n");
  calib::write_calibration_report(dir.string(), report.string(), nullptr);
  const std::string ident = section(slurp(report), 5);
  CHECK(has(ident, "### What identifies what (the surrogate)"));
  CHECK(has(ident, "| HR-200-RF:peak_q_kPa | 10 | 1.5 (below 2) |"));
  CHECK(has(ident, "| all targets: fraction of the range left open | 9.6 % | 66.7 % |"));
  CHECK(has(ident, "- `mu`: HR-200-RF:peak_q_kPa (10), HR-200-SP:residual_q_kPa (3)"));
  CHECK(has(ident, "- `mu_r`: no target moves by 2 σ_eff across the range"));
  CHECK_FALSE(has(ident, "Morris screening of the surrogate"));  // an older file without the columns
  // with the Morris columns: mu* and sigma in sigma_eff (HR-200-RF peak q: 16 / 2 = 8 and 1 / 2 = 0.5 for
  // mu, 3 / 2 = 1.5 below 2 for mu_r)
  put(dir / "surrogate_identification.csv",
      "case,metric,parameter,swing,sigma_eff,swing_over_sigma,morris_mu_star,morris_sigma,morris_"
      "trajectories\n"
      "HR-200-RF,peak_q_kPa,mu,20,2,10,16,1,200\nHR-200-RF,peak_q_kPa,mu_r,3,2,1.5,3,0.4,200\n"
      "HR-200-SP,residual_q_kPa,mu,4.5,1.5,3,4.5,0.3,200\nHR-200-SP,residual_q_kPa,mu_r,0,1.5,0,0,0,200\n");
  calib::write_calibration_report(dir.string(), report.string(), nullptr);
  const std::string ident2 = section(slurp(report), 5);
  CHECK(has(ident2, "Morris screening of the surrogate's GP means over the whole box (200 trajectories"));
  CHECK(has(ident2, "| HR-200-RF:peak_q_kPa | 8 | 0.5 | 1.5 (below 2) | 0.2 |"));
  CHECK(has(ident2, "| HR-200-SP:residual_q_kPa | 3 | 0.2 | 0 (below 2) | 0 |"));
  CHECK(
      has(slurp(report),
          "By the surrogate's posterior instead (below): the truth inside the 95 % credible interval: **no** "
          "(mu yes, mu_r no); each posterior sd at most 10 % of its range: **no** (mu yes, mu_r no)."));
  fs::remove_all(root);
}

TEST_CASE("calibration report: the targets against reference targets of the same cases", "[report]") {
  const fs::path root = temp_root("reference");
  const fs::path dir = make_calibration(root);
  // the reference holds the RF target only (value 47 against the target's 50 +- 2)
  const fs::path ref = root / "targets" / "other_cell.csv";
  put(ref,
      "normal_stress_kPa,shear_rate_deg_per_s,specimen,metric,value,sigma,source\n"
      "200,52.8,RF,peak_q_kPa,47,2.5,the same model in another cell\n"
      "500,52.8,RF,peak_q_kPa,120,5,a case the calibration did not fit\n");
  put(dir / "calibration.csv", slurp(dir / "calibration.csv") + "reference_targets," + ref.string() + "\n");
  std::string warnings;
  const std::string md = render(dir, root, &warnings);
  INFO(md);
  const std::string fit = section(md, 3);
  CHECK(has(fit, "### The targets against `" + ref.string() + "`"));
  // (50 - 47) / 2 = 1.5 and (51 - 47) / 2 = 2, in the target's sigma
  CHECK(has(fit, "| HR-200-RF | peak_q_kPa | 50 ± 2 | 47 ± 2.5 | 1.5 | 2 |"));
  CHECK(has(fit, "| HR-200-SP | residual_q_kPa | 30 | — | — | — |"));
  // against the reference: 2^2 = 4; against the targets: ((51 - 50) / 2)^2 = 0.25, over 1 target
  CHECK(has(fit, "= 4 against the reference and 0.25 against the targets, over the 1 targets"));
  CHECK(warnings.find("reference") == std::string::npos);

  // a reference that cannot be read is a warning, and the section is left out
  put(ref, "not,a,targets,file\n");
  std::string w2;
  const std::string md2 = render(dir, root, &w2);
  CHECK(has(w2, "reference targets " + ref.string() + " could not be read"));
  CHECK_FALSE(has(md2, "### The targets against"));
  fs::remove_all(root);
}

TEST_CASE("calibrate compare: calibrations side by side, what each needed and how far from the truth",
          "[report][compare]") {
  const fs::path root = temp_root("compare");
  const fs::path a = make_calibration(root);
  // a synthetic recovery: mu 0.55 +- 0.05 (truth 0.5: +1.00, 6.2 % of the range 0.8), mu_r 0.25 +- 0.02
  // (truth 0.35: -5.00, 2.9 % of 0.7)
  put(a / "parameters.csv",
      "key,name,value,std_error,truth,lo,hi,start\ncontact.ball_ball.mu,mu,0.55,0.05,0.5,0.2,1,0.3\n"
      "contact.ball_ball.mu_r,mu_r,0.25,0.02,0.35,0,0.7,0.05\n");
  put(a / "result.csv", slurp(a / "result.csv") + "J_truth,0.75\ntruth_eval,8\n");
  const calib::ComparisonRow ra = calib::read_comparison_row(a.string());
  CHECK(ra.algorithm == "bobyqa");
  CHECK(ra.evaluations == 7);  // every row of evaluations.csv
  CHECK(ra.optimiser == 5);    // start + 4 optimise
  CHECK(ra.to_reach == 3);     // J 20, 8, then 1.25 <= J_best + 1
  CHECK(ra.simulations == 13);
  CHECK(ra.J_best == 1.25);
  CHECK(ra.J_truth == 0.75);
  // a second calibration that reaches the answer at once and recovers both parameters
  const fs::path b = root / "runs" / "calibration-b";
  fs::copy(a, b, fs::copy_options::recursive);
  std::string meta = slurp(b / "calibration.csv");
  meta.replace(meta.find("algorithm,bobyqa"), 16, "algorithm,surrogate");
  put(b / "calibration.csv", meta);
  put(b / "parameters.csv",
      "key,name,value,std_error,truth,lo,hi,start\ncontact.ball_ball.mu,mu,0.52,0.04,0.5,0.2,1,0.3\n"
      "contact.ball_ball.mu_r,mu_r,0.33,0.05,0.35,0,0.7,0.05\n");
  put(b / "evaluations.csv",
      "eval,purpose,seed_offset,contact.ball_ball.mu,contact.ball_ball.mu_r,J,status,simulations,cached,wall_"
      "s,"
      "HR-200-RF:peak_q_kPa,HR-200-SP:residual_q_kPa\n"
      "1,start,0,0.3,0.05,2.0,ok,2,0,5.0,45,25\n"
      "2,design,0,0.4,0.1,8,ok,2,0,5.0,47,26\n"
      "3,confirm,0,0.52,0.33,1.25,ok,2,0,5.0,51,28.5\n");
  const calib::ComparisonRow rb = calib::read_comparison_row(b.string());
  CHECK(rb.optimiser == 3);
  CHECK(rb.to_reach == 1);  // the start's J 2.0 is already within 1 of 1.25
  const std::string md = calib::comparison_markdown({ra, rb}, "calibrate compare A B");
  INFO(md);
  CHECK(has(md,
            "| bobyqa | 7 | 5 | 3 | 13 | 42.5 | 1.25 | 0.75 | 0.55 ± 0.05 | +1.00 | 6.2 % | 0.25 ± 0.02 | "
            "-5.00 | 2.9 % | no |"));
  CHECK(has(md,
            "| surrogate | 3 | 3 | 1 | 13 | 42.5 | 1.25 | 0.75 | 0.52 ± 0.04 | +0.50 | 5.0 % | 0.33 ± 0.05 | "
            "-0.40 | 7.1 % | yes |"));
  CHECK(has(md,
            "The truth within 2 standard errors with every standard error at most 10 % of its range: "
            "surrogate. Missed: bobyqa (mu_r at -5.00 SE)."));
  CHECK_FALSE(has(md, "**Warning:**"));  // same targets, same parameters
  CHECK(has(md, "Generated by `calibrate compare A B`"));
  // different targets files: said, since their J are not comparable
  meta.replace(meta.find("targets_file,"), 13, "targets_file,other-");
  put(b / "calibration.csv", meta);
  CHECK(has(calib::comparison_markdown({ra, calib::read_comparison_row(b.string())}, "x"),
            "**Warning:** the calibrations name different targets files"));
  CHECK_THROWS_WITH(calib::read_comparison_row((root / "nowhere").string()),
                    Catch::Contains("calibration.csv is missing"));
}
