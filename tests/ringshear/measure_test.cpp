// The wall-based measurements of take_sample against hand-computed values on walls carrying known loads
// (sigma_n = F/A, tau = 3T/(2 pi (R2³ - R1³)) with its sign at either shear direction), and the contact
// stress average with ball-wall contacts on a ball squeezed between the two plates (force balance:
// sum F ⊗ L over the two wall branches = F h, the top plate's load times its height).
#include "dem/ringshear/measure.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "dem/ringshear/cell.hpp"

using namespace dem;
using namespace dem::ringshear;

namespace {
Sample sample_with_loads(double shear_rate_deg_per_s) {
  World w;
  RingShearConfig cfg;  // the paper's cell: R1 = 25 mm, R2 = 75 mm
  cfg.loading.shear_rate = shear_rate_deg_per_s;
  cfg.output.rve_count = 0;
  const Cell cell = build_cell(w, cfg.cell, 0.02, 0.03);
  // the balls push the top plate up by 2000 N and one top flange's tip by 500 N; the bottom group
  // carries -30 N m (plate) and -12 N m (two flanges); the top group +40 N m
  w.walls[cell.top].force = Vec3(3.0, -1.0, 2000.0);  // horizontal parts do not enter sigma_n
  w.walls[cell.top_flanges[3]].force = Vec3(0.0, 0.0, 500.0);
  w.walls[cell.bottom].torque = Vec3(0.0, 0.0, -30.0);
  w.walls[cell.bottom_flanges[0]].torque = Vec3(1.0, 2.0, -5.0);  // x, y torques do not enter tau
  w.walls[cell.bottom_flanges[7]].torque = Vec3(0.0, 0.0, -7.0);
  w.walls[cell.top_flanges[5]].torque = Vec3(0.0, 0.0, 40.0);
  ShearReference ref;
  ref.h0 = 0.02;
  return take_sample(w, cell, cfg, ref, 0.0);
}
}  // namespace

TEST_CASE("take_sample: sigma_n = F/A and tau = 3T/(2 pi (R2^3 - R1^3)) on walls with known loads",
          "[ringshear][measure]") {
  const double area = kPi * (0.075 * 0.075 - 0.025 * 0.025);                                // 0.0157080 m²
  const double tau_factor = 3.0 / (2.0 * kPi * (std::pow(0.075, 3) - std::pow(0.025, 3)));  // 1/m³
  const Sample pos = sample_with_loads(52.8);
  CHECK(pos.sigma_n_kPa == Approx(2500.0 / area * 1e-3).epsilon(1e-14));  // 159.15 kPa
  CHECK(pos.sigma_n_kPa == Approx(159.15494).epsilon(1e-7));
  // omega > 0: the balls resist the bottom platen (torque -42 N m on it) -> tau positive
  CHECK(pos.tau_bottom_kPa == Approx(42.0 * tau_factor * 1e-3).epsilon(1e-14));
  CHECK(pos.tau_bottom_kPa == Approx(49.362518).epsilon(1e-7));  // 42 N m x 1175.298 / m³
  CHECK(pos.tau_top_kPa == Approx(40.0 * tau_factor * 1e-3).epsilon(1e-14));
  CHECK(pos.tau_over_sigma == Approx(pos.tau_bottom_kPa / pos.sigma_n_kPa).epsilon(1e-14));
  // omega < 0: the same loads mean the balls drive the bottom platen: tau changes sign
  const Sample neg = sample_with_loads(-52.8);
  CHECK(neg.sigma_n_kPa == Approx(pos.sigma_n_kPa).epsilon(1e-15));
  CHECK(neg.tau_bottom_kPa == Approx(-pos.tau_bottom_kPa).epsilon(1e-15));
  CHECK(neg.tau_top_kPa == Approx(-pos.tau_top_kPa).epsilon(1e-15));
}

