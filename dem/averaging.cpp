#include "dem/averaging.hpp"

#include <algorithm>
#include <cmath>

namespace dem {

namespace {
// Orthonormal frame (e_r, e_theta, e_z) at point x about the axis; rows of the returned matrix.
Mat3 cylindrical_basis(const Vec3& x, const Vec3& axis_point, const Vec3& axis) {
  const Vec3 ez = axis.normalized();
  Vec3 rel = x - axis_point;
  Vec3 er = rel - rel.dot(ez) * ez;
  const double rn = er.norm();
  if (rn == 0.0) {
    er = ez.unitOrthogonal();
  } else {
    er /= rn;
  }
  const Vec3 et = ez.cross(er);
  Mat3 b;
  b.row(0) = er;
  b.row(1) = et;
  b.row(2) = ez;
  return b;
}
}  // namespace

StressSums contact_stress_sums(const World& w, const StressOptions& opt) {
  const Particles& P = w.particles;
  const NeighbourData& nb = w.nb;
  StressSums out;
  if (!nb.valid) return out;
  const bool cyl = opt.frame == StressFrame::cylindrical;
  const Vec3 ez = opt.axis.normalized();
  // fraction of the branch from a to a + l inside the slab
  auto slab_weight = [&](const Vec3& a, const Vec3& l) {
    const double s1 = (a - opt.axis_point).dot(ez), ds = l.dot(ez);
    const double lo = std::min(s1, s1 + ds), hi = std::max(s1, s1 + ds);
    if (hi - lo <= 0.0) return (s1 >= opt.slab_lo && s1 <= opt.slab_hi) ? 1.0 : 0.0;
    return std::max(0.0, std::min(hi, opt.slab_hi) - std::max(lo, opt.slab_lo)) / (hi - lo);
  };
  auto add = [&](Mat3& sum, const Vec3& f, const Vec3& a, const Vec3& l, const Vec3& point) {
    if (opt.inside && !opt.inside(point)) return;
    double wgt = 1.0;
    if (opt.use_slab) {
      wgt = slab_weight(a, l);
      if (wgt == 0.0) return;
    }
    if (cyl) {
      const Mat3 b = cylindrical_basis(point, opt.axis_point, opt.axis);
      sum -= wgt * ((b * f) * (b * l).transpose());
    } else {
      sum -= wgt * (f * l.transpose());
    }
  };
  for_each_active_contact(
      w,
      [&](Index i, Index j, Index p) {
        const Vec3 l =
            image_position(w, j, nb.pair_image[p]) - P.x[i];  // body 1 = i, body 2 = j (or its image)
        const Vec3 f = -nb.pair_force[p];                     // force on j by i
        const double ln = l.norm();
        const Vec3 point = P.x[i] + l * (P.radius[i] / (P.radius[i] + P.radius[j])) * (ln > 0 ? 1.0 : 0.0);
        add(out.ball_ball, f, P.x[i], l, point);
      },
      [&](Index i, Index, Index q) {
        const Vec3 xi = image_position(w, i, nb.wall_image[q]);  // the ball's image touching the wall
        add(out.walls, -nb.wall_force[q], xi, nb.wall_point[q] - xi, nb.wall_point[q]);
      });
  return out;
}

Mat3 contact_stress(const World& w, double volume, const StressOptions& opt) {
  if (!(volume > 0.0)) throw DemError("contact_stress: volume must be > 0");
  const StressSums s = contact_stress_sums(w, opt);
  return (opt.include_walls ? Mat3(s.ball_ball + s.walls) : s.ball_ball) / volume;
}

double deviatoric_stress_q(const Mat3& s) {
  const double j2 =
      ((s(0, 0) - s(1, 1)) * (s(0, 0) - s(1, 1)) + (s(1, 1) - s(2, 2)) * (s(1, 1) - s(2, 2)) +
       (s(2, 2) - s(0, 0)) * (s(2, 2) - s(0, 0))) /
          6.0 +
      0.25 * ((s(0, 1) + s(1, 0)) * (s(0, 1) + s(1, 0)) + (s(1, 2) + s(2, 1)) * (s(1, 2) + s(2, 1)) +
              (s(2, 0) + s(0, 2)) * (s(2, 0) + s(0, 2)));
  return std::sqrt(3.0 * j2);
}

double mean_stress_p(const Mat3& s) {
  return -s.trace() / 3.0;
}

double lens_volume(double r1, double r2, double d) {
  if (d >= r1 + r2) return 0.0;
  const double rmin = std::min(r1, r2);
  if (d <= std::abs(r1 - r2)) return 4.0 / 3.0 * kPi * rmin * rmin * rmin;
  const double s = r1 + r2 - d;
  return kPi * s * s * (d * d + 2.0 * d * (r1 + r2) - 3.0 * (r1 - r2) * (r1 - r2)) / (12.0 * d);
}

double solid_volume_in_sphere(const World& w, const Vec3& c, double rm) {
  const Particles& P = w.particles;
  double v = 0.0;
  for (Index i = 0; i < P.size(); ++i) v += lens_volume(P.radius[i], rm, (P.x[i] - c).norm());
  return v;
}

}  // namespace dem
