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
  // Optional slab lo <= s <= hi along the axis (s = (x - axis_point) . axis): each contact counts with
  // the fraction of its branch segment inside the slab (a branch parallel to the slab's faces counts
  // whole if inside). For the tractions on the slab's planes (sigma_iz) this is exact: averaged over
  // the planes of the slab, the force each plane transmits is the sum over the branches crossing it.
  bool use_slab = false;
  double slab_lo = 0.0, slab_hi = 0.0;
};

// sigma_ij = -(1/V) sum_c F_i^c L_j^c with F^c the force on body 2 by body 1 and L^c = x2 - x1, so a
// compressed contact gives sigma < 0 (tension positive, as PFC). In the cylindrical frame each contact's
// F and L are first rotated into (e_r, e_theta, e_z) at the contact point: averaging Cartesian tensors
// over a ring cancels tau_theta_z. Component order (r, theta, z).
Mat3 contact_stress(const World& w, double volume, const StressOptions& opt = {});

// The two parts of V sigma, each -sum F L over its contacts, before the division by the volume: the
// ball-ball contacts, and the ball-wall contacts (branch vector from the ball centre to the contact point,
// whatever opt.include_walls says). With every ball in static equilibrium, ball_ball + walls equals the
// boundary term sum_walls F ⊗ x over the wall contacts: the average in force balance with the walls'
// loads. ball_ball alone reads low next to walls (the half-branches at the walls are missing).
struct StressSums {
  Mat3 ball_ball = Mat3::Zero();
  Mat3 walls = Mat3::Zero();
};
StressSums contact_stress_sums(const World& w, const StressOptions& opt = {});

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