TEST_CASE("take_sample: contact stress with ball-wall branches, a ball squeezed between the plates",
          "[ringshear][measure]") {
  World w;
  RingShearConfig cfg;
  cfg.output.rve_count = 0;
  w.model.ball_wall = {6.42e5, 4.23e5, 0.0, 0.0, 0.0, 0.0};
  const double r = 0.0015, delta = 1e-5;
  const double h = 2.0 * r - 2.0 * delta;  // overlap delta at either plate
  const Cell cell = build_cell(w, cfg.cell, h, 0.03);
  // at 10 degrees: midway between flanges 0 and 1, far from both (pitch 20 degrees)
  const double phi = 10.0 * kPi / 180.0;
  w.particles.add_sphere(Vec3(0.05 * std::cos(phi), 0.05 * std::sin(phi), r - delta), r, 2600.0);
  w.fixed_particles = true;
  w.set_auto_timestep();
  REQUIRE(step(w) == StepStatus::ok);
  const double f = 6.42e5 * delta;  // 6.42 N at either plate
  ShearReference ref;
  ref.h0 = h;
  const Sample s = take_sample(w, cell, cfg, ref, 0.0);
  REQUIRE(s.sigma_n_kPa == Approx(f / cell.area * 1e-3).epsilon(1e-12));
  // the branches run from the centre to the contact points on the plates' surfaces (R - delta each):
  // V sigma_zz = -2 f (R - delta) = -f h, the boundary term F_top h of the top plate (compression);
  // V = A h - flanges in the gap
  const double v = cell.area * h - 2 * 18 * (0.05 * 0.002) * h;
  CHECK(granular_volume(w, cell) == Approx(v).epsilon(1e-14));
  CHECK(s.sigma_zz_kPa == Approx(2.0 * f * (r - delta) / v * 1e-3).epsilon(1e-12));
  CHECK(s.sigma_zz_kPa == Approx(s.sigma_n_kPa * cell.area * h / v).epsilon(1e-12));
  // no ball-ball contact: the ball-ball-only q of earlier versions sees nothing
  CHECK(s.q_bb_kPa == 0.0);
  // uniaxial: q = |sigma_zz|, p = sigma_zz / 3, no shear
  CHECK(s.q_kPa == Approx(s.sigma_zz_kPa).epsilon(1e-12));
  CHECK(s.p_kPa == Approx(s.sigma_zz_kPa / 3.0).epsilon(1e-12));
  CHECK(s.tau_thetaz_kPa == Approx(0.0).margin(1e-12));
}

TEST_CASE("take_sample: shear-zone stress of a loaded column equals sigma_n (every plane carries F)",
          "[ringshear][measure]") {
  World w;
  RingShearConfig cfg;  // paper cell: flanges 4 mm, the shear zone starts 4 + 1.5 mm above the bottom
  cfg.output.rve_count = 0;
  w.model.ball_ball = {6.3e4, 6.0e4, 0.6, 0.0, 0.0, 0.0};
  w.model.ball_wall = {6.42e5, 4.23e5, 0.0, 0.0, 0.0, 0.0};
  const double r = 0.0015, db = 1e-5;     // ball-ball overlap
  const double dw = db * 6.3e4 / 6.42e5;  // wall overlap carrying the same force
  const int n = 10;
  const double h = 2.0 * (r - dw) + (n - 1) * (2.0 * r - db);
  const Cell cell = build_cell(w, cfg.cell, h, 0.04);
  const double phi = 10.0 * kPi / 180.0;  // between flanges 0 and 1
  for (int k = 0; k < n; ++k)
    w.particles.add_sphere(Vec3(0.05 * std::cos(phi), 0.05 * std::sin(phi), r - dw + k * (2.0 * r - db)), r,
                           2600.0);
  w.fixed_particles = true;
  w.set_auto_timestep();
  REQUIRE(step(w) == StepStatus::ok);
  const double f = 6.3e4 * db;
  ShearReference ref;
  ref.h0 = h;
  const Sample s = take_sample(w, cell, cfg, ref, 0.0);
  REQUIRE(s.sigma_n_kPa == Approx(f / cell.area * 1e-3).epsilon(1e-9));
  // the slab [5.5 mm, h - 5.5 mm] cuts branches part-way: each counts with its fraction inside, and the
  // sum over the slab is f x slab height, so sigma_zz = f / A whatever the cut
  CHECK(s.sigma_zz_kPa == Approx(s.sigma_n_kPa).epsilon(1e-9));
  CHECK(s.q_kPa == Approx(s.sigma_zz_kPa).epsilon(1e-9));
  // the whole gap: sum F_wall z_c = f h over V = A h minus the flanges (no flange carries load here)
  CHECK(s.sigma_zz_gap_kPa == Approx(f * h / granular_volume(w, cell) * 1e-3).epsilon(1e-9));
}
