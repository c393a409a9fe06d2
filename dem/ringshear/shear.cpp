#include "dem/ringshear/shear.hpp"

#include <omp.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "dem/checkpoint.hpp"
#include "dem/common/files.hpp"
#include "dem/common/strings.hpp"
#include "dem/diagnostics.hpp"
#include "dem/ringshear/case_record.hpp"
#include "dem/ringshear/run_case.hpp"
#include "dem/vtk.hpp"

namespace dem::ringshear {

namespace fs = std::filesystem;

namespace {

bool escaped(const World& w, const Cell& cell, std::string& why) {
  const Particles& P = w.particles;
  const double top = cell.top_z(w);
  for (Index i = 0; i < P.size(); ++i) {
    const double r = P.radius[i];
    const double rho = std::hypot(P.x[i].x(), P.x[i].y());
    if (rho < cell.r_in - r || rho > cell.r_out + r || P.x[i].z() < -r || P.x[i].z() > top + r) {
      why = "particle " + std::to_string(P.id[i]) + " left the cell at (" + common::number_text(P.x[i].x()) +
            ", " + common::number_text(P.x[i].y()) + ", " + common::number_text(P.x[i].z()) + ") m";
      return true;
    }
  }
  return false;
}

// Adds the wall-clock time of its scope to *sum (if sum is set).
class Timer {
 public:
  explicit Timer(double* sum) : sum_(sum), t0_(sum ? omp_get_wtime() : 0.0) {}
  ~Timer() {
    if (sum_) *sum_ += omp_get_wtime() - t0_;
  }
  Timer(const Timer&) = delete;
  Timer& operator=(const Timer&) = delete;

