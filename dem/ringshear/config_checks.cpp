// Cross-field physical checks of a resolved case (each field's own range is the schema's).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "dem/contact_params.hpp"
#include "dem/ringshear/config_toml.hpp"
#include "dem/ringshear/plausibility.hpp"

namespace dem::ringshear {

std::string physical_check(const RingShearConfig& c, std::string& key) {
  auto fail = [&](const std::string& k, const std::string& why) {
    key = k;
    return why;
  };
  const double r = 0.5 * c.specimen.diameter * (1.0 + c.specimen.radius_spread);
  const double gap = c.cell.outer_radius - c.cell.inner_radius;
  if (!(c.cell.inner_radius < c.cell.outer_radius))
    return fail("cell.inner_diameter_mm", "must be smaller than cell.outer_diameter_mm");
  if (2.0 * r >= gap)
    return fail("specimen.diameter_mm", "particles do not fit between the inner and outer cylinders (gap " +
                                            std::to_string(gap * 1e3) + " mm)");
  if (2.0 * c.cell.flange_height >= c.cell.height - 2.0 * r)
    return fail("cell.flange_height_mm",
                "bottom and top flanges together are taller than the cell height minus one particle");
  if (c.cell.flanges > 0 && c.cell.flange_thickness * c.cell.flanges >= 2.0 * kPi * c.cell.inner_radius)
    return fail("cell.flange_thickness_mm", "flanges overlap each other at the inner cylinder");
  {
    // a sector: 360/sector_deg sectors in the ring, each a whole number of flange pitches
    auto deg = [](double v) {
      char b[32];
      std::snprintf(b, sizeof b, "%g", v);
      return std::string(b);
    };
    const double m = 360.0 / c.cell.sector_deg;
    const bool whole = std::abs(m - std::round(m)) < 1e-9 * m;
    const bool pitches =
        c.cell.flanges == 0 || (whole && c.cell.flanges % static_cast<int>(std::round(m)) == 0);
    if (!whole || !pitches) {
      std::string allowed;
      for (int k = 1; k <= std::max(1, c.cell.flanges); ++k)
        if (c.cell.flanges == 0 ? k <= 12 : c.cell.flanges % k == 0)
          allowed = (allowed.empty() ? "" : allowed + ", ") + deg(360.0 / k);
      return fail("cell.sector_deg",
                  "must divide the ring into whole sectors" +
                      std::string(c.cell.flanges > 0 ? " of whole flange pitches (360/flanges = " +
                                                           deg(360.0 / c.cell.flanges) + " deg)"
                                                     : "") +
                      "; allowed: " + allowed + (c.cell.flanges == 0 ? ", ..." : ""));
    }
    if (c.cell.sector_deg < 360.0) {
      // the engine's periodicity needs a sector wider than two interaction ranges at the inner cylinder
      const double reach = 2.0 * r * (1.0 + 0.5 * c.numerics.skin_factor);
      const double half = 0.5 * c.cell.sector_deg * kPi / 180.0;
      const double chord =
          half < 0.5 * kPi ? 2.0 * c.cell.inner_radius * std::sin(half) : 2.0 * c.cell.inner_radius;
      if (!(chord > 2.0 * reach))
        return fail("cell.sector_deg",
                    "the sector is too narrow at the inner cylinder for the particles (chord " +
                        deg(chord * 1e3) + " mm, need more than " + deg(2e3 * reach) +
                        " mm)");
    }
  }
  const double rm = 0.5 * c.specimen.diameter;
  const double vs = static_cast<double>(c.specimen.particles) * 4.0 / 3.0 * kPi * rm * rm * rm *
                    (1.0 + c.specimen.radius_spread * c.specimen.radius_spread);
  const double vcell = c.annulus_area() * c.cell.height;
  if (vs > 0.64 * vcell)
    return fail("specimen.particles", "particles cannot fit: solid volume " + std::to_string(vs * 1e9) +
                                          " mm^3 exceeds a random close packing (0.64) of the cell (" +
                                          std::to_string(vcell * 1e9) + " mm^3)");
  if (c.output.sample_strain >= c.loading.shear_strain_max)
    return fail("output.sample_strain", "must be smaller than loading.shear_strain_max");
  if (c.output.residual_window > c.loading.shear_strain_max)
    return fail("output.residual_strain_window", "is longer than the whole shear (loading.shear_strain_max)");
  if (c.output.rve_count > 0 && 2.0 * c.output.rve_radius > gap)
    return fail("output.rve_radius_mm", "measurement spheres wider than the annulus gap");
  if (c.numerics.dt > 0.0) {
    const double m =
        c.specimen.density * 4.0 / 3.0 * kPi * std::pow(rm * (1.0 - c.specimen.radius_spread), 3);
    if (const std::string e = timestep_limit_error(c.numerics.dt, m, c.contact_model(true)); !e.empty())
      return fail("numerics.dt_s", e + "; omit dt_s for the automatic timestep");
  }
  for (const LinearParams* p : {&c.contact.ball_ball, &c.contact.ball_wall})
    if (p->beta_n >= 1.0 || p->beta_s >= 1.0) {
      key = p == &c.contact.ball_ball ? "contact.ball_ball.beta_n" : "contact.ball_wall.beta_n";
      return "damping ratio must be below 1 (critically damped contacts do not rebound)";
    }
  return plausibility_check(c, key);
}

}  // namespace dem::ringshear
