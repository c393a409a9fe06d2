// Configuration of one ring-shear case: plain data with written-out defaults (the paper's cell and
// Table 1), SI units inside. Read from TOML (keys carry units) in config_toml.cpp, the only place
// where units are converted.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "dem/contact_params.hpp"

namespace dem::ringshear {

struct CellConfig {
  double outer_radius = 0.075;   // [m] (paper: outer diameter 150 mm)
  double inner_radius = 0.025;   // [m] (paper: inner diameter 50 mm)
  double height = 0.025;         // [m] nominal cell height
  int flanges = 18;              // radial flanges per platen
  double flange_height = 0.004;  // [m]
  // Not in the paper. 2 mm: thin against the 3 mm balls (a ball cannot sit on a flange's top face in
  // a stable way) yet thick enough that the wall-contact overlap never reaches through it.
  double flange_thickness = 0.002;  // [m]
  // 360: the full ring. Otherwise an angular-periodic sector of the ring (360/sector_deg an integer and
  // the sector a whole number of flange pitches): its faces lie half a pitch from the flanges, balls that
  // leave through one face come back through the other (the engine's rotational periodicity), and every
  // measurement is scaled to the full ring. specimen.particles keeps meaning the full ring's count.
  double sector_deg = 360.0;
};

struct SpecimenConfig {
  std::int64_t particles = 12880;
  double diameter = 0.003;             // [m]
  double radius_spread = 0.0;          // radii uniform in R (1 +- spread); paper: monodisperse
  double density = 2600.0;             // [kg/m³]
  double cloud_solid_fraction = 0.25;  // of the initial random cloud (sets the cloud height)
};

enum class StiffnessInput { explicit_values, deformability };

struct ContactConfig {
  LinearParams ball_ball{6.3e4, 6.0e4, 0.6, 0.35, 0.7, 0.7};   // Table 1
  LinearParams ball_wall{6.42e5, 4.23e5, 0.0, 0.0, 0.0, 0.0};  // Table 1
  RollingModel rolling = RollingModel::rrlinear;
  DashpotMode dashpot_mode = DashpotMode::full;
  // Table 1 also lists E* and kappa* that do not agree with the explicit stiffnesses; explicit is the
  // default, the deformability form k_n = pi r² E*/L, k_s = k_n/kappa* the alternative.
  StiffnessInput stiffness_input = StiffnessInput::explicit_values;
  double emod_ball_ball = 1.8e9;   // [Pa]
  double emod_ball_wall = 2.0e10;  // [Pa]
  double kratio = 1.5;             // kappa* [-]
};

struct PreparationConfig {
  // Local damping slows gravitational settling (every ball falls at (1 - alpha) g and the bed creeps
  // into place), so the deposition has its own value: the ball-ball dashpots alone settle a bed in
  // about half the time that alpha = 0.7 needs to reach the same unbalanced-force ratio.
  double deposit_local_damping = 0.0;       // during the free fall under gravity
  double local_damping = 0.7;               // PFC damp in the later preparation phases (off in shear)
  double deposit_ratio = 1e-2;              // deposition ends when the unbalanced-force ratio is below this
  double deposit_max_time = 1.0;            // [s] simulated
  double platen_speed = 0.2;                // [m/s] top platen lowering speed
  double platen_contact_stress = 5e3;       // [Pa] lowering ends when the top platen carries this
  double equilibrium_ratio = 1e-5;          // paper: "equilibrated in the order of 1e-5"
  // [s] simulated. The first equilibration (gravity off, at the ~30 kPa the lowering leaves) never reaches
  // equilibrium_ratio: full scale, the ratio stays at 1e-3 to 3e-2 for as long as it runs; the final
  // equilibration at sigma_n is the one that reaches the paper's 1e-5. So this cap only decides how long
  // the bed settles before the servo: 0.02 s (was 0.2 s up to commit 9758a85; reports/factors_sector.md's
  // `eq002`: porosity +0.0008 / +0.0014 and peak q -6.8 / +0.5 kPa, within 2 sqrt 2 s of the seed noise;
  // the full-ring paper specimen HR-200-RF: h0 22.65 against 22.62 mm, porosity 0.4666 against 0.4658,
  // seed sd 0.05 mm / 0.0015) takes 100 s, a third, off the full-scale preparation on 2 threads.
  double equilibrium_max_time = 0.02;
  double servo_tolerance = 0.01;            // relative sigma_n error to accept the consolidated state
  double servo_ratio = 1e-4;                // ... together with this unbalanced-force ratio
  double servo_max_time = 0.5;              // [s] simulated
  double final_equilibrium_ratio = 1e-5;    // after the servo, at sigma_n (the paper's 1e-5)
  double final_equilibrium_max_time = 0.1;  // [s] simulated
  // Friction used by every preparation phase instead of the case's contact.* values (unset: the case's
  // own). A calibration sets these to its base values, so that every parameter set it tries shears the
  // same prepared packing (common random numbers); the case's own friction takes over when shear starts.
  std::optional<double> ball_ball_mu, ball_ball_mu_r, ball_wall_mu, ball_wall_mu_r;
  // The same for the deposition alone (the free fall, which has no rolling resistance): a calibration
  // that shares only the deposited packing and consolidates it at the trial friction sets these.
  std::optional<double> deposit_ball_ball_mu, deposit_ball_wall_mu;
  // Rolling friction of the ball-ball contacts during the free fall, with the case's rolling model (unset:
  // the free fall has none, as the paper prepares). Set to the case's mu_r, a rolling-resistance specimen
  // is deposited with the rolling resistance it is sheared with (a looser bed): a controlled experiment
  // on why RF specimens might contract more.
  std::optional<double> deposit_ball_ball_mu_r;
};

struct ServoSettings {
  double gain_factor = 0.5;  // alpha in G = alpha A / (k_n,wall N_c dt)
  double max_speed = 0.05;   // [m/s]
};

struct LoadingConfig {
  double normal_stress = 200e3;   // [Pa]
  double shear_rate = 5.28;       // [deg/s] bottom platen rotation rate (kept in deg/s: paper unit)
  double shear_strain_max = 0.2;  // gamma at which the shear ends
  double local_damping = 0.0;     // during shear (default off)
};

struct OutputConfig {
  double sample_strain = 0.001;   // delta gamma between time-series rows
  double residual_window = 0.05;  // residual = mean over the last stretch of gamma this long
  std::vector<double> profile_strains{0.01, 0.05, 0.1, 0.2};
  int profile_bins = 12;             // velocity profile bins over the height
  int rve_count = 8;                 // measurement spheres around the ring at mid-height
  double rve_radius = 0.006;         // [m]
  double vtk_strain = 0.0;           // delta gamma between VTK snapshots, 0 = none
  double checkpoint_strain = 0.005;  // delta gamma between shear checkpoints
  double progress_seconds = 2.0;     // wall-clock time between progress lines
};

struct NumericsConfig {
  double timestep_safety = 0.2;    // dt = safety sqrt(m_min / k_max)
  double dt = 0.0;                 // explicit timestep [s], 0 = automatic
  int max_contacts_per_ball = 12;  // ball-ball contacts the automatic dt's dashpot limit allows for
                                   // (stable_timestep; 12 = the most equal spheres can touch)
  double skin_factor = 0.3;        // Verlet skin / radius
  double max_overlap_ratio = 0.5;  // guard: stop if an overlap exceeds this fraction of a radius (Table 1 b-b
                                   // stiffness gives ~2 % mean, ~15 % peak at 200 kPa)
};

struct RingShearConfig {
  std::string name = "case";
  std::int64_t seed = 1;
  CellConfig cell;
  SpecimenConfig specimen;
  ContactConfig contact;
  PreparationConfig preparation;
  ServoSettings servo;
  LoadingConfig loading;
  OutputConfig output;
  NumericsConfig numerics;

  // Derived quantities used everywhere.
  double annulus_area() const;                                      // pi (R2² - R1²)
  double ring_fraction() const { return cell.sector_deg / 360.0; }  // 1 for the full ring
  std::int64_t simulated_particles() const;                         // round(particles x ring_fraction)
  double mean_radius() const;                                 // (R1 + R2)/2: R_m of gamma = theta R_m / h0
  double omega() const;                                       // [rad/s]
  ContactModel contact_model(bool rolling_resistance) const;  // resolved stiffnesses; mu_r zeroed if false
};

// The configuration the preparation phases see: contact friction replaced by the preparation.* friction
// where set, and those settings cleared. Specimens and deposits are made from (and keyed by) this view, so
// a case that prepares at mu = 0.6 and shears at mu = 0.4 shares its specimen with the case at mu = 0.6.
RingShearConfig preparation_view(const RingShearConfig& c);
// The configuration the deposition sees: preparation_view plus the deposit_* friction.
RingShearConfig deposit_view(const RingShearConfig& c);

}  // namespace dem::ringshear
