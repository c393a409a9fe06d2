#include "dem/ringshear/plausibility.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "dem/common/toml_input.hpp"
#include "dem/common/work_limits.hpp"

namespace dem::ringshear {

using common::g3;

std::string WorkEstimate::describe() const {
  return "dt " + g3(dt) + " s, " + g3(prep_steps) + " preparation + " + g3(shear_steps) + " shear steps x " +
         g3(particles) + " balls = " + g3(particle_steps()) + " particle-steps";
}

WorkEstimate estimate_work(const RingShearConfig& c) {
  WorkEstimate e;
  const double r0 = 0.5 * c.specimen.diameter;
  const double r_min = r0 * (1.0 - c.specimen.radius_spread);
  const double m_min = c.specimen.density * 4.0 / 3.0 * kPi * r_min * r_min * r_min;
  e.dt = c.numerics.dt > 0.0 ? c.numerics.dt
                             : stable_timestep(m_min, c.contact_model(true), c.numerics.timestep_safety,
                                               c.numerics.max_contacts_per_ball);
  e.particles = static_cast<double>(c.specimen.particles);
  const double vs = e.particles * 4.0 / 3.0 * kPi * r0 * r0 * r0 *
                    (1.0 + c.specimen.radius_spread * c.specimen.radius_spread);
  const double area = c.annulus_area();
  // a settled bed has a porosity of about 0.45 (DESIGN.md: 21 mm for the paper's cell)
  e.h0 = std::min(c.cell.height, vs / (area * 0.55));
  const double cloud_h = vs / (area * c.specimen.cloud_solid_fraction);
  const double lower_t =
      std::min(10.0, (cloud_h + c.cell.flange_height + c.specimen.diameter) / c.preparation.platen_speed);
  const auto& p = c.preparation;
  e.prep_steps = (p.deposit_max_time + lower_t + p.equilibrium_max_time + p.servo_max_time +
                  p.final_equilibrium_max_time) /
                 e.dt;
  const double omega = std::abs(c.omega());
  e.shear_steps = omega > 0.0 ? c.loading.shear_strain_max * e.h0 / (c.mean_radius() * omega * e.dt)
                              : std::numeric_limits<double>::infinity();
  return e;
}

std::string plausibility_check(const RingShearConfig& c, std::string& key) {
  const auto lim = common::work_limits();
  auto fail = [&](const std::string& k, const std::string& why) {
    key = k;
    return why;
  };
  const double gmax = c.loading.shear_strain_max;
  // a normal stress the contacts cannot carry: mean overlap ~ sigma_n d^2 / k_n (Table 1 at 200 kPa:
  // 2 % of a radius); the overlap guard would stop the shear at once
  const ContactModel m = c.contact_model(true);
  const double r0 = 0.5 * c.specimen.diameter;
  const double overlap =
      c.loading.normal_stress * c.specimen.diameter * c.specimen.diameter / m.ball_ball.kn / r0;
  // (a mean overlap of half a radius puts the peak overlaps beyond a radius: balls pass through each other)
  if (!(overlap <= 0.5))
    return fail(
        "loading.normal_stress_kPa",
        g3(c.loading.normal_stress * 1e-3) + " kPa presses the balls about " + g3(overlap) +
            " radii into each other (sigma_n d^2 / k_n, ball-ball; at most 0.5 is meaningful, Table 1 "
            "at 200 kPa gives 0.02): lower the stress or stiffen the contacts");
  if (gmax / c.output.checkpoint_strain > lim.checkpoints)
    return fail("output.checkpoint_strain",
                g3(c.output.checkpoint_strain) + " writes " + g3(gmax / c.output.checkpoint_strain) +
                    " checkpoints of the whole world over the shear (loading.shear_strain_max " + g3(gmax) +
                    ")" + common::limit_note(lim.checkpoints));
  if (gmax / c.output.sample_strain > lim.samples)
    return fail("output.sample_strain", g3(c.output.sample_strain) + " gives " +
                                            g3(gmax / c.output.sample_strain) + " time-series rows" +
                                            common::limit_note(lim.samples));
  if (c.output.vtk_strain > 0.0 && gmax / c.output.vtk_strain > lim.snapshots)
    return fail("output.vtk_strain", g3(c.output.vtk_strain) + " writes " + g3(gmax / c.output.vtk_strain) +
                                         " VTK snapshots" + common::limit_note(lim.snapshots));
  const WorkEstimate e = estimate_work(c);
  // the key most likely responsible, for the error's location
  std::string k;
  if (e.dt < 1e-9) {
    k = c.numerics.dt > 0.0 ? "numerics.dt_s" : "specimen.density_kg_per_m3";
  } else if (e.shear_steps > e.prep_steps) {
    k = gmax > 10.0 ? "loading.shear_strain_max" : "loading.shear_rate_deg_per_s";
  } else {
    const auto& p = c.preparation;
    k = p.deposit_max_time >= std::max(p.equilibrium_max_time, p.servo_max_time)
            ? "preparation.deposit_max_time_s"
        : p.equilibrium_max_time >= p.servo_max_time ? "preparation.equilibrium_max_time_s"
                                                     : "preparation.servo_max_time_s";
  }
  if (!(e.steps() <= lim.steps))
    return fail(k, "the case would take " + g3(e.steps()) + " timesteps (" + e.describe() + ")" +
                       common::limit_note(lim.steps));
  if (!(e.particle_steps() <= lim.particle_steps))
    return fail(e.particles > 1e6 ? "specimen.particles" : k,
                "the case would take " + g3(e.particle_steps()) + " particle-steps (" + e.describe() + ")" +
                    common::limit_note(lim.particle_steps));
  return {};
}

std::string empty_case_file_problem(const std::string& path) {
  const toml::table t = common::parse_file(path);
  if (!t.empty()) return "";
  return "the case file sets no key (empty or comments only): it would run the full-scale default case "
         "(12880 balls, hours); give at least a [case] name, or start from sweeps/paper.toml";
}

}  // namespace dem::ringshear
