#include "dem/ringshear/specimen.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>
#include <unordered_map>

#include "dem/checkpoint.hpp"
#include "dem/diagnostics.hpp"
#include "dem/ringshear/cache_file.hpp"
#include "dem/ringshear/config_toml.hpp"
#include "dem/ringshear/measure.hpp"
#include "dem/servo.hpp"

namespace dem::ringshear {

namespace {

constexpr double kGravity = 9.81;

struct Blob {
  double top_z0;
  PrepReport report;
};
std::string to_blob(const Blob& b) {
  return std::string(reinterpret_cast<const char*>(&b), sizeof(Blob));
}
Blob from_blob(const std::string& s) {
  if (s.size() != sizeof(Blob)) throw DemError("specimen checkpoint: unexpected user data size");
  Blob b;
  std::memcpy(&b, s.data(), sizeof(Blob));
  return b;
}

std::string fmt(const char* f, double a, double b = 0, double c = 0, double d = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c, d);
  return buf;
}

// Random sequential addition in the annulus above the bottom flanges, with a hash grid.
double make_cloud(World& w, const RingShearConfig& cfg) {
  const auto& sp = cfg.specimen;
  const double r0 = 0.5 * sp.diameter;
  const double r_max = r0 * (1.0 + sp.radius_spread);
  const double z_lo = cfg.cell.flange_height + r_max * 1.01;
  const double v_mean = 4.0 / 3.0 * kPi * r0 * r0 * r0 * (1.0 + sp.radius_spread * sp.radius_spread);
  const std::int64_t count = cfg.simulated_particles();
  const double height = static_cast<double>(count) * v_mean /
                        (cfg.annulus_area() * cfg.ring_fraction() * sp.cloud_solid_fraction);
  const double z_hi = z_lo + height + 2.0 * r_max;
  std::mt19937_64 rng(static_cast<std::uint64_t>(cfg.seed));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double cell = 2.0 * r_max;
  const double ro = cfg.cell.outer_radius, ri = cfg.cell.inner_radius;
  auto key = [&](const Vec3& x) {
    const auto ix = static_cast<std::int64_t>(std::floor((x.x() + ro) / cell));
    const auto iy = static_cast<std::int64_t>(std::floor((x.y() + ro) / cell));
    const auto iz = static_cast<std::int64_t>(std::floor(x.z() / cell));
    return std::array<std::int64_t, 3>{ix, iy, iz};
  };
  auto hash = [](std::int64_t a, std::int64_t b, std::int64_t c) {
    return (a * 73856093) ^ (b * 19349663) ^ (c * 83492791);
  };
  std::unordered_map<std::int64_t, std::vector<Index>> grid;
  std::vector<Vec3> xs;
  std::vector<double> rs;
  std::int64_t tries = 0;
  const std::int64_t max_tries = 2000 * count + 100000;
  // a sector: angles within it, and no overlap with the periodic images of the balls across its faces
  const RotationalPeriodic& per = w.periodic;
  const Mat3 img_plus = per.enabled ? per.rotation(1) : Mat3::Identity();
  const Mat3 img_minus = per.enabled ? per.rotation(-1) : Mat3::Identity();
  while (static_cast<std::int64_t>(xs.size()) < count) {
    if (++tries > max_tries)
      throw DemError("cloud generation: cannot place " + std::to_string(count) +
                     " non-overlapping particles; lower specimen.cloud_solid_fraction");
    const double r = r0 * (1.0 + sp.radius_spread * (2.0 * u(rng) - 1.0));
    const double a2 = (ri + r) * (ri + r), b2 = (ro - r) * (ro - r);
    const double rho = std::sqrt(a2 + (b2 - a2) * u(rng));
    const double phi = per.enabled ? per.theta0 + per.angle * u(rng) : 2.0 * kPi * u(rng);
    const double z = z_lo + (z_hi - z_lo - 2.0 * r_max) * u(rng) + (r_max - r) * 0.0;
    const Vec3 x(rho * std::cos(phi), rho * std::sin(phi), z);
    auto free_at = [&](const Vec3& y) {
      const auto k = key(y);
      for (std::int64_t dz = -1; dz <= 1; ++dz)
        for (std::int64_t dy = -1; dy <= 1; ++dy)
          for (std::int64_t dx = -1; dx <= 1; ++dx) {
            auto it = grid.find(hash(k[0] + dx, k[1] + dy, k[2] + dz));
            if (it == grid.end()) continue;
            for (Index j : it->second)
              if ((xs[j] - y).squaredNorm() < (rs[j] + r) * (rs[j] + r)) return false;
          }
      return true;
    };
    if (!free_at(x)) continue;
    if (per.enabled && (!free_at(per.rotate_point(img_plus, x)) || !free_at(per.rotate_point(img_minus, x))))
      continue;
    const auto k = key(x);
    grid[hash(k[0], k[1], k[2])].push_back(static_cast<Index>(xs.size()));
    xs.push_back(x);
    rs.push_back(r);
  }
  for (std::size_t k = 0; k < xs.size(); ++k) w.particles.add_sphere(xs[k], rs[k], sp.density);
  return z_hi;
}

// Runs until done() (checked every `chunk` steps) or t_max of simulated time. Returns true if done.
template <class Done, class Each>
bool run_until(World& w, double t_max, std::int64_t chunk, Done&& done, Each&& each, std::int64_t& steps,
               const Hooks& hooks, int max_contacts, const std::string& phase) {
  const double t_end = w.time + t_max;
  double last = omp_get_wtime();
  const double wall0 = last;
  std::int64_t s0 = steps;
  bool warned = false;
  while (w.time < t_end) {
    for (std::int64_t k = 0; k < chunk; ++k) {
      if (step(w) != StepStatus::ok)
        throw DemError(phase + ": non-finite state at t = " + std::to_string(w.time));
      each();
      ++steps;
    }
    if (done()) return true;
    const double now = omp_get_wtime();
    if (hooks.progress && now - last > 2.0) {
      last = now;
      // the fastest ball: a specimen that is being agitated (not settling) shows here first
      double vmax2 = 0;
      Index fastest = 0;
      for (Index i = 0; i < w.particles.size(); ++i)
        if (w.particles.v[i].squaredNorm() > vmax2) {
          vmax2 = w.particles.v[i].squaredNorm();
          fastest = i;
        }
      const Vec3 xf = w.particles.size() > 0 ? w.particles.x[fastest] : Vec3::Zero();
      // the most ball-ball contacts on one ball: the dashpots' stability limit assumes at most
      // numerics.max_contacts_per_ball of them (stable_timestep)
      std::vector<int> nc(w.particles.size(), 0);
      for_each_active_pair(w, [&](Index i, Index j, Index) {
        ++nc[i];
        ++nc[j];
      });
      const int nc_max = nc.empty() ? 0 : *std::max_element(nc.begin(), nc.end());
      if (nc_max > max_contacts && !warned) {
        warned = true;
        hooks.info(phase +
                   fmt(": a ball has %.0f ball-ball contacts, more than the %.0f the automatic timestep "
                       "allows for; if the packing blows up, raise numerics.max_contacts_per_ball",
                       double(nc_max), double(max_contacts)));
      }
      hooks.progress(phase +
                     fmt(": t = %.4f s, unbalanced ratio %.2e, fastest ball %.3g m/s", w.time,
                         unbalanced_force_ratio(w), std::sqrt(vmax2)) +
                     fmt(" at r %.2f z %.2f mm (%.0f contacts; most on a ball %.0f)",
                         1e3 * std::hypot(xf.x(), xf.y()), 1e3 * xf.z(),
                         nc.empty() ? 0.0 : double(nc[fastest]), double(nc_max)) +
                     fmt(", %.0f steps/s", double(steps - s0) / (now - wall0)));
    }
  }
  return false;
}

}  // namespace

