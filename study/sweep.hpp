// Sweep files: a base case file plus axes over any config key.
//
//   [sweep]
//   name = "rate_sweep"               # study name (default: the file's stem)
//   base = "paper.toml"               # the case file every case starts from (relative to this file)
//   mode = "grid"                     # "grid": every combination of the axes; "zip": the i-th values
//   together replicates = 1                    # > 1: each case again with case.seed = base seed + k
//   [sweep.set]                       # values applied to every case
//   "output.sample_strain" = 0.002
//   [sweep.axes]                      # full config key = list of values
//   "loading.shear_rate_deg_per_s" = [5.28, 52.8]
//   "loading.normal_stress_kPa" = [200, 500]
//   [[sweep.case]]                    # explicit cases (instead of, or besides, the axes)
//   id = "dense"                      # optional
//   set = { "specimen.cloud_solid_fraction" = 0.3 }
//   [[sweep.variant]]                 # controlled experiments: every axis combination again with
//   id = "slip"                       #   these keys changed (case id HR-200.slip); the plain cases
//   set = { "contact.dashpot_mode" = "slip" }  # are variant "base" (the summary's "variant" column)
//   where = { "contact.ball_ball.mu_r" = 0.35 } # optional: only the combinations with these values
//
// A file without a [sweep] table is a single case. Every case is resolved (read_config) while the plan
// is made, so a typo in an axis key or a bad value fails before anything runs.
#pragma once

#include <string>
#include <vector>

#include "dem/ringshear/config.hpp"
#include "dem/ringshear/config_toml.hpp"

namespace study {

// The pseudo-axis of a study with [[sweep.variant]]s: "base" or the variant's id.
inline constexpr const char* kVariantAxis = "variant";

struct Case {
  std::string id;                       // paper nomenclature (LR-200-RF) or built from the axis values
  dem::ringshear::Overrides overrides;  // sweep.set, then the axis values, then the command line
  std::vector<std::pair<std::string, std::string>> axis_values;  // key -> value text, for the summary
  dem::ringshear::RingShearConfig config;                        // resolved
  std::string config_hash;
  std::string specimen_key;
};

struct Plan {
  std::string name;
  std::string sweep_file;
  std::string base_file;
  std::vector<std::string> axes;  // axis keys in order (plus "case.seed" with replicates)
  std::vector<Case> cases;
};

// Throws common::InputError (file, line, key) on any bad input.
Plan make_plan(const std::string& path, const dem::ringshear::Overrides& cli = {});

// Human-readable plan (`study run --dry-run`).
std::string describe(const Plan& p);

}  // namespace study
