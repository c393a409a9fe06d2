// Verification tests with known answers (../shared/VALIDATION.md): inclined planes (§3.5, §3.6), rolling
// resistance (§2.1, §2.2, §2.4), the 1D column under gravity (§3.8) and drop and bounce (§3.3). Each case
// runs a scene of tests/verification/{incline,rolling,column,bounce}_*.toml, sometimes with one parameter
// changed here.
//
// Conventions of VALIDATION.md §0 that the engine follows (dem/contact_law.hpp) and the numbers assume:
//   (1) Coulomb cap on the spring normal force, |Fs| <= mu kn delta;
//   (2) shear dashpot off (beta_s = 0) wherever a ball slides;
//   (3) normal dashpot "full" mode (dp_mode 0);
//   (4) sphere-wall Rbar = R_ball (rrlinear kr = ks Rbar², cap mu_r Rbar kn delta);
//   (6) lever arm of contact forces = R.
// Leapfrog integrator: after step k the recorded position is x(k dt) and the recorded velocity v((k - 1/2)
// dt); the initial velocity of a scene is v(-dt/2). Inclines tilt gravity, g = 9.81 (sin alpha, 0, -cos
// alpha), over a floor of normal z; balls on a floor start at the static overlap m |g_n| / kn.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "dem/scene/scene.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace {

// These scenes hold one to ten balls: OpenMP threads only add barrier overhead (on a loaded machine a
// two-thread step is ~70x slower than a serial one). Results are bitwise independent of the thread count.
struct SerialOpenMP {
  SerialOpenMP() {
#ifdef _OPENMP
    omp_set_num_threads(1);
#endif
  }
} const kSerialOpenMP;

using dem::Vec3;
using dem::scene::Result;
using dem::scene::Scene;

constexpr double kG = 9.81;
constexpr double kR = 1.5e-3;
const double kMass = 2600.0 * 4.0 / 3.0 * dem::kPi * kR * kR * kR;  // P0: 3.675663e-5 kg

Scene load(const std::string& name) {
  return dem::scene::load_scene(std::string(RINGSHEAR_SOURCE_DIR) + "/tests/verification/" + name + ".toml");
}

double deg(double a) {
  return a * dem::kPi / 180.0;
}

// Tilts gravity to 9.81 (sin alpha, 0, -cos alpha) and puts ball 0 at the static overlap of the new normal
// load.
void tilt(Scene& s, double alpha_deg) {
  const double a = deg(alpha_deg);
  s.world.gravity = Vec3(kG * std::sin(a), 0.0, -kG * std::cos(a));
  s.world.particles.x[0].z() = kR - kMass * kG * std::cos(a) / s.world.model.ball_wall.kn;
}

// Time series of one component of ball 0: positions at t_k, velocities at t_k - dt/2 (leapfrog).
struct Series {
  std::vector<double> t, y;
};
enum class Q { x, v, w };
Series series(const Result& r, double dt, Q q, int comp) {
  Series s;
  for (const auto& smp : r.samples) {
    const Vec3& a = q == Q::x ? smp.x[0] : (q == Q::v ? smp.v[0] : smp.w[0]);
    s.t.push_back(q == Q::x ? smp.time : smp.time - 0.5 * dt);
    s.y.push_back(a[comp]);
  }
  return s;
}

// Least-squares slope of y(t) over the last (1 - skip) of the samples (skips the settling transient).
double slope(const Series& s, double skip = 0.2) {
  const auto n = s.t.size();
  const auto k0 = static_cast<std::size_t>(skip * static_cast<double>(n));
  double st = 0, sy = 0, m = 0;
  for (auto k = k0; k < n; ++k) {
    st += s.t[k];
    sy += s.y[k];
    m += 1;
  }
  st /= m;
  sy /= m;
  double num = 0, den = 0;
  for (auto k = k0; k < n; ++k) {
    num += (s.t[k] - st) * (s.y[k] - sy);
    den += (s.t[k] - st) * (s.t[k] - st);
  }
  return num / den;
}