void configure_world(World& w, const RingShearConfig& cfg, bool rolling_resistance) {
  w.model = cfg.contact_model(rolling_resistance);
  w.model.local_damping = cfg.preparation.local_damping;
  validate(w.model);
  const double r0 = 0.5 * cfg.specimen.diameter;
  const double r_min = r0 * (1.0 - cfg.specimen.radius_spread);
  const double m_min = cfg.specimen.density * 4.0 / 3.0 * kPi * r_min * r_min * r_min;
  w.dt = cfg.numerics.dt > 0.0 ? cfg.numerics.dt
                               : stable_timestep(m_min, w.model, cfg.numerics.timestep_safety,
                                                 cfg.numerics.max_contacts_per_ball);
  w.neighbour.skin = cfg.numerics.skin_factor * r_min;
  configure_periodic(w, cfg.cell);
}

Cell cell_for(World& w, const RingShearConfig& cfg, double top_z0) {
  // wall indices follow build order; rebuild the description on a scratch world
  World scratch;
  Cell c = build_cell(scratch, cfg.cell, top_z0, 1.0);
  if (scratch.walls.size() != w.walls.size())
    throw DemError("checkpoint does not match the cell configuration");
  return c;
}

void ensure_deposit(const RingShearConfig& case_config, const std::string& cache_dir, const Hooks& hooks) {
  const RingShearConfig cfg = deposit_view(case_config);
  namespace fs = std::filesystem;
  fs::create_directories(cache_dir);
  const std::string dep_path = cache_dir + "/" + deposit_key(cfg) + ".deposit.ckpt";
  if (fs::exists(dep_path)) {
    hooks.info("deposited bed reused from " + dep_path);
    return;
  }
  World w;
  PrepReport rep;
  std::int64_t steps = 0;
  configure_world(w, cfg, cfg.preparation.deposit_ball_ball_mu_r.has_value());  // the paper: no rolling
  const double z_hi = make_cloud(w, cfg);
  const double top_z0 = z_hi + cfg.cell.flange_height + cfg.specimen.diameter;
  build_cell(w, cfg.cell, top_z0, top_z0 + cfg.specimen.diameter);
  hooks.info(fmt("cloud: %.0f particles up to z = %.1f mm; dt = %.3e s", double(w.particles.size()),
                 z_hi * 1e3, w.dt));
  w.gravity = Vec3(0, 0, -kGravity);
  w.model.local_damping = cfg.preparation.deposit_local_damping;
  const double t_fall = std::sqrt(2.0 * z_hi / kGravity);
  const double d0 = omp_get_wtime();
  rep.deposit_converged = run_until(
      w, cfg.preparation.deposit_max_time, 200,
      [&] { return w.time > t_fall && unbalanced_force_ratio(w) < cfg.preparation.deposit_ratio; }, [] {},
      steps, hooks, cfg.numerics.max_contacts_per_ball, "deposit");
  rep.deposit_time_s = w.time;
  rep.deposit_wall_s = omp_get_wtime() - d0;
  rep.wall_s = rep.deposit_wall_s;
  rep.steps = steps;
  hooks.info(
      fmt("deposit: %.4f s simulated, unbalanced ratio %.2e", rep.deposit_time_s, unbalanced_force_ratio(w)) +
      (rep.deposit_converged ? "" : " (deposit_max_time_s reached before deposit_ratio)"));
  save_checkpoint(dep_path, w, to_blob({top_z0, rep}));
}

