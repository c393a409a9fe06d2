// The cell's geometry and its wall-based measurements against hand-computed values, and the metrics
// of a synthetic time series with a known peak and residual.
#include "dem/ringshear/cell.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "dem/ringshear/metrics.hpp"
#include "dem/walls.hpp"

using namespace dem;
using namespace dem::ringshear;

TEST_CASE("cell walls: platens, flanges and cylinders where the paper puts them", "[ringshear][cell]") {
  World w;
  CellConfig c;  // paper: 150/50 mm, 18 flanges 4 mm high
  const Cell cell = build_cell(w, c, 0.021, 0.03);
  REQUIRE(w.walls.size() == 2u + 2u * 18u + 2u);
  CHECK(cell.area == Approx(kPi * (0.075 * 0.075 - 0.025 * 0.025)).epsilon(1e-15));
  CHECK(cell.top_z(w) == Approx(0.021).epsilon(1e-15));
  // flange k: a box centred at the mean radius at angle 20 k degrees, spanning the gap
  for (int k = 0; k < 18; ++k) {
    const auto& b = std::get<BoxWall>(w.walls[cell.bottom_flanges[k]].shape);
    const double phi = 2.0 * kPi * k / 18.0;
    CHECK(b.center.x() == Approx(0.05 * std::cos(phi)).margin(1e-15));
    CHECK(b.center.y() == Approx(0.05 * std::sin(phi)).margin(1e-15));
    CHECK(b.center.z() == Approx(0.002).epsilon(1e-15));
    CHECK(b.half.x() == Approx(0.025).epsilon(1e-15));
    CHECK(b.half.z() == Approx(0.002).epsilon(1e-15));
    const auto& t = std::get<BoxWall>(w.walls[cell.top_flanges[k]].shape);
    CHECK(t.center.z() == Approx(0.021 - 0.002).epsilon(1e-15));
  }
  // a ball touching the side face of bottom flange 0 from the +theta side, and a ball under the top plate
  const Vec3 x(0.05, 0.001 + 0.0015 - 1e-5, 0.002);  // flange half thickness 1 mm, overlap 10 um
  auto contact = wall_contact(w.walls[cell.bottom_flanges[0]], x, 0.0015);
  REQUIRE(contact);
  CHECK(contact->delta == Approx(1e-5).epsilon(1e-9));
  CHECK(contact->n.y() == Approx(1.0).epsilon(1e-15));
  // volumes of both flange sets in a 21 mm gap: 2 x 18 x (50 mm x 2 mm) x 4 mm
  CHECK(cell.flange_volume(0.021) == Approx(2 * 18 * 0.05 * 0.002 * 0.004).epsilon(1e-12));
}

TEST_CASE("cell loads: torque of a ball pushed by a rotating flange gives tau = 3T/(2 pi (R2^3 - R1^3))",
          "[ringshear][cell]") {
  World w;
  w.model.ball_wall = {6.42e5, 4.23e5, 0.0, 0.0, 0.0, 0.0};
  CellConfig c;
  Cell cell = build_cell(w, c, 0.03, 0.04);
  // ball at radius 50 mm pressed 10 um into the +theta face of bottom flange 0, held fixed
  w.particles.add_sphere(Vec3(0.05, 0.001 + 0.0015 - 1e-5, 0.002), 0.0015, 2600.0);
  w.fixed_particles = true;
  w.set_auto_timestep();
  REQUIRE(step(w) == StepStatus::ok);
  const double f = 6.42e5 * 1e-5;  // normal force [N], along +y on the ball at x = 50 mm
  // the ball pushes the flange along -y at r = 50 mm: torque -0.05 f about z on the bottom group
  CHECK(cell.torque_bottom(w) == Approx(-0.05 * f).epsilon(1e-6));
  CHECK(cell.torque_top(w) == Approx(0.0).margin(1e-15));
  CHECK(cell.sigma_top(w) == Approx(0.0).margin(1e-15));
}

TEST_CASE("metrics of a synthetic series: peak, gamma at peak, residual mean, band", "[ringshear][metrics]") {
  std::vector<Sample> s;
  for (int k = 0; k <= 200; ++k) {
    Sample x{};
    x.shear_strain = 0.001 * k;
    // rises to 300 at gamma = 0.01, then decays to 200
    x.q_kPa = x.shear_strain <= 0.01 ? 30000.0 * x.shear_strain
                                     : 200.0 + 100.0 * std::exp(-(x.shear_strain - 0.01) / 0.01);
    x.tau_bottom_kPa = 0.5 * x.q_kPa;
    x.sigma_n_kPa = 200.0 + (k % 2 ? 3.0 : -2.0);
    x.tau_over_sigma = x.tau_bottom_kPa / 200.0;
    x.vol_strain = 0.0001 * k;
    s.push_back(x);
  }
  const Metrics m = compute_metrics(s, 0.05);
  CHECK(m.get("peak_q_kPa") == Approx(300.0).epsilon(1e-12));
  CHECK(m.get("gamma_at_peak_q") == Approx(0.01).epsilon(1e-12));
  // residual: mean over gamma in [0.15, 0.2] of 200 + 100 exp(-(g - 0.01)/0.01): exp terms < 1e-6
  CHECK(m.get("residual_q_kPa") == Approx(200.0).epsilon(1e-6));
  CHECK(m.get("residual_tau_kPa") == Approx(100.0).epsilon(1e-6));
  CHECK(m.get("vol_strain_at_peak_q") == Approx(0.001).epsilon(1e-12));
  CHECK(m.get("final_vol_strain") == Approx(0.02).epsilon(1e-12));
  CHECK(m.get("sigma_n_min_kPa") == Approx(198.0).epsilon(1e-12));
  CHECK(m.get("sigma_n_max_kPa") == Approx(203.0).epsilon(1e-12));
}
