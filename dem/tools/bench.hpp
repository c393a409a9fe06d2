// `dem bench`: the engine's performance number. A dense random packing of 12880 spheres of 3 mm with
// the paper's Table 1 parameters in a box of six plane walls, compressed by the walls moving inwards
// (confining motion); K timed steps (R times: the fastest counts; the walls reverse between repeats so
// that the packing stays as dense); one line of results.
#pragma once

#include <cstdint>
#include <string>

namespace dem::tools {

struct BenchOptions {
  std::int64_t particles = 12880;
  std::int64_t steps = 2000;         // timed steps
  std::int64_t settle_steps = 3000;  // untimed preparation steps
  double skin_factor = 0.0;          // skin / radius; 0 = engine default
  std::uint64_t seed = 1;
  int repeats = 1;       // timed runs of `steps` steps; the line reports the fastest (noise only adds time)
  int compare_with = 0;  // > 0: every repeat times 1 thread and then this many on the same packing, and the
                         // line adds both minima and their ratio (speedup=)
};

// Returns the result line ("us_per_particle_step=... threads=... ...").
std::string run_bench(const BenchOptions& opt);

}  // namespace dem::tools
