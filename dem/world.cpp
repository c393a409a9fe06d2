#include "dem/world.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

#include "dem/contact_batch.hpp"
#include "dem/hash.hpp"
#include "dem/leapfrog.hpp"

namespace dem {

namespace {

// Worlds smaller than this step on one thread: a thread team costs more than it saves there.
constexpr Index kParallelMin = 1024;
// particles per block of the wall-load sums (fixed: the sums must not depend on the thread count)
constexpr Index kWallBlock = 512;

// Thread t's share [first, second) of the items 0 .. n-1 of a parallel loop when the work of items [0, i)
// is work[i] (non-decreasing, work[0] = 0, n + 1 entries): contiguous ranges of about equal work, the
// same ranges at every step while the work does not change (each thread keeps its items in its cache).
// On the ring (particles sorted by cell) a static split by count gave one of two threads about 1.45x the
// other's contacts (perf samples of the contact stage). Which thread takes an item decides no result.
std::pair<Index, Index> balanced_range(const Index* work, Index n, int t, int threads) {
  if (threads <= 1) return {0, n};
  const auto bound = [&](int k) -> Index {
    if (k <= 0) return 0;
    if (k >= threads) return n;
    const double target = static_cast<double>(work[n]) * k / threads;
    return static_cast<Index>(std::lower_bound(work, work + n + 1, target,
                                               [](Index a, double x) { return static_cast<double>(a) < x; }) -
                              work);
  };
  return {bound(t), bound(t + 1)};
}

struct Timer {
  Profile& p;
  Stage s;
  double t0;
  Timer(Profile& prof, Stage st) : p(prof), s(st), t0(omp_get_wtime()) {}
  ~Timer() { p.seconds[static_cast<int>(s)] += omp_get_wtime() - t0; }
};

std::uint64_t pair_key(Index a, Index b) {
  const auto lo = static_cast<std::uint64_t>(std::min(a, b));
  const auto hi = static_cast<std::uint64_t>(std::max(a, b));
  return (lo << 32) | hi;
}
std::uint64_t wall_key(Index particle_id, Index wall) {
  return (static_cast<std::uint64_t>(particle_id) << 32) | static_cast<std::uint64_t>(wall);
}

// A contact history kept across a rebuild, with the persistent id of the body it acts on (body i): the
// re-sort may swap a pair's slots, and then the pair's body i is the old body j, on which the shear force
// and the rolling moment are the opposite ones.
struct Keyed {
  std::uint64_t key;
  ContactHistory h;
  Index body_i_id;
  std::int8_t image;  // the pair's (or wall contact's) periodic image shift when it was stored
};

// Histories grouped by their key's high half (a persistent particle id: the lower id of a pair, the ball of
// a wall contact), each group in the order the histories were listed, with each id's start in `start`, so
// that a lookup scans the few histories of one id (a binary search over all of them was 1.5 % of a shear
// step, cache miss by cache miss). Grouped by a counting sort (a comparison sort by key was 13 % of a
// rebuild).
struct KeyedIndex {
  std::vector<Keyed> v;
  std::vector<Index> start;  // (max id + 2)
  void sort_and_index(Index max_id) {
    start.assign(static_cast<std::size_t>(max_id) + 2, 0);
    for (const Keyed& k : v) ++start[static_cast<std::size_t>(k.key >> 32) + 1];
    for (std::size_t id = 0; id + 1 < start.size(); ++id) start[id + 1] += start[id];
    std::vector<Keyed> grouped(v.size());
    std::vector<Index> fill(start.begin(), start.end() - 1);
    for (const Keyed& k : v)
      grouped[static_cast<std::size_t>(fill[static_cast<std::size_t>(k.key >> 32)]++)] = k;
    v.swap(grouped);
  }
  bool empty() const { return v.empty(); }
};

// The first history with this key in its group (keys are unique but for a pair listed with two periodic
// images of one body, which only a sector narrower than two interaction ranges allows), or none.
const Keyed* find_history(const KeyedIndex& x, std::uint64_t key) {
  const auto id = static_cast<std::size_t>(key >> 32);
  if (id + 1 >= x.start.size()) return nullptr;
  for (Index m = x.start[id]; m < x.start[id + 1]; ++m)
    if (x.v[static_cast<std::size_t>(m)].key == key) return &x.v[static_cast<std::size_t>(m)];
  return nullptr;
}

// The history as seen from the body with persistent id `body_i_id`.
ContactHistory history_for(const Keyed& k, Index body_i_id) {
  if (k.body_i_id == body_i_id) return k.h;
  return ContactHistory{-k.h.fs, -k.h.mr};
}

ContactHistory rotated(const ContactHistory& h, const Mat3& r) {
  return ContactHistory{r * h.fs, r * h.mr};
}

// Rotations by -2 .. +2 sector angles (identity when not periodic), index k + 2.
using ImageRotations = std::array<Mat3, 5>;
ImageRotations image_rotations(const RotationalPeriodic& per) {
  ImageRotations r;
  for (int k = -2; k <= 2; ++k) r[k + 2] = per.enabled ? per.rotation(k) : Mat3::Identity();
  return r;
}
const Mat3& rot(const ImageRotations& r, int k) {
  return r[static_cast<std::size_t>(k + 2)];
}

// Walls that the periodic rotation maps onto themselves exist all around the axis and are only ever
// contacted directly; the others (boxes, planes not normal to the axis, off-axis shapes) are contacted by
// the images of the balls near the faces too.
bool invariant_under(const Wall& wall, const RotationalPeriodic& per) {
  auto parallel = [&](const Vec3& dir) {
    return std::abs(std::abs(dir.normalized().dot(per.axis)) - 1.0) < 1e-12;
  };
  auto along_axis = [&](const Vec3& d) { return (d - d.dot(per.axis) * per.axis).norm() < 1e-12; };
  auto on_axis = [&](const Vec3& p) { return along_axis(p - per.axis_point); };
  const bool motion_ok = along_axis(wall.offset) && along_axis(wall.motion.velocity) &&
                         ((wall.motion.omega == 0.0 && wall.angle == 0.0) ||
                          (parallel(wall.motion.axis) && on_axis(wall.motion.axis_point)));
  if (!motion_ok) return false;
  if (const auto* a = std::get_if<AnnularPlate>(&wall.shape))
    return parallel(a->normal) && on_axis(a->center);
  if (const auto* c = std::get_if<CylinderWall>(&wall.shape)) return parallel(c->axis) && on_axis(c->base);
  if (const auto* pl = std::get_if<PlaneWall>(&wall.shape)) return parallel(pl->normal);
  return false;
}

double max_wall_displacement(const World& w) {
  const auto& nb = w.nb;
  double d = 0.0;
  for (std::size_t k = 0; k < w.walls.size(); ++k) {
    const Wall& wall = w.walls[k];
    const double dd = (wall.offset - nb.wall_offset_ref[k]).norm() +
                      std::abs(wall.angle - nb.wall_angle_ref[k]) * wall_reach(wall);
    d = std::max(d, dd);
  }
  return d;
}

// What the neighbours stage has to rebuild this step: the Verlet lists (and then the near list), or the
// near list alone. One pass over the particles measures both displacements.
enum class Rebuild { none, near, all };

Rebuild needs_rebuild(const World& w) {
  const auto& nb = w.nb;
  const Index n = w.particles.size();
  if (!nb.valid || static_cast<Index>(nb.x_ref.size()) != n || nb.wall_offset_ref.size() != w.walls.size())
    return Rebuild::all;
  const bool near_listed = nb.near_valid && static_cast<Index>(nb.x_near_ref.size()) == n;
  double max_d2 = 0.0, max_near_d2 = 0.0;
  const Vec3* x = w.particles.x.data();
  const Vec3* ref = nb.x_ref.data();
  const Vec3* near_ref = near_listed ? nb.x_near_ref.data() : ref;
#pragma omp parallel for schedule(static) reduction(max                                           \
                                                    : max_d2, max_near_d2) if (n >= kParallelMin) \
    num_threads(w.threads.team())
  for (Index i = 0; i < n; ++i) {
    max_d2 = std::max(max_d2, (x[i] - ref[i]).squaredNorm());
    max_near_d2 = std::max(max_near_d2, (x[i] - near_ref[i]).squaredNorm());
  }
  const double dp = std::sqrt(max_d2);
  if (!(2.0 * dp <= nb.skin)) return Rebuild::all;  // also catches NaN
  if (!(dp + max_wall_displacement(w) <= nb.skin)) return Rebuild::all;
  return near_listed && 2.0 * std::sqrt(max_near_d2) <= nb.near_skin ? Rebuild::none : Rebuild::near;
}

}  // namespace

Index World::add_wall(Wall w) {
  set_wall_angle(w, w.angle);
  walls.push_back(std::move(w));
  nb.valid = false;
  return static_cast<Index>(walls.size() - 1);
}

double World::set_auto_timestep(double safety) {
  if (particles.size() == 0) throw DemError("set_auto_timestep: no particles");
  const double m_min = *std::min_element(particles.mass.begin(), particles.mass.end());
  dt = stable_timestep(m_min, model, safety);
  return dt;
}

void invalidate_neighbours(World& w) {
  w.nb.valid = false;
}

// --- rebuild_neighbours, in its stages -------------------------------------------------------------

