#include "study/bench.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "dem/ringshear/export_liggghts.hpp"
#include "dem/ringshear/run_case.hpp"
#include "dem/ringshear/shear.hpp"
#include "dem/ringshear/specimen.hpp"
#include "dem/thread_governor.hpp"

namespace study {

namespace fs = std::filesystem;
namespace rs = dem::ringshear;

rs::RingShearConfig bench_config(const std::string& file, const rs::Overrides& sets) {
  if (!file.empty()) return rs::read_config(file, sets);
  rs::Overrides o{{"loading.shear_rate_deg_per_s", "52.8", "study bench default (HR)", 0}};
  o.insert(o.end(), sets.begin(), sets.end());
  return rs::read_config(kBenchDefaultCase, o);
}

namespace {

rs::Hooks hooks_of(const std::function<void(const std::string&)>& log) {
  rs::Hooks h;
  h.log = log;
  h.progress = log;
  return h;
}

struct Timed {
  double seconds = 1e300;
  dem::Profile profile;
  rs::ShearTimes times;
  std::int64_t steps = 0;
  std::int64_t steps_one_thread = 0;  // steps the thread governor ran on 1 thread
  std::int64_t switches = 0;
  std::string status = "ok";
};

}  // namespace

std::string run_bench(const rs::RingShearConfig& cfg, const BenchOptions& opt) {
  const std::string cache = opt.out + "/specimens";
  const std::string id = rs::case_id(cfg);
  const std::string dir =
      opt.out + "/bench-shear/" + cfg.name + "-" + id;  // never a study run's case directory
  const std::string hash = rs::config_hash(cfg);
  if (opt.threads > 0) omp_set_num_threads(opt.threads);
  const int threads = opt.compare_with > 0 ? opt.compare_with : omp_get_max_threads();

  // prepared once (or found in the cache); every timed run starts from the cached specimen
  double h0 = 0.0, dt = 0.0, n = 0.0;
  {
    const rs::PreparedSpecimen first = rs::prepare_specimen(cfg, cache, hooks_of(opt.log));
    h0 = first.cell.top_z(first.world);
    dt = first.world.dt;
    n = static_cast<double>(first.world.particles.size());
  }
  const double steps_per_percent = 0.01 * h0 / (cfg.mean_radius() * std::abs(cfg.omega()) * dt);
  const std::int64_t steps =
      opt.steps > 0 ? opt.steps : static_cast<std::int64_t>(std::ceil(2.0 * steps_per_percent));

  auto time_once = [&](int nthreads) {
    omp_set_num_threads(nthreads);
    rs::PreparedSpecimen p = rs::prepare_specimen(cfg, cache, rs::Hooks{});
    dem::World& w = p.world;
    rs::ShearState st = rs::begin_shear(w, p.cell, cfg, p.report, hash);
    std::error_code ec;
    fs::remove_all(dir, ec);
    fs::create_directories(dir);
    rs::ShearLoopOptions lo;
    lo.dir = dir;
    lo.stop_after_steps = steps;
    Timed t;
    lo.times = &t.times;
    w.profile.clear();
    const double t0 = omp_get_wtime();
    const rs::ShearOutcome so = rs::run_shear(w, p.cell, cfg, st, lo);
    t.seconds = omp_get_wtime() - t0;
    t.profile = w.profile;
    t.steps = so.steps;
    t.steps_one_thread = w.threads.steps_at(1);
    t.switches = w.threads.switches();
    if (so.end == rs::ShearOutcome::End::failed) t.status = "failed: " + so.fail;
    return t;
  };

  Timed best, best1;
  std::string status = "ok";
  for (int k = 0; k < std::max(1, opt.repeats); ++k) {
    if (opt.compare_with > 0) {
      const Timed one = time_once(1);
      if (one.seconds < best1.seconds) best1 = one;
      if (one.status != "ok") status = one.status;
    }
    const Timed many = time_once(threads);
    if (many.seconds < best.seconds) best = many;
    if (many.status != "ok") status = many.status;
  }
  const double ps = n * double(std::max<std::int64_t>(1, best.steps));
  auto us = [&](double s) { return s / ps * 1e6; };
  auto stage = [&](dem::Stage s) { return best.profile.seconds[static_cast<int>(s)]; };
  double accounted = best.times.servo_s + best.times.measurements_s + best.times.io_s;
  for (int s = 0; s < static_cast<int>(dem::Stage::count); ++s) accounted += best.profile.seconds[s];
  std::ostringstream o;
  o.precision(4);
  o << "us_per_particle_step=" << us(best.seconds) << " threads=" << threads << " dt=" << dt
    << " steps=" << best.steps << " wall_s_per_percent_strain="
    << best.seconds / double(std::max<std::int64_t>(1, best.steps)) * steps_per_percent
    << " particles=" << static_cast<std::int64_t>(n) << " repeats=" << std::max(1, opt.repeats)
    << " case=" << cfg.name << "/" << id << " h0_mm=" << h0 * 1e3
    << " neighbours=" << us(stage(dem::Stage::neighbours))
    << " contact_forces=" << us(stage(dem::Stage::contact_forces))
    << " walls=" << us(stage(dem::Stage::walls))
    << " gather_integrate=" << us(stage(dem::Stage::gather_integrate))
    << " move_walls=" << us(stage(dem::Stage::move_walls)) << " servo=" << us(best.times.servo_s)
    << " measurements=" << us(best.times.measurements_s) << " io=" << us(best.times.io_s)
    << " other=" << us(std::max(0.0, best.seconds - accounted)) << " rebuilds=" << best.profile.rebuilds
    << " adaptive_threads=" << (dem::ThreadGovernor::default_adaptive() ? 1 : 0)
    << " steps_on_1_thread=" << best.steps_one_thread << " thread_switches=" << best.switches;
  if (opt.compare_with > 0)
    o << " us_1_thread=" << best1.seconds / (n * double(std::max<std::int64_t>(1, best1.steps))) * 1e6
      << " speedup=" << best1.seconds / best.seconds;
  o << " status=" << (status == "ok" ? "ok" : "failed");
  if (status != "ok" && opt.log) opt.log(status);
  return o.str();
}

std::string export_liggghts(const rs::RingShearConfig& cfg, const std::string& cache_dir,
                            const std::string& dir, const std::function<void(const std::string&)>& log) {
  rs::PreparedSpecimen p = rs::prepare_specimen(cfg, cache_dir, hooks_of(log));
  const std::string label = cfg.name + "/" + rs::case_id(cfg) + ", specimen " + rs::specimen_key(cfg);
  const rs::LiggghtsExport ex = rs::write_liggghts(p.world, p.cell, cfg, dir, label);
  std::ostringstream o;
  o.precision(6);
  o << "exported " << ex.particles << " balls and " << ex.triangles << " triangles to " << dir
    << " (h0 = " << ex.h0 * 1e3 << " mm, " << label << ")";
  return o.str();
}

}  // namespace study
