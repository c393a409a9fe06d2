// Wall geometry (dem/walls.hpp) against hand-computed normals, overlaps and contact points; rigid wall
// motion (velocity field, pose after advance_wall); the load a ball puts on a rotating annulus (force
// and torque about the axis) and on a floor after settling.
//
// Conventions: WallContact::n points from the wall to the ball, delta = overlap (> 0 in contact),
// point = contact point on the wall surface; Wall::force / torque are exerted BY the balls ON the wall,
// torque about the current axis point. Geometry tolerances: 1e-12 m / 1e-12 on unit vectors
// (coordinates are O(1) m, so rounding is ~1e-15).
#include "dem/walls.hpp"

#include <omp.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <optional>
#include <string>

#include "dem/scene/scene.hpp"
#include "dem/world.hpp"

namespace {

using dem::Vec3;

constexpr double kTol = 1e-12;

dem::Wall make_wall(dem::WallShape shape) {
  dem::Wall w;
  w.shape = shape;
  return w;
}

void check_contact(const dem::Wall& wall, const Vec3& x, double r, const Vec3& n, double delta,
                   const Vec3& point) {
  const auto c = dem::wall_contact(wall, x, r);
  INFO("ball at " << x.transpose() << ", r = " << r);
  REQUIRE(c.has_value());
  INFO("n = " << c->n.transpose() << " (expected " << n.transpose() << "), delta = " << c->delta
              << " (expected " << delta << "), point = " << c->point.transpose() << " (expected "
              << point.transpose() << ")");
  CHECK((c->n - n).norm() <= kTol);
  CHECK(std::abs(c->n.norm() - 1.0) <= kTol);
  CHECK(std::abs(c->delta - delta) <= kTol);
  CHECK((c->point - point).norm() <= kTol);
}

void check_no_contact(const dem::Wall& wall, const Vec3& x, double r) {
  const auto c = dem::wall_contact(wall, x, r);
  INFO("ball at " << x.transpose() << ": unexpected contact, delta = " << (c ? c->delta : 0.0));
  CHECK(!c.has_value());
}

// The stepping cases run single-threaded: they hold one ball, and on a loaded machine the OpenMP
// barriers of each step would cost far more than the work.
struct ThreadCount {
  int old;
  explicit ThreadCount(int n) : old(omp_get_max_threads()) { omp_set_num_threads(n); }
  ~ThreadCount() { omp_set_num_threads(old); }
  ThreadCount(const ThreadCount&) = delete;
  ThreadCount& operator=(const ThreadCount&) = delete;
};

Vec3 rot_z(double angle, const Vec3& v) {
  return Eigen::AngleAxisd(angle, Vec3::UnitZ()) * v;
}

}  // namespace

TEST_CASE("plane wall: normal, overlap, contact point, one-sided", "[dem][walls]") {
  const double r = 1e-3;
  const dem::Wall floor = make_wall(dem::PlaneWall{{0, 0, 1}, {0, 0, 1}});
  check_contact(floor, {0.3, 0.2, 1.0008}, r, {0, 0, 1}, 2e-4, {0.3, 0.2, 1.0});
  // centre already behind the plane but less than r: still pushed along +normal
  check_contact(floor, {0.3, 0.2, 0.9995}, r, {0, 0, 1}, 1.5e-3, {0.3, 0.2, 1.0});
  check_no_contact(floor, {0.3, 0.2, 1.0015}, r);
  check_no_contact(floor, {0.3, 0.2, 0.998}, r);  // fully behind: one-sided, no contact
  // margin: candidate with negative overlap
  const auto c = dem::wall_contact(floor, {0.3, 0.2, 1.0015}, r, 1e-3);
  REQUIRE(c.has_value());
  CHECK(c->delta == Approx(-5e-4).margin(kTol));

  // tilted plane through (1, 0, 0) with normal (1, 1, 0)/sqrt2
  const Vec3 n = Vec3(1, 1, 0).normalized();
  const Vec3 p0(1, 0, 0);
  const dem::Wall tilted = make_wall(dem::PlaneWall{p0, n});
  const Vec3 t = Vec3(-1, 1, 0).normalized() * 0.1 + Vec3(0, 0, 0.5);
  check_contact(tilted, p0 + t + 7e-4 * n, r, n, 3e-4, p0 + t);
}

