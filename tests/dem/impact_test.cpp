// Impact verification: normal impacts (VALIDATION.md §3.1, §3.2), Chung & Ooi (2011) tests 3-8 adapted
// to the linear model (§1.3-§1.8) and the exact no-slip tangential-spring cases (§3.4). Every case loads
// a scene of tests/verification/, may change one parameter in code, runs it and asserts the analytic
// numbers of VALIDATION.md with the tolerance stated there.
//
// Engine conventions these numbers assume (VALIDATION.md §0), true of dem/contact_law.hpp:
//   * leapfrog integrator, velocities at half steps; the dashpot uses the lagged half-step velocity.
//     Velocities are read after the contact has ended (each scene runs beyond the contact), where they
//     are constant.
//   * Coulomb cap on the spring normal force, |Fs| <= mu kn delta (convention 1).
//   * beta_s = 0 in the oblique tests (convention 2); normal dashpot mode "full" (dashpot may pull,
//     contact ends when the overlap returns to zero) unless a case says "no_tension" (convention 3).
//   * lever arm of the contact force = radius (convention 6); rolling resistance off (mu_r = 0,
//     rolling = "none", convention 7); gravity off.
// Geometry and signs: the wall is the plane z = 0 with normal +z, the ball moves in +x (tangential) and
// -z (normal). The papers report spin as negative in the rolling sense; the rolling sense here is
// omega_y > 0 (contact point velocity v_x - R omega_y), so "paper spin" = -omega_y.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "dem/scene/scene.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace {

using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using dem::Index;
using dem::Vec3;
namespace sc = dem::scene;

constexpr double kPi = dem::kPi;
constexpr double kR = 1.5e-3;                                  // P0 radius [m]
constexpr double kKn = 6.3e4;                                  // P0 normal stiffness [N/m]
const double kMass = 2600.0 * 4.0 / 3.0 * kPi * kR * kR * kR;  // 3.675663e-5 kg
const double kOmegaWall = std::sqrt(kKn / kMass);              // 41 400.20 rad/s

sc::Scene load(const std::string& name) {
  return sc::load_scene(std::string(RINGSHEAR_SOURCE_DIR) + "/tests/verification/" + name + ".toml");
}

// Runs a scene single-threaded: these scenes hold one or two particles, results are bitwise identical for
// any thread count (dem/world.hpp), and an OpenMP team only adds barrier time per step (a lot of it on a
// loaded machine).
sc::Result run(const sc::Scene& s) {
#ifdef _OPENMP
  omp_set_num_threads(1);
#endif
  return sc::run_scene(s);
}

// Initial state of particle `id` (before the run, by persistent id).
void set_motion(sc::Scene& s, Index id, const Vec3& v, const Vec3& w = Vec3::Zero()) {
  const auto slot = s.world.particles.slot_of_id();
  s.world.particles.v[static_cast<std::size_t>(slot[static_cast<std::size_t>(id)])] = v;
  s.world.particles.w[static_cast<std::size_t>(slot[static_cast<std::size_t>(id)])] = w;
}

struct Motion {
  Vec3 v, w;
};

Motion final_motion(const sc::Result& r, Index id) {
  const dem::Particles& P = r.final_world.particles;
  const auto k = static_cast<std::size_t>(P.slot_of_id()[static_cast<std::size_t>(id)]);
  return {P.v[k], P.w[k]};
}

double kinetic_energy(const dem::Particles& P) {
  double e = 0.0;
  for (std::size_t k = 0; k < P.x.size(); ++k)
    e += 0.5 * P.mass[k] * P.v[k].squaredNorm() + 0.5 / P.inv_inertia[k] * P.w[k].squaredNorm();
  return e;
}

double measure(const sc::Result& r, const std::string& name) {
  for (const auto& [k, v] : r.measured)
    if (k == name) return v;
  FAIL("scene has no measure " << name);
  return 0.0;
}

// §1.3 / §3.2 inverse of the full-mode COR formula.
double beta_for(double e) {
  if (e >= 1.0) return 0.0;
  const double l = std::log(e);
  return -l / std::sqrt(kPi * kPi + l * l);
}

// Contact duration within +-2 dt of the expected value (VALIDATION tolerance "t_c +- 2 dt").
void check_contact_time(const sc::Result& r, double dt, double expected) {
  CAPTURE(r.contact_duration(), expected, dt);
  REQUIRE(r.first_contact_time >= 0.0);
  CHECK(std::abs(r.contact_duration() - expected) <= 2.0 * dt);
}

}  // namespace

