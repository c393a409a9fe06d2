#include "dem/common/work_limits.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace common {

namespace {
double factor() {
  const char* env = std::getenv("RINGSHEAR_WORK_LIMIT");
  if (!env || !*env) return 1.0;
  char* end = nullptr;
  const double f = std::strtod(env, &end);
  if (*end != '\0' || !std::isfinite(f) || !(f > 0.0))
    throw std::runtime_error("RINGSHEAR_WORK_LIMIT='" + std::string(env) +
                             "': expected a positive factor, e.g. RINGSHEAR_WORK_LIMIT=10");
  return f;
}
}  // namespace

WorkLimits work_limits() {
  const double f = factor();
  WorkLimits l;
  for (double* x : {&l.steps, &l.particle_steps, &l.cases, &l.scene_particles, &l.cloud_particles,
                    &l.checkpoints, &l.samples, &l.snapshots})
    *x *= f;
  return l;
}

std::string g3(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}

std::string limit_note(double limit) {
  return " (limit " + g3(limit) + "; RINGSHEAR_WORK_LIMIT=<factor> raises every work limit)";
}

}  // namespace common
