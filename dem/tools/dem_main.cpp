// `dem scene FILE.toml [--out DIR]`  run a verification scene, print its measures
// `dem bench [--steps K] [--threads N]`  the engine benchmark (one line of numbers)
#include <omp.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "dem/common/names.hpp"
#include "dem/common/toml_input.hpp"
#include "dem/scene/scene.hpp"
#include "dem/tools/bench.hpp"
#include "dem/tools/cli_checks.hpp"

int main(int argc, char** argv) {
  CLI::App app{"dem: the ringshear DEM engine's command line (verification scenes, benchmark)"};
  app.require_subcommand(1);

  std::string scene_file, out_dir;
  auto* scene = app.add_subcommand("scene", "run a verification scene described in TOML");
  scene->add_option("file", scene_file, "scene file (see tests/verification/README.md)")
      ->required()
      ->check(cli_checks::existing_file());
  scene->add_option("--out", out_dir, "output directory (default runs/scenes/<scene name>)")
      ->check(cli_checks::non_empty_path());

  dem::tools::BenchOptions bo;
  int threads = 0;
  auto* bench = app.add_subcommand("bench", "time the engine on a dense packing of 12880 spheres");
  bench->add_option("--steps", bo.steps, "timed steps")->check(cli_checks::at_least(1));
  bench->add_option("--settle-steps", bo.settle_steps, "untimed preparation steps")
      ->check(cli_checks::at_least(0));
  bench->add_option("--particles", bo.particles, "number of particles")->check(cli_checks::at_least(1));
  bench->add_option("--skin", bo.skin_factor, "Verlet skin / radius (0 = default 0.3)")
      ->check(cli_checks::non_negative());
  bench->add_option("--threads", threads, "OpenMP threads (default: OMP_NUM_THREADS or all cores)")
      ->check(cli_checks::at_least(1));
  bench->add_option("--repeats", bo.repeats, "timed runs; the fastest is reported (default 1)")
      ->check(cli_checks::at_least(1));
  bench
      ->add_option("--compare-with", bo.compare_with,
                   "time 1 thread and this many threads alternately on the same packing; adds speedup=")
      ->check(cli_checks::at_least(1));

  CLI11_PARSE(app, argc, argv);
  if (threads > 0) omp_set_num_threads(threads);
  try {
    if (*scene) {
      const auto s = dem::scene::load_scene(scene_file);
      const std::string dir = out_dir.empty() ? "runs/scenes/" + s.name : out_dir;
      const auto r = dem::scene::run_scene(s);
      dem::scene::write_outputs(s, r, dir);
      std::printf("scene=%s steps=%lld dt_s=%.6e status=%s contact_time_s=%.6e max_overlap_m=%.6e",
                  s.name.c_str(), static_cast<long long>(r.steps), s.world.dt,
                  r.status == dem::StepStatus::ok ? "ok" : "non_finite",
                  r.first_contact_time >= 0 ? r.contact_duration() : 0.0, r.max_overlap);
      for (const auto& [k, v] : r.measured) std::printf(" %s=%.6f", k.c_str(), v);
      std::printf("\noutputs in %s\n", dir.c_str());
      return r.status == dem::StepStatus::ok ? 0 : 3;
    }
    if (*bench) {
      std::cout << dem::tools::run_bench(bo) << std::endl;
      return 0;
    }
  } catch (const std::exception& e) {
    std::cerr << "error: " << common::printable(e.what()) << "\n";
    return 2;
  }
  return 0;
}