 private:
  double* sum_;
  double t0_;
};

}  // namespace

std::string pack_shear_state(const ShearState& s) {
  std::string o(reinterpret_cast<const char*>(&s.h), sizeof(ShearHeader));
  auto put = [&](const void* p, std::size_t n) { o.append(static_cast<const char*>(p), n); };
  const std::uint64_t ns = s.series.size();
  put(&ns, sizeof ns);
  if (ns) put(s.series.data(), ns * sizeof(Sample));
  const std::uint64_t np = s.profiles.size();
  put(&np, sizeof np);
  for (const auto& [g, rows] : s.profiles) {
    const std::uint64_t nr = rows.size();
    put(&g, sizeof g);
    put(&nr, sizeof nr);
    if (nr) put(rows.data(), nr * sizeof(ProfileRow));
  }
  return o;
}

ShearState unpack_shear_state(const std::string& in) {
  ShearState s;
  std::size_t pos = 0;
  auto get = [&](void* p, std::size_t n) {
    if (pos + n > in.size()) throw DemError("shear checkpoint: state truncated");
    std::memcpy(p, in.data() + pos, n);
    pos += n;
  };
  get(&s.h, sizeof(ShearHeader));
  std::uint64_t ns = 0;
  get(&ns, sizeof ns);
  if (ns > in.size() / sizeof(Sample)) throw DemError("shear checkpoint: state truncated");
  s.series.resize(ns);
  if (ns) get(s.series.data(), ns * sizeof(Sample));
  std::uint64_t np = 0;
  get(&np, sizeof np);
  for (std::uint64_t k = 0; k < np; ++k) {
    double g = 0;
    std::uint64_t nr = 0;
    get(&g, sizeof g);
    get(&nr, sizeof nr);
    if (nr > in.size() / sizeof(ProfileRow)) throw DemError("shear checkpoint: state truncated");
    std::vector<ProfileRow> rows(nr);
    if (nr) get(rows.data(), nr * sizeof(ProfileRow));
    s.profiles.emplace_back(g, std::move(rows));
  }
  return s;
}

ShearState begin_shear(World& w, const Cell& cell, const RingShearConfig& cfg, const PrepReport& prep,
                       const std::string& config_hash) {
  ShearState st;
  std::snprintf(st.h.config_hash, sizeof st.h.config_hash, "%s", config_hash.c_str());
  st.h.top_z0 = cell.top_z0;
  st.h.prep = prep;
  st.h.ref = {cell.top_z(w), cell.bottom_angle(w), w.time};
  st.h.next_sample = 0.0;
  st.h.next_checkpoint = cfg.output.checkpoint_strain;
  st.h.next_vtk = 0.0;
  w.model = cfg.contact_model(true);
  w.model.local_damping = cfg.loading.local_damping;
  validate(w.model);
  cell.set_bottom_omega(w, cfg.omega());
  return st;
}

ShearOutcome run_shear(World& w, const Cell& cell, const RingShearConfig& cfg, ShearState& st,
                       const ShearLoopOptions& opt) {
  ShearOutcome out;
  const std::string& dir = opt.dir;
  const std::string ckpt = case_path(dir, case_files::kShearCheckpoint);
  static const Hooks no_hooks;
  const Hooks& hooks = opt.hooks ? *opt.hooks : no_hooks;
  ShearTimes* times = opt.times;
  double* t_servo = times ? &times->servo_s : nullptr;
  double* t_meas = times ? &times->measurements_s : nullptr;
  double* t_io = times ? &times->io_s : nullptr;

  const ServoConfig sc{cfg.servo.gain_factor, cfg.servo.max_speed, cell.area, w.model.ball_wall.kn};
  const double target = cfg.loading.normal_stress;
  const double rm = cfg.mean_radius();
  const double gmax = cfg.loading.shear_strain_max;
  const double h0 = st.h.ref.h0;
  auto gamma_now = [&] { return std::abs(cell.bottom_angle(w) - st.h.ref.theta0) * rm / h0; };
  const double steps_total = gmax * h0 / (rm * std::abs(cfg.omega()) * w.dt);
  if (cfg.output.vtk_strain > 0.0) fs::create_directories(dir + "/vtk");

  // the checkpoints' writes: a failed one throws (as save_checkpoint's DemError) from the next checkpoint
  // or at the end, and every return waits for the last one (the caller may read or remove the files)
  common::BackgroundWriter writer;
  const auto io = [&](auto&& f) {
    try {
      f();
    } catch (const common::FileError& e) {
      throw DemError(e.what());
    }
  };
  const auto submit = [&](std::vector<common::BackgroundWriter::File> files) {
    io([&] { writer.submit(std::move(files)); });
  };
  const auto finish = [&] {
    const Timer t(t_io);
    io([&] { writer.wait(); });
  };

  const double wall0 = omp_get_wtime();
  double last_progress = wall0;
  const std::int64_t steps0 = st.h.steps;
  std::string& fail = out.fail;
  std::int64_t& this_run = out.steps;
  for (;;) {
    const double g = gamma_now();
    if (g + 1e-12 >= st.h.next_sample) {
      const Timer t(t_meas);
      const Sample s = take_sample(w, cell, cfg, st.h.ref, st.h.servo.last_error);
      st.series.push_back(s);
      st.h.next_sample += cfg.output.sample_strain;
      if (escaped(w, cell, fail)) break;
      const double ov = max_overlap_ratio(w);
      if (ov > cfg.numerics.max_overlap_ratio) {
        fail = "overlap " + common::number_text(ov) + " of a radius exceeds numerics.max_overlap_ratio";
        break;
      }
    }
    if (st.h.profile_index < static_cast<std::int64_t>(cfg.output.profile_strains.size()) &&
        g + 1e-12 >= cfg.output.profile_strains[st.h.profile_index]) {
      const Timer t(t_meas);
      st.profiles.emplace_back(g, velocity_profile(w, cell, cfg.omega(), cfg.output.profile_bins));
      ++st.h.profile_index;
    }
    if (cfg.output.vtk_strain > 0.0 && g + 1e-12 >= st.h.next_vtk) {
      const Timer t(t_io);
      char name[64];
      std::snprintf(name, sizeof name, "%05lld", static_cast<long long>(st.h.vtk_index));
      write_particles_vtp(dir + "/vtk/particles_" + name + ".vtp", w);
      write_walls_vtp(dir + "/vtk/walls_" + name + ".vtp", w);
      ++st.h.vtk_index;
      st.h.next_vtk += cfg.output.vtk_strain;
    }
    if (g >= gmax) break;
    if (g + 1e-12 >= st.h.next_checkpoint) {
      const Timer t(t_io);
      st.h.next_checkpoint += cfg.output.checkpoint_strain;
      st.h.wall_s += omp_get_wtime() - wall0;
      // the checkpoint, then the partial series, written while the shear goes on (the fsyncs took 3-8 %
      // of a high-rate case's time); a kill before they land resumes from the checkpoint before, to the
      // same bits
      std::vector<common::BackgroundWriter::File> files{{ckpt, checkpoint_bytes(w, pack_shear_state(st))}};
      st.h.wall_s -= omp_get_wtime() - wall0;
      CaseRecord partial;
      partial.partial_timeseries = st.series;
      for (auto& f : case_dir_files(dir, partial)) files.push_back(std::move(f));
      submit(std::move(files));
    }
    if (opt.stop_after_steps >= 0 && this_run >= opt.stop_after_steps) {
      out.end = ShearOutcome::End::stopped;
      finish();
      st.h.wall_s += omp_get_wtime() - wall0;
      return out;
    }
    if (step(w) != StepStatus::ok) {
      fail = "non-finite state at t = " + common::number_text(w.time) + " s";
      break;
    }
    {
      const Timer t(t_servo);
      cell.set_top_velocity(
          w, servo_velocity(sc, st.h.servo, cell.sigma_top(w), target, cell.top_contacts(w), w.dt));
    }
    ++st.h.steps;
    ++this_run;
    const double now = omp_get_wtime();
    if ((hooks.progress || hooks.fraction) && now - last_progress > cfg.output.progress_seconds) {
      last_progress = now;
      if (hooks.fraction) hooks.fraction(g / gmax);
      const double rate = double(st.h.steps - steps0) / (now - wall0);
      const double eta = (steps_total - double(st.h.steps)) / rate;
      char b[200];
      std::snprintf(b, sizeof b, "shear: gamma %.4f / %.4f, %.0f steps/s, ETA %.0f s", g, gmax, rate, eta);
      if (hooks.progress) hooks.progress(b);
    }
  }
  finish();
  st.h.wall_s += omp_get_wtime() - wall0;
  out.end = fail.empty() ? ShearOutcome::End::complete : ShearOutcome::End::failed;
  return out;
}

}  // namespace dem::ringshear
