// calibrate: fit contact parameters to target peak/residual strengths (issue #5).
//   calibrate --target targets/quick.csv [--base sweeps/quick_base.toml] [--free key=lo:hi[:start]]...
//             [--config calib.toml] [--algorithm bobyqa] [--max-evals N] [--sensitivity local|morris|none]
//   calibrate targets --study runs/quick --out targets/quick.csv [--metrics peak_q_kPa,residual_q_kPa]
//   calibrate report runs/calibration-quick
// Results in runs/calibration-<targets>/ (evaluations.csv and the result tables), the report in
// reports/calibration-<targets>.md.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <optional>

#include "calibration/calibrate.hpp"
#include "calibration/compare.hpp"
#include "calibration/make_targets.hpp"
#include "calibration/report.hpp"
#include "dem/common/csv.hpp"
#include "dem/common/files.hpp"
#include "dem/common/names.hpp"
#include "dem/common/toml_input.hpp"
#include "dem/ringshear/plausibility.hpp"
#include "dem/ringshear/provenance.hpp"
#include "dem/tools/cli_checks.hpp"
#include "study/housekeeping.hpp"

#ifdef RINGSHEAR_HAVE_MPI
#include <mpi.h>
#endif

using common::csv_cell;

int main(int argc, char** argv) {
  CLI::App app{"calibrate: fit ring-shear contact parameters to target strengths (NLopt)"};
  std::string command;
  for (int i = 0; i < argc; ++i) command += (i ? " " : "") + std::string(i ? argv[i] : "calibrate");

  calib::Settings s;
  std::string targets, base, config;
  std::vector<std::string> frees, sets, check_sets;
  std::string algorithm, sensitivity;
  int max_evals = 0, starts = 0, replicates = 0, trajectories = 0, restarts = -1, initial_points = 0,
      batch = 0;
  double max_seconds = -1, xtol = -1, step = -1, fd = -1, ei_stop = -1;
  bool dry = false, quiet = false;
  std::string packing;
  std::vector<std::string> cases;
  study::RunOptions ro;
  app.add_option("--target", targets, "targets CSV (format: targets/README.md)")
      ->check(cli_checks::existing_file());
  std::string reference_targets;
  app.add_option(
         "--reference-targets", reference_targets,
         "another targets file of the same cases, compared with the targets in the report (not fitted)")
      ->check(cli_checks::existing_file());
  app.add_option("--base", base, "base case file (default sweeps/paper.toml)")
      ->check(cli_checks::existing_file());
  app.add_option("--config", config, "calibration TOML (see calibration/setup.hpp); flags override it")
      ->check(cli_checks::existing_file());
  app.add_option(
      "--free", frees,
      "free parameter key=lo:hi[:start] (repeatable; default mu=0.2:1.0 and mu_r=0:0.7 ball-ball)");
  app.add_option("--set", sets, "override a config key in every case (repeatable)");
  app.add_option("--check-set", check_sets,
                 "simulate the best point again with this override on top, on its own packings, and report "
                 "it beside the fit (repeatable; e.g. --check-set cell.sector_deg=360 after a search in a "
                 "sector)");
  bool check_correct = false;
  app.add_flag(
      "--check-correct", check_correct,
      "space mapping: remove the check's bias at the best point from the targets, refit the surrogate "
      "(no simulation) and simulate its optimum under the check settings: the answer (needs "
      "--check-set and the surrogate)");
  app.add_option("--algorithm", algorithm,
                 "surrogate (default: Gaussian-process surrogate with expected-improvement infill and a "
                 "posterior), or NLopt's bobyqa, neldermead, cobyla, direct_l, crs2");
  app.add_option("--initial-points", initial_points, "surrogate: design size (default max(5 n, 6))")
      ->check(cli_checks::at_least(3));
  app.add_option("--batch", batch, "surrogate: infill points per round, run together (default 1)")
      ->check(cli_checks::at_least(1));
  app.add_option("--ei-stop", ei_stop,
                 "surrogate: stop when the expected improvement of J is below this many noise sd of J "
                 "(default 1)")
      ->check(cli_checks::positive());
  app.add_option("--max-evals", max_evals, "optimiser evaluations (default 200)")
      ->check(cli_checks::at_least(1));
  app.add_option("--starts", starts, "multi-start: local runs from quasi-random starts (default 1)")
      ->check(cli_checks::at_least(1));
  app.add_option("--max-seconds", max_seconds, "stop the optimiser after this wall time")
      ->check(cli_checks::positive());
  app.add_option("--xtol", xtol, "stop when a step is below this fraction of every range (default 0.01)")
      ->check(cli_checks::between(0, true, 1, true));
  app.add_option("--initial-step", step, "first step, fraction of every range (default 0.25)")
      ->check(cli_checks::between(0, true, 0.5, false));
  app.add_option("--sensitivity", sensitivity, "local (default), morris, none");
  app.add_option("--replicates", replicates, "packings for the noise at the optimum (default 3)")
      ->check(cli_checks::at_least(2));
  int packings = 0;
  app.add_option(
         "--packings", packings,
         "packings every evaluation averages its metrics over (default 1; case.seed = seed + offset x N + j)")
      ->check(cli_checks::at_least(1));
  app.add_option("--fd-step", fd, "central-difference step, fraction of every range (default 0.1)")
      ->check(cli_checks::between(0, true, 0.5, false));
  app.add_option("--restarts", restarts,
                 "local restarts when a central-difference point beats the optimum (default 2)")
      ->check(cli_checks::at_least(0));
  app.add_option("--morris-trajectories", trajectories, "Morris trajectories (default 10)")
      ->check(cli_checks::at_least(2));
  app.add_option(
         "--cases", cases,
         "fit only these target cases, by label (comma-separated, e.g. HR-200-SP,HR-200-RF; default all)")
      ->delimiter(',');
  app.add_option("--packing", packing,
                 "what every parameter set shares: specimen (default; the friction switches when shear "
                 "starts), deposit (consolidated at its own friction) or own (nothing)");
  app.add_option("--out", s.out_dir, "results directory (default runs/calibration-<targets>)")
      ->check(cli_checks::non_empty_path());
  app.add_option("--cache", ro.cache_dir, "prepared-specimen cache (default OUT/specimens)")
      ->check(cli_checks::non_empty_path());
  app.add_option("--report-dir", s.report_dir, "where the report goes (default reports)")
      ->check(cli_checks::non_empty_path());
  app.add_option("--jobs", ro.jobs,
                 "cases at a time (default: fill the cores, or OMP_NUM_THREADS of them if set)")
      ->check(cli_checks::at_least(1));
  app.add_option("--threads", ro.threads, "OpenMP threads per case (default: cores / jobs)")
      ->check(cli_checks::at_least(1));
  app.add_flag("--dry-run", dry, "check the inputs, print the cases and stop");
  app.add_flag("--quiet", quiet, "no progress lines");

  calib::MakeTargetsOptions mt;
  std::string mt_out, mt_metrics;
  auto* tg = app.add_subcommand("targets", "write a targets file from a finished study (simulated targets)");
  tg->add_option("--study", mt.study_dir, "study directory, e.g. runs/quick")
      ->required()
      ->check(CLI::ExistingDirectory);
  tg->add_option("--out", mt_out, "targets CSV to write")->required()->check(cli_checks::non_empty_path());
  tg->add_option("--metrics", mt_metrics, "comma-separated metrics (default peak_q_kPa,residual_q_kPa)");
  auto* sigma_rel =
      tg->add_option("--sigma-rel", mt.sigma_rel, "sigma as a fraction of |value| (default 0.05)")
          ->check(cli_checks::positive());
  tg->add_option("--sigma-from", mt.sigma_from,
                 "sigma = the seed-to-seed sd of each case's replicates in this study directory "
                 "(instead of --sigma-rel)")
      ->check(CLI::ExistingDirectory)
      ->excludes(sigma_rel);
  tg->add_option("--only", mt.only, "keep cases whose label contains this, e.g. HR");
  std::string rep_dir;
  auto* rep = app.add_subcommand("report", "rebuild a calibration's report from its directory alone");
  rep->add_option("dir", rep_dir, "calibration directory, e.g. runs/calibration-quick")
      ->required()
      ->check(CLI::ExistingDirectory);
  rep->add_option("--report-dir", s.report_dir, "where the report goes (default reports)");
  std::vector<std::string> cmp_dirs;
  std::string cmp_out;
  auto* cmp = app.add_subcommand(
      "compare", "calibrations of the same targets side by side (e.g. one per algorithm), as Markdown");
  cmp->add_option("dirs", cmp_dirs, "calibration directories, e.g. runs/calibration-a runs/calibration-b")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmp->add_option("--out", cmp_out, "write the Markdown here (default: standard output)");
  CLI11_PARSE(app, argc, argv);

  try {
    if (*tg) {
      if (!mt_metrics.empty()) {
        mt.metrics.clear();
        std::stringstream ss(mt_metrics);
        for (std::string m; std::getline(ss, m, ',');) mt.metrics.push_back(m);
      }
      mt.command = command;
      const std::string text = calib::make_targets(mt);
      if (auto parent = std::filesystem::path(mt_out).parent_path(); !parent.empty())
        std::filesystem::create_directories(parent);
      common::write_file_atomic(mt_out, text);
      const auto check = calib::read_targets(mt_out);  // what we wrote must read back
      std::printf("targets: %s (%zu rows)\n", mt_out.c_str(), check.targets.size());
      return 0;
    }

    if (*cmp) {
      std::vector<calib::ComparisonRow> rows;
      for (const auto& d : cmp_dirs) rows.push_back(calib::read_comparison_row(d));
      const std::string md = calib::comparison_markdown(rows, command);
      if (cmp_out.empty()) {
        std::fputs(md.c_str(), stdout);
      } else {
        if (auto parent = std::filesystem::path(cmp_out).parent_path(); !parent.empty())
          std::filesystem::create_directories(parent);
        common::write_file_atomic(cmp_out, md);
        std::printf("comparison: %s (%zu calibrations)\n", cmp_out.c_str(), rows.size());
      }
      return 0;
    }

    if (*rep) {
      const auto meta = common::read_key_values(rep_dir + "/calibration.csv");
      if (const std::string why = common::name_problem(meta.get("name")); !why.empty())
        throw common::InputError(rep_dir + "/calibration.csv", 0, "name", why);
      std::filesystem::create_directories(s.report_dir);
      const std::string report = s.report_dir + "/calibration-" + meta.get("name") + ".md";
      std::string warnings;
      calib::write_calibration_report(rep_dir, report, &warnings);
      if (!warnings.empty()) std::fprintf(stderr, "%s", warnings.c_str());
      std::printf("report: %s\n", report.c_str());
      return 0;
    }
    if (!config.empty()) calib::read_settings_file(config, s);
    if (!targets.empty()) s.targets_file = targets;
    if (!reference_targets.empty()) s.reference_targets_file = reference_targets;
    if (!base.empty()) s.base_file = base;
    if (!frees.empty()) {
      s.free.clear();
      for (const auto& f : frees) s.free.push_back(calib::parse_free(f));
    }
    for (auto& o : dem::ringshear::parse_overrides(sets)) s.set.push_back(o);
    for (auto& o : dem::ringshear::parse_overrides(check_sets, "--check-set")) s.check_set.push_back(o);
    if (check_correct) {
      s.check_correct = true;
      s.check_correct_origin = "command line --check-correct";
      s.check_correct_line = 0;
    }
    if (!algorithm.empty()) s.optimizer.algorithm = algorithm;
    // every value given is range-checked by its option (an invalid one is an error, never a default)
    if (app.count("--max-evals")) s.optimizer.max_evaluations = max_evals;
    if (app.count("--starts")) s.optimizer.starts = starts;
    if (app.count("--initial-points")) s.surrogate.initial_points = initial_points;
    if (app.count("--batch")) s.surrogate.batch = batch;
    if (app.count("--ei-stop")) s.surrogate.ei_stop = ei_stop;
    if (app.count("--max-seconds")) s.optimizer.max_seconds = max_seconds;
    if (app.count("--xtol")) s.xtol = xtol;
    if (app.count("--initial-step")) s.initial_step = step;
    if (!sensitivity.empty())
      s.sensitivity = calib::sensitivity_named(sensitivity, "command line --sensitivity");
    if (app.count("--replicates")) s.replicates = replicates;
    if (app.count("--packings")) s.packings = packings;
    if (app.count("--fd-step")) s.fd_step = fd;
    if (app.count("--restarts")) s.restarts = restarts;
    if (app.count("--morris-trajectories")) s.morris_trajectories = trajectories;
    if (!packing.empty()) s.packing = calib::packing_named(packing, "command line --packing");
    if (!cases.empty()) {
      s.cases = cases;
      s.cases_origin = "command line --cases";
      s.cases_line = 0;
    }
    calib::finish_settings(s);
    if (const std::string why = dem::ringshear::empty_case_file_problem(s.base_file); !why.empty())
      throw common::InputError(s.base_file, 0, "", why);
    std::vector<std::string> left_out;
    const calib::TargetSet ts =
        calib::select_cases(calib::read_targets(s.targets_file), s.cases, s.cases_origin, s.cases_line,
                            &left_out);  // before anything runs
    std::string selection_note;
    if (!left_out.empty()) {
      std::string fitted, left;
      for (const auto& c : ts.cases()) fitted += (fitted.empty() ? "" : ", ") + c.label();
      for (const auto& c : left_out) left += (left.empty() ? "" : ", ") + c;
      selection_note = "fitted the targets of " + fitted + " only (cases = ...); left out of J: " + left;
    }

    bool mpi = false;
    int rank = 0;
#ifdef RINGSHEAR_HAVE_MPI
    if (study::launched_by_mpirun() && !dry) {
      MPI_Init(&argc, &argv);
      MPI_Comm_rank(MPI_COMM_WORLD, &rank);
      mpi = true;
    }
#endif
    const bool tty = isatty(STDERR_FILENO) && !quiet;
    std::mutex out;
    bool status_shown = false;
    ro.out_root = s.out_dir;
    ro.quiet = quiet;
    if (tty && rank == 0)
      ro.status = [&](const std::string& line) {
        std::lock_guard<std::mutex> lock(out);
        std::fprintf(stderr, "\r\033[K%s", line.substr(0, 150).c_str());
        status_shown = true;
      };
    calib::Evaluator ev(s, ts, ro, mpi);
    ev.write_files = rank == 0;
    ev.log = [&](const std::string& line) {
      if (rank != 0) return;
      std::lock_guard<std::mutex> lock(out);
      if (status_shown) std::fprintf(stderr, "\r\033[K");
      status_shown = false;
      std::printf("%s\n", line.c_str());
      std::fflush(stdout);
    };
    const auto& fs = ev.settings();
    if (rank == 0) {
      std::printf("calibration %s: %zu targets in %zu cases (%s), base %s\n", fs.name.c_str(),
                  ts.targets.size(), ev.cases().size(), fs.targets_file.c_str(), fs.base_file.c_str());
      for (const auto& f : fs.free)
        std::printf("  free %-24s [%g, %g] start %g\n", f.key.c_str(), f.lo, f.hi, f.start);
      for (const auto& n : ev.notes()) std::printf("  note: %s\n", n.c_str());
      if (!selection_note.empty()) std::printf("  note: %s\n", selection_note.c_str());
      std::printf(
          "  optimiser %s, at most %d evaluations, xtol %g of each range, first step %g; sensitivity %s\n",
          fs.optimizer.algorithm.c_str(), fs.optimizer.max_evaluations, fs.xtol, fs.initial_step,
          calib::to_string(fs.sensitivity).c_str());
      if (!fs.check_set.empty()) {
        std::string c;
        for (const auto& o : fs.check_set) c += (c.empty() ? "" : ", ") + o.key + "=" + o.value;
        std::printf("  check: the best point again with %s%s\n", c.c_str(),
                    fs.check_correct
                        ? "; space mapping: its bias removed from the targets, the mapped optimum "
                          "checked the same way is the answer"
                        : "");
      }
      std::fflush(stdout);
    }
    if (dry) {
      for (std::size_t c = 0; c < ev.cases().size(); ++c) {
        std::vector<double> p;
        for (const auto& f : fs.free) p.push_back(f.start);
        const auto cfg = ev.case_config(c, p, 0);
        std::printf("  case %s: config %s, specimen %s\n", ev.cases()[c].label().c_str(),
                    dem::ringshear::config_hash(cfg).c_str(), dem::ringshear::specimen_key(cfg).c_str());
      }
      return 0;
    }
    std::filesystem::create_directories(fs.out_dir);
    std::optional<study::DirLock> lock;  // one calibration per results folder
    if (rank == 0) lock.emplace(fs.out_dir);
    if (rank == 0) {
      const std::time_t t = std::time(nullptr);
      char when[64];
      std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
      std::string meta =
          "key,value\nname," + fs.name + "\ncommand," + csv_cell(command) + "\ncommit," +
          dem::ringshear::git_commit() + "\ncreated," + when + "\ntargets_file," + csv_cell(fs.targets_file) +
          (fs.reference_targets_file.empty() ? ""
                                             : "\nreference_targets," + csv_cell(fs.reference_targets_file)) +
          "\nbase_file," + csv_cell(fs.base_file) + "\nconfig_file," + csv_cell(fs.config_file) +
          "\nalgorithm," + fs.optimizer.algorithm + "\nmax_evaluations," +
          std::to_string(fs.optimizer.max_evaluations) + "\nstarts," + std::to_string(fs.optimizer.starts) +
          "\nxtol," + std::to_string(fs.xtol) + "\ninitial_step," + std::to_string(fs.initial_step) +
          "\ninitial_points," + std::to_string(fs.surrogate.initial_points) + "\nbatch," +
          std::to_string(fs.surrogate.batch) + "\nei_stop," + std::to_string(fs.surrogate.ei_stop) +
          "\nsensitivity," + calib::to_string(fs.sensitivity) + "\nreplicates," +
          std::to_string(fs.replicates) + "\npackings," + std::to_string(fs.packings) + "\nfd_step," +
          std::to_string(fs.fd_step) + "\nrestarts," + std::to_string(fs.restarts) +
          "\nmorris_trajectories," + std::to_string(fs.morris_trajectories) + "\nmorris_levels," +
          std::to_string(fs.morris_levels) + "\npacking," + calib::to_string(fs.packing) + "\n";
      for (const auto& o : fs.set) meta += "set," + csv_cell(o.key + "=" + o.value) + "\n";
      for (const auto& o : fs.check_set) meta += "check," + csv_cell(o.key + "=" + o.value) + "\n";
      if (fs.check_correct) meta += "check_correct,1\n";
      for (const auto& n : ev.notes()) meta += "note," + csv_cell(n) + "\n";
      if (!selection_note.empty()) meta += "note," + csv_cell(selection_note) + "\n";
      common::write_file_atomic(fs.out_dir + "/calibration.csv", meta);
    }
    const calib::CalibrationResult r = calib::run_calibration(ev);
    if (rank == 0 && r.successful_evaluations == 0) {
      calib::write_result_tables(ev, r, fs.out_dir);
      for (const auto& w : r.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
      std::fprintf(stderr,
                   "error: calibration %s failed: no evaluation succeeded, so there is no best point "
                   "(evaluations in %s/evaluations.csv)\n",
                   fs.name.c_str(), fs.out_dir.c_str());
#ifdef RINGSHEAR_HAVE_MPI
      if (mpi) MPI_Finalize();
#endif
      return 1;
    }
    if (rank == 0) {
      calib::write_result_tables(ev, r, fs.out_dir);
      std::printf("best (eval %d, J = %.6g, %s):", r.best_index, r.J_best, r.termination.c_str());
      for (std::size_t k = 0; k < fs.free.size(); ++k) {
        std::printf(" %s = %.6g", fs.free[k].name().c_str(), r.best[k]);
        if (r.uncertainty.std_error.size() > k) std::printf(" +- %.3g", r.uncertainty.std_error[k]);
      }
      if (!r.p_mapped.empty()) {
        std::printf("\nspace-mapped (eval %d, J = %.6g under the check settings):", r.mapped_index,
                    r.J_mapped);
        for (std::size_t k = 0; k < fs.free.size() && k < r.p_mapped.size(); ++k)
          std::printf(" %s = %.6g", fs.free[k].name().c_str(), r.p_mapped[k]);
      }
      std::printf("\n%d simulations, %.0f s wall\n", r.simulations, r.wall_s);
      for (const auto& w : r.warnings) std::printf("warning: %s\n", w.c_str());
      std::string warnings;
      std::filesystem::create_directories(fs.report_dir);
      const std::string report = fs.report_dir + "/calibration-" + fs.name + ".md";
      calib::write_calibration_report(fs.out_dir, report, &warnings);
      if (!warnings.empty()) std::fprintf(stderr, "%s", warnings.c_str());
      std::printf("report: %s\n", report.c_str());
    }
#ifdef RINGSHEAR_HAVE_MPI
    if (mpi) MPI_Finalize();
#endif
    return 0;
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
