// Average contact stress (Love-Weber / Christoffersen), VALIDATION.md section 3.7, and the volume
// helpers of dem/averaging.hpp.
//
// Conventions assumed (VALIDATION.md section 0): stress sign 5 (F^c = force on body 2 by body 1,
// L^c = x2 - x1, compression negative); P0 stiffness kn = 6.3e4 N/m, R = 1.5 mm, uniform overlap
// delta = 1e-5 m, so F = kn delta = 0.63 N and a = 2R - delta = 2.99e-3 m. Forces are those of step 0:
// one dem::step with fixed particles and zero velocities (no dashpot, no shear force).
//
// The engine has no periodic boundaries, so each lattice is larger than the measurement box, and only
// contacts whose contact point lies in an interior box of k^3 whole unit cells count (V = box volume).
// The box is offset by 1/8 of a cell from the lattice: every contact point has coordinates that are
// multiples of a quarter cell, so none lies on the box boundary.
// Tolerance 1e-10 relative: pure arithmetic (rounding of the positions shifts delta by ~1e-13 relative).
#include <catch2/catch.hpp>
#include <cmath>
#include <iomanip>
#include <string>

#include "dem/averaging.hpp"
#include "dem/scene/scene.hpp"
#include "dem/world.hpp"

namespace {

constexpr double kKn = 6.3e4;
constexpr double kR = 1.5e-3;
constexpr double kDelta = 1e-5;
constexpr double kF = kKn * kDelta;     // 0.63 N
constexpr double kA = 2 * kR - kDelta;  // 2.99e-3 m

std::string scene_path(const std::string& name) {
  return std::string(RINGSHEAR_SOURCE_DIR) + "/tests/verification/" + name;
}

bool rel_close(double measured, double expected, double tol) {
  return std::abs(measured - expected) <= tol * std::abs(expected);
}

struct BoxResult {
  dem::Mat3 sigma;
  std::int64_t contacts = 0;  // contacts counted in the box
  double sum_fl = 0.0;        // sum of F.L over them
};

// Loads a lattice scene with cubic cell side `cell`, computes the step-0 forces and averages over the
// box [lo, lo + k*cell]^3 with lo = (m + 1/8) cell.
BoxResult lattice_box_stress(const std::string& file, double cell, int m, int k) {
  dem::scene::Scene s = dem::scene::load_scene(scene_path(file));
  dem::World& w = s.world;
  REQUIRE(w.fixed_particles);
  REQUIRE(dem::step(w) == dem::StepStatus::ok);
  const double lo = (m + 0.125) * cell;
  const double hi = lo + k * cell;
  dem::StressOptions opt;
  opt.inside = [lo, hi](const dem::Vec3& p) {
    return p.x() > lo && p.x() < hi && p.y() > lo && p.y() < hi && p.z() > lo && p.z() < hi;
  };
  const double volume = std::pow(k * cell, 3);
  BoxResult r;
  r.sigma = dem::contact_stress(w, volume, opt);
  const auto& P = w.particles;
  const auto& nb = w.nb;
  for (dem::Index i = 0; i < P.size(); ++i)
    for (dem::Index p = nb.row_start[i]; p < nb.row_start[i + 1]; ++p) {
      if (!nb.pair_active[p]) continue;
      const dem::Index j = nb.pair_j[p];
      const dem::Vec3 mid = 0.5 * (P.x[i] + P.x[j]);
      if (!opt.inside(mid)) continue;
      ++r.contacts;
      r.sum_fl += (-nb.pair_force[p]).dot(P.x[j] - P.x[i]);
    }
  return r;
}

void check_isotropic(const dem::Mat3& s, double expected, double tol) {
  for (int a = 0; a < 3; ++a) {
    INFO(std::setprecision(12) << "sigma_" << a << a << " = " << s(a, a) << " Pa, expected " << expected);
    CHECK(rel_close(s(a, a), expected, tol));
  }
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      if (a != b) {
        INFO("sigma_" << a << b << " = " << s(a, b));
        CHECK(std::abs(s(a, b)) <= tol * std::abs(expected));
      }
}

// Volume of the lens of two spheres as two spherical caps, independent of the engine's formula.
double lens_by_caps(double r1, double r2, double d) {
  const double x = (d * d + r1 * r1 - r2 * r2) / (2 * d);  // plane of intersection from centre 1
  const double h1 = r1 - x;
  const double h2 = r2 - (d - x);
  return dem::kPi * h1 * h1 * (3 * r1 - h1) / 3 + dem::kPi * h2 * h2 * (3 * r2 - h2) / 3;
}

}  // namespace

