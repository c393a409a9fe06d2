#include "dem/ringshear/cell.hpp"

#include <algorithm>
#include <cmath>

namespace dem::ringshear {

double flange_angle(int k, int n) {
  return 2.0 * kPi * k / n;
}

namespace {
Wall flange(const CellConfig& c, int k, double z_center, const std::string& name) {
  const double phi = flange_angle(k, c.flanges);
  const double rm = 0.5 * (c.inner_radius + c.outer_radius);
  BoxWall b;
  b.center = Vec3(rm * std::cos(phi), rm * std::sin(phi), z_center);
  b.axes.col(0) = Vec3(std::cos(phi), std::sin(phi), 0.0);
  b.axes.col(1) = Vec3(-std::sin(phi), std::cos(phi), 0.0);
  b.axes.col(2) = Vec3::UnitZ();
  b.half = Vec3(0.5 * (c.outer_radius - c.inner_radius), 0.5 * c.flange_thickness, 0.5 * c.flange_height);
  Wall w;
  w.name = name + std::to_string(k);
  w.shape = b;
  return w;
}
}  // namespace

void configure_periodic(World& w, const CellConfig& c) {
  w.periodic = RotationalPeriodic{};
  if (c.sector_deg >= 360.0) return;
  w.periodic.enabled = true;
  w.periodic.axis_point = Vec3::Zero();
  w.periodic.axis = Vec3::UnitZ();
  w.periodic.ref = Vec3::UnitX();
  w.periodic.theta0 = c.flanges > 0 ? kPi / c.flanges : 0.0;
  w.periodic.angle = 2.0 * kPi * c.sector_deg / 360.0;
}

Cell build_cell(World& w, const CellConfig& c, double top_z, double cylinder_top) {
  Cell cell;
  cell.r_in = c.inner_radius;
  cell.r_out = c.outer_radius;
  cell.ring_fraction = c.sector_deg >= 360.0 ? 1.0 : c.sector_deg / 360.0;
  cell.area = kPi * (c.outer_radius * c.outer_radius - c.inner_radius * c.inner_radius) * cell.ring_fraction;
  cell.top_z0 = top_z;
  cell.flange_height = c.flange_height;
  cell.flange_thickness = c.flange_thickness;
  // the full ring: flanges k = 0 .. n-1 at 2 pi k / n. A sector: its faces half a pitch from the flanges,
  // at pi/n and pi/n + sector, and the flanges k = 1 .. m inside it
  const bool sector = cell.ring_fraction < 1.0;
  const int m = sector ? static_cast<int>(std::lround(c.flanges * cell.ring_fraction)) : c.flanges;
  const int k0 = sector ? 1 : 0;
  cell.flanges = m;
  configure_periodic(w, c);

  Wall bottom;
  bottom.name = "bottom_platen";
  bottom.shape = AnnularPlate{Vec3::Zero(), Vec3::UnitZ(), c.inner_radius, c.outer_radius};
  cell.bottom = w.add_wall(bottom);
  for (int k = k0; k < k0 + m; ++k)
    cell.bottom_flanges.push_back(w.add_wall(flange(c, k, 0.5 * c.flange_height, "bottom_flange")));

  Wall top;
  top.name = "top_platen";
  top.shape = AnnularPlate{Vec3(0, 0, top_z), -Vec3::UnitZ(), c.inner_radius, c.outer_radius};
  cell.top = w.add_wall(top);
  for (int k = k0; k < k0 + m; ++k)
    cell.top_flanges.push_back(w.add_wall(flange(c, k, top_z - 0.5 * c.flange_height, "top_flange")));

  Wall inner;
  inner.name = "inner_cylinder";
  inner.shape = CylinderWall{Vec3::Zero(), Vec3::UnitZ(), c.inner_radius, 0.0, cylinder_top, false};
  cell.inner = w.add_wall(inner);
  Wall outer;
  outer.name = "outer_cylinder";
  outer.shape = CylinderWall{Vec3::Zero(), Vec3::UnitZ(), c.outer_radius, 0.0, cylinder_top, true};
  cell.outer = w.add_wall(outer);
  return cell;
}

std::vector<Index> Cell::bottom_group() const {
  std::vector<Index> g{bottom};
  g.insert(g.end(), bottom_flanges.begin(), bottom_flanges.end());
  return g;
}
std::vector<Index> Cell::top_group() const {
  std::vector<Index> g{top};
  g.insert(g.end(), top_flanges.begin(), top_flanges.end());
  return g;
}

double Cell::top_z(const World& w) const {
  return top_z0 + w.walls[top].offset.z();
}

double Cell::sigma_top(const World& w) const {
  double fz = 0.0;
  for (Index k : top_group()) fz += w.walls[k].force.z();
  return fz / area;  // balls push the top platen up: compression positive
}

int Cell::top_contacts(const World& w) const {
  int n = 0;
  for (Index k : top_group()) n += w.walls[k].contacts;
  return n;
}

double Cell::torque_bottom(const World& w) const {
  double t = 0.0;
  for (Index k : bottom_group()) t += w.walls[k].torque.z();
  return t;
}
double Cell::torque_top(const World& w) const {
  double t = 0.0;
  for (Index k : top_group()) t += w.walls[k].torque.z();
  return t;
}

double Cell::flange_volume(double gap) const {
  const double one = (r_out - r_in) * flange_thickness;  // plan area of one flange
  return 2.0 * flanges * one * std::clamp(gap, 0.0, flange_height);
}

void Cell::set_top_velocity(World& w, double vz) const {
  for (Index k : top_group()) w.walls[k].motion.velocity = Vec3(0, 0, vz);
}

void Cell::set_bottom_omega(World& w, double omega) const {
  for (Index k : bottom_group()) {
    w.walls[k].motion.omega = omega;
    w.walls[k].motion.axis = Vec3::UnitZ();
    w.walls[k].motion.axis_point = Vec3::Zero();
  }
}

double Cell::bottom_angle(const World& w) const {
  return w.walls[bottom].angle;
}

}  // namespace dem::ringshear