namespace {

// Contact histories of the active contacts of the old lists, keyed by persistent ids and sorted by key
// (also after invalidate_neighbours: the lists of the last step are still consistent with it).
// The largest persistent id (0 without particles): the size of the tables indexed by id.
Index max_id(const Particles& P) {
  Index m = 0;
  for (Index i = 0; i < P.size(); ++i) m = std::max(m, P.id[i]);
  return m;
}

struct OldHistories {
  KeyedIndex pairs, walls;
  bool empty() const { return pairs.empty() && walls.empty(); }
};

OldHistories histories_by_key(const World& w) {
  const Particles& P = w.particles;
  const NeighbourData& nb = w.nb;
  const Index n = P.size();
  OldHistories old;
  if (static_cast<Index>(nb.row_start.size()) == n + 1 && static_cast<Index>(nb.wall_start.size()) == n + 1 &&
      nb.pair_active.size() == nb.pair_j.size() && nb.wall_active.size() == nb.wall_id.size()) {
    const bool pimg = nb.pair_image.size() == nb.pair_j.size(),
               wimg = nb.wall_image.size() == nb.wall_id.size();
    for (Index i = 0; i < n; ++i) {
      for (Index p = nb.row_start[i]; p < nb.row_start[i + 1]; ++p)
        if (nb.pair_active[p])
          old.pairs.v.push_back({pair_key(P.id[i], P.id[nb.pair_j[p]]), nb.pair_hist[p], P.id[i],
                                 pimg ? nb.pair_image[p] : std::int8_t{0}});
      for (Index q = nb.wall_start[i]; q < nb.wall_start[i + 1]; ++q)
        if (nb.wall_active[q])
          old.walls.v.push_back({wall_key(P.id[i], nb.wall_id[q]), nb.wall_hist[q], P.id[i],
                                 wimg ? nb.wall_image[q] : std::int8_t{0}});
    }
    old.pairs.sort_and_index(max_id(P));
    old.walls.sort_and_index(max_id(P));
  }
  return old;
}

// Periodic sector: every particle moved into the sector by whole sector angles (position, velocity, spin,
// last force and torque rotated); returns the shift of each persistent id (empty when not periodic).
std::vector<std::int8_t> wrap_into_sector(World& w, const ImageRotations& R) {
  const RotationalPeriodic& per = w.periodic;
  if (!per.enabled) return {};
  Particles& P = w.particles;
  const Index n = P.size();
  std::vector<std::int8_t> wrap_of_id(static_cast<std::size_t>(max_id(P)) + 1, 0);
  for (Index i = 0; i < n; ++i) {
    const int k = per.wrap_shift(P.x[i]);
    if (k == 0) continue;
    if (k < -1 || k > 1)
      throw DemError("periodic sector: particle " + std::to_string(P.id[i]) + " at (" +
                     std::to_string(P.x[i].x()) + ", " + std::to_string(P.x[i].y()) + ", " +
                     std::to_string(P.x[i].z()) + ") m is more than one sector angle outside the sector (" +
                     std::to_string(k) + " sector angles)");
    const Mat3& m = rot(R, k);
    P.x[i] = per.rotate_point(m, P.x[i]);
    P.v[i] = m * P.v[i];
    P.w[i] = m * P.w[i];
    P.f[i] = m * P.f[i];
    P.t[i] = m * P.t[i];
    wrap_of_id[static_cast<std::size_t>(P.id[i])] = static_cast<std::int8_t>(k);
  }
  return wrap_of_id;
}

// Uniform cell grid over the particles' bounding box; cells of at least one interaction range (2 r_max +
// skin), so the neighbours of a particle are in its own and the 26 adjacent cells.
struct CellGrid {
  Vec3 lo = Vec3::Zero();
  double cell = 1.0;
  std::array<std::int64_t, 3> dims{};
  std::vector<std::size_t> cell_of;  // (n) cell of each slot
  std::vector<Index> cell_begin;     // (cells + 1) CSR over cells
  std::vector<Index> order;          // (n + images) points ordered by cell: slot k < n, image n + m
  // after sort_by_cell: the slots of cell c are real_begin[c] .. real_begin[c + 1] - 1 (cells + 1; empty
  // when the particles are not sorted), and in `order` they come first in the cell, before its images
  std::vector<Index> real_begin;
  // periodic images of the particles near the faces (add_images): a particle within one interaction range
  // of face A is seen across face B as R^+1 x, and the other way round
  std::vector<std::int8_t> near;  // (n) bit 1: near face A, bit 2: near face B
  std::vector<Vec3> img_x;
  std::vector<Index> img_slot;
  std::vector<std::int8_t> img_shift;