TEST_CASE("annular plate: both sides, inner and outer edges, the hole", "[dem][walls]") {
  const double r = 1e-3;
  const Vec3 c(0.1, 0.2, 0.3), z(0, 0, 1);
  const Vec3 e(std::cos(dem::kPi / 6), std::sin(dem::kPi / 6), 0);  // azimuth 30 degrees
  const dem::Wall ann = make_wall(dem::AnnularPlate{c, z, 0.01, 0.02});
  // over the patch, above and below (two-sided)
  check_contact(ann, c + 0.015 * e + 8e-4 * z, r, z, 2e-4, c + 0.015 * e);
  check_contact(ann, c + 0.015 * e - 8e-4 * z, r, -z, 2e-4, c + 0.015 * e);
  // over the hole near the inner edge: contact with the edge circle at rho = r_in
  {
    const Vec3 d = -5e-4 * e + 3e-4 * z;
    check_contact(ann, c + 0.0095 * e + 3e-4 * z, r, d.normalized(), r - d.norm(), c + 0.01 * e);
    const Vec3 d2 = -5e-4 * e - 3e-4 * z;
    check_contact(ann, c + 0.0095 * e - 3e-4 * z, r, d2.normalized(), r - d2.norm(), c + 0.01 * e);
  }
  // beyond the outer edge, below: d = (0.4 e - 0.3 z) mm, |d| = 0.5 mm
  check_contact(ann, c + 0.0204 * e - 3e-4 * z, r, 0.8 * e - 0.6 * z, 5e-4, c + 0.02 * e);
  // in the plane of the plate, inside the hole: pushed towards the axis
  check_contact(ann, c + 0.0094 * e, r, -e, 4e-4, c + 0.01 * e);
  // in the plane, outside the outer edge
  check_contact(ann, c + 0.0207 * e, r, e, 3e-4, c + 0.02 * e);
  check_no_contact(ann, c + 0.015 * e + 1.2e-3 * z, r);
  check_no_contact(ann, c + 0.005 * e, r);   // deep in the hole
  check_no_contact(ann, c + 0.0212 * e, r);  // beyond the outer edge

  // a plate whose normal is y, without a hole
  const dem::Wall wy = make_wall(dem::AnnularPlate{{0, 0, 0}, {0, 1, 0}, 0.0, 0.05});
  check_contact(wy, {0.01, -7e-4, 0.02}, r, {0, -1, 0}, 3e-4, {0.01, 0, 0.02});
}

TEST_CASE("cylinder wall: inside, outside and beyond its axial ends", "[dem][walls]") {
  const double r = 1e-3;
  const Vec3 b(0.1, 0, 0), z(0, 0, 1);
  const Vec3 e(std::cos(dem::kPi / 3), std::sin(dem::kPi / 3), 0);  // azimuth 60 degrees
  const dem::Wall outer = make_wall(dem::CylinderWall{b, z, 0.05, 0.0, 0.1, true});
  const dem::Wall inner = make_wall(dem::CylinderWall{b, z, 0.05, 0.0, 0.1, false});
  // balls inside the cylinder, against its inner surface
  check_contact(outer, b + 0.0495 * e + 0.05 * z, r, -e, 5e-4, b + 0.05 * e + 0.05 * z);
  check_no_contact(outer, b + 0.02 * e + 0.05 * z, r);
  check_no_contact(outer, b + 0.0515 * e + 0.05 * z, r);  // outside an inside-wall
  // balls outside a post
  check_contact(inner, b + 0.0505 * e + 0.05 * z, r, e, 5e-4, b + 0.05 * e + 0.05 * z);
  check_contact(inner, b + 0.0495 * e + 0.02 * z, r, e, 1.5e-3, b + 0.05 * e + 0.02 * z);  // centre inside
  check_no_contact(inner, b + 0.0512 * e + 0.05 * z, r);
  // beyond the top end (inside-wall): contact with the rim circle
  {
    const Vec3 q = b + 0.05 * e + 0.1 * z;
    const Vec3 d = -2e-4 * e + 3e-4 * z;
    check_contact(outer, q + d, r, d.normalized(), r - d.norm(), q);
  }
  // beyond the bottom end (post): d = (0.4 e - 0.3 z) mm
  check_contact(inner, b + 0.0504 * e - 3e-4 * z, r, 0.8 * e - 0.6 * z, 5e-4, b + 0.05 * e);
  check_no_contact(outer, b + 0.0495 * e + 0.2 * z, r);
  check_no_contact(inner, b + 0.0505 * e - 0.0012 * z, r);
  // a cylinder along x
  const dem::Wall cx = make_wall(dem::CylinderWall{{0, 0, 0}, {1, 0, 0}, 0.01, -1e30, 1e30, true});
  check_contact(cx, {0.3, 0, 0.0093}, r, {0, 0, -1}, 3e-4, {0.3, 0, 0.01});
}

