// Verlet neighbour lists against brute force, and contact history across rebuilds and re-sorting.
//
// After each dem::step the active flags describe the contacts at the positions and wall poses the step
// started from (forces are computed before the leapfrog update and before the walls move). The test
// saves those positions (by persistent id) and walls, then compares the engine's active ball-ball
// pairs (nb.pair_active over (i, pair_j)) and ball-wall contacts with an independent all-pairs search
// (a sweep along x, no cell grid) for |x_a - x_b| < r_a + r_b, and with every (ball, wall) for which
// dem::wall_contact(...)->delta > 0.
// Exact set equality is required (the brute-force test uses the same inequality as the contact law).
#include <omp.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "dem/scene/scene.hpp"
#include "dem/world.hpp"

namespace {

std::string scene_path(const std::string& name) {
  return std::string(RINGSHEAR_SOURCE_DIR) + "/tests/verification/" + name;
}

// Sorted, duplicate-free list of (id, id) or (id, wall) pairs.
using PairSet = std::vector<std::pair<dem::Index, dem::Index>>;

void normalise(PairSet& s) {
  std::sort(s.begin(), s.end());
  s.erase(std::unique(s.begin(), s.end()), s.end());
}
bool has(const PairSet& s, const std::pair<dem::Index, dem::Index>& p) {
  return std::binary_search(s.begin(), s.end(), p);
}

struct Snapshot {
  std::vector<dem::Vec3> x;  // by persistent id
  std::vector<double> r;     // by persistent id
  std::vector<dem::Wall> walls;
};

Snapshot snapshot(const dem::World& w) {
  Snapshot s;
  const auto& P = w.particles;
  s.x.resize(P.x.size());
  s.r.resize(P.x.size());
  for (dem::Index k = 0; k < P.size(); ++k) {
    s.x[P.id[k]] = P.x[k];
    s.r[P.id[k]] = P.radius[k];
  }
  s.walls = w.walls;
  return s;
}

PairSet engine_pairs(const dem::World& w) {
  PairSet out;
  const auto& P = w.particles;
  const auto& nb = w.nb;
  for (dem::Index i = 0; i < P.size(); ++i)
    for (dem::Index p = nb.row_start[i]; p < nb.row_start[i + 1]; ++p)
      if (nb.pair_active[p]) {
        const dem::Index a = P.id[i], b = P.id[nb.pair_j[p]];
        out.emplace_back(std::min(a, b), std::max(a, b));
      }
  normalise(out);
  return out;
}

PairSet engine_wall_contacts(const dem::World& w) {
  PairSet out;
  const auto& P = w.particles;
  const auto& nb = w.nb;
  for (dem::Index i = 0; i < P.size(); ++i)
    for (dem::Index q = nb.wall_start[i]; q < nb.wall_start[i + 1]; ++q)
      if (nb.wall_active[q]) out.emplace_back(P.id[i], nb.wall_id[q]);
  normalise(out);
  return out;
}

// All overlapping pairs, by a sweep along x over the ids sorted by x (independent of the engine's cell
// grid): a pair farther apart than r_a + r_b along one axis cannot overlap; the remaining candidates
// get the contact law's own test |x_a - x_b|^2 < (r_a + r_b)^2.
PairSet brute_pairs(const Snapshot& s) {
  PairSet out;
  const auto n = static_cast<dem::Index>(s.x.size());
  std::vector<dem::Index> order(static_cast<std::size_t>(n));
  for (dem::Index a = 0; a < n; ++a) order[static_cast<std::size_t>(a)] = a;
  std::sort(order.begin(), order.end(), [&](dem::Index a, dem::Index b) { return s.x[a].x() < s.x[b].x(); });
  const double r_max = *std::max_element(s.r.begin(), s.r.end());
  for (std::size_t ka = 0; ka < order.size(); ++ka) {
    const dem::Index a = order[ka];
    for (std::size_t kb = ka + 1; kb < order.size(); ++kb) {
      const dem::Index b = order[kb];
      if (s.x[b].x() - s.x[a].x() >= s.r[a] + r_max) break;
      const double rs = s.r[a] + s.r[b];
      if (std::abs(s.x[a].y() - s.x[b].y()) >= rs || std::abs(s.x[a].z() - s.x[b].z()) >= rs) continue;
      if ((s.x[a] - s.x[b]).squaredNorm() < rs * rs) out.emplace_back(std::min(a, b), std::max(a, b));
    }
  }
  normalise(out);
  return out;
}

PairSet brute_wall_contacts(const Snapshot& s) {
  PairSet out;
  const auto n = static_cast<dem::Index>(s.x.size());
  for (dem::Index a = 0; a < n; ++a)
    for (std::size_t k = 0; k < s.walls.size(); ++k) {
      const auto c = dem::wall_contact(s.walls[k], s.x[a], s.r[a]);
      if (c && c->delta > 0.0) out.emplace_back(a, static_cast<dem::Index>(k));
    }
  return out;
}

std::string first_difference(const PairSet& engine, const PairSet& brute) {
  for (const auto& p : brute)
    if (!has(engine, p))
      return "missing from engine: (" + std::to_string(p.first) + ", " + std::to_string(p.second) + ")";
  for (const auto& p : engine)
    if (!has(brute, p))
      return "spurious in engine: (" + std::to_string(p.first) + ", " + std::to_string(p.second) + ")";
  return "none";
}

// OpenMP thread count for one scope. The small scenes run on one thread anyway (dem/world.cpp steps
// worlds below 1024 particles serially); the count is set explicitly so that the cost of these cases
// does not depend on that threshold. The parallel list build is checked by the 3-thread case.
struct ThreadCount {
  int old;
  explicit ThreadCount(int n) : old(omp_get_max_threads()) { omp_set_num_threads(n); }
  ~ThreadCount() { omp_set_num_threads(old); }
  ThreadCount(const ThreadCount&) = delete;
  ThreadCount& operator=(const ThreadCount&) = delete;
};

struct RunStats {
  std::int64_t rebuilds = 0;
  std::int64_t created = 0;  // pair contacts that appeared (after the first step)
  std::int64_t broken = 0;   // pair contacts that ended
  std::int64_t wall_created = 0, wall_broken = 0;
  std::size_t max_pairs = 0, max_walls = 0;
  std::int64_t mismatched_steps = 0;
  std::vector<std::int64_t> wall_hits;  // contact-steps per wall
};

RunStats compare_every_step(dem::World& w, int steps) {
  RunStats st;
  PairSet prev_pairs, prev_walls;
  const std::int64_t rebuilds0 = w.profile.rebuilds;
  for (int k = 0; k < steps; ++k) {
    const Snapshot s = snapshot(w);
    REQUIRE(dem::step(w) == dem::StepStatus::ok);
    const PairSet ep = engine_pairs(w), bp = brute_pairs(s);
    const PairSet ew = engine_wall_contacts(w), bw = brute_wall_contacts(s);
    if (ep != bp || ew != bw) {
      ++st.mismatched_steps;
      INFO("step " << k << ": pairs engine " << ep.size() << " brute " << bp.size() << " ("
                   << first_difference(ep, bp) << "); wall contacts engine " << ew.size() << " brute "
                   << bw.size() << " (" << first_difference(ew, bw) << ")");
      CHECK(ep == bp);
      CHECK(ew == bw);
    }
    if (k > 0) {
      for (const auto& p : bp) st.created += !has(prev_pairs, p);
      for (const auto& p : prev_pairs) st.broken += !has(bp, p);
      for (const auto& p : bw) st.wall_created += !has(prev_walls, p);
      for (const auto& p : prev_walls) st.wall_broken += !has(bw, p);
    }
    st.wall_hits.resize(w.walls.size());
    for (const auto& c : bw) ++st.wall_hits[static_cast<std::size_t>(c.second)];
    st.max_pairs = std::max(st.max_pairs, bp.size());
    st.max_walls = std::max(st.max_walls, bw.size());
    prev_pairs = bp;
    prev_walls = bw;
  }
  st.rebuilds = w.profile.rebuilds - rebuilds0;
  return st;
}

void report(const std::string& what, const RunStats& st, int steps) {
  WARN(what << ": " << steps << " steps, " << st.rebuilds << " rebuilds, up to " << st.max_pairs
            << " pair and " << st.max_walls << " wall contacts; pair contacts created " << st.created
            << " / broken " << st.broken << ", wall contacts created " << st.wall_created << " / broken "
            << st.wall_broken << ", steps with a mismatch: " << st.mismatched_steps);
}

}  // namespace