PreparedSpecimen prepare_specimen(const RingShearConfig& case_config, const std::string& cache_dir,
                                  const Hooks& hooks) {
  const RingShearConfig cfg = preparation_view(case_config);
  namespace fs = std::filesystem;
  fs::create_directories(cache_dir);
  const std::string spec_path = cache_dir + "/" + specimen_key(cfg) + ".specimen.ckpt";
  const std::string dep_path = cache_dir + "/" + deposit_key(cfg) + ".deposit.ckpt";
  {
    Blob b{};
    Cell c;
    if (auto cached = load_or_set_aside(spec_path, "cached specimen", nullptr, hooks,
                                        [&](World& w, const std::string& user) {
                                          b = from_blob(user);
                                          c = cell_for(w, cfg, b.top_z0);
                                        })) {
      PreparedSpecimen p{std::move(*cached), c, b.report};
      p.report.from_cache = 2;
      hooks.info("specimen reused from " + spec_path);
      return p;
    }
  }

  PreparedSpecimen p;
  World& w = p.world;
  PrepReport& rep = p.report;
  std::int64_t steps = 0;
  bool had_deposit = fs::exists(dep_path);
  ensure_deposit(cfg, cache_dir, hooks);
  {
    Blob b{};
    auto check = [&](World& dw, const std::string& user) {
      b = from_blob(user);
      p.cell = cell_for(dw, cfg, b.top_z0);
    };
    auto dep = load_or_set_aside(dep_path, "cached deposited bed", nullptr, hooks, check);
    if (!dep) {  // damaged: moved aside, made again
      had_deposit = false;
      ensure_deposit(cfg, cache_dir, hooks);
      dep = load_or_set_aside(dep_path, "deposited bed", nullptr, hooks, check);
      if (!dep) throw DemError("the deposited bed " + dep_path + " was written but does not load");
    }
    w = std::move(*dep);
    rep = b.report;  // deposit time, wall time and steps: part of what this specimen cost
    rep.from_cache = had_deposit ? 1 : 0;
  }
  const double wall1 = omp_get_wtime();
  const double top_z0 = p.cell.top_z0;
  Cell& cell = p.cell;

  // lower the top platen from just above the highest ball
  w.model.local_damping = cfg.preparation.local_damping;
  double z_top = 0.0;
  for (Index i = 0; i < w.particles.size(); ++i)
    z_top = std::max(z_top, w.particles.x[i].z() + w.particles.radius[i]);
  const double start = z_top + cfg.cell.flange_height + 0.5 * cfg.specimen.diameter;
  for (Index k : cell.top_group()) w.walls[k].offset.z() = start - top_z0;
  invalidate_neighbours(w);
  cell.set_top_velocity(w, -cfg.preparation.platen_speed);
  double t0 = w.time;
  const double min_gap = 2.0 * cfg.cell.flange_height + cfg.specimen.diameter;
  run_until(
      w, 10.0, 10,
      [&] {
        if (cell.top_z(w) < min_gap) throw DemError("top platen reached the bottom flanges without load");
        // the plate itself, not just its flanges, must reach the surface: the flanges are pushed into
        // the bed on the way down (velocity control), as in the paper
        return w.walls[cell.top].force.z() / cell.area >= cfg.preparation.platen_contact_stress;
      },
      [] {}, steps, hooks, cfg.numerics.max_contacts_per_ball, "lower top platen");
  cell.set_top_velocity(w, 0.0);
  rep.lower_time_s = w.time - t0;
  hooks.info(fmt("top platen on the surface at h = %.2f mm (sigma %.1f kPa)", cell.top_z(w) * 1e3,
                 cell.sigma_top(w) * 1e-3));

  // switch to the rolling-resistance model, gravity off, equilibrate
  w.model = cfg.contact_model(true);
  w.model.local_damping = cfg.preparation.local_damping;
  w.gravity = Vec3::Zero();
  t0 = w.time;
  rep.equilibrium_converged = run_until(
      w, cfg.preparation.equilibrium_max_time, 200,
      [&] { return unbalanced_force_ratio(w) < cfg.preparation.equilibrium_ratio; }, [] {}, steps, hooks,
      cfg.numerics.max_contacts_per_ball, "equilibrate");
  rep.equilibrate_time_s = w.time - t0;
  rep.equilibrium_ratio_reached = unbalanced_force_ratio(w);
  hooks.info(
      fmt("equilibrated: ratio %.2e after %.4f s", rep.equilibrium_ratio_reached, rep.equilibrate_time_s) +
      (rep.equilibrium_converged ? "" : " (equilibrium_max_time_s reached first)"));

  // servo to the normal stress
  ServoConfig sc{cfg.servo.gain_factor, cfg.servo.max_speed, cell.area, w.model.ball_wall.kn};
  ServoState ss;
  const double target = cfg.loading.normal_stress;
  int good = 0;
  t0 = w.time;
  rep.servo_converged = run_until(
      w, cfg.preparation.servo_max_time, 100,
      [&] {
        const bool ok = std::abs(cell.sigma_top(w) - target) < cfg.preparation.servo_tolerance * target &&
                        unbalanced_force_ratio(w) < cfg.preparation.servo_ratio;
        good = ok ? good + 1 : 0;
        return good >= 5;
      },
      [&] {
        cell.set_top_velocity(w,
                              servo_velocity(sc, ss, cell.sigma_top(w), target, cell.top_contacts(w), w.dt));
      },
      steps, hooks, cfg.numerics.max_contacts_per_ball, "servo to sigma_n");
  rep.servo_time_s = w.time - t0;

  // equilibrate again at sigma_n, the servo still holding it: the paper's ratio of 1e-5 is out of reach
  // at the low stress of the first equilibration (gravity off at ~30 kPa the ratio falls slowly), but
  // under the normal stress it converges in a few thousand steps
  t0 = w.time;
  rep.final_equilibrium_converged = run_until(
      w, cfg.preparation.final_equilibrium_max_time, 100,
      [&] {
        return std::abs(cell.sigma_top(w) - target) < cfg.preparation.servo_tolerance * target &&
               unbalanced_force_ratio(w) < cfg.preparation.final_equilibrium_ratio;
      },
      [&] {
        cell.set_top_velocity(w,
                              servo_velocity(sc, ss, cell.sigma_top(w), target, cell.top_contacts(w), w.dt));
      },
      steps, hooks, cfg.numerics.max_contacts_per_ball, "equilibrate at sigma_n");
  cell.set_top_velocity(w, 0.0);
  rep.final_equilibrate_time_s = w.time - t0;
  hooks.info(fmt("equilibrated at sigma_n: ratio %.2e after %.4f s", unbalanced_force_ratio(w),
                 rep.final_equilibrate_time_s) +
             (rep.final_equilibrium_converged ? "" : " (final_equilibrium_max_time_s reached first)"));
  w.model.local_damping = cfg.loading.local_damping;

  const Particles& P = w.particles;
  double vs = 0.0;
  for (Index i = 0; i < P.size(); ++i) vs += 4.0 / 3.0 * kPi * std::pow(P.radius[i], 3);
  rep.height_mm = cell.top_z(w) * 1e3;
  rep.porosity_settled = global_porosity(w, cell);
  rep.porosity_nominal = 1.0 - vs / (cell.area * cfg.cell.height - cell.flange_volume(cfg.cell.height));
  rep.sigma_n_kPa = cell.sigma_top(w) * 1e-3;
  rep.unbalanced_ratio = unbalanced_force_ratio(w);
  rep.steps += steps;
  rep.wall_s += omp_get_wtime() - wall1;
  hooks.info(fmt("specimen ready: h = %.2f mm, porosity %.4f (over the nominal cell: %.4f), sigma_n %.1f kPa",
                 rep.height_mm, rep.porosity_settled, rep.porosity_nominal, rep.sigma_n_kPa) +
             (rep.servo_converged ? "" : " (servo_max_time_s reached before servo_tolerance)"));
  save_checkpoint(spec_path, w, to_blob({top_z0, rep}));
  return p;
}

}  // namespace dem::ringshear
