// What a calibration is: targets, a base case file, free parameters with bounds, the optimiser and
// the sensitivity analysis. From the command line (calibrate --target ... --free key=lo:hi) and/or a
// calibration TOML file (calibrate --config FILE):
//
//   [calibration]
//   targets = "../targets/quick.csv"      # paths relative to this file
//   base = "quick_base.toml"
//   algorithm = "surrogate"               # the default; or one of calib::algorithm_names() (NLopt)
//   initial_points = 10                   # surrogate: design size (default max(5 n, 6))
//   batch = 2                             # surrogate: infill points per round (default 1)
//   ei_stop = 1.0                         # surrogate: stop when EI < ei_stop x noise sd of J
//   max_evaluations = 40
//   xtol = 0.01                           # stop when steps are below this fraction of every range
//   initial_step = 0.25                   # first step, as a fraction of every range
//   sensitivity = "local"                 # local | morris | none
//   cases = ["HR-200-SP", "HR-200-RF"]   # fit these target cases only (default: all)
//   [calibration.set]                     # applied to every case
//   "loading.shear_strain_max" = 0.1
//   check_correct = true                  # with [calibration.check] and the surrogate: space mapping
//   [calibration.check]                   # optional: the best point simulated again with these on top
//   "cell.sector_deg" = 360.0             #   (e.g. the full ring after a search in a sector)
//   [[calibration.free]]
//   key = "contact.ball_ball.mu"
//   lo = 0.2
//   hi = 1.0
//   start = 0.3                           # optional (default: the base value, or mid-range)
//
// Command-line values override the file's.
#pragma once

#include <array>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "calibration/optimizer.hpp"
#include "calibration/surrogate.hpp"
#include "dem/ringshear/config_toml.hpp"

