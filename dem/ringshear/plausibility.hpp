// What a case will cost, estimated before anything runs, and the checks that refuse the absurd (limits
// in dem/common/work_limits.hpp): timesteps and particle-steps of preparation and shear, the number of
// checkpoints, time-series rows and VTK snapshots, and a normal stress the contacts cannot carry.
#pragma once

#include <string>

#include "dem/ringshear/config.hpp"

namespace dem::ringshear {

struct WorkEstimate {
  double dt = 0;           // [s] the timestep the case will use
  double h0 = 0;           // [m] estimated specimen height at the start of shear
  double prep_steps = 0;   // upper bound: every preparation phase to its max time
  double shear_steps = 0;  // gamma_max h0 / (R_m omega dt)
  double particles = 0;
  double steps() const { return prep_steps + shear_steps; }
  double particle_steps() const { return steps() * particles; }
  std::string describe() const;  // "dt 1.5e-06 s, 1.2e+06 preparation + 6.1e+05 shear steps x 12880 balls"
};

WorkEstimate estimate_work(const RingShearConfig& c);

// "" when the case is plausible; otherwise the reason (with the estimate) and the offending key.
std::string plausibility_check(const RingShearConfig& c, std::string& key);

// An empty or comments-only case file would silently run the full-scale default (12880 balls, hours):
// "" when the file sets at least one key, otherwise the reason.
std::string empty_case_file_problem(const std::string& path);

}  // namespace dem::ringshear
