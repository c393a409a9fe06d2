#include "dem/scene/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <sstream>

#include "dem/common/files.hpp"
#include "dem/common/names.hpp"
#include "dem/common/toml_input.hpp"
#include "dem/common/work_limits.hpp"

namespace dem::scene {

using common::TableReader;

namespace {

LinearParams read_params(TableReader t, double r_ref, bool wall) {
  LinearParams p;
  const bool deform = t.has("emod_Pa");
  if (deform) {
    const double emod = t.required_number("emod_Pa");
    const double kratio = t.required_number("kratio");
    t.require(emod > 0.0, "emod_Pa", "must be > 0");
    t.require(kratio > 0.0, "kratio", "must be > 0");
    p = from_deformability(emod, kratio, r_ref, wall ? 0.0 : r_ref, p);
  } else {
    p.kn = t.required_number("kn_N_per_m");
    p.ks = t.number("ks_N_per_m", 0.0);
  }
  p.mu = t.number("mu", 0.0);
  p.mu_r = t.number("mu_r", 0.0);
  p.beta_n = t.number("beta_n", 0.0);
  p.beta_s = t.number("beta_s", 0.0);
  for (const char* k : {"mu", "mu_r", "beta_n", "beta_s"})
    t.require(!(t.number(k, 0.0) < 0.0), k, "must be >= 0");
  for (const char* k : {"beta_n", "beta_s"})
    t.require(t.number(k, 0.0) < 1.0, k,
              "damping ratio must be below 1 (critically damped contacts do not rebound), as for a case");
  t.require(p.kn > 0.0, deform ? "emod_Pa" : "kn_N_per_m", "must be > 0");
  t.require(p.ks >= 0.0, "ks_N_per_m", "must be >= 0");
  t.finish();
  return p;
}

Vec3 vec3(TableReader& t, const std::string& key, const Vec3& def) {
  const auto v = t.triple(key, {def.x(), def.y(), def.z()});
  return {v[0], v[1], v[2]};
}

Vec3 unit(TableReader& t, const std::string& key, const Vec3& def) {
  const Vec3 v = vec3(t, key, def);
  t.require(v.norm() > 0.0, key, "must be a non-zero vector");
  return v.normalized();
}

void read_wall(TableReader t, World& w) {
  Wall wall;
  wall.name = t.string("name", "wall" + std::to_string(w.walls.size()));
  if (const std::string why = common::name_problem(wall.name); !why.empty())
    t.require(false, "name", "wall name (a column of walls.csv) " + why);
  const std::string type = t.string("type", "");
  if (type == "plane") {
    wall.shape = PlaneWall{vec3(t, "point_m", Vec3::Zero()), unit(t, "normal", Vec3::UnitZ())};
  } else if (type == "annulus") {
    AnnularPlate a{vec3(t, "center_m", Vec3::Zero()), unit(t, "normal", Vec3::UnitZ()),
                   t.number("r_in_m", 0.0), t.required_number("r_out_m")};
    t.require(a.r_in >= 0.0 && a.r_out > a.r_in, "r_out_m", "need 0 <= r_in_m < r_out_m");
    wall.shape = a;
  } else if (type == "cylinder") {
    CylinderWall c{vec3(t, "base_m", Vec3::Zero()), unit(t, "axis", Vec3::UnitZ()),
                   t.required_number("radius_m"),   t.number("z_min_m", -1e30),
                   t.number("z_max_m", 1e30),       t.boolean("inside", true)};
    t.require(c.radius > 0.0, "radius_m", "must be > 0");
    wall.shape = c;
  } else if (type == "box") {
    BoxWall b;
    b.center = vec3(t, "center_m", Vec3::Zero());
    b.half = vec3(t, "half_extents_m", Vec3::Constant(0.5));
    const Vec3 ax = unit(t, "axis_x", Vec3::UnitX());
    const Vec3 ay_raw = vec3(t, "axis_y", Vec3::UnitY());
    const Vec3 ay = (ay_raw - ay_raw.dot(ax) * ax);
    t.require(ay.norm() > 1e-12, "axis_y", "must not be parallel to axis_x");
    b.axes.col(0) = ax;
    b.axes.col(1) = ay.normalized();
    b.axes.col(2) = ax.cross(b.axes.col(1));
    t.require((b.half.array() > 0.0).all(), "half_extents_m", "must be > 0");
    wall.shape = b;
  } else {
    t.require(false, "type",
              "expected \"plane\", \"annulus\", \"cylinder\" or \"box\", got \"" + type + "\"");
  }
  wall.motion.velocity = vec3(t, "velocity_m_per_s", Vec3::Zero());
  wall.motion.omega = t.number("omega_rad_per_s", 0.0);
  wall.motion.axis_point = vec3(t, "axis_point_m", Vec3::Zero());
  wall.motion.axis = unit(t, "rotation_axis", Vec3::UnitZ());
  t.finish();
  w.add_wall(wall);
}

void read_particle(TableReader t, World& w) {
  const double r = t.required_number("radius_m");
  const double rho = t.number("density_kg_per_m3", 2600.0);
  t.require(r > 0.0, "radius_m", "must be > 0");
  t.require(rho > 0.0, "density_kg_per_m3", "must be > 0");
  w.particles.add_sphere(vec3(t, "position_m", Vec3::Zero()), r, rho,
                         vec3(t, "velocity_m_per_s", Vec3::Zero()),
                         vec3(t, "angular_velocity_rad_per_s", Vec3::Zero()));
  t.finish();
}

// Regular lattice of nx*ny*nz cubic cells with spacing a: "sc" (1 ball/cell), "bcc" (2), "fcc" (4).
void read_lattice(TableReader t, World& w) {
  const std::string kind = t.string("kind", "sc");
  const double a = t.required_number("cell_m");
  const auto n = t.integers("cells");
  const Vec3 origin = vec3(t, "origin_m", Vec3::Zero());
  const double r = t.required_number("radius_m");
  const double rho = t.number("density_kg_per_m3", 2600.0);
  t.require(a > 0.0, "cell_m", "must be > 0");
  t.require(n.size() == 3 && n[0] > 0 && n[1] > 0 && n[2] > 0, "cells", "expected [nx, ny, nz] > 0");
  {
    const double total = static_cast<double>(n[0]) * static_cast<double>(n[1]) * static_cast<double>(n[2]) *
                         (kind == "fcc"   ? 4.0
                          : kind == "bcc" ? 2.0
                                          : 1.0);
    const double limit = common::work_limits().scene_particles;
    t.require(total + static_cast<double>(w.particles.size()) <= limit, "cells",
              "the lattice has " + common::g3(total) + " particles" + common::limit_note(limit));
  }
  t.require(r > 0.0, "radius_m", "must be > 0");
  std::vector<Vec3> basis;
  if (kind == "sc") {
    basis = {Vec3::Zero()};
  } else if (kind == "bcc") {
    basis = {Vec3::Zero(), Vec3::Constant(0.5)};
  } else if (kind == "fcc") {
    basis = {Vec3::Zero(), Vec3(0.5, 0.5, 0), Vec3(0.5, 0, 0.5), Vec3(0, 0.5, 0.5)};
  } else {
    t.require(false, "kind", "expected \"sc\", \"bcc\" or \"fcc\"");
  }
  for (std::int64_t k = 0; k < n[2]; ++k)
    for (std::int64_t j = 0; j < n[1]; ++j)
      for (std::int64_t i = 0; i < n[0]; ++i)
        for (const Vec3& b : basis)
          w.particles.add_sphere(origin + a * (Vec3(double(i), double(j), double(k)) + b), r, rho);
  t.finish();
}

// Random non-overlapping cloud in a box (random sequential addition with a fixed seed), optional random
// velocities of amplitude speed_m_per_s.
void read_cloud(TableReader t, World& w) {
  const std::int64_t count = t.integer("count", 0);
  const Vec3 lo = vec3(t, "box_min_m", Vec3::Zero());
  const Vec3 hi = vec3(t, "box_max_m", Vec3::Constant(0.01));
  const double r = t.required_number("radius_m");
  const double spread = t.number("radius_spread", 0.0);
  const double rho = t.number("density_kg_per_m3", 2600.0);
  const double speed = t.number("speed_m_per_s", 0.0);
  const double spin = t.number("spin_rad_per_s", 0.0);
  const auto seed = static_cast<std::uint64_t>(t.integer("seed", 1));
  const bool allow_overlap = t.boolean("allow_overlap", false);
  t.require(count > 0, "count", "must be > 0");
  t.require(r > 0.0, "radius_m", "must be > 0");
  t.require(spread >= 0.0 && spread < 1.0, "radius_spread", "must be in [0, 1)");
  t.require(((hi - lo).array() > 2.0 * r).all(), "box_max_m", "box must be larger than a particle");
  {
    // random sequential addition tests every placed particle: refuse what would hang
    const double limit = common::work_limits().cloud_particles;
    t.require(static_cast<double>(count) <= limit, "count",
              "a random cloud of " + common::g3(static_cast<double>(count)) +
                  " particles (placement is quadratic in the count; use a lattice for more)" +
                  common::limit_note(limit));
    const Vec3 box = hi - lo;
    const double solid =
        static_cast<double>(count) * 4.0 / 3.0 * kPi * r * r * r *
        (1.0 + spread * spread);  // mean r^3 of radii uniform in r(1 +- s), as the cloud draws them
    const double fraction = solid / (box.x() * box.y() * box.z());
    t.require(
        allow_overlap || fraction <= 0.5, "count",
        "cannot place " + std::to_string(count) + " non-overlapping particles: they would fill " +
            common::g3(fraction) +
            " of the box (random sequential addition jams near 0.38); enlarge the box or allow_overlap");
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> placed;
  std::vector<double> radii;
  std::int64_t tries = 0;
  while (static_cast<std::int64_t>(placed.size()) < count) {
    t.require(++tries < 1000 * count + 100000, "count", "cannot place that many non-overlapping particles");
    const double ri = r * (1.0 + spread * (2.0 * u(rng) - 1.0));
    Vec3 x;
    for (int a = 0; a < 3; ++a) x[a] = lo[a] + ri + (hi[a] - lo[a] - 2.0 * ri) * u(rng);
    bool ok = true;
    if (!allow_overlap)
      for (std::size_t k = 0; k < placed.size() && ok; ++k) ok = (placed[k] - x).norm() >= radii[k] + ri;
    if (!ok) continue;
    placed.push_back(x);
    radii.push_back(ri);
    Vec3 v, om;
    for (int a = 0; a < 3; ++a) v[a] = speed * (2.0 * u(rng) - 1.0);
    for (int a = 0; a < 3; ++a) om[a] = spin * (2.0 * u(rng) - 1.0);
    w.particles.add_sphere(x, ri, rho, v, om);
  }
  t.finish();
}

}  // namespace

Scene load_scene(const std::string& path) {
  const toml::table root = common::parse_file(path);
  TableReader top(root, path, "");
  Scene s;
  s.file = path;
  World& w = s.world;

  auto sc = top.table("scene");
  if (!sc) throw common::InputError(path, 1, "scene", "missing [scene] table");
  const bool named = sc->has("name");
  s.name = sc->string("name", std::filesystem::path(path).stem().string());
  if (const std::string why = common::name_problem(s.name); !why.empty())
    sc->require(false, "name",
                named ? why
                      : "the scene is named after the file, and \"" + s.name + "\" " + why +
                            "; give [scene] name = \"...\"");
  s.duration = sc->required_number("duration_s");
  sc->require(s.duration > 0.0, "duration_s", "must be > 0");
  const double dt = sc->number("dt_s", 0.0);
  const double safety = sc->number("timestep_safety", 0.2);
  sc->require(dt >= 0.0, "dt_s", "must be >= 0 (0 = automatic)");
  sc->require(safety > 0.0 && safety <= 1.0, "timestep_safety", "must be in (0, 1]");
  w.gravity = vec3(*sc, "gravity_m_per_s2", Vec3::Zero());
  s.record_every = sc->integer("record_every", 1);
  sc->require(s.record_every >= 1, "record_every", "must be >= 1");
  for (auto id : sc->integers("record")) s.record.push_back(static_cast<Index>(id));
  w.neighbour.skin = sc->number("skin_m", 0.0);
  sc->require(w.neighbour.skin >= 0.0, "skin_m", "must be >= 0 (0 = automatic)");
  w.neighbour.sort_particles = sc->boolean("sort_particles", true);
  w.fixed_particles = sc->boolean("fixed_particles", false);
  sc->finish();

  for (auto& t : top.tables("particle")) read_particle(t, w);
  for (auto& t : top.tables("lattice")) read_lattice(t, w);
  for (auto& t : top.tables("cloud")) read_cloud(t, w);
  if (w.particles.size() == 0) throw common::InputError(path, 1, "particle", "the scene has no particles");
  const double r_ref = *std::min_element(w.particles.radius.begin(), w.particles.radius.end());

  auto ct = top.table("contact");
  if (!ct) throw common::InputError(path, 1, "contact", "missing [contact] table");
  w.model.dashpot_mode = dashpot_mode_from_string(ct->string("dashpot_mode", "full"));
  w.model.rolling = rolling_model_from_string(ct->string("rolling", "rrlinear"));
  w.model.local_damping = ct->number("local_damping", 0.0);
  ct->require(w.model.local_damping >= 0.0 && w.model.local_damping < 1.0, "local_damping",
              "must be in [0, 1)");
  if (auto bb = ct->table("ball_ball")) w.model.ball_ball = read_params(*bb, r_ref, false);
  if (auto bw = ct->table("ball_wall")) w.model.ball_wall = read_params(*bw, r_ref, true);
  ct->finish();

  for (auto& t : top.tables("wall")) read_wall(t, w);

  for (auto& t : top.tables("event")) {
    Event e;
    e.time = t.required_number("time_s");
    t.require(e.time >= 0.0, "time_s", "must be >= 0 (the scene starts at t = 0)");
    if (t.has("gravity_m_per_s2")) {
      e.set_gravity = true;
      e.gravity = vec3(t, "gravity_m_per_s2", Vec3::Zero());
    }
    t.finish();
    s.events.push_back(e);
  }
  std::stable_sort(s.events.begin(), s.events.end(),
                   [](const Event& a, const Event& b) { return a.time < b.time; });

  for (auto& t : top.tables("measure")) {
    Measure m;
    m.kind = t.string("kind", "restitution");
    t.require(m.kind == "restitution", "kind", "expected \"restitution\"");
    m.name = t.string("name", m.kind);
    if (const std::string why = common::name_problem(m.name); !why.empty())
      t.require(false, "name", "measure name (printed as name=value) " + why);
    m.particle = static_cast<Index>(t.integer("particle", 0));
    m.other = static_cast<Index>(t.integer("other", -1));
    m.axis = unit(t, "axis", Vec3::UnitZ());
    t.require(m.particle >= 0 && m.particle < w.particles.size(), "particle", "no particle with this id");
    t.require(m.other >= -1 && m.other < w.particles.size(), "other", "no particle with this id (-1 = wall)");
    t.finish();
    s.measures.push_back(m);
  }
  top.finish();

  validate(w.model);
  const double m_min = *std::min_element(w.particles.mass.begin(), w.particles.mass.end());
  const double dt_auto = stable_timestep(m_min, w.model, safety);
  w.dt = dt > 0.0 ? dt : dt_auto;
  if (const std::string e = timestep_limit_error(w.dt, m_min, w.model); !e.empty())
    throw common::InputError(path, top.line_of("scene"), "scene.dt_s", e + "; use a smaller dt_s or omit it");
  for (Index id : s.record)
    if (id < 0 || id >= w.particles.size())
      throw common::InputError(path, 0, "scene.record", "no particle with id " + std::to_string(id));
  {
    // the work, before anything runs (a density of 1e-30 gives a timestep of 1e-23 s)
    const auto lim = common::work_limits();
    const double steps = s.duration / w.dt;
    const double work = steps * static_cast<double>(w.particles.size());
    const std::string estimate = "duration " + common::g3(s.duration) + " s / dt " + common::g3(w.dt) +
                                 " s = " + common::g3(steps) + " steps x " +
                                 std::to_string(w.particles.size()) + " particles";
    if (!(steps <= lim.steps))
      throw common::InputError(path, top.line_of("scene"), "scene.duration_s",
                               "the scene would take " + common::g3(steps) + " timesteps (" + estimate + ")" +
                                   common::limit_note(lim.steps));
    if (!(work <= lim.particle_steps))
      throw common::InputError(path, top.line_of("scene"), "scene.duration_s",
                               "the scene would take " + common::g3(work) + " particle-steps (" + estimate +
                                   ")" + common::limit_note(lim.particle_steps));
    if (!(static_cast<double>(w.particles.size()) <= lim.scene_particles))
      throw common::InputError(path, 0, "particle",
                               "the scene has " + std::to_string(w.particles.size()) + " particles" +
                                   common::limit_note(lim.scene_particles));
  }
  return s;
}

namespace {
void take_sample(const World& w, const std::vector<Index>& slot_of_id, Result& r) {
  Sample smp;
  smp.time = w.time;
  for (Index id : r.recorded) {
    const Index k = slot_of_id[id];
    smp.x.push_back(w.particles.x[k]);
    smp.v.push_back(w.particles.v[k]);
    smp.w.push_back(w.particles.w[k]);
  }
  r.samples.push_back(std::move(smp));
  std::vector<Vec3> f, t;
  for (const Wall& wall : w.walls) {
    f.push_back(wall.force);
    t.push_back(wall.torque);
  }
  r.wall_force.push_back(std::move(f));
  r.wall_torque.push_back(std::move(t));
}

double current_max_overlap(const World& w) {
  const Particles& P = w.particles;
  const NeighbourData& nb = w.nb;
  double m = 0.0;
  for (Index i = 0; i < P.size(); ++i) {
    for (Index p = nb.row_start[i]; p < nb.row_start[i + 1]; ++p)
      if (nb.pair_active[p])
        m = std::max(m, P.radius[i] + P.radius[nb.pair_j[p]] - (P.x[i] - P.x[nb.pair_j[p]]).norm());
    for (Index q = nb.wall_start[i]; q < nb.wall_start[i + 1]; ++q)
      if (nb.wall_active[q]) m = std::max(m, P.radius[i] - (P.x[i] - nb.wall_point[q]).norm());
  }
  return m;
}
}  // namespace

Result run_scene(Scene s) {
  World& w = s.world;
  Result r;
  if (s.record.empty())
    for (Index id = 0; id < std::min<Index>(w.particles.size(), 64); ++id) s.record.push_back(id);
  r.recorded = s.record;
  for (const Wall& wall : w.walls) r.wall_names.push_back(wall.name);
  std::vector<Index> slot = w.particles.slot_of_id();
  std::vector<Vec3> v0;
  for (Index id = 0; id < w.particles.size(); ++id) v0.push_back(w.particles.v[slot[id]]);
  take_sample(w, slot, r);
  const auto nsteps = static_cast<std::int64_t>(std::llround(s.duration / w.dt));
  std::size_t next_event = 0;
  for (std::int64_t k = 0; k < nsteps; ++k) {
    while (next_event < s.events.size() && s.events[next_event].time <= w.time + 0.5 * w.dt) {
      if (s.events[next_event].set_gravity) w.gravity = s.events[next_event].gravity;
      ++next_event;
    }
    const double t0 = w.time;
    const std::int64_t rebuilds = w.profile.rebuilds;
    r.status = step(w);
    ++r.steps;
    if (w.profile.rebuilds != rebuilds) slot = w.particles.slot_of_id();
    if (active_pair_contacts(w) + active_wall_contacts(w) > 0) {
      if (r.first_contact_time < 0.0) r.first_contact_time = t0;
      r.last_contact_time = w.time;
      r.max_overlap = std::max(r.max_overlap, current_max_overlap(w));
    }
    if ((k + 1) % s.record_every == 0 || k + 1 == nsteps) take_sample(w, slot, r);
    if (r.status != StepStatus::ok) break;
  }
  slot = w.particles.slot_of_id();
  for (const Measure& m : s.measures) {
    Vec3 a0 = v0[m.particle], a1 = w.particles.v[slot[m.particle]];
    if (m.other >= 0) {
      a0 -= v0[m.other];
      a1 -= w.particles.v[slot[m.other]];
    }
    const double before = a0.dot(m.axis);
    r.measured.emplace_back(m.name, before != 0.0 ? -a1.dot(m.axis) / before : 0.0);
  }
  r.final_world = std::move(w);
  return r;
}

void write_outputs(const Scene& s, const Result& r, const std::string& dir) {
  std::filesystem::create_directories(dir);
  std::ostringstream tr;
  tr.precision(17);
  tr << "time_s";
  for (Index id : r.recorded)
    for (const char* q : {"x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz"}) tr << "," << q << "_" << id;
  tr << "\n";
  for (const Sample& smp : r.samples) {
    tr << smp.time;
    for (std::size_t k = 0; k < smp.x.size(); ++k)
      for (const Vec3* a : {&smp.x[k], &smp.v[k], &smp.w[k]})
        tr << "," << (*a)[0] << "," << (*a)[1] << "," << (*a)[2];
    tr << "\n";
  }
  common::write_file_atomic(dir + "/trajectory.csv", tr.str());

  std::ostringstream wl;
  wl.precision(17);
  wl << "time_s";
  for (const auto& name : r.wall_names)
    for (const char* q : {"fx", "fy", "fz", "tx", "ty", "tz"}) wl << "," << name << "_" << q;
  wl << "\n";
  for (std::size_t k = 0; k < r.samples.size(); ++k) {
    wl << r.samples[k].time;
    for (std::size_t j = 0; j < r.wall_names.size(); ++j) {
      const Vec3& f = r.wall_force[k][j];
      const Vec3& t = r.wall_torque[k][j];
      wl << "," << f[0] << "," << f[1] << "," << f[2] << "," << t[0] << "," << t[1] << "," << t[2];
    }
    wl << "\n";
  }
  common::write_file_atomic(dir + "/walls.csv", wl.str());

  std::ostringstream sm;
  sm.precision(10);
  sm << "key,value\nscene," << s.name << "\nsteps," << r.steps << "\ndt_s," << s.world.dt << "\nstatus,"
     << (r.status == StepStatus::ok ? "ok" : "non_finite") << "\ncontact_time_s,"
     << (r.first_contact_time >= 0 ? r.contact_duration() : 0.0) << "\nmax_overlap_m," << r.max_overlap
     << "\n";
  for (const auto& [k, v] : r.measured) sm << k << "," << v << "\n";
  common::write_file_atomic(dir + "/summary.csv", sm.str());
}

}  // namespace dem::scene
