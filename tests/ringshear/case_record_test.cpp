// status.csv through its one module (dem/ringshear/case_record.hpp): the text it writes, a round trip of
// every field, reasons with commas and quotes, files of older builds, and the generic by-key access.
#include "dem/ringshear/case_record.hpp"

#include <catch2/catch.hpp>
#include <cmath>

using dem::ringshear::CaseStatus;

TEST_CASE("case status: the file's text, field by field", "[ringshear][case_record]") {
  CaseStatus s;
  s.status = "complete";
  s.case_id = "HR-200-s1";
  s.config_hash = "bc2a9567159f5e31";
  s.threads = 2;
  s.dt_s = 1.219752378e-06;
  s.shear_steps = 154620;
  s.metrics_fnv1a = "42c8fa4628fafade";
  // set fields only, in schema order; the reason line is kept even when empty
  CHECK(dem::ringshear::status_csv(s) ==
        "key,value\nstatus,complete\nreason,\ncase_id,HR-200-s1\nconfig_hash,bc2a9567159f5e31\nthreads,2\n"
        "dt_s,1.219752378e-06\nshear_steps,154620\nmetrics_fnv1a,42c8fa4628fafade\n");
}

TEST_CASE("case status: every field survives a round trip", "[ringshear][case_record]") {
  CaseStatus s;
  int k = 0;
  s.visit_fields([&](const char* name, auto& f) {
    ++k;
    if constexpr (std::is_same_v<std::decay_t<decltype(f)>, std::string>)
      f = std::string(name) + "-value";
    else
      f = 0.1 * k + 1e-7;  // not representable in %.6g: the file keeps 10 significant digits
  });
  CHECK(k == 29);
  const CaseStatus r = dem::ringshear::parse_status_csv(dem::ringshear::status_csv(s));
  s.visit_fields([&](const char* name, const auto& f) {
    INFO(name);
    if constexpr (std::is_same_v<std::decay_t<decltype(f)>, std::string>)
      CHECK(r.text(name) == f);
    else
      CHECK(std::stod(r.text(name)) == Approx(f).epsilon(1e-9));
  });
}

TEST_CASE("case status: reasons with commas and quotes, older files, unknown keys",
          "[ringshear][case_record]") {
  CaseStatus s;
  s.status = "failed";
  s.reason = "preparation: servo, then \"non-finite\" state";
  const std::string text = dem::ringshear::status_csv(s);
  CHECK(text.find("reason,\"preparation: servo, then \"\"non-finite\"\" state\"\n") != std::string::npos);
  CHECK(dem::ringshear::parse_status_csv(text).reason == s.reason);
  // a file of an older build: the reason unquoted with a comma, a key this build does not know, no
  // checksums, a number missing
  const CaseStatus old = dem::ringshear::parse_status_csv(
      "key,value\nstatus,failed\nreason,shear: overlap 0.6 R, ball 12\nfuture_key,7\nprep_wall_s,12.5\n");
  CHECK(old.status == "failed");
  CHECK(old.reason == "shear: overlap 0.6 R, ball 12");
  CHECK(old.prep_wall_s == 12.5);
  CHECK(std::isnan(old.shear_wall_s));
  CHECK(old.metrics_fnv1a.empty());
  CHECK(old.text("shear_wall_s").empty());
  CHECK(old.text("no_such_key").empty());
  CHECK(old.text("prep_wall_s") == "12.5");
}
