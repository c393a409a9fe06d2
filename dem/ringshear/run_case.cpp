#include "dem/ringshear/run_case.hpp"

#include <omp.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "dem/checkpoint.hpp"
#include "dem/common/strings.hpp"
#include "dem/diagnostics.hpp"
#include "dem/ringshear/cache_file.hpp"
#include "dem/ringshear/case_record.hpp"
#include "dem/ringshear/config_toml.hpp"
#include "dem/ringshear/paper_label.hpp"
#include "dem/ringshear/provenance.hpp"
#include "dem/ringshear/shear.hpp"
#include "dem/servo.hpp"
#include "dem/vtk.hpp"

namespace dem::ringshear {

namespace fs = std::filesystem;

namespace {

// ", on 2 threads" or, when the thread governor moved (dem/thread_governor.hpp), ", on 2 threads
// (adaptive: 37 % of the steps on 1)"
std::string thread_use(const World& w) {
  const int n = w.threads.max_threads() > 0 ? w.threads.max_threads() : w.threads.team();
  std::string s = ", on " + std::to_string(n) + (n == 1 ? " thread" : " threads");
  std::int64_t total = 0;
  for (int k = 1; k <= n; ++k) total += w.threads.steps_at(k);
  if (w.threads.switches() > 0 && total > 0) {
    char b[96];
    std::snprintf(b, sizeof b, " (adaptive: %.0f %% of the steps on 1)",
                  100.0 * double(w.threads.steps_at(1)) / double(total));
    s += b;
  }
  return s;
}

class CaseLog {
 public:
  CaseLog(const std::string& path, const Hooks& hooks) : out_(path, std::ios::app), hooks_(hooks) {}
  void operator()(const std::string& s) {
    out_ << s << "\n";
    out_.flush();
    if (hooks_.log) hooks_.log(s);
  }

