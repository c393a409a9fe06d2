// Whole-world diagnostics: energies, force balance, overlaps, finiteness.
#pragma once

#include <optional>

#include "dem/world.hpp"

namespace dem {

// Translational + rotational kinetic energy [J] (leapfrog half-step velocities).
double kinetic_energy(const World& w);

// Mean unbalanced-force ratio (PFC "mechanical ratio, average"): mean over particles of |F_net|
// divided by mean over active contacts (ball-ball and ball-wall) of |F_contact|. F_net includes gravity
// and excludes local damping. Returns 0 when there is no contact.
double unbalanced_force_ratio(const World& w);

// Largest overlap / radius over all active contacts (ball-ball: overlap over the smaller radius).
double max_overlap_ratio(const World& w);

// First particle slot whose position, velocity or angular velocity is not finite.
std::optional<Index> find_non_finite(const World& w);

}  // namespace dem