// §3.1, sphere-wall, beta = 0, v = 0.1 m/s, P0, dt = 3.5e-7 s <= t_c0/200. Conventions: leapfrog, contact
// starts at t = 0 (ball touching the wall), contact time = first to last step with positive overlap.
// t_c0 = 7.58835e-5 s (+-2 dt), delta_max = 2.41545e-6 m (0.1 %), e = 1 +- 1e-4, KE after/before 1 +- 1e-4.
TEST_CASE("elastic normal impact sphere-wall: contact time and peak overlap and COR and energy",
          "[dem][impact]") {
  const sc::Scene s = load("normal_impact_wall_elastic");
  const double dt = s.world.dt;
  REQUIRE(dt <= 7.58835e-5 / 200.0);
  const double ke0 = kinetic_energy(s.world.particles);
  const sc::Result r = run(s);
  REQUIRE(r.status == dem::StepStatus::ok);
  REQUIRE(r.last_contact_time < r.final_world.time);  // contact over before the end
  check_contact_time(r, dt, 7.58835e-5);
  CHECK_THAT(r.max_overlap, WithinRel(2.41545e-6, 1e-3));
  CHECK_THAT(measure(r, "restitution"), WithinAbs(1.0, 1e-4));
  CHECK_THAT(kinetic_energy(r.final_world.particles) / ke0, WithinAbs(1.0, 1e-4));
}

// §3.1, two equal P0 spheres, each 0.05 m/s towards the other (relative 0.1 m/s), beta = 0,
// dt = 2.5e-7 s <= t_c0/200. t_c0 = 5.36578e-5 s (+-2 dt), delta_max = 1.70798e-6 m (0.1 %),
// e = 1 +- 1e-4 (relative normal velocity), KE after/before 1 +- 1e-4, momentum conserved to round-off.
TEST_CASE("elastic normal impact sphere-sphere: contact time and peak overlap and COR and energy",
          "[dem][impact]") {
  const sc::Scene s = load("normal_impact_pair_elastic");
  const double dt = s.world.dt;
  REQUIRE(dt <= 5.36578e-5 / 200.0);
  const double ke0 = kinetic_energy(s.world.particles);
  const sc::Result r = run(s);
  REQUIRE(r.status == dem::StepStatus::ok);
  REQUIRE(r.last_contact_time < r.final_world.time);
  check_contact_time(r, dt, 5.36578e-5);
  CHECK_THAT(r.max_overlap, WithinRel(1.70798e-6, 1e-3));
  CHECK_THAT(measure(r, "restitution"), WithinAbs(1.0, 1e-4));
  CHECK_THAT(kinetic_energy(r.final_world.particles) / ke0, WithinAbs(1.0, 1e-4));
  const Vec3 p = kMass * (final_motion(r, 0).v + final_motion(r, 1).v);  // initial momentum is zero
  CHECK(p.norm() <= 1e-12 * kMass * 0.05);
  // symmetric rebound: each sphere leaves at 0.05 m/s
  CHECK_THAT(final_motion(r, 0).v.x(), WithinAbs(-0.05, 0.05 * 1e-4));
  CHECK_THAT(final_motion(r, 1).v.x(), WithinAbs(0.05, 0.05 * 1e-4));
}