TEST_CASE("simple cubic packing: sigma = -F/a^2 = -70469.0 Pa (VALIDATION 3.7)", "[dem][stress]") {
  const int k = 3;
  const BoxResult r = lattice_box_stress("packing_sc.toml", kA, 1, k);
  CHECK(r.contacts == 3 * k * k * k);  // 3 contacts per ball, 1 ball per cell
  const double expected = -kF / (kA * kA);
  CHECK(expected == Approx(-70469.0).margin(0.05));
  check_isotropic(r.sigma, expected, 1e-10);
  // mean stress identity p = N_c F a / (3 V) = (1/(3V)) sum F.L
  const double v = std::pow(k * kA, 3);
  CHECK(rel_close(dem::mean_stress_p(r.sigma), static_cast<double>(r.contacts) * kF * kA / (3 * v), 1e-10));
  CHECK(rel_close(dem::mean_stress_p(r.sigma), r.sum_fl / (3 * v), 1e-12));
}

TEST_CASE("BCC packing: sigma = -sqrt3 F/a^2 = -122055.9 Pa (VALIDATION 3.7)", "[dem][stress]") {
  const int k = 3;
  const BoxResult r = lattice_box_stress("packing_bcc.toml", 2 * kA / std::sqrt(3.0), 1, k);
  CHECK(r.contacts == 8 * k * k * k);  // 4 contacts per ball, 2 balls per cell
  const double expected = -std::sqrt(3.0) * kF / (kA * kA);
  CHECK(expected == Approx(-122055.9).margin(0.05));
  check_isotropic(r.sigma, expected, 1e-10);
}

TEST_CASE("FCC packing: sigma = -2 sqrt2 F/a^2 = -199316.5 Pa (VALIDATION 3.7)", "[dem][stress]") {
  const int k = 3;
  const BoxResult r = lattice_box_stress("packing_fcc.toml", std::sqrt(2.0) * kA, 1, k);
  CHECK(r.contacts == 24 * k * k * k);  // 6 contacts per ball, 4 balls per cell
  const double expected = -2 * std::sqrt(2.0) * kF / (kA * kA);
  CHECK(expected == Approx(-199316.5).margin(0.05));
  check_isotropic(r.sigma, expected, 1e-10);
  const double v = std::pow(k * std::sqrt(2.0) * kA, 3);
  CHECK(rel_close(dem::mean_stress_p(r.sigma), static_cast<double>(r.contacts) * kF * kA / (3 * v), 1e-10));
}

TEST_CASE("anisotropic simple cubic: index order of sigma_ij (VALIDATION 3.7)", "[dem][stress]") {
  // overlaps 1e-5, 2e-5, 0.5e-5 m along x, y, z; explicit particles (the lattice generator is cubic)
  const dem::Vec3 delta(1e-5, 2e-5, 0.5e-5);
  const dem::Vec3 a = dem::Vec3::Constant(2 * kR) - delta;
  dem::World w;
  w.model.ball_ball = {kKn, 6.0e4, 0.5, 0, 0, 0};
  w.model.rolling = dem::RollingModel::none;
  w.fixed_particles = true;
  const int n = 6;
  for (int kz = 0; kz < n; ++kz)
    for (int ky = 0; ky < n; ++ky)
      for (int kx = 0; kx < n; ++kx)
        w.particles.add_sphere(dem::Vec3(kx * a.x(), ky * a.y(), kz * a.z()), kR, 2600);
  w.set_auto_timestep();
  REQUIRE(dem::step(w) == dem::StepStatus::ok);
  const int k = 3;
  const dem::Vec3 lo = 1.125 * a;
  const dem::Vec3 hi = lo + k * a;
  dem::StressOptions opt;
  opt.inside = [lo, hi](const dem::Vec3& p) {
    return (p.array() > lo.array()).all() && (p.array() < hi.array()).all();
  };
  const double volume = k * a.x() * k * a.y() * k * a.z();
  const dem::Mat3 s = dem::contact_stress(w, volume, opt);
  const double sxx = -kKn * delta.x() / (a.y() * a.z());
  const double syy = -kKn * delta.y() / (a.x() * a.z());
  const double szz = -kKn * delta.z() / (a.x() * a.y());
  CHECK(sxx == Approx(-70587.4).margin(0.05));
  CHECK(syy == Approx(-140702.7).margin(0.05));
  CHECK(szz == Approx(-35352.7).margin(0.05));
  INFO("sigma = " << s(0, 0) << ", " << s(1, 1) << ", " << s(2, 2));
  CHECK(rel_close(s(0, 0), sxx, 1e-10));
  CHECK(rel_close(s(1, 1), syy, 1e-10));
  CHECK(rel_close(s(2, 2), szz, 1e-10));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (i != j) CHECK(std::abs(s(i, j)) <= 1e-10 * std::abs(szz));
}

