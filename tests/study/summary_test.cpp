// summary.csv through its one module (study/summary.hpp): every committed study table read and written back
// byte for byte (the runner wrote them by concatenation before the module existed), a hand-made table whose
// columns are in another order, and the errors that name a row.
#include "study/summary.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <stdexcept>
#include <string>

#include "dem/common/files.hpp"

namespace {
const std::string kSource = RINGSHEAR_SOURCE_DIR;
}

TEST_CASE("summary.csv: the committed study tables read and written back byte for byte", "[study][summary]") {
  for (const char* study : {"rate_sweep", "rate_sweep_sector", "sector_validation", "factors_sector"}) {
    const std::string path = kSource + "/reports/" + study + "/data/summary.csv";
    INFO(path);
    const std::string text = common::read_text(path);
    const study::Summary s = study::parse_summary_csv(text);
    CHECK_FALSE(s.rows.empty());
    CHECK(study::summary_csv(s) == text);
  }
  // one row checked field by field: rate_sweep_sector's first case
  const study::Summary s = study::read_summary(kSource + "/reports/factors_sector/data/summary.csv");
  REQUIRE(s.axes == std::vector<std::string>{"contact.ball_ball.mu_r", "loading.normal_stress_kPa",
                                             "loading.shear_rate_deg_per_s", "variant"});
  const study::SummaryRow& r = s.rows.front();
  CHECK(r.case_id == "HR-200");
  CHECK(r.status == dem::ringshear::RunStatus::complete);
  CHECK(r.axis("loading.shear_rate_deg_per_s") == "52.8");
  CHECK(r.axis("variant") == "base");
  CHECK(r.metric("peak_q_kPa") == 155.5743991);
  CHECK(r.config_hash == "bc2a9567159f5e31");
  CHECK(r.seed == 1);
}

TEST_CASE("summary.csv: columns by name, absent ones empty, errors name the row", "[study][summary]") {
  const std::string text =
      "case_id,status,reason,loading.normal_stress_kPa,peak_q_kPa,residual_q_kPa,wall_s,seed,dt_s\n"
      "A,complete,,200.0,143.5,nan,42.5,3,1.5e-06\n"
      "\"B,2\",failed,\"servo, 3 tries\",500.0,,,0.0,4,\n";
  const study::Summary s = study::parse_summary_csv(text);
  REQUIRE(s.axes == std::vector<std::string>{"loading.normal_stress_kPa"});
  REQUIRE(s.rows.size() == 2);
  CHECK(s.rows[0].metric("peak_q_kPa") == 143.5);
  CHECK(std::isnan(s.rows[0].metric("residual_q_kPa")));    // "nan": a metric without a value
  CHECK(std::isnan(s.rows[0].metric("final_vol_strain")));  // no such column
  CHECK(s.rows[0].text("residual_q_kPa") == "nan");         // written as it was
  CHECK(s.rows[0].text("final_vol_strain").empty());        // an absent metric is an empty cell
  CHECK(s.rows[0].text("wall_s") == "42.5");
  CHECK(s.rows[0].text("dt_s") == "1.5e-06");
  CHECK(s.rows[1].case_id == "B,2");
  CHECK(s.rows[1].reason == "servo, 3 tries");
  CHECK_FALSE(s.rows[1].metrics);
  CHECK(s.rows[1].text("dt_s").empty());
  CHECK_THROWS_WITH(s.rows[0].metric("peak_qq"), Catch::Contains("peak_qq"));

  // written in the module's column order, the quoted cells quoted again
  const std::string out = study::summary_csv(s);
  CHECK(out.rfind("case_id,status,reason,loading.normal_stress_kPa,peak_q_kPa,", 0) == 0);
  CHECK(out.find("\n\"B,2\",failed,\"servo, 3 tries\",500.0,") != std::string::npos);
  CHECK(study::summary_csv(study::parse_summary_csv(out)) == out);

  CHECK_THROWS_WITH(study::parse_summary_csv("case_id,status\nA,finished\n"),
                    Catch::Contains("row 2") && Catch::Contains("unknown status 'finished'"));
  CHECK_THROWS_WITH(study::parse_summary_csv("case_id,status\nA,complete,x\n"),
                    Catch::Contains("row 2 has 3 cells, the header 2"));
}
