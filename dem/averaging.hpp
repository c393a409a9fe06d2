// Volume averages over a packing: contact stress (Love-Weber / Christoffersen, paper Eq. 4), in
// Cartesian axes or in the local cylindrical frame about an axis; solid volume in a measurement
// sphere with exact sphere-sphere lens volumes.
#pragma once

#include <functional>

#include "dem/world.hpp"

namespace dem {

enum class StressFrame { cartesian, cylindrical };

struct StressOptions {
  StressFrame frame = StressFrame::cartesian;
  Vec3 axis_point{0, 0, 0};  // cylindrical frame: the axis (r, theta, z) is taken about
  Vec3 axis{0, 0, 1};
  bool include_walls = false;  // add ball-wall contacts with branch vector = centre -> contact point
  // Optional filter on the contact point; contacts outside are skipped (measurement regions).
  std::function<bool(const Vec3&)> inside;
};

// sigma_ij = -(1/V) sum_c F_i^c L_j^c with F^c the force on body 2 by body 1 and L^c = x2 - x1, so a
// compressed contact gives sigma < 0 (tension positive, as PFC). In the cylindrical frame each contact's
// F and L are first rotated into (e_r, e_theta, e_z) at the contact point: averaging Cartesian tensors
// over a ring cancels tau_theta_z. Component order (r, theta, z).
Mat3 contact_stress(const World& w, double volume, const StressOptions& opt = {});

// q = sqrt(3 J2) with the standard J2 = (1/6)[(s11-s22)² + (s22-s33)² + (s33-s11)²] + s12² + s23² + s31²
// (the paper's Eq. 5 puts the shear terms inside the 1/6 bracket: a typesetting slip).
double deviatoric_stress_q(const Mat3& s);
// p = -trace/3 (compression positive).
double mean_stress_p(const Mat3& s);

// Volume of the intersection of two spheres (radii r1, r2, centre distance d) [m³].
double lens_volume(double r1, double r2, double d);
// Solid volume of all particles inside the sphere (centre c, radius rm), exact per particle.
double solid_volume_in_sphere(const World& w, const Vec3& c, double rm);

}  // namespace dem
