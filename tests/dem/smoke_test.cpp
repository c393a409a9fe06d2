#include <catch2/catch.hpp>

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