TEST_CASE("27-ball block between six walls: -70626.4 Pa with walls, -47136.8 Pa without (VALIDATION 3.7)",
          "[dem][stress][walls]") {
  dem::scene::Scene sc = dem::scene::load_scene(scene_path("packing_sc_block27_walls.toml"));
  dem::World& w = sc.world;
  REQUIRE(dem::step(w) == dem::StepStatus::ok);
  CHECK(dem::active_pair_contacts(w) == 54);  // 3 directions x 18
  CHECK(dem::active_wall_contacts(w) == 54);  // 6 walls x 9
  const double L = 2 * kA + 2 * (kR - kDelta);
  CHECK(L == Approx(8.96e-3).epsilon(1e-14));
  const double vol = L * L * L;
  // each wall carries n^2 F = 5.67 N
  for (const dem::Wall& wall : w.walls) {
    INFO(wall.name << " force " << wall.force.transpose());
    CHECK(rel_close(wall.force.norm(), 9 * kF, 1e-10));
    CHECK(wall.contacts == 9);
  }
  dem::StressOptions with_walls;
  with_walls.include_walls = true;
  const dem::Mat3 s_w = dem::contact_stress(w, vol, with_walls);
  const double expected_w = -9 * kF / (L * L);
  CHECK(expected_w == Approx(-70626.4).margin(0.05));
  check_isotropic(s_w, expected_w, 1e-10);

  const dem::Mat3 s_bb = dem::contact_stress(w, vol);
  const double expected_bb = -18 * kF * kA / vol;
  CHECK(expected_bb == Approx(-47136.8).margin(0.05));
  check_isotropic(s_bb, expected_bb, 1e-10);
}