TEST_CASE("box wall: faces, edges, corner, centre inside the box", "[dem][walls]") {
  const double r = 1e-3;
  dem::BoxWall box;
  box.center = Vec3(1, 2, 3);
  box.axes = Eigen::AngleAxisd(dem::kPi / 6, Vec3::UnitZ()).toRotationMatrix();  // rotated 30 deg
  box.half = Vec3(0.01, 0.02, 0.03);
  const dem::Wall w = make_wall(box);
  const dem::Mat3& A = box.axes;
  auto world = [&](const Vec3& p) -> Vec3 { return box.center + A * p; };
  // faces
  check_contact(w, world({0.0108, 0.005, -0.01}), r, A.col(0), 2e-4, world({0.01, 0.005, -0.01}));
  check_contact(w, world({0.002, -0.0207, 0.01}), r, -A.col(1), 3e-4, world({0.002, -0.02, 0.01}));
  check_contact(w, world({-0.003, 0.004, 0.0309}), r, A.col(2), 1e-4, world({-0.003, 0.004, 0.03}));
  // edge (+x, +y): d = (0.3, 0.4, 0) mm
  check_contact(w, world({0.0103, 0.0204, 0.0}), r, A * Vec3(0.6, 0.8, 0), 5e-4, world({0.01, 0.02, 0.0}));
  // corner (-x, +y, -z): d = (-2, 2, -1) * 0.1 mm, |d| = 0.3 mm
  check_contact(w, world({-0.0102, 0.0202, -0.0301}), r, A * Vec3(-2, 2, -1) / 3.0, 7e-4,
                world({-0.01, 0.02, -0.03}));
  // centre inside: out through the nearest face
  check_contact(w, world({0.009, 0.001, 0.0}), r, A.col(0), r + 1e-3, world({0.01, 0.001, 0.0}));
  check_contact(w, world({0.0, 0.0, -0.0295}), r, -A.col(2), r + 5e-4, world({0.0, 0.0, -0.03}));
  // outside
  check_no_contact(w, world({0.0112, 0.0, 0.0}), r);
  check_no_contact(w, world(box.half + Vec3::Constant(8e-4)), r);  // beyond a corner, |d| = 1.39 mm > r
}

TEST_CASE("rotating and translating wall: velocity field and pose after advance_wall", "[dem][walls]") {
  dem::Wall w;
  dem::BoxWall box;
  box.center = Vec3(0.6, 0, 0);
  box.half = Vec3(0.05, 0.05, 0.05);
  w.shape = box;
  w.motion.velocity = Vec3(0.1, 0.2, 0);
  w.motion.axis_point = Vec3(0.5, 0, 0);
  w.motion.axis = Vec3(0, 0, 1);
  w.motion.omega = 2.0;
  // v(x) = V + omega e_z x (x - axis point)
  const Vec3 x0(0.6, 0.1, 0.3);
  CHECK((dem::wall_velocity_at(w, x0) - Vec3(-0.1, 0.4, 0)).norm() <= kTol);

  const double dt = 1e-3;
  for (int k = 0; k < 1000; ++k) dem::advance_wall(w, dt);
  const double angle = 2.0;
  CHECK(w.angle == Approx(angle).margin(1e-12));
  CHECK((w.offset - Vec3(0.1, 0.2, 0)).norm() <= 1e-12);
  CHECK((dem::wall_axis_point(w) - Vec3(0.6, 0.2, 0)).norm() <= 1e-12);
  const dem::Mat3 rz = Eigen::AngleAxisd(angle, Vec3::UnitZ()).toRotationMatrix();
  CHECK((dem::wall_rotation(w) - rz).norm() <= 1e-12);
  // the box centre moved to axis point + Q (centre - axis point); its local +x face now faces Q e_x
  const Vec3 centre = Vec3(0.6, 0.2, 0) + rot_z(angle, Vec3(0.1, 0, 0));
  const Vec3 nx = rot_z(angle, Vec3::UnitX());
  const Vec3 ny = rot_z(angle, Vec3::UnitY());
  const Vec3 p = centre + 0.05 * nx + 0.01 * ny;
  check_contact(w, p + 8e-4 * nx, 1e-3, nx, 2e-4, p);
  check_no_contact(w, Vec3(0.6, 0, 0) + Vec3(0.0508, 0.01, 0), 1e-3);  // where the face was at t = 0
  // velocity of the material point at the contact point in the new pose
  CHECK((dem::wall_velocity_at(w, p) - (Vec3(0.1, 0.2, 0) + 2.0 * Vec3::UnitZ().cross(p - Vec3(0.6, 0.2, 0))))
            .norm() <= kTol);
  // the neighbour-list bound covers every surface point: |centre - axis point| + |half|
  CHECK(dem::wall_reach(w) >= 0.1 + box.half.norm() - kTol);
  // set_wall_angle keeps the cached rotation in step
  dem::set_wall_angle(w, -0.5);
  CHECK(
      (dem::wall_rotation(w) - dem::Mat3(Eigen::AngleAxisd(-0.5, Vec3::UnitZ()).toRotationMatrix())).norm() <=
      kTol);
}