// §3.2 table, sphere-wall, P0, v = 0.1 m/s, dt = 3.5e-7 s <= t_c0/200. beta_n varied in code.
// "full" (PFC dp_mode 0, dashpot may pull, contact ends when the overlap returns to zero):
//   e = exp(-beta pi / sqrt(1 - beta^2)) +- 3e-3 absolute, t_c = pi/omega_d +- 2 dt.
// "no_tension" (total normal force clipped at zero): e from Schwager & Poeschel (2007) +- 3e-3 absolute
//   (the engine keeps the contact until the overlap returns to zero, at zero force, so only e is checked).
// Contact time at beta = 0.9: the dashpot acts on v(t - dt/2) = v - a dt/2, i.e. the scheme integrates the
// continuous law with mass m' = m - c dt/2 = m (1 - eps), eps = beta omega_n dt, whose contact time is
// t_c' = pi (1 - eps) / (omega_n sqrt(1 - beta^2 - eps)) = t_c (1 + eps (2 beta^2 - 1) / (2 (1 - beta^2))).
// The shift is below 1 dt for beta <= 0.7 (VALIDATION's t_c asserted as is) but 10.6 dt at beta = 0.9 for
// any dt (the exit is so slow, e = 0.0015, that t_c is ill-conditioned), so there t_c' +- 2 dt is asserted.
TEST_CASE("damped normal impact sphere-wall: COR table in full and no-tension modes", "[dem][impact]") {
  struct Row {
    double beta, e_full, tc_omega, e_no_tension;
  };
  const std::vector<Row> rows{{0.05, 0.854468, 3.14553, 0.858758}, {0.1, 0.729248, 3.15742, 0.744079},
                              {0.3, 0.372326, 3.29328, 0.450975},  {0.5, 0.163034, 3.62760, 0.298436},
                              {0.7, 0.045988, 4.39911, 0.210285},  {0.9, 0.001524, 7.20731, 0.155283}};
  for (const Row& row : rows) {
    for (const dem::DashpotMode mode : {dem::DashpotMode::full, dem::DashpotMode::no_tension}) {
      sc::Scene s = load("normal_impact_wall_beta07");
      s.world.model.ball_wall.beta_n = row.beta;
      s.world.model.dashpot_mode = mode;
      const double dt = s.world.dt;
      const sc::Result r = run(s);
      REQUIRE(r.status == dem::StepStatus::ok);
      REQUIRE(r.last_contact_time < r.final_world.time);
      CAPTURE(row.beta, dem::to_string(mode));
      if (mode == dem::DashpotMode::full) {
        CHECK_THAT(measure(r, "restitution"), WithinAbs(row.e_full, 3e-3));
        if (row.beta <= 0.7) {
          check_contact_time(r, dt, row.tc_omega / kOmegaWall);
        } else {
          const double eps = row.beta * kOmegaWall * dt;
          check_contact_time(r, dt,
                             kPi * (1.0 - eps) / (kOmegaWall * std::sqrt(1.0 - row.beta * row.beta - eps)));
        }
      } else {
        CHECK_THAT(measure(r, "restitution"), WithinAbs(row.e_no_tension, 3e-3));
      }
    }
  }
}

// §3.2, beta = 0.7, "full" mode, P0, 0.1 m/s. Sphere-wall (dt = 3.5e-7 s): e = 0.045988 +- 3e-3,
// t_c = 1.06258e-4 s +- 2 dt, delta_max = 1.10765e-6 m (0.5 %). Sphere-sphere, relative 0.1 m/s
// (dt = 2.5e-7 s): e = 0.045988 +- 3e-3, t_c = 7.5136e-5 s +- 2 dt, delta_max = 7.8322e-7 m (0.5 %);
// no-tension e = 0.210285 +- 3e-3 for both.
TEST_CASE("damped normal impact at beta = 0.7: COR and contact time and peak overlap", "[dem][impact]") {
  struct Case {
    const char* scene;
    double tc, delta_max;
  };
  for (const Case& c : {Case{"normal_impact_wall_beta07", 1.06258e-4, 1.10765e-6},
                        Case{"normal_impact_pair_beta07", 7.5136e-5, 7.8322e-7}}) {
    CAPTURE(c.scene);
    sc::Scene s = load(c.scene);
    const double dt = s.world.dt;
    const sc::Result r = run(s);
    REQUIRE(r.status == dem::StepStatus::ok);
    REQUIRE(r.last_contact_time < r.final_world.time);
    CHECK_THAT(measure(r, "restitution"), WithinAbs(0.045988, 3e-3));
    check_contact_time(r, dt, c.tc);
    CHECK_THAT(r.max_overlap, WithinRel(c.delta_max, 5e-3));

    s.world.model.dashpot_mode = dem::DashpotMode::no_tension;
    const sc::Result rn = run(s);
    REQUIRE(rn.last_contact_time < rn.final_world.time);
    CHECK_THAT(measure(rn, "restitution"), WithinAbs(0.210285, 3e-3));
  }
}

