// The leapfrog update of the gather stage (world.cpp), over a contiguous range of particles, vectorised
// across particles: PFC local damping on the net force and torque, then v(t + dt/2), w and x(t + dt).
//
// Per particle and component it is the arithmetic of the scalar update it replaced, operation for
// operation (no fused multiply-add: -ffp-contract=off; the sign of F v as +1, -1 or +0 in a double instead
// of an int): the same bits, whichever instruction set it was dispatched to (tests/dem/leapfrog_test.cpp).
#pragma once

#include "dem/types.hpp"

namespace dem {

// Particles [first, last): with alpha > 0, F_d = F (1 - alpha sign(F v(t))) per component, v(t) estimated
// as v + F dt / 2m (the same for the torque and the spin); then v += F_d dt / m, w += T_d dt / I,
// x += v dt. f and t are the net force and torque before damping (not changed). Returns true if any updated
// x, v or w is not finite.
bool leapfrog_update(Index first, Index last, double dt, double alpha, const Vec3* f, const Vec3* t,
                     const double* inv_mass, const double* inv_inertia, Vec3* x, Vec3* v, Vec3* w);

}  // namespace dem
