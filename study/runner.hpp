// The study runner: expands nothing itself (see sweep.hpp), runs a Plan.
//   * finished cases are cached by the hash of their resolved config: a rerun skips them, saying so;
//   * every distinct prepared specimen is made once, before the cases that share it;
//   * cases run in parallel: `jobs` cases at a time with `threads` OpenMP threads each (default: fill
//     the cores), or spread over MPI ranks (rank 0 hands out work and writes the study table);
//   * an interrupted study resumes: finished cases are kept, running ones resume from their checkpoints;
//   * a failing case is recorded (status, reason) and the others finish.
// The study table runs/<study>/summary.csv is rebuilt from the case directories after every case, so
// it is the same whichever way the cases were run.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "dem/ringshear/case_record.hpp"
#include "study/sweep.hpp"

namespace study {

struct RunOptions {
  std::string out_root = "runs";
  std::string cache_dir;  // prepared specimens; default <out_root>/specimens
  int jobs = 0;           // cases at a time (0: automatic)
  int threads = 0;        // OpenMP threads per case (0: automatic)
  bool quiet = false;
  std::function<void(const std::string&)> log;     // complete lines
  std::function<void(const std::string&)> status;  // transient status line
};

// One case of the plan as its directory records it once the study has run: its status and metrics
// (read_case_dir; a file that does not exist leaves its member empty, one that cannot be read is a
// problem naming the file). complete() when status.csv says complete for the plan's configuration and
// metrics.csv was read.
struct CaseOutcome {
  std::string id;
  std::string dir;
  dem::ringshear::CaseRecord record;
  std::vector<std::string> problems;
  std::string config_hash;  // the plan's
  bool complete() const;
  // "complete", or why not: "failed: <reason>", "missing", "stale (config ...)", a problem
  std::string state_text() const;
};

struct StudyOutcome {
  int cases = 0, complete = 0, failed = 0, cached = 0;
  std::string study_dir;
  std::string summary_csv;
  std::vector<CaseOutcome> records;  // one per plan case, in plan order (every rank, under MPI)
};

// The plan's cases as their directories under study_dir record them (what run_study returns).
std::vector<CaseOutcome> read_outcomes(const Plan& plan, const std::string& study_dir);

// The cores a study may use: the machine's, or fewer when OMP_NUM_THREADS is set (its first value),
// so that `OMP_NUM_THREADS=1 study run ...` keeps to one core (cases one at a time, one thread each)
// and two studies started side by side that way do not oversubscribe the machine.
int core_budget();

// Serial/threaded runner (this process).
StudyOutcome run_study(const Plan& plan, const RunOptions& opt);

// MPI runner: call on every rank between MPI_Init and MPI_Finalize; with one rank it is run_study.
StudyOutcome run_study_mpi(const Plan& plan, const RunOptions& opt);
bool mpi_available();
// True when this process was started by mpirun/mpiexec (OpenMPI, PMI or PMIx environment).
bool launched_by_mpirun();

// summary.csv of a study directory from its case directories (public for `study report` and tests).
std::string build_summary(const Plan& plan, const std::string& study_dir);

}  // namespace study
