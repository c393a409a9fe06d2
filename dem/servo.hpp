// Stress servo for a wall (or a group of walls moving together), PFC style: the wall velocity is
// proportional to the stress error, v = G (sigma_measured - sigma_target) along the wall's outward
// direction, with the gain G = alpha A / (k_n N_c dt) chosen so that one step removes about a
// fraction alpha of the error if the N_c contacts were the only compliance, and |v| capped.
#pragma once

#include <cstdint>

namespace dem {

struct ServoConfig {
  double gain_factor = 0.5;  // alpha [-]
  double max_speed = 0.01;   // cap on |v| [m/s]
  double area = 1.0;         // loaded area A [m²]
  double k_contact = 1.0;    // normal stiffness of one wall contact [N/m]
};

struct ServoState {
  double last_error = 0.0;     // sigma_measured - sigma_target of the last update [Pa]
  double last_velocity = 0.0;  // [m/s]
  std::int64_t updates = 0;
};

// Returns the wall speed along its outward direction (positive = the wall retreats, relieving stress).
// With no contact the wall approaches at the speed cap (sign of the error decides).
double servo_velocity(const ServoConfig& c, ServoState& s, double sigma_measured, double sigma_target,
                      int n_contacts, double dt);

}  // namespace dem
