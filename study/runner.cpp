#include "study/runner.hpp"

#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "dem/common/csv.hpp"
#include "dem/common/files.hpp"
#include "dem/common/strings.hpp"
#include "dem/ringshear/case_record.hpp"
#include "dem/ringshear/config_toml.hpp"
#include "dem/ringshear/metrics.hpp"
#include "dem/ringshear/plausibility.hpp"
#include "dem/ringshear/provenance.hpp"
#include "dem/ringshear/run_case.hpp"
#include "dem/ringshear/specimen.hpp"
#include "study/case_state.hpp"
#include "study/housekeeping.hpp"
#include "study/progress.hpp"
#include "study/summary.hpp"

namespace study {

namespace fs = std::filesystem;
namespace rs = dem::ringshear;

namespace {

std::string case_dir(const std::string& study_dir, const Case& c) {
  return study_dir + "/" + c.id;
}

// Finished with this configuration and outputs that match their checksums; a corrupt result is a
// warning (through log) and is recomputed.
bool is_done(const std::string& study_dir, const Case& c,
             const std::function<void(const std::string&)>& log) {
  std::string why;
  const CaseState s = case_state(case_dir(study_dir, c), c.config_hash, &why);
  if (s == CaseState::corrupt && log) log("warning: case " + c.id + ": " + why + "; recomputing it");
  return s == CaseState::complete;
}

void write_study_meta(const Plan& plan, const std::string& study_dir) {
  std::string axes;
  for (const auto& a : plan.axes) axes += (axes.empty() ? "" : ";") + a;
  const std::time_t t = std::time(nullptr);
  char when[64];
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  // a rerun of the same study keeps the date and commit of the run that made it
  if (fs::exists(study_dir + "/study.csv")) {
    try {
      const common::KeyValues old = common::read_key_values(study_dir + "/study.csv");
      if (old.get("cases") == std::to_string(plan.cases.size()) && old.get("sweep_file") == plan.sweep_file)
        return;
    } catch (const std::exception&) {  // unreadable: written again
    }
  }
  const std::string meta =
      "key,value\nname," + plan.name + "\nsweep_file," + common::csv_cell(plan.sweep_file) + "\nbase_file," +
      common::csv_cell(plan.base_file) + "\ncommit," + dem::ringshear::git_commit() + "\ncreated," + when +
      "\ncases," + std::to_string(plan.cases.size()) + "\naxes," + axes + "\n";
  common::write_file_atomic(study_dir + "/study.csv", meta);
}

// Runs f(i) for i in [0, n) on `jobs` threads, each with `threads` OpenMP threads. No exception leaves a
// worker thread (it would terminate the process): one from f(i) goes to on_error(i, what).
void parallel_for(int n, int jobs, int threads, const std::function<void(int, const std::string&)>& on_error,
                  const std::function<void(int)>& f) {
  std::atomic<int> next{0};
  auto worker = [&] {
    omp_set_num_threads(std::max(1, threads));
    for (int i; (i = next++) < n;) {
      std::string error;
      try {
        f(i);
      } catch (const std::exception& e) {
        error = e.what();
      } catch (...) {
        error = "unknown exception";
      }
      if (!error.empty()) try {
          on_error(i, error);
        } catch (...) {
        }
    }
  };
  std::vector<std::thread> pool;
  for (int k = 0; k < std::max(1, std::min(jobs, n)); ++k) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
}

std::string fmt_time(double s) {
  char b[32];
  if (s < 120) {
    std::snprintf(b, sizeof b, "%.0f s", s);
  } else if (s < 7200) {
    std::snprintf(b, sizeof b, "%.1f min", s / 60);
  } else {
    std::snprintf(b, sizeof b, "%.1f h", s / 3600);
  }
  return b;
}

}  // namespace

std::string build_summary(const Plan& plan, const std::string& study_dir) {
  Summary sum;
  sum.axes = plan.axes;
  for (const Case& c : plan.cases) {
    const std::string d = case_dir(study_dir, c);
    const auto rec = rs::read_case_status(d);
    const rs::CaseStatus st = rec ? *rec : rs::CaseStatus{};
    SummaryRow row;
    row.case_id = c.id;
    rs::RunStatus status = st.status.value_or(rs::RunStatus::pending);
    if (status == rs::RunStatus::complete && st.config_hash != c.config_hash) status = rs::RunStatus::stale;
    // metrics.csv only (small): its values go into the table; timeseries.csv is verified before a run
    if (status == rs::RunStatus::complete &&
        case_state(d, c.config_hash, nullptr, false) == CaseState::corrupt)
      status = rs::RunStatus::corrupt;
    row.status = status;
    row.reason = st.reason;
    for (const auto& a : plan.axes)
      for (const auto& [k, x] : c.axis_values)
        if (k == a) row.axes.emplace_back(a, common::unquote(x));
    if (status == rs::RunStatus::complete) {
      try {
        // metrics the file lacks are empty cells, as for a case without metrics
        row.metrics = rs::read_case_metrics(d, &row.absent);
      } catch (const std::exception&) {
      }
    }
    row.config_hash = c.config_hash;
    row.specimen_key = c.specimen_key;
    row.seed = c.config.seed;
    row.dt_s = st.dt_s;
    row.commit = st.commit;
    // the preparation counts only where this case did it (not taken from the specimen cache)
    const double wall = (st.prep_from_cache == 0.0 ? st.prep_wall_s : 0.0) + st.shear_wall_s;
    row.wall_s = std::isfinite(wall) ? wall : 0.0;
    row.threads = st.threads;
    sum.rows.push_back(std::move(row));
  }
  return summary_csv(sum);
}

bool CaseOutcome::complete() const {
  return problems.empty() && record.status && record.status->complete() &&
         record.status->config_hash == config_hash && record.metrics.has_value();
}

std::string CaseOutcome::state_text() const {
  if (complete()) return "complete";
  if (!problems.empty()) return problems.front();
  if (!record.status) return rs::to_string(rs::RunStatus::missing);
  const rs::CaseStatus& st = *record.status;
  if (st.complete() && st.config_hash != config_hash)
    return "stale (finished with config " + st.config_hash + ", the plan's is " + config_hash + ")";
  if (st.complete()) return dir + "/" + rs::case_files::kMetrics + " is missing";
  return st.text("status") + (st.reason.empty() ? "" : ": " + st.reason);
}

std::vector<CaseOutcome> read_outcomes(const Plan& plan, const std::string& study_dir) {
  std::vector<CaseOutcome> v;
  v.reserve(plan.cases.size());
  for (const Case& c : plan.cases) {
    CaseOutcome o;
    o.id = c.id;
    o.dir = case_dir(study_dir, c);
    o.config_hash = c.config_hash;
    o.record = rs::read_case_dir(o.dir, &o.problems, rs::case_parts::kStatus);
    // metrics only where the status says complete (a running case may hold an older metrics.csv)
    if (o.problems.empty() && o.record.status && o.record.status->complete())
      o.record.metrics = rs::read_case_dir(o.dir, &o.problems, rs::case_parts::kMetrics).metrics;
    v.push_back(std::move(o));
  }
  return v;
}

bool launched_by_mpirun() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK");
}