  std::int64_t coord(const Vec3& x, int a) const {
    return std::clamp(static_cast<std::int64_t>((x[a] - lo[a]) / cell), std::int64_t{0}, dims[a] - 1);
  }
  std::size_t index(std::int64_t cx, std::int64_t cy, std::int64_t cz) const {
    return static_cast<std::size_t>((cz * dims[1] + cy) * dims[0] + cx);
  }
};

// The periodic images of the particles near the faces (reach: one interaction range, 2 r_max + skin).
void find_images(const World& w, const ImageRotations& R, double reach, CellGrid& g) {
  const Particles& P = w.particles;
  const RotationalPeriodic& per = w.periodic;
  const Index n = P.size();
  g.near.assign(n, 0);
  g.img_x.clear();
  g.img_slot.clear();
  g.img_shift.clear();
  for (Index i = 0; i < n; ++i) {
    g.near[i] = static_cast<std::int8_t>((per.distance_face_a(P.x[i]) < reach ? 1 : 0) |
                                         (per.distance_face_b(P.x[i]) < reach ? 2 : 0));
    for (const int k : {1, -1})
      if (g.near[i] & (k == 1 ? 1 : 2)) {
        g.img_x.push_back(per.rotate_point(rot(R, k), P.x[i]));
        g.img_slot.push_back(i);
        g.img_shift.push_back(static_cast<std::int8_t>(k));
      }
  }
}

// Sets the skin and bins the particles into the grid (periodic: a grid that also covers the images).
CellGrid build_cell_grid(World& w, const ImageRotations& R) {
  const Particles& P = w.particles;
  const Index n = P.size();
  double r_min = 1e300, r_max = 0.0;
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (Index i = 0; i < n; ++i) {
    r_min = std::min(r_min, P.radius[i]);
    r_max = std::max(r_max, P.radius[i]);
    lo = lo.cwiseMin(P.x[i]);
    hi = hi.cwiseMax(P.x[i]);
  }
  if (n == 0) {
    r_min = r_max = 1.0;
    lo = hi = Vec3::Zero();
  }
  w.nb.skin = w.neighbour.skin > 0.0 ? w.neighbour.skin : 0.3 * r_min;
  CellGrid g;
  if (w.periodic.enabled) {
    find_images(w, R, 2.0 * r_max + w.nb.skin, g);
    for (const Vec3& x : g.img_x) {
      lo = lo.cwiseMin(x);
      hi = hi.cwiseMax(x);
    }
  }
  const auto n_points = static_cast<std::int64_t>(n) + static_cast<std::int64_t>(g.img_x.size());
  g.lo = lo;
  g.cell = 2.0 * r_max + w.nb.skin;
  for (;;) {
    for (int a = 0; a < 3; ++a) g.dims[a] = static_cast<std::int64_t>((hi[a] - lo[a]) / g.cell) + 1;
    if (g.dims[0] * g.dims[1] * g.dims[2] <= 8 * n_points + 64) break;
    g.cell *= 1.5;  // a few far-flung particles must not explode the grid
  }
  const auto ncell = static_cast<std::size_t>(g.dims[0] * g.dims[1] * g.dims[2]);
  g.cell_of.resize(n);
  g.cell_begin.assign(ncell + 1, 0);
  for (Index i = 0; i < n; ++i) {
    g.cell_of[i] = g.index(g.coord(P.x[i], 0), g.coord(P.x[i], 1), g.coord(P.x[i], 2));
    ++g.cell_begin[g.cell_of[i] + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) g.cell_begin[c + 1] += g.cell_begin[c];
  g.order.resize(n);
  std::vector<Index> fill(g.cell_begin.begin(), g.cell_begin.end() - 1);
  for (Index i = 0; i < n; ++i) g.order[fill[g.cell_of[i]]++] = i;
  return g;
}

// Re-sorts the particles by cell (cache locality); the grid then lists slots 0..n-1 in order.
void sort_by_cell(Particles& P, CellGrid& g) {
  const Index n = P.size();
  P.permute(g.order);
  std::vector<std::size_t> c2(n);
  for (Index k = 0; k < n; ++k) c2[k] = g.cell_of[g.order[k]];
  g.cell_of.swap(c2);
  for (Index k = 0; k < n; ++k) g.order[k] = k;
  g.real_begin = g.cell_begin;
}

// Periodic: the images (of the particles' current slots) binned into the grid after the particles, so
// that order lists points n + m for image m.
void bin_images(const World& w, const ImageRotations& R, CellGrid& g) {
  const Particles& P = w.particles;
  const Index n = P.size();
  double r_max = 0.0;
  for (Index i = 0; i < n; ++i) r_max = std::max(r_max, P.radius[i]);
  find_images(w, R, 2.0 * r_max + w.nb.skin, g);  // slots may have moved in the sort
  const Index m = static_cast<Index>(g.img_x.size());
  const std::size_t ncell = g.cell_begin.size() - 1;
  std::vector<std::size_t> cell_of(static_cast<std::size_t>(n + m));
  std::fill(g.cell_begin.begin(), g.cell_begin.end(), 0);
  for (Index k = 0; k < n + m; ++k) {
    const Vec3& x = k < n ? P.x[k] : g.img_x[k - n];
    cell_of[k] = g.index(g.coord(x, 0), g.coord(x, 1), g.coord(x, 2));
    ++g.cell_begin[cell_of[k] + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) g.cell_begin[c + 1] += g.cell_begin[c];
  g.order.resize(static_cast<std::size_t>(n + m));
  std::vector<Index> fill(g.cell_begin.begin(), g.cell_begin.end() - 1);
  for (Index k = 0; k < n + m; ++k) g.order[fill[cell_of[k]]++] = k;
}

// Ball-ball half list, parallel over rows; each row sorted by (j, image).
void build_pair_list(World& w, const CellGrid& g) {
  const Particles& P = w.particles;
  NeighbourData& nb = w.nb;
  const Index n = P.size();
  const double skin = nb.skin;
  const bool sorted = !g.real_begin.empty();
  using Found = std::vector<std::pair<Index, std::int8_t>>;
  // Row i's pairs appended to buf. Sorted by cell, the slots j > i are those of i's cell after i and those
  // of the later cells (the stencil's cells come in ascending order), so only they are tested, each
  // appended branch-free (the test is random: a branch on it mispredicted), and they come out ascending;
  // the images (periodic) are tested in every cell, and a row with one is sorted. Not sorted: every point
  // of the 27 cells, and the row sorted.
  const auto find_row = [&](Index i, Found& buf) {
    const std::size_t row0 = buf.size();
    const Vec3& xi = P.x[i];
    const double ri = P.radius[i];
    const std::int64_t cx = g.coord(xi, 0), cy = g.coord(xi, 1), cz = g.coord(xi, 2);
    const std::size_t ci = g.index(cx, cy, cz);
    bool any_image = false;
    for (std::int64_t z = std::max<std::int64_t>(cz - 1, 0); z <= std::min(cz + 1, g.dims[2] - 1); ++z)
      for (std::int64_t y = std::max<std::int64_t>(cy - 1, 0); y <= std::min(cy + 1, g.dims[1] - 1); ++y)
        for (std::int64_t x = std::max<std::int64_t>(cx - 1, 0); x <= std::min(cx + 1, g.dims[0] - 1); ++x) {
          const std::size_t c = g.index(x, y, z);
          Index k = g.cell_begin[c];
          if (sorted) {
            const Index real_end = g.real_begin[c + 1];
            const Index first = c < ci ? real_end : std::max(g.real_begin[c], i + 1);
            if (first < real_end) {
              std::size_t used = buf.size();
              buf.resize(used + static_cast<std::size_t>(real_end - first));
              for (Index j = first; j < real_end; ++j) {
                const double cut = ri + P.radius[j] + skin;
                buf[used] = {j, std::int8_t{0}};
                used += (P.x[j] - xi).squaredNorm() < cut * cut;
              }
              buf.resize(used);
            }
            k += g.real_begin[c + 1] - g.real_begin[c];  // the cell's images follow its slots
          }
          for (; k < g.cell_begin[c + 1]; ++k) {
            const Index pt = g.order[k];
            const Index j = pt < n ? pt : g.img_slot[pt - n];  // a particle, or an image of one
            if (j <= i) continue;
            const double cut = ri + P.radius[j] + skin;
            const Vec3& xj = pt < n ? P.x[j] : g.img_x[pt - n];
            if ((xj - xi).squaredNorm() < cut * cut) {
              buf.emplace_back(j, pt < n ? std::int8_t{0} : g.img_shift[pt - n]);
              any_image |= pt >= n;
            }
          }
        }
    if (!sorted || any_image) std::sort(buf.begin() + static_cast<std::ptrdiff_t>(row0), buf.end());
  };
  // One pass over the cells: each thread takes a contiguous range of rows and keeps its rows' pairs, each
  // row sorted (a fixed order, independent of the cell traversal), until the row starts are known; then it
  // copies them into place. (Counting first and finding them again visited every cell twice.)
  nb.row_start.assign(n + 1, 0);
  const int team = n >= kParallelMin ? w.threads.team() : 1;
  std::vector<Found> found(static_cast<std::size_t>(team));
#pragma omp parallel if (n >= kParallelMin) num_threads(team)
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    const Index a = static_cast<Index>(static_cast<std::int64_t>(n) * t / nt);
    const Index b = static_cast<Index>(static_cast<std::int64_t>(n) * (t + 1) / nt);
    auto& buf = found[static_cast<std::size_t>(t)];
    for (Index i = a; i < b; ++i) {
      const std::size_t row0 = buf.size();
      find_row(i, buf);
      nb.row_start[i + 1] = static_cast<Index>(buf.size() - row0);
    }
#pragma omp barrier
#pragma omp single
    {  // (its implied barrier: the row starts and the lists' sizes are complete after it)
      for (Index i = 0; i < n; ++i) nb.row_start[i + 1] += nb.row_start[i];
      nb.pair_j.resize(nb.row_start[n]);
      nb.pair_image.assign(nb.row_start[n], 0);
    }
    Index p = nb.row_start[a];
    for (const auto& [j, s] : buf) {
      nb.pair_image[p] = s;
      nb.pair_j[p++] = j;
    }
  }
}

// Transpose of the half list: for each particle, the pairs where it is j, ordered by i; and each pair's
// slot in it.
void build_transpose(NeighbourData& nb, Index n) {
  const Index npair = nb.row_start[n];
  nb.col_start.assign(n + 1, 0);
  for (Index p = 0; p < npair; ++p) ++nb.col_start[nb.pair_j[p] + 1];
  for (Index i = 0; i < n; ++i) nb.col_start[i + 1] += nb.col_start[i];
  nb.pair_col.resize(npair);
  std::vector<Index> fill(nb.col_start.begin(), nb.col_start.end() - 1);
  for (Index p = 0; p < npair; ++p) nb.pair_col[p] = fill[nb.pair_j[p]]++;
}

// Ball-wall candidates per particle (count pass, then fill pass), walls in index order: every wall
// directly; periodic: the walls that the rotation does not map onto themselves also through the images
// of the balls near the faces.
void build_wall_candidates(World& w, const CellGrid& g, const ImageRotations& R) {
  const Particles& P = w.particles;
  NeighbourData& nb = w.nb;
  const Index n = P.size();
  const double skin = nb.skin;
  const Index nwall = static_cast<Index>(w.walls.size());
  const RotationalPeriodic& per = w.periodic;
  std::vector<std::uint8_t> variant(static_cast<std::size_t>(nwall), 0);
  if (per.enabled)
    for (Index k = 0; k < nwall; ++k) variant[k] = !invariant_under(w.walls[k], per);
  std::vector<WallPose> pose(static_cast<std::size_t>(nwall));
  for (Index k = 0; k < nwall; ++k) pose[k] = wall_pose(w.walls[k]);
  // A sphere around each box (the ring's 36 flanges) in its current pose: a ball centre farther than
  // |half| + r + skin from the box's centre is farther than r + skin from the box (its distance to the box
  // is at least |x - c| - |half|), so the exact test is skipped for it (it was half of a rebuild: every
  // ball against every flange, twice). A relative slack of 1e-9 on the squared bound keeps every ball the
  // exact test accepts (rounding is ~1e-16 of it): the same candidate lists.
  struct Bound {
    Vec3 c{0, 0, 0};
    double rad = -1.0;  // < 0: unbounded shape, always tested exactly
  };
  std::vector<Bound> bound(static_cast<std::size_t>(nwall));
  for (Index k = 0; k < nwall; ++k) {
    const Wall& wall = w.walls[k];
    if (const auto* box = std::get_if<BoxWall>(&wall.shape)) {
      // the box centre where the wall's pose has carried it, as shape_contact() maps a contact point
      bound[k].c = pose[k].moved
                       ? Vec3(pose[k].axis_point + pose[k].rotation * (box->center - wall.motion.axis_point))
                       : Vec3(box->center + wall.offset);
      bound[k].rad = box->half.norm();
    }
  }
  const auto near_wall = [&](Index k, const Vec3& x, double r) {
    const Bound& b = bound[k];
    if (b.rad < 0.0) return true;
    const double lim = b.rad + r + skin;
    return (x - b.c).squaredNorm() <= lim * lim * (1.0 + 1e-9);
  };
  auto for_each_wall = [&](Index i, auto&& fn) {
    for (Index k = 0; k < nwall; ++k) {
      if (near_wall(k, P.x[i], P.radius[i]) && wall_contact(w.walls[k], pose[k], P.x[i], P.radius[i], skin))
        fn(k, std::int8_t{0});
      if (per.enabled && variant[k] && g.near[i])
        for (const int s : {1, -1}) {
          if (!(g.near[i] & (s == 1 ? 1 : 2))) continue;
          const Vec3 xs = per.rotate_point(rot(R, s), P.x[i]);
          if (near_wall(k, xs, P.radius[i]) && wall_contact(w.walls[k], pose[k], xs, P.radius[i], skin))
            fn(k, static_cast<std::int8_t>(s));
        }
    }
  };
  // one pass: each thread tests a contiguous range of balls and keeps its candidates in order, then they
  // are copied into place (the ranges follow each other, and so do their candidates)
  nb.wall_start.assign(n + 1, 0);
  const int team = n >= kParallelMin ? w.threads.team() : 1;
  std::vector<std::vector<std::pair<Index, std::int8_t>>> found(static_cast<std::size_t>(team));
  std::vector<Index> range_first(static_cast<std::size_t>(team) + 1, n);
#pragma omp parallel num_threads(team)
  {
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
    const Index first = static_cast<Index>(static_cast<std::int64_t>(n) * t / nt);
    const Index last = static_cast<Index>(static_cast<std::int64_t>(n) * (t + 1) / nt);
    range_first[static_cast<std::size_t>(t)] = first;
    auto& mine = found[static_cast<std::size_t>(t)];
    for (Index i = first; i < last; ++i) {
      const std::size_t before = mine.size();
      for_each_wall(i, [&](Index k, std::int8_t s) { mine.emplace_back(k, s); });
      nb.wall_start[i + 1] = static_cast<Index>(mine.size() - before);
    }
  }
  for (Index i = 0; i < n; ++i) nb.wall_start[i + 1] += nb.wall_start[i];
  nb.wall_id.resize(nb.wall_start[n]);
  nb.wall_image.assign(nb.wall_start[n], 0);
  for (std::size_t t = 0; t < found.size(); ++t) {
    Index q = nb.wall_start[range_first[t]];
    for (const auto& [k, s] : found[t]) {
      nb.wall_id[q] = k;
      nb.wall_image[q++] = s;
    }
  }
}

// Fresh per-contact slots; the histories of contacts that were active carry over by key. Periodic: a pair's
// history was evaluated in the frame of its old body i before the wraps, the new one is in the frame of
// the new body i after its wrap: the same body -> rotate by its wrap; the other body (slots swapped) ->
// negate and rotate by its wrap less the old image shift. A wall contact's history lives in the frame of
// the ball's image that touches the wall: rotate by the change of that image (none for a wall seen across
// a face, the ball's wrap for a wall that exists all around).
void carry_histories(World& w, const OldHistories& old, const std::vector<std::int8_t>& wrap_of_id,
                     const ImageRotations& R) {
  const Particles& P = w.particles;
  NeighbourData& nb = w.nb;
  const Index n = P.size();
  const Index npair = nb.row_start[n], nq = nb.wall_start[n];
  nb.pair_hist.assign(npair, ContactHistory{});
  nb.pair_active.assign(npair, 0);
  nb.pair_force.assign(npair, Vec3::Zero());
  nb.pair_torque_i.assign(npair, Vec3::Zero());
  nb.col_load.assign(npair, {Vec3::Zero(), Vec3::Zero()});
  nb.wall_hist.assign(nq, ContactHistory{});
  nb.wall_active.assign(nq, 0);
  nb.wall_force.assign(nq, Vec3::Zero());
  nb.wall_point.assign(nq, Vec3::Zero());
  nb.wall_torque.assign(nq, Vec3::Zero());
  if (old.empty()) return;
  const bool periodic = w.periodic.enabled;
  auto wrap = [&](Index id) { return periodic ? int(wrap_of_id[static_cast<std::size_t>(id)]) : 0; };
#pragma omp parallel for schedule(dynamic, 256) if (n >= kParallelMin) num_threads(w.threads.team())
  for (Index i = 0; i < n; ++i) {
    for (Index p = nb.row_start[i]; p < nb.row_start[i + 1]; ++p)
      if (const Keyed* k = find_history(old.pairs, pair_key(P.id[i], P.id[nb.pair_j[p]]))) {
        const Index idi = P.id[i];
        if (!periodic)
          nb.pair_hist[p] = history_for(*k, idi);
        else if (k->body_i_id == idi)
          nb.pair_hist[p] = rotated(k->h, rot(R, wrap(idi)));
        else
          nb.pair_hist[p] = rotated(history_for(*k, idi), rot(R, wrap(idi) - k->image));
        nb.pair_active[p] = 1;
      }
    for (Index q = nb.wall_start[i]; q < nb.wall_start[i + 1]; ++q)
      if (const Keyed* k = find_history(old.walls, wall_key(P.id[i], nb.wall_id[q]))) {
        // the ball is always body i of a wall contact
        const int turn = periodic ? nb.wall_image[q] + wrap(P.id[i]) - k->image : 0;
        nb.wall_hist[q] = turn == 0 ? k->h : rotated(k->h, rot(R, turn));
        nb.wall_active[q] = 1;
      }
  }
}

// Positions and wall poses the next needs_rebuild() measures displacements from.
void record_reference(World& w) {
  NeighbourData& nb = w.nb;
  nb.x_ref = w.particles.x;
  nb.wall_offset_ref.resize(w.walls.size());
  nb.wall_angle_ref.resize(w.walls.size());
  for (std::size_t k = 0; k < w.walls.size(); ++k) {
    nb.wall_offset_ref[k] = w.walls[k].offset;
    nb.wall_angle_ref[k] = w.walls[k].angle;
  }
}

}  // namespace

void rebuild_neighbours(World& w) {
  const ImageRotations R = image_rotations(w.periodic);
  const OldHistories old = histories_by_key(w);
  const std::vector<std::int8_t> wraps = wrap_into_sector(w, R);
  CellGrid grid = build_cell_grid(w, R);
  if (w.neighbour.sort_particles) sort_by_cell(w.particles, grid);
  if (w.periodic.enabled) bin_images(w, R, grid);
  build_pair_list(w, grid);
  build_transpose(w.nb, w.particles.size());
  build_wall_candidates(w, grid, R);
  carry_histories(w, old, wraps, R);
  record_reference(w);
  w.nb.valid = true;
  w.nb.near_valid = false;
  w.nb.slot_owners_valid = false;
  w.nb.wall_groups_valid = false;
  ++w.profile.rebuilds;
}

// --- step, in its stages ------------------------------------------------------------------------------

namespace {

// What every stage of one step reads: the world and the step's constants.
struct StepContext {
  World& w;
  Particles& P;
  NeighbourData& nb;
  const ContactModel& model;
  const Index n;
  const double dt;
  const ImageRotations R;  // rotations by whole sector angles (identity without periodicity)
};

// Raw views of the pair slots for the contact-forces stage. Through them the compiler may keep every
// array's address in a register: a store through a byte-typed vector element (pair_active) may alias
// anything, so with the vectors themselves every later access reloads its data pointer.
struct PairSlots {
  const Index* pair_j;
  const std::int8_t* image;
  const Index* pair_col;
  std::uint8_t* active;
  ContactHistory* hist;
  Vec3* force;
  Vec3* torque_i;
  NeighbourData::ColumnLoad* col_load;
  explicit PairSlots(NeighbourData& nb)
      : pair_j(nb.pair_j.data()),
        image(nb.pair_image.data()),
        pair_col(nb.pair_col.data()),
        active(nb.pair_active.data()),
        hist(nb.pair_hist.data()),
        force(nb.pair_force.data()),
        torque_i(nb.pair_torque_i.data()),
        col_load(nb.col_load.data()) {}
};

// A contact that has just opened: its history and loads reset.
void open_pair(const PairSlots& ps, Index p) {
  ps.active[p] = 0;
  ps.hist[p] = ContactHistory{};
  ps.force[p].setZero();
  ps.torque_i[p].setZero();
  ps.col_load[ps.pair_col[p]] = {Vec3::Zero(), Vec3::Zero()};
}

// Body j of pair slot p as the pair sees it: x_j, or its periodic image R^s x_j.
Vec3 pair_partner(const StepContext& c, const Vec3* x, Index j, int s) {
  return s == 0 ? x[j] : c.w.periodic.rotate_point(rot(c.R, s), x[j]);
}

// The owner of every entry of lists 0 .. n-1 laid out one after the other (list i's entries [start[i],
// start[i + 1])): owner[e] = i. What lets a pass over the entries run as one flat loop (a loop per list
// ended after a few entries, and its exit branch mispredicted).
void list_owners(const std::vector<Index>& start, Index n, std::vector<Index>& owner) {
  owner.resize(static_cast<std::size_t>(start[n]));
  for (Index i = 0; i < n; ++i)
    for (Index e = start[i]; e < start[i + 1]; ++e) owner[e] = i;
}

// Each pair slot's row and each column slot's particle, for the near list's flat loops (rebuilt with the
// lists; 3.6 slots per row on average).
void build_slot_owners(NeighbourData& nb, Index n) {
  list_owners(nb.row_start, n, nb.pair_row);
  list_owners(nb.col_start, n, nb.col_particle);
  nb.slot_owners_valid = true;
}

// One thread's share of a flat compaction (FlatCompaction): its lists [a, b), their entries [ea, eb),
// and what it kept of them and their work.
struct CompactionShare {
  Index a = 0, b = 0, ea = 0, eb = 0, kept = 0, work = 0;
};

// The kept entries of lists 0 .. n-1 that lie one after the other (list i's entries [start[i],
// start[i + 1]), owner[e] the list of entry e), moved together in the same order, in one loop per thread
// over its lists' entries (no loop per list). Inside a parallel region of as many threads as the
// constructor was given:
//   scan(t, visit)   thread t (its lists by count) calls visit(e, i, m) for its entries in order; visit
//                    writes the output entry m for entry e of list i and returns {kept, work} (kept 0 or 1:
//                    the next output is m + kept). Each thread writes from its first entry's index on,
//                    so its outputs never reach past its own entries. Then out_start[i + 1] holds the
//                    output index after list i's last entry and out_work[i + 1] the thread's work so far
//                    (-1 for an empty list).
//   close(move, extra_of_range)
//                    one thread (after a barrier): the threads' outputs moved down to follow each other
//                    (move(from, to, count) moves every output array), in thread order; extra_of_range(a, b)
//                    is the work lists [a, b) cost whatever they keep
//   finish(t, extra_through)
//                    thread t (after a barrier): out_start[i] (n + 1 entries) the start of list i's kept
//                    entries, out_work[i] the cumulated work of lists [0, i), their entries' work plus what
//                    they cost whatever they keep (extra_through(a, i): that of lists [a, i], a thread's
//                    first)
struct FlatCompaction {
  Index n;
  const Index* start;
  const Index* owner;
  Index* out_start;
  Index* out_work;
  std::vector<CompactionShare> share;
  std::vector<Index> offset, work_offset;

