// MPI spread of a study: rank 0 keeps a dynamic queue (prepared specimens first, then cases) and is the
// only writer of the study table; ranks 1.. run what they are given. Every rank builds the same Plan
// from the same file, so work is named by index. Cases are deterministic, so the results are those of a
// serial run whichever rank runs which case.
#include <mpi.h>
#include <omp.h>

#include <algorithm>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <set>
#include <thread>

#include "dem/common/files.hpp"
#include "dem/ringshear/config_toml.hpp"
#include "dem/ringshear/run_case.hpp"
#include "dem/ringshear/specimen.hpp"
#include "study/case_state.hpp"
#include "study/housekeeping.hpp"
#include "study/runner.hpp"

namespace study {

namespace rs = dem::ringshear;
namespace fs = std::filesystem;

bool mpi_available() {
  return true;
}

namespace {
constexpr int kTagToMaster = 1, kTagToWorker = 2;
enum Kind { kStop = 0, kSpecimen = 1, kCase = 2, kReady = 3, kDeposit = 4 };

bool finished(const std::string& dir, const Case& c, const RunOptions& opt) {
  std::string why;
  const CaseState s = case_state(dir + "/" + c.id, c.config_hash, &why);
  if (s == CaseState::corrupt && opt.log) opt.log("warning: case " + c.id + ": " + why + "; recomputing it");
  return s == CaseState::complete;
}
}  // namespace

StudyOutcome run_study_mpi(const Plan& plan, const RunOptions& opt) {
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (size == 1) return run_study(plan, opt);
  const std::string study_dir = opt.out_root + "/" + plan.name;
  const std::string cache = opt.cache_dir.empty() ? opt.out_root + "/specimens" : opt.cache_dir;
  const int cores = core_budget();
  omp_set_num_threads(opt.threads > 0 ? opt.threads : std::max(1, cores / size));

  if (rank != 0) {  // worker
    int msg[3] = {kReady, -1, 0};
    for (;;) {
      MPI_Send(msg, 3, MPI_INT, 0, kTagToMaster, MPI_COMM_WORLD);
      int task[2];
      MPI_Recv(task, 2, MPI_INT, 0, kTagToWorker, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      if (task[0] == kStop) break;
      const Case& c = plan.cases[task[1]];
      int ok = 1;
      rs::Hooks h;
      h.log = [&](const std::string& s) {
        if (opt.log) opt.log("[rank " + std::to_string(rank) + " " + c.id + "] " + s);
      };
      // nothing may escape: the coordinator waits for this rank's answer
      try {
        if (task[0] == kDeposit) {
          rs::ensure_deposit(c.config, cache, h);
        } else if (task[0] == kSpecimen) {
          (void)rs::prepare_specimen(c.config, cache, h);
        } else {
          rs::CaseOptions co;
          co.out_root = opt.out_root;
          co.cache_dir = cache;
          co.case_id = c.id;
          co.hooks = h;
          ok = rs::run_case(c.config, co).status == rs::RunStatus::complete ? 1 : 0;
        }
      } catch (const std::exception& e) {
        ok = 0;
        try {
          h.info(std::string("failed: ") + e.what());
        } catch (...) {
        }
      } catch (...) {
        ok = 0;
      }
      msg[0] = task[0];
      msg[1] = task[1];
      msg[2] = ok;
    }
    // every rank returns only once every case is finished (a caller on any rank may read the results)
    MPI_Barrier(MPI_COMM_WORLD);
    StudyOutcome w;
    w.study_dir = study_dir;
    w.cases = static_cast<int>(plan.cases.size());
    w.records = read_outcomes(plan, study_dir);
    return w;
  }

  // rank 0: coordinator and the study table's only writer
  StudyOutcome out;
  out.cases = static_cast<int>(plan.cases.size());
  out.study_dir = study_dir;
  out.summary_csv = study_dir + "/summary.csv";
  fs::create_directories(study_dir);
  std::optional<DirLock> lock;
  try {
    lock.emplace(study_dir);
  } catch (const std::exception& e) {
    // the workers wait for work: let them go before failing
    for (int w = 1; w < size; ++w) {
      int msg[3];
      MPI_Status st;
      MPI_Recv(msg, 3, MPI_INT, MPI_ANY_SOURCE, kTagToMaster, MPI_COMM_WORLD, &st);
      int task[2] = {kStop, -1};
      MPI_Send(task, 2, MPI_INT, st.MPI_SOURCE, kTagToWorker, MPI_COMM_WORLD);
    }
    MPI_Barrier(MPI_COMM_WORLD);
    throw;
  }
  remove_stale_temporaries(study_dir, 2, 0.0, opt.log);
  remove_stale_temporaries(cache, 0, 600.0, opt.log);
  auto write_summary = [&] {
    try {
      common::write_file_atomic(out.summary_csv, build_summary(plan, study_dir));
    } catch (const std::exception& e) {
      if (opt.log) opt.log(std::string("warning: cannot write ") + out.summary_csv + ": " + e.what());
    }
  };
  std::deque<int> deposits, specimens, cases;
  std::set<std::string> keys, dkeys;
  for (int i = 0; i < out.cases; ++i) {
    if (finished(study_dir, plan.cases[i], opt)) {
      ++out.cached;
      if (opt.log) opt.log("case " + plan.cases[i].id + ": cached");
      continue;
    }
    cases.push_back(i);
    if (keys.insert(plan.cases[i].specimen_key).second) specimens.push_back(i);
    if (dkeys.insert(rs::deposit_key(plan.cases[i].config)).second) deposits.push_back(i);
  }
  if (opt.log)
    opt.log("MPI: " + std::to_string(size - 1) + " worker rank(s), " + std::to_string(specimens.size()) +
            " specimen(s), " + std::to_string(cases.size()) + " case(s) to run");
  int deposits_running = 0, specimens_running = 0, stopped = 0;
  std::deque<int> idle;
  auto send = [](int to, int kind, int index) {
    int task[2] = {kind, index};
    MPI_Send(task, 2, MPI_INT, to, kTagToWorker, MPI_COMM_WORLD);
  };
  auto dispatch = [&](int w) {
    if (!deposits.empty()) {
      send(w, kDeposit, deposits.front());
      deposits.pop_front();
      ++deposits_running;
    } else if (deposits_running > 0) {
      idle.push_back(w);  // specimens wait for their deposited bed
    } else if (!specimens.empty()) {
      send(w, kSpecimen, specimens.front());
      specimens.pop_front();
      ++specimens_running;
    } else if (specimens_running > 0) {
      idle.push_back(w);  // cases wait until every specimen is ready
    } else if (!cases.empty()) {
      send(w, kCase, cases.front());
      cases.pop_front();
    } else {
      send(w, kStop, -1);
      ++stopped;
    }
  };
  while (stopped < size - 1) {
    int msg[3];
    MPI_Status st;
    MPI_Recv(msg, 3, MPI_INT, MPI_ANY_SOURCE, kTagToMaster, MPI_COMM_WORLD, &st);
    if (msg[0] == kDeposit) --deposits_running;
    if (msg[0] == kSpecimen) --specimens_running;
    if (msg[0] == kCase) {
      (msg[2] ? out.complete : out.failed) += 1;
      if (opt.log)
        opt.log("case " + plan.cases[msg[1]].id + ": " +
                rs::to_string(msg[2] ? rs::RunStatus::complete : rs::RunStatus::failed));
      write_summary();
    }
    dispatch(st.MPI_SOURCE);
    // waiting workers get another chance once a stage may have finished (each at most once per message:
    // a worker that still has to wait goes back to the queue)
    for (std::size_t k = idle.size(); k > 0; --k) {
      const int w = idle.front();
      idle.pop_front();
      dispatch(w);
    }
  }
  write_summary();
  out.complete += out.cached;
  MPI_Barrier(MPI_COMM_WORLD);
  out.records = read_outcomes(plan, study_dir);
  return out;
}

}  // namespace study
