#include "dem/tools/bench.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <vector>

#include "dem/diagnostics.hpp"
#include "dem/world.hpp"

namespace dem::tools {

std::string run_bench(const BenchOptions& opt) {
  const double r = 1.5e-3, rho = 2600.0, d = 2.0 * r;
  World w;
  // Table 1 of the paper (ball-ball / ball-wall); rolling resistance active (rrlinear).
  w.model.ball_ball = {6.3e4, 6.0e4, 0.6, 0.35, 0.7, 0.7};
  w.model.ball_wall = {6.42e5, 4.23e5, 0.0, 0.0, 0.0, 0.0};
  w.model.rolling = RollingModel::rrlinear;
  if (opt.skin_factor > 0.0) w.neighbour.skin = opt.skin_factor * r;

  // Cubic lattice with spacing 0.995 d (every lattice contact pre-loaded by 15 um of overlap, about the
  // overlap of the ring-shear specimen at 200-500 kPa), 5 % of the sites left empty at random and every
  // ball jittered, so the packing relaxes into a dense, disordered, loaded state against the walls.
  const auto side =
      static_cast<std::int64_t>(std::ceil(std::cbrt(static_cast<double>(opt.particles) * 1.05)));
  std::vector<std::int64_t> sites(static_cast<std::size_t>(side * side * side));
  for (std::size_t k = 0; k < sites.size(); ++k) sites[k] = static_cast<std::int64_t>(k);
  std::mt19937_64 rng(opt.seed);
  std::shuffle(sites.begin(), sites.end(), rng);
  sites.resize(static_cast<std::size_t>(opt.particles));
  std::sort(sites.begin(), sites.end());
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double a = 0.995 * d;
  for (std::int64_t s : sites) {
    const double i = double(s % side), j = double((s / side) % side), k = double(s / (side * side));
    const Vec3 x = Vec3(i + 0.5, j + 0.5, k + 0.5) * a + 0.002 * d * Vec3(u(rng), u(rng), u(rng));
    w.particles.add_sphere(x, r, rho, 0.05 * Vec3(u(rng), u(rng), u(rng)));
  }
  const double len = double(side) * a;
  const double v_wall = 0.02;  // [m/s] inward speed of each wall
  for (int ax = 0; ax < 3; ++ax)
    for (int s = 0; s < 2; ++s) {
      Vec3 nrm = Vec3::Zero();
      nrm[ax] = s == 0 ? 1.0 : -1.0;
      Wall wall;
      wall.name = "box" + std::to_string(2 * ax + s);
      wall.shape = PlaneWall{
          s == 0 ? Vec3(Vec3::Constant(0.5 * a - r)) : Vec3(Vec3::Constant(len - 0.5 * a + r)), nrm};
      wall.motion.velocity = v_wall * nrm;
      w.add_wall(wall);
    }
  w.set_auto_timestep();
  run_steps(w, opt.settle_steps);
  // keep confining, but slower, while timing
  for (Wall& wall : w.walls) wall.motion.velocity *= 0.25;
  struct Timed {
    double seconds = 1e300;
    Profile profile;
    StepStatus status = StepStatus::ok;
  };
  auto time_once = [&](int threads) {
    if (threads > 0) omp_set_num_threads(threads);
    w.profile.clear();
    const double t0 = omp_get_wtime();
    Timed t;
    t.status = run_steps(w, opt.steps);
    t.seconds = omp_get_wtime() - t0;
    t.profile = w.profile;
    for (Wall& wall : w.walls) wall.motion.velocity = -wall.motion.velocity;  // compress, release, ...
    return t;
  };
  const int threads = omp_get_max_threads();
  Timed best, best1;
  StepStatus st = StepStatus::ok;
  for (int k = 0; k < std::max(1, opt.repeats); ++k) {
    if (opt.compare_with > 0) {
      const Timed one = time_once(1);
      if (one.seconds < best1.seconds) best1 = one;
      if (one.status != StepStatus::ok) st = one.status;
    }
    const Timed many = time_once(opt.compare_with > 0 ? opt.compare_with : threads);
    if (many.seconds < best.seconds) best = many;
    if (many.status != StepStatus::ok) st = many.status;
  }
  const double ps = double(opt.particles) * double(opt.steps);
  auto us = [&](Stage s) { return best.profile.seconds[static_cast<int>(s)] / ps * 1e6; };
  const double cn = 2.0 * double(active_pair_contacts(w)) / double(opt.particles);
  std::ostringstream o;
  o.precision(4);
  o << "us_per_particle_step=" << best.seconds / ps * 1e6 << " threads=" << omp_get_max_threads()
    << " particles=" << opt.particles << " steps=" << opt.steps << " repeats=" << std::max(1, opt.repeats)
    << " dt_s=" << w.dt << " cn=" << cn
    << " pairs_per_particle=" << double(w.nb.pair_j.size()) / double(opt.particles)
    << " rebuilds=" << best.profile.rebuilds << " skin_m=" << w.nb.skin
    << " neighbours=" << us(Stage::neighbours) << " contact_forces=" << us(Stage::contact_forces)
    << " walls=" << us(Stage::walls) << " gather_integrate=" << us(Stage::gather_integrate)
    << " move_walls=" << us(Stage::move_walls);
  if (opt.compare_with > 0)
    o << " us_1_thread=" << best1.seconds / ps * 1e6 << " speedup=" << best1.seconds / best.seconds;
  o << " status=" << (st == StepStatus::ok ? "ok" : "non_finite");
  return o.str();
}

}  // namespace dem::tools
