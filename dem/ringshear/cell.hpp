// The ring-shear cell (paper section 2.2, DESIGN.md "The ring shear cell"): an annulus between a fixed
// inner and outer cylinder, a bottom platen with radial flanges that rotates about z, and a top
// platen with flanges that only moves vertically (under servo). All walls are analytic primitives.
#pragma once

#include <vector>

#include "dem/ringshear/config.hpp"
#include "dem/world.hpp"

namespace dem::ringshear {

struct Cell {
  Index bottom = -1;                  // annular plate at z = 0
  std::vector<Index> bottom_flanges;  // boxes standing on it
  Index top = -1;                     // annular plate, lowered onto the specimen
  std::vector<Index> top_flanges;     // boxes hanging from it
  Index inner = -1, outer = -1;       // cylinders
  double top_z0 = 0.0;                // reference height of the top plate [m]
  double area = 0.0;                  // annulus area [m²] (of the sector, in a sector)
  double ring_fraction = 1.0;         // sector / 360 degrees (1: the full ring)
  double r_in = 0.0, r_out = 0.0;
  double flange_height = 0.0, flange_thickness = 0.0;
  int flanges = 0;  // per platen, in the cell (in a sector: those inside it)

  std::vector<Index> bottom_group() const;
  std::vector<Index> top_group() const;

  double top_z(const World& w) const;      // current height of the top plate [m]
  double sigma_top(const World& w) const;  // vertical force on the top group / area [Pa], compression > 0
  int top_contacts(const World& w) const;
  double torque_bottom(const World& w) const;  // z torque exerted by the balls on the bottom group [N m]
  double torque_top(const World& w) const;     // same on the top group
  double flange_volume(double gap) const;      // volume of both flange sets inside a platen gap [m³]
  void set_top_velocity(World& w, double vz) const;
  void set_bottom_omega(World& w, double omega) const;
  double bottom_angle(const World& w) const;  // accumulated rotation [rad]
};

// Adds the cell's walls to the world. The top platen starts with its plate at top_z; the cylinders
// reach up to cylinder_top (high enough to hold the deposition cloud). A sector (c.sector_deg < 360)
// also switches on the world's rotational periodicity about z (faces at pi/n and pi/n + sector) and
// holds only the flanges inside the sector.
Cell build_cell(World& w, const CellConfig& c, double top_z, double cylinder_top);
// The world's rotational periodicity for the cell: off for the full ring; for a sector about z, faces at
// pi/n and pi/n + sector_deg (n = flanges; 0 and sector_deg without flanges).
void configure_periodic(World& w, const CellConfig& c);

// Flange layout: flange k of either platen is centred at angle 2 pi k / n (top and bottom aligned at
// the start of shear), spans the whole gap between the cylinders, stands flange_height tall.
double flange_angle(int k, int n);

}  // namespace dem::ringshear
