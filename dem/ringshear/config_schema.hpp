// The schema of a ring-shear case file, internal to dem/ringshear (config_toml.cpp reads and writes it,
// config_keys.cpp hashes it, config_checks.cpp checks across fields): every field once, with its key,
// unit scale, allowed range and the phase that reads it.
#pragma once

#include <array>
#include <cstdio>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "dem/ringshear/config.hpp"

namespace dem::ringshear::schema {

// Allowed range of a number: lo < v (or <=), v < hi (or <=).
struct Range {
  double lo = -1e300;
  double hi = 1e300;
  bool lo_open = false;
  bool hi_open = false;
  std::string describe() const {
    auto num = [](double x) {
      char b[32];
      std::snprintf(b, sizeof b, "%g", x);
      return std::string(b);
    };
    std::string s;
    if (lo > -1e299) s += std::string(lo_open ? "> " : ">= ") + num(lo);
    if (hi < 1e299) s += (s.empty() ? "" : " and ") + std::string(hi_open ? "< " : "<= ") + num(hi);
    return s;
  }
  bool ok(double v) const { return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi); }
};
inline const Range kPositive{0.0, 1e300, true, false};
inline const Range kNonNegative{0.0, 1e300, false, false};
inline const Range kFraction{0.0, 1.0, false, true};  // [0, 1)
inline Range between(double lo, double hi) {
  return Range{lo, hi, false, false};
}

template <class E>
using Names = std::vector<std::pair<std::string, E>>;
// the engine's name tables (dem/contact_params.hpp), not a copy
template <class E, std::size_t N>
Names<E> names_of(const std::array<std::pair<std::string_view, E>, N>& table) {
  Names<E> out;
  for (const auto& [name, e] : table) out.emplace_back(std::string(name), e);
  return out;
}
inline const Names<RollingModel> kRolling = names_of(kRollingModelNames);
inline const Names<DashpotMode> kDashpot = names_of(kDashpotModeNames);
inline const Names<StiffnessInput> kStiffness{{"explicit", StiffnessInput::explicit_values},
                                              {"deformability", StiffnessInput::deformability}};

// The earliest phase of a case that reads a field: the cache keys are made of the fields of their phase
// and the ones before (deposit_key: deposit; specimen_key: deposit and specimen; config_hash: all but
// `none`). A field takes its section's phase unless it names its own.
enum class Phase { deposit, specimen, shear, none };
using Tag = std::optional<Phase>;  // a field's own phase; empty: its section's

