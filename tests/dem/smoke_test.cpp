#include <omp.h>

#include <catch2/catch.hpp>
#include <limits>

#include "dem/world.hpp"

TEST_CASE("free flight under gravity is exact for the leapfrog scheme", "[dem][integrator]") {
  dem::World w;
  w.model.ball_ball = {6.3e4, 6e4, 0.5, 0, 0, 0};
  w.particles.add_sphere({0, 0, 1}, 1e-3, 2600, {0.1, 0, 0});
  w.gravity = {0, 0, -9.81};
  w.dt = 1e-4;
  REQUIRE(dem::run_steps(w, 1000) == dem::StepStatus::ok);
  // leapfrog: v_{n+1/2} = v0 - g (n+1) dt, x_n = x0 + sum -> z = 1 - g dt² n(n+1)/2
  const double n = 1000;
  CHECK(w.particles.x[0].z() == Approx(1.0 - 9.81 * 1e-8 * n * (n + 1) / 2).epsilon(1e-12));
  CHECK(w.particles.x[0].x() == Approx(0.1 * 0.1).epsilon(1e-12));
}

// The gather's finiteness check (world.cpp): a step that leaves any position, velocity or spin component
// infinite or NaN returns non_finite, on the serial path (one ball) and the parallel one (>= 1024 balls,
// the bad ball in the second thread's share); a finite world keeps stepping.
TEST_CASE("a step that leaves a non-finite state returns non_finite, serial and parallel",
          "[dem][integrator]") {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  const int old_threads = omp_get_max_threads();
  struct Bad {
    const char* what;
    int component;  // 0..2 velocity, 3..5 spin
    double value;
  };
  for (const int count : {1, 1200}) {
    for (const Bad& bad : {Bad{"v.x inf", 0, inf}, Bad{"v.z -inf", 2, -inf}, Bad{"v.y NaN", 1, nan},
                           Bad{"w.x inf", 3, inf}, Bad{"w.z NaN", 5, nan}}) {
      for (const int threads : {1, 2}) {
        INFO(count << " balls, " << bad.what << ", " << threads << " threads");
        dem::World w;
        w.model.ball_ball = {6.3e4, 6e4, 0.5, 0, 0, 0};
        for (int k = 0; k < count; ++k)  // a loose grid: no contacts
          w.particles.add_sphere({0.01 * (k % 40), 0.01 * (k / 40), 0.0}, 1e-3, 2600, {0, 0, 0});
        w.gravity = {0, 0, -9.81};
        w.dt = 1e-5;
        w.threads.set_adaptive(false);
        omp_set_num_threads(threads);
        REQUIRE(dem::run_steps(w, 3) == dem::StepStatus::ok);
        const auto i = static_cast<std::size_t>(count - 1);
        if (bad.component < 3)
          w.particles.v[i][bad.component] = bad.value;
        else
          w.particles.w[i][bad.component - 3] = bad.value;
        CHECK(dem::step(w) == dem::StepStatus::non_finite);
      }
    }
  }
  omp_set_num_threads(old_threads);
}