  FlatCompaction(Index n_, const Index* start_, const Index* owner_, Index* out_start_, Index* out_work_,
                 int threads)
      : n(n_),
        start(start_),
        owner(owner_),
        out_start(out_start_),
        out_work(out_work_),
        share(static_cast<std::size_t>(threads)),
        offset(static_cast<std::size_t>(threads) + 1),
        work_offset(static_cast<std::size_t>(threads) + 1) {}

  template <class Visit>
  void scan(int t, Visit&& visit) {
    CompactionShare& s = share[static_cast<std::size_t>(t)];
    const auto nt = static_cast<std::int64_t>(share.size());
    s.a = static_cast<Index>(static_cast<std::int64_t>(n) * t / nt);
    s.b = static_cast<Index>(static_cast<std::int64_t>(n) * (t + 1) / nt);
    s.ea = start[s.a];
    s.eb = start[s.b];
    for (Index i = s.a; i < s.b; ++i) out_start[i + 1] = -1;
    Index m = s.ea, work = 0;
    for (Index e = s.ea; e < s.eb; ++e) {
      const Index i = owner[e];
      const auto [kept, w] = visit(e, i, m);
      m += kept;
      work += w;
      out_start[i + 1] = m;
      out_work[i + 1] = work;
    }
    s.kept = m - s.ea;
    s.work = work;
  }

