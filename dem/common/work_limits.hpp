// Limits on the work one input may ask for, checked before anything runs: an absurd value (a density of
// 1e-30 giving a timestep of 1e-23 s, a cloud of 1e9 balls, a 1e7-case grid) is refused with the
// estimate, instead of hanging or running out of memory hours later. The limits are far above every
// real use (the paper's full-scale low-rate case is ~1.8 M steps x 12880 balls, about 2.4e10
// particle-steps); a researcher who needs more raises them all by a factor with the environment
// variable RINGSHEAR_WORK_LIMIT (e.g. RINGSHEAR_WORK_LIMIT=100). The variable changes no result and no
// configuration hash.
#pragma once

#include <string>

namespace common {

struct WorkLimits {
  double steps = 1e9;            // timesteps of one case or scene
  double particle_steps = 1e13;  // timesteps x particles of one case or scene (~ weeks of CPU)
  double cases = 20000;          // cases of one study plan
  double scene_particles = 1e7;  // particles of one scene (lattices and clouds)
  double cloud_particles = 2e5;  // particles of one random scene cloud (placement is quadratic)
  double checkpoints = 2000;     // shear checkpoints of one case
  double samples = 1e6;          // time-series rows of one case
  double snapshots = 10000;      // VTK snapshots of one case
};

// The limits scaled by RINGSHEAR_WORK_LIMIT (default 1). A value that is not a positive number is an
// error (std::runtime_error).
WorkLimits work_limits();

// " (limit L; RINGSHEAR_WORK_LIMIT=<factor> raises every work limit)" for the end of an error message.
std::string limit_note(double limit);

// %.3g of a count or time, for messages.
std::string g3(double v);

}  // namespace common
