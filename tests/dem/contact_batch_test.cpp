// The batched ball-ball kernel (dem/contact_batch.hpp) against the scalar contact law (contact_law.hpp,
// the one the analytic verification cases check) with the geometry and torques of the contact-forces
// stage: every output and the updated history must be bitwise equal, for every dashpot mode and rolling
// law, on random contacts that stick and slide, with the special cases of the history rotation (no
// history, history along the normal) and of the constant-torque law (no bending spin), in batches
// whose length is and is not a multiple of the SIMD width. Whichever instruction set the kernel was
// dispatched to on this machine, it must reproduce the scalar bits.
#include "dem/contact_batch.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <random>

#include "dem/contact_law.hpp"

namespace {

using dem::Vec3;

struct Body {
  Vec3 x, v, w;
  double r, m;
};

struct Expected {
  Vec3 force, ti, tj;
  dem::ContactHistory h;
};

// The scalar path, as the contact-forces stage ran it before the batched kernel (world.cpp).
Expected scalar_pair(const dem::LinearParams& p, const dem::ContactModel& model, double dt, const Body& i,
                     const Body& j, dem::ContactHistory h) {
  const Vec3 d = i.x - j.x;
  const double rs = i.r + j.r;
  const double dist = std::sqrt(d.squaredNorm());
  dem::ContactGeom g;
  g.n = d / dist;
  g.delta = rs - dist;
  g.v_rel = (i.v - i.r * i.w.cross(g.n)) - (j.v + j.r * j.w.cross(g.n));
  g.w_rel = i.w - j.w;
  g.r_eff = i.r * j.r / rs;
  g.m_eff = i.m * j.m / (i.m + j.m);
  const dem::ContactOut out = dem::contact_force(p, model, g, dt, h);
  const Vec3 nxs = g.n.cross(out.shear);
  return {out.force, -i.r * nxs + out.moment, -j.r * nxs - out.moment, h};
}

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof(double)) == 0;
}
bool same_bits(const Vec3& a, const Vec3& b) {
  return same_bits(a.x(), b.x()) && same_bits(a.y(), b.y()) && same_bits(a.z(), b.z());
}

Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Vec3 u(g(rng), g(rng), g(rng));
  return u / u.norm();
}

// Lane k's history on a contact of normal n: up to 1.5x its caps (some slide), in the old tangent plane
// (tilted), none, or exactly along the normal (its projection vanishes).
dem::ContactHistory random_history(std::mt19937_64& rng, int k, const Vec3& n, double fs_cap, double mr_cap) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const Vec3 tilt = (n + 0.05 * random_unit(rng)).normalized();
  Vec3 t = random_unit(rng);
  t = (t - t.dot(tilt) * tilt).normalized();
  dem::ContactHistory h;
  if (k % 11 == 5) return h;
  if (k % 13 == 6) {
    h.fs = 0.5 * fs_cap * n;
    h.mr = 0.5 * mr_cap * n;
    return h;
  }
  h.fs = 1.5 * fs_cap * u01(rng) * t;
  h.mr = 1.5 * mr_cap * u01(rng) * tilt.cross(t);
  return h;
}

}  // namespace

