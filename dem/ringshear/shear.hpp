// The shear phase of a ring-shear case, shared by `study run` (run_case) and `study bench`: the state
// saved in shear.ckpt, the start of shear on a prepared specimen, and the loop (servo, samples, velocity
// profiles, VTK snapshots, checkpoints) exactly as a case runs it.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "dem/ringshear/cell.hpp"
#include "dem/ringshear/config.hpp"
#include "dem/ringshear/measure.hpp"
#include "dem/ringshear/specimen.hpp"
#include "dem/servo.hpp"

namespace dem::ringshear {

// Shear-phase state saved with the world in shear.ckpt.
struct ShearHeader {
  char config_hash[17];  // the case this checkpoint belongs to
  double top_z0;
  ShearReference ref;
  ServoState servo;
  double next_sample, next_checkpoint, next_vtk;
  std::int64_t profile_index, vtk_index, steps;
  double wall_s;
  PrepReport prep;
};

struct ShearState {
  ShearHeader h{};
  std::vector<Sample> series;
  std::vector<std::pair<double, std::vector<ProfileRow>>> profiles;
};

std::string pack_shear_state(const ShearState& s);
ShearState unpack_shear_state(const std::string& in);

// Starts shear on a prepared specimen: the reference state (h0, theta0, t0), the case's own contact
// model (it differs from the specimen's only where preparation.*_mu* fixed the preparation friction),
// loading.local_damping, and omega on the bottom platen and its flanges.
ShearState begin_shear(World& w, const Cell& cell, const RingShearConfig& cfg, const PrepReport& prep,
                       const std::string& config_hash);

// Wall-clock time of the ring-shear layer's work between engine steps (the engine's own stages are in
// World::profile).
struct ShearTimes {
  double servo_s = 0.0;         // wall loads -> servo velocity -> top platen
  double measurements_s = 0.0;  // samples, escape and overlap guards, velocity profiles
  double io_s = 0.0;            // checkpoints, partial time series, VTK snapshots
};

struct ShearLoopOptions {
  std::string dir;                     // case directory: shear.ckpt, timeseries.partial.csv, vtk/
  std::int64_t stop_after_steps = -1;  // stop (as if killed) after this many steps of this call
  const Hooks* hooks = nullptr;        // progress and fraction
  ShearTimes* times = nullptr;         // accumulated when set
};

struct ShearOutcome {
  enum class End { complete, stopped, failed } end = End::complete;
  std::string fail;        // why, when failed
  std::int64_t steps = 0;  // steps of this call
};

// Runs the shear loop from st until gamma_max, a failure or stop_after_steps. st.h.wall_s grows by this
// call's wall-clock time.
ShearOutcome run_shear(World& w, const Cell& cell, const RingShearConfig& cfg, ShearState& st,
                       const ShearLoopOptions& opt);

}  // namespace dem::ringshear
