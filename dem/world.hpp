// The simulated world and its time step. A step is a fixed sequence of named, timed stages:
//   neighbours      rebuild the Verlet lists if any particle (or wall) moved more than the skin allows,
//                   and the near list of the pairs close to touching (near_skin) when it is out of date
//   contact_forces  ball-ball contact law, parallel over rows (contiguous ranges of equal near-pair work),
//                   each pair writes its own slot; the touching pairs go through the law in batches,
//                   vectorised (contact_batch.hpp), bitwise the scalar contact_force()
//   walls           ball-wall contact law and the loads on the walls, parallel over fixed blocks of
//                   particles, a contiguous range of about equal work per thread (each block writes its own
//                   candidate slots and partial loads; the touching candidates through the batched law, in
//                   slot order), then the blocks' loads on each wall summed serially in a fixed order
//   gather_integrate per particle (parallel): the sum of its own pair and wall slots in a fixed order,
//                   gravity; then, per chunk of particles, local damping and the leapfrog update
//                   (leapfrog.hpp, vectorised across particles)
//   move_walls      advance wall poses
// No atomics on doubles and no order-dependent reductions: results are bitwise identical for any
// OMP thread count.
//
// Integrator (as PFC): leapfrog. Velocities live at half steps; the force at t uses x(t) and the
// lagged velocity v(t - dt/2) (also for the dashpots), then v(t + dt/2) = v(t - dt/2) + F dt/m and
// x(t + dt) = x(t) + v(t + dt/2) dt. Free flight under constant gravity is exact for this scheme.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "dem/contact_law.hpp"
#include "dem/contact_params.hpp"
#include "dem/particles.hpp"
#include "dem/periodic.hpp"
#include "dem/thread_governor.hpp"
#include "dem/walls.hpp"