// §1.3 Chung & Ooi Test 3, linear model: P0 sphere on a wall at 3.9 m/s, beta_n = -ln e/sqrt(pi^2 + ln^2 e)
// set in code, dt = 3.5e-7 s <= t_c0/200. Expected e_out = e_in ("full" mode) and the "no-tension"
// column, both +- 3e-3 absolute (independent of R, rho, kn and v).
TEST_CASE("Chung & Ooi Test 3: COR in = COR out", "[dem][impact][chung_ooi]") {
  struct Row {
    double e_in, e_no_tension;
  };
  for (const Row& row :
       {Row{0.2, 0.3249}, Row{0.4, 0.4720}, Row{0.6, 0.6323}, Row{0.8, 0.8081}, Row{1.0, 1.0}}) {
    CAPTURE(row.e_in);
    sc::Scene s = load("chung_ooi_test3");
    s.world.model.ball_wall.beta_n = beta_for(row.e_in);
    const sc::Result r = run(s);
    REQUIRE(r.last_contact_time < r.final_world.time);
    CHECK_THAT(measure(r, "restitution"), WithinAbs(row.e_in, 3e-3));

    s.world.model.dashpot_mode = dem::DashpotMode::no_tension;
    const sc::Result rn = run(s);
    REQUIRE(rn.last_contact_time < rn.final_world.time);
    CHECK_THAT(measure(rn, "restitution"), WithinAbs(row.e_no_tension, 3e-3));
  }
}

// §1.4 "Test 4-L": P0 sphere on a wall, mu = 0.092, e = 0.98 (beta_n = 0.006431), beta_s = 0, |v| = 0.1 m/s,
// incident angle theta (from the normal) set in code, dt = 3.5e-7 s. Sliding rows (theta >= 35 deg):
// e_t = v_t'/v_t and paper spin omega R / v = -omega_y R / v within 0.2 %, contact-point rebound angle
// atan((v_x' - R omega_y') / v_z') within 0.1 deg; normal COR 0.98 +- 3e-3 (COR tolerance of §1.3/§3.2).
TEST_CASE("Chung & Ooi Test 4-L: oblique impact in the sliding regime", "[dem][impact][chung_ooi]") {
  struct Row {
    double theta_deg, e_t, spin, rebound_deg;
  };
  const std::vector<Row> rows{{35, 0.73985, -0.37304, 3.658},  {40, 0.78291, -0.34886, 11.621},
                              {45, 0.81784, -0.32202, 20.296}, {50, 0.84715, -0.29273, 29.488},
                              {60, 0.89483, -0.22770, 48.159}, {70, 0.93370, -0.15576, 65.086},
                              {80, 0.96788, -0.07908, 78.983}, {85, 0.98406, -0.03969, 84.812}};
  const double v = 0.1;
  for (const Row& row : rows) {
    CAPTURE(row.theta_deg);
    sc::Scene s = load("chung_ooi_test4");
    const double th = row.theta_deg * kPi / 180.0;
    set_motion(s, 0, Vec3(v * std::sin(th), 0.0, -v * std::cos(th)));
    const sc::Result r = run(s);
    REQUIRE(r.last_contact_time < r.final_world.time);
    const Motion m = final_motion(r, 0);
    CHECK_THAT(m.v.x() / (v * std::sin(th)), WithinRel(row.e_t, 2e-3));
    CHECK_THAT(-m.w.y() * kR / v, WithinRel(row.spin, 2e-3));
    const double rebound = std::atan((m.v.x() - kR * m.w.y()) / m.v.z()) * 180.0 / kPi;
    CHECK_THAT(rebound, WithinAbs(row.rebound_deg, 0.1));
    CHECK_THAT(m.v.z() / (v * std::cos(th)), WithinAbs(0.98, 3e-3));
    CHECK(std::abs(m.v.y()) + std::abs(m.w.x()) + std::abs(m.w.z()) == 0.0);  // stays in the x-z plane
  }
}

// §1.5 Chung & Ooi Test 5, linear model: P0 sphere on a wall, mu = 0.3, e = 1 (beta_n = 0), beta_s = 0,
// v_n = 0.1 m/s, v_t = Psi1 mu v_n set in code, dt = 3.5e-7 s. Sliding branch Psi1 >= 7:
// normalised paper spin -omega_y R / (mu v_n) = -5.0 and Psi2 = v_cp,t' / (mu v_n') = Psi1 - 7, both 0.2 %.
TEST_CASE("Chung & Ooi Test 5: varying tangential speed on the sliding branch", "[dem][impact][chung_ooi]") {
  const double mu = 0.3, vn = 0.1;
  for (const double psi1 : {8.0, 10.0, 12.3, 20.0}) {
    CAPTURE(psi1);
    sc::Scene s = load("chung_ooi_test5");
    set_motion(s, 0, Vec3(psi1 * mu * vn, 0.0, -vn));
    const sc::Result r = run(s);
    REQUIRE(r.last_contact_time < r.final_world.time);
    const Motion m = final_motion(r, 0);
    CHECK_THAT(-m.w.y() * kR / (mu * vn), WithinRel(-5.0, 2e-3));
    CHECK_THAT((m.v.x() - kR * m.w.y()) / (mu * m.v.z()), WithinRel(psi1 - 7.0, 2e-3));
  }
}

