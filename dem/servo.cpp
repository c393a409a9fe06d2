#include "dem/servo.hpp"

#include <algorithm>

namespace dem {

double servo_velocity(const ServoConfig& c, ServoState& s, double sigma_measured, double sigma_target,
                      int n_contacts, double dt) {
  const double err = sigma_measured - sigma_target;
  double v;
  if (n_contacts <= 0) {
    v = err > 0.0 ? c.max_speed : -c.max_speed;
  } else {
    const double g = c.gain_factor * c.area / (c.k_contact * n_contacts * dt);
    v = std::clamp(g * err, -c.max_speed, c.max_speed);
  }
  s.last_error = err;
  s.last_velocity = v;
  ++s.updates;
  return v;
}

}  // namespace dem