namespace dem {

enum class Stage { neighbours, contact_forces, walls, gather_integrate, move_walls, count };
inline constexpr std::array<const char*, 5> kStageNames{"neighbours", "contact_forces", "walls",
                                                        "gather_integrate", "move_walls"};

struct Profile {
  std::array<double, static_cast<int>(Stage::count)> seconds{};  // wall-clock time per stage
  std::int64_t rebuilds = 0;
  void clear() { *this = Profile{}; }
};

enum class StepStatus { ok, non_finite };

struct NeighbourSettings {
  double skin = 0.0;           // Verlet skin [m]; 0 = automatic (0.3 * smallest radius)
  bool sort_particles = true;  // re-sort particles by cell at every rebuild (cache locality)
  // The near list's skin [m] (0 = automatic: 0.1 * skin; at most skin): of the listed pairs, the contact
  // stage scans only those that were within near_skin of touching when the near list was last built, and
  // rebuilds it when a particle has moved half of near_skin. It decides no result: every touching pair is
  // on it (the bits are those of a scan of the whole list, for any value), only how much is scanned.
  double near_skin = 0.0;
};

// Verlet lists and contact histories. Indexed by particle slot; rebuilt by rebuild_neighbours().
struct NeighbourData {
  // ball-ball pairs, half list: row i holds the pairs (i, j) with j > i.
  std::vector<Index> row_start;           // (n + 1)
  std::vector<Index> pair_j;              // (P)
  std::vector<ContactHistory> pair_hist;  // (P)
  std::vector<std::uint8_t> pair_active;  // (P) in contact this step
  std::vector<Vec3> pair_force;           // (P) force on i this step [N]
  std::vector<Vec3> pair_torque_i;        // (P)
  std::vector<std::int8_t> pair_image;    // (P) periodic image of j the pair acts with: R^s x_j (0 = itself)
  // the transpose, for the gather of body j's loads: column k of particle j lists the pairs (i, j), i < j,
  // ordered by i; the contact stage writes each pair's loads on j straight into its column slot, in j's
  // own frame (rotated back from the image), so that the gather reads them in order
  std::vector<Index> col_start;  // (n + 1)
  std::vector<Index> pair_col;   // (P) column slot of pair slot p
  struct ColumnLoad {
    Vec3 force_i;  // the force on body i, in j's frame: j gets minus it
    Vec3 torque;   // the torque on j, in j's frame
  };
  std::vector<ColumnLoad> col_load;  // (P, column order)
  // ball-wall candidates, per particle
  std::vector<Index> wall_start;          // (n + 1)
  std::vector<Index> wall_id;             // (Q)
  std::vector<ContactHistory> wall_hist;  // (Q)
  std::vector<std::uint8_t> wall_active;  // (Q)
  std::vector<Vec3> wall_force;           // (Q) force on the ball [N]
  std::vector<Vec3> wall_point;           // (Q) contact point [m]
  std::vector<Vec3> wall_torque;          // (Q) torque on the ball [N m]
  std::vector<std::int8_t> wall_image;    // (Q) periodic image of the ball the wall touches (0 = itself);
                                          //     wall_force/point/torque are in that image's frame
  // wall loads of fixed blocks of particles (blocks x walls), summed block by block in order: the same
  // sums for any thread count
  struct WallLoad {
    Vec3 force{0, 0, 0}, torque{0, 0, 0};
    int contacts = 0;
  };
  std::vector<WallLoad> wall_block_load;
  std::vector<WallPose> wall_pose;  // per wall, this step
  // the candidate slots grouped by block and wall, for the walls stage (one shape per loop): those of
  // block b and wall k, ascending, are wall_group_slot[wall_group_start[b * walls + k] ..
  // wall_group_start[b * walls + k + 1]); and each slot's ball. Not part of a checkpoint (rebuilt on demand)
  std::vector<Index> wall_group_start;  // (blocks * walls + 1)
  std::vector<Index> wall_group_slot;   // (Q)
  std::vector<Index> wall_ball;         // (Q)
  std::vector<Index> wall_block_work;   // (blocks + 1) cumulative work of the blocks, for the threads' split
  bool wall_groups_valid = false;
  bool wall_work_valid = false;  // wall_block_work (recounted with each near list)
  // the near list (NeighbourSettings::near_skin): row i's near pairs, in ascending slot order, are
  // near_pair[near_start[i] .. near_start[i + 1]), the rows one after the other (the contact stage scans
  // them in one loop across rows), and near_row[m] is entry m's row; not part of a checkpoint (rebuilt on
  // demand). Each entry packs what the contact stage's scan reads of its pair slot, so that the scan reads
  // one stream instead of four arrays indexed by the slot
  struct NearPair {
    Index slot;   // pair slot p
    Index j;      // pair_j[p]
    Index col;    // pair_col[p]
    Index image;  // pair_image[p]
  };
  std::vector<Index> near_start;    // (n + 1)
  std::vector<NearPair> near_pair;  // (P; the first near_start[n] used)
  std::vector<Index> near_row;      // (P; the first near_start[n] used)
  // the work of each row's share of the contact stage, cumulated: near_work[i] = sum over rows k < i of
  // (its near pairs + 2 x its pairs touching at the build + 1); (n + 1) entries. The stage splits the rows
  // into contiguous ranges of equal work.
  std::vector<Index> near_work;
  // the same for the gather: per particle 2 (its integration) + its near column slots + its wall
  // candidates, cumulated ((n + 1) entries; built with the near list)
  std::vector<Index> gather_work;
  // and column j's near column slots, ascending, compacted as the rows: near_col[near_col_start[j] ..
  // near_col_start[j + 1]), and near_col_particle[k] is entry k's column (its particle j)
  std::vector<Index> near_col_start;      // (n + 1)
  std::vector<Index> near_col;            // (P; the first near_col_start[n] used)
  std::vector<Index> near_col_particle;   // (P; the first near_col_start[n] used)
  std::vector<std::uint8_t> col_is_near;  // (P, column order) scratch of the build
  // each pair slot's row and each column slot's particle (the build's flat loops); rebuilt on demand
  std::vector<Index> pair_row, col_particle;  // (P)
  bool slot_owners_valid = false;
  std::vector<Vec3> x_near_ref;  // positions at its last build
  // per particle, this step (the contact stage writes them, the gather continues the sums): its gravity
  // plus its row's pair forces, and its row's pair torques, summed in slot order
  std::vector<Vec3> row_force, row_torque;
  double near_skin = 0.0;
  bool near_valid = false;
  // rebuild bookkeeping
  std::vector<Vec3> x_ref;  // positions at the last rebuild
  std::vector<Vec3> wall_offset_ref;
  std::vector<double> wall_angle_ref;
  double skin = 0.0;
  bool valid = false;
};

struct World {
  Particles particles;
  std::vector<Wall> walls;
  ContactModel model;
  Vec3 gravity{0, 0, 0};        // [m/s²], may be switched during a run
  RotationalPeriodic periodic;  // a sector of a ring (off by default); gravity must be along its axis
  double dt = 0.0;              // [s]
  double time = 0.0;            // [s]
  std::int64_t step_count = 0;
  NeighbourSettings neighbour;
  NeighbourData nb;
  Profile profile;
  ThreadGovernor threads;        // OpenMP threads per step (adaptive by default; results do not depend on it)
  bool fixed_particles = false;  // tests: compute forces but do not move particles