TEST_CASE("neighbour lists match brute force: monodisperse cloud in a box of planes", "[dem][neighbours]") {
  const ThreadCount one(1);
  dem::scene::Scene s = dem::scene::load_scene(scene_path("cloud_mono_box.toml"));
  const int steps = 360;  // at the automatic dt (12 contacts per ball): >= 5 rebuilds
  const RunStats st = compare_every_step(s.world, steps);
  report("cloud_mono_box", st, steps);
  CHECK(st.mismatched_steps == 0);
  // the run must exercise what it checks
  CHECK(st.rebuilds >= 5);
  CHECK(st.created > 0);
  CHECK(st.broken > 0);
  CHECK(st.wall_created > 0);
}

TEST_CASE("neighbour lists match brute force: overlapping polydisperse cloud, moving walls",
          "[dem][neighbours]") {
  for (const bool sort : {true, false}) {
    DYNAMIC_SECTION("sort_particles = " << sort) {
      const ThreadCount one(1);
      dem::scene::Scene s = dem::scene::load_scene(scene_path("cloud_poly_overlap.toml"));
      s.world.neighbour.sort_particles = sort;
      const auto& r = s.world.particles.radius;
      REQUIRE(*std::max_element(r.begin(), r.end()) / *std::min_element(r.begin(), r.end()) > 1.5);
      const int steps = 200;
      const RunStats st = compare_every_step(s.world, steps);
      report(std::string("cloud_poly_overlap, sort = ") + (sort ? "true" : "false"), st, steps);
      CHECK(st.mismatched_steps == 0);
      CHECK(st.rebuilds >= 10);
      CHECK(st.created > 0);
      CHECK(st.broken > 0);
      CHECK(st.wall_created > 0);
      CHECK(st.wall_broken > 0);
      // every wall (cylinder, floor, moving lid, two-sided shelf, rotating paddle) was touched
      for (std::size_t k = 0; k < s.world.walls.size(); ++k) {
        INFO("wall " << s.world.walls[k].name);
        CHECK(st.wall_hits[k] > 0);
      }
    }
  }
}