// One description of every field, walked by the reader, the writer and the key list (so the three can
// never disagree), and the phase that reads it (so the cache keys cannot miss one).
// `scale` converts the file's unit to SI: value_SI = value_file * scale.
template <class V>
void visit_fields(V& v, RingShearConfig& c) {
  v.section("case", Phase::deposit);
  v.text("name", c.name, Phase::none);  // names the outputs only
  v.integer("seed", c.seed, between(0, 1e18));

  v.section("cell", Phase::deposit);
  v.number("outer_diameter_mm", c.cell.outer_radius, 0.5e-3, kPositive);
  v.number("inner_diameter_mm", c.cell.inner_radius, 0.5e-3, kPositive);
  v.number("height_mm", c.cell.height, 1e-3, kPositive);
  v.integer("flanges", c.cell.flanges, between(0, 360));
  v.number("flange_height_mm", c.cell.flange_height, 1e-3, kNonNegative);
  v.number("flange_thickness_mm", c.cell.flange_thickness, 1e-3, kPositive);
  v.number("sector_deg", c.cell.sector_deg, 1.0, Range{0.0, 360.0, true, false});

  v.section("specimen", Phase::deposit);
  v.integer("particles", c.specimen.particles, between(1, 1e8));
  v.number("diameter_mm", c.specimen.diameter, 1e-3, kPositive);
  v.number("radius_spread", c.specimen.radius_spread, 1.0, kFraction);
  v.number("density_kg_per_m3", c.specimen.density, 1.0, kPositive);
  v.number("cloud_solid_fraction", c.specimen.cloud_solid_fraction, 1.0, Range{0.0, 0.35, true, false});

  v.section("contact", Phase::deposit);
  v.choice("rolling_model", c.contact.rolling, kRolling, Phase::specimen);  // the free fall has none
  v.choice("dashpot_mode", c.contact.dashpot_mode, kDashpot);
  v.choice("stiffness_input", c.contact.stiffness_input, kStiffness);
  v.number("emod_ball_ball_Pa", c.contact.emod_ball_ball, 1.0, kPositive);
  v.number("emod_ball_wall_Pa", c.contact.emod_ball_wall, 1.0, kPositive);
  v.number("kratio", c.contact.kratio, 1.0, kPositive);
  for (auto [name, p] : {std::pair{"contact.ball_ball", &c.contact.ball_ball},
                         std::pair{"contact.ball_wall", &c.contact.ball_wall}}) {
    v.section(name, Phase::deposit);
    v.number("kn_N_per_m", p->kn, 1.0, kPositive);
    v.number("ks_N_per_m", p->ks, 1.0, kNonNegative);
    v.number("mu", p->mu, 1.0, kNonNegative);
    v.number("mu_r", p->mu_r, 1.0, kNonNegative, Phase::specimen);
    v.number("beta_n", p->beta_n, 1.0, between(0.0, 1.0));
    v.number("beta_s", p->beta_s, 1.0, between(0.0, 1.0));
  }

  v.section("preparation", Phase::specimen);
  v.number("deposit_local_damping", c.preparation.deposit_local_damping, 1.0, kFraction, Phase::deposit);
  v.number("local_damping", c.preparation.local_damping, 1.0, kFraction);
  v.number("deposit_ratio", c.preparation.deposit_ratio, 1.0, kPositive, Phase::deposit);
  v.number("deposit_max_time_s", c.preparation.deposit_max_time, 1.0, kPositive, Phase::deposit);
  v.number("platen_speed_mm_per_s", c.preparation.platen_speed, 1e-3, kPositive);
  v.number("platen_contact_stress_kPa", c.preparation.platen_contact_stress, 1e3, kPositive);
  v.number("equilibrium_ratio", c.preparation.equilibrium_ratio, 1.0, kPositive);
  v.number("equilibrium_max_time_s", c.preparation.equilibrium_max_time, 1.0, kNonNegative);
  v.number("servo_tolerance", c.preparation.servo_tolerance, 1.0, Range{0.0, 1.0, true, true});
  v.number("servo_ratio", c.preparation.servo_ratio, 1.0, kPositive);
  v.number("servo_max_time_s", c.preparation.servo_max_time, 1.0, kPositive);
  v.number("final_equilibrium_ratio", c.preparation.final_equilibrium_ratio, 1.0, kPositive);
  v.number("final_equilibrium_max_time_s", c.preparation.final_equilibrium_max_time, 1.0, kNonNegative);
  // (the deposit reads these through deposit_view, which moves them into contact.*: see config_keys.cpp)
  v.optional_number("ball_ball_mu", c.preparation.ball_ball_mu, kNonNegative);
  v.optional_number("ball_ball_mu_r", c.preparation.ball_ball_mu_r, kNonNegative);
  v.optional_number("ball_wall_mu", c.preparation.ball_wall_mu, kNonNegative);
  v.optional_number("ball_wall_mu_r", c.preparation.ball_wall_mu_r, kNonNegative);
  v.optional_number("deposit_ball_ball_mu", c.preparation.deposit_ball_ball_mu, kNonNegative);
  v.optional_number("deposit_ball_wall_mu", c.preparation.deposit_ball_wall_mu, kNonNegative);
  // (the deposit reads it as contact.ball_ball.mu_r, a field of a later phase: so it stays in the view and
  // the deposit key, with the rolling model: see config_keys.cpp)
  v.optional_number("deposit_ball_ball_mu_r", c.preparation.deposit_ball_ball_mu_r, kNonNegative,
                    Phase::deposit);

  v.section("servo", Phase::specimen);
  v.number("gain_factor", c.servo.gain_factor, 1.0, Range{0.0, 1.0, true, false});
  v.number("max_speed_mm_per_s", c.servo.max_speed, 1e-3, kPositive);

  v.section("loading", Phase::shear);
  v.number("normal_stress_kPa", c.loading.normal_stress, 1e3, kPositive, Phase::specimen);  // the servo's
  v.number("shear_rate_deg_per_s", c.loading.shear_rate, 1.0, kPositive);
  v.number("shear_strain_max", c.loading.shear_strain_max, 1.0, kPositive);
  v.number("local_damping", c.loading.local_damping, 1.0, kFraction);

  v.section("output", Phase::shear);
  v.number("sample_strain", c.output.sample_strain, 1.0, kPositive);
  v.number("residual_strain_window", c.output.residual_window, 1.0, kPositive);
  v.list("profile_strains", c.output.profile_strains, kNonNegative);
  v.integer("profile_bins", c.output.profile_bins, between(1, 1000));
  v.integer("rve_count", c.output.rve_count, between(0, 1000));
  v.number("rve_radius_mm", c.output.rve_radius, 1e-3, kPositive);
  v.number("vtk_strain", c.output.vtk_strain, 1.0, kNonNegative);
  v.number("checkpoint_strain", c.output.checkpoint_strain, 1.0, kPositive);
  v.number("progress_seconds", c.output.progress_seconds, 1.0, kPositive, Phase::none);  // log cadence

  v.section("numerics", Phase::deposit);
  v.number("timestep_safety", c.numerics.timestep_safety, 1.0, Range{0.0, 1.0, true, false});
  v.number("dt_s", c.numerics.dt, 1.0, kNonNegative);
  v.integer("max_contacts_per_ball", c.numerics.max_contacts_per_ball, between(1, 100));
  v.number("skin_factor", c.numerics.skin_factor, 1.0, Range{0.0, 2.0, true, false});
  v.number("max_overlap_ratio", c.numerics.max_overlap_ratio, 1.0, Range{0.0, 1.0, true, false},
           Phase::shear);  // a guard of the shear phase only
}

// The fields whose phase `include` accepts, as TOML, in schema order (to_toml: all; the cache keys:
// config_keys.cpp).
std::string filtered_toml(const RingShearConfig& c, std::function<bool(Phase)> include);

}  // namespace dem::ringshear::schema
