// The contact law as a pure kernel: linear normal/shear springs with incremental shear force and a
// Coulomb cap, critical-ratio dashpots, and rolling resistance (PFC `linear` + `rrlinear`).
// Ball-ball and ball-wall contacts call the same kernel; only the geometry (ContactGeom) and the
// parameter set differ.
//
// Conventions (see the report and tests/verification/README.md):
//   * n is the unit normal from body j to body i (for a wall contact: from the wall to the ball);
//     the kernel returns the force and the rolling moment acting on body i; body j gets the opposite.
//   * overlap delta = R_i + R_j - distance > 0; spring force kn*delta, never tensile.
//   * v_rel = velocity of i's contact point minus velocity of j's contact point; the lever arm of a
//     contact force is the radius (contact point at x_i - R_i n), VALIDATION.md convention 6.
//   * Coulomb limit on the *spring* normal force: |Fs| <= mu kn delta (PFC linear).
//   * Dashpot F_d = -2 beta sqrt(m_c k) v per direction, m_c = m1 m2/(m1+m2) (ball-wall: m_ball).
//     DashpotMode chooses PFC's dp_mode: tension allowed or clipped; shear dashpot on or off in slip.
//   * Rolling: R̄ = R1 R2/(R1+R2) (ball-wall: R_ball), k_r = ks R̄², |M_r| <= mu_r R̄ kn delta.
//     Twisting (the part of the relative spin along n) is not resisted.
#pragma once

#include <cmath>

#include "dem/contact_params.hpp"
#include "dem/types.hpp"

namespace dem {

struct ContactGeom {
  Vec3 n;        // unit normal, from j to i
  double delta;  // overlap [m], > 0 for an active contact
  Vec3 v_rel;    // relative velocity of the contact points, i minus j [m/s]
  Vec3 w_rel;    // relative angular velocity, omega_i - omega_j [rad/s]
  double r_eff;  // R̄ [m]
  double m_eff;  // m_c [kg]
};

struct ContactHistory {
  Vec3 fs = Vec3::Zero();  // shear spring force on i [N]
  Vec3 mr = Vec3::Zero();  // rolling spring moment on i [N m]
};

struct ContactOut {
  Vec3 force;        // total contact force on i [N]
  Vec3 shear;        // its shear part (spring + dashpot) [N]; torque on i is -R_i n x shear
  Vec3 moment;       // rolling moment on i [N m]
  double fn_linear;  // spring normal force kn delta [N]
  bool slipping;     // Coulomb cap active this step
};

// Rotates a stored tangential vector into the plane normal to n, keeping its magnitude (the contact
// plane turns as the bodies move; PFC and LIGGGHTS both keep |Fs| on rotation).
inline Vec3 rotate_into_plane(const Vec3& a, const Vec3& n) {
  const double mag2 = a.squaredNorm();
  if (mag2 == 0.0) return a;
  Vec3 p = a - a.dot(n) * n;
  const double pm2 = p.squaredNorm();
  if (pm2 == 0.0) return Vec3::Zero();
  return p * std::sqrt(mag2 / pm2);
}

inline ContactOut contact_force(const LinearParams& p, const ContactModel& model, const ContactGeom& g,
                                double dt, ContactHistory& h) {
  ContactOut out;
  const Vec3& n = g.n;
  const double vn = g.v_rel.dot(n);  // < 0 when approaching
  const Vec3 vs = g.v_rel - vn * n;

  // normal: spring + dashpot
  const double fn_lin = p.kn * g.delta;
  const double fn_damp = -2.0 * p.beta_n * std::sqrt(g.m_eff * p.kn) * vn;
  double fn = fn_lin + fn_damp;
  const bool no_tension =
      model.dashpot_mode == DashpotMode::no_tension || model.dashpot_mode == DashpotMode::no_tension_slip;
  if (no_tension && fn < 0.0) fn = 0.0;

  // shear: rotate the stored spring force into the current tangent plane, increment, Coulomb cap
  Vec3 fs = rotate_into_plane(h.fs, n) - p.ks * dt * vs;
  const double fs_max = p.mu * fn_lin;
  const double fs_mag2 = fs.squaredNorm();
  bool slipping = false;
  if (fs_mag2 > fs_max * fs_max) {
    slipping = true;
    fs = fs_mag2 > 0.0 ? Vec3(fs * (fs_max / std::sqrt(fs_mag2))) : Vec3(Vec3::Zero());
  }
  h.fs = fs;
  const bool slip_mode =
      model.dashpot_mode == DashpotMode::slip || model.dashpot_mode == DashpotMode::no_tension_slip;
  Vec3 shear = fs;
  if (p.beta_s > 0.0 && !(slip_mode && slipping)) shear -= 2.0 * p.beta_s * std::sqrt(g.m_eff * p.ks) * vs;

  // rolling resistance
  Vec3 moment = Vec3::Zero();
  if (p.mu_r > 0.0 && model.rolling != RollingModel::none) {
    const Vec3 wb = g.w_rel - g.w_rel.dot(n) * n;  // bending part; twist not resisted
    const double m_max = p.mu_r * g.r_eff * fn_lin;
    if (model.rolling == RollingModel::rrlinear) {
      const double kr = p.ks * g.r_eff * g.r_eff;
      Vec3 mr = rotate_into_plane(h.mr, n) - kr * dt * wb;
      const double mr2 = mr.squaredNorm();
      if (mr2 > m_max * m_max) mr *= m_max / std::sqrt(mr2);
      h.mr = mr;
      moment = mr;
    } else {
      const double wn = wb.norm();
      if (wn > 0.0) moment = -m_max / wn * wb;
    }
  }

  out.force = fn * n + shear;
  out.shear = shear;
  out.moment = moment;
  out.fn_linear = fn_lin;
  out.slipping = slipping;
  return out;
}

}  // namespace dem