TEST_CASE("neighbour lists match brute force with a large explicit skin", "[dem][neighbours]") {
  const ThreadCount one(1);
  dem::scene::Scene s = dem::scene::load_scene(scene_path("cloud_poly_overlap.toml"));
  s.world.neighbour.skin = 2e-3;  // larger than the particles: many candidates that never touch
  const RunStats st = compare_every_step(s.world, 100);
  report("cloud_poly_overlap, skin 2 mm", st, 100);
  CHECK(st.mismatched_steps == 0);
  CHECK(st.rebuilds >= 1);
  CHECK(st.created > 0);
}

TEST_CASE("neighbour lists match brute force when built and used by 3 threads", "[dem][neighbours]") {
  // 1100 balls: dem/world.cpp steps worlds below kParallelMin = 1024 particles on one thread
  dem::scene::Scene s = dem::scene::load_scene(scene_path("cloud_ring_determinism.toml"));
  REQUIRE(s.world.particles.size() >= 1024);
  RunStats st;
  {
    const ThreadCount three(3);
    st = compare_every_step(s.world, 200);
  }
  report("cloud_ring_determinism, 3 threads", st, 200);
  CHECK(st.mismatched_steps == 0);
  CHECK(st.rebuilds >= 2);
  CHECK(st.max_pairs >= 150);
  CHECK(st.created > 0);
}

