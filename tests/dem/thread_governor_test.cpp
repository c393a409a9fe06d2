// The adaptive thread count (dem/thread_governor.hpp) on a simulated machine: each step "takes" the time
// a cost model gives for the thread count the governor chose, so its decisions can be checked against
// what the model says is fastest. The models are the measurements of issue 9 on 2 cores (µs per
// particle-step): idle, 1 thread 0.21 and 2 threads 0.118; beside one other CPU-bound process, 1 thread
// 0.21 (it has a core of its own) and 2 threads 0.556 (every barrier waits for the thread that shares
// its core). The governor reads the model machine's load too (set_load_probe: how many of its cores no
// other process keeps busy), not this one's (ctest runs other tests beside this one).
#include "dem/thread_governor.hpp"

#include <omp.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdint>

namespace {

using dem::ThreadGovernor;

constexpr double kIdle1 = 0.21, kIdle2 = 0.118, kBusy1 = 0.21, kBusy2 = 0.556;

// A 2-core machine, idle or beside one busy process; `load_seen` false: its load reading always says idle
// (a /proc that does not show the other process); `phantom`: it says a core is busy when none is.
struct Machine {
  bool busy = false;
  bool load_seen = true;
  double cost(int threads) const {
    if (busy) return threads == 1 ? kBusy1 : kBusy2;
    return threads == 1 ? kIdle1 : kIdle2;
  }
  bool phantom = false;  // its load reading says a core is busy when none is
  int idle_cores() const { return (busy && load_seen) || phantom ? 1 : 2; }
};

void attach(ThreadGovernor& g, const Machine& m) {
  g.set_adaptive(true);
  g.set_load_probe([&m](int) { return m.idle_cores(); });
}

// Runs `steps` steps on g on the machine; returns the simulated wall time.
double run(ThreadGovernor& g, std::int64_t steps, const Machine& m) {
  double t = 0.0;
  for (std::int64_t k = 0; k < steps; ++k) {
    const double s = m.cost(g.threads());
    g.record(s);
    t += s;
  }
  return t;
}

// Restores the OpenMP maximum of this thread when a test ends.
struct MaxThreads {
  int old = omp_get_max_threads();
  explicit MaxThreads(int n) { omp_set_num_threads(n); }
  ~MaxThreads() { omp_set_num_threads(old); }
};

constexpr std::int64_t kSteps = 100000;  // 1562 windows
constexpr std::int64_t kW = ThreadGovernor::kWindow;

}  // namespace

TEST_CASE(
    "thread governor: on an idle machine it stays on 2 threads, probing 1 only every kMaxInterval windows") {
  const MaxThreads mt(2);
  const Machine m;
  ThreadGovernor g;
  attach(g, m);
  const double t = run(g, kSteps, m);
  CHECK(g.switches() == 0);
  CHECK(g.steps_at(2) + g.steps_at(1) == kSteps);
  // the probes the load does not rule out: 1562 windows / kMaxInterval, after the skipped ones (4 + 8 + ...
  // + 128 windows)
  CHECK(g.steps_at(1) <= 5 * kW);
  CHECK(t < 1.005 * kSteps * kIdle2);  // within 0.5 % of the best fixed count
}

TEST_CASE(
    "thread governor: single slow windows (a checkpoint written beside the steps) are no reason to probe") {
  const MaxThreads mt(2);
  const Machine m;
  ThreadGovernor g;
  attach(g, m);
  // every 50th window 1.85x slower (as a checkpoint written on a 2-core machine made them)
  for (std::int64_t k = 0; k < kSteps; ++k) {
    const double s = m.cost(g.threads());
    g.record((k / kW) % 50 == 49 ? 1.85 * s : s);
  }
  CHECK(g.switches() == 0);
  CHECK(g.steps_at(1) <= 5 * kW);  // the same probes as without them
}

TEST_CASE("thread governor: beside a busy process seen at its start, it starts on 1 thread") {
  const MaxThreads mt(2);
  const Machine m{true, true};
  ThreadGovernor g;
  attach(g, m);
  CHECK(g.threads() == 1);
  const double t = run(g, kSteps, m);
  CHECK(g.switches() == 0);
  CHECK(g.team() == 1);
  // only its probes of 2 threads that the load does not rule out (every kMaxInterval windows, after the
  // skipped ones: 1562 / kMaxInterval - 1)
  CHECK(g.steps_at(2) <= 5 * kW);
  // their cost (5 windows at 2.6x the time per step of 1 thread: 0.5 % of the steps' time here)
  CHECK(t < 1.006 * kSteps * kBusy1);
}

