#include "dem/periodic.hpp"

#include <cmath>

namespace dem {

namespace {
Vec3 ref2(const RotationalPeriodic& p) {
  return p.axis.cross(p.ref);
}
}  // namespace

double RotationalPeriodic::theta_rel(const Vec3& x) const {
  const Vec3 d = x - axis_point;
  double t = std::atan2(d.dot(ref2(*this)), d.dot(ref)) - theta0;  // in (-3 pi, pi]
  while (t < -kPi) t += 2.0 * kPi;
  while (t >= kPi) t -= 2.0 * kPi;
  return t;  // in [-pi, pi)
}

Mat3 RotationalPeriodic::rotation(int k) const {
  if (k == 0) return Mat3::Identity();
  return Eigen::AngleAxisd(k * angle, axis).toRotationMatrix();
}

int RotationalPeriodic::wrap_shift(const Vec3& x) const {
  double t = theta_rel(x);      // [-pi, pi)
  if (t < 0.0) t += 2.0 * kPi;  // [0, 2 pi)
  if (t < angle) return 0;
  // outside: past face B by `beyond`, or short of face A by `before`; turn across the nearer face
  const double beyond = t - angle, before = 2.0 * kPi - t;
  if (beyond <= before) return -(1 + static_cast<int>(std::floor(beyond / angle)));
  return static_cast<int>(std::ceil(before / angle));
}

double RotationalPeriodic::distance_face_a(const Vec3& x) const {
  // face A: the half-plane at theta0; its in-plane normal points into the sector
  const double c = std::cos(theta0), s = std::sin(theta0);
  const Vec3 e_dir = c * ref + s * ref2(*this);    // along the face, away from the axis
  const Vec3 e_norm = -s * ref + c * ref2(*this);  // normal, into the sector
  const Vec3 d = x - axis_point;
  const double along = d.dot(e_dir), across = d.dot(e_norm);
  return along >= 0.0 ? std::abs(across) : std::hypot(along, across);
}

double RotationalPeriodic::distance_face_b(const Vec3& x) const {
  const double c = std::cos(theta0 + angle), s = std::sin(theta0 + angle);
  const Vec3 e_dir = c * ref + s * ref2(*this);
  const Vec3 e_norm = -s * ref + c * ref2(*this);
  const Vec3 d = x - axis_point;
  const double along = d.dot(e_dir), across = d.dot(e_norm);
  return along >= 0.0 ? std::abs(across) : std::hypot(along, across);
}

void validate_periodic(const RotationalPeriodic& p, double reach, double r_min) {
  if (!p.enabled) return;
  if (!(p.angle > 0.0 && p.angle < 2.0 * kPi))
    throw DemError("rotational periodicity: the sector angle must be in (0, 2 pi)");
  if (std::abs(p.axis.norm() - 1.0) > 1e-12 || std::abs(p.ref.norm() - 1.0) > 1e-12 ||
      std::abs(p.axis.dot(p.ref)) > 1e-12)
    throw DemError("rotational periodicity: axis and ref must be unit vectors, ref normal to the axis");
  // a pair must meet through one image only: the sector's width at the innermost radius must exceed twice
  // the interaction range
  const double width = p.angle < kPi ? 2.0 * r_min * std::sin(0.5 * p.angle) : 2.0 * r_min;
  if (!(width > 2.0 * reach))
    throw DemError("rotational periodicity: the sector is too narrow for the interaction range (chord " +
                   std::to_string(width) + " m at the inner radius, need > " + std::to_string(2.0 * reach) +
                   " m)");
}

}  // namespace dem