int core_budget() {
  const int machine = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const char* env = std::getenv("OMP_NUM_THREADS");
  if (env == nullptr) return machine;
  char* end = nullptr;
  const long n = std::strtol(env, &end, 10);  // "4" or the first of a list "4,2"
  if (end == env || n < 1) return machine;
  return static_cast<int>(std::min<long>(n, machine));
}

StudyOutcome run_study(const Plan& plan, const RunOptions& opt) {
  StudyOutcome out;
  out.cases = static_cast<int>(plan.cases.size());
  out.study_dir = opt.out_root + "/" + plan.name;
  out.summary_csv = out.study_dir + "/summary.csv";
  fs::create_directories(out.study_dir);
  const DirLock lock_study(out.study_dir);  // one process per study folder (FolderInUse otherwise)
  const std::string cache = opt.cache_dir.empty() ? opt.out_root + "/specimens" : opt.cache_dir;
  std::mutex mu;
  auto log = [&](const std::string& s) {
    std::lock_guard<std::mutex> lock(mu);
    if (opt.log) opt.log(s);
  };
  // writes of the study's own files fail with a warning: each case records its own outcome
  auto try_write = [&](const std::string& what, const std::function<void()>& f) {
    try {
      f();
    } catch (const std::exception& e) {
      log("warning: cannot write " + what + ": " + e.what());
    }
  };
  try_write(out.study_dir + "/study.csv", [&] { write_study_meta(plan, out.study_dir); });
  remove_stale_temporaries(out.study_dir, 2, 0.0, log);
  // the specimen cache: other studies may share it, so only files of writers gone for a while
  remove_stale_temporaries(cache, 0, 600.0, log);
  // a cache that cannot be written is reported once; cases whose specimen is not cached then fail at
  // once instead of preparing it (three times) and failing to save it
  std::string cache_problem;
  try {
    fs::create_directories(cache);
    const std::string probe = cache + "/.write-test." + std::to_string(::getpid());
    common::write_file_atomic(probe, std::string(4096, '.'));
    fs::remove(probe);
  } catch (const std::exception& e) {
    cache_problem = std::string("the specimen cache cannot be written: ") + e.what();
    log("error: " + cache_problem);
  }

  std::vector<int> todo;
  for (int i = 0; i < out.cases; ++i) {
    if (is_done(out.study_dir, plan.cases[i], log)) {
      ++out.cached;
      log("case " + std::to_string(i + 1) + "/" + std::to_string(out.cases) + " " + plan.cases[i].id +
          ": cached (finished earlier with the same configuration " + plan.cases[i].config_hash + ")");
    } else {
      todo.push_back(i);
    }
  }
  try_write(out.summary_csv,
            [&] { common::write_file_atomic(out.summary_csv, build_summary(plan, out.study_dir)); });
  if (todo.empty()) {
    out.complete = out.cached;
    log("all " + std::to_string(out.cases) + " cases cached; nothing to run");
    out.records = read_outcomes(plan, out.study_dir);
    return out;
  }

  const int cores = core_budget();
  int jobs = opt.jobs > 0 ? opt.jobs : std::min<int>(cores, static_cast<int>(todo.size()));
  const int threads = opt.threads > 0 ? opt.threads : std::max(1, cores / jobs);
  log("running " + std::to_string(todo.size()) + " case(s): " + std::to_string(jobs) + " at a time, " +
      std::to_string(threads) + " thread(s) each");

  // progress: each case's fraction done, weighted by its estimated shear work; the ETA from the rate of
  // that work since the shear phase began (study/progress.hpp)
  std::vector<double> weights;
  for (const Case& c : plan.cases) {
    const rs::WorkEstimate w = rs::estimate_work(c.config);
    weights.push_back(w.shear_steps * w.particles);
  }
  StudyProgress progress(std::move(weights));
  for (int i = 0; i < out.cases; ++i)
    if (std::find(todo.begin(), todo.end(), i) == todo.end()) progress.set(static_cast<std::size_t>(i), 1.0);
  const auto clock0 = std::chrono::steady_clock::now();
  auto now_s = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - clock0).count();
  };
  auto show = [&](int i, double f) {
    std::lock_guard<std::mutex> lock(mu);
    progress.set(static_cast<std::size_t>(i), f);
    if (!opt.status || opt.quiet) return;
    std::string s = "study " + plan.name + ": " +
                    std::to_string(static_cast<int>(progress.fraction_done() * 100.0)) + " %";
    for (int k = 0; k < out.cases; ++k)
      if (const double fk = progress.fraction(static_cast<std::size_t>(k)); fk > 0.0 && fk < 1.0) {
        char b[64];
        std::snprintf(b, sizeof b, " | %d/%d %s %.0f %%", k + 1, out.cases, plan.cases[k].id.c_str(),
                      fk * 100);
        s += b;
      }
    if (const double eta = progress.eta_s(now_s()); eta >= 0) s += " | ETA " + fmt_time(eta);
    opt.status(s);
  };

  // 1. one deposition per distinct deposited bed, then one preparation per distinct specimen
  std::vector<int> deposits, firsts;
  std::set<std::string> dkeys, keys;
  for (int i : todo) {
    if (dkeys.insert(rs::deposit_key(plan.cases[i].config)).second) deposits.push_back(i);
    if (keys.insert(plan.cases[i].specimen_key).second) firsts.push_back(i);
  }
  // fewer preparation tasks than jobs: give each the cores the idle jobs would have had
  auto prep_threads = [&](std::size_t tasks) {
    return opt.threads > 0 ? opt.threads
                           : std::max(1, cores / std::max(1, std::min<int>(jobs, static_cast<int>(tasks))));
  };
  // what failed in preparation is not tried again by the cases (it would fail again, after the work)
  std::map<std::string, std::string> deposit_failed, specimen_failed;  // key -> reason
  auto cached_file = [&](const std::string& name) { return fs::exists(cache + "/" + name); };
  const auto deposit_error = [&](int, const std::string& e) { log("deposition failed: " + e); };
  parallel_for(static_cast<int>(deposits.size()), jobs, prep_threads(deposits.size()), deposit_error,
               [&](int k) {
                 const Case& c = plan.cases[deposits[k]];
                 const std::string dkey = rs::deposit_key(c.config);
                 const std::string tag = "[deposit " + dkey.substr(0, 8) + "] ";
                 if (!cache_problem.empty() && !cached_file(dkey + ".deposit.ckpt")) {
                   std::lock_guard<std::mutex> lock(mu);
                   if (!cached_file(c.specimen_key + ".specimen.ckpt")) deposit_failed[dkey] = cache_problem;
                   return;
                 }
                 rs::Hooks h;
                 h.log = [&](const std::string& s) { log(tag + s); };
                 if (opt.status && !opt.quiet)
                   h.progress = [&](const std::string& s) {
                     std::lock_guard<std::mutex> lock(mu);
                     opt.status(tag + s);
                   };
                 try {
                   rs::ensure_deposit(c.config, cache, h);
                 } catch (const std::exception& e) {
                   log(tag + "deposition failed: " + e.what());
                   std::lock_guard<std::mutex> lock(mu);
                   deposit_failed[dkey] = std::string("deposition failed: ") + e.what();
                 }
               });
  const auto specimen_error = [&](int, const std::string& e) { log("preparation failed: " + e); };
  parallel_for(
      static_cast<int>(firsts.size()), jobs, prep_threads(firsts.size()), specimen_error, [&](int k) {
        const Case& c = plan.cases[firsts[k]];
        {
          std::lock_guard<std::mutex> lock(mu);
          const auto dep = deposit_failed.find(rs::deposit_key(c.config));
          if (dep != deposit_failed.end() && !cached_file(c.specimen_key + ".specimen.ckpt")) {
            specimen_failed[c.specimen_key] = dep->second;
            return;
          }
        }
        rs::Hooks h;
        h.log = [&](const std::string& s) { log("[specimen " + c.specimen_key.substr(0, 8) + "] " + s); };
        if (opt.status && !opt.quiet)
          h.progress = [&](const std::string& s) {
            std::lock_guard<std::mutex> lock(mu);
            opt.status("[specimen " + c.specimen_key.substr(0, 8) + "] " + s);
          };
        try {
          (void)rs::prepare_specimen(c.config, cache, h);
        } catch (const std::exception& e) {
          log("[specimen " + c.specimen_key.substr(0, 8) + "] preparation failed: " + e.what());
          std::lock_guard<std::mutex> lock(mu);
          specimen_failed[c.specimen_key] = std::string("preparation failed: ") + e.what();
        }
      });

  // 2. the cases (the ETA's clock starts here: the preparations are done)
  {
    std::lock_guard<std::mutex> lock(mu);
    progress.start(now_s());
  }
  const auto case_error = [&](int k, const std::string& e) {
    std::lock_guard<std::mutex> lock(mu);
    out.failed += 1;
    if (opt.log) opt.log("case " + plan.cases[todo[k]].id + ": failed (" + e + ")");
  };
  parallel_for(static_cast<int>(todo.size()), jobs, threads, case_error, [&](int k) {
    const int i = todo[k];
    const Case& c = plan.cases[i];
    const std::string tag = std::to_string(i + 1) + "/" + std::to_string(out.cases) + " " + c.id;
    rs::CaseOptions co;
    co.out_root = opt.out_root;
    co.cache_dir = cache;
    co.case_id = c.id;
    co.hooks.log = [&](const std::string& s) { log("[" + tag + "] " + s); };
    co.hooks.fraction = [&, i](double f) { show(i, f); };
    rs::CaseResult r;
    std::string prep_failure;
    {
      std::lock_guard<std::mutex> lock(mu);
      if (const auto it = specimen_failed.find(c.specimen_key); it != specimen_failed.end())
        prep_failure = it->second;
    }
    try {
      if (!prep_failure.empty()) throw std::runtime_error(prep_failure);
      r = rs::run_case(c.config, co);
    } catch (const std::exception& e) {
      r.status = rs::RunStatus::failed;
      r.reason = e.what();
      try {
        const std::string d = case_dir(out.study_dir, c);
        fs::create_directories(d);
        rs::CaseStatus failed;
        failed.status = rs::RunStatus::failed;
        failed.reason = r.reason;
        failed.config_hash = c.config_hash;
        rs::write_case_status(d, failed);
      } catch (const std::exception& e2) {
        r.reason += std::string("; the failure could not be recorded in status.csv either: ") + e2.what();
      }
    }
    log("case " + tag + ": " + rs::to_string(r.status) + (r.reason.empty() ? "" : " (" + r.reason + ")"));
    show(i, 1.0);
    std::lock_guard<std::mutex> lock(mu);
    (r.status == rs::RunStatus::complete ? out.complete : out.failed) += 1;
    try {
      common::write_file_atomic(out.summary_csv, build_summary(plan, out.study_dir));
    } catch (const std::exception& e) {
      if (opt.log) opt.log("warning: cannot write " + out.summary_csv + ": " + e.what());
    }
  });
  out.complete += out.cached;
  out.records = read_outcomes(plan, out.study_dir);
  return out;
}

}  // namespace study
