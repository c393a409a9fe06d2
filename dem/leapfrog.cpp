// Compiled with -fno-math-errno and -fno-trapping-math (dem/CMakeLists.txt), as contact_batch.cpp: the
// selects of the damping's sign vectorise; neither flag changes a value.
#include "dem/leapfrog.hpp"

namespace dem {

namespace {

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 is three packed doubles");

// x, v, w, f, t as flat arrays of 3 n doubles (particle i's components at 3i .. 3i + 2).
template <bool Damped>
[[gnu::always_inline]] inline bool update(Index first, Index last, double dt, double alpha,
                                          const double* __restrict f, const double* __restrict t,
                                          const double* __restrict inv_mass,
                                          const double* __restrict inv_inertia, double* __restrict x,
                                          double* __restrict v, double* __restrict w) {
  int bad = 0;
  for (Index i = first; i < last; ++i) {
    // (0.5 * dt * m⁻¹) and (dt * m⁻¹) as the scalar code formed them: one factor per particle
    const double hm = 0.5 * dt * inv_mass[i], hi = 0.5 * dt * inv_inertia[i];
    const double dm = dt * inv_mass[i], di = dt * inv_inertia[i];
    for (int a = 0; a < 3; ++a) {
      const Index k = 3 * i + a;
      double F = f[k], T = t[k];
      const double vi = v[k], wi = w[k];
      if constexpr (Damped) {
        // v at time t, estimated as v(t - dt/2) + F dt / 2m (as YADE's NewtonIntegrator): with the
        // lagged half-step velocity alone, a particle whose velocity flips sign within a step is pushed
        // along its new velocity, and a resting bed never settles
        const double vt = vi + hm * F, wt = wi + hi * T;
        const double fv = F * vt, tw = T * wt;
        // sign(F v): +1, -1, and +0 for a zero or a NaN product
        const double sf = (fv > 0.0 ? 1.0 : 0.0) - (fv < 0.0 ? 1.0 : 0.0);
        const double st = (tw > 0.0 ? 1.0 : 0.0) - (tw < 0.0 ? 1.0 : 0.0);
        F *= 1.0 - alpha * sf;
        T *= 1.0 - alpha * st;
      }
      const double vn = vi + dm * F, wn = wi + di * T;
      const double xn = x[k] + dt * vn;
      x[k] = xn;
      v[k] = vn;
      w[k] = wn;
      // finite without a branch: a - a is 0 for a finite a, NaN for an infinity or a NaN
      const double z = (xn - xn) + (vn - vn) + (wn - wn);
      bad |= static_cast<int>(!(z == 0.0));
    }
  }
  return bad != 0;
}

}  // namespace

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#endif
bool leapfrog_update(Index first, Index last, double dt, double alpha, const Vec3* f, const Vec3* t,
                     const double* inv_mass, const double* inv_inertia, Vec3* x, Vec3* v, Vec3* w) {
  if (first >= last) return false;
  const double* fd = f->data();
  const double* td = t->data();
  double* xd = x->data();
  double* vd = v->data();
  double* wd = w->data();
  if (alpha > 0.0) return update<true>(first, last, dt, alpha, fd, td, inv_mass, inv_inertia, xd, vd, wd);
  return update<false>(first, last, dt, alpha, fd, td, inv_mass, inv_inertia, xd, vd, wd);
}

}  // namespace dem
