// Rotational periodicity (dem/periodic.hpp) against known answers:
//  - a ball crossing a face comes back through the other with its velocity and spin rotated by the sector
//    angle, speed and spin magnitude unchanged (to round-off);
//  - a contact pair straddling the seam gives, step by step, the same forces and torques as the same pair
//    rotated away from the faces in a world without periodicity (rotated; to round-off), through the
//    rebuilds that wrap one ball of the pair and re-key the contact history;
//  - a sector of a rotationally symmetric packing (rings of balls pressed between two plates) has the
//    average stress of the full ring, and the same wall loads per unit of ring;
//  - bitwise determinism for 1, 2 and 3 threads, and checkpoint N + save/load + M = N + M, in sector mode.
#include <omp.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "dem/averaging.hpp"
#include "dem/checkpoint.hpp"
#include "dem/walls.hpp"
#include "dem/world.hpp"

using dem::Index;
using dem::Mat3;
using dem::Vec3;

namespace {

constexpr double kDeg = dem::kPi / 180.0;

Mat3 rot_z(double a) {
  return Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix();
}
Vec3 at(double r, double theta, double z) {
  return Vec3(r * std::cos(theta), r * std::sin(theta), z);
}
double theta_of(const Vec3& x) {
  return std::atan2(x.y(), x.x());
}

dem::RotationalPeriodic sector(double theta0_deg, double angle_deg) {
  dem::RotationalPeriodic p;
  p.enabled = true;
  p.theta0 = theta0_deg * kDeg;
  p.angle = angle_deg * kDeg;
  return p;
}

void table1(dem::World& w) {
  w.model.ball_ball = {6.3e4, 6.0e4, 0.6, 0.35, 0.3, 0.3};
  w.model.ball_wall = {6.42e5, 4.23e5, 0.3, 0.1, 0.0, 0.0};
  w.model.rolling = dem::RollingModel::rrlinear;
}

struct ThreadCount {
  int old;
  explicit ThreadCount(int n) : old(omp_get_max_threads()) { omp_set_num_threads(n); }
  ~ThreadCount() { omp_set_num_threads(old); }
};

}  // namespace

TEST_CASE("periodic sector: a ball leaving through one face re-enters through the other, rotated",
          "[dem][periodic]") {
  const ThreadCount one(1);
  dem::World w;
  table1(w);
  w.periodic = sector(10.0, 60.0);
  const double r = 0.05;
  // just inside face B (70 degrees), moving across it along e_theta, spinning
  const double th = 69.9 * kDeg;
  const Vec3 e_t(-std::sin(th), std::cos(th), 0.0);
  const Vec3 v0 = 2.0 * e_t + Vec3(0.0, 0.0, 0.3), w0(10.0, -20.0, 30.0);
  w.particles.add_sphere(at(r, th, 0.01), 0.0015, 2600.0, v0, w0);
  w.dt = 1e-5;
  bool wrapped = false;
  for (int k = 0; k < 200 && !wrapped; ++k) {
    REQUIRE(dem::step(w) == dem::StepStatus::ok);
    wrapped = theta_of(w.particles.x[0]) < 40.0 * kDeg;
  }
  REQUIRE(wrapped);  // re-entered near face A (10 degrees)
  const Vec3 x = w.particles.x[0];
  CHECK(theta_of(x) > 10.0 * kDeg);
  CHECK(theta_of(x) < 11.0 * kDeg);
  // free flight: the velocity and the spin are the initial ones rotated by -60 degrees, exactly up to the
  // round-off of one rotation
  const Mat3 back = rot_z(-60.0 * kDeg);
  CHECK((w.particles.v[0] - back * v0).norm() < 1e-14 * v0.norm());
  CHECK((w.particles.w[0] - back * w0).norm() < 1e-14 * w0.norm());
  CHECK(w.particles.v[0].norm() == Approx(v0.norm()).epsilon(1e-15));
  CHECK(w.particles.w[0].norm() == Approx(w0.norm()).epsilon(1e-15));
  // and the position is the straight flight path rotated back
  const Vec3 straight = at(r, th, 0.01) + v0 * w.time;
  CHECK((x - back * straight).norm() < 1e-12);
}

