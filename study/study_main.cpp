// study: ring-shear cases and parameter studies.
//   study run FILE.toml [--set key=value]... [--dry-run] [--jobs J] [--threads T] [--out DIR]
//   study report runs/<study> [--report-dir DIR]
//   study config FILE.toml [--set key=value]...
// A FILE with a [sweep] table is a study (see study/sweep.hpp); without, a single case.
#include <omp.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <mutex>

#include "dem/common/names.hpp"
#include "dem/common/toml_input.hpp"
#include "dem/ringshear/config_toml.hpp"
#include "dem/ringshear/plausibility.hpp"
#include "dem/tools/cli_checks.hpp"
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

int report(const std::string& study_dir, const std::string& report_dir) {
  std::string name = std::filesystem::path(study_dir).lexically_normal().filename().string();
  if (name.empty())
    name = std::filesystem::path(study_dir).lexically_normal().parent_path().filename().string();
  if (const std::string why = common::name_problem(name); !why.empty())
    throw common::InputError(study_dir, 0, "", "the study folder's name \"" + name + "\" " + why);
  std::filesystem::create_directories(report_dir);
  const std::string path = report_dir + "/" + name + ".md";
  std::string warnings;
  study::write_study_report(study_dir, path, &warnings);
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
  run->add_option("--jobs", ro.jobs, "cases at a time (default: fill the cores)")
      ->check(cli_checks::at_least(1));
  run->add_option("--threads", ro.threads, "OpenMP threads per case (default: cores / jobs)")
      ->check(cli_checks::at_least(1));
  run->add_option("--report-dir", report_dir, "where a sweep's report goes (default reports)")
      ->check(cli_checks::non_empty_path());
  run->add_flag("--no-report", no_report, "do not write the report of a sweep");
  run->add_flag("--dry-run", dry, "print the plan and stop");
  run->add_flag("--quiet", ro.quiet, "no progress lines");

  std::string study_dir;
  auto* rep = app.add_subcommand("report", "rebuild a study's report from its results alone");
  rep->add_option("dir", study_dir, "study directory, e.g. runs/quick")
      ->required()
      ->check(CLI::ExistingDirectory);
  rep->add_option("--report-dir", report_dir, "where the report goes (default reports)")
      ->check(cli_checks::non_empty_path());

  std::string show_file;
  std::vector<std::string> show_sets;
  auto* show = app.add_subcommand(
      "config", "print the resolved configuration of a case file (every key, defaults filled in)");
  show->add_option("file", show_file, "case file (TOML)")->required()->check(cli_checks::existing_file());
  show->add_option("--set", show_sets, "override a key (repeatable)");
  CLI11_PARSE(app, argc, argv);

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
    if (*rep) return report(study_dir, report_dir);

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
    if (is_sweep && !no_report) report(o.study_dir, report_dir);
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