 private:
  std::ofstream out_;
  const Hooks& hooks_;
};

std::int64_t count_in_cell(const World& w, const Cell& cell) {
  const Particles& P = w.particles;
  const double top = cell.top_z(w);
  std::int64_t n = 0;
  for (Index i = 0; i < P.size(); ++i) {
    const double rho = std::hypot(P.x[i].x(), P.x[i].y());
    n += rho > cell.r_in && rho < cell.r_out && P.x[i].z() > 0.0 && P.x[i].z() < top;
  }
  return n;
}

}  // namespace

std::string case_id(const RingShearConfig& cfg) {
  return paper_label(cfg.loading.shear_rate, cfg.loading.normal_stress * 1e-3,
                     cfg.contact.ball_ball.mu_r > 0.0 && cfg.contact.rolling != RollingModel::none);
}

CaseResult run_case(const RingShearConfig& cfg, const CaseOptions& opt) {
  CaseResult res;
  const std::string id = opt.case_id.empty() ? case_id(cfg) : opt.case_id;
  const std::string dir = opt.out_root + "/" + cfg.name + "/" + id;
  res.case_dir = dir;
  fs::create_directories(dir);
  const std::string cache = opt.cache_dir.empty() ? opt.out_root + "/specimens" : opt.cache_dir;
  CaseLog log(case_path(dir, case_files::kLog), opt.hooks);
  Hooks hooks = opt.hooks;
  hooks.log = [&](const std::string& s) { log(s); };

  const std::string hash = config_hash(cfg);
  auto status_of = [&](RunStatus status, const std::string& reason, const std::string& timeseries_fnv1a = "",
                       const std::string& metrics_fnv1a = "") {
    CaseStatus s;
    s.status = status;
    s.reason = reason;
    s.case_id = id;
    s.config_hash = hash;
    s.specimen_key = specimen_key(cfg);
    s.deposit_key = deposit_key(cfg);
    s.commit = dem::ringshear::git_commit();
    s.results_version = kResultsVersion;
    s.threads = omp_get_max_threads();
    s.dt_s = res.dt;
    s.particles = double(cfg.specimen.particles);
    s.particles_simulated = double(cfg.simulated_particles());
    s.sector_deg = cfg.cell.sector_deg;
    s.prep_wall_s = res.prep.wall_s;
    s.prep_steps = double(res.prep.steps);
    s.prep_from_cache = res.prep.from_cache;
    s.prep_height_mm = res.prep.height_mm;
    s.prep_porosity_settled = res.prep.porosity_settled;
    s.prep_porosity_nominal = res.prep.porosity_nominal;
    s.prep_sigma_n_kPa = res.prep.sigma_n_kPa;
    s.prep_unbalanced_ratio = res.prep.unbalanced_ratio;
    s.prep_final_equilibrium_converged = res.prep.final_equilibrium_converged;
    s.shear_wall_s = res.shear_wall_s;
    s.shear_steps = double(res.shear_steps);
    s.us_per_particle_step = res.us_per_particle_step;
    s.local_damping_deposit = cfg.preparation.deposit_local_damping;
    s.local_damping_preparation = cfg.preparation.local_damping;
    s.local_damping_shear = cfg.loading.local_damping;
    s.timeseries_fnv1a = timeseries_fnv1a;
    s.metrics_fnv1a = metrics_fnv1a;
    return s;
  };
  auto write_status = [&](RunStatus status, const std::string& reason) {
    write_case_status(dir, status_of(status, reason));
  };
  remove_case_metrics(dir);  // a case only looks complete once it is
  {
    CaseRecord start;
    start.config = cfg;
    start.status = status_of(RunStatus::running, "");
    write_case_dir(dir, start);
  }

  const std::string ckpt = case_path(dir, case_files::kShearCheckpoint);
  World w;
  Cell cell;
  ShearState st;
  // a shear checkpoint that does not load (truncated, bytes flipped, another format) is moved aside and
  // the shear starts again from the specimen
  bool resume = false;
  if (auto saved = load_or_set_aside(ckpt, "shear checkpoint", nullptr, hooks,
                                     [&](World& cw, const std::string& user) {
                                       st = unpack_shear_state(user);
                                       st.h.config_hash[sizeof st.h.config_hash - 1] = '\0';
                                       if (hash == st.h.config_hash) cell = cell_for(cw, cfg, st.h.top_z0);
                                     })) {
    resume = hash == st.h.config_hash;
    if (resume) {
      w = std::move(*saved);
    } else {
      log("ignoring " + ckpt + ": it belongs to another configuration (" + st.h.config_hash + ")");
    }
  }
  if (!resume) {
    st = ShearState{};
    cell = Cell{};
  }
  try {
    if (resume) {
      res.prep = st.h.prep;
      res.resumed = true;
      log("resuming shear from " + ckpt +
          " at gamma = " + common::number_text(st.series.empty() ? 0.0 : st.series.back().shear_strain));
    } else {
      PreparedSpecimen p = prepare_specimen(cfg, cache, hooks);
      w = std::move(p.world);
      cell = p.cell;
      res.prep = p.report;
      st = begin_shear(w, cell, cfg, p.report, hash);
      log("shear: omega = " + common::number_text(cfg.omega()) +
          " rad/s, h0 = " + common::number_text(st.h.ref.h0 * 1e3) +
          " mm, gamma_max = " + common::number_text(cfg.loading.shear_strain_max));
    }
  } catch (const std::exception& e) {
    res.status = RunStatus::failed;
    res.reason = std::string("preparation: ") + e.what();
    log("FAILED: " + res.reason);
    write_status(RunStatus::failed, res.reason);
    return res;
  }
  res.dt = w.dt;

  ShearLoopOptions lo;
  lo.dir = dir;
  lo.stop_after_steps = opt.stop_after_steps;
  lo.hooks = &hooks;
  const ShearOutcome so = run_shear(w, cell, cfg, st, lo);
  if (so.end == ShearOutcome::End::stopped) {
    res.status = RunStatus::stopped;
    res.reason = "stop_after_steps";
    return res;
  }
  const std::string& fail = so.fail;
  res.series = st.series;
  res.particles_in_cell = count_in_cell(w, cell);
  res.shear_steps = st.h.steps;
  res.shear_wall_s = st.h.wall_s;
  res.us_per_particle_step =
      st.h.steps > 0 ? res.shear_wall_s / (double(st.h.steps) * double(w.particles.size())) * 1e6 : 0.0;
  CaseRecord out;
  out.profile.emplace();
  for (const auto& [g, rows] : st.profiles) out.profile->push_back({g, rows});
  if (!fail.empty()) {
    res.status = RunStatus::failed;
    res.reason = fail;
    log("FAILED: " + fail + " (last good state: " + ckpt + ")");
    out.partial_timeseries = st.series;
    out.status = status_of(RunStatus::failed, fail);
    write_case_dir(dir, out);
    return res;
  }
  res.metrics = compute_metrics(st.series, cfg.output.residual_window);
  out.timeseries = st.series;
  write_case_dir(dir, out);
  remove_partial_timeseries(dir);
  std::error_code ec;
  fs::remove(ckpt, ec);  // the finished case is its outputs
  res.status = RunStatus::complete;
  // checksums of the results (verified before a rerun trusts them; not part of the configuration)
  CaseRecord done;
  done.status = status_of(RunStatus::complete, "", result_checksum(series_csv(st.series)),
                          result_checksum(metrics_csv(res.metrics)));
  done.metrics = res.metrics;
  write_case_dir(dir, done);
  log("complete: " + std::to_string(st.h.steps) + " shear steps, " + common::number_text(res.shear_wall_s) +
      " s wall, " + common::number_text(res.us_per_particle_step) + " us/particle-step" + thread_use(w));
  return res;
}

}  // namespace dem::ringshear
