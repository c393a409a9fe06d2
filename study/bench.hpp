// `study bench`: times the shear phase of a prepared ring-shear specimen with the servo, sampling and
// checkpointing exactly as `study run` does them (the same loop, dem/ringshear/shear.hpp), and
// `study export-liggghts`: the same prepared specimen and cell for the LIGGGHTS peer deck
// (tests/peers/liggghts/).
//
// Default case: sweeps/paper.toml at the high rate (52.8 deg/s, HR-200-RF, 12880 balls). The specimen
// is prepared once and cached in <out>/specimens (the preparation cache of `study run`); every timed
// repeat starts from that cached specimen. Output: one line of key=value fields,
//   us_per_particle_step threads dt steps wall_s_per_percent_strain particles repeats case h0_mm
//   neighbours contact_forces walls gather_integrate move_walls servo measurements io other rebuilds
//   adaptive_threads steps_on_1_thread thread_switches [us_1_thread speedup] status
// (steps_on_1_thread: of the fastest repeat, the steps the thread governor ran on one thread,
// dem/thread_governor.hpp; --fixed-threads turns the governor off)
// the per-stage fields in µs per particle-step of the fastest repeat (on a shared machine noise only
// adds time). A benchmark, never a timed test.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "dem/ringshear/config.hpp"
#include "dem/ringshear/config_toml.hpp"

namespace study {

inline constexpr const char* kBenchDefaultCase = "sweeps/paper.toml";

// The bench case: `file` with `sets` on top; the default case (empty file) is sweeps/paper.toml at
// loading.shear_rate_deg_per_s = 52.8 (its other values are already HR-200-RF's).
dem::ringshear::RingShearConfig bench_config(const std::string& file, const dem::ringshear::Overrides& sets);

struct BenchOptions {
  std::string out = "runs/bench";  // specimens/ (cache) and the shear directory of the timed runs
  int threads = 0;                 // 0: OpenMP's default
  std::int64_t steps = 0;          // shear steps per timed run; 0: those of delta gamma = 0.02
  int repeats = 1;                 // fastest of R
  int compare_with = 0;            // > 0: 1 and N threads alternately
  std::function<void(const std::string&)> log;  // preparation messages
};

std::string run_bench(const dem::ringshear::RingShearConfig& cfg, const BenchOptions& opt);

// Writes the prepared specimen of cfg (from the cache <cache_dir>, prepared if missing) and its cell for
// LIGGGHTS into dir (dem/ringshear/export_liggghts.hpp); returns a one-line summary.
std::string export_liggghts(const dem::ringshear::RingShearConfig& cfg, const std::string& cache_dir,
                            const std::string& dir, const std::function<void(const std::string&)>& log);

}  // namespace study
