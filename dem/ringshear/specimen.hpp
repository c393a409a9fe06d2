// Specimen preparation (paper section 2.2): random non-overlapping cloud -> free fall under gravity
// with the linear model -> top platen lowered under velocity control onto the surface -> contact model
// switched to rolling-resistance linear with the specimen's mu_r -> gravity off -> equilibrate to a
// mean unbalanced-force ratio of ~1e-5 -> servo the top platen to the normal stress -> equilibrate again
// at the normal stress (servo on) to preparation.final_equilibrium_ratio (1e-5, the paper's value): the
// first equilibration, at the low stress left by the lowering, cannot reach 1e-5 in reasonable time.
//
// Local damping (PFC `damp`, default 0.7) acts in every preparation phase: Table 1 gives ball-wall
// contacts no damping and an undamped bed keeps bouncing on the bottom platen. It is switched to
// loading.local_damping (default 0) before shear.
//
// Two cached checkpoints: the deposited bed, keyed by deposit_key (independent of mu_r, the rolling
// model and sigma_n, so RF and SP specimens of a study share one packing), and the prepared specimen,
// keyed by specimen_key. Every case with the same key reuses them.
#pragma once

#include <functional>
#include <string>

#include "dem/ringshear/cell.hpp"
#include "dem/ringshear/config.hpp"

namespace dem::ringshear {

struct Hooks {
  std::function<void(const std::string&)> log;       // one line per event (phase start/end, warnings)
  std::function<void(const std::string&)> progress;  // transient progress line
  std::function<void(double)> fraction;              // shear progress gamma / gamma_max, now and then
  void info(const std::string& s) const {
    if (log) log(s);
  }
};

struct PrepReport {
  double deposit_time_s = 0, deposit_wall_s = 0;  // simulated / wall-clock
  double lower_time_s = 0, equilibrate_time_s = 0, servo_time_s = 0;
  double wall_s = 0;  // total wall-clock of the preparation
  std::int64_t steps = 0;
  double height_mm = 0;         // platen gap after preparation
  double porosity_settled = 0;  // over the platen gap, flanges excluded
  double porosity_nominal = 0;  // over the nominal cell height (the paper's 53 %)
  double sigma_n_kPa = 0;
  double unbalanced_ratio = 0;
  double equilibrium_ratio_reached = 0;
  int deposit_converged = 0, equilibrium_converged = 0, servo_converged = 0;
  double final_equilibrate_time_s = 0;  // at sigma_n, after the servo
  int final_equilibrium_converged = 0;
  int from_cache = 0;  // 1: deposit reused, 2: specimen reused
};

struct PreparedSpecimen {
  World world;
  Cell cell;
  PrepReport report;
};

// Builds the world for a config (particles not yet placed): model, timestep, skin.
void configure_world(World& w, const RingShearConfig& cfg, bool rolling_resistance);

// Makes (or finds in cache_dir) the deposited bed for cfg.
void ensure_deposit(const RingShearConfig& cfg, const std::string& cache_dir, const Hooks& hooks);

// Prepares (or loads from cache_dir) the specimen for cfg. Throws dem::DemError on failure.
PreparedSpecimen prepare_specimen(const RingShearConfig& cfg, const std::string& cache_dir,
                                  const Hooks& hooks);

// Rebuilds the Cell description for a world restored from a checkpoint.
Cell cell_for(World& w, const RingShearConfig& cfg, double top_z0);

}  // namespace dem::ringshear
