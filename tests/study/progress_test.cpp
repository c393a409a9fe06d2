// The study's progress line: fractions weighted by each case's shear work, and the time left from the rate
// of that work since the shear phase began (study/progress.hpp).
#include "study/progress.hpp"

#include <catch2/catch.hpp>
#include <cmath>

TEST_CASE("study progress: work-weighted fraction and ETA from the rate since the clock started",
          "[study][progress]") {
  // a low-rate case with nine times the work of a high-rate one, and a cached case of weight 10
  study::StudyProgress p({9.0, 1.0, 10.0});
  p.set(2, 1.0);  // cached before the clock starts
  CHECK(p.fraction_done() == Approx(0.5));
  p.start(100.0);             // the preparations took 100 s: not shear work
  CHECK(p.eta_s(100.0) < 0);  // nothing done since the start: unknown
  p.set(1, 1.0);              // the high-rate case, weight 1, done in 10 s ...
  CHECK(p.fraction_done() == Approx(11.0 / 20.0));
  CHECK(p.eta_s(110.0) == Approx(90.0));  // ... so the low-rate case's 9 take 90 s more
  p.set(0, 0.5);                          // half of it 45 s later: 4.5 of work left at 5.5 per 55 s
  CHECK(p.eta_s(155.0) == Approx(45.0));
  p.set(0, 2.0);  // clamped
  CHECK(p.fraction_done() == Approx(1.0));
  CHECK(p.eta_s(200.0) == Approx(0.0));
  // an equal-weight count (the line before) would have said 1/2 of the cases left after 10 s: 10 s, not 90
}

TEST_CASE("study progress: a weight that is not finite or not positive counts as the mean of the others",
          "[study][progress]") {
  study::StudyProgress p({2.0, std::nan(""), 4.0, 0.0});  // the NaN and the 0 become 3
  p.start(0.0);
  p.set(1, 1.0);
  CHECK(p.fraction_done() == Approx(3.0 / 12.0));
  CHECK(p.eta_s(3.0) == Approx(9.0));
  study::StudyProgress none({-1.0, std::nan("")});  // no usable weight: every case counts 1
  none.set(0, 1.0);
  CHECK(none.fraction_done() == Approx(0.5));
}
