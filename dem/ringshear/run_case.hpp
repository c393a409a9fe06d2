// One ring-shear case from one config: prepare (or reuse) the specimen, shear it, write every output.
//
// Outputs in <out_root>/<name>/<case_id>/ (all written atomically):
//   config.toml        the resolved configuration
//   status.csv         status (running | complete | failed), reason, hashes, timings, provenance
//   timeseries.csv     one row per sample_strain of gamma (columns: sample_columns(), measure.hpp)
//   metrics.csv        one row of named metrics — only written when the case completed
//   profile.csv        tangential velocity profiles across the height at output.profile_strains
//   log.txt            the case's log
//   shear.ckpt         checkpoint of the shear phase (every output.checkpoint_strain); a rerun resumes
//                      from it and ends with a timeseries.csv bitwise identical to an uninterrupted run
//   vtk/               opt-in snapshots (output.vtk_strain > 0)
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dem/ringshear/case_record.hpp"
#include "dem/ringshear/config.hpp"
#include "dem/ringshear/measure.hpp"
#include "dem/ringshear/metrics.hpp"
#include "dem/ringshear/specimen.hpp"

namespace dem::ringshear {

struct CaseOptions {
  std::string out_root = "runs";
  std::string cache_dir;  // prepared specimens; default <out_root>/specimens
  std::string case_id;    // default: case_id(cfg)
  Hooks hooks;
  // Testing aid: stop (as if killed) after this many shear steps of this process, leaving the
  // checkpoint and a "running" status. < 0: run to the end.
  std::int64_t stop_after_steps = -1;
};

struct CaseResult {
  RunStatus status = RunStatus::running;  // complete, failed or stopped once run_case returns
  std::string reason;
  std::string case_dir;
  std::vector<Sample> series;
  Metrics metrics;
  PrepReport prep;
  double dt = 0.0;
  double shear_wall_s = 0.0;
  std::int64_t shear_steps = 0;
  double us_per_particle_step = 0.0;
  bool resumed = false;
  std::int64_t particles_in_cell = 0;  // at the end: balls whose centre lies inside the cell
};

// paper_label (dem/ringshear/paper_label.hpp) of the case: RF when mu_r > 0 with a rolling model.
std::string case_id(const RingShearConfig& cfg);

CaseResult run_case(const RingShearConfig& cfg, const CaseOptions& opt);

}  // namespace dem::ringshear
