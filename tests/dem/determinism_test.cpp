// Bitwise determinism over OpenMP thread counts (dem/world.hpp: no atomics on doubles, no
// order-dependent reductions). The same scene (1100 balls: a compressed layer on a rotating annular
// floor plus a falling polydisperse cloud; gravity, rrlinear rolling resistance, local damping) is run
// with 1, 2 and 3 threads; dem::state_hash (positions, velocities, spins, forces, torques, ids, contact
// histories, wall poses and loads, time) must be identical. The run is checked to have contacts, rolling
// moments and a loaded rotating wall, and a 1-ulp change of one initial position must change the hash,
// so the comparison can fail.
#include <omp.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "dem/scene/scene.hpp"
#include "dem/world.hpp"

namespace {

std::string scene_path(const std::string& name) {
  return std::string(RINGSHEAR_SOURCE_DIR) + "/tests/verification/" + name;
}

struct Run {
  std::uint64_t hash = 0;
  std::vector<dem::Vec3> x;  // final positions by persistent id
  std::int64_t rebuilds = 0;
  // accumulated over the steps: active contacts, contacts with the rotating floor, largest number of
  // active contacts with a non-zero rolling spring moment, largest |torque_z| on the rotating floor
  std::int64_t pair_contact_steps = 0, wall_contact_steps = 0, floor_contact_steps = 0;
  int max_rolling_moments = 0;
  double max_floor_torque_z = 0.0;
  std::int64_t final_pair_contacts = 0;
};

constexpr int kSteps =
    200;  // at the automatic dt (12 contacts per ball): 2 rebuilds, contacts made and broken

Run run_with_threads(int threads, bool perturb = false) {
  const int old = omp_get_max_threads();
  omp_set_num_threads(threads);
  static const dem::World loaded = dem::scene::load_scene(scene_path("cloud_ring_determinism.toml")).world;
  dem::World w = loaded;          // a fresh copy of the initial state for every run
  w.threads.set_adaptive(false);  // exactly `threads` threads, whatever the machine's load
  // one ulp of the x position of a ball of the compressed layer (id 14, in contact from step 0)
  if (perturb) w.particles.x[14].x() = std::nextafter(w.particles.x[14].x(), 1.0);
  Run r;
  std::size_t floor = w.walls.size();
  for (std::size_t k = 0; k < w.walls.size(); ++k)
    if (w.walls[k].name == "rotating_floor") floor = k;
  REQUIRE(floor < w.walls.size());
  REQUIRE(w.walls[floor].motion.omega != 0.0);
  // dem/world.cpp steps worlds below kParallelMin = 1024 particles on one thread; stay above it so
  // that the thread teams really split the work
  REQUIRE(w.particles.size() >= 1024);
  dem::StepStatus st = dem::StepStatus::ok;
  for (int k = 0; k < kSteps && st == dem::StepStatus::ok; ++k) {
    st = dem::step(w);
    r.pair_contact_steps += dem::active_pair_contacts(w);
    r.wall_contact_steps += dem::active_wall_contacts(w);
    r.floor_contact_steps += w.walls[floor].contacts;
    r.max_floor_torque_z = std::max(r.max_floor_torque_z, std::abs(w.walls[floor].torque.z()));
    int rolling = 0;
    for (std::size_t p = 0; p < w.nb.pair_hist.size(); ++p)
      rolling += w.nb.pair_active[p] && w.nb.pair_hist[p].mr.norm() > 0.0;
    for (std::size_t q = 0; q < w.nb.wall_hist.size(); ++q)
      rolling += w.nb.wall_active[q] && w.nb.wall_hist[q].mr.norm() > 0.0;
    r.max_rolling_moments = std::max(r.max_rolling_moments, rolling);
  }
  omp_set_num_threads(old);
  REQUIRE(st == dem::StepStatus::ok);
  r.hash = dem::state_hash(w);
  r.x.resize(w.particles.x.size());
  for (dem::Index k = 0; k < w.particles.size(); ++k) r.x[w.particles.id[k]] = w.particles.x[k];
  r.rebuilds = w.profile.rebuilds;
  r.final_pair_contacts = dem::active_pair_contacts(w);
  return r;
}

// The 1-thread run, shared by both test cases.
const Run& baseline() {
  static const Run r = run_with_threads(1);
  return r;
}

}  // namespace

TEST_CASE("state hash is identical for 1, 2 and 3 OpenMP threads", "[dem][determinism]") {
  const Run& r1 = baseline();
  const Run r2 = run_with_threads(2);
  const Run r3 = run_with_threads(3);
  WARN(kSteps << " steps, " << r1.x.size() << " particles: contact-steps ball-ball " << r1.pair_contact_steps
              << ", ball-wall " << r1.wall_contact_steps << ", rotating floor " << r1.floor_contact_steps
              << " (max |torque_z| " << r1.max_floor_torque_z << " N m), up to " << r1.max_rolling_moments
              << " contacts with a rolling moment, " << r1.final_pair_contacts
              << " ball-ball contacts at the end, " << r1.rebuilds << " rebuilds; hash " << std::hex
              << r1.hash << " / " << r2.hash << " / " << r3.hash);
  // the run is not trivial: many contacts, the rotating wall loaded, rolling springs active, rebuilds
  CHECK(r1.pair_contact_steps >= 5000);
  CHECK(r1.wall_contact_steps >= 3000);
  CHECK(r1.floor_contact_steps >= 100);
  CHECK(r1.max_floor_torque_z > 0.0);
  CHECK(r1.max_rolling_moments >= 10);
  CHECK(r1.final_pair_contacts >= 5);
  CHECK(r1.rebuilds >= 2);
  // bitwise identical
  CHECK(r1.hash == r2.hash);
  CHECK(r1.hash == r3.hash);
  int differ2 = 0, differ3 = 0;
  for (std::size_t k = 0; k < r1.x.size(); ++k) {
    differ2 += r1.x[k] != r2.x[k];
    differ3 += r1.x[k] != r3.x[k];
  }
  CHECK(differ2 == 0);
  CHECK(differ3 == 0);
}

TEST_CASE("state hash detects a 1-ulp change of one initial position", "[dem][determinism]") {
  const Run& a = baseline();
  const Run b = run_with_threads(1, true);
  CHECK(a.hash != b.hash);
  int moved = 0;
  for (std::size_t k = 0; k < a.x.size(); ++k) moved += a.x[k] != b.x[k];
  CHECK(moved > 0);
}

TEST_CASE("state hash is identical when the thread count changes between steps (1, 2, 3 in turn)") {
  const Run one = run_with_threads(1);
  const int old = omp_get_max_threads();
  static const dem::World loaded = dem::scene::load_scene(scene_path("cloud_ring_determinism.toml")).world;
  dem::World w = loaded;
  w.threads.set_adaptive(false);  // the count each segment sets, exactly
  for (int k = 0; k < kSteps; ++k) {
    omp_set_num_threads(1 + (k / 7) % 3);  // 7 steps on 1, 7 on 2, 7 on 3, ...
    REQUIRE(dem::step(w) == dem::StepStatus::ok);
  }
  omp_set_num_threads(old);
  CHECK(w.threads.steps_at(3) > 0);
  CHECK(dem::state_hash(w) == one.hash);
}