TEST_CASE("batched ball-ball kernel: bitwise the scalar contact law, every mode, random contacts") {
  dem::LinearParams p;
  p.kn = 1.2e5;
  p.ks = 6.0e4;
  p.mu = 0.6;
  p.mu_r = 0.35;
  p.beta_n = 0.7;
  p.beta_s = 0.7;
  const double dt = 1.22e-6;
  std::mt19937_64 rng(20261215);
  std::uniform_real_distribution<double> u01(0.0, 1.0);

  int lanes_checked = 0, slipping = 0, rolling_capped = 0;
  for (const auto& [mode_name, mode] : dem::kDashpotModeNames)
    for (const auto rolling :
         {dem::RollingModel::rrlinear, dem::RollingModel::constant_torque, dem::RollingModel::none})
      for (const int count : {dem::kContactBatch, 37, 1}) {
        CAPTURE(mode_name, static_cast<int>(rolling), count);
        dem::ContactModel model;
        model.ball_ball = p;
        model.dashpot_mode = mode;
        model.rolling = rolling;
        dem::PairBatch b;
        b.count = count;
        std::vector<Body> bi(count), bj(count);
        std::vector<dem::ContactHistory> hist(count);
        for (int k = 0; k < count; ++k) {
          Body& i = bi[k];
          Body& j = bj[k];
          i.r = 1.0e-3 + 1.0e-3 * u01(rng);
          j.r = 1.0e-3 + 1.0e-3 * u01(rng);
          i.m = 2600.0 * 4.0 / 3.0 * dem::kPi * i.r * i.r * i.r;
          j.m = 2600.0 * 4.0 / 3.0 * dem::kPi * j.r * j.r * j.r;
          const Vec3 n = random_unit(rng);
          const double rs = i.r + j.r, delta = 0.01 * rs * u01(rng) + 1e-9;
          j.x = Vec3(0.01 * u01(rng), 0.02 * u01(rng), -0.01 * u01(rng));
          i.x = j.x + (rs - delta) * n;
          i.v = 0.2 * random_unit(rng) * u01(rng);
          j.v = 0.2 * random_unit(rng) * u01(rng);
          i.w = 200.0 * random_unit(rng) * u01(rng);
          j.w = (k % 7 == 3) ? i.w : Vec3(200.0 * random_unit(rng) * u01(rng));  // no relative spin
          const double fs_cap = p.mu * p.kn * delta, mr_cap = p.mu_r * (i.r * j.r / rs) * p.kn * delta;
          dem::ContactHistory& h = hist[k];
          h = random_history(rng, k, n, fs_cap, mr_cap);
          const Vec3 d = i.x - j.x;
          b.dx[k] = d.x();
          b.dy[k] = d.y();
          b.dz[k] = d.z();
          b.dist2[k] = d.squaredNorm();
          b.ri[k] = i.r;
          b.rj[k] = j.r;
          b.mi[k] = i.m;
          b.mj[k] = j.m;
          b.vix[k] = i.v.x(), b.viy[k] = i.v.y(), b.viz[k] = i.v.z();
          b.wix[k] = i.w.x(), b.wiy[k] = i.w.y(), b.wiz[k] = i.w.z();
          b.vjx[k] = j.v.x(), b.vjy[k] = j.v.y(), b.vjz[k] = j.v.z();
          b.wjx[k] = j.w.x(), b.wjy[k] = j.w.y(), b.wjz[k] = j.w.z();
          b.fsx[k] = h.fs.x(), b.fsy[k] = h.fs.y(), b.fsz[k] = h.fs.z();
          b.mrx[k] = h.mr.x(), b.mry[k] = h.mr.y(), b.mrz[k] = h.mr.z();
        }
        dem::pair_contact_batch(p, model, dt, b);
        for (int k = 0; k < count; ++k) {
          CAPTURE(k);
          const Expected e = scalar_pair(p, model, dt, bi[k], bj[k], hist[k]);
          REQUIRE(same_bits(Vec3(b.fx[k], b.fy[k], b.fz[k]), e.force));
          REQUIRE(same_bits(Vec3(b.tix[k], b.tiy[k], b.tiz[k]), e.ti));
          REQUIRE(same_bits(Vec3(b.tjx[k], b.tjy[k], b.tjz[k]), e.tj));
          REQUIRE(same_bits(Vec3(b.fsx[k], b.fsy[k], b.fsz[k]), e.h.fs));
          REQUIRE(same_bits(Vec3(b.mrx[k], b.mry[k], b.mrz[k]), e.h.mr));
          ++lanes_checked;
          const double delta = bi[k].r + bj[k].r - std::sqrt(b.dist2[k]);
          if (e.h.fs.norm() >= 0.999999 * p.mu * p.kn * delta) ++slipping;
          if (rolling == dem::RollingModel::rrlinear &&
              e.h.mr.norm() >= 0.999999 * p.mu_r * (bi[k].r * bj[k].r / (bi[k].r + bj[k].r)) * p.kn * delta)
            ++rolling_capped;
        }
      }
  // the random set must reach both sides of both caps, or the comparison proves less than it says
  CHECK(lanes_checked == 4 * 3 * (dem::kContactBatch + 37 + 1));
  CHECK(slipping > lanes_checked / 10);
  CHECK(slipping < lanes_checked * 9 / 10);
  CHECK(rolling_capped > 20);
}