TEST_CASE("torque on a rotating annulus from a ball pressed on it", "[dem][walls][load]") {
  // Ball (held fixed) pressed into an annulus rotating at omega about z; contact at rho = 0.02 m on the
  // +x axis, overlap delta = 1e-5. The annulus drags the ball along +y: shear force on the ball
  // fs = ks dt (omega rho) per step until the cap mu kn delta. Load on the wall: F = -(fn e_z + fs e_y).
  // Torque on the wall = minus the ball's angular-momentum change about the axis point, with the
  // ball's lever arm R (VALIDATION.md convention 6: the force acts at x_ball - R n, delta below the
  // plate): T = -[x_ball x F_ball + (-R n x fs)] = (-delta fs, rho fn, -rho fs). (Taking the lever at
  // the contact point on the plate instead would give T_x = 0; T_y and T_z are the same either way.)
  const ThreadCount one(1);
  const double R = 1.5e-3, kn = 6.3e4, ks = 6.0e4, mu = 0.3, dt = 1e-6, omega = 1.0, rho = 0.02;
  dem::World w;
  w.model.ball_wall = {kn, ks, mu, 0, 0, 0};
  w.model.rolling = dem::RollingModel::none;
  w.fixed_particles = true;
  w.dt = dt;
  w.particles.add_sphere({rho, 0, R - 1e-5}, R, 2600);  // overlap delta
  dem::Wall ann;
  ann.name = "rotating_plate";
  ann.shape = dem::AnnularPlate{{0, 0, 0}, {0, 0, 1}, 0.01, 0.03};
  ann.motion.omega = omega;
  w.add_wall(ann);
  const double delta = 1e-5;
  const double fn = kn * delta;
  const double inc = ks * dt * omega * rho, cap = mu * fn;
  REQUIRE(cap / inc > 100);
  for (int n = 1; n <= 250; ++n) {
    REQUIRE(dem::step(w) == dem::StepStatus::ok);
    if (n != 50 && n != 250) continue;
    const double fs = std::min(n * inc, cap);
    const dem::Wall& wall = w.walls[0];
    INFO("step " << n << ": force " << wall.force.transpose() << ", torque " << wall.torque.transpose());
    CHECK(wall.contacts == 1);
    CHECK(wall.force.z() == Approx(-fn).epsilon(1e-9));
    CHECK(wall.force.y() == Approx(-fs).epsilon(1e-9));
    CHECK(std::abs(wall.force.x()) <= 1e-12 * fn);
    CHECK(wall.torque.z() == Approx(-rho * fs).epsilon(1e-9));
    CHECK(wall.torque.y() == Approx(rho * fn).epsilon(1e-9));
    CHECK(wall.torque.x() == Approx(-delta * fs).epsilon(1e-9));
    // reaction on the ball
    CHECK(w.particles.f[0].y() == Approx(fs).epsilon(1e-9));
    CHECK(w.walls[0].angle == Approx(n * dt * omega).epsilon(1e-12));
  }
  // sliding at the end: the resisting torque is rho mu kn delta
  CHECK(w.walls[0].torque.z() == Approx(-rho * mu * fn).epsilon(1e-12));
}

TEST_CASE("a ball settled on a floor loads it with m g (VALIDATION 3.8)", "[dem][walls][load]") {
  const ThreadCount one(1);
  dem::scene::Scene s = dem::scene::load_scene(std::string(RINGSHEAR_SOURCE_DIR) +
                                               "/tests/verification/walls_ball_on_floor.toml");
  const double R = 1.5e-3, g = 9.81, kn = 6.3e4;
  const double m = 2600 * 4.0 / 3.0 * dem::kPi * R * R * R;
  CHECK(m == Approx(3.675663e-5).epsilon(1e-6));
  const dem::scene::Result res = dem::scene::run_scene(s);
  REQUIRE(res.status == dem::StepStatus::ok);
  const dem::World& w = res.final_world;
  CHECK(std::abs(w.time - 5e-3) <= 0.5 * w.dt);  // llround(duration / dt) steps
  // floor force m g = 3.605826e-4 N (force by the ball on the floor points down)
  const Vec3 f = res.wall_force.back()[0];
  INFO("floor force " << f.transpose() << " N, m g = " << m * g);
  CHECK(-f.z() == Approx(m * g).epsilon(1e-9));
  CHECK(m * g == Approx(3.605826e-4).epsilon(1e-6));
  CHECK(std::abs(f.x()) + std::abs(f.y()) <= 1e-15);
  CHECK(w.walls[0].contacts == 1);
  // static overlap m g / kn = 5.72353e-9 m
  CHECK(R - w.particles.x[0].z() == Approx(m * g / kn).epsilon(1e-6));
  CHECK(m * g / kn == Approx(5.72353e-9).epsilon(1e-5));
}