  template <class Move, class Extra>
  void close(Move&& move, Extra&& extra_of_range) {
    out_start[0] = 0;
    out_work[0] = 0;
    for (std::size_t t = 0; t < share.size(); ++t) {
      const CompactionShare& s = share[t];
      offset[t + 1] = offset[t] + s.kept;
      work_offset[t + 1] = work_offset[t] + s.work + extra_of_range(s.a, s.b);
      if (s.kept > 0 && offset[t] != s.ea) move(s.ea, offset[t], s.kept);
    }
  }

  template <class Extra>
  void finish(int t, Extra&& extra_through) {
    const CompactionShare& s = share[static_cast<std::size_t>(t)];
    const Index shift = s.ea - offset[static_cast<std::size_t>(t)];
    const Index work0 = work_offset[static_cast<std::size_t>(t)];
    Index end = offset[static_cast<std::size_t>(t)], work = 0;
    for (Index i = s.a; i < s.b; ++i) {
      const Index e = out_start[i + 1];
      const bool listed = e >= 0;
      end = listed ? e - shift : end;
      work = listed ? out_work[i + 1] : work;
      out_start[i + 1] = end;
      out_work[i + 1] = work0 + work + extra_through(s.a, i);
    }
  }
};

// The near list: of each row's listed pairs, those within near_skin of touching now. A listed pair left
// out cannot touch before the next build (neither body moves by more than near_skin / 2 until then); if it
// touched in the last step it has opened now, and is reset as the contact stage resets an opening contact.
// With it: the near column slots of each particle, and the work of each row (contact stage) and particle
// (gather) for the threads' split.
void build_near_list(StepContext& c) {
  NeighbourData& nb = c.nb;
  const Index n = c.n;
  nb.near_skin = std::min(nb.skin, c.w.neighbour.near_skin > 0.0 ? c.w.neighbour.near_skin : 0.1 * nb.skin);
  if (!nb.slot_owners_valid) build_slot_owners(nb, n);
  const auto npair = static_cast<std::size_t>(nb.row_start[n]);
  nb.near_pair.resize(npair);
  nb.near_row.resize(npair);
  nb.near_col.resize(npair);
  nb.near_col_particle.resize(npair);
  nb.col_is_near.resize(npair);
  nb.near_start.resize(static_cast<std::size_t>(n) + 1);
  nb.near_work.resize(static_cast<std::size_t>(n) + 1);
  nb.near_col_start.resize(static_cast<std::size_t>(n) + 1);
  nb.gather_work.resize(static_cast<std::size_t>(n) + 1);
  std::uint8_t* col_is_near = nb.col_is_near.data();
  const PairSlots ps(nb);
  NeighbourData::NearPair* near_pair = nb.near_pair.data();
  Index* near_row = nb.near_row.data();
  Index* near_col = nb.near_col.data();
  Index* near_col_particle = nb.near_col_particle.data();
  const Index* wall_start = nb.wall_start.data();
  const Vec3* x = c.P.x.data();
  const double* radius = c.P.radius.data();
  const double margin = nb.near_skin;
  const int team = n >= kParallelMin ? c.w.threads.team() : 1;
  FlatCompaction rows(n, nb.row_start.data(), nb.pair_row.data(), nb.near_start.data(), nb.near_work.data(),
                      team);
  FlatCompaction cols(n, nb.col_start.data(), nb.col_particle.data(), nb.near_col_start.data(),
                      nb.gather_work.data(), team);
  // a compaction's move of its two output arrays (FlatCompaction::close)
  const auto move_down = [](auto* a, auto* b) {
    return [=](Index from, Index to, Index count) {
      std::copy(a + from, a + from + count, a + to);
      std::copy(b + from, b + from + count, b + to);
    };
  };
#pragma omp parallel num_threads(team)
  {
    const int t = omp_get_thread_num();
    // the rows: a pair costs the contact stage about 1 if near, 3 if touching (its lane's loads, the law
    // and the stores: perf, shear), and a row 1
    rows.scan(t, [&](Index p, Index i, Index m) -> std::pair<Index, Index> {
      const Index j = ps.pair_j[p];
      const double rs = radius[i] + radius[j], cut = rs + margin;
      const double d2 = (x[i] - pair_partner(c, x, j, ps.image[p])).squaredNorm();
      const bool near = d2 < cut * cut, touching = d2 < rs * rs;
      // branch-free in `near` (random: a branch on it mispredicted); an entry written past the last kept
      // one is overwritten by the next or left unused
      near_pair[m] = {p, j, ps.pair_col[p], ps.image[p]};
      near_row[m] = i;
      if (!near & (ps.active[p] != 0)) open_pair(ps, p);  // (`&`: no branch on `near`)
      col_is_near[ps.pair_col[p]] = near;
      return {static_cast<Index>(near), static_cast<Index>(near) + 2 * static_cast<Index>(touching)};
    });
#pragma omp barrier
#pragma omp single
    rows.close(move_down(near_pair, near_row), [](Index a, Index b) { return b - a; });
    // (the single's barrier: every col_is_near written)
    rows.finish(t, [](Index a, Index i) { return i - a + 1; });
    // the columns: a particle costs the gather 2 (its integration), plus 1 per near column slot and wall
    // candidate
    cols.scan(t, [&](Index k, Index j, Index m) -> std::pair<Index, Index> {
      near_col[m] = k;
      near_col_particle[m] = j;
      return {static_cast<Index>(col_is_near[k]), static_cast<Index>(col_is_near[k])};
    });
#pragma omp barrier
#pragma omp single
    cols.close(move_down(near_col, near_col_particle),
               [&](Index a, Index b) { return 2 * (b - a) + (wall_start[b] - wall_start[a]); });
    cols.finish(t, [&](Index a, Index i) { return 2 * (i - a + 1) + (wall_start[i + 1] - wall_start[a]); });
  }
  nb.x_near_ref = c.P.x;
  nb.near_valid = true;
  nb.wall_work_valid = false;  // the walls' split follows the touching candidates at the same pace
}

void stage_neighbours(StepContext& c) {
  const Rebuild r = needs_rebuild(c.w);
  if (r == Rebuild::all) rebuild_neighbours(c.w);
  if (r != Rebuild::none) build_near_list(c);
}

// The bodies of a batch's lanes (filled by the scan), for the second pass that loads their state.
// Each lane's near-list entry is copied whole (one 16-byte store in the scan instead of one per field).
struct BatchBodies {
  NeighbourData::NearPair pair[PairBatch::B];  // the pair's slot, body j, column slot and image
  Index i[PairBatch::B];
};

// Writes a batch's results to the pair slots it was filled from, and the loads on body j to its column
// slots, rotated back into j's frame when the pair acts with an image of j.
void store_batch(const StepContext& c, const PairSlots& ps, const BatchBodies& bodies, const PairBatch& b) {
  // local copies of the addresses: the byte stores into `active` may alias anything reached through ps
  std::uint8_t* active = ps.active;
  ContactHistory* hist = ps.hist;
  Vec3* force = ps.force;
  Vec3* torque_i = ps.torque_i;
  NeighbourData::ColumnLoad* col_load = ps.col_load;
  Vec3* row_force = c.nb.row_force.data();
  Vec3* row_torque = c.nb.row_torque.data();
  for (int k = 0; k < b.count; ++k) {
    const Index p = bodies.pair[k].slot;
    active[p] = 1;
    hist[p].fs = Vec3(b.fsx[k], b.fsy[k], b.fsz[k]);
    hist[p].mr = Vec3(b.mrx[k], b.mry[k], b.mrz[k]);
    const Vec3 f(b.fx[k], b.fy[k], b.fz[k]);
    const Vec3 tj(b.tjx[k], b.tjy[k], b.tjz[k]);
    const Vec3 ti(b.tix[k], b.tiy[k], b.tiz[k]);
    force[p] = f;
    torque_i[p] = ti;
    // row i's sums, in slot order (a batch's lanes are in scan order, and row i's follow its start)
    row_force[bodies.i[k]] += f;
    row_torque[bodies.i[k]] += ti;
    NeighbourData::ColumnLoad& col = col_load[bodies.pair[k].col];
    if (const int s = bodies.pair[k].image; s != 0) {
      col.force_i = rot(c.R, -s) * f;
      col.torque = rot(c.R, -s) * tj;
    } else {
      col.force_i = f;
      col.torque = tj;
    }
  }
}

// Lane k of three lane arrays of a batch: a vector's components.
inline void set_lane(double* ax, double* ay, double* az, int k, const Vec3& a) {
  ax[k] = a.x();
  ay[k] = a.y();
  az[k] = a.z();
}

// Second pass over a filled batch: the two bodies' masses, velocities, spins (j's rotated with its
// periodic image) and the pair's history into the lanes.
void load_batch_state(const StepContext& c, const PairSlots& ps, const BatchBodies& bodies, PairBatch& b) {
  const Vec3* v = c.P.v.data();
  const Vec3* w = c.P.w.data();
  const double* radius = c.P.radius.data();
  const double* mass = c.P.mass.data();
  for (int k = 0; k < b.count; ++k) {
    const Index i = bodies.i[k], j = bodies.pair[k].j;
    const int s = bodies.pair[k].image;
    b.ri[k] = radius[i];
    b.mi[k] = mass[i];
    b.mj[k] = mass[j];
    set_lane(b.vix, b.viy, b.viz, k, v[i]);
    set_lane(b.wix, b.wiy, b.wiz, k, w[i]);
    // (a branch, not a ?: between v[j] and a rotated copy: the copy went through the stack, and its
    // halves were read back before the store had landed)
    if (s == 0) {
      set_lane(b.vjx, b.vjy, b.vjz, k, v[j]);
      set_lane(b.wjx, b.wjy, b.wjz, k, w[j]);
    } else {
      const Mat3& r = rot(c.R, s);
      set_lane(b.vjx, b.vjy, b.vjz, k, Vec3(r * v[j]));
      set_lane(b.wjx, b.wjy, b.wjz, k, Vec3(r * w[j]));
    }
    // the lane's column slot (store_batch), requested now: it is far from i's in memory. (j's velocity
    // and spin, prefetched too until 2f100ec, are in the L2 cache anyway: without their requests the
    // contact stage was 1 % faster.)
    __builtin_prefetch(&ps.col_load[bodies.pair[k].col], 1);
    const ContactHistory& h = ps.hist[bodies.pair[k].slot];
    set_lane(b.fsx, b.fsy, b.fsz, k, h.fs);
    set_lane(b.mrx, b.mry, b.mrz, k, h.mr);
  }
}

// Ball-ball contact law, parallel over rows: each pair writes only its own slots. The touching pairs of
// a thread's rows are gathered into batches and evaluated by the vectorised kernel (contact_batch.hpp),
// which gives each pair the bits of the scalar contact_force().
//
// The scan covers the near list only (build_near_list; no other listed pair can touch), in one loop across
// the rows of the thread's range. It is branch-free in the touching test (which near pairs touch is
// random, so a branch on it mispredicts often): every scanned pair writes its geometry into the next free
// lane and the lane count advances only if the pair touches. The bodies' state is loaded for the touching
// lanes only, in a second pass when the batch is full. (An AVX-512 scan, 8 entries at a time with the
// positions gathered and the touching lanes compressed into the batch, was 5 % slower than this loop: this
// machine's gathers cost more than the scalar loads they replace; not kept.)
void stage_contact_forces(StepContext& c) {
  const Index n = c.n;
  const double dt = c.dt;
  const ContactModel& model = c.model;
  const LinearParams& bb = model.ball_ball;
  const PairSlots ps(c.nb);
  const Index* near_start = c.nb.near_start.data();
  const Index* near_row = c.nb.near_row.data();
  const NeighbourData::NearPair* near_pair = c.nb.near_pair.data();
  const Index* near_work = c.nb.near_work.data();
  const Vec3* x = c.P.x.data();
  const double* radius = c.P.radius.data();
  const double* mass = c.P.mass.data();
  const Vec3 g = c.w.gravity;
  c.nb.row_force.resize(static_cast<std::size_t>(n));
  c.nb.row_torque.resize(static_cast<std::size_t>(n));
  Vec3* row_force = c.nb.row_force.data();
  Vec3* row_torque = c.nb.row_torque.data();
  // The scan keeps its arrays and the lane count in locals of the region (firstprivate): shared variables
  // reach the region through memory, and every store to a lane made the compiler reload them (perf: the
  // loop carried the lane count through a store and a load, and reloaded five pointers per pair).
#pragma omp parallel if (n >= kParallelMin) num_threads(c.w.threads.team()) \
    firstprivate(near_start, near_row, near_pair, near_work, x, radius, mass, row_force, row_torque)
  {
    const std::uint8_t* const active = ps.active;
    PairBatch b;
    BatchBodies bodies;
    int count = 0;
    const auto flush = [&] {
      b.count = count;
      load_batch_state(c, ps, bodies, b);
      pair_contact_batch(bb, model, dt, b);
      store_batch(c, ps, bodies, b);
      count = 0;
    };
    const auto [first, last] = balanced_range(near_work, n, omp_get_thread_num(), omp_get_num_threads());
    // the gather's sums start here: gravity, then row i's pairs as their batches are stored (a near pair
    // that does not touch holds an exact zero, which changes no sum: the gather's bits)
    for (Index i = first; i < last; ++i) {
      row_force[i] = mass[i] * g;
      row_torque[i] = Vec3::Zero();
    }
    // one loop over the near pairs of rows first .. last - 1, each entry with its row (a loop per row
    // ended after 2.3 near pairs on average, and its exit branch mispredicted)
    const Index m_end = near_start[last];
    for (Index m = near_start[first]; m < m_end; ++m) {
      const NeighbourData::NearPair e = near_pair[m];
      const Index i = near_row[m], p = e.slot, j = e.j;
      const Vec3 d = x[i] - pair_partner(c, x, j, e.image);
      const double rj = radius[j];
      const double rs = radius[i] + rj;
      const double dist2 = d.squaredNorm();
      const bool touching = !(dist2 >= rs * rs);
      const int k = count;
      set_lane(b.dx, b.dy, b.dz, k, d);
      b.dist2[k] = dist2;
      b.rj[k] = rj;
      bodies.pair[k] = e;
      bodies.i[k] = i;
      count = k + static_cast<int>(touching);
      if (!touching & (active[p] != 0)) open_pair(ps, p);  // the contact has just opened
      if (count == PairBatch::B) flush();
    }
    if (count > 0) flush();
  }
}

// What the walls stage keeps of a batch's lanes besides the law's inputs.
struct WallLanes {
  Index slot[WallBatch::B], wall[WallBatch::B];
  double r[WallBatch::B];
  Vec3 x[WallBatch::B], point[WallBatch::B];  // the ball's centre (or its image's) and the contact point
};

// The candidate slots of each block of particles grouped by wall (NeighbourData::wall_group_*), a
// counting sort of the slots by (block, wall) that keeps each group's slots ascending.
void build_wall_groups(StepContext& c, Index nblk, std::size_t nw) {
  NeighbourData& nb = c.nb;
  const Index n = c.n;
  const std::size_t nq = nb.wall_id.size();
  list_owners(nb.wall_start, n, nb.wall_ball);  // each candidate slot's ball (also the gather's)
  const auto group = [&](std::size_t q) {
    return static_cast<std::size_t>(nb.wall_ball[q] / kWallBlock) * nw +
           static_cast<std::size_t>(nb.wall_id[q]);
  };
  nb.wall_group_start.assign(static_cast<std::size_t>(nblk) * nw + 1, 0);
  for (std::size_t q = 0; q < nq; ++q) ++nb.wall_group_start[group(q) + 1];
  for (std::size_t g = 0; g + 1 < nb.wall_group_start.size(); ++g)
    nb.wall_group_start[g + 1] += nb.wall_group_start[g];
  std::vector<Index> next(nb.wall_group_start.begin(), nb.wall_group_start.end() - 1);
  nb.wall_group_slot.resize(nq);
  for (std::size_t q = 0; q < nq; ++q) nb.wall_group_slot[next[group(q)]++] = static_cast<Index>(q);
  nb.wall_groups_valid = true;
  nb.wall_work_valid = false;
}

// The walls blocks' work, cumulated, for the threads' split: per block its candidates, three times its
// touching ones (in the last step: with the law, the loads and the stores, a touching candidate costs
// about four that miss), and 16 for the block itself (the reset and lookups of its walls' groups; a guess
// that only matters for blocks with few candidates). A block's candidate slots are contiguous (those of
// its balls). Counted by candidates alone, the thread with the bottom plate's blocks took 63 % of the
// stage's time in a deposited bed and 55 % in the sheared specimen (probe, 2 threads); with the touching
// ones weighed in, 50-51 % in both.
void update_wall_block_work(StepContext& c, Index nblk) {
  NeighbourData& nb = c.nb;
  const Index n = c.n;
  nb.wall_block_work.resize(static_cast<std::size_t>(nblk) + 1);
  nb.wall_block_work[0] = 0;
  for (Index blk = 0; blk < nblk; ++blk) {
    const Index q0 = nb.wall_start[static_cast<std::size_t>(blk) * kWallBlock];
    const Index q1 = nb.wall_start[static_cast<std::size_t>(std::min(n, (blk + 1) * kWallBlock))];
    Index touching = 0;
    for (Index q = q0; q < q1; ++q) touching += nb.wall_active[static_cast<std::size_t>(q)];
    nb.wall_block_work[blk + 1] = nb.wall_block_work[blk] + (q1 - q0) + 3 * touching + 16;
  }
  nb.wall_work_valid = true;
}

// Ball-wall contact law and the loads on the walls, parallel over fixed blocks of particles: each particle
// writes its own candidate slots, each block its own partial force, torque and contact count per wall;
// then the blocks are summed in order, so the wall loads do not depend on the thread count.
//
// A block's candidates are taken wall by wall (each wall's in slot order), so that the shape is known in
// the loop (no dispatch per candidate). Each wall's partial load of a block then sums its contacts in the
// order of their slots, as a pass in slot order over the whole block does: the same bits.
void stage_walls(StepContext& c) {
  Particles& P = c.P;
  NeighbourData& nb = c.nb;
  const Index n = c.n;
  const double dt = c.dt;
  const ContactModel& model = c.model;
  const LinearParams& bw = model.ball_wall;
  std::vector<Wall>& walls = c.w.walls;
  const std::size_t nw = walls.size();
  if (nw == 0) return;  // no candidates, nothing to sum (and &part[0] of an empty vector would be undefined)
  const Index nblk = (n + kWallBlock - 1) / kWallBlock;
  auto& part = nb.wall_block_load;
  if (part.size() != static_cast<std::size_t>(nblk) * nw)
    part.assign(static_cast<std::size_t>(nblk) * nw, {});
  if (!nb.wall_groups_valid) build_wall_groups(c, nblk, nw);
  if (!nb.wall_work_valid) update_wall_block_work(c, nblk);
  // each wall's pose, once per step for its thousands of candidates
  auto& pose = nb.wall_pose;
  pose.resize(nw);
  for (std::size_t k = 0; k < nw; ++k) pose[k] = wall_pose(walls[k]);
    // each thread one contiguous range of blocks, of about equal work (update_wall_block_work; most
    // candidates are near the platens):
    // the balls the thread integrated in the last gather, and the candidate slots it wrote in the last
    // walls stage, stay in its cache. Taken dynamically, a block changed threads at random from step to
    // step, and on this VM (at times: its two vCPUs seem not to share a cache then) the walls stage ran
    // 1.23x faster on 2 threads than on 1. A block's partial loads are its own whichever thread sums them.
#pragma omp parallel if (n >= kParallelMin) num_threads(c.w.threads.team())
  {
    // the touching candidates go through the law in batches (contact_batch.hpp, contact_force()'s bits);
    // a batch is flushed before its block ends, and each wall's lanes are in slot order
    WallBatch b;
    WallLanes lanes;
    const Index* const group_start = nb.wall_group_start.data();
    const Index* const group_slot = nb.wall_group_slot.data();
    const Index* const wall_ball = nb.wall_ball.data();
    const std::int8_t* const wall_image = nb.wall_image.data();
    std::uint8_t* const wall_active = nb.wall_active.data();
    ContactHistory* const wall_hist = nb.wall_hist.data();
    Vec3* const wall_force = nb.wall_force.data();
    Vec3* const wall_point = nb.wall_point.data();
    Vec3* const wall_torque = nb.wall_torque.data();
    const Vec3* const x = P.x.data();
    const Vec3* const v = P.v.data();
    const Vec3* const w = P.w.data();
    const double* const radius = P.radius.data();
    const double* const mass = P.mass.data();
    const auto [blk_first, blk_last] =
        balanced_range(nb.wall_block_work.data(), nblk, omp_get_thread_num(), omp_get_num_threads());
    for (Index blk = blk_first; blk < blk_last; ++blk) {
      NeighbourData::WallLoad* L = &part[static_cast<std::size_t>(blk) * nw];
      for (std::size_t k = 0; k < nw; ++k) L[k] = NeighbourData::WallLoad{};
      const auto flush = [&] {
        wall_contact_batch(bw, model, dt, b);
        for (int k = 0; k < b.count; ++k) {
          const Index q = lanes.slot[k], id = lanes.wall[k];
          const Vec3 nk(b.nx[k], b.ny[k], b.nz[k]), force(b.fx[k], b.fy[k], b.fz[k]);
          const Vec3 shear(b.shx[k], b.shy[k], b.shz[k]), moment(b.mx[k], b.my[k], b.mz[k]);
          wall_hist[q] =
              ContactHistory{Vec3(b.fsx[k], b.fsy[k], b.fsz[k]), Vec3(b.mrx[k], b.mry[k], b.mrz[k])};
          const Vec3 torque = -lanes.r[k] * nk.cross(shear) + moment;
          wall_active[q] = 1;
          wall_force[q] = force;
          wall_point[q] = lanes.point[k];
          wall_torque[q] = torque;
          // the wall's load: the reaction of the ball's force (applied at x_i - R n, the ball's lever arm)
          // and of its rolling moment; `torque` is the ball's torque about its centre, so this is exactly
          // minus the ball's angular-momentum change about the axis point
          NeighbourData::WallLoad& l = L[id];
          l.force -= force;
          l.torque -= (lanes.x[k] - pose[id].axis_point).cross(force) + torque;
          ++l.contacts;
        }
        b.count = 0;
      };
      for (std::size_t id = 0; id < nw; ++id) {
        const Index g_begin = group_start[static_cast<std::size_t>(blk) * nw + id];
        const Index g_end = group_start[static_cast<std::size_t>(blk) * nw + id + 1];
        if (g_begin == g_end) continue;
        const Wall& wall = walls[id];
        const WallPose& wp = pose[id];
        const Vec3 wall_spin = wall.motion.omega * wall.motion.axis;
        std::visit(
            [&](const auto& shape) {
              for (Index m = g_begin; m < g_end; ++m) {
                const Index q = group_slot[m];
                const Index i = wall_ball[q];
                const double ri = radius[i];
                const int s = wall_image[q];
                // the ball, or its periodic image that touches the wall: results in the image's frame
                const Vec3 xi = s == 0 ? x[i] : c.w.periodic.rotate_point(rot(c.R, s), x[i]);
                const auto wc = shape_contact(shape, wall, wp, xi, ri);
                if (!wc || !(wc->delta > 0.0)) {
                  if (wall_active[q]) {
                    wall_active[q] = 0;
                    wall_hist[q] = ContactHistory{};
                    wall_force[q].setZero();
                    wall_torque[q].setZero();
                  }
                  continue;
                }
                const Vec3 vi = s == 0 ? v[i] : Vec3(rot(c.R, s) * v[i]);
                const Vec3 wi = s == 0 ? w[i] : Vec3(rot(c.R, s) * w[i]);
                const int k = b.count;
                const Vec3 v_rel = (vi - ri * wi.cross(wc->n)) - wall_velocity_at(wall, wp, wc->point);
                const Vec3 w_rel = wi - wall_spin;
                const ContactHistory& h = wall_hist[q];
                b.nx[k] = wc->n.x();
                b.ny[k] = wc->n.y();
                b.nz[k] = wc->n.z();
                b.delta[k] = wc->delta;
                b.vrx[k] = v_rel.x();
                b.vry[k] = v_rel.y();
                b.vrz[k] = v_rel.z();
                b.wrx[k] = w_rel.x();
                b.wry[k] = w_rel.y();
                b.wrz[k] = w_rel.z();
                b.r_eff[k] = ri;
                b.m_eff[k] = mass[i];
                b.fsx[k] = h.fs.x();
                b.fsy[k] = h.fs.y();
                b.fsz[k] = h.fs.z();
                b.mrx[k] = h.mr.x();
                b.mry[k] = h.mr.y();
                b.mrz[k] = h.mr.z();
                lanes.slot[k] = q;
                lanes.wall[k] = static_cast<Index>(id);
                lanes.r[k] = ri;
                lanes.x[k] = xi;
                lanes.point[k] = wc->point;
                b.count = k + 1;
                if (b.count == WallBatch::B) flush();
              }
            },
            wall.shape);
      }
      if (b.count > 0) flush();
    }
  }
  for (std::size_t k = 0; k < nw; ++k) {
    Wall& wall = walls[k];
    wall.force.setZero();
    wall.torque.setZero();
    wall.contacts = 0;
    for (Index blk = 0; blk < nblk; ++blk) {
      const NeighbourData::WallLoad& l = part[static_cast<std::size_t>(blk) * nw + k];
      wall.force += l.force;
      wall.torque += l.torque;
      wall.contacts += l.contacts;
    }
  }
}

// Per particle (parallel): the sum of its own pair and wall slots in a fixed order, gravity, local
// damping, and the leapfrog update. Returns true if a particle's state is no longer finite.
bool stage_gather_integrate(StepContext& c) {
  const Index n = c.n;
  const double dt = c.dt;
  const double alpha = c.model.local_damping;
  const bool move = !c.w.fixed_particles;
  // raw views, private to each thread (firstprivate): through the vectors every store to a particle made
  // the compiler reload their data pointers
  const Vec3* row_force = c.nb.row_force.data();
  const Vec3* row_torque = c.nb.row_torque.data();
  const Index* near_col_start = c.nb.near_col_start.data();
  const Index* near_col_particle = c.nb.near_col_particle.data();
  const Index* near_col = c.nb.near_col.data();
  const NeighbourData::ColumnLoad* col_load = c.nb.col_load.data();
  const Index* wall_start = c.nb.wall_start.data();
  const std::int8_t* wall_image = c.nb.wall_image.data();
  // (each candidate's ball: built with the wall groups by the walls stage, which runs first in every step;
  // without walls there are no candidates, and the loop below reads none)
  const Index* wall_ball = c.nb.wall_ball.data();
  const Vec3* wall_force = c.nb.wall_force.data();
  const Vec3* wall_torque = c.nb.wall_torque.data();
  const double* inv_mass = c.P.inv_mass.data();
  const double* inv_inertia = c.P.inv_inertia.data();
  Vec3* x = c.P.x.data();
  Vec3* v = c.P.v.data();
  Vec3* w = c.P.w.data();
  Vec3* f = c.P.f.data();
  Vec3* t = c.P.t.data();
  const ImageRotations& R = c.R;
  bool bad = false;
  const Index* gather_work = c.nb.gather_work.data();
  // split by gather_work, not by count: after the sort by cell the low slots are the bottom of the
  // specimen, and in a deposit only they carry contacts (perf: one thread waited 12 % of the time)
#pragma omp parallel reduction(||                                                                          \
                               : bad) if (n >= kParallelMin) num_threads(c.w.threads.team())               \
    firstprivate(row_force, row_torque, near_col_start, near_col_particle, near_col, col_load, wall_start, \
                 wall_image, wall_ball, wall_force, wall_torque, inv_mass, inv_inertia, x, v, w, f, t)
  {
    const auto [first, last] = balanced_range(gather_work, n, omp_get_thread_num(), omp_get_num_threads());
    // in chunks that stay in the L1 cache: each particle's net force and torque, then the chunk's update
    // (leapfrog.hpp, vectorised across particles)
    constexpr Index kChunk = 256;
    for (Index c0 = first; c0 < last; c0 += kChunk) {
      const Index c1 = std::min(last, c0 + kChunk);
      // gravity and the row's touching pairs, summed by the contact stage (store_batch) in slot order:
      // the other near pairs carry no load, and adding an exact zero changes no sum (but the sign of a
      // zero, which a gravity without a -0 component never makes). Then, in i's frame, the column loads
      // in column order and the wall contacts in candidate order: each in one loop over the chunk's
      // entries, with each entry's particle (a loop per particle ended after 2.3 column loads and 0.4
      // wall candidates on average, and its exit branch mispredicted)
      for (Index i = c0; i < c1; ++i) {
        f[i] = row_force[i];
        t[i] = row_torque[i];
      }
      for (Index k = near_col_start[c0]; k < near_col_start[c1]; ++k) {
        const Index i = near_col_particle[k];
        const NeighbourData::ColumnLoad& l = col_load[near_col[k]];
        f[i] -= l.force_i;
        t[i] += l.torque;
      }
      for (Index q = wall_start[c0]; q < wall_start[c1]; ++q) {
        const Index i = wall_ball[q];
        if (const int s = wall_image[q]; s != 0) {
          f[i] += rot(R, -s) * wall_force[q];
          t[i] += rot(R, -s) * wall_torque[q];
        } else {
          f[i] += wall_force[q];
          t[i] += wall_torque[q];
        }
      }
      if (move) {
        bad |= leapfrog_update(c0, c1, dt, alpha, f, t, inv_mass, inv_inertia, x, v, w);
      } else {
        for (Index i = c0; i < c1; ++i) {
          const Vec3 z = (x[i] - x[i]) + (v[i] - v[i]) + (w[i] - w[i]);
          bad |= !(z.x() + z.y() + z.z() == 0.0);
        }
      }
    }
  }
  return bad;
}

void stage_move_walls(StepContext& c) {
  for (Wall& wall : c.w.walls) advance_wall(wall, c.dt);
}

}  // namespace

