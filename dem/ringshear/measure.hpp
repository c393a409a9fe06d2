// Every measurement of the ring-shear test, defined once (DESIGN.md "Measurements"):
//   gamma = theta R_m / h0; eps_v = (h0 - h)/h0 (contraction positive); h = top plate height;
//   contact stress (paper Eq. 4, DESIGN.md) over the ball-ball AND ball-wall contacts (branch vector from
//   the ball centre to the contact point, as PFC's measurement logic), each contact rotated into its
//   local cylindrical frame (r, theta, z) so that tau_theta_z does not cancel around the ring. With every
//   ball in equilibrium the sum over the whole gap equals the walls' boundary term sum F_wall z_c, and
//   that is not sigma_n A h: the flanges' tips carry part of the vertical load inside the flange zones
//   (measured: the whole-gap sigma_zz is 0.84 sigma_n on the smoke case). So q, p, sigma_zz and
//   tau_theta_z are averaged over the shear zone, the slab between the flange tips less a ball radius
//   (z in [h_f + r, h - h_f - r]), each contact weighted by the fraction of its branch inside the slab,
//   V = area x slab height: every horizontal plane there transmits the whole normal and shear load
//   through ball-ball contacts alone, so in a quasi-static state sigma_zz = sigma_n (tested within 3 %)
//   and tau_theta_z ~ tau. A gap too shallow for the slab falls back to the whole gap. sigma_zz_gap: the
//   whole-gap average with the wall contacts, V = area x h minus the flanges; q_bb: the ball-ball-only
//   average over area x h of earlier versions (reads low). q = sqrt(3 J2) (standard J2), p = -tr/3,
//   sigma_zz contraction positive (as sigma_n); tau_theta_z reported positive in the shear sense;
//   wall-based tau = 3 T / (2 pi (R2³ - R1³)) from the z torque on the bottom and on the top group,
//   sigma_n from the vertical force on the top group over the annulus area (in a sector: the sector's
//   area, and T scaled to the full ring, T / ring_fraction; every measurement keeps its full-ring
//   meaning);
//   porosity over the platen gap (flange volume excluded) and in measurement spheres (exact lens
//   volumes); CN = 2 Nc/Np (ball-ball), CN in the spheres (contacts of the balls whose centre is
//   inside, per ball), mechanical CN (2Nc - N1)/(Np - N0 - N1) without rattlers (N0, N1: balls with 0,
//   1 ball-ball contacts; Thornton 2000); inertial number I = gamma_dot d / sqrt(sigma_n / rho).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "dem/common/visit.hpp"
#include "dem/ringshear/cell.hpp"
#include "dem/ringshear/config.hpp"

namespace dem::ringshear {

// One row of timeseries.csv. The column of each field is its name, and its unit the name's suffix
// ("-": dimensionless); visit_fields lists them once, in file order, for the writer, the reader and
// sample_columns().
struct Sample {
  double time_s, theta_deg, shear_strain, vol_strain, height_mm, sigma_n_kPa, tau_bottom_kPa, tau_top_kPa,
      q_kPa, p_kPa, tau_thetaz_kPa, porosity, porosity_rve, cn, cn_rve, cn_mech, kinetic_energy_J,
      unbalanced_ratio, inertial_number, servo_error_kPa, tau_over_sigma, sigma_zz_kPa, sigma_zz_gap_kPa,
      q_bb_kPa;

