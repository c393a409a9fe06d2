// Rotational periodicity: the world is one sector of a ring, theta0 <= theta < theta0 + angle about an
// axis, and repeats every `angle` around it (MercuryDPM's angular periodic boundary; the ring shear cell
// in a sector). theta is measured about `axis` from `ref` (a unit vector normal to the axis).
//
// How the engine uses it (dem/world.cpp):
//   * at every neighbour rebuild a particle outside the sector is moved in: its position, velocity and
//     angular velocity (and last force/torque) rotated by a whole number of sector angles;
//   * a ball-ball pair may act between ball i and the image R^s x_j of ball j (s = -1, 0, +1); the
//     contact is evaluated in i's frame and the force and torque on j rotated back by R^-s;
//   * a ball-wall candidate may act between the wall and the image R^s x_i of the ball, for walls that
//     are not invariant under the rotation (boxes: a flange near a face); a wall that is (a plate normal
//     to the axis, a cylinder about it, a plane normal to it) exists everywhere and is only contacted
//     directly, so it is never counted twice. Ball-wall results live in the wall's (image) frame;
//   * contact histories are carried across rebuilds and wraps in the frame they are evaluated in.
// Requirements (checked by validate_periodic): 0 < angle < 2 pi, and every particle's neighbourhood
// (the interaction range) narrower than the sector, so that a pair meets through one image only.
#pragma once

#include "dem/types.hpp"

namespace dem {

struct RotationalPeriodic {
  bool enabled = false;
  Vec3 axis_point{0, 0, 0};
  Vec3 axis{0, 0, 1};   // unit
  Vec3 ref{1, 0, 0};    // unit, normal to axis: theta = 0
  double theta0 = 0.0;  // first face [rad]
  double angle = 0.0;   // sector angle [rad]

  // angle of x about the axis relative to theta0, in [-pi, pi)
  double theta_rel(const Vec3& x) const;
  // rotation by k sector angles about the axis (a matrix; positions rotate about axis_point)
  Mat3 rotation(int k) const;
  Vec3 rotate_point(const Mat3& r, const Vec3& x) const { return axis_point + r * (x - axis_point); }
  // number of sector angles k that bring x into the sector: theta_rel(rotate(k) x) in [0, angle)
  int wrap_shift(const Vec3& x) const;
  // distances of x from the two face half-planes (theta0 and theta0 + angle): the image shift a
  // neighbour needs to be seen across face A (theta0, seen from near face B) is +1, across face B -1
  double distance_face_a(const Vec3& x) const;
  double distance_face_b(const Vec3& x) const;
};

// Throws DemError when the settings cannot work: angle outside (0, 2 pi), axis or ref not unit/normal,
// or an interaction range `reach` [m] that does not fit in the sector at radius r_min [m] from the axis.
void validate_periodic(const RotationalPeriodic& p, double reach, double r_min);

}  // namespace dem
