// The study report on a synthetic study directory whose trends are known by construction: three
// complete cases at 200 kPa (LR-200-RF, LR-200, HR-200) and a failed HR-500-RF. The time series are
// made-up curves; their metrics come from dem::ringshear::compute_metrics, as in a real run.
#include "study/report.hpp"

#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <tuple>

#include "dem/common/csv.hpp"
#include "dem/common/gnuplot.hpp"
#include "dem/ringshear/metrics.hpp"
#include "dem/ringshear/run_case.hpp"
#include "study/plots.hpp"
#include "study/trends.hpp"

namespace fs = std::filesystem;
using dem::ringshear::Sample;

namespace {

struct Shape {
  std::string id;
  double rate, sigma, mu_r;
  double q_peak, g_peak, q_res;  // q rises linearly from 20 kPa to the peak, then decays to q_res
  double eps_final, eps_power;   // eps_v = eps_final (gamma/0.1)^power: power 2 delays contraction
  double n_res, cn_res, scale;   // porosity 0.47 -> n_res and CN 4.6 -> cn_res over a gamma scale
};

std::vector<Sample> series(const Shape& s) {
  std::vector<Sample> out;
  for (int k = 0; k <= 100; ++k) {
    const double g = 0.001 * k;
    Sample x{};
    x.shear_strain = g;
    x.time_s = g / 0.1;
    x.theta_deg = 2.4 * g;
    x.q_kPa = g <= s.g_peak ? 20.0 + (s.q_peak - 20.0) * g / s.g_peak
                            : s.q_res + (s.q_peak - s.q_res) * std::exp(-(g - s.g_peak) / 0.01);
    x.vol_strain = s.eps_final * std::pow(g / 0.1, s.eps_power);
    x.height_mm = 21.0 * (1.0 - x.vol_strain);
    x.sigma_n_kPa = s.sigma * (1.0 + 0.02 * std::sin(100.0 * g));
    x.servo_error_kPa = x.sigma_n_kPa - s.sigma;
    x.tau_bottom_kPa = 0.5 * x.q_kPa;
    x.tau_top_kPa = 0.45 * x.q_kPa;
    x.tau_thetaz_kPa = 0.48 * x.q_kPa;
    x.tau_over_sigma = x.tau_bottom_kPa / x.sigma_n_kPa;
    x.porosity = 0.47 - (0.47 - s.n_res) * (1.0 - std::exp(-g / s.scale));
    x.porosity_rve = x.porosity + 0.01;
    x.cn = 4.6 - (4.6 - s.cn_res) * (1.0 - std::exp(-g / s.scale));
    x.cn_rve = x.cn - 0.1;
    x.cn_mech = x.cn + 0.2;
    x.p_kPa = 0.8 * s.sigma;
    x.inertial_number = s.rate == 5.28 ? 1.1e-6 : 1.1e-5;
    out.push_back(x);
  }
  return out;
}

// Numbers as the study writes them (%.10g).
std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

void put(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

std::string status_csv(const Shape& s, const std::string& status, const std::string& reason) {
  return "key,value\nstatus," + status + "\nreason," + reason + "\ncase_id," + s.id + "\nconfig_hash,hash-" +
         s.id + "\nspecimen_key,spec-" + std::to_string(static_cast<int>(s.sigma)) +
         "\ncommit,abc123\nthreads,2\ndt_s,1.5e-06\nparticles,1000\nprep_wall_s,12\nprep_height_mm,21.3\n"
         "prep_porosity_settled,0.45\nprep_porosity_nominal,0.536\nprep_sigma_n_kPa," +
         std::to_string(s.sigma) +
         "\nshear_wall_s,30\nshear_steps,60000\nus_per_particle_step,0.4\nlocal_damping_deposit,0\n"
         "local_damping_preparation,0.7\nlocal_damping_shear,0\n";
}

std::string config_toml(const Shape& s) {
  return "[case]\nname = \"synthetic\"\nseed = 1\n[contact]\nrolling_model = \"rrlinear\"\nstiffness_input = "
         "\"explicit\"\n[contact.ball_ball]\nmu_r = " +
         std::to_string(s.mu_r) + "\n[loading]\nnormal_stress_kPa = " + std::to_string(s.sigma) +
         "\nshear_rate_deg_per_s = " + std::to_string(s.rate) + "\n[output]\nresidual_strain_window = 0.05\n";
}

std::string profile_csv(const Shape& s) {
  std::string o = "shear_strain,z_mm,z_over_h,v_theta_mm_per_s,v_theta_over_wall,count\n";
  for (double g : {0.01, 0.05, 0.1})
    for (int i = 0; i < 12; ++i) {
      const double z = (i + 0.5) / 12.0, v = std::exp(-z / (s.rate == 5.28 ? 0.5 : 0.2));
      o += std::to_string(g) + "," + std::to_string(21.0 * z) + "," + std::to_string(z) + "," +
           std::to_string(40.0 * v) + "," + std::to_string(v) + ",80\n";
    }
  return o;
}

const char* kFailReason = "particle 12 left the cell at (0.1, 0.2, 0.3) m";

// Writes the study directory; returns its path.
fs::path make_study(const fs::path& root) {
  const std::vector<Shape> shapes{{"LR-200-RF", 5.28, 200, 0.35, 150, 0.01, 100, 0.010, 1, 0.46, 4.0, 0.02},
                                  {"LR-200", 5.28, 200, 0.0, 120, 0.01, 110, 0.015, 1, 0.44, 4.3, 0.02},
                                  {"HR-200", 52.8, 200, 0.0, 125, 0.03, 124, 0.015, 2, 0.44, 4.4, 0.04},
                                  {"HR-500-RF", 52.8, 500, 0.35, 0, 0, 0, 0, 0, 0, 0, 0}};
  const fs::path dir = root / "runs" / "synthetic";
  fs::remove_all(root);
  fs::create_directories(dir);
  const auto& names = dem::ringshear::metric_names();
  std::string summary =
      "case_id,status,reason,loading.shear_rate_deg_per_s,loading.normal_stress_kPa,"
      "contact.ball_ball.mu_r";
  for (const auto& n : names) summary += "," + n;
  summary += ",wall_s,config_hash,specimen_key,seed,dt_s,threads,commit\n";
  for (const Shape& s : shapes) {
    const fs::path cd = dir / s.id;
    fs::create_directories(cd);
    const bool failed = s.id == "HR-500-RF";
    std::string row = s.id + (failed ? ",failed,\"" + std::string(kFailReason) + "\"" : ",complete,") + "," +
                      num(s.rate) + "," + num(s.sigma) + "," + num(s.mu_r);
    put(cd / "status.csv", status_csv(s, failed ? "failed" : "complete", failed ? kFailReason : ""));
    if (s.id != "HR-200") put(cd / "config.toml", config_toml(s));  // HR-200: factors from the axes
    if (failed) {
      for (std::size_t k = 0; k < names.size(); ++k) row += ",";
    } else {
      const auto ts = series(s);
      const auto m = dem::ringshear::compute_metrics(ts, 0.05);
      m.visit_fields([&](const char*, const double& v, const char*) { row += "," + num(v); });
      put(cd / "timeseries.csv", dem::ringshear::series_csv(ts));
      put(cd / "metrics.csv", dem::ringshear::metrics_csv(m));
      put(cd / "profile.csv", profile_csv(s));
    }
    summary += row + ",42.5,hash-" + s.id + ",spec,1,1.5e-06,2,abc123\n";
  }
  put(dir / "summary.csv", summary);
  put(dir / "study.csv",
      "key,value\nname,synthetic\nsweep_file,sweeps/"
      "synthetic.toml\ncommit,abc123\ncreated,2024-05-01T12:00:00Z\n"
      "cases,4\naxes,loading.shear_rate_deg_per_s;loading.normal_stress_kPa;contact.ball_ball.mu_r\n");
  return dir;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The cells of the trend-table row whose statement cell is exactly `statement`.
std::vector<std::string> trend_row(const std::string& report, const std::string& statement) {
  std::istringstream in(report);
  std::string line;
  while (std::getline(in, line)) {
    if (line.find("| " + statement + " |") == std::string::npos) continue;
    std::vector<std::string> cells;
    std::size_t pos = 1;
    while (pos < line.size()) {
      const std::size_t next = line.find(" |", pos);
      if (next == std::string::npos) break;
      cells.push_back(line.substr(pos + 1, next - pos - 1));
      pos = next + 2;
    }
    return cells;  // #, statement, verdict, numbers, rule
  }
  return {};
}

std::string verdict(const std::string& report, const std::string& statement) {
  const auto cells = trend_row(report, statement);
  return cells.size() > 2 ? cells[2] : "(no row)";
}

std::vector<std::string> image_links(const std::string& report) {
  std::vector<std::string> links;
  const std::regex re(R"(!\[[^\]]*\]\(([^)]+)\))");
  for (auto it = std::sregex_iterator(report.begin(), report.end(), re); it != std::sregex_iterator(); ++it)
    links.push_back((*it)[1]);
  return links;
}

fs::path temp_root(const std::string& tag) {
  return fs::temp_directory_path() / ("ringshear_report_test_" + std::to_string(::getpid()) + "_" + tag);
}

}  // namespace

TEST_CASE("study report: sections, trend verdicts, figures and provenance", "[report]") {
  ::unsetenv("RINGSHEAR_NO_GNUPLOT");
  const fs::path root = temp_root("full");
  const fs::path dir = make_study(root);
  const fs::path report = root / "reports" / "synthetic.md";
  std::string warnings;
  study::write_study_report(dir.string(), report.string(), &warnings);
  REQUIRE(fs::exists(report));
  const std::string md = slurp(report);
  for (const auto& h : study::report_section_headings()) CHECK(md.find("\n" + h + "\n") != std::string::npos);
  CHECK(md.find("study report " + dir.string()) != std::string::npos);
  CHECK(md.find("study run sweeps/synthetic.toml") != std::string::npos);
  CHECK(md.find("do not edit") != std::string::npos);
  CHECK(md.find("contraction positive") != std::string::npos);

  // Built to agree: RF peak 150 > 120 kPa; LR peaks at 1 %; HR peak 125 within 10 % of 120 and later (3 %);
  // LR secant stiffer; LR drop (120-110)/120 vs HR (125-124)/125; all contract; HR eps_v ~ gamma^2 lags;
  // RF porosity 0.46 > 0.44 and CN 4.0 < 4.3; HR approaches porosity and CN over twice the gamma scale.
  for (const char* s :
       {"RF raises peak q at 200 kPa", "Rate changes peak q little", "LR peak q near 1 % γ",
        "LR peak τ near 1 % γ", "LR is stiffer than HR (q)", "LR is stiffer than HR (τ)",
        "LR drops more sharply after the peak than HR", "HR rises gradually: γ at peak q later for HR",
        "Specimens contract (final ε_v > 0)", "High rate delays contraction",
        "RF has higher residual porosity", "RF has lower residual CN", "High rate delays the porosity drop",
        "HR has slightly higher residual porosity"})
    CHECK(verdict(md, s) == "agrees");
  // Built to disagree: RF residual 100 < 110 kPa; RF final eps_v 0.010 < 0.015; HR CN above LR's.
  for (const char* s : {"RF raises residual q at 200 kPa", "RF contracts more", "HR has lower residual CN"})
    CHECK(verdict(md, s) == "disagrees");
  // The only 500 kPa case failed; there is no HR case with RF.
  for (const char* s : {"RF raises peak q at 500 kPa", "RF raises residual q at 500 kPa",
                        "500 kPa contracts more than 200 kPa", "500 kPa has lower porosity than 200 kPa",
                        "500 kPa has higher CN than 200 kPa", "The CN loss at high rate is larger with RF"})
    CHECK(verdict(md, s) == "not applicable");

  // The numbers behind a verdict, with case ids: peak q exactly as built.
  const auto peak = trend_row(md, "RF raises peak q at 200 kPa");
  REQUIRE(peak.size() == 5);
  CHECK(peak[3] == "LR-200-RF 150 vs LR-200 120 (+25.0 %)");
  CHECK(trend_row(md, "LR peak q near 1 % γ")[3] == "LR-200-RF γ_peak = 0.01; LR-200 γ_peak = 0.01");
  // Metrics table row: peak q 150 kPa at gamma 0.01.
  CHECK(md.find("| LR-200-RF | 5.28 | 200 | 0.35 | 150 | 0.01 |") != std::string::npos);
  // Provenance: the failed case and its reason (commas survive the quoted CSV cell).
  CHECK(md.find(std::string("`HR-500-RF`: failed — ") + kFailReason) != std::string::npos);
  CHECK(md.find("0 / 0.7 / 0") != std::string::npos);  // local damping deposit / preparation / shear

  const auto links = image_links(md);
  if (common::find_on_path("gnuplot").empty()) {
    WARN("gnuplot not on PATH: figure files not checked");
    CHECK(warnings.find("not drawn") != std::string::npos);
  } else {
    INFO(warnings);
    CHECK(warnings.empty());
    // fig3, fig4, tau at 200 kPa; a velocity-profile figure per complete case.
    CHECK(links.size() == 6);
    for (const auto& l : links) {
      INFO(l);
      CHECK(fs::path(l).is_relative());
      const fs::path f = report.parent_path() / l;
      REQUIRE(fs::exists(f));
      CHECK(f.extension() == ".svg");
      const std::string svg = slurp(f);
      CHECK(svg.find("<svg") != std::string::npos);
      CHECK(svg.find("</svg>") != std::string::npos);
    }
    CHECK(fs::exists(report.parent_path() / "synthetic" / "fig3_200kPa.svg"));
    // no temporary files left behind
    for (const auto& e : fs::directory_iterator(report.parent_path() / "synthetic"))
      CHECK(e.path().extension() == ".svg");
  }
  fs::remove_all(root);
}

TEST_CASE("study report without gnuplot: warnings, report still written", "[report]") {
  const fs::path root = temp_root("nognuplot");
  const fs::path dir = make_study(root);
  study::ReportOptions opt;
  SECTION("RINGSHEAR_NO_GNUPLOT=1") {
    ::setenv("RINGSHEAR_NO_GNUPLOT", "1", 1);
  }
  SECTION("ReportOptions::figures = false") {
    ::unsetenv("RINGSHEAR_NO_GNUPLOT");
    opt.figures = false;
  }
  const std::string path = std::getenv("PATH") ? std::getenv("PATH") : "";
  std::string expected = "disabled";
  SECTION("gnuplot on PATH fails") {
    ::unsetenv("RINGSHEAR_NO_GNUPLOT");
    const fs::path bin = root / "bin";
    fs::create_directories(bin);
    put(bin / "gnuplot", "#!/bin/sh\necho 'fake gnuplot: broken' >&2\nexit 3\n");
    fs::permissions(bin / "gnuplot", fs::perms::owner_all);
    ::setenv("PATH", (bin.string() + ":" + path).c_str(), 1);
    expected = "gnuplot failed (exit 3): fake gnuplot: broken";
  }
  const fs::path report = root / "reports" / "synthetic.md";
  std::string warnings;
  study::write_study_report(dir.string(), report.string(), opt, &warnings);
  ::unsetenv("RINGSHEAR_NO_GNUPLOT");
  ::setenv("PATH", path.c_str(), 1);
  CHECK(warnings.find(expected) != std::string::npos);
  REQUIRE(fs::exists(report));
  const std::string md = slurp(report);
  for (const auto& h : study::report_section_headings()) CHECK(md.find("\n" + h + "\n") != std::string::npos);
  CHECK(image_links(md).empty());
  // one warning line per figure (3 at 200 kPa, 3 velocity profiles), in the report and to the caller
  std::size_t n = 0;
  for (std::size_t p = md.find("**Warning: figure"); p != std::string::npos;
       p = md.find("**Warning: figure", p + 1))
    ++n;
  CHECK(n == 6);
  CHECK(std::count(warnings.begin(), warnings.end(), '\n') == 6);
  CHECK(warnings.find("not drawn") != std::string::npos);
  CHECK(verdict(md, "RF raises peak q at 200 kPa") == "agrees");
  CHECK(!fs::exists(root / "reports" / "synthetic" / "fig3_200kPa.svg"));
  if (fs::exists(root / "reports" / "synthetic"))  // no temporary files left by a failed gnuplot
    CHECK(fs::is_empty(root / "reports" / "synthetic"));
  fs::remove_all(root);
}

namespace {
// A study of replicates: the cases of each condition differ only in case.seed (ids <id>-s<seed>).
struct ReplicateStudy {
  study::StudyData s;
  ReplicateStudy() { s.axes = {"loading.normal_stress_kPa", "contact.ball_ball.mu_r", "case.seed"}; }
  void add(const std::string& id, double sigma, double mu_r, int seed, double peak) {
    study::CaseData c;
    c.id = id + "-s" + std::to_string(seed);
    c.status = "complete";
    c.rate_deg_s = 5.28;
    c.sigma_kPa = sigma;
    c.mu_r = mu_r;
    c.rf = mu_r > 0;
    c.axes = {{"loading.normal_stress_kPa", std::to_string(sigma)},
              {"contact.ball_ball.mu_r", std::to_string(mu_r)},
              {"case.seed", std::to_string(seed)}};
    c.metrics["peak_q_kPa"] = peak;
    s.cases.push_back(c);
  }
  study::TrendResult trend(const std::string& statement) const {
    const auto t = study::evaluate_trends(s);
    const auto it = std::find_if(t.begin(), t.end(), [&](const auto& r) { return r.statement == statement; });
    REQUIRE(it != t.end());
    return *it;
  }
};
}  // namespace

TEST_CASE("trend verdicts on replicates: a difference counts beyond 2 x its noise", "[report]") {
  ReplicateStudy r;
  // 200 kPa, three seeds each: RF 130 ± 4, SP 100 ± 3. Noise of the difference of the means:
  // sqrt(4²/3 + 3²/3) = 2.887; margin max(2 % of 100, 2 x 2.887) = 5.77 < 30: agrees.
  for (auto [seed, rf, sp] : {std::tuple{1, 126.0, 97.0}, {2, 130.0, 100.0}, {3, 134.0, 103.0}}) {
    r.add("RF", 200, 0.35, seed, rf);
    r.add("SP", 200, 0.0, seed, sp);
  }
  SECTION("beyond noise") {
    const auto t = r.trend("RF raises peak q at 200 kPa");
    CHECK(t.verdict == study::Verdict::agrees);
    CHECK(t.evidence == "RF 130 ± 4 (n = 3) vs SP 100 ± 3 (n = 3) (+30.0 %, noise 2.9)");
    const auto st = study::condition_stats(r.s, {"peak_q_kPa"});
    REQUIRE(st.size() == 2);
    CHECK(st[0].id == "RF");
    CHECK(st[0].seeds == 3);
    CHECK(st[0].mean[0] == Approx(130.0).epsilon(1e-14));
    CHECK(st[0].sd[0] == Approx(4.0).epsilon(1e-14));
  }
  SECTION("one seed at 500 kPa: the pooled noise of the replicated conditions") {
    // pooled s = sqrt((2 x 4² + 2 x 3²)/4) = 3.536; noise of the difference sqrt(2) x 3.536 = 5.0;
    // margin max(2 % of 250 = 5, 10) = 10: +8 is within noise, +12 agrees, -11 contradicts
    for (auto [rf, expect] : {std::pair{258.0, study::Verdict::within_noise},
                              {262.0, study::Verdict::agrees},
                              {239.0, study::Verdict::disagrees}}) {
      ReplicateStudy r2 = r;
      r2.add("RF", 500, 0.35, 1, rf);
      r2.add("SP", 500, 0.0, 1, 250.0);
      const auto t = r2.trend("RF raises peak q at 500 kPa");
      INFO(t.evidence);
      CHECK(t.verdict == expect);
      CHECK(t.evidence.find("noise 5") != std::string::npos);
    }
  }
}

TEST_CASE("trend verdicts: a seed-to-seed spread larger than the difference is within noise", "[report]") {
  // RF 130 and 95 over two seeds (s = 24.7), SP 100 and 100: the difference of the means 12.5 is below
  // 2 x sqrt(24.75²/2) = 35: within noise (a seed-by-seed comparison would call it mixed)
  ReplicateStudy r;
  r.add("RF", 200, 0.35, 1, 130);
  r.add("SP", 200, 0.0, 1, 100);
  r.add("RF", 200, 0.35, 2, 95);
  r.add("SP", 200, 0.0, 2, 100);
  const auto t = r.trend("RF raises peak q at 200 kPa");
  CHECK(t.verdict == study::Verdict::within_noise);
  CHECK(t.evidence == "RF 112.5 ± 25 (n = 2) vs SP 100 ± 0 (n = 2) (+12.5 %, noise 18, within noise)");
}

TEST_CASE("trend verdicts of single runs with the noise of another study's replicates", "[report]") {
  // the noise source: three conditions of three seeds, s = 8 (RF), 3 (SP), 10 (X):
  // pooled s = sqrt((2·64 + 2·9 + 2·100)/6) = 7.594
  ReplicateStudy noise;
  for (auto [seed, rf, sp, x] :
       {std::tuple{1, 122.0, 97.0, 90.0}, {2, 130.0, 100.0, 100.0}, {3, 138.0, 103.0, 110.0}}) {
    noise.add("RF", 200, 0.35, seed, rf);
    noise.add("SP", 200, 0.0, seed, sp);
    noise.add("X", 300, 0.35, seed, x);
  }
  auto find = [](const std::vector<study::TrendResult>& t) {
    const auto it = std::find_if(t.begin(), t.end(),
                                 [](const auto& r) { return r.statement == "RF raises peak q at 500 kPa"; });
    REQUIRE(it != t.end());
    return *it;
  };
  const study::NoiseSource source{&noise.s, "sector"};
  SECTION("a condition of the same id: its own sd") {
    // one seed per case; RF and SP take s 8 and 3 from the source's RF and SP: noise of the difference
    // sqrt(8² + 3²) = 8.544, margin 17.09: +19 agrees
    ReplicateStudy single;
    single.add("RF", 500, 0.35, 1, 269.0);
    single.add("SP", 500, 0.0, 1, 250.0);
    const auto alone = find(study::evaluate_trends(single.s));
    CHECK(alone.verdict == study::Verdict::agrees);
    CHECK(alone.rule.find("noise unknown") != std::string::npos);
    const auto with = find(study::evaluate_trends(single.s, {}, source));
    INFO(with.evidence);
    CHECK(with.verdict == study::Verdict::agrees);
    CHECK(with.evidence.find("noise 8.5") != std::string::npos);
    CHECK(with.rule.find("noise s from sector") != std::string::npos);
  }
  SECTION("no condition of that id: the source's pooled sd") {
    // sqrt(2) x 7.594 = 10.74, margin 21.48: the same +19 is within noise
    ReplicateStudy single;
    single.add("RF-b", 500, 0.35, 1, 269.0);
    single.add("SP-b", 500, 0.0, 1, 250.0);
    const auto with = find(study::evaluate_trends(single.s, {}, source));
    INFO(with.evidence);
    CHECK(with.verdict == study::Verdict::within_noise);
    CHECK(with.evidence.find("noise 11") != std::string::npos);
  }
  const auto sd = study::pooled_sd(noise.s, {"peak_q_kPa", "residual_q_kPa"});
  CHECK(sd[0] == Approx(std::sqrt(346.0 / 6.0)).epsilon(1e-14));
  CHECK(std::isnan(sd[1]));  // no values of that metric in the source
}

TEST_CASE("csv reader: quoted fields, CRLF, key,value with commas", "[report]") {
  const auto recs = common::parse_csv("a,b,c\r\n1,\"x, \"\"y\"\"\",\n\n");
  REQUIRE(recs.size() == 2);
  CHECK(recs[1] == std::vector<std::string>{"1", "x, \"y\"", ""});
  CHECK(std::isnan(common::parse_number("")));
  CHECK(std::isnan(common::parse_number("1.5x")));
  CHECK(common::parse_number(" 2.5e-3 ") == 2.5e-3);
  const fs::path p = temp_root("kv.csv");
  put(p, "key,value\nreason,a, b, c\nstatus,failed\n");
  const auto kv = common::read_key_values(p.string());
  CHECK(kv.get("reason") == "a, b, c");
  CHECK(kv.get("status") == "failed");
  fs::remove(p);
}

namespace {
// A study with [[sweep.variant]]s: the four 200 kPa cases (RF contracting less than the ideal spheres,
// as in the full-scale runs), variant "rr" of the RF cases only (where mu_r = 0.35) that makes them
// contract more, and variant "same" of every case that changes nothing the trends see.
fs::path make_variant_study(const fs::path& root) {
  const std::vector<Shape> shapes{
      {"HR-200", 52.8, 200, 0.0, 125, 0.03, 124, 0.012, 2, 0.44, 4.4, 0.04},
      {"HR-200-RF", 52.8, 200, 0.35, 160, 0.03, 150, 0.004, 2, 0.46, 4.0, 0.04},
      {"LR-200", 5.28, 200, 0.0, 120, 0.01, 110, 0.015, 1, 0.44, 4.3, 0.02},
      {"LR-200-RF", 5.28, 200, 0.35, 150, 0.01, 100, 0.005, 1, 0.46, 4.0, 0.02},
      {"HR-200-RF.rr", 52.8, 200, 0.35, 160, 0.03, 150, 0.020, 2, 0.46, 4.0, 0.04},
      {"LR-200-RF.rr", 5.28, 200, 0.35, 150, 0.01, 100, 0.025, 1, 0.46, 4.0, 0.02},
      {"HR-200.same", 52.8, 200, 0.0, 125, 0.03, 124, 0.012, 2, 0.44, 4.4, 0.04},
      {"HR-200-RF.same", 52.8, 200, 0.35, 160, 0.03, 150, 0.004, 2, 0.46, 4.0, 0.04},
      {"LR-200.same", 5.28, 200, 0.0, 120, 0.01, 110, 0.015, 1, 0.44, 4.3, 0.02},
      {"LR-200-RF.same", 5.28, 200, 0.35, 150, 0.01, 100, 0.005, 1, 0.46, 4.0, 0.02}};
  const std::vector<std::string> variant{"base", "base", "base", "base", "rr",
                                         "rr",   "same", "same", "same", "same"};
  const fs::path dir = root / "runs" / "variants";
  fs::remove_all(root);
  fs::create_directories(dir);
  const auto& names = dem::ringshear::metric_names();
  std::string summary =
      "case_id,status,reason,loading.shear_rate_deg_per_s,loading.normal_stress_kPa,contact.ball_ball.mu_r,"
      "variant";
  for (const auto& n : names) summary += "," + n;
  summary += ",wall_s,config_hash,specimen_key,seed,dt_s,threads,commit\n";
  for (std::size_t k = 0; k < shapes.size(); ++k) {
    const Shape& s = shapes[k];
    const std::string& v = variant[k];
    const fs::path cd = dir / s.id;
    fs::create_directories(cd);
    std::string row = s.id + ",complete,," + num(s.rate) + "," + num(s.sigma) + "," + num(s.mu_r) + "," + v;
    put(cd / "status.csv", status_csv(s, "complete", ""));
    std::string cfg = config_toml(s) + (v == "rr"     ? "[preparation]\ndeposit_ball_ball_mu_r = 0.35\n"
                                        : v == "same" ? "[numerics]\nskin_factor = 0.25\n"
                                                      : "");
    // a variant study named differently from the study its base cases came from: not a difference
    if (v != "base") cfg.replace(cfg.find("\"synthetic\""), 11, "\"variants\"");
    put(cd / "config.toml", cfg);
    const auto ts = series(s);
    const auto m = dem::ringshear::compute_metrics(ts, 0.05);
    m.visit_fields([&](const char*, const double& x, const char*) { row += "," + num(x); });
    put(cd / "timeseries.csv", dem::ringshear::series_csv(ts));
    put(cd / "metrics.csv", dem::ringshear::metrics_csv(m));
    put(cd / "profile.csv", profile_csv(s));
    summary += row + ",42.5,hash-" + s.id + ",spec,1,1.5e-06,2,abc123\n";
  }
  put(dir / "summary.csv", summary);
  put(dir / "study.csv",
      "key,value\nname,variants\nsweep_file,sweeps/variants.toml\ncommit,abc123\ncases,10\n"
      "axes,loading.shear_rate_deg_per_s;loading.normal_stress_kPa;contact.ball_ball.mu_r;variant\n");
  return dir;
}

// The cells of the last Markdown table row that starts with `first_cells` (the controlled experiments
// come after the trend table of section 8, whose rows start alike).
std::vector<std::string> row_with(const std::string& report, const std::string& first_cells) {
  std::istringstream in(report);
  std::string line;
  std::vector<std::string> last;
  while (std::getline(in, line)) {
    if (line.rfind(first_cells, 0) != 0) continue;
    std::vector<std::string> cells;
    std::size_t pos = 1;
    while (pos < line.size()) {
      const std::size_t next = line.find(" |", pos);
      if (next == std::string::npos) break;
      cells.push_back(line.substr(pos + 1, next - pos - 1));
      pos = next + 2;
    }
    last = cells;
  }
  return last;
}
}  // namespace

TEST_CASE("study report with variants: the base cases in the trends, each variant against them", "[report]") {
  ::setenv("RINGSHEAR_NO_GNUPLOT", "1", 1);
  const fs::path root = temp_root("variants");
  const fs::path dir = make_variant_study(root);
  const fs::path report = root / "reports" / "variants.md";
  std::string warnings;
  study::write_study_report(dir.string(), report.string(), &warnings);
  ::unsetenv("RINGSHEAR_NO_GNUPLOT");
  const std::string md = slurp(report);
  REQUIRE(md.find("\n## 10. Controlled experiments\n") != std::string::npos);
  // section 8 judges the base cases: RF contracts less there
  CHECK(verdict(md, "RF contracts more") == "disagrees");
  // what each variant changes, read from the config files
  const auto rr = row_with(md, "| `rr` | `");
  REQUIRE(rr.size() == 3);
  CHECK(rr[1].find("`preparation.deposit_ball_ball_mu_r` = 0.35 (unset in base)") != std::string::npos);
  CHECK(rr[2] == "HR-200-RF, LR-200-RF");
  CHECK(rr[1].find("case.name") == std::string::npos);
  CHECK(row_with(md, "| `same` | `")[1].find("`numerics.skin_factor` = 0.25") != std::string::npos);
  // the verdicts per variant: rr (RF cases changed, the ideal spheres from the base) reproduces the finding
  const auto v = row_with(md, "| 3 | RF contracts more |");
  REQUIRE(v.size() == 5);  // finding, statement, base, rr, same
  CHECK(v[2] == "disagrees");
  CHECK(v[3] == "**agrees**");
  CHECK(v[4] == "disagrees");
  CHECK(md.find("- 3 *RF contracts more*: base disagrees. Reproduced only with `rr` (agrees).") !=
        std::string::npos);
  // a finding the base reproduces and no variant changes
  CHECK(md.find("*RF raises peak q at 200 kPa*: base agrees. Reproduced under every tested factor.") !=
        std::string::npos);
  // the final eps_v per condition: rr's value and its difference from the base; the ideal spheres (not
  // in rr) marked as the base's; without replicates nothing is bold
  const auto eps = row_with(md, "| `rr` | (base) |");
  REQUIRE(eps.size() == 5);  // variant, HR-200, HR-200-RF, LR-200, LR-200-RF
  CHECK(eps[3] == "(base)");
  CHECK(eps[2].rfind("0.02 (+0.016", 0) == 0);
  CHECK(md.find("**0.0") == std::string::npos);
  if (std::getenv("KEEP_REPORT")) std::ofstream("/tmp/variants_report.md") << md;
  fs::remove_all(root);
}