// §1.6 Chung & Ooi Test 6, linear model: P0 sphere with initial spin omega0 about y only, on a wall,
// v_n = 0.2 m/s, mu = 0.4, e = 0.5 (beta_n = 0.215454), beta_s = 0, "full" mode, dt = 5e-9 s = t_c0/15000
// (VALIDATION's 1e-5 is a converged-dt figure; at t_c0/200 the lagged-velocity dashpot leaves a first-order
// residual c * delta_last in the normal impulse, 3.6e-4 on the ratio, see the scene file).
// chi = 3.5 mu (1+e) v_n / v_cp, v_cp = omega0 R. Sliding branch (chi < 1): v_cp'/v_cp = 1 - chi (1e-5 abs),
// |v_t'| = mu (1+e) v_n = 0.12 m/s and omega' = omega0 - 2.5 mu (1+e) v_n / R (1e-5 relative on the change).
TEST_CASE("Chung & Ooi Test 6: initial spin only on the sliding branch", "[dem][impact][chung_ooi]") {
  const double mu = 0.4, e = 0.5, vn = 0.2;
  for (const double chi : {0.187, 0.551, 0.979}) {
    CAPTURE(chi);
    sc::Scene s = load("chung_ooi_test6");
    const double vcp = 3.5 * mu * (1.0 + e) * vn / chi;
    const double w0 = vcp / kR;
    set_motion(s, 0, Vec3(0.0, 0.0, -vn), Vec3(0.0, w0, 0.0));
    const sc::Result r = run(s);
    REQUIRE(r.last_contact_time < r.final_world.time);
    const Motion m = final_motion(r, 0);
    const double vcp0 = -kR * w0;  // contact-point velocity v_x - R omega_y before
    const double vcp1 = m.v.x() - kR * m.w.y();
    CHECK_THAT(vcp1 / vcp0, WithinAbs(1.0 - chi, 1e-5));
    CHECK_THAT(std::abs(m.v.x()), WithinRel(mu * (1.0 + e) * vn, 1e-5));  // 0.12 m/s
    // spin slowed by 2.5 mu (1+e) v_n / R = 0.3 m/s / R
    CHECK_THAT(kR * (m.w.y() - w0), WithinRel(-2.5 * mu * (1.0 + e) * vn, 1e-5));
  }
}

// §1.7 Chung & Ooi Test 7, linear model: two P0 spheres approaching along x at 0.2 m/s each with spins
// +w e_y and -w e_y (set in code): the contact points move together, no tangential force. mu = 0.4,
// beta_s = 0, no rolling resistance, dt = 2.5e-7 s. Expected omega' = omega0 (relative 1e-10),
// |v_t'| < 1e-10 m/s for both spheres; normal rebound unaffected, e = 0.5 +- 3e-3 (§3.2 tolerance).
TEST_CASE("Chung & Ooi Test 7: equal and opposite spins", "[dem][impact][chung_ooi]") {
  for (const double w : {1.0, 10.0, 100.0, 1000.0}) {
    CAPTURE(w);
    sc::Scene s = load("chung_ooi_test7");
    set_motion(s, 0, Vec3(0.2, 0.0, 0.0), Vec3(0.0, w, 0.0));
    set_motion(s, 1, Vec3(-0.2, 0.0, 0.0), Vec3(0.0, -w, 0.0));
    const sc::Result r = run(s);
    REQUIRE(r.last_contact_time < r.final_world.time);
    const Motion a = final_motion(r, 0), b = final_motion(r, 1);
    CHECK(std::abs(a.w.y() - w) <= 1e-10 * w);
    CHECK(std::abs(b.w.y() + w) <= 1e-10 * w);
    CHECK(std::abs(a.w.x()) + std::abs(a.w.z()) + std::abs(b.w.x()) + std::abs(b.w.z()) <= 1e-10 * w);
    CHECK(Vec3(0.0, a.v.y(), a.v.z()).norm() < 1e-10);
    CHECK(Vec3(0.0, b.v.y(), b.v.z()).norm() < 1e-10);
    CHECK_THAT(measure(r, "restitution"), WithinAbs(0.5, 3e-3));
  }
}