TEST_CASE("periodic sector: a pair straddling the seam acts as the same pair away from it (rotated)",
          "[dem][periodic]") {
  const ThreadCount one(1);
  // reference: no periodicity, the pair at 37.5 degrees; periodic: the same pair at 67.5 degrees, ball B
  // beyond face B (70 degrees): it wraps to ~11 degrees at the first rebuild and the pair acts through its
  // image. The balls are held (fixed, with velocities and spins: the shear spring and the rolling moment
  // build up and slide), and both worlds are turned about the axis by 0.002 degrees a step, by hand: after
  // 3000 steps A has crossed face B too, so the contact history has been re-keyed across the wraps of both
  // balls, through ~20 rebuilds.
  auto make = [](bool periodic, double theta) {
    dem::World w;
    table1(w);
    if (periodic) w.periodic = sector(10.0, 60.0);
    const double r = 0.05, th = theta * kDeg;
    const Vec3 e_r(std::cos(th), std::sin(th), 0), e_t(-std::sin(th), std::cos(th), 0), e_z(0, 0, 1);
    const Vec3 xa = at(r, th, 0.01);
    const Vec3 xb = xa + (0.003 - 2e-5) * (0.98 * e_t + 0.2 * e_r).normalized();
    w.particles.add_sphere(xa, 0.0015, 2600.0, 0.05 * e_z + 0.01 * e_r, 40.0 * e_z + 10.0 * e_r);
    w.particles.add_sphere(xb, 0.0015, 2600.0, -0.05 * e_z, -15.0 * e_t);
    w.fixed_particles = true;
    w.dt = 1e-6;
    return w;
  };
  dem::World ref = make(false, 37.5), per = make(true, 67.5);
  const Mat3 turn = rot_z(0.002 * kDeg);
  auto turn_world = [&](dem::World& w) {
    for (Index i = 0; i < w.particles.size(); ++i) {
      w.particles.x[i] = turn * w.particles.x[i];
      w.particles.v[i] = turn * w.particles.v[i];
      w.particles.w[i] = turn * w.particles.w[i];
    }
  };
  int image_steps = 0, direct_steps = 0, checked = 0;
  double f_max = 0.0, m_max = 0.0;
  for (int k = 0; k < 3000; ++k) {
    REQUIRE(dem::step(ref) == dem::StepStatus::ok);
    REQUIRE(dem::step(per) == dem::StepStatus::ok);
    for (std::size_t p = 0; p < per.nb.pair_image.size(); ++p) {
      image_steps += per.nb.pair_active[p] && per.nb.pair_image[p] != 0;
      direct_steps += per.nb.pair_active[p] && per.nb.pair_image[p] == 0;
    }
    const auto sr = ref.particles.slot_of_id(), sp = per.particles.slot_of_id();
    for (Index id = 0; id < 2; ++id) {
      const Index a = sr[id], b = sp[id];
      // the rotation that takes this ball's reference state to its periodic one: the difference of their
      // angles (30 degrees, or -30 once wrapped)
      const Mat3 m = rot_z(theta_of(per.particles.x[b]) - theta_of(ref.particles.x[a]));
      const Vec3 f = ref.particles.f[a], t = ref.particles.t[a];
      f_max = std::max(f_max, f.norm());
      m_max = std::max(m_max, t.norm());
      INFO("step " << k << " ball " << id);
      CHECK((per.particles.f[b] - m * f).norm() <= 1e-9 * std::max(1e-3, f.norm()));
      CHECK((per.particles.t[b] - m * t).norm() <= 1e-9 * std::max(1e-6, t.norm()));
      ++checked;
    }
    turn_world(ref);
    turn_world(per);
  }
  CHECK(image_steps > 100);   // the contact acted through the image while the pair straddled the seam
  CHECK(direct_steps > 100);  // and directly once both had wrapped
  CHECK(image_steps + direct_steps == 3000);
  CHECK(f_max > 1.0);   // a load (kn delta = 1.26 N)
  CHECK(m_max > 1e-4);  // torques from the shear force and the rolling moment
  CHECK(per.profile.rebuilds > 10);
  CHECK(checked == 6000);
}