  // v(name, field, unit) with field a double&
  template <class V>
  void visit_fields(V&& v) {
    v("time_s", time_s, "s");
    v("theta_deg", theta_deg, "deg");
    v("shear_strain", shear_strain, "-");
    v("vol_strain", vol_strain, "-");
    v("height_mm", height_mm, "mm");
    v("sigma_n_kPa", sigma_n_kPa, "kPa");
    v("tau_bottom_kPa", tau_bottom_kPa, "kPa");
    v("tau_top_kPa", tau_top_kPa, "kPa");
    v("q_kPa", q_kPa, "kPa");
    v("p_kPa", p_kPa, "kPa");
    v("tau_thetaz_kPa", tau_thetaz_kPa, "kPa");
    v("porosity", porosity, "-");
    v("porosity_rve", porosity_rve, "-");
    v("cn", cn, "-");
    v("cn_rve", cn_rve, "-");
    v("cn_mech", cn_mech, "-");
    v("kinetic_energy_J", kinetic_energy_J, "J");
    v("unbalanced_ratio", unbalanced_ratio, "-");
    v("inertial_number", inertial_number, "-");
    v("servo_error_kPa", servo_error_kPa, "kPa");
    v("tau_over_sigma", tau_over_sigma, "-");
    v("sigma_zz_kPa", sigma_zz_kPa, "kPa");
    v("sigma_zz_gap_kPa", sigma_zz_gap_kPa, "kPa");
    v("q_bb_kPa", q_bb_kPa, "kPa");
  }
  template <class V>
  void visit_fields(V&& v) const {
    common::visit_fields_const(*this, v);
  }

  double get(const std::string& name) const;  // the field of that column; std::out_of_range if none
};
// Column names, in the order of visit_fields.
const std::vector<std::string>& sample_columns();
// One column of a series by its name (Sample::get of every sample).
std::vector<double> sample_column(const std::vector<Sample>& s, const std::string& name);

// timeseries.csv: the header of sample_columns() and one row per sample (%.10g).
std::string series_csv(const std::vector<Sample>& s);
// The reverse, columns by name, unknown ones ignored. A column the text lacks reads as NaN and, if `absent`
// is given, is listed there (a file of another build); an empty cell reads as NaN. Throws
// std::runtime_error saying which row, when a row has another number of cells than the header or a cell
// is not a number.
std::vector<Sample> parse_series_csv(const std::string& text, std::vector<std::string>* absent = nullptr);
// parse_series_csv of a file whose every column must be there; throws DemError naming the file when it
// cannot be read or is malformed.
std::vector<Sample> read_series_csv(const std::string& path);

struct ShearReference {
  double h0 = 0.0;      // specimen height at the start of shear [m]
  double theta0 = 0.0;  // bottom platen angle at the start of shear [rad]
  double time0 = 0.0;   // [s]
};

Sample take_sample(const World& w, const Cell& cell, const RingShearConfig& cfg, const ShearReference& ref,
                   double servo_error);

// The volume between the platens that the balls can occupy: annulus area x gap minus the flanges in it.
double granular_volume(const World& w, const Cell& cell);
// Porosity of the whole specimen between the platens, flanges excluded.
double global_porosity(const World& w, const Cell& cell);

// Tangential velocity profile across the height: mean v_theta of the balls in each of `bins` slices of
// the gap, also divided by the bottom platen speed at the ball's radius (omega r).
struct ProfileRow {
  double z_mm, z_over_h, v_theta_mm_per_s, v_over_wall;
  int count;  // balls in the slice

  // The columns of profile.csv after its shear_strain: v(name, field, unit) with field a double& or the
  // int& count.
  template <class V>
  void visit_fields(V&& v) {
    v("z_mm", z_mm, "mm");
    v("z_over_h", z_over_h, "-");
    v("v_theta_mm_per_s", v_theta_mm_per_s, "mm/s");
    v("v_theta_over_wall", v_over_wall, "-");
    v("count", count, "-");
  }
  template <class V>
  void visit_fields(V&& v) const {
    common::visit_fields_const(*this, v);
  }
};
std::vector<ProfileRow> velocity_profile(const World& w, const Cell& cell, double omega, int bins);

// One velocity profile: the shear strain it was taken at and its slices, bottom to top.
struct VelocityProfile {
  double shear_strain;
  std::vector<ProfileRow> rows;
};
// profile.csv: shear_strain and the columns of ProfileRow, one row per slice of every profile (%.10g, the
// count as an integer).
std::string profile_csv(const std::vector<VelocityProfile>& profiles);
// The reverse, columns by name (every one must be there), consecutive rows of one strain making one
// profile. Throws std::runtime_error saying which row or column when the text is malformed.
std::vector<VelocityProfile> parse_profile_csv(const std::string& text);

}  // namespace dem::ringshear