// §1.8 Chung & Ooi Test 8, linear model: P0 sphere (R1 = 1.5 mm) on a sphere with R2 = 5 R1 and 1000 times
// the density, at rest; v_n = 0.02 m/s (see the scene file), spin omega0 about y from chi (set in code),
// mu = 0.4, e = 0.5 (beta_n = 0.215454, m_eff = m1 m2/(m1+m2)), beta_s = 0, "full" mode, dt = 5e-9 s (as
// Test 6). chi and v_cp are relative quantities; since R^2/I = 2.5/m for both spheres, the mobility
// 1/m1 + 1/m2 + R1^2/I1 + R2^2/I2 = 3.5/m_eff and the sliding branch is v_cp'/v_cp = 1 - chi for any mass
// ratio (1e-5 absolute, as Test 6).
TEST_CASE("Chung & Ooi Test 8: small sphere on a large dense sphere on the sliding branch",
          "[dem][impact][chung_ooi]") {
  const double mu = 0.4, e = 0.5, vn = 0.02;
  const double r2 = 7.5e-3;
  for (const double chi : {0.358, 0.979}) {
    CAPTURE(chi);
    sc::Scene s = load("chung_ooi_test8");
    const double vcp = 3.5 * mu * (1.0 + e) * vn / chi;
    const double w0 = vcp / kR;
    set_motion(s, 0, Vec3(0.0, 0.0, -vn), Vec3(0.0, w0, 0.0));
    const sc::Result r = run(s);
    REQUIRE(r.last_contact_time < r.final_world.time);
    const Motion a = final_motion(r, 0), b = final_motion(r, 1);
    // relative contact-point velocity at the initial normal n = +z: (v1 - R1 w1 x n) - (v2 + R2 w2 x n)
    const Vec3 n = Vec3::UnitZ();
    const Vec3 rel0 = Vec3(0.0, 0.0, -vn) - kR * Vec3(0.0, w0, 0.0).cross(n);
    const Vec3 rel1 = (a.v - kR * a.w.cross(n)) - (b.v + r2 * b.w.cross(n));
    CHECK_THAT(rel1.x() / rel0.x(), WithinAbs(1.0 - chi, 1e-5));
  }
}

// §3.4 exact no-slip solutions of the incremental shear spring: P0 sphere on a wall, beta_n = beta_s = 0,
// no initial spin, theta = 30 deg, |v| = 0.1 m/s, dt = 3.5e-7 s. r = sqrt(3.5 ks/kn):
//   ks/kn = 2/7 (ks = 1.8e4, mu = 0.5): e_t = 3/7, paper spin R omega'/v_t = -10/7 (-omega_y R / v_t),
//     contact-point velocity ratio cos(pi) = -1;
//   ks/kn = 8/7 (ks = 7.2e4, mu = 0.8, set in code): e_t = 1, omega' = 0, contact-point ratio cos(2 pi) = 1.
// Tolerance 1e-4 relative (absolute 1e-4 of v_t for the zero spin).
TEST_CASE("tangential spring exact cases ks/kn = 2/7 and 8/7", "[dem][impact]") {
  struct Case {
    double ks, mu, e_t, spin, cp_ratio;
  };
  const double th = 30.0 * kPi / 180.0, v = 0.1;
  for (const Case& c : {Case{1.8e4, 0.5, 3.0 / 7.0, -10.0 / 7.0, -1.0}, Case{7.2e4, 0.8, 1.0, 0.0, 1.0}}) {
    CAPTURE(c.ks);
    sc::Scene s = load("chung_ooi_tangential_spring");
    s.world.model.ball_wall.ks = c.ks;
    s.world.model.ball_wall.mu = c.mu;
    const double vt = v * std::sin(th);
    set_motion(s, 0, Vec3(vt, 0.0, -v * std::cos(th)));
    const sc::Result r = run(s);
    REQUIRE(r.last_contact_time < r.final_world.time);
    const Motion m = final_motion(r, 0);
    CHECK_THAT(m.v.x() / vt, WithinRel(c.e_t, 1e-4));
    if (c.spin != 0.0)
      CHECK_THAT(-m.w.y() * kR / vt, WithinRel(c.spin, 1e-4));
    else
      CHECK_THAT(-m.w.y() * kR / vt, WithinAbs(0.0, 1e-4));
    CHECK_THAT((m.v.x() - kR * m.w.y()) / vt, WithinRel(c.cp_ratio, 1e-4));
  }
}
