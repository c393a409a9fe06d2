// The explicit-integration limit of the shear dashpots, which sets the automatic timestep of dashpot-heavy
// models (Table 1: beta_s 0.7). Known answer: two equal balls in contact, spinning the same way about the
// axis normal to the contact plane, slide past each other at s = (v_i - v_j).t + R (w_i + w_j).z. Their
// shear force f = ks u + c s (u the spring displacement, c = 2 beta_s sqrt(m/2 ks)) pushes the balls
// apart along t and slows both spins, so s obeys u'' = -(7/m) (ks u + c u'): damping rate lambda = 7c/m,
// spring rate omega^2 = 7 ks/m. With the engine's leapfrog (spring incremented by the lagged half-step
// slip, then f, then the velocities) one step maps (u, s) by
//   M = [[1, dt], [-omega^2 dt, 1 - lambda dt - omega^2 dt^2]],
// whose eigenvalue reaches -1 at lambda dt + omega^2 dt^2 / 2 = 2 (the limit stable_timestep uses for its
// many-contact modes). The test runs the engine at 0.98 and 1.02 of that dt and compares the slip's
// growth per step with M's spectral radius (agreement to 1e-5: the engine is this map to round-off).
#include <catch2/catch.hpp>
#include <cmath>
#include <complex>

#include "dem/contact_params.hpp"
#include "dem/world.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace {

constexpr double kR = 1.5e-3, kRho = 2600.0;
const double kMass = kRho * 4.0 / 3.0 * dem::kPi * kR * kR * kR;
constexpr double kKs = 6.0e4, kBeta = 0.7;

double spectral_radius(double lambda, double omega2, double dt) {
  const double tr = 2.0 - lambda * dt - omega2 * dt * dt, det = 1.0 - lambda * dt;
  const std::complex<double> disc = std::sqrt(std::complex<double>(tr * tr - 4.0 * det));
  return std::max(std::abs(0.5 * (tr + disc)), std::abs(0.5 * (tr - disc)));
}

double critical_dt(double lambda, double omega2) {
  return (std::sqrt(lambda * lambda + 4.0 * omega2) - lambda) / omega2;
}

// Runs the two-ball co-spin mode for `steps` steps at dt and returns the slip's growth per step over the
// second half of the run, (|s_end| / |s_mid|)^(1/n) with n = steps/2 (the slow eigenvalue has died out).
double measured_growth_per_step(double dt, int steps) {
#ifdef _OPENMP
  omp_set_num_threads(1);
#endif
  dem::World w;
  // a vanishing normal stiffness and a huge friction: the normal force (1e-15 N) does not separate the
  // balls within the run (their separation speed would leak into the measured slip through the normal's
  // round-off) and the Coulomb cap (mu kn delta = 1e3 N) never engages
  w.model.ball_ball = {1e-9, kKs, 1e18, 0.0, 0.0, kBeta};
  w.model.ball_wall = {1e-9, kKs, 0.0, 0.0, 0.0, 0.0};
  w.model.rolling = dem::RollingModel::none;
  w.gravity = dem::Vec3::Zero();
  w.dt = dt;
  const double delta = 1e-6, omega0 = 1e-9;  // small: at 1.02 dt* the slip grows 3e8-fold in 400 steps
  const dem::Index a = w.particles.add_sphere({0.0, 0.0, 0.0}, kR, kRho);
  const dem::Index b = w.particles.add_sphere({2 * kR - delta, 0.0, 0.0}, kR, kRho);
  // zero angular momentum about the pair's midpoint (2 I omega0 + m R (v_b - v_a) = 0): the balls then
  // keep no common rolling motion, whose turning of the contact normal would leave a residual slip
  w.particles.w[a] = {0.0, 0.0, omega0};
  w.particles.w[b] = {0.0, 0.0, omega0};
  w.particles.v[a] = {0.0, 0.4 * kR * omega0, 0.0};
  w.particles.v[b] = {0.0, -0.4 * kR * omega0, 0.0};
  auto slip = [&] {
    const auto slot = w.particles.slot_of_id();
    const auto& P = w.particles;
    const dem::Index i = slot[a], j = slot[b];
    return (P.v[i].y() - P.v[j].y()) + kR * (P.w[i].z() + P.w[j].z());
  };
  double s_mid = 0.0;
  for (int n = 1; n <= steps; ++n) {
    REQUIRE(dem::step(w) == dem::StepStatus::ok);
    if (n == steps / 2) s_mid = std::abs(slip());
  }
  return std::pow(std::abs(slip()) / s_mid, 1.0 / (steps - steps / 2));
}

}  // namespace

TEST_CASE(
    "shear dashpots: the two-ball co-spin mode decays just below the leapfrog limit and grows just above",
    "[dem][timestep]") {
  const double c = 2.0 * kBeta * std::sqrt(0.5 * kMass * kKs);
  const double lambda = 7.0 * c / kMass, omega2 = 7.0 * kKs / kMass;
  const double dt_star = critical_dt(lambda, omega2);
  CHECK(lambda * dt_star + 0.5 * omega2 * dt_star * dt_star == Approx(2.0).epsilon(1e-12));
  CHECK(spectral_radius(lambda, omega2, dt_star) == Approx(1.0).epsilon(1e-9));
  for (const double f : {0.98, 1.02}) {
    const double dt = f * dt_star;
    const double expected = spectral_radius(lambda, omega2, dt);
    const double measured = measured_growth_per_step(dt, 400);
    INFO("dt = " << f << " x " << dt_star << " s: expected " << expected << ", measured " << measured);
    CHECK(measured == Approx(expected).epsilon(1e-5));
    if (f < 1.0) CHECK(measured < 1.0);
    if (f > 1.0) CHECK(measured > 1.0);
  }
}

TEST_CASE("automatic timestep: the many-contact dashpot limit for Table 1", "[dem][timestep]") {
  dem::ContactModel m;
  m.ball_ball = {6.3e4, 6.0e4, 0.6, 0.35, 0.7, 0.7};
  m.ball_wall = {6.42e5, 4.23e5, 0.0, 0.0, 0.0, 0.0};
  const double dt_spring = 0.2 * std::sqrt(kMass / 6.42e5);
  // rotation mode of a ball with N ball-ball contacts: lambda = N (10/3) c_s / m, omega^2 = N (10/3) k_s / m
  for (const int n : {6, 10, 12, 20}) {
    const double cs = 2.0 * 0.7 * std::sqrt(0.5 * kMass * 6.0e4);
    const double dt_rot = critical_dt(n * 10.0 / 3.0 * cs / kMass, n * 10.0 / 3.0 * 6.0e4 / kMass);
    INFO("N = " << n);
    CHECK(dem::stable_timestep(kMass, m, 0.2, n) == Approx(std::min(dt_spring, dt_rot)).epsilon(1e-12));
  }
  // the default (12 contacts, the kissing number) is below the wall's spring limit for this model
  CHECK(dem::stable_timestep(kMass, m) < 0.85 * dt_spring);
  CHECK(dem::stable_timestep(kMass, m, 0.2, 9) == Approx(dt_spring));
}