TEST_CASE("thread governor: when a busy process starts after it, it moves to 1 thread at its first probe") {
  const MaxThreads mt(2);
  Machine m;
  ThreadGovernor g;
  attach(g, m);
  REQUIRE(g.threads() == 2);  // started on an idle machine
  m.busy = true;
  const double t = run(g, kSteps, m);
  CHECK(g.switches() == 1);
  // the first probe comes after kFirstInterval windows at 2 threads; later probes of 2 threads lose
  CHECK(g.steps_at(2) < (ThreadGovernor::kFirstInterval + 12) * kW);
  CHECK(t < 1.03 * kSteps * kBusy1);
  CHECK(g.team() == 1);
}

TEST_CASE("thread governor: follows the machine getting busy and idle again") {
  const MaxThreads mt(2);
  Machine m;
  ThreadGovernor g;
  attach(g, m);
  run(g, kSteps, m);
  REQUIRE(g.team() == 2);
  // busy: the time per step at 2 threads jumps 4.7x, past kDrift, so the second window probes 1 thread
  m.busy = true;
  run(g, 3 * kW, m);
  CHECK(g.team() == 1);
  run(g, kSteps, m);
  CHECK(g.team() == 1);
  // idle again: 1 thread runs as fast as before, so only the periodic probe (at most kMaxInterval
  // windows apart) finds that 2 threads are faster now
  m.busy = false;
  run(g, (ThreadGovernor::kMaxInterval + 2) * kW, m);
  CHECK(g.team() == 2);
  CHECK(g.switches() == 2);
}

TEST_CASE(
    "thread governor: a busy process its load reading does not show is found by the probes it makes anyway") {
  const MaxThreads mt(2);
  const Machine m{true, false};
  ThreadGovernor g;
  attach(g, m);
  REQUIRE(g.threads() == 2);
  // the skipped probes (after 4, 8, ..., 128 windows: 252 in all), then the one made every kMaxInterval
  // windows whatever the load says
  run(g, (252 + ThreadGovernor::kMaxInterval + 2) * kW, m);
  CHECK(g.team() == 1);
  CHECK(g.switches() == 1);
}

TEST_CASE(
    "thread governor: a busy core its load reading shows on an idle machine costs it kMaxInterval windows") {
  const MaxThreads mt(2);
  Machine m;
  m.phantom = true;
  ThreadGovernor g;
  attach(g, m);
  REQUIRE(g.threads() == 1);
  run(g, (252 + ThreadGovernor::kMaxInterval + 2) * kW, m);
  CHECK(g.team() == 2);
  CHECK(g.switches() == 1);
}

TEST_CASE("thread governor: fixed, or one thread at most, it never changes the count") {
  const Machine busy{true, true};
  {
    const MaxThreads mt(2);
    ThreadGovernor g;
    g.set_adaptive(false);
    run(g, kSteps, busy);
    CHECK(g.steps_at(2) == kSteps);
    CHECK(g.switches() == 0);
  }
  {
    const MaxThreads mt(1);
    ThreadGovernor g;
    attach(g, busy);
    run(g, kSteps, busy);
    CHECK(g.steps_at(1) == kSteps);
    CHECK(g.switches() == 0);
  }
}

TEST_CASE("thread governor: starts on the idle cores, at least 1 and at most the OpenMP maximum") {
  const MaxThreads mt(2);
  for (const int idle_cores : {-3, 0, 1, 2, 5}) {
    ThreadGovernor g;
    g.set_adaptive(true);
    g.set_load_probe([=](int) { return idle_cores; });
    CHECK(g.threads() == std::clamp(idle_cores, 1, 2));
  }
}

TEST_CASE("thread governor: reads the load of /proc") {
  CHECK(ThreadGovernor::procs_running("cpu  1 2 3\nintr 5\nprocs_running 3\nprocs_blocked 0\n") == 3);
  CHECK(ThreadGovernor::procs_running("procs_blocked 0\n") == -1);
  CHECK(ThreadGovernor::task_running("4242 (study) R 1 4242 0"));
  CHECK(ThreadGovernor::task_running("4243 (a (b) c) R 1"));  // a name with parentheses and spaces
  CHECK_FALSE(ThreadGovernor::task_running("4244 (study) S 1 4242 0"));
  CHECK_FALSE(ThreadGovernor::task_running("garbage"));
  // on this machine: at most all of its cores (this thread itself does not count as another's load)
  CHECK(ThreadGovernor::idle_cores(1) <= omp_get_num_procs());
}

TEST_CASE("thread governor: a new OpenMP maximum restarts it (at that maximum, with enough idle cores)") {
  const MaxThreads mt(2);
  Machine m{true, true};
  ThreadGovernor g;
  attach(g, m);
  run(g, kSteps, m);
  REQUIRE(g.team() == 1);
  m.busy = false;
  omp_set_num_threads(3);
  g.set_load_probe([](int) { return 4; });  // 4 idle cores
  CHECK(g.threads() == 3);
  CHECK(g.max_threads() == 3);
}
