// Contact parameters of the linear + rolling-resistance linear model (PFC5 `linear` / `rrlinear`).
// One set per pair type (ball-ball, ball-wall). Physically meaningful inputs are converted to these
// coefficients in exactly one place (from_deformability, stable_timestep).
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <utility>

#include "dem/types.hpp"

namespace dem {

// PFC `dp_mode`: which parts of the dashpot force are cut.
//   full (0, PFC default)   normal dashpot may pull (tension); shear dashpot always on
//   no_tension (1)          total normal force (spring + dashpot) clipped at >= 0
//   slip (2)                shear dashpot switched off while the contact slides
//   no_tension_slip (3)     both
enum class DashpotMode { full = 0, no_tension = 1, slip = 2, no_tension_slip = 3 };

// Rolling resistance law.
//   none            no rolling moment (PFC `linear`)
//   rrlinear        PFC `rrlinear` / Ai et al. (2011) type C: incremental spring k_r = k_s R̄² on the
//                   relative bending rotation, capped at mu_r R̄ F_n (the default; what the paper ran)
//   constant_torque Ai et al. type A, the paper's Eq. 2: |M_r| = mu_r R̄ F_n against the relative
//                   bending angular velocity
enum class RollingModel { none, rrlinear, constant_torque };

struct LinearParams {
  double kn = 0.0;      // normal stiffness [N/m]
  double ks = 0.0;      // shear stiffness [N/m]
  double mu = 0.0;      // Coulomb friction coefficient [-]
  double mu_r = 0.0;    // rolling friction coefficient [-]
  double beta_n = 0.0;  // normal critical damping ratio [-] (PFC dp_nratio)
  double beta_s = 0.0;  // shear critical damping ratio [-]  (PFC dp_sratio)
};

struct ContactModel {
  LinearParams ball_ball;
  LinearParams ball_wall;
  DashpotMode dashpot_mode = DashpotMode::full;
  RollingModel rolling = RollingModel::rrlinear;
  double local_damping = 0.0;  // PFC `damp` alpha: F -= alpha |F| sign(v), per component [-]
};

// Throws DemError naming the field if a value is negative or not finite.
void validate(const LinearParams& p, std::string_view what);
void validate(const ContactModel& m);

// PFC deformability input: k_n = A E*/L with A = pi r̄², r̄ = min(R1,R2) for ball-ball (R_ball for
// ball-wall), L = R1 + R2 (ball-wall: L = R_ball); k_s = k_n / kappa*. Pass r2 <= 0 for ball-wall.
LinearParams from_deformability(double emod, double kratio, double r1, double r2, LinearParams base);

// Automatic timestep: the smallest of
//   safety * sqrt(m_min / k_max), k_max the largest normal or shear stiffness in play (safety 0.2 is a
//   tenth of the undamped central-difference limit 2 sqrt(m/k); the coupled translation-rotation shear
//   mode omega_t = sqrt(3.5 k_s/m) is well inside that margin), and
//   the explicit-integration limit of the modes of a ball with max_contacts ball-ball contacts, whose
//   dashpots make them overdamped: in uniform co-rotation neighbours slide past each other at 2 R omega,
//   so the shear dashpots decay spin at lambda_rot = N (10/3) c_s / m (2/3 from projecting on the contact
//   planes: exact for the 12 contacts of a face-centred-cubic ball) with spring rate
//   omega^2 = N (10/3) k_s / m; the checkerboard translation mode has lambda = N (2/3 c_n + 4/3 c_s) / m.
//   Leapfrog with the dashpot on the lagged half-step velocity keeps a mode stable while
//   lambda dt + omega^2 dt^2 / 2 < 2 (its characteristic root at -1), so dt is that equation's root.
// max_contacts = 12, the most equal spheres can touch (kissing number), makes any monodisperse packing
// safe. With Table 1 (beta 0.7 ball-ball) that limit, 1.22e-6 s for a 3 mm ball, is below the wall
// stiffness's 1.50e-6 s: a ball that gathers 10 or more co-rotating contacts under 500 kPa blew up at
// 1.50e-6 s (its spin grew 6x per 100 steps from the step it gained its 10th contact). Polydisperse
// packings can exceed 12 around their largest balls: raise max_contacts for them.
double stable_timestep(double m_min, const ContactModel& m, double safety = 0.2, int max_contacts = 12);

// An explicit timestep's check against the largest one accepted: a quarter of the undamped single-contact
// limit 2 sqrt(m/k), or the dashpot limit (stable_timestep with safety 0.5). "" when dt is within it,
// else "timestep <dt> s is above the stability limit <limit> s".
std::string timestep_limit_error(double dt, double m_min, const ContactModel& m);

// The one name table of each mode (input files, outputs, error messages), in declaration order.
inline constexpr std::array<std::pair<std::string_view, DashpotMode>, 4> kDashpotModeNames{{
    {"full", DashpotMode::full},
    {"no_tension", DashpotMode::no_tension},
    {"slip", DashpotMode::slip},
    {"no_tension_slip", DashpotMode::no_tension_slip},
}};
inline constexpr std::array<std::pair<std::string_view, RollingModel>, 3> kRollingModelNames{{
    {"none", RollingModel::none},
    {"rrlinear", RollingModel::rrlinear},
    {"constant_torque", RollingModel::constant_torque},
}};

std::string_view to_string(DashpotMode m);
std::string_view to_string(RollingModel m);
DashpotMode dashpot_mode_from_string(std::string_view s);  // "full", "no_tension", "slip", "no_tension_slip"
RollingModel rolling_model_from_string(std::string_view s);  // "none", "rrlinear", "constant_torque"

}  // namespace dem
