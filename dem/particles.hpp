// Particle state as a structure of arrays. Index = slot after the last spatial sort; `id` is the
// persistent particle id given at insertion (contact history and outputs are keyed by it).
#pragma once

#include <vector>

#include "dem/types.hpp"

namespace dem {

struct Particles {
  std::vector<Vec3> x;              // position [m]            (n)
  std::vector<Vec3> v;              // velocity [m/s]          (n)
  std::vector<Vec3> w;              // angular velocity [rad/s] (n)
  std::vector<Vec3> f;              // net force of the last step [N]   (n)
  std::vector<Vec3> t;              // net torque of the last step [N m] (n)
  std::vector<double> radius;       // [m]
  std::vector<double> mass;         // [kg]
  std::vector<double> inv_mass;     // [1/kg]
  std::vector<double> inv_inertia;  // 1 / (0.4 m R²) [1/(kg m²)]
  std::vector<Index> id;            // persistent id

  Index size() const { return static_cast<Index>(x.size()); }

  // Adds a solid sphere of density rho [kg/m³]; returns its persistent id.
  Index add_sphere(const Vec3& pos, double r, double rho, const Vec3& vel = Vec3::Zero(),
                   const Vec3& omega = Vec3::Zero());

  // Reorders every array so that new slot k holds old slot perm[k].
  void permute(const std::vector<Index>& perm);

  // Slot of each persistent id (id -> slot).
  std::vector<Index> slot_of_id() const;
};

}  // namespace dem
