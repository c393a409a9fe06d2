#include "dem/thread_governor.hpp"

#include <omp.h>

#include <algorithm>

namespace dem {

std::atomic<bool> ThreadGovernor::default_adaptive_{true};

void ThreadGovernor::set_default_adaptive(bool adaptive) {
  default_adaptive_ = adaptive;
}
bool ThreadGovernor::default_adaptive() {
  return default_adaptive_;
}

ThreadGovernor::ThreadGovernor() : adaptive_(default_adaptive_) {}

void ThreadGovernor::start(int max_threads) {
  max_ = std::max(1, max_threads);
  current_ = running_ = max_;
  probing_ = false;
  probe_up_ = false;
  steps_in_window_ = 0;
  window_s_ = 0.0;
  windows_since_probe_ = 0;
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
  const bool drifted = per_step > kDrift * settled_ || per_step * kDrift < settled_;
  if (drifted) {  // the machine changed: judge again from here
    settled_ = per_step;
    interval_ = kMinInterval;
  }
  if (drifted || windows_since_probe_ >= interval_) {
    const int a = alternative();
    if (a != current_) {
      probing_ = true;
      running_ = a;
    }
    windows_since_probe_ = 0;
  }
}

}  // namespace dem
