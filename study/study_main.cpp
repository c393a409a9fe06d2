// study: ring-shear cases and parameter studies.
//   study run FILE.toml [--set key=value]... [--dry-run] [--jobs J] [--threads T] [--out DIR]
//   study report runs/<study> [--report-dir DIR]
//   study config FILE.toml [--set key=value]...
//   study bench [CASE.toml] [--threads N] [--steps K] [--repeats R] [--compare-with N] [--fixed-threads]
//               (study/bench.hpp)
//   study export-liggghts [CASE.toml] --out DIR (the LIGGGHTS peer deck, tests/peers/liggghts/)
// A FILE with a [sweep] table is a study (see study/sweep.hpp); without, a single case.
#include <omp.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <mutex>

#include "dem/common/csv.hpp"
#include "dem/common/names.hpp"
#include "dem/common/toml_input.hpp"
#include "dem/ringshear/config_toml.hpp"
#include "dem/ringshear/plausibility.hpp"
#include "dem/thread_governor.hpp"
#include "dem/tools/cli_checks.hpp"
#include "study/bench.hpp"
#include "study/housekeeping.hpp"
#include "study/report.hpp"
#include "study/runner.hpp"
#include "study/sweep.hpp"

#ifdef RINGSHEAR_HAVE_MPI
#include <mpi.h>
#endif

namespace {

int rank_of_world() {
#ifdef RINGSHEAR_HAVE_MPI
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (initialized) {
    int r = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &r);
    return r;
  }
#endif
  return 0;
}