namespace {

// Contact history across rebuilds. Fixed particles: positions never change, and the shear spring of a
// contact whose partner moves tangentially at u grows by ks dt u per step until the Coulomb cap
// mu kn delta (dashpots off). History carried correctly => after n steps the shear force is exactly
// min(n ks dt u, mu kn delta) whatever rebuilds and re-sorts happen in between; history lost => it
// restarts from ks dt u.
//   forced:  dem::invalidate_neighbours before steps 10 (sticking) and 60 (sliding)
//   resort:  particle C moved by hand before steps 25 and 70 -> automatic rebuild whose spatial sort
//            changes every particle's slot
void check_history_carried(bool forced, bool resort) {
  const ThreadCount one(1);
  const double R = 1.5e-3, kn = 6.3e4, ks = 6.0e4, mu = 0.5, u = 0.1, dt = 1e-6;
  dem::World w;
  w.model.ball_ball = {kn, ks, mu, 0, 0, 0};
  w.model.ball_wall = {kn, ks, mu, 0, 0, 0};
  w.model.rolling = dem::RollingModel::none;
  w.fixed_particles = true;
  w.dt = dt;
  const double a = 2 * R - 1e-5;
  // ids: 0 = A (moving along y, pressed against B), 1 = B, 2 = C (far away, moved by hand to force a
  // re-sort), 3 = D (sliding along x on the floor z = 0, overlap 1e-5).
  const dem::Index A = w.particles.add_sphere({0.02, 0.02, 0.02}, R, 2600, {0, u, 0});
  const dem::Index B = w.particles.add_sphere({0.02 + a, 0.02, 0.02}, R, 2600);
  const dem::Index C = w.particles.add_sphere({0.05, 0.05, 0.05}, R, 2600);
  const dem::Index D = w.particles.add_sphere({0.03, 0.03, R - 1e-5}, R, 2600, {u, 0, 0});
  dem::Wall floor;
  floor.name = "floor";
  floor.shape = dem::PlaneWall{{0, 0, 0}, {0, 0, 1}};
  w.add_wall(floor);

  const double delta_ab = 2 * R - a;
  const double delta_d = 1e-5;
  const double cap_ab = mu * kn * delta_ab, cap_d = mu * kn * delta_d;
  const double inc = ks * dt * u;
  REQUIRE(cap_ab / inc > 40);  // sticking for the first ~52 steps, sliding afterwards

  int resorts = 0;
  const std::int64_t rebuilds_start = w.profile.rebuilds;
  for (int n = 1; n <= 80; ++n) {
    const bool force_now = forced && (n == 10 || n == 60);
    const bool move_now = resort && (n == 25 || n == 70);
    if (force_now) dem::invalidate_neighbours(w);
    std::vector<dem::Index> id_before = w.particles.id;
    if (move_now) {
      auto slot = w.particles.slot_of_id();
      w.particles.x[slot[C]] = n == 25 ? dem::Vec3(-0.05, -0.05, -0.05) : dem::Vec3(0.08, 0.08, 0.08);
    }
    const std::int64_t rb = w.profile.rebuilds;
    REQUIRE(dem::step(w) == dem::StepStatus::ok);
    if (force_now || move_now) REQUIRE(w.profile.rebuilds == rb + 1);
    if (move_now && w.particles.id != id_before) ++resorts;
    const auto slot = w.particles.slot_of_id();
    // force on A from B: normal along -x, shear along -y (opposes A's motion) of magnitude min(n inc, cap)
    const double expect_ab = std::min(n * inc, cap_ab);
    const double expect_d = std::min(n * inc, cap_d);
    INFO("step " << n << " (forced rebuilds " << forced << ", re-sorts " << resort << ")");
    CHECK(w.particles.f[slot[A]].y() == Approx(-expect_ab).epsilon(1e-12));
    CHECK(w.particles.f[slot[B]].y() == Approx(expect_ab).epsilon(1e-12));
    CHECK(w.particles.f[slot[A]].x() == Approx(-kn * delta_ab).epsilon(1e-9));
    CHECK(w.particles.f[slot[D]].x() == Approx(-expect_d).epsilon(1e-12));
    CHECK(w.particles.f[slot[D]].z() == Approx(kn * delta_d).epsilon(1e-9));
    CHECK(w.walls[0].force.x() == Approx(expect_d).epsilon(1e-12));
    if (n > 1 && (force_now || move_now) && w.particles.f[slot[A]].y() != Approx(-expect_ab).epsilon(1e-12))
      FAIL_CHECK("history lost at step " << n << ": |fs| = " << std::abs(w.particles.f[slot[A]].y())
                                         << " N, expected " << expect_ab << " N");
  }
  if (resort) CHECK(resorts == 2);  // the hand moves of C did change the slot order
  CHECK(w.profile.rebuilds - rebuilds_start == 1 + (forced ? 2 : 0) + (resort ? 2 : 0));
}

}  // namespace

