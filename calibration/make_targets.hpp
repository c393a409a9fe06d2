// `calibrate targets`: a targets file from a finished study (this project's own simulations), for
// synthetic recovery tests and until measured or digitised values exist. sigma = max(rel |value|, floor)
// with floor 1 kPa for *_kPa metrics and 5e-4 for strains unless given.
#pragma once

#include <string>
#include <vector>

namespace calib {

struct MakeTargetsOptions {
  std::string study_dir;
  std::vector<std::string> metrics{"peak_q_kPa", "residual_q_kPa"};
  double sigma_rel = 0.05;
  std::vector<std::pair<std::string, double>> sigma_floor;  // metric -> floor (overrides the default)
  std::string only;     // keep only cases whose label contains this text (e.g. "HR"); empty: all
  std::string command;  // the command line, recorded in the file's header
};

// The CSV text (header comment with provenance, then one row per case and metric). Throws
// std::runtime_error when the study has no finished case or a metric is unknown.
std::string make_targets(const MakeTargetsOptions& o);

}  // namespace calib
