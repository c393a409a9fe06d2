#include "dem/walls.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace dem {

namespace {

double reach_of(const BoxWall& s, const Vec3& axis_point) {
  return (s.center - axis_point).norm() + s.half.norm();
}
double reach_of(const AnnularPlate& s, const Vec3& axis_point) {
  return (s.center - axis_point).norm() + s.r_out;
}
double reach_of(const CylinderWall& s, const Vec3& axis_point) {
  const double ends = std::max(std::abs(s.z_min), std::abs(s.z_max));
  return (s.base - axis_point).norm() + s.radius + (std::isfinite(ends) && ends < 1e20 ? ends : 0.0);
}
double reach_of(const PlaneWall& s, const Vec3& axis_point) {
  return (s.point - axis_point).norm();
}

}  // namespace

Mat3 wall_rotation(const Wall& w) {
  return w.rotation;
}

void set_wall_angle(Wall& w, double angle) {
  w.angle = angle;
  w.rotation = angle == 0.0 ? Mat3::Identity()
                            : Mat3(Eigen::AngleAxisd(angle, w.motion.axis.normalized()).toRotationMatrix());
}

Vec3 wall_axis_point(const Wall& w) {
  return w.motion.axis_point + w.offset;
}

Vec3 wall_velocity_at(const Wall& w, const Vec3& x) {
  return wall_velocity_at(w, wall_pose(w), x);
}

double wall_reach(const Wall& w) {
  return std::visit([&](const auto& s) { return reach_of(s, w.motion.axis_point); }, w.shape);
}

void advance_wall(Wall& w, double dt) {
  w.offset += w.motion.velocity * dt;
  if (w.motion.omega != 0.0) set_wall_angle(w, w.angle + w.motion.omega * dt);
}

}  // namespace dem
