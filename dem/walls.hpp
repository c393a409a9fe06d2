// Analytic walls. Each shape is defined in its reference pose (the world frame at t = 0) and moves
// rigidly: x(t) = axis_point + offset + Q(angle) (x0 - axis_point), with Q the rotation about
// motion.axis by the accumulated angle. A wall only supplies geometry (WallContact: normal, overlap,
// contact point); the same contact-law kernel as for ball-ball contacts then runs with the ball-wall
// parameters (LAMMPS fix wall/gran, HOOMD analytic walls).
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <variant>

#include "dem/types.hpp"

namespace dem {

// Infinite plane; the ball lives on the +normal side (one-sided).
struct PlaneWall {
  Vec3 point{0, 0, 0};
  Vec3 normal{0, 0, 1};
};

// Zero-thickness annulus between r_in and r_out in the plane through `center` normal to `normal`.
// Two-sided: contact with the nearest point of the annular patch, edges included.
struct AnnularPlate {
  Vec3 center{0, 0, 0};
  Vec3 normal{0, 0, 1};
  double r_in = 0.0;
  double r_out = 1.0;
};

// Cylinder of `radius` about the axis through `base` along `axis`, between axial coordinates
// z_min and z_max (measured from base). inside = true: balls are inside and pushed inwards (a ring's
// outer wall); inside = false: balls are outside (a ring's inner wall). Beyond the axial ends the
// contact is with the rim circle.
struct CylinderWall {
  Vec3 base{0, 0, 0};
  Vec3 axis{0, 0, 1};
  double radius = 1.0;
  double z_min = -1e30;
  double z_max = 1e30;
  bool inside = true;
};

// Solid box (e.g. a flange): centre, orthonormal axes as columns, half extents. Contact from outside;
// a ball centre inside the box is pushed out through the nearest face.
struct BoxWall {
  Vec3 center{0, 0, 0};
  Mat3 axes = Mat3::Identity();
  Vec3 half{0.5, 0.5, 0.5};
};

using WallShape = std::variant<PlaneWall, AnnularPlate, CylinderWall, BoxWall>;

// Rigid motion: translation velocity plus rotation at omega [rad/s] about the axis through
// axis_point (which itself translates with the wall).
struct WallMotion {
  Vec3 velocity{0, 0, 0};
  Vec3 axis_point{0, 0, 0};
  Vec3 axis{0, 0, 1};
  double omega = 0.0;
};

struct Wall {
  std::string name;
  WallShape shape;
  WallMotion motion;
  Vec3 offset{0, 0, 0};              // accumulated translation [m]
  double angle = 0.0;                // accumulated rotation about motion.axis [rad]
  Mat3 rotation = Mat3::Identity();  // Q(angle), kept in step with `angle` by advance_wall/set_wall_angle
  Vec3 force{0, 0, 0};               // force exerted by the balls on the wall, last step [N]
  Vec3 torque{0, 0, 0};              // their torque about the current axis point, last step [N m]
  int contacts = 0;                  // active ball contacts, last step
};

struct WallContact {
  Vec3 n;        // unit normal, from the wall to the ball
  double delta;  // overlap [m]
  Vec3 point;    // contact point on the wall surface [m]
};

// Current rotation of a wall and the current position of its axis point.
Mat3 wall_rotation(const Wall& w);
Vec3 wall_axis_point(const Wall& w);
// Velocity of the wall's material point at x.
Vec3 wall_velocity_at(const Wall& w, const Vec3& x);
// A wall's current pose as the contact test and the wall's velocity use it: taken once (wall_pose), then
// many contacts evaluated against it (the walls stage evaluates thousands per step).
struct WallPose {
  bool moved = false;        // rotated away from the reference pose (angle != 0)
  Vec3 axis_point{0, 0, 0};  // current axis point: motion.axis_point + offset
  Mat3 rotation = Mat3::Identity();
  Vec3 axis_unit{0, 0, 1};  // motion.axis normalised
};
inline WallPose wall_pose(const Wall& w) {
  return WallPose{w.angle != 0.0, w.motion.axis_point + w.offset, w.rotation, w.motion.axis.normalized()};
}
// Velocity of the wall's material point at x, the wall in the given pose.
inline Vec3 wall_velocity_at(const Wall& w, const WallPose& pose, const Vec3& x) {
  Vec3 v = w.motion.velocity;
  if (w.motion.omega != 0.0) v += w.motion.omega * pose.axis_unit.cross(x - pose.axis_point);
  return v;
}
// Contact of a sphere (centre x, radius r) with the wall in its current pose; `margin` widens the test
// (used to build candidate lists: returns a contact with delta > -margin).
inline std::optional<WallContact> wall_contact(const Wall& w, const WallPose& pose, const Vec3& x, double r,
                                               double margin = 0.0);
inline std::optional<WallContact> wall_contact(const Wall& w, const Vec3& x, double r, double margin = 0.0) {
  return wall_contact(w, wall_pose(w), x, r, margin);
}
// Upper bound on the distance of the wall's surface points from its rotation axis point, so that a
// rotation by d_angle moves no surface point by more than reach * |d_angle| (neighbour-list bound).
double wall_reach(const Wall& w);
// Advances the pose by dt.
void advance_wall(Wall& w, double dt);
// Sets the accumulated rotation angle (and the cached rotation).
void set_wall_angle(Wall& w, double angle);

// ---- inline definitions (the walls stage evaluates them per candidate, so they are inlined there) ----

namespace detail {

// Contact in the wall's reference frame: x0 is the ball centre mapped back to the reference pose.
[[gnu::always_inline]] inline std::optional<WallContact> contact_ref(const PlaneWall& s, const Vec3& x,
                                                                     double r, double margin) {
  const double dist = (x - s.point).dot(s.normal);
  const double delta = r - dist;
  if (delta <= -margin || dist < -r) return std::nullopt;
  return WallContact{s.normal, delta, x - dist * s.normal};
}

[[gnu::always_inline]] inline std::optional<WallContact> contact_ref(const AnnularPlate& s, const Vec3& x,
                                                                     double r, double margin) {
  const Vec3 rel = x - s.center;
  const double h = rel.dot(s.normal);
  if (std::abs(h) >= r + margin) return std::nullopt;
  const Vec3 radial = rel - h * s.normal;
  const double rho = radial.norm();
  double rho_c = std::clamp(rho, s.r_in, s.r_out);
  Vec3 q;
  if (rho > 0.0) {
    q = s.center + radial * (rho_c / rho);
  } else {
    q = s.center;  // on the axis: only possible if r_in == 0
    rho_c = 0.0;
  }
  const Vec3 d = x - q;
  const double dist = d.norm();
  const double delta = r - dist;
  if (delta <= -margin) return std::nullopt;
  const Vec3 n = dist > 0.0 ? Vec3(d / dist) : (h >= 0.0 ? s.normal : Vec3(-s.normal));
  return WallContact{n, delta, q};
}

[[gnu::always_inline]] inline std::optional<WallContact> contact_ref(const CylinderWall& s, const Vec3& x,
                                                                     double r, double margin) {
  const Vec3 rel = x - s.base;
  const double a = rel.dot(s.axis);
  const Vec3 radial = rel - a * s.axis;
  const double rho = radial.norm();
  if (rho == 0.0) return std::nullopt;  // on the axis: no defined normal
  const Vec3 e_rho = radial / rho;
  if (a >= s.z_min && a <= s.z_max) {
    const double gap = s.inside ? s.radius - rho : rho - s.radius;
    const double delta = r - gap;
    if (delta <= -margin || gap < -r) return std::nullopt;
    const Vec3 n = s.inside ? Vec3(-e_rho) : e_rho;
    return WallContact{n, delta, s.base + a * s.axis + s.radius * e_rho};
  }
  const double a_c = std::clamp(a, s.z_min, s.z_max);
  const Vec3 q = s.base + a_c * s.axis + s.radius * e_rho;
  const Vec3 d = x - q;
  const double dist = d.norm();
  const double delta = r - dist;
  if (delta <= -margin || dist == 0.0) return std::nullopt;
  return WallContact{d / dist, delta, q};
}

[[gnu::always_inline]] inline std::optional<WallContact> contact_ref(const BoxWall& s, const Vec3& x,
                                                                     double r, double margin) {
  const Vec3 p = s.axes.transpose() * (x - s.center);
  const double reach = r + margin;
  if (std::abs(p.x()) >= s.half.x() + reach || std::abs(p.y()) >= s.half.y() + reach ||
      std::abs(p.z()) >= s.half.z() + reach)
    return std::nullopt;
  const Vec3 q = p.cwiseMax(-s.half).cwiseMin(s.half);
  const Vec3 d = p - q;
  const double dist = d.norm();
  if (dist > 0.0) {
    const double delta = r - dist;
    if (delta <= -margin) return std::nullopt;
    return WallContact{s.axes * (d / dist), delta, s.center + s.axes * q};
  }
  // centre inside the box: leave through the face with the smallest depth
  int k = 0;
  double best = s.half.x() - std::abs(p.x());
  for (int c = 1; c < 3; ++c) {
    const double depth = s.half[c] - std::abs(p[c]);
    if (depth < best) {
      best = depth;
      k = c;
    }
  }
  Vec3 nl = Vec3::Zero();
  nl[k] = p[k] >= 0.0 ? 1.0 : -1.0;
  Vec3 ql = p;
  ql[k] = nl[k] * s.half[k];
  return WallContact{s.axes * nl, r + best, s.center + s.axes * ql};
}

}  // namespace detail

// The contact with a wall whose shape the caller knows (the walls stage dispatches on the shape once per
// wall, not once per candidate): wall_contact() without the std::visit, the same arithmetic.
template <class Shape>
[[gnu::always_inline]] inline std::optional<WallContact> shape_contact(const Shape& s, const Wall& w,
                                                                       const WallPose& pose, const Vec3& x,
                                                                       double r, double margin = 0.0) {
  Vec3 x0;
  if (pose.moved) {
    x0 = w.motion.axis_point + pose.rotation.transpose() * (x - pose.axis_point);
  } else {
    x0 = x - w.offset;
  }
  auto c = detail::contact_ref(s, x0, r, margin);
  if (!c) return c;
  if (pose.moved) {
    c->n = pose.rotation * c->n;
    c->point = pose.axis_point + pose.rotation * (c->point - w.motion.axis_point);
  } else {
    c->point += w.offset;
  }
  return c;
}

inline std::optional<WallContact> wall_contact(const Wall& w, const WallPose& pose, const Vec3& x, double r,
                                               double margin) {
  return std::visit([&](const auto& s) { return shape_contact(s, w, pose, x, r, margin); }, w.shape);
}

}  // namespace dem