// The ball-wall batch (wall_contact_batch): the walls stage's contact law on ContactGeom lanes, against
// contact_force() itself; the same modes, cap cases and batch lengths, with a parameter set that exercises
// every term and Table 1's ball-wall set (frictionless, undamped: mu = mu_r = beta = 0).
TEST_CASE("batched ball-wall kernel: bitwise contact_force, every mode, random contacts") {
  const dem::LinearParams full{6.42e5, 4.23e5, 0.5, 0.3, 0.7, 0.4};
  const dem::LinearParams table1{6.42e5, 4.23e5, 0.0, 0.0, 0.0, 0.0};
  const double dt = 1.22e-6;
  std::mt19937_64 rng(20261224);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  int lanes_checked = 0, slipping = 0, rolling_capped = 0;
  for (const dem::LinearParams& p : {full, table1})
    for (const auto& [mode_name, mode] : dem::kDashpotModeNames)
      for (const auto rolling :
           {dem::RollingModel::rrlinear, dem::RollingModel::constant_torque, dem::RollingModel::none})
        for (const int count : {dem::kContactBatch, 37, 1}) {
          CAPTURE(p.mu, mode_name, static_cast<int>(rolling), count);
          dem::ContactModel model;
          model.ball_wall = p;
          model.dashpot_mode = mode;
          model.rolling = rolling;
          dem::WallBatch b;
          b.count = count;
          std::vector<dem::ContactGeom> geom(count);
          std::vector<dem::ContactHistory> hist(count);
          for (int k = 0; k < count; ++k) {
            dem::ContactGeom& g = geom[k];
            const double r = 1.0e-3 + 1.0e-3 * u01(rng);
            g.n = random_unit(rng);
            g.delta = 0.01 * r * u01(rng) + 1e-9;
            g.v_rel = 0.2 * random_unit(rng) * u01(rng);
            g.w_rel = (k % 7 == 3) ? Vec3::Zero() : Vec3(200.0 * random_unit(rng) * u01(rng));
            g.r_eff = r;
            g.m_eff = 2600.0 * 4.0 / 3.0 * dem::kPi * r * r * r;
            const double fs_cap = full.mu * p.kn * g.delta, mr_cap = full.mu_r * r * p.kn * g.delta;
            dem::ContactHistory& h = hist[k];
            h = random_history(rng, k, g.n, fs_cap, mr_cap);
            b.nx[k] = g.n.x(), b.ny[k] = g.n.y(), b.nz[k] = g.n.z();
            b.delta[k] = g.delta;
            b.vrx[k] = g.v_rel.x(), b.vry[k] = g.v_rel.y(), b.vrz[k] = g.v_rel.z();
            b.wrx[k] = g.w_rel.x(), b.wry[k] = g.w_rel.y(), b.wrz[k] = g.w_rel.z();
            b.r_eff[k] = g.r_eff;
            b.m_eff[k] = g.m_eff;
            b.fsx[k] = h.fs.x(), b.fsy[k] = h.fs.y(), b.fsz[k] = h.fs.z();
            b.mrx[k] = h.mr.x(), b.mry[k] = h.mr.y(), b.mrz[k] = h.mr.z();
          }
          dem::wall_contact_batch(p, model, dt, b);
          for (int k = 0; k < count; ++k) {
            CAPTURE(k);
            dem::ContactHistory h = hist[k];
            const dem::ContactOut e = dem::contact_force(p, model, geom[k], dt, h);
            REQUIRE(same_bits(Vec3(b.fx[k], b.fy[k], b.fz[k]), e.force));
            REQUIRE(same_bits(Vec3(b.shx[k], b.shy[k], b.shz[k]), e.shear));
            REQUIRE(same_bits(Vec3(b.mx[k], b.my[k], b.mz[k]), e.moment));
            REQUIRE(same_bits(Vec3(b.fsx[k], b.fsy[k], b.fsz[k]), h.fs));
            REQUIRE(same_bits(Vec3(b.mrx[k], b.mry[k], b.mrz[k]), h.mr));
            ++lanes_checked;
            if (e.slipping) ++slipping;
            if (p.mu_r > 0.0 && rolling == dem::RollingModel::rrlinear &&
                h.mr.norm() >= 0.999999 * p.mu_r * geom[k].r_eff * p.kn * geom[k].delta)
              ++rolling_capped;
          }
        }
  CHECK(lanes_checked == 2 * 4 * 3 * (dem::kContactBatch + 37 + 1));
  // with friction, both sides of both caps (frictionless lanes always slide: |Fs| is capped at 0)
  CHECK(slipping > lanes_checked / 2 + lanes_checked / 20);
  CHECK(slipping < lanes_checked * 95 / 100);
  CHECK(rolling_capped > 20);
}