int report(const std::string& study_dir, const std::string& report_dir, const std::string& noise_from) {
  // the study's own name (study.csv), so that a copy of its results elsewhere (reports/<name>/data)
  // rebuilds the same report; else the folder's name
  std::string name;
  if (std::filesystem::exists(study_dir + "/study.csv"))
    name = common::read_key_values(study_dir + "/study.csv").get("name");
  if (name.empty()) name = std::filesystem::path(study_dir).lexically_normal().filename().string();
  if (name.empty())
    name = std::filesystem::path(study_dir).lexically_normal().parent_path().filename().string();
  if (const std::string why = common::name_problem(name); !why.empty())
    throw common::InputError(study_dir, 0, "", "the study folder's name \"" + name + "\" " + why);
  std::filesystem::create_directories(report_dir);
  const std::string path = report_dir + "/" + name + ".md";
  std::string warnings;
  study::ReportOptions options;
  options.noise_from = noise_from;
  study::write_study_report(study_dir, path, options, &warnings);
  if (!warnings.empty()) std::fprintf(stderr, "%s", warnings.c_str());
  std::printf("report: %s\n", path.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"study: ring-shear cases and parameter studies"};
  app.require_subcommand(1);

  std::string file, report_dir = "reports";
  std::vector<std::string> sets;
  study::RunOptions ro;
  bool dry = false, no_report = false;
  auto* run = app.add_subcommand("run", "run a case file or a sweep file");
  run->add_option("file", file, "case or sweep file (TOML)")->required()->check(cli_checks::existing_file());
  run->add_option("--set", sets,
                  "override a key in every case: --set loading.normal_stress_kPa=500 (repeatable)");
  run->add_option("--out", ro.out_root, "output root (default runs): results in OUT/<study>/<case-id>/")
      ->check(cli_checks::non_empty_path());
  run->add_option("--cache", ro.cache_dir, "prepared-specimen cache (default OUT/specimens)")
      ->check(cli_checks::non_empty_path());
  run->add_option("--jobs", ro.jobs,
                  "cases at a time (default: fill the cores, or OMP_NUM_THREADS of them if set)")
      ->check(cli_checks::at_least(1));
  run->add_option("--threads", ro.threads, "OpenMP threads per case (default: cores / jobs)")
      ->check(cli_checks::at_least(1));
  run->add_option("--report-dir", report_dir, "where a sweep's report goes (default reports)")
      ->check(cli_checks::non_empty_path());
  run->add_flag("--no-report", no_report, "do not write the report of a sweep");
  run->add_flag("--dry-run", dry, "print the plan and stop");
  run->add_flag("--quiet", ro.quiet, "no progress lines");
  bool fixed_threads = false;
  const char* fixed_help =
      "always use all the threads; default: each case times its steps and runs on fewer threads while that "
      "is faster, e.g. beside another busy process (results are the same bits either way; "
      "dem/thread_governor.hpp)";
  run->add_flag("--fixed-threads", fixed_threads, fixed_help);

  std::string study_dir;
  auto* rep = app.add_subcommand("report", "rebuild a study's report from its results alone");
  rep->add_option("dir", study_dir, "study directory, e.g. runs/quick")
      ->required()
      ->check(CLI::ExistingDirectory);
  rep->add_option("--report-dir", report_dir, "where the report goes (default reports)")
      ->check(cli_checks::non_empty_path());
  std::string noise_from;
  rep->add_option("--noise-from", noise_from,
                  "a study of replicates (e.g. reports/rate_sweep_sector/data) whose seed-to-seed noise the "
                  "trend verdicts use when every case here has one seed")
      ->check(CLI::ExistingDirectory);

  std::string show_file;
  std::vector<std::string> show_sets;
  auto* show = app.add_subcommand(
      "config", "print the resolved configuration of a case file (every key, defaults filled in)");
  show->add_option("file", show_file, "case file (TOML)")->required()->check(cli_checks::existing_file());
  show->add_option("--set", show_sets, "override a key (repeatable)");

  std::string bench_file;
  std::vector<std::string> bench_sets;
  study::BenchOptions bo;
  auto* bench = app.add_subcommand("bench", "time the shear phase of a prepared specimen (study/bench.hpp)");
  bench->add_option("case", bench_file, "case file (default sweeps/paper.toml at 52.8 deg/s)")
      ->check(cli_checks::existing_file());
  bench->add_option("--set", bench_sets, "override a key (repeatable)");
  bench->add_option("--out", bo.out, "specimen cache and shear directory (default runs/bench)")
      ->check(cli_checks::non_empty_path());
  bench->add_option("--threads", bo.threads, "OpenMP threads (default: OpenMP's)")
      ->check(cli_checks::at_least(1));
  bench->add_option("--steps", bo.steps, "shear steps per timed run (default: those of gamma 0.02)")
      ->check(cli_checks::at_least(1));
  bench->add_option("--repeats", bo.repeats, "timed runs; the fastest is reported (default 1)")
      ->check(cli_checks::at_least(1));
  bench->add_option("--compare-with", bo.compare_with, "time 1 and N threads alternately")
      ->check(cli_checks::at_least(1));
  bench->add_flag("--fixed-threads", fixed_threads, fixed_help);

  std::string export_file, export_dir, export_cache = "runs/bench/specimens";
  std::vector<std::string> export_sets;
  auto* exp = app.add_subcommand(
      "export-liggghts", "write the prepared specimen and the cell for LIGGGHTS (tests/peers/liggghts)");
  exp->add_option("case", export_file, "case file (default sweeps/paper.toml at 52.8 deg/s)")
      ->check(cli_checks::existing_file());
  exp->add_option("--set", export_sets, "override a key (repeatable)");
  exp->add_option("--out", export_dir, "output directory")->required()->check(cli_checks::non_empty_path());
  exp->add_option("--cache", export_cache, "prepared-specimen cache (default runs/bench/specimens)")
      ->check(cli_checks::non_empty_path());
  CLI11_PARSE(app, argc, argv);
  dem::ThreadGovernor::set_default_adaptive(!fixed_threads);

  try {
    if (*show) {
      if (const std::string why = dem::ringshear::empty_case_file_problem(show_file); !why.empty())
        throw common::InputError(show_file, 0, "", why);
      std::fputs(dem::ringshear::to_toml(
                     dem::ringshear::read_config(show_file, dem::ringshear::parse_overrides(show_sets)))
                     .c_str(),
                 stdout);
      return 0;
    }
    if (*rep) return report(study_dir, report_dir, noise_from);
    const auto to_stderr = [](const std::string& s) { std::fprintf(stderr, "%s\n", s.c_str()); };
    if (*bench) {
      bo.log = to_stderr;
      const auto cfg = study::bench_config(bench_file, dem::ringshear::parse_overrides(bench_sets));
      const std::string line = study::run_bench(cfg, bo);
      std::printf("%s\n", line.c_str());
      return line.find("status=ok") != std::string::npos ? 0 : 1;
    }
    if (*exp) {
      const auto cfg = study::bench_config(export_file, dem::ringshear::parse_overrides(export_sets));
      std::printf("%s\n", study::export_liggghts(cfg, export_cache, export_dir, to_stderr).c_str());
      return 0;
    }

    const study::Plan plan = study::make_plan(file, dem::ringshear::parse_overrides(sets));
    if (dry) {
      std::fputs(study::describe(plan).c_str(), stdout);
      return 0;
    }
#ifdef RINGSHEAR_HAVE_MPI
    const bool mpi = study::launched_by_mpirun();
    if (mpi) MPI_Init(&argc, &argv);
#else
    const bool mpi = false;
    if (study::launched_by_mpirun())
      std::fprintf(stderr, "warning: built without MPI; running everything in this process\n");
#endif
    const bool tty = isatty(STDERR_FILENO);
    std::mutex out;
    ro.log = [&](const std::string& s) {
      std::lock_guard<std::mutex> lock(out);
      if (tty) std::fprintf(stderr, "\r\033[K");
      std::fprintf(stderr, "%s\n", s.c_str());
    };
    ro.status = [&](const std::string& s) {
      std::lock_guard<std::mutex> lock(out);
      if (tty) {
        std::fprintf(stderr, "\r\033[K%s", s.c_str());
      } else {
        std::fprintf(stderr, "%s\n", s.c_str());
      }
    };
    const auto o = mpi ? study::run_study_mpi(plan, ro) : study::run_study(plan, ro);
    const int rank = rank_of_world();
#ifdef RINGSHEAR_HAVE_MPI
    if (mpi) MPI_Finalize();
#endif
    if (rank != 0) return 0;
    std::printf("study %s: %d case(s): %d complete (%d cached), %d failed; table %s\n", plan.name.c_str(),
                o.cases, o.complete, o.cached, o.failed, o.summary_csv.c_str());
    const bool is_sweep = plan.sweep_file != plan.base_file;
    if (is_sweep && !no_report) report(o.study_dir, report_dir, "");
    return o.failed > 0 ? 1 : 0;
  } catch (const common::InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const study::FolderInUse& e) {
    std::fprintf(stderr, "error: %s\n", common::printable(e.what()).c_str());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", common::printable(e.what()).c_str());
    return 1;
  }
}
