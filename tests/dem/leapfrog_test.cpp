// The vectorised leapfrog update of the gather stage (dem/leapfrog.hpp) against the scalar update it
// replaced (written out below as world.cpp ran it, in Eigen per particle): x, v and w must be bitwise
// equal, with and without local damping, on random particles whose force, velocity and their products
// take every sign (exact zeros included, where the damping's sign is +0), over ranges whose length is
// not a multiple of the SIMD width; and the "not finite" flag must be raised by an infinite or NaN force
// and only then. Whichever instruction set the update was dispatched to here, it must give those bits.
#include "dem/leapfrog.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

namespace {

using dem::Vec3;

struct State {
  std::vector<Vec3> x, v, w, f, t;
  std::vector<double> inv_mass, inv_inertia;
};

// Random particles of a few-mm ball (m ~ 3e-5 kg): forces up to ~1 N, speeds ~0.1 m/s, spins ~10 rad/s;
// every fifth component of F or v set to an exact zero.
State random_state(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.0, 1.0);
  State s;
  auto vec = [&](double scale) {
    Vec3 a(scale * u(rng), scale * u(rng), scale * u(rng));
    for (int k = 0; k < 3; ++k)
      if (pos(rng) < 0.2) a[k] = 0.0;
    return a;
  };
  for (std::size_t i = 0; i < n; ++i) {
    s.x.push_back(vec(0.05));
    s.v.push_back(vec(0.1));
    s.w.push_back(vec(10.0));
    s.f.push_back(vec(1.0));
    s.t.push_back(vec(1e-3));
    const double m = 1e-5 + 5e-5 * pos(rng), r = 1e-3 + 2e-3 * pos(rng);
    s.inv_mass.push_back(1.0 / m);
    s.inv_inertia.push_back(1.0 / (0.4 * m * r * r));
  }
  return s;
}

// The scalar update of the gather stage before it was vectorised.
bool scalar_update(std::size_t first, std::size_t last, double dt, double alpha, State& s) {
  bool bad = false;
  for (std::size_t i = first; i < last; ++i) {
    Vec3 F = s.f[i], T = s.t[i];
    Vec3 xi = s.x[i], vi = s.v[i], wi = s.w[i];
    if (alpha > 0.0) {
      const Vec3 vt = vi + (0.5 * dt * s.inv_mass[i]) * F;
      const Vec3 wt = wi + (0.5 * dt * s.inv_inertia[i]) * T;
      for (int a = 0; a < 3; ++a) {
        const double fv = F[a] * vt[a], tw = T[a] * wt[a];
        const int sf = static_cast<int>(fv > 0.0) - static_cast<int>(fv < 0.0);
        const int st = static_cast<int>(tw > 0.0) - static_cast<int>(tw < 0.0);
        F[a] *= 1.0 - alpha * static_cast<double>(sf);
        T[a] *= 1.0 - alpha * static_cast<double>(st);
      }
    }
    vi += (dt * s.inv_mass[i]) * F;
    wi += (dt * s.inv_inertia[i]) * T;
    xi += dt * vi;
    s.x[i] = xi;
    s.v[i] = vi;
    s.w[i] = wi;
    const Vec3 z = (xi - xi) + (vi - vi) + (wi - wi);
    bad |= !(z.x() + z.y() + z.z() == 0.0);
  }
  return bad;
}

bool vector_update(std::size_t first, std::size_t last, double dt, double alpha, State& s) {
  return dem::leapfrog_update(static_cast<dem::Index>(first), static_cast<dem::Index>(last), dt, alpha,
                              s.f.data(), s.t.data(), s.inv_mass.data(), s.inv_inertia.data(), s.x.data(),
                              s.v.data(), s.w.data());
}

bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

}  // namespace

TEST_CASE("leapfrog update: the vectorised update gives the scalar update's bits", "[leapfrog]") {
  const double dt = 1.22e-6;
  const std::size_t n = 1003;  // not a multiple of 2, 4 or 8 lanes
  for (const double alpha : {0.0, 0.7, 0.3}) {
    INFO("alpha " << alpha);
    const State s0 = random_state(n, 42 + static_cast<std::uint64_t>(10 * alpha));
    State a = s0, b = s0;
    // a few steps, each with its own subrange and the state carried on (the forces kept)
    for (const auto& [first, last] :
         {std::pair{0, 1003}, std::pair{3, 1000}, std::pair{17, 18}, std::pair{0, 1003}}) {
      const bool bad_a = scalar_update(first, last, dt, alpha, a);
      const bool bad_b = vector_update(first, last, dt, alpha, b);
      CHECK_FALSE(bad_a);
      CHECK(bad_b == bad_a);
    }
    CHECK(same_bits(a.x, b.x));
    CHECK(same_bits(a.v, b.v));
    CHECK(same_bits(a.w, b.w));
    CHECK(same_bits(b.f, s0.f));  // the forces are read, not damped in place
    CHECK(same_bits(b.t, s0.t));
    // the update changed something: the test compares moving particles
    CHECK_FALSE(same_bits(b.v, s0.v));
  }
}

TEST_CASE("leapfrog update: an infinite or NaN force is reported, and only the range's", "[leapfrog]") {
  const double dt = 1e-6;
  for (const double bad_value :
       {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()}) {
    for (const double alpha : {0.0, 0.7}) {
      INFO("value " << bad_value << ", alpha " << alpha);
      State s = random_state(40, 7);
      s.f[29].y() = bad_value;
      State r = s;
      CHECK_FALSE(vector_update(0, 29, dt, alpha, s));  // particle 29 is outside the range
      CHECK(vector_update(29, 40, dt, alpha, s));
      CHECK(scalar_update(0, 40, dt, alpha, r));
    }
  }
  State s = random_state(8, 9);
  CHECK_FALSE(vector_update(5, 5, dt, 0.7, s));  // an empty range
}
