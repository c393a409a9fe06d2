// VTK PolyData (.vtp, ASCII) snapshots for ParaView: particles as points with radius, velocity, angular
// velocity and id; walls as polygons in their current pose.
#pragma once

#include <string>

#include "dem/world.hpp"

namespace dem {

void write_particles_vtp(const std::string& path, const World& w);
// Infinite shapes are clipped: planes drawn as a square of half-size `extent`.
void write_walls_vtp(const std::string& path, const World& w, double extent = 0.1);

}  // namespace dem
