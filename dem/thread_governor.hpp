// Adaptive OpenMP thread count for the stepping loop.
//
// Every stage of step() gives the same bits for any thread count (each particle and each contact slot is
// written by exactly one thread, and every sum runs in a fixed order), so the count may change between
// steps without changing a result. The governor uses that freedom: a step's parallel stages end at
// barriers, and when another process shares a core with one of the threads, every barrier waits for
// the thread that lost its core (on 2 cores, beside one other CPU-bound process, 2 threads measured
// 4.7x slower than when idle, and 2.6x slower than 1 thread). So it times windows of steps, and every
// so often times one window at another count (half or double the current one, within [1, max]); it
// moves to that count when it was faster by a clear margin (the first probe after kFirstInterval
// windows). It probes soon after the time per step at the current count moves by a large factor for two
// windows in a row (the machine got busier or quieter), and less and less often (up to every kMaxInterval
// windows) while the current count keeps winning.
//
// It starts on as many threads as there are cores that no other process keeps busy (the runnable tasks of
// other processes, Linux' /proc, when the governor starts; at least 1, at most the OpenMP maximum), so a
// case that starts beside a busy process does not spend its first windows on the count that loses; then
// it probes as above, but skips the probes that the load at the time rules out (fewer threads while no
// other process keeps one of the current count's cores busy, more threads while fewer cores are idle)
// except every kMaxInterval windows and when the time per step drifted.
//
// The governor's state is about the machine, not the simulation: it is not checkpointed and not part of
// the state hash.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <string_view>

namespace dem {

class ThreadGovernor {
 public:
  static constexpr int kWindow = 64;        // steps per timing window
  static constexpr int kFirstInterval = 4;  // windows before the first probe (a busy start costs little)
  static constexpr int kMinInterval = 16;   // windows between probes after a change
  static constexpr int kMaxInterval = 256;  // ... at most, while the current count keeps winning
  static constexpr double kSwitch = 0.9;    // a probe must be this much faster per step to win
  static constexpr double kDrift = 1.5;     // a change of the time per step by this factor: probe soon
  static constexpr int kMaxCounted = 64;    // threads counts above this are counted as this in steps_at()

  // adaptive false: always the OpenMP maximum (omp_get_max_threads() of the stepping thread).
  void set_adaptive(bool adaptive) { adaptive_ = adaptive; }
  bool adaptive() const { return adaptive_; }
  // The process-wide default of new governors (true; a command line's --fixed-threads sets false once
  // at start-up).
  static void set_default_adaptive(bool adaptive);
  static bool default_adaptive();

  ThreadGovernor();

  // Thread count for the next step; the caller runs the step with it and reports its wall time.
  int threads();
  void record(double seconds);
  // The count of the step in progress (threads()' last answer; before the first step, the OpenMP maximum).
  int team() const;
  // The most it may use (the OpenMP maximum when stepping started; 0 before the first step).
  int max_threads() const { return max_; }

  // Steps run at each thread count, and how often the count changed (since construction).
  std::int64_t steps_at(int threads) const;
  std::int64_t switches() const { return switches_; }

  // The cores that no other process keeps busy, read when the governor starts (3 readings) and before a
  // probe of fewer threads (1 reading) (default: idle_cores(); tests give a model machine's).
  void set_load_probe(std::function<int(int readings)> probe) { load_probe_ = std::move(probe); }
  // omp_get_num_procs() less the runnable tasks of other processes (/proc/stat's procs_running less this
  // process's running threads, /proc/self/task/*/stat; the least of `readings` readings 2 ms apart); all
  // of the cores where /proc cannot be read.
  static int idle_cores(int readings);
  // Their parts: procs_running of a /proc/stat text (-1 if absent), and whether a /proc/.../stat line's
  // state is R (running).
  static int procs_running(std::string_view proc_stat);
  static bool task_running(std::string_view task_stat);

 private:
  void start(int max_threads);
  void end_window(double per_step);
  int alternative() const;

  static std::atomic<bool> default_adaptive_;
  bool adaptive_;
  std::function<int(int)> load_probe_ = &ThreadGovernor::idle_cores;
  int max_ = 0;      // the OpenMP maximum when the governor (re)started; 0: not started
  int current_ = 1;  // count of the normal windows
  int running_ = 1;  // count of the window in progress (current_, or the probe's)
  bool probing_ = false;
  bool probe_up_ = false;  // the next probe doubles (else halves)
  int steps_in_window_ = 0;
  double window_s_ = 0.0;
  int windows_since_probe_ = 0;
  int off_windows_ = 0;  // normal windows in a row off the settled time per step by kDrift
  int interval_ = kFirstInterval;
  double last_current_ = 0.0;  // time per step of the last normal window [s]
  double settled_ = 0.0;       // ... when the current count was last confirmed or chosen [s]
  std::int64_t switches_ = 0;
  std::array<std::int64_t, kMaxCounted + 1> steps_at_{};
};

}  // namespace dem