StepStatus step(World& w) {
  if (!(w.dt > 0.0)) throw DemError("step: dt must be > 0 (call set_auto_timestep or set dt)");
  // (a rebuild may re-sort the particles, never add or remove one: n holds for the whole step)
  StepContext c{w, w.particles, w.nb, w.model, w.particles.size(), w.dt, image_rotations(w.periodic)};
  // the thread count of this step's parallel stages (thread_governor.hpp); timed over the whole step
  if (c.n >= kParallelMin) w.threads.threads();
  const double t_step = omp_get_wtime();
  {
    Timer t(w.profile, Stage::neighbours);
    stage_neighbours(c);
  }
  {
    Timer t(w.profile, Stage::contact_forces);
    stage_contact_forces(c);
  }
  {
    Timer t(w.profile, Stage::walls);
    stage_walls(c);
  }
  bool bad = false;
  {
    Timer t(w.profile, Stage::gather_integrate);
    bad = stage_gather_integrate(c);
  }
  {
    Timer t(w.profile, Stage::move_walls);
    stage_move_walls(c);
  }
  if (c.n >= kParallelMin) w.threads.record(omp_get_wtime() - t_step);
  w.time += w.dt;
  ++w.step_count;
  return bad ? StepStatus::non_finite : StepStatus::ok;
}

