// The batched contact law, ball-ball and ball-wall. Every line mirrors contact_force() (contact_law.hpp)
// and, for the pairs, the geometry and torques of the contact-forces stage (world.cpp), with the same
// association of every product and sum (Eigen's 3-vector dot is (a0 b0 + a1 b1) + a2 b2, its cross product
// the textbook one), branches turned into selects. The file is compiled with -ffp-contract=off and
// -fno-math-errno (dem/CMakeLists.txt): no lane fuses a multiply-add the scalar kernel does not, and sqrt
// vectorises. Dispatched at load time to AVX-512, AVX2 or the baseline: all three give the same bits.
#include "dem/contact_batch.hpp"

#include <cmath>

namespace dem {

namespace {

inline double dot3(double ax, double ay, double az, double bx, double by, double bz) {
  return ax * bx + ay * by + az * bz;
}

// rotate_into_plane() of contact_law.hpp on one lane: (x, y, z) projected on the plane normal to n and
// rescaled to its old length, in place (unchanged if zero; zero if it lay along n).
[[gnu::always_inline]] inline void rotate_lane(double& x, double& y, double& z, double nx, double ny,
                                               double nz) {
  const double mag2 = dot3(x, y, z, x, y, z);
  const double an = dot3(x, y, z, nx, ny, nz);
  const double px = x - an * nx, py = y - an * ny, pz = z - an * nz;
  const double pm2 = dot3(px, py, pz, px, py, pz);
  const double scale = std::sqrt(mag2 / pm2);
  const bool keep = mag2 == 0.0, zero = pm2 == 0.0;
  const double qx = px * scale, qy = py * scale, qz = pz * scale;
  x = keep ? x : (zero ? 0.0 : qx);
  y = keep ? y : (zero ? 0.0 : qy);
  z = keep ? z : (zero ? 0.0 : qz);
}

// What the law gives one lane: the total normal force, the shear force (spring + dashpot) and the rolling
// moment on body i.
struct LaneOut {
  double fn, shx, shy, shz, mx, my, mz;
};

// The contact law on lane k of a batch from the contact geometry on, contact_force() operation for
// operation: unit normal n (j to i), overlap, relative velocity of the contact points vr and relative spin
// wr, R̄ and m_c; the lane's history (b.fsx.. b.mrz, the same members in both batches) is updated in place.
template <bool NoTension, bool SlipMode, bool ShearDashpot, RollingModel Rolling, class Batch>
[[gnu::always_inline]] inline LaneOut law_lane(const LinearParams& p, double dt, Batch& b, int k, double nx,
                                               double ny, double nz, double delta, double vrx, double vry,
                                               double vrz, double wrx, double wry, double wrz, double r_eff,
                                               double m_eff) {
  constexpr bool no_tension = NoTension, slip_mode = SlipMode, shear_dashpot = ShearDashpot;
  constexpr bool rr = Rolling == RollingModel::rrlinear;
  constexpr bool constant_torque = Rolling == RollingModel::constant_torque;
  const double kn = p.kn, ks = p.ks, mu = p.mu, mu_r = p.mu_r;
  const double cn = -2.0 * p.beta_n, cs = 2.0 * p.beta_s, ks_dt = p.ks * dt;
  LaneOut out;

  // normal: spring + dashpot
  const double vn = dot3(vrx, vry, vrz, nx, ny, nz);
  const double vsx = vrx - vn * nx, vsy = vry - vn * ny, vsz = vrz - vn * nz;
  const double fn_lin = kn * delta;
  const double fn_damp = cn * std::sqrt(m_eff * kn) * vn;
  double fn = fn_lin + fn_damp;
  fn = (no_tension & (fn < 0.0)) ? 0.0 : fn;
  out.fn = fn;

  // shear: the stored spring force rotated into the tangent plane (magnitude kept), incremented, capped
  double fsx = b.fsx[k], fsy = b.fsy[k], fsz = b.fsz[k];
  rotate_lane(fsx, fsy, fsz, nx, ny, nz);
  fsx = fsx - ks_dt * vsx;
  fsy = fsy - ks_dt * vsy;
  fsz = fsz - ks_dt * vsz;
  const double fs_max = mu * fn_lin;
  const double fs_mag2 = dot3(fsx, fsy, fsz, fsx, fsy, fsz);
  const bool slipping = fs_mag2 > fs_max * fs_max;  // then fs_mag2 > 0
  const double cap = fs_max / std::sqrt(fs_mag2);
  const double cx = fsx * cap, cy = fsy * cap, cz = fsz * cap;
  fsx = slipping ? cx : fsx;
  fsy = slipping ? cy : fsy;
  fsz = slipping ? cz : fsz;
  b.fsx[k] = fsx;
  b.fsy[k] = fsy;
  b.fsz[k] = fsz;
  const bool damp_shear = shear_dashpot & !(slip_mode & slipping);
  const double c_s = cs * std::sqrt(m_eff * ks);
  const double dsx = fsx - c_s * vsx, dsy = fsy - c_s * vsy, dsz = fsz - c_s * vsz;
  out.shx = damp_shear ? dsx : fsx;
  out.shy = damp_shear ? dsy : fsy;
  out.shz = damp_shear ? dsz : fsz;

  // rolling resistance on the bending part of the relative spin (twist not resisted)
  const double wn_ = dot3(wrx, wry, wrz, nx, ny, nz);
  const double wbx = wrx - wn_ * nx, wby = wry - wn_ * ny, wbz = wrz - wn_ * nz;
  const double m_max = mu_r * r_eff * fn_lin;
  // rrlinear: incremental spring k_r = k_s R̄², capped
  const double mrx = b.mrx[k], mry = b.mry[k], mrz = b.mrz[k];
  double ix = mrx, iy = mry, iz = mrz;
  rotate_lane(ix, iy, iz, nx, ny, nz);
  const double kr_dt = ks * r_eff * r_eff * dt;
  double ux = ix - kr_dt * wbx, uy = iy - kr_dt * wby, uz = iz - kr_dt * wbz;
  const double u2 = dot3(ux, uy, uz, ux, uy, uz);
  const double ucap = m_max / std::sqrt(u2);
  const bool over = u2 > m_max * m_max;
  const double vx = ux * ucap, vy = uy * ucap, vz = uz * ucap;
  ux = over ? vx : ux;
  uy = over ? vy : uy;
  uz = over ? vz : uz;
  b.mrx[k] = rr ? ux : mrx;
  b.mry[k] = rr ? uy : mry;
  b.mrz[k] = rr ? uz : mrz;
  // constant torque: -mu_r R̄ F_n along the bending spin
  const double wbn = std::sqrt(dot3(wbx, wby, wbz, wbx, wby, wbz));
  const double ct = -m_max / wbn;
  const bool ct_on = constant_torque & (wbn > 0.0);
  const double tx = ct * wbx, ty = ct * wby, tz = ct * wbz;
  out.mx = rr ? ux : (ct_on ? tx : 0.0);
  out.my = rr ? uy : (ct_on ? ty : 0.0);
  out.mz = rr ? uz : (ct_on ? tz : 0.0);
  return out;
}

// One instantiation per combination of the modes, so that no branch is left in the loop (GCC vectorises
// only loops whose conditions it can turn into selects; loop-invariant mode flags stop it).
template <bool NoTension, bool SlipMode, bool ShearDashpot, RollingModel Rolling>
[[gnu::always_inline]] inline void batch_loop(const LinearParams& p, double dt, PairBatch& b) {
  const int count = b.count;
#pragma omp simd
  for (int k = 0; k < count; ++k) {
    // geometry: n from j to i, overlap, relative velocity of the contact points and relative spin
    const double ri = b.ri[k], rj = b.rj[k];
    const double rs = ri + rj;
    const double dist = std::sqrt(b.dist2[k]);
    const double nx = b.dx[k] / dist, ny = b.dy[k] / dist, nz = b.dz[k] / dist;
    const double delta = rs - dist;
    const double wix = b.wix[k], wiy = b.wiy[k], wiz = b.wiz[k];
    const double wjx = b.wjx[k], wjy = b.wjy[k], wjz = b.wjz[k];
    const double cix = wiy * nz - wiz * ny, ciy = wiz * nx - wix * nz, ciz = wix * ny - wiy * nx;
    const double cjx = wjy * nz - wjz * ny, cjy = wjz * nx - wjx * nz, cjz = wjx * ny - wjy * nx;
    const double vrx = (b.vix[k] - ri * cix) - (b.vjx[k] + rj * cjx);
    const double vry = (b.viy[k] - ri * ciy) - (b.vjy[k] + rj * cjy);
    const double vrz = (b.viz[k] - ri * ciz) - (b.vjz[k] + rj * cjz);
    const double wrx = wix - wjx, wry = wiy - wjy, wrz = wiz - wjz;
    const double r_eff = ri * rj / rs;
    const double m_eff = b.mi[k] * b.mj[k] / (b.mi[k] + b.mj[k]);

    const LaneOut o = law_lane<NoTension, SlipMode, ShearDashpot, Rolling>(
        p, dt, b, k, nx, ny, nz, delta, vrx, vry, vrz, wrx, wry, wrz, r_eff, m_eff);

    // force on i; torque on i and j: -R n x shear -/+ the rolling moment
    b.fx[k] = o.fn * nx + o.shx;
    b.fy[k] = o.fn * ny + o.shy;
    b.fz[k] = o.fn * nz + o.shz;
    const double nsx = ny * o.shz - nz * o.shy, nsy = nz * o.shx - nx * o.shz, nsz = nx * o.shy - ny * o.shx;
    b.tix[k] = -ri * nsx + o.mx;
    b.tiy[k] = -ri * nsy + o.my;
    b.tiz[k] = -ri * nsz + o.mz;
    b.tjx[k] = -rj * nsx - o.mx;
    b.tjy[k] = -rj * nsy - o.my;
    b.tjz[k] = -rj * nsz - o.mz;
  }
}

// The wall batch: the geometry is the caller's, the law the same lane function.
template <bool NoTension, bool SlipMode, bool ShearDashpot, RollingModel Rolling>
[[gnu::always_inline]] inline void batch_loop(const LinearParams& p, double dt, WallBatch& b) {
  const int count = b.count;
#pragma omp simd
  for (int k = 0; k < count; ++k) {
    const double nx = b.nx[k], ny = b.ny[k], nz = b.nz[k];
    const LaneOut o = law_lane<NoTension, SlipMode, ShearDashpot, Rolling>(
        p, dt, b, k, nx, ny, nz, b.delta[k], b.vrx[k], b.vry[k], b.vrz[k], b.wrx[k], b.wry[k], b.wrz[k],
        b.r_eff[k], b.m_eff[k]);
    // contact_force(): force = fn n + shear (Eigen: fn * n, then + shear, per component)
    b.fx[k] = o.fn * nx + o.shx;
    b.fy[k] = o.fn * ny + o.shy;
    b.fz[k] = o.fn * nz + o.shz;
    b.shx[k] = o.shx;
    b.shy[k] = o.shy;
    b.shz[k] = o.shz;
    b.mx[k] = o.mx;
    b.my[k] = o.my;
    b.mz[k] = o.mz;
  }
}

template <bool NoTension, bool SlipMode, bool ShearDashpot, class Batch>
[[gnu::always_inline]] inline void batch_rolling(const LinearParams& p, RollingModel rolling, double dt,
                                                 Batch& b) {
  switch (rolling) {
    case RollingModel::rrlinear:
      return batch_loop<NoTension, SlipMode, ShearDashpot, RollingModel::rrlinear>(p, dt, b);
    case RollingModel::constant_torque:
      return batch_loop<NoTension, SlipMode, ShearDashpot, RollingModel::constant_torque>(p, dt, b);
    case RollingModel::none:
      return batch_loop<NoTension, SlipMode, ShearDashpot, RollingModel::none>(p, dt, b);
  }
}

template <bool NoTension, bool SlipMode, class Batch>
[[gnu::always_inline]] inline void batch_dashpot(const LinearParams& p, RollingModel rolling, double dt,
                                                 Batch& b) {
  if (p.beta_s > 0.0) return batch_rolling<NoTension, SlipMode, true>(p, rolling, dt, b);
  return batch_rolling<NoTension, SlipMode, false>(p, rolling, dt, b);
}

template <class Batch>
[[gnu::always_inline]] inline void batch_modes(const LinearParams& p, const ContactModel& model, double dt,
                                               Batch& b) {
  // no rolling moment at mu_r = 0, whatever the law (as contact_force)
  const RollingModel rolling = p.mu_r > 0.0 ? model.rolling : RollingModel::none;
  switch (model.dashpot_mode) {
    case DashpotMode::full:
      return batch_dashpot<false, false>(p, rolling, dt, b);
    case DashpotMode::no_tension:
      return batch_dashpot<true, false>(p, rolling, dt, b);
    case DashpotMode::slip:
      return batch_dashpot<false, true>(p, rolling, dt, b);
    case DashpotMode::no_tension_slip:
      return batch_dashpot<true, true>(p, rolling, dt, b);
  }
}

}  // namespace

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#endif
void pair_contact_batch(const LinearParams& p, const ContactModel& model, double dt, PairBatch& b) {
  batch_modes(p, model, dt, b);
}

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#endif
void wall_contact_batch(const LinearParams& p, const ContactModel& model, double dt, WallBatch& b) {
  batch_modes(p, model, dt, b);
}

}  // namespace dem