TEST_CASE("cylindrical frame recovers tau_theta_z that Cartesian averaging cancels", "[dem][stress]") {
  // Two rings of K loaded pairs about an axis through c (along z), at angles theta_k = 2 pi k / K.
  //  ring 1: A at radius r0, B = A + a e_z; A moves along e_theta at u -> shear force on B by A
  //          Fs = ks dt u e_theta (one step of the incremental spring, below the Coulomb cap).
  //  ring 2: C at radius r1, D = C + a e_r; C moves along e_z at u -> shear on D by C Fs e_z.
  // Cylindrical (r, theta, z): sum F L^T = K [Fn a e_z e_z + Fs a e_theta e_z + Fn a e_r e_r + Fs a e_z e_r].
  // Cartesian: the e_theta e_z and e_z e_r terms average to zero; e_r e_r -> (K/2)(e_x e_x + e_y e_y).
  const int K = 8;
  const double ks = 6.0e4, dt = 1e-6, u = 0.1;
  const double r0 = 0.02, r1 = 0.03;
  const dem::Vec3 c(0.1, -0.05, 0.3);
  dem::World w;
  w.model.ball_ball = {kKn, ks, 0.5, 0, 0, 0};
  w.model.rolling = dem::RollingModel::none;
  w.fixed_particles = true;
  w.dt = dt;
  for (int k = 0; k < K; ++k) {
    const double th = 2 * dem::kPi * k / K;
    const dem::Vec3 er(std::cos(th), std::sin(th), 0), et(-std::sin(th), std::cos(th), 0), ez(0, 0, 1);
    const dem::Vec3 xa = c + r0 * er;
    w.particles.add_sphere(xa, kR, 2600, u * et);
    w.particles.add_sphere(xa + kA * ez, kR, 2600);
    const dem::Vec3 xc = c + r1 * er;
    w.particles.add_sphere(xc, kR, 2600, u * ez);
    w.particles.add_sphere(xc + kA * er, kR, 2600);
  }
  REQUIRE(dem::step(w) == dem::StepStatus::ok);
  REQUIRE(dem::active_pair_contacts(w) == 2 * K);
  const double fs = ks * dt * u;
  const double vol = 1e-6;
  const double scale_n = K * kF * kA / vol, scale_s = K * fs * kA / vol;

  dem::StressOptions cyl;
  cyl.frame = dem::StressFrame::cylindrical;
  cyl.axis_point = c;
  cyl.axis = dem::Vec3(0, 0, 2);  // need not be normalised
  const dem::Mat3 s = dem::contact_stress(w, vol, cyl);
  dem::Mat3 expected = dem::Mat3::Zero();
  expected(0, 0) = -scale_n;  // rr
  expected(2, 2) = -scale_n;  // zz
  expected(1, 2) = -scale_s;  // theta z : F_theta L_z
  expected(2, 0) = -scale_s;  // z r     : F_z L_r
  INFO("cylindrical sigma =\n" << s << "\nexpected\n" << expected);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) CHECK(std::abs(s(i, j) - expected(i, j)) <= 1e-10 * scale_n);
  CHECK(rel_close(s(1, 2), -scale_s, 1e-9));

  const dem::Mat3 sc = dem::contact_stress(w, vol);
  dem::Mat3 expected_c = dem::Mat3::Zero();
  expected_c(0, 0) = expected_c(1, 1) = -0.5 * scale_n;
  expected_c(2, 2) = -scale_n;
  INFO("Cartesian sigma =\n" << sc);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) CHECK(std::abs(sc(i, j) - expected_c(i, j)) <= 1e-10 * scale_n);
  // the shear components really cancel (not merely small compared with the normal ones)
  CHECK(std::abs(sc(0, 2)) + std::abs(sc(1, 2)) + std::abs(sc(2, 0)) + std::abs(sc(2, 1)) <= 1e-9 * scale_s);
}

TEST_CASE("deviatoric stress q = sqrt(3 J2) and mean stress p on known tensors", "[dem][stress]") {
  // triaxial: sigma1 = -300, sigma2 = sigma3 = -100 -> q = |sigma1 - sigma3| = 200, p = 500/3
  dem::Mat3 t = dem::Vec3(-300, -100, -100).asDiagonal();
  CHECK(dem::deviatoric_stress_q(t) == Approx(200.0).epsilon(1e-12));
  CHECK(dem::mean_stress_p(t) == Approx(500.0 / 3).epsilon(1e-12));
  // pure shear tau -> J2 = tau^2, q = sqrt3 tau, p = 0
  dem::Mat3 sh = dem::Mat3::Zero();
  sh(0, 1) = sh(1, 0) = 7.0;
  CHECK(dem::deviatoric_stress_q(sh) == Approx(std::sqrt(3.0) * 7.0).epsilon(1e-12));
  CHECK(dem::mean_stress_p(sh) == 0.0);
  // hydrostatic -> q = 0
  CHECK(dem::deviatoric_stress_q(-5.0 * dem::Mat3::Identity()) <= 1e-12);
  // general symmetric tensor: J2 = (1/2) s_dev : s_dev, computed independently; invariant under rotation
  dem::Mat3 g;
  g << -10, 2, -3, 2, -20, 4, -3, 4, -5;
  const dem::Mat3 dev = g - g.trace() / 3 * dem::Mat3::Identity();
  const double q_ref = std::sqrt(1.5 * (dev.array() * dev.array()).sum());
  CHECK(dem::deviatoric_stress_q(g) == Approx(q_ref).epsilon(1e-12));
  const dem::Mat3 rot = Eigen::AngleAxisd(0.7, dem::Vec3(1, 2, 3).normalized()).toRotationMatrix();
  CHECK(dem::deviatoric_stress_q(rot * g * rot.transpose()) == Approx(q_ref).epsilon(1e-12));
  CHECK(dem::mean_stress_p(g) == Approx(35.0 / 3).epsilon(1e-12));
}