// Largest distance of ball 0 from its start over the run [m].
double max_displacement(const Result& r) {
  double d = 0.0;
  for (const auto& smp : r.samples) d = std::max(d, (smp.x[0] - r.samples.front().x[0]).norm());
  return d;
}

// Linear interpolation of a series at time t.
double interp(const Series& s, double t) {
  const auto it = std::upper_bound(s.t.begin(), s.t.end(), t);
  REQUIRE(it != s.t.begin());
  REQUIRE(it != s.t.end());
  const auto k = static_cast<std::size_t>(it - s.t.begin());
  const double f = (t - s.t[k - 1]) / (s.t[k] - s.t[k - 1]);
  return s.y[k - 1] + f * (s.y[k] - s.y[k - 1]);
}

// First zero crossing (downwards) of the velocity series, linearly interpolated; -1 if none.
double first_zero_crossing(const Series& v) {
  for (std::size_t k = 1; k < v.t.size(); ++k)
    if (v.y[k - 1] > 0.0 && v.y[k] <= 0.0)
      return v.t[k - 1] + v.y[k - 1] / (v.y[k - 1] - v.y[k]) * (v.t[k] - v.t[k - 1]);
  return -1.0;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------------
// §3.5 inclined plane without rolling resistance. "Block" = sphere with rotation locked, emulated by rrlinear
// with mu_r = 1 > mu (the rolling spring balances the friction torque mu R Fn <= mu_r R Fn, so the sphere
// does not turn). Accelerations are the least-squares slope of v(t) over the last 80 % of a 0.02 s run;
// tolerance 0.1 %. "At rest" as in §3.6: displacement < 1e-6 m over 0.05 s. beta_n = 0.7, beta_s = 0.
// ---------------------------------------------------------------------------------------------------------------
TEST_CASE("3.5 block (rotation locked by mu_r = 1) slides at 30 deg, mu 0.3: a = 2.35629", "[dem][incline]") {
  Scene s = load("incline_block_slide");
  const double dt = s.world.dt;
  const Result r = dem::scene::run_scene(std::move(s));
  REQUIRE(r.status == dem::StepStatus::ok);
  const double a = slope(series(r, dt, Q::v, 0));
  CHECK(a == Approx(2.35629).epsilon(1e-3));
  CHECK(a == Approx(kG * (std::sin(deg(30)) - 0.3 * std::cos(deg(30)))).epsilon(1e-3));
}

TEST_CASE("3.5 block (rotation locked by mu_r = 1) at rest at 20 deg, mu 0.5", "[dem][incline]") {
  Scene s = load("incline_block_rest");
  const double dt = s.world.dt;
  const Result r = dem::scene::run_scene(std::move(s));
  REQUIRE(r.status == dem::StepStatus::ok);
  REQUIRE(r.samples.back().time == Approx(0.05).margin(dt));
  CHECK(max_displacement(r) < 1e-6);
}

TEST_CASE("3.5 free sphere rolls without slip at 30 deg, mu 0.3: a = 5/7 g sin = 3.50357", "[dem][incline]") {
  Scene s = load("incline_sphere_roll");
  const double dt = s.world.dt;
  const Result r = dem::scene::run_scene(std::move(s));
  REQUIRE(r.status == dem::StepStatus::ok);
  const double a = slope(series(r, dt, Q::v, 0));
  CHECK(a == Approx(3.50357).epsilon(1e-3));
  // no slip: R alpha = a (the spin about +y follows the rolling velocity)
  CHECK(kR * slope(series(r, dt, Q::w, 1)) == Approx(3.50357).epsilon(1e-3));
}

TEST_CASE("3.5 free sphere slides and spins at 30 deg, mu 0.1: a = 4.05543, angular acc. 1415.95",
          "[dem][incline]") {
  Scene s = load("incline_sphere_slide");
  const double dt = s.world.dt;
  const Result r = dem::scene::run_scene(std::move(s));
  REQUIRE(r.status == dem::StepStatus::ok);
  CHECK(slope(series(r, dt, Q::v, 0)) == Approx(4.05543).epsilon(1e-3));
  CHECK(slope(series(r, dt, Q::w, 1)) == Approx(1415.95).epsilon(1e-3));
}

// ---------------------------------------------------------------------------------------------------------------
// §3.6 sphere on an incline with rolling resistance, rrlinear, ball-wall Rbar = R (convention 4): at rest iff
// tan(alpha) <= min(mu, mu_r); otherwise (no slip) a = (5/7) g (sin alpha - mu_r cos alpha). mu = 0.5,
// beta_n = 0.7, beta_s = 0. Tolerance 0.1 % on a (slope of v over the last 80 % of 0.05 s); "at rest" =
// displacement < 1e-6 m over 0.05 s. With Rbar = R/2 for walls the critical angle would be atan(0.15) = 8.5
// deg and the 15 deg ball would roll.
// ---------------------------------------------------------------------------------------------------------------
TEST_CASE("3.6 rrlinear sphere at rest at 15 deg (mu 0.5, mu_r 0.3)", "[dem][incline][rolling]") {
  Scene s = load("incline_rr");
  tilt(s, 15.0);
  const Result r = dem::scene::run_scene(std::move(s));
  REQUIRE(r.status == dem::StepStatus::ok);
  CHECK(max_displacement(r) < 1e-6);
}

TEST_CASE("3.6 rrlinear sphere rolls at 20 deg (mu 0.5, mu_r 0.3): a = 0.421216", "[dem][incline][rolling]") {
  Scene s = load("incline_rr");
  const double dt = s.world.dt;
  const Result r = dem::scene::run_scene(std::move(s));
  REQUIRE(r.status == dem::StepStatus::ok);
  CHECK(slope(series(r, dt, Q::v, 0)) == Approx(0.421216).epsilon(1e-3));
}

TEST_CASE("3.6 sphere at 20 deg with mu_r = 0: a = 5/7 g sin 20 = 2.39661", "[dem][incline][rolling]") {
  Scene s = load("incline_rr");
  s.world.model.ball_wall.mu_r = 0.0;
  const double dt = s.world.dt;
  const Result r = dem::scene::run_scene(std::move(s));
  REQUIRE(r.status == dem::StepStatus::ok);
  CHECK(slope(series(r, dt, Q::v, 0)) == Approx(2.39661).epsilon(1e-3));
}

TEST_CASE("3.6 critical angle atan(mu_r) = 16.699 deg: at rest at 16.5 deg, rolling at 16.9 deg",
          "[dem][incline][rolling]") {
  REQUIRE(std::atan(0.3) * 180.0 / dem::kPi == Approx(16.699).margin(5e-4));
  {
    Scene s = load("incline_rr");
    tilt(s, 16.5);
    const Result r = dem::scene::run_scene(std::move(s));
    REQUIRE(r.status == dem::StepStatus::ok);
    CHECK(max_displacement(r) < 1e-6);
  }
  {
    Scene s = load("incline_rr");
    tilt(s, 16.9);
    const double dt = s.world.dt;
    const Result r = dem::scene::run_scene(std::move(s));
    REQUIRE(r.status == dem::StepStatus::ok);
    CHECK(max_displacement(r) > 1e-6);
    // (5/7) g (sin 16.9 - 0.3 cos 16.9) = 0.0258 m/s²
    const double a = slope(series(r, dt, Q::v, 0));
    CHECK(a == Approx(5.0 / 7.0 * kG * (std::sin(deg(16.9)) - 0.3 * std::cos(deg(16.9)))).epsilon(1e-3));
  }
}

// ---------------------------------------------------------------------------------------------------------------
// §2.1 ball rolling on a flat wall, pure rolling start v0 = 0.1 m/s, omega0 = v0/R; mu 0.5, beta_n 0.7,
// beta_s 0; Rbar = R. Type A (constant_torque) and type C (rrlinear, plastic phase) decelerate at (5/7) mu_r
// g. t_s = first zero crossing of v_x (interpolated; v_x sampled at half steps), s = x(t_s) - x(0). Tolerance
// 0.1 %. constant_torque: |v| < 1e-3 v0 after the stop.
// ---------------------------------------------------------------------------------------------------------------
namespace {
void check_rolling_stop(dem::RollingModel model, double mu_r, double t_expected, double s_expected) {
  Scene s = load("rolling_flat");
  s.world.model.rolling = model;
  s.world.model.ball_wall.mu_r = mu_r;
  s.duration = std::min(s.duration, 1.5 * t_expected);  // 0.16 s in the file, for mu_r = 0.1
  const double dt = s.world.dt;
  const Result r = dem::scene::run_scene(std::move(s));
  REQUIRE(r.status == dem::StepStatus::ok);
  const Series v = series(r, dt, Q::v, 0);
  const Series x = series(r, dt, Q::x, 0);
  const double ts = first_zero_crossing(v);
  REQUIRE(ts > 0.0);
  CHECK(ts == Approx(t_expected).epsilon(1e-3));
  CHECK(interp(x, ts) - x.y.front() == Approx(s_expected).epsilon(1e-3));
  if (model == dem::RollingModel::constant_torque) {
    double vmax = 0.0;
    for (std::size_t k = 0; k < v.t.size(); ++k)
      if (v.t[k] > ts) vmax = std::max(vmax, r.samples[k].v[0].norm());
    CHECK(vmax < 1e-3 * 0.1);
  }
}
}  // namespace

TEST_CASE("2.1 rolling ball stops under rolling resistance (rrlinear)", "[dem][rolling]") {
  SECTION("mu_r 0.1: t_s = 0.142712 s, s = 7.13558 mm") {
    check_rolling_stop(dem::RollingModel::rrlinear, 0.1, 0.142712, 7.13558e-3);
  }
  SECTION("mu_r 0.3: t_s = 0.0475705 s, s = 2.37853 mm") {
    check_rolling_stop(dem::RollingModel::rrlinear, 0.3, 0.0475705, 2.37853e-3);
  }
}

TEST_CASE("2.1 rolling ball stops under rolling resistance (constant_torque)", "[dem][rolling]") {
  SECTION("mu_r 0.1: t_s = 0.142712 s, s = 7.13558 mm") {
    check_rolling_stop(dem::RollingModel::constant_torque, 0.1, 0.142712, 7.13558e-3);
  }
  SECTION("mu_r 0.3: t_s = 0.0475705 s, s = 2.37853 mm") {
    check_rolling_stop(dem::RollingModel::constant_torque, 0.3, 0.0475705, 2.37853e-3);
  }
}

// ---------------------------------------------------------------------------------------------------------------
// §2.2 ball launched sliding, v0 = 0.1 m/s, omega0 = 0, mu 0.5, mu_r 0.1 (rrlinear, Rbar = R), beta_s = 0:
// slip until t1 = v0 / (g (3.5 mu - 2.5 mu_r)), then rolling under the rolling moment. Total stop time (first
// zero crossing of v_x) 0.101937 s and distance 3.73768 mm, tolerance 0.2 %.
// ---------------------------------------------------------------------------------------------------------------
TEST_CASE("2.2 ball launched sliding stops at 0.101937 s after 3.73768 mm", "[dem][rolling]") {
  Scene s = load("rolling_launched");
  const double dt = s.world.dt;
  const Result r = dem::scene::run_scene(std::move(s));
  REQUIRE(r.status == dem::StepStatus::ok);
  const Series v = series(r, dt, Q::v, 0);
  const Series x = series(r, dt, Q::x, 0);
  const double ts = first_zero_crossing(v);
  REQUIRE(ts > 0.0);
  CHECK(ts == Approx(0.101937).epsilon(2e-3));
  CHECK(interp(x, ts) - x.y.front() == Approx(3.73768e-3).epsilon(2e-3));
  // after the slip phase (v1 = 0.066667 m/s at t1 = 6.7958 ms): v = v1 - (5/7) mu_r g (t - t1), 0.2 %
  CHECK(interp(v, 0.02) == Approx(0.066667 - 5.0 / 7.0 * 0.1 * kG * (0.02 - 6.7958e-3)).epsilon(2e-3));
}

// ---------------------------------------------------------------------------------------------------------------
// §2.4 rolling-spring unit test (no gravity, positions fixed with fixed_particles, so the spins stay constant
// and the relative rotation is w_rel t). Equal and opposite spins about an axis perpendicular to the normal:
// no shear force, M = kr w_rel t up to M* = mu_r Rbar kn delta, then M*; reversing unloads with slope kr to
// -M*. Ball-ball: kr = 0.03375 N m/rad, M* = 1.4175e-5 N m; ball-wall: kr = 0.135, M* = 2.835e-5. Tolerance
// 1e-10 relative (of M*).
// ---------------------------------------------------------------------------------------------------------------
namespace {
// Expected moment on the loaded body after k loading steps and then j reversed steps (elastic-plastic
// spring).
double elastic_plastic(double kr, double mstar, double rate, double dt, int k_load, int k_back) {
  double m = 0.0;
  for (int k = 0; k < k_load; ++k) m = std::min(m + kr * rate * dt, mstar);
  for (int k = 0; k < k_back; ++k) m = std::max(m - kr * rate * dt, -mstar);
  return m;
}
}  // namespace

TEST_CASE("2.4 rolling spring, ball-ball: kr 0.03375, M* 1.4175e-5, equal and opposite, unloading slope kr",
          "[dem][rolling]") {
  constexpr double kr = 0.03375, mstar = 1.4175e-5, w_rel = 1.0;
  Scene s = load("rolling_spring_pair");
  dem::World& w = s.world;
  REQUIRE(w.fixed_particles);
  const double dt = w.dt;
  // Largest deviations over all steps (one CHECK each at the end keeps a failure report short).
  double err_moment = 0.0, err_axis = 0.0, err_opposite = 0.0, err_total = 0.0, shear = 0.0;
  // sort_particles = false: slot = id; the only pair is (0, 1), n = (x0 - x1)/|..| = -x, w_rel = w0 - w1 =
  // +z.
  auto check_step = [&](int k_load, int k_back) {
    REQUIRE(dem::step(w) == dem::StepStatus::ok);
    REQUIRE(w.particles.id[0] == 0);
    REQUIRE(w.nb.pair_active.size() == 1);
    REQUIRE(w.nb.pair_active[0] == 1);
    const Vec3 ti = w.nb.pair_torque_i[0], tj = dem::pair_torque_j(w, 0);
    // M on ball 0 = -kr theta_rel about z (resists w0 - w1)
    const double expected = -elastic_plastic(kr, mstar, w_rel, dt, k_load, k_back);
    err_moment = std::max(err_moment, std::abs(ti.z() - expected));
    err_axis = std::max(err_axis, Vec3(ti.x(), ti.y(), 0.0).norm());
    err_opposite = std::max(err_opposite, (ti + tj).norm());
    err_total = std::max({err_total, (w.particles.t[0] - ti).norm(), (w.particles.t[1] - tj).norm()});
    // the contact points move together: no shear force
    const Vec3 f = w.nb.pair_force[0];
    shear = std::max(shear, Vec3(0.0, f.y(), f.z()).norm() / std::abs(f.x()));
  };
  // loading: the cap is reached at theta_rel = M*/kr = 4.2e-4 rad, step 420 at dt = 1e-6
  REQUIRE(mstar / kr == Approx(4.2e-4).epsilon(1e-12));
  for (int k = 1; k <= 600; ++k) check_step(k, 0);
  CHECK(-w.nb.pair_torque_i[0].z() == Approx(mstar).epsilon(1e-10));
  // reverse the rotation: unload with slope kr through zero to -M* (loop height 2 M*)
  w.particles.w[0] = -w.particles.w[0];
  w.particles.w[1] = -w.particles.w[1];
  double m_min = w.nb.pair_torque_i[0].z(), m_max = m_min;
  for (int k = 1; k <= 1000; ++k) {
    check_step(600, k);
    m_min = std::min(m_min, w.nb.pair_torque_i[0].z());
    m_max = std::max(m_max, w.nb.pair_torque_i[0].z());
  }
  CHECK(w.nb.pair_torque_i[0].z() == Approx(mstar).epsilon(1e-10));
  CHECK(m_max - m_min == Approx(2.0 * mstar).epsilon(1e-10));
  CHECK(err_moment <= 1e-10 * mstar);    // M = kr theta_rel, capped at M*, unloading slope kr
  CHECK(err_axis <= 1e-10 * mstar);      // moment along the bending axis only
  CHECK(err_opposite <= 1e-10 * mstar);  // equal and opposite on the two balls
  CHECK(err_total <= 1e-10 * mstar);     // and it is all of their torque
  CHECK(shear <= 1e-12);
}

TEST_CASE("2.4 rolling spring: a pure twist gives no rolling moment (ball-ball and ball-wall)",
          "[dem][rolling]") {
  Scene s = load("rolling_spring_pair");
  dem::World& w = s.world;
  w.particles.w[0] = Vec3(0.5, 0.0, 0.0);  // about the normal (x)
  w.particles.w[1] = Vec3(-0.5, 0.0, 0.0);
  for (int k = 0; k < 1000; ++k) REQUIRE(dem::step(w) == dem::StepStatus::ok);
  REQUIRE(w.nb.pair_active[0] == 1);
  CHECK(w.nb.pair_torque_i[0].norm() <= 1e-10 * 1.4175e-5);
  CHECK(dem::pair_torque_j(w, 0).norm() <= 1e-10 * 1.4175e-5);
  // ball-wall: spin about the wall normal (z)
  Scene sw = load("rolling_spring_wall");
  sw.world.particles.w[0] = Vec3(0.0, 0.0, 1.0);
  for (int k = 0; k < 1000; ++k) REQUIRE(dem::step(sw.world) == dem::StepStatus::ok);
  REQUIRE(sw.world.nb.wall_active[0] == 1);
  CHECK(sw.world.particles.t[0].norm() <= 1e-10 * 2.835e-5);
}

TEST_CASE("2.4 rolling spring, ball-wall: kr 0.135, M* 2.835e-5, unloading slope kr, reaction on the wall",
          "[dem][rolling]") {
  constexpr double kr = 0.135, mstar = 2.835e-5, w_rel = 1.0;
  Scene s = load("rolling_spring_wall");
  dem::World& w = s.world;
  const double dt = w.dt;
  double err_moment = 0.0, err_axis = 0.0, err_wall = 0.0;
  auto check_step = [&](int k_load, int k_back) {
    REQUIRE(dem::step(w) == dem::StepStatus::ok);
    REQUIRE(w.nb.wall_active.size() == 1);
    REQUIRE(w.nb.wall_active[0] == 1);
    const Vec3 t = w.particles.t[0];  // mu = 0: no shear force, the torque is the rolling moment
    const double expected = -elastic_plastic(kr, mstar, w_rel, dt, k_load, k_back);
    err_moment = std::max(err_moment, std::abs(t.x() - expected));
    err_axis = std::max(err_axis, Vec3(0.0, t.y(), t.z()).norm());
    // the wall receives the opposite of the ball's total torque about the wall's axis point (the origin)
    const Vec3 total = w.particles.x[0].cross(w.particles.f[0] - kMass * w.gravity) + t;
    err_wall = std::max(err_wall, (w.walls[0].torque + total).norm());
  };
  // loading: the cap is reached at theta = M*/kr = 2.1e-4 rad, step 210 at dt = 1e-6
  REQUIRE(mstar / kr == Approx(2.1e-4).epsilon(1e-12));
  for (int k = 1; k <= 400; ++k) check_step(k, 0);
  CHECK(-w.particles.t[0].x() == Approx(mstar).epsilon(1e-10));
  w.particles.w[0] = -w.particles.w[0];
  for (int k = 1; k <= 600; ++k) check_step(400, k);
  CHECK(w.particles.t[0].x() == Approx(mstar).epsilon(1e-10));
  CHECK(err_moment <= 1e-10 * mstar);
  CHECK(err_axis <= 1e-10 * mstar);
  CHECK(err_wall <= 1e-10 * mstar);
}

// ---------------------------------------------------------------------------------------------------------------
// §3.8 1D column: 10 P0 balls on a floor, beta_n 0.7, released touching, run 50 ms (>= 20 ms); kinetic energy
// < 1e-12 J at the end. Floor force 10 m g = 3.60583e-3 N, contact force between balls k and k+1 (counted
// from the top) k m g, top centre height 19 R - 55 m g / kn = 28.49968521 mm. Tolerance 1e-6 relative on
// forces. Note: KE < 1e-12 J alone does not imply 1e-6 on the forces: at 20 ms KE ~ 1e-19 J while the floor
// force is still 6e-5 low (slow lowest column mode, decay rate ~500/s); by 30 ms the forces are within ~5e-7,
// by 40 ms ~4e-9.
// ---------------------------------------------------------------------------------------------------------------
TEST_CASE("3.8 column of 10 balls: floor force 10 m g, contact forces k m g, top height 28.49968521 mm",
          "[dem][column]") {
  const Result r = dem::scene::run_scene(load("column_10"));
  REQUIRE(r.status == dem::StepStatus::ok);
  const dem::World& w = r.final_world;
  REQUIRE(w.time == Approx(0.05).margin(w.dt));
  const dem::Index n = w.particles.size();
  REQUIRE(n == 10);
  double kinetic = 0.0;
  for (dem::Index i = 0; i < n; ++i)
    kinetic += 0.5 * w.particles.mass[i] * w.particles.v[i].squaredNorm() +
               0.5 / w.particles.inv_inertia[i] * w.particles.w[i].squaredNorm();
  REQUIRE(kinetic < 1e-12);
  const double mg = kMass * kG;
  CHECK(mg == Approx(3.605826e-4).epsilon(1e-6));
  CHECK(w.walls[0].force.z() == Approx(-3.60583e-3).margin(5e-9));  // the value as printed (6 digits)
  CHECK(w.walls[0].force.z() == Approx(-10.0 * mg).epsilon(1e-6));
  CHECK(Vec3(w.walls[0].force.x(), w.walls[0].force.y(), 0.0).norm() <= 1e-6 * mg);
  CHECK(dem::active_pair_contacts(w) == 9);
  int pairs = 0;
  for (dem::Index i = 0; i < n; ++i)
    for (dem::Index p = w.nb.row_start[i]; p < w.nb.row_start[i + 1]; ++p) {
      if (!w.nb.pair_active[p]) continue;
      const dem::Index a = w.particles.id[i], b = w.particles.id[w.nb.pair_j[p]];
      REQUIRE(std::abs(a - b) == 1);
      const int above = 9 - std::min(a, b);  // balls above the contact
      const Vec3 f = w.nb.pair_force[p];     // on slot i; upward on the upper ball
      const double f_up = a > b ? f.z() : -f.z();
      CHECK(f_up == Approx(above * mg).epsilon(1e-6));
      CHECK(Vec3(f.x(), f.y(), 0.0).norm() <= 1e-6 * mg);
      ++pairs;
    }
  CHECK(pairs == 9);
  const auto slot = w.particles.slot_of_id();
  const double z_top = w.particles.x[slot[9]].z();
  CHECK(19.0 * kR - z_top == Approx(55.0 * mg / 6.3e4).epsilon(1e-6));  // total compression 3.1479e-7 m
  CHECK(z_top == Approx(28.49968521e-3).margin(1e-11));
}

// ---------------------------------------------------------------------------------------------------------------
// §3.3 drop and bounce under gravity. Free flight is exact for the leapfrog scheme: z_k = z0 - g dt²
// k(k+1)/2, v_k = -g k dt (to round-off). Apex heights (above the contact onset z = R) h_{k+1}/h_k = e², e =
// 0.729248 for beta_n = 0.1 (full dashpot mode, §3.2), up to O(g t_c / v): tolerance 1.5 g t_c / v, v the
// impact speed (3.7e-3 at the first impact, v = 0.3 m/s). Measured: +5.1e-4 and -2.0e-3 (the second includes
// the dt-phase scatter of the discrete contact, ~1e-3 in e at dt = t_c0/500; a reference leapfrog gives the
// same).
// ---------------------------------------------------------------------------------------------------------------
TEST_CASE("3.3 drop and bounce: exact free flight, apex ratio e^2", "[dem][bounce]") {
  Scene s = load("bounce_drop");
  const double dt = s.world.dt;
  const double z0 = s.world.particles.x[0].z();
  const Result r = dem::scene::run_scene(std::move(s));
  REQUIRE(r.status == dem::StepStatus::ok);
  // free fall until the first contact
  std::size_t checked = 0;
  for (const auto& smp : r.samples) {
    if (smp.x[0].z() <= kR) break;
    const double k = std::round(smp.time / dt);
    CHECK(smp.x[0].z() == Approx(z0 - kG * dt * dt * k * (k + 1) / 2).margin(1e-13));
    CHECK(smp.v[0].z() == Approx(-kG * dt * k).margin(1e-12));
    ++checked;
  }
  REQUIRE(checked > 1000);
  // apexes of the flights (runs of samples with z > R)
  std::vector<double> apex;
  bool flying = true;
  double top = z0;
  for (const auto& smp : r.samples) {
    const double z = smp.x[0].z();
    if (z > kR) {
      if (!flying) top = z;
      flying = true;
      top = std::max(top, z);
    } else if (flying) {
      apex.push_back(top - kR);
      flying = false;
    }
  }
  if (flying) apex.push_back(top - kR);
  REQUIRE(apex.size() >= 3);
  const double e = std::exp(-0.1 * dem::kPi / std::sqrt(1.0 - 0.01));
  REQUIRE(e == Approx(0.729248).epsilon(1e-6));
  const double omega_d = std::sqrt(6.3e4 / kMass) * std::sqrt(1.0 - 0.01);
  const double tc = dem::kPi / omega_d;
  for (std::size_t k = 0; k + 1 < 3; ++k) {
    const double v = std::sqrt(2.0 * kG * apex[k]);
    CHECK(apex[k + 1] / apex[k] == Approx(e * e).epsilon(1.5 * kG * tc / v));
  }
}

TEST_CASE("3.3 gravity switch by an [[event]]: free flight exact with the new gravity", "[dem][bounce]") {
  Scene s = load("bounce_gravity_event");
  REQUIRE(s.events.size() == 1);
  const double dt = s.world.dt;
  const Vec3 g1 = s.world.gravity, g2 = s.events[0].gravity;
  const double te = s.events[0].time;
  const Vec3 x0 = s.world.particles.x[0], v0 = s.world.particles.v[0];
  const Result r = dem::scene::run_scene(std::move(s));
  REQUIRE(r.status == dem::StepStatus::ok);
  const auto ke = static_cast<std::int64_t>(std::llround(te / dt));  // the event acts from step ke + 1 on
  const double kd = static_cast<double>(ke);
  const Vec3 xe = x0 + kd * dt * v0 + g1 * dt * dt * kd * (kd + 1) / 2;
  const Vec3 ve = v0 + g1 * dt * kd;
  std::size_t before = 0, after = 0;
  for (const auto& smp : r.samples) {
    if (smp.x[0].z() <= kR) break;  // until the ball reaches the floor
    const double k = std::round(smp.time / dt);
    Vec3 x, v;
    if (k <= kd) {
      x = x0 + k * dt * v0 + g1 * dt * dt * k * (k + 1) / 2;
      v = v0 + g1 * dt * k;
      ++before;
    } else {
      const double m = k - kd;
      x = xe + m * dt * ve + g2 * dt * dt * m * (m + 1) / 2;
      v = ve + g2 * dt * m;
      ++after;
    }
    CHECK((smp.x[0] - x).norm() <= 1e-13);
    CHECK((smp.v[0] - v).norm() <= 1e-12);
  }
  CHECK(before > 10000);
  CHECK(after > 10000);
}