TEST_CASE("periodic sector: a sector of a ring packing has the full ring's average stress",
          "[dem][periodic]") {
  const ThreadCount one(1);
  // two rings of 96 and 102 balls (multiples of 6), each touching its neighbours along the ring (chord
  // 2R - 10 um) and the other ring's balls across (radial gap 2.85 mm), pressed between two annular
  // plates: the full ring, and its 60 degree sector with 16 + 17 balls
  auto make = [](bool in_sector) {
    dem::World w;
    table1(w);
    w.model.ball_wall.mu = 0.0;
    const double R = 0.0015, chord = 2 * R - 1e-5;
    const double theta0 = 10.0 * kDeg;
    if (in_sector) w.periodic = sector(10.0, 60.0);
    for (const int n : {96, 102}) {
      const double rr = chord / (2.0 * std::sin(dem::kPi / n));
      for (int k = 0; k < n; ++k) {
        const double th = theta0 + (k + 0.5) * 2.0 * dem::kPi / n;
        if (in_sector && th >= theta0 + 60.0 * kDeg) continue;
        w.particles.add_sphere(at(rr, th, R - 1e-5), R, 2600.0);
      }
    }
    dem::Wall bottom, top;
    bottom.shape = dem::AnnularPlate{Vec3::Zero(), Vec3::UnitZ(), 0.02, 0.08};
    top.shape = dem::AnnularPlate{Vec3(0, 0, 2 * R - 2e-5), -Vec3::UnitZ(), 0.02, 0.08};
    w.add_wall(bottom);
    w.add_wall(top);
    w.fixed_particles = true;
    w.dt = 1e-7;
    return w;
  };
  dem::World full = make(false), part = make(true);
  REQUIRE(full.particles.size() == 198);
  REQUIRE(part.particles.size() == 33);
  REQUIRE(dem::step(full) == dem::StepStatus::ok);
  REQUIRE(dem::step(part) == dem::StepStatus::ok);
  dem::StressOptions cyl;
  cyl.frame = dem::StressFrame::cylindrical;
  cyl.include_walls = true;
  const double v_full = 1.0;  // any volume: the sector's is a sixth
  const Mat3 s_full = dem::contact_stress(full, v_full, cyl),
             s_part = dem::contact_stress(part, v_full / 6.0, cyl);
  INFO("full:\n" << s_full << "\nsector:\n" << s_part);
  REQUIRE(std::abs(s_full(1, 1)) > 0.0);  // hoop contacts along the rings
  REQUIRE(std::abs(s_full(0, 0)) > 0.0);  // radial contacts between the rings
  REQUIRE(std::abs(s_full(2, 2)) > 0.0);  // the plates
  CHECK((s_part - s_full).norm() < 1e-12 * s_full.norm());
  // the sector has a sixth of the contacts; those across the seam act through images
  std::int64_t images = 0;
  for (std::size_t p = 0; p < part.nb.pair_image.size(); ++p)
    images += part.nb.pair_active[p] && part.nb.pair_image[p];
  CHECK(dem::active_pair_contacts(part) * 6 == dem::active_pair_contacts(full));
  CHECK(images >= 2);  // at least the two hoop contacts across the seam
  // the plates carry a sixth of the full ring's load
  CHECK(part.walls[1].force.z() * 6.0 == Approx(full.walls[1].force.z()).epsilon(1e-12));
}

namespace {
// 1300 balls in a 120 degree sector of an annulus, slightly overlapping in rows that fill the sector
// (so that rows touch across the faces), spinning about the axis at different rates, falling onto a
// rotating annular floor; a flange-like box straddles face B, so balls near face A meet it through their
// images. Gravity, rolling resistance, local damping.
dem::World sector_cloud() {
  dem::World w;
  table1(w);
  w.model.local_damping = 0.3;
  w.periodic = sector(0.0, 120.0);
  w.gravity = Vec3(0, 0, -9.81);
  dem::Wall floor;
  floor.name = "rotating_floor";
  floor.shape = dem::AnnularPlate{Vec3::Zero(), Vec3::UnitZ(), 0.02, 0.06};
  floor.motion.omega = 5.0;
  w.add_wall(floor);
  dem::BoxWall vane;  // straddles face B (120 degrees)
  const double a = 119.5 * kDeg;
  vane.center = at(0.04, a, 0.043);  // above the packing
  vane.axes.col(0) = Vec3(std::cos(a), std::sin(a), 0);
  vane.axes.col(1) = Vec3(-std::sin(a), std::cos(a), 0);
  vane.half = Vec3(0.01, 0.001, 0.003);
  dem::Wall box;
  box.name = "vane";
  box.shape = vane;
  w.add_wall(box);
  const Mat3 image = rot_z(120.0 * kDeg);
  auto clear_of_vane = [&](const Vec3& x, double r) {
    for (const Vec3& y : {x, Vec3(image * x)}) {
      const auto c = dem::wall_contact(w.walls[1], y, r, 1e-4);
      if (c) return false;
    }
    return true;
  };
  const double R = 0.0015, sector_rad = 120.0 * kDeg;
  int id = 0;
  for (int layer = 0; layer < 12 && id < 1298; ++layer)
    for (double r = 0.022; r < 0.058 && id < 1298; r += 2.99e-3) {
      const int n_row = static_cast<int>(std::floor(sector_rad * r / 2.99e-3));
      for (int k = 0; k < n_row && id < 1298; ++k) {
        const double th = (k + 0.5) * sector_rad / n_row;
        const Vec3 e_t(-std::sin(th), std::cos(th), 0);
        const Vec3 x = at(r, th, R + 5e-5 + layer * 2.99e-3);
        const double rad = R * (1.0 + 0.03 * std::cos(7.1 * id));
        if (!clear_of_vane(x, rad)) continue;
        w.particles.add_sphere(x, rad, 2600.0, (0.1 / r) * e_t + Vec3(0, 0, -0.2),
                               Vec3(0, 0, 50.0 * std::sin(3.3 * id)));
        ++id;
      }
    }
  // two balls near face A whose images (+120 degrees) sit on the vane's far side: one pressed 5 um into
  // it, one 0.2 mm off (a candidate only)
  const Vec3 e_t(-std::sin(a), std::cos(a), 0);
  for (const auto& [r, gap] : {std::pair{0.036, -5e-6}, {0.044, 2e-4}}) {
    const Vec3 img = at(r, a, 0.043) + (0.001 + R + gap) * e_t;
    w.particles.add_sphere(rot_z(-120.0 * kDeg) * img, R, 2600.0);
  }
  w.set_auto_timestep();
  return w;
}
}  // namespace

