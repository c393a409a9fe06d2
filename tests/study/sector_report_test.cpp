// The report's sector section (study/report_sector.cpp) on a synthetic study with known means and
// spreads: a sector metric inside 2 x the noise of its difference from the full ring is within the band,
// one outside is not, and the cost ratio is the ratio of the mean wall times.
#include <catch2/catch.hpp>
#include <string>

#include "study/report_sections.hpp"

namespace {
study::CaseData make(double sector, int seed, double peak, double wall_s) {
  study::CaseData c;
  c.id = "HR-200-RF-" + std::to_string(static_cast<int>(sector)) + "-s" + std::to_string(seed);
  c.status = "complete";
  c.axes = {{"cell.sector_deg", std::to_string(sector)}, {"case.seed", std::to_string(seed)}};
  c.metrics["peak_q_kPa"] = peak;
  c.metrics["residual_q_kPa"] = 0.8 * peak;
  c.status_rec.prep_wall_s = 0.25 * wall_s;
  c.status_rec.shear_wall_s = 0.75 * wall_s;
  return c;
}
}  // namespace

TEST_CASE("sector report: each sector metric against the full ring's mean and noise", "[report][sector]") {
  study::StudyData s;
  s.axes = {"cell.sector_deg", "case.seed"};
  // full ring: peak q 100, 104 (mean 102, s 2.83); 60 degrees: 98, 101, 104 (mean 101, s 3): the band
  // 2 sqrt(2.83²/2 + 3²/3) = 5.29 holds the difference -1; 120 degrees: 110, 111, 112 (mean 111, s 1):
  // band 2 sqrt(4 + 1/3) = 4.16 < 9: outside
  s.cases = {make(360, 1, 100, 600), make(360, 2, 104, 600), make(60, 1, 98, 100),   make(60, 2, 101, 100),
             make(60, 3, 104, 100),  make(120, 1, 110, 200), make(120, 2, 111, 200), make(120, 3, 112, 200)};
  REQUIRE(study::detail::has_sector_axis(s));
  const std::string md = study::detail::section_sector(s);
  INFO(md);
  CHECK(md.find("| peak q [kPa] | 102 ± 2.8 | 101 ± 3 (-1.0 %); Δ -1 vs band 5.3: within band | "
                "111 ± 1 (+8.8 %); Δ 9 vs band 4.2: **outside band** |") != std::string::npos);
  CHECK(md.find("full ring 600 s; 60° sector 100 s (6× cheaper); 120° sector 200 s (3× cheaper)") !=
        std::string::npos);
}
