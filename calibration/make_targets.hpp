// `calibrate targets`: a targets file from a finished study (this project's own simulations), for
// synthetic recovery tests and until measured or digitised values exist. One row per case (normal
// stress, rate, specimen) and metric: the value is the mean over the study's replicates of that case
// (packings that differ only in case.seed). sigma is either assumed, max(rel |value|, floor), or
// measured (sigma_from set): the sample standard deviation of the metric over the replicates of the
// same case in that study (>= 2 complete ones needed), i.e. the noise of one packing, floored.
// Floors: 1 kPa for *_kPa metrics and 5e-4 for the others unless given.
#pragma once

#include <string>
#include <vector>

namespace calib {

struct MakeTargetsOptions {
  std::string study_dir;
  std::vector<std::string> metrics{"peak_q_kPa", "residual_q_kPa"};
  double sigma_rel = 0.05;
  std::string sigma_from;  // a study directory with replicates: sigma = their seed-to-seed sd (see above)
  std::vector<std::pair<std::string, double>> sigma_floor;  // metric -> floor (overrides the default)
  std::string only;     // keep only cases whose label contains this text (e.g. "HR"); empty: all
  std::string command;  // the command line, recorded in the file's header
};

// The CSV text (header comment with provenance, then one row per case and metric). Throws
// std::runtime_error when the study has no finished case or a metric is unknown.
std::string make_targets(const MakeTargetsOptions& o);

}  // namespace calib