TEST_CASE("periodic sector: bitwise identical for 1, 2 and 3 threads, and checkpoint N + M = N+M",
          "[dem][periodic][determinism]") {
  const dem::World start = sector_cloud();
  REQUIRE(start.particles.size() >= 1024);  // above the parallel threshold
  auto run = [&](int threads, int steps) {
    const ThreadCount tc(threads);
    dem::World w = start;
    for (int k = 0; k < steps; ++k) REQUIRE(dem::step(w) == dem::StepStatus::ok);
    return w;
  };
  const dem::World a = run(1, 400);
  std::int64_t images = 0, wall_images = 0;
  for (std::size_t p = 0; p < a.nb.pair_image.size(); ++p)
    images += a.nb.pair_active[p] && a.nb.pair_image[p];
  for (std::size_t q = 0; q < a.nb.wall_image.size(); ++q) wall_images += a.nb.wall_image[q] != 0;
  std::int64_t cand = 0;
  for (auto v : a.nb.pair_image) cand += v != 0;
  INFO("image pair candidates " << cand << ", pairs " << a.nb.pair_image.size() << ", active pairs "
                                << dem::active_pair_contacts(a) << ", particles " << a.particles.size()
                                << ", wall candidates " << a.nb.wall_image.size());
  CHECK(images > 0);        // contacts across the faces
  CHECK(wall_images >= 2);  // the balls near face A that see the vane beyond face B
  {
    // at the first step, the ball pressed into the vane through its image: the vane's load and the ball's
    // force are action and reaction, rotated by the sector angle
    const ThreadCount tc(1);
    dem::World w = start;
    REQUIRE(dem::step(w) == dem::StepStatus::ok);
    REQUIRE(w.walls[1].contacts == 1);
    const Index b = w.particles.slot_of_id()[1298];
    const Vec3 f_contact = w.particles.f[b] - w.particles.mass[b] * w.gravity;
    CHECK(f_contact.norm() == Approx(6.42e5 * 5e-6).epsilon(1e-6));  // kn delta (no dashpot at rest)
    CHECK((f_contact + rot_z(-120.0 * kDeg) * w.walls[1].force).norm() < 1e-12 * f_contact.norm());
  }
  CHECK(a.walls[0].contacts > 0);
  const std::uint64_t h1 = dem::state_hash(a);
  CHECK(dem::state_hash(run(2, 400)) == h1);
  CHECK(dem::state_hash(run(3, 400)) == h1);
  // checkpoint after 250 steps, load, 150 more: the same state as 400 straight
  const auto path = (std::filesystem::temp_directory_path() / "ringshear_periodic_ckpt.ckpt").string();
  {
    const ThreadCount tc(2);
    dem::World w = start;
    for (int k = 0; k < 250; ++k) REQUIRE(dem::step(w) == dem::StepStatus::ok);
    dem::save_checkpoint(path, w);
    dem::World r = dem::load_checkpoint(path);
    REQUIRE(r.periodic.enabled);
    for (int k = 0; k < 150; ++k) REQUIRE(dem::step(r) == dem::StepStatus::ok);
    CHECK(dem::state_hash(r) == h1);
  }
  std::filesystem::remove(path);
}