TEST_CASE("contact history (shear force) is carried across automatic rebuilds with particle re-sorting",
          "[dem][neighbours][history]") {
  check_history_carried(false, true);
}

TEST_CASE("contact history (shear force) is carried across a forced rebuild (invalidate_neighbours)",
          "[dem][neighbours][history]") {
  check_history_carried(true, false);
}

TEST_CASE("contact history keeps its sign when a re-sort swaps the pair's slots (body i becomes body j)",
          "[dem][neighbours][history]") {
  // The half list stores pair (i, j) with slot i < slot j and the history as the force on body i. A
  // re-sort by cell can put the pair's second ball first: the history must then be negated. A and B touch
  // along x with B 0.8 mm lower, so that a shift of the cell grid (C moved by hand to far-away places)
  // can put B in a lower z row of cells than A.
  const ThreadCount one(1);
  const double R = 1.5e-3, kn = 6.3e4, ks = 6.0e4, mu = 0.5, u = 0.1, dt = 1e-6;
  dem::World w;
  w.model.ball_ball = {kn, ks, mu, 0, 0, 0};
  w.model.rolling = dem::RollingModel::none;
  w.fixed_particles = true;
  w.dt = dt;
  const double dz = 8e-4, dx = std::sqrt((2 * R - 1e-5) * (2 * R - 1e-5) - dz * dz);
  const dem::Index A = w.particles.add_sphere({0.02, 0.02, 0.02}, R, 2600, {0, u, 0});
  const dem::Index B = w.particles.add_sphere({0.02 + dx, 0.02, 0.02 - dz}, R, 2600);
  const dem::Index C = w.particles.add_sphere({0.05, 0.05, 0.05}, R, 2600);
  const double delta = 1e-5, cap = mu * kn * delta, inc = ks * dt * u;
  REQUIRE(cap / inc > 40);  // sticking for the first ~52 steps
  int flips = 0;
  for (int n = 1; n <= 80; ++n) {
    const auto before = w.particles.slot_of_id();
    const bool a_first_before = before[A] < before[B];
    if (n > 1) {  // move C somewhere else every step: every step rebuilds on a shifted grid
      const double s = 0.004 * n;
      w.particles.x[before[C]] = dem::Vec3(0.05 - s, 0.03 + 0.5 * s, -0.02 + 0.37 * s);
    }
    REQUIRE(dem::step(w) == dem::StepStatus::ok);
    const auto slot = w.particles.slot_of_id();
    if (n > 1 && (slot[A] < slot[B]) != a_first_before) ++flips;
    // force on A from B: shear along -y (opposes A's motion) of magnitude min(n inc, cap)
    INFO("step " << n << ", slot A " << slot[A] << ", slot B " << slot[B]);
    CHECK(w.particles.f[slot[A]].y() == Approx(-std::min(n * inc, cap)).epsilon(1e-12));
    CHECK(w.particles.f[slot[B]].y() == Approx(std::min(n * inc, cap)).epsilon(1e-12));
  }
  CHECK(flips >= 1);  // the scenario did swap the pair's order (else the test proves nothing)
}

