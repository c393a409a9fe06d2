// `study run FILE.toml [--set key=value]... [--out DIR]`
// Runs a ring-shear case file (a sweep file with axes comes with the sweep driver).
#include <omp.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "dem/ringshear/config_toml.hpp"
#include "dem/ringshear/run_case.hpp"
#include "dem/scene/toml_input.hpp"

int main(int argc, char** argv) {
  CLI::App app{"study: ring-shear cases and parameter studies"};
  app.require_subcommand(1);
  std::string file, out = "runs", cache;
  std::vector<std::string> sets;
  int threads = 0;
  bool quiet = false;
  auto* run = app.add_subcommand("run", "run a case file");
  run->add_option("file", file, "case file (TOML)")->required()->check(CLI::ExistingFile);
  run->add_option("--set", sets, "override a key: --set loading.normal_stress_kPa=500 (repeatable)");
  run->add_option("--out", out, "output root (default runs): results in OUT/<name>/<case-id>/");
  run->add_option("--cache", cache, "prepared-specimen cache (default OUT/specimens)");
  run->add_option("--threads", threads, "OpenMP threads (default OMP_NUM_THREADS or all cores)");
  run->add_flag("--quiet", quiet, "no progress lines");
  std::string show_file;
  std::vector<std::string> show_sets;
  auto* show = app.add_subcommand("config", "print the resolved configuration of a case file (every key, defaults filled in)");
  show->add_option("file", show_file, "case file (TOML)")->required()->check(CLI::ExistingFile);
  show->add_option("--set", show_sets, "override a key (repeatable)");
  CLI11_PARSE(app, argc, argv);
  if (*show) {
    try {
      std::fputs(dem::ringshear::to_toml(dem::ringshear::read_config(show_file, dem::ringshear::parse_overrides(show_sets))).c_str(), stdout);
      return 0;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "error: %s\n", e.what());
      return 2;
    }
  }
  if (threads > 0) omp_set_num_threads(threads);

  try {
    const auto cfg = dem::ringshear::read_config(file, dem::ringshear::parse_overrides(sets));
    dem::ringshear::CaseOptions opt;
    opt.out_root = out;
    opt.cache_dir = cache;
    const bool tty = isatty(STDERR_FILENO);
    opt.hooks.log = [&](const std::string& s) {
      if (tty) std::fprintf(stderr, "\r\033[K");
      std::fprintf(stderr, "%s\n", s.c_str());
    };
    if (!quiet)
      opt.hooks.progress = [&](const std::string& s) {
        if (tty) {
          std::fprintf(stderr, "\r\033[K%s", s.c_str());
        } else {
          std::fprintf(stderr, "%s\n", s.c_str());
        }
      };
    const auto r = dem::ringshear::run_case(cfg, opt);
    if (r.status != "complete") {
      std::fprintf(stderr, "case %s %s: %s\n", r.case_dir.c_str(), r.status.c_str(), r.reason.c_str());
      return 1;
    }
    std::printf("case %s complete: %s\n", r.case_dir.c_str(), r.resumed ? "(resumed)" : "");
    for (const char* k : {"peak_q_kPa", "residual_q_kPa", "peak_tau_kPa", "residual_tau_kPa", "final_vol_strain"})
      std::printf("  %s = %.6g\n", k, r.metrics.get(k));
    return 0;
  } catch (const dem::input::InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