StepStatus run_steps(World& w, std::int64_t n) {
  for (std::int64_t k = 0; k < n; ++k)
    if (step(w) != StepStatus::ok) return StepStatus::non_finite;
  return StepStatus::ok;
}

Vec3 image_position(const World& w, Index j, int s) {
  if (s == 0) return w.particles.x[j];
  return w.periodic.rotate_point(w.periodic.rotation(s), w.particles.x[j]);
}

std::int64_t active_pair_contacts(const World& w) {
  std::int64_t c = 0;
  for (auto a : w.nb.pair_active) c += a;
  return c;
}
std::int64_t active_wall_contacts(const World& w) {
  std::int64_t c = 0;
  for (auto a : w.nb.wall_active) c += a;
  return c;
}

namespace {
struct Fnv {
  std::uint64_t h = kFnvOffset;
  void bytes(const void* p, std::size_t len) { h = fnv1a(p, len, h); }
  template <class T>
  void vec(const std::vector<T>& v) {
    if (!v.empty()) bytes(v.data(), v.size() * sizeof(T));
  }
};
}  // namespace

std::uint64_t state_hash(const World& w) {
  Fnv f;
  const Particles& P = w.particles;
  f.vec(P.x);
  f.vec(P.v);
  f.vec(P.w);
  f.vec(P.f);
  f.vec(P.t);
  f.vec(P.id);
  for (std::size_t p = 0; p < w.nb.pair_hist.size(); ++p) {
    f.bytes(w.nb.pair_hist[p].fs.data(), 3 * sizeof(double));
    f.bytes(w.nb.pair_hist[p].mr.data(), 3 * sizeof(double));
  }
  for (std::size_t q = 0; q < w.nb.wall_hist.size(); ++q) {
    f.bytes(w.nb.wall_hist[q].fs.data(), 3 * sizeof(double));
    f.bytes(w.nb.wall_hist[q].mr.data(), 3 * sizeof(double));
  }
  for (const Wall& wall : w.walls) {
    f.bytes(wall.offset.data(), 3 * sizeof(double));
    f.bytes(&wall.angle, sizeof(double));
    f.bytes(wall.force.data(), 3 * sizeof(double));
    f.bytes(wall.torque.data(), 3 * sizeof(double));
  }
  f.bytes(&w.time, sizeof(double));
  f.bytes(&w.step_count, sizeof(w.step_count));
  return f.h;
}

}  // namespace dem