// The ball-wall candidate lists themselves (not only the contacts): after a rebuild, ball i's candidates
// must be exactly the walls k with wall_contact(wall k, x_i, r_i, skin), the test the lists are defined by.
// Rotated, moved and translated boxes (the flanges, whose candidates the rebuild first screens with a
// bounding sphere), a plate and a cylinder; balls scattered around the boxes out to twice the reach,
// so that many sit near the screen's bound (box corners), on 1 and 3 threads.
TEST_CASE("ball-wall candidate lists match brute force, boxes rotated and moved", "[dem][neighbours]") {
  for (const int threads : {1, 3}) {
    INFO("threads " << threads);
    ThreadCount tc(threads);
    dem::World w;
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.0, 1.0);
    std::vector<dem::BoxWall> boxes;
    for (int k = 0; k < 8; ++k) {
      dem::Wall wall;
      dem::BoxWall box;
      box.center = dem::Vec3(0.03 * std::cos(0.8 * k), 0.03 * std::sin(0.8 * k), 0.002 * k);
      box.axes =
          Eigen::AngleAxisd(0.3 * k, dem::Vec3(u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
      box.half = dem::Vec3(0.002 + 0.001 * pos(rng), 0.004 * pos(rng) + 0.0005, 0.006 * pos(rng) + 0.0005);
      boxes.push_back(box);
      wall.shape = box;
      wall.motion.axis_point = dem::Vec3(0.001, -0.002, 0);
      wall.motion.axis = dem::Vec3(0, 0, 1);
      wall.motion.omega = 1.0;
      w.add_wall(wall);
      // half of them turned about the axis and shifted, as the upper flanges of a shearing ring
      if (k % 2 == 1) {
        dem::set_wall_angle(w.walls.back(), 0.4 + 0.1 * k);
        w.walls.back().offset = dem::Vec3(0, 0, 1e-3 * k);
      }
    }
    dem::Wall plate;
    plate.shape = dem::AnnularPlate{dem::Vec3(0, 0, -0.004), dem::Vec3(0, 0, 1), 0.01, 0.05};
    w.add_wall(plate);
    dem::Wall cyl;
    cyl.shape = dem::CylinderWall{dem::Vec3(0, 0, 0), dem::Vec3(0, 0, 1), 0.045, -0.01, 0.03, true};
    w.add_wall(cyl);
    // balls around each box's current centre, out to twice its bounding radius plus the reach
    for (int b = 0; b < 2000; ++b) {
      const dem::Wall& wall = w.walls[static_cast<std::size_t>(b % 8)];
      const dem::BoxWall& box = boxes[static_cast<std::size_t>(b % 8)];
      const dem::WallPose pose = dem::wall_pose(wall);
      const dem::Vec3 c =
          pose.moved ? dem::Vec3(pose.axis_point + pose.rotation * (box.center - wall.motion.axis_point))
                     : dem::Vec3(box.center + wall.offset);
      const double r = 5e-4 + 5e-4 * pos(rng);
      const dem::Mat3 A = pose.moved ? dem::Mat3(pose.rotation * box.axes) : box.axes;
      if (b % 2 == 0) {
        const dem::Vec3 dir = dem::Vec3(u(rng), u(rng), u(rng)).normalized();
        w.particles.add_sphere(c + (2.0 * (box.half.norm() + 2 * r)) * pos(rng) * dir, r, 2600);
      } else {
        // near a corner, outwards along the corner's octant at 0.9-1.1 times the reach: the balls that
        // a too-tight bounding sphere would lose
        const dem::Vec3 sgn(u(rng) < 0 ? -1.0 : 1.0, u(rng) < 0 ? -1.0 : 1.0, u(rng) < 0 ? -1.0 : 1.0);
        const dem::Vec3 out =
            dem::Vec3(sgn.x() * pos(rng), sgn.y() * pos(rng), sgn.z() * pos(rng)).normalized();
        const double reach = r + 3e-4;
        w.particles.add_sphere(c + A * (sgn.cwiseProduct(box.half) + (0.9 + 0.2 * pos(rng)) * reach * out), r,
                               2600);
      }
    }
    w.neighbour.skin = 3e-4;
    w.dt = 1e-7;
    dem::rebuild_neighbours(w);
    const auto& P = w.particles;
    const auto& nb = w.nb;
    std::int64_t candidates = 0, boxes_near = 0;
    for (dem::Index i = 0; i < P.size(); ++i) {
      std::vector<dem::Index> engine(nb.wall_id.begin() + nb.wall_start[i],
                                     nb.wall_id.begin() + nb.wall_start[i + 1]);
      std::vector<dem::Index> brute;
      for (std::size_t k = 0; k < w.walls.size(); ++k)
        if (dem::wall_contact(w.walls[k], P.x[i], P.radius[i], nb.skin))
          brute.push_back(static_cast<dem::Index>(k));
      INFO("ball slot " << i);
      REQUIRE(engine == brute);
      candidates += static_cast<std::int64_t>(brute.size());
      for (const dem::Index k : brute) boxes_near += k < 8;
    }
    // the corner balls are about half within reach of their box; the scattered ones mostly outside
    CHECK(boxes_near > 400);
    CHECK(boxes_near < 1600);
    CHECK(candidates >= boxes_near);
  }
}