  Index add_wall(Wall w);
  // Sets dt from stable_timestep() over the current particles; returns it.
  double set_auto_timestep(double safety = 0.2);
};

// One step of the sequence above.
StepStatus step(World& w);
// n steps; stops early (returning non_finite) if the state is no longer finite.
StepStatus run_steps(World& w, std::int64_t n);

// Forces a neighbour rebuild before the next step (e.g. after particles were edited by hand).
void invalidate_neighbours(World& w);
void rebuild_neighbours(World& w);

// Torque on body j of pair slot p in the last step, in j's own frame.
inline Vec3 pair_torque_j(const World& w, Index p) {
  return w.nb.col_load[static_cast<std::size_t>(w.nb.pair_col[static_cast<std::size_t>(p)])].torque;
}

// Position of particle slot j as a contact with periodic image shift s sees it (x_j itself for s = 0).
Vec3 image_position(const World& w, Index j, int s);

// Number of active ball-ball and ball-wall contacts of the last step.
std::int64_t active_pair_contacts(const World& w);
std::int64_t active_wall_contacts(const World& w);

// The active contacts of the last step, in a fixed order. Pair callbacks get (i, j, p): slots i < j and
// the pair slot p into nb.pair_*; wall callbacks get (i, wall, q): the particle slot, the wall index and
// the candidate slot q into nb.wall_*. Lists that do not match the particles (no step yet) have none.
//   for_each_active_pair          rows i ascending, each row's j ascending (= pair slots ascending)
//   for_each_active_wall_contact  particles i ascending, each one's walls in index order (= q ascending)
//   for_each_active_contact       per particle i ascending: its pairs (i, j > i), then its wall contacts
// Sums over contacts keep their order, so results built on these do not depend on the thread count.
inline bool contact_lists_match(const World& w) {
  const auto n1 = static_cast<std::size_t>(w.particles.size()) + 1;
  return w.nb.row_start.size() == n1 && w.nb.wall_start.size() == n1;
}
template <class OnPair, class OnWall>
void for_each_active_contact(const World& w, OnPair&& on_pair, OnWall&& on_wall) {
  if (!contact_lists_match(w)) return;
  const NeighbourData& nb = w.nb;
  for (Index i = 0; i < w.particles.size(); ++i) {
    for (Index p = nb.row_start[i]; p < nb.row_start[i + 1]; ++p)
      if (nb.pair_active[p]) on_pair(i, nb.pair_j[p], p);
    for (Index q = nb.wall_start[i]; q < nb.wall_start[i + 1]; ++q)
      if (nb.wall_active[q]) on_wall(i, nb.wall_id[q], q);
  }
}
template <class OnPair>
void for_each_active_pair(const World& w, OnPair&& on_pair) {
  for_each_active_contact(w, on_pair, [](Index, Index, Index) {});
}
template <class OnWall>
void for_each_active_wall_contact(const World& w, OnWall&& on_wall) {
  for_each_active_contact(
      w, [](Index, Index, Index) {}, on_wall);
}

// FNV-1a hash over the full dynamic state (particles, histories, walls, time) for determinism tests.
std::uint64_t state_hash(const World& w);

}  // namespace dem