namespace calib {

// What every parameter set shares (common random numbers, see objective.hpp), and the sensitivity
// analysis at the optimum: closed sets, one name table each (the file's and the command line's words).
enum class Packing { deposit, specimen, own };
inline constexpr std::array<std::pair<std::string_view, Packing>, 3> kPackingNames{{
    {"deposit", Packing::deposit},
    {"specimen", Packing::specimen},
    {"own", Packing::own},
}};
enum class Sensitivity { local, morris, none };
inline constexpr std::array<std::pair<std::string_view, Sensitivity>, 3> kSensitivityNames{{
    {"local", Sensitivity::local},
    {"morris", Sensitivity::morris},
    {"none", Sensitivity::none},
}};
std::string to_string(Packing p);
std::string to_string(Sensitivity s);
// The value named `name`; throws common::InputError(origin, line, key "packing" / "sensitivity",
// "'<name>' is not one of ...") otherwise.
Packing packing_named(const std::string& name, const std::string& origin, int line = 0);
Sensitivity sensitivity_named(const std::string& name, const std::string& origin, int line = 0);

struct FreeParam {
  std::string key;  // full config key, e.g. contact.ball_ball.mu
  double lo = 0, hi = 1;
  double start = 0;  // NaN until resolved (base value clipped into the bounds, or mid-range)
  bool start_given = false;
  // The known answer of a synthetic recovery (targets made by the model at these values; NaN: unknown).
  // Only reported: the report says whether the best point lies within 2 standard errors of it.
  double truth = std::numeric_limits<double>::quiet_NaN();
  std::string origin;  // where it was given (for errors)
  int line = 0;
  std::string name() const;  // short name for tables: "mu", "mu_r", "ball_wall.mu", or the key's last part
  bool is_rolling() const;   // a mu_r key: does not apply to SP specimens
};

// "key=lo:hi" or "key=lo:hi:start". Throws common::InputError.
FreeParam parse_free(const std::string& arg, const std::string& origin = "command line --free", int line = 0);

struct Settings {
  std::string targets_file;
  // Another targets file of the same cases (e.g. the same model in another cell), shown beside the targets
  // in the report's fit section: how far the two disagree, in the targets' sigma. Not fitted.
  std::string reference_targets_file;
  std::string base_file = "sweeps/paper.toml";
  std::string config_file;  // the calibration TOML, if any
  std::vector<FreeParam> free;
  dem::ringshear::Overrides set;
  // The check (optional, empty: none): after the search, the best point is simulated once more with these
  // overrides on top of `set`, on the same packings (seed offsets) as the best point, and its J and
  // metrics are reported beside the search's. For a search in an angular sector, the full ring
  // (cell.sector_deg = 360) confirms the optimum in the geometry the targets were made in.
  dem::ringshear::Overrides check_set;
  // Space mapping (needs check_set and the surrogate): the check's bias at the best point is removed from the
  // targets, the surrogate refitted without a new simulation, and its optimum simulated under check_set is
  // the answer (calibrate.cpp, surrogate.hpp space_mapped_targets).
  bool check_correct = false;
  std::string check_correct_origin = "command line --check-correct";  // where it was set (for errors)
  int check_correct_line = 0;
  // in unit coordinates: every parameter scaled to [0, 1] over its bounds. The default algorithm is the
  // surrogate: on the same targets across packings it recovers the truth where BOBYQA, the default before,
  // does not (reports/calibration-algorithms.md)
  OptimizerOptions optimizer = [] {
    OptimizerOptions o;
    o.algorithm = "surrogate";
    return o;
  }();
  // algorithm "surrogate" (calibration/surrogate.hpp): design size (0: max(5 n, 6)), infill points per
  // round, stop when the expected improvement of J falls below ei_stop x the noise sd of J; the budget is
  // optimizer.max_evaluations (design + infill)
  SurrogateOptions surrogate;
  double xtol = 0.01;          // fraction of each range
  double initial_step = 0.25;  // fraction of each range
  // What every parameter set shares (common random numbers, see objective.hpp): "specimen" (the default,
  // as issue #5 asks: the whole prepared specimen, made at the base friction; the trial friction takes over
  // when shear starts), "deposit" (only the deposited bed; each set lowers the platen, equilibrates and
  // consolidates at its own friction, as the paper's protocol does, but the objective is then nearly as
  // noisy as with fresh packings) or "own" (nothing shared: each set prepares from the cloud).
  Packing packing = Packing::specimen;
  Sensitivity sensitivity = Sensitivity::local;
  int replicates = 3;  // packings (seeds) at the optimum for the noise of each metric, >= 2
  // packings every evaluation averages its metrics over (>= 1): packing j of an evaluation at seed offset o
  // has case.seed = base seed + o * packings + j, so that the replicates (offsets 1, 2, ...) use other
  // packings; 1 is the plain single-packing evaluation (case.seed = base seed + o)
  int packings = 1;
  double fd_step = 0.1;  // central-difference step, fraction of each range
  int restarts = 2;      // local restarts when a central-difference point beats the optimum
  int morris_trajectories = 10;
  int morris_levels = 4;
  // The target cases fitted, by label (HR-200-RF; empty: every case of the targets file). The others are
  // left out of J and listed in the report: e.g. the low-rate cases, which cost ten times the steps and
  // say little about friction that the high-rate ones do not (the rate moves peak q by about 1 %).
  std::vector<std::string> cases;
  std::string cases_origin;  // where `cases` was given (for errors)
  int cases_line = 0;
  std::string name;     // calibration name (default: the targets file's stem)
  std::string out_dir;  // default runs/calibration-<name>
  std::string report_dir = "reports";
};

// The free parameters when none are given: mu in [0.2, 1] and mu_r in [0, 0.7] (ball-ball).
std::vector<FreeParam> default_free();

// Reads a calibration TOML into s (values already in s are replaced by the file's). Throws InputError.
void read_settings_file(const std::string& path, Settings& s);

// Checks and completes: defaults, the name, bounds, starts inside the bounds, duplicate keys, keys that
// are not config keys. Throws InputError.
void finish_settings(Settings& s);

}  // namespace calib