TEST_CASE("lens volume of two spheres against closed forms", "[dem][stress][volume]") {
  const double R = 1.5e-3;
  const double vs = 4.0 / 3.0 * dem::kPi * R * R * R;
  // disjoint and touching
  CHECK(dem::lens_volume(R, 2 * R, 3.5 * R) == 0.0);
  CHECK(dem::lens_volume(R, 2 * R, 3.0 * R) == 0.0);
  // contained: the smaller sphere, whichever argument it is
  CHECK(dem::lens_volume(R, 3 * R, 1.2 * R) == Approx(vs).epsilon(1e-12));
  CHECK(dem::lens_volume(3 * R, R, 0.0) == Approx(vs).epsilon(1e-12));
  CHECK(dem::lens_volume(3 * R, R, 2.0 * R) == Approx(vs).epsilon(1e-12));  // internally tangent
  // two equal spheres at d = R: 5 pi R^3 / 12
  CHECK(dem::lens_volume(R, R, R) == Approx(5 * dem::kPi * R * R * R / 12).epsilon(1e-12));
  // coincident equal spheres: the whole sphere
  CHECK(dem::lens_volume(R, R, 0.0) == Approx(vs).epsilon(1e-12));
  // general overlaps against the two-cap formula
  // (partial overlap for |r1 - r2| = R < d < r1 + r2 = 3R)
  for (double d : {1.05, 1.5, 2.0, 2.5, 2.95}) {
    INFO("d/R = " << d);
    const double ref = lens_by_caps(R, 2 * R, d * R);
    REQUIRE(ref > 0.0);
    REQUIRE(ref < vs);
    CHECK(dem::lens_volume(R, 2 * R, d * R) == Approx(ref).epsilon(1e-10));
    CHECK(dem::lens_volume(2 * R, R, d * R) == Approx(ref).epsilon(1e-10));
  }
  // continuity at the tangent limits
  CHECK(dem::lens_volume(R, 2 * R, 3 * R * (1 - 1e-9)) <= 1e-12 * vs);
  CHECK(dem::lens_volume(R, 2 * R, R * (1 + 1e-9)) == Approx(vs).epsilon(1e-7));
}

TEST_CASE("solid volume in a measurement sphere", "[dem][stress][volume]") {
  const double R = 1e-3, rm = 5e-3;
  const dem::Vec3 c(0.01, 0.02, -0.03);
  dem::World w;
  w.particles.add_sphere(c + dem::Vec3(1e-3, 0, 0), R, 2600);          // fully inside
  w.particles.add_sphere(c + dem::Vec3(0, -2e-3, 1e-3), 2 * R, 2600);  // fully inside (d + 2R < rm)
  w.particles.add_sphere(c + dem::Vec3(0, 0, 5e-3), R, 2600);          // cut in half-ish by the surface
  w.particles.add_sphere(c + dem::Vec3(0, 4.5e-3, 0), 1.5 * R, 2600);  // partial
  w.particles.add_sphere(c + dem::Vec3(7e-3, 0, 0), R, 2600);          // outside
  const double d2 = std::sqrt(5.0) * 1e-3;
  const double expected = 4.0 / 3.0 * dem::kPi * (R * R * R + 8 * R * R * R) + lens_by_caps(R, rm, 5e-3) +
                          lens_by_caps(1.5 * R, rm, 4.5e-3);
  REQUIRE(d2 + 2 * R < rm);
  CHECK(dem::solid_volume_in_sphere(w, c, rm) == Approx(expected).epsilon(1e-10));
  // a measurement sphere around nothing
  CHECK(dem::solid_volume_in_sphere(w, c + dem::Vec3(1, 1, 1), rm) == 0.0);
}
