// The adaptive thread count (dem/thread_governor.hpp) on a simulated machine: each step "takes" the time
// a cost model gives for the thread count the governor chose, so its decisions can be checked against
// what the model says is fastest. The models are the measurements of issue 9 on 2 cores (µs per
// particle-step): idle, 1 thread 0.21 and 2 threads 0.118; beside one other CPU-bound process, 1 thread
// 0.21 (it has a core of its own) and 2 threads 0.556 (every barrier waits for the thread that shares
// its core).
#include "dem/thread_governor.hpp"

#include <omp.h>

#include <catch2/catch.hpp>
#include <cstdint>
#include <functional>

namespace {

using dem::ThreadGovernor;

constexpr double kIdle1 = 0.21, kIdle2 = 0.118, kBusy1 = 0.21, kBusy2 = 0.556;

// Runs `steps` steps on g with the cost model; returns the simulated wall time.
double run(ThreadGovernor& g, std::int64_t steps, const std::function<double(int)>& cost) {
  double t = 0.0;
  for (std::int64_t k = 0; k < steps; ++k) {
    const double s = cost(g.threads());
    g.record(s);
    t += s;
  }
  return t;
}

double idle(int threads) {
  return threads == 1 ? kIdle1 : kIdle2;
}
double busy(int threads) {
  return threads == 1 ? kBusy1 : kBusy2;
}

// Restores the OpenMP maximum of this thread when a test ends.
struct MaxThreads {
  int old = omp_get_max_threads();
  explicit MaxThreads(int n) { omp_set_num_threads(n); }
  ~MaxThreads() { omp_set_num_threads(old); }
};

constexpr std::int64_t kSteps = 100000;  // 1562 windows

}  // namespace

TEST_CASE("thread governor: on an idle machine it stays on 2 threads, probing 1 in under 1 % of the steps") {
  const MaxThreads m(2);
  ThreadGovernor g;
  g.set_adaptive(true);
  const double t = run(g, kSteps, idle);
  CHECK(g.switches() == 0);
  CHECK(g.steps_at(2) + g.steps_at(1) == kSteps);
  CHECK(double(g.steps_at(1)) < 0.01 * kSteps);
  CHECK(t < 1.01 * kSteps * kIdle2);  // within 1 % of the best fixed count
}

TEST_CASE("thread governor: beside a busy process it moves to 1 thread and loses under 5 % to it") {
  const MaxThreads m(2);
  ThreadGovernor g;
  g.set_adaptive(true);
  const double t = run(g, kSteps, busy);
  CHECK(g.switches() == 1);
  // the first probe comes after kFirstInterval windows at 2 threads; later probes of 2 threads lose
  CHECK(g.steps_at(2) < (ThreadGovernor::kFirstInterval + 12) * ThreadGovernor::kWindow);
  CHECK(t < 1.05 * kSteps * kBusy1);
  CHECK(g.team() == 1);
}

TEST_CASE("thread governor: follows the machine getting busy and idle again") {
  const MaxThreads m(2);
  ThreadGovernor g;
  g.set_adaptive(true);
  run(g, kSteps, idle);
  REQUIRE(g.team() == 2);
  // busy: the time per step at 2 threads jumps 4.7x, past kDrift, so the next window probes 1 thread
  run(g, 3 * ThreadGovernor::kWindow, busy);
  CHECK(g.team() == 1);
  run(g, kSteps, busy);
  CHECK(g.team() == 1);
  // idle again: 1 thread runs as fast as before, so only the periodic probe (at most kMaxInterval
  // windows apart) finds that 2 threads are faster now
  run(g, (ThreadGovernor::kMaxInterval + 2) * ThreadGovernor::kWindow, idle);
  CHECK(g.team() == 2);
  CHECK(g.switches() == 2);
}

TEST_CASE("thread governor: fixed, or one thread at most, it never changes the count") {
  {
    const MaxThreads m(2);
    ThreadGovernor g;
    g.set_adaptive(false);
    run(g, kSteps, busy);
    CHECK(g.steps_at(2) == kSteps);
    CHECK(g.switches() == 0);
  }
  {
    const MaxThreads m(1);
    ThreadGovernor g;
    g.set_adaptive(true);
    run(g, kSteps, busy);
    CHECK(g.steps_at(1) == kSteps);
    CHECK(g.switches() == 0);
  }
}

TEST_CASE("thread governor: a new OpenMP maximum restarts it at that maximum") {
  const MaxThreads m(2);
  ThreadGovernor g;
  g.set_adaptive(true);
  run(g, kSteps, busy);
  REQUIRE(g.team() == 1);
  omp_set_num_threads(3);
  CHECK(g.threads() == 3);
  CHECK(g.max_threads() == 3);
}
