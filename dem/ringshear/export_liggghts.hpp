// A prepared ring-shear specimen and its cell, written for LIGGGHTS 3.8 (the peer deck in
// tests/peers/liggghts/): the balls for read_data, the walls as STL meshes generated from the cell
// configuration, and the contact law and loading as LIGGGHTS variables.
//
// Files in dir:
//   specimen.data   read_data file (atom_style granular): Atoms "id type diameter density x y z" (type 1
//                   = balls; type 2 = the walls' material), Velocities "id vx vy vz wx wy wz"
//   bottom.stl      bottom platen (annulus at z = 0) with its flanges standing on it (rotates)
//   top.stl         top platen (annulus at the current top height) with its flanges hanging (servo)
//   inner.stl, outer.stl  the fixed cylinders
//   specimen.in     LIGGGHTS `variable` lines: box, cell, loading, Table 1 mapped to model
//                   hooke/stiffness + rolling_friction epsd2, servo gain (the mapping is in
//                   tests/peers/liggghts/README.md)
// The flanges are the project's boxes (radial length r_out - r_in, flange_thickness, flange_height,
// centred at the mean radius at angle 2 pi k / n) without the faces the balls cannot reach (against the
// plate and the cylinders), in pieces of <= 12.5 mm along the radius. The meshes are as coarse as the
// geometry allows (LIGGGHTS' cost grows with the triangles of a moving mesh): plates in sectors of
// <= 10 deg (a multiple of the flange count) and rings of <= 25 mm, whose polygonal edges stay within
// 0.3 mm of the cylinders, less than a ball radius, so every ball's contact point with a plate is on
// it; cylinders in facets of <= 1.5 mm chord (sag <= 4 µm at R = 75 mm, about the ball-wall overlap at
// 200 kPa) and rows of <= 8 mm.
#pragma once

#include <string>

#include "dem/ringshear/cell.hpp"
#include "dem/ringshear/config.hpp"
#include "dem/world.hpp"

namespace dem::ringshear {

struct LiggghtsExport {
  std::size_t particles = 0;
  std::size_t triangles = 0;  // over the four meshes
  double h0 = 0.0;            // top platen height [m]
};

// `label` goes into the files' headers (case id, specimen key).
LiggghtsExport write_liggghts(const World& w, const Cell& cell, const RingShearConfig& cfg,
                              const std::string& dir, const std::string& label);

}  // namespace dem::ringshear
