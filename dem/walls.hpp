// Analytic walls. Each shape is defined in its reference pose (the world frame at t = 0) and moves
// rigidly: x(t) = axis_point + offset + Q(angle) (x0 - axis_point), with Q the rotation about
// motion.axis by the accumulated angle. A wall only supplies geometry (WallContact: normal, overlap,
// contact point); the same contact-law kernel as for ball-ball contacts then runs with the ball-wall
// parameters (LAMMPS fix wall/gran, HOOMD analytic walls).
#pragma once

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
// Contact of a sphere (centre x, radius r) with the wall in its current pose; `margin` widens the test
// (used to build candidate lists: returns a contact with delta > -margin).
std::optional<WallContact> wall_contact(const Wall& w, const Vec3& x, double r, double margin = 0.0);
// Upper bound on the distance of the wall's surface points from its rotation axis point, so that a
// rotation by d_angle moves no surface point by more than reach * |d_angle| (neighbour-list bound).
double wall_reach(const Wall& w);
// Advances the pose by dt.
void advance_wall(Wall& w, double dt);
// Sets the accumulated rotation angle (and the cached rotation).
void set_wall_angle(Wall& w, double angle);

}  // namespace dem
