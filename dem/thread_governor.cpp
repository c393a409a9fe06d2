#include "dem/thread_governor.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

namespace dem {

std::atomic<bool> ThreadGovernor::default_adaptive_{true};

void ThreadGovernor::set_default_adaptive(bool adaptive) {
  default_adaptive_ = adaptive;
}
bool ThreadGovernor::default_adaptive() {
  return default_adaptive_;
}

ThreadGovernor::ThreadGovernor() : adaptive_(default_adaptive_) {}

int ThreadGovernor::procs_running(std::string_view proc_stat) {
  constexpr std::string_view key = "\nprocs_running ";
  const std::size_t at = proc_stat.find(key);
  if (at == std::string_view::npos) return -1;
  int n = 0;
  for (std::size_t k = at + key.size(); k < proc_stat.size() && proc_stat[k] >= '0' && proc_stat[k] <= '9';
       ++k)
    n = 10 * n + (proc_stat[k] - '0');
  return n;
}

bool ThreadGovernor::task_running(std::string_view task_stat) {
  // "tid (name) S ...": the name may hold spaces and parentheses, the state follows the last ')'
  const std::size_t close = task_stat.rfind(')');
  return close != std::string_view::npos && close + 2 < task_stat.size() && task_stat[close + 2] == 'R';
}

namespace {
std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

int ThreadGovernor::idle_cores(int readings) {
  const int cores = omp_get_num_procs();
  // the least of the readings, 2 ms apart: a short-lived process (a shell command, a compiler's start)
  // must not count as a busy core
  int others = -1;
  for (int k = 0; k < std::max(1, readings); ++k) {
    if (k > 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    const int all = procs_running(read_text("/proc/stat"));
    if (all < 0) return cores;
    int own = 0;
    std::error_code ec;
    for (const auto& task : std::filesystem::directory_iterator("/proc/self/task", ec))
      own += task_running(read_text((task.path() / "stat").string()));
    others = others < 0 ? std::max(0, all - own) : std::min(others, std::max(0, all - own));
  }
  return cores - others;
}

void ThreadGovernor::start(int max_threads) {
  max_ = std::max(1, max_threads);
  // as many as there are idle cores (read only when adaptive: a fixed count does not need it)
  current_ = running_ = adaptive_ && max_ > 1 && load_probe_ ? std::clamp(load_probe_(3), 1, max_) : max_;
  probing_ = false;
  probe_up_ = false;
  steps_in_window_ = 0;
  window_s_ = 0.0;
  windows_since_probe_ = 0;
  off_windows_ = 0;
  interval_ = kFirstInterval;
  last_current_ = settled_ = 0.0;
}

int ThreadGovernor::threads() {
  const int max = omp_get_max_threads();
  if (max != max_) start(max);  // first use, or the caller changed the OpenMP maximum
  return team();
}

int ThreadGovernor::team() const {
  if (max_ == 0) return omp_get_max_threads();
  return adaptive_ ? running_ : max_;
}

std::int64_t ThreadGovernor::steps_at(int threads) const {
  if (threads < 1) return 0;
  return steps_at_[static_cast<std::size_t>(std::min(threads, kMaxCounted))];
}

void ThreadGovernor::record(double seconds) {
  steps_at_[static_cast<std::size_t>(std::min(adaptive_ ? running_ : max_, kMaxCounted))] += 1;
  if (!adaptive_ || max_ <= 1) return;
  window_s_ += seconds;
  if (++steps_in_window_ < kWindow) return;
  const double per_step = window_s_ / kWindow;
  steps_in_window_ = 0;
  window_s_ = 0.0;
  end_window(per_step);
}

// The other count a probe tries: half or double the current one (alternately, when both exist).
int ThreadGovernor::alternative() const {
  const int down = std::max(1, current_ / 2), up = std::min(max_, 2 * current_);
  if (down == current_) return up;
  if (up == current_) return down;
  return probe_up_ ? up : down;
}

void ThreadGovernor::end_window(double per_step) {
  if (probing_) {
    probing_ = false;
    probe_up_ = !probe_up_;
    if (per_step < kSwitch * last_current_) {  // the probe won: move, and check again soon
      current_ = running_;
      ++switches_;
      interval_ = kMinInterval;
      settled_ = per_step;
      last_current_ = per_step;
    } else {  // the current count won again: probe less often
      interval_ = std::min(kMaxInterval, 2 * interval_);
      settled_ = last_current_;
    }
    running_ = current_;
    windows_since_probe_ = 0;
    return;
  }
  last_current_ = per_step;
  if (settled_ <= 0.0) settled_ = per_step;
  ++windows_since_probe_;
  // the machine changed when two windows in a row were off by kDrift: one slow window is not a change
  // (on 2 cores, a checkpoint written beside the steps made single windows 1.85x slower: probes for nothing)
  const bool off = per_step > kDrift * settled_ || per_step * kDrift < settled_;
  off_windows_ = off ? off_windows_ + 1 : 0;
  const bool drifted = off_windows_ >= 2;
  if (drifted) {  // judge again from here
    settled_ = per_step;
    interval_ = kMinInterval;
    off_windows_ = 0;
  }
  if (drifted || windows_since_probe_ >= interval_) {
    const int a = alternative();
    // a probe that the load rules out is skipped as if it had lost: fewer threads cannot win while no other
    // process keeps one of the current count's cores busy, more threads cannot while fewer cores than that
    // are idle (on an idle machine the probes of 1 thread cost a 2-thread benchmark of 8060 steps 5 %;
    // beside a busy process those of 2 threads cost 4 %); but a probe is made every kMaxInterval windows
    // whatever the load says, and when the time per step drifted
    const bool futile = a != current_ && !drifted && interval_ < kMaxInterval && load_probe_ &&
                        (a < current_ ? load_probe_(1) >= current_ : load_probe_(1) < a);
    if (futile) {
      interval_ = std::min(kMaxInterval, 2 * interval_);
    } else if (a != current_) {
      probing_ = true;
      running_ = a;
    }
    windows_since_probe_ = 0;
  }
}

}  // namespace dem
