#include "dem/walls.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace dem {

namespace {

// Contact in the wall's reference frame: x0 is the ball centre mapped back to the reference pose.
std::optional<WallContact> contact_ref(const PlaneWall& s, const Vec3& x, double r, double margin) {
  const double dist = (x - s.point).dot(s.normal);
  const double delta = r - dist;
  if (delta <= -margin || dist < -r) return std::nullopt;
  return WallContact{s.normal, delta, x - dist * s.normal};
}

std::optional<WallContact> contact_ref(const AnnularPlate& s, const Vec3& x, double r, double margin) {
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

std::optional<WallContact> contact_ref(const CylinderWall& s, const Vec3& x, double r, double margin) {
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

std::optional<WallContact> contact_ref(const BoxWall& s, const Vec3& x, double r, double margin) {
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
  Vec3 v = w.motion.velocity;
  if (w.motion.omega != 0.0) v += w.motion.omega * w.motion.axis.normalized().cross(x - wall_axis_point(w));
  return v;
}

std::optional<WallContact> wall_contact(const Wall& w, const Vec3& x, double r, double margin) {
  const bool moved = w.angle != 0.0;
  const Vec3 ap = wall_axis_point(w);
  Mat3 q;
  Vec3 x0;
  if (moved) {
    q = w.rotation;
    x0 = w.motion.axis_point + q.transpose() * (x - ap);
  } else {
    x0 = x - w.offset;
  }
  auto c = std::visit([&](const auto& s) { return contact_ref(s, x0, r, margin); }, w.shape);
  if (!c) return c;
  if (moved) {
    c->n = q * c->n;
    c->point = ap + q * (c->point - w.motion.axis_point);
  } else {
    c->point += w.offset;
  }
  return c;
}

double wall_reach(const Wall& w) {
  return std::visit([&](const auto& s) { return reach_of(s, w.motion.axis_point); }, w.shape);
}

void advance_wall(Wall& w, double dt) {
  w.offset += w.motion.velocity * dt;
  if (w.motion.omega != 0.0) set_wall_angle(w, w.angle + w.motion.omega * dt);
}

}  // namespace dem
