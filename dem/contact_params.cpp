#include "dem/contact_params.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

#include "dem/common/enum_names.hpp"

namespace dem {

namespace {
void check(double v, std::string_view what, std::string_view field) {
  if (!std::isfinite(v) || v < 0.0)
    throw DemError(std::string(what) + "." + std::string(field) + " = " + std::to_string(v) +
                   ": must be finite and >= 0");
}
}  // namespace

void validate(const LinearParams& p, std::string_view what) {
  check(p.kn, what, "kn");
  check(p.ks, what, "ks");
  check(p.mu, what, "mu");
  check(p.mu_r, what, "mu_r");
  check(p.beta_n, what, "beta_n");
  check(p.beta_s, what, "beta_s");
}

void validate(const ContactModel& m) {
  validate(m.ball_ball, "ball_ball");
  validate(m.ball_wall, "ball_wall");
  if (!(m.local_damping >= 0.0 && m.local_damping < 1.0))
    throw DemError("local_damping = " + std::to_string(m.local_damping) + ": must be in [0, 1)");
}

LinearParams from_deformability(double emod, double kratio, double r1, double r2, LinearParams base) {
  if (!(emod > 0.0) || !(kratio > 0.0) || !(r1 > 0.0))
    throw DemError("from_deformability: emod, kratio and radius must be > 0");
  const bool wall = r2 <= 0.0;
  const double rbar = wall ? r1 : std::min(r1, r2);
  const double length = wall ? r1 : r1 + r2;
  base.kn = kPi * rbar * rbar * emod / length;
  base.ks = base.kn / kratio;
  return base;
}

double stable_timestep(double m_min, const ContactModel& m, double safety, int max_contacts) {
  const double k_max = std::max({m.ball_ball.kn, m.ball_ball.ks, m.ball_wall.kn, m.ball_wall.ks});
  if (!(k_max > 0.0) || !(m_min > 0.0)) throw DemError("stable_timestep: need positive mass and stiffness");
  const double dt_spring = safety * std::sqrt(m_min / k_max);
  // dashpot limit: c = 2 beta sqrt(m_c k) per contact (m_c = m/2 ball-ball, m ball-wall)
  auto c_of = [&](double beta, double k, double mc) { return 2.0 * beta * std::sqrt(mc * k); };
  const double cs = std::max(c_of(m.ball_ball.beta_s, m.ball_ball.ks, 0.5 * m_min),
                             c_of(m.ball_wall.beta_s, m.ball_wall.ks, m_min));
  const double cn = std::max(c_of(m.ball_ball.beta_n, m.ball_ball.kn, 0.5 * m_min),
                             c_of(m.ball_wall.beta_n, m.ball_wall.kn, m_min));
  if (max_contacts < 1) throw DemError("stable_timestep: max_contacts must be at least 1");
  const double n = max_contacts;
  // each mode: damping rate lambda and spring rate omega^2 of the same contacts; leapfrog with the
  // lagged half-step velocity in the dashpot is stable while lambda dt + omega^2 dt^2 / 2 < 2
  auto limit = [](double lambda, double omega2) {
    if (!(lambda > 0.0)) return std::numeric_limits<double>::infinity();
    if (!(omega2 > 0.0)) return 2.0 / lambda;
    return (std::sqrt(lambda * lambda + 4.0 * omega2) - lambda) / omega2;
  };
  // the many-contact modes are those of the ball-ball network (a ball touches a few walls at most; their
  // stiffness is covered by dt_spring), so their spring rates use the ball-ball stiffnesses
  const double ks = m.ball_ball.ks, kn = m.ball_ball.kn;
  const double dt_rot = limit(n * (10.0 / 3.0) * cs / m_min, n * (10.0 / 3.0) * ks / m_min);
  const double dt_trans =
      limit(n * (2.0 / 3.0 * cn + 4.0 / 3.0 * cs) / m_min, n * (2.0 / 3.0 * kn + 4.0 / 3.0 * ks) / m_min);
  return std::min({dt_spring, dt_rot, dt_trans});
}

std::string timestep_limit_error(double dt, double m_min, const ContactModel& m) {
  const double limit = stable_timestep(m_min, m, 0.5);
  if (!(dt > limit)) return "";
  char msg[160];
  std::snprintf(msg, sizeof msg, "timestep %.4g s is above the stability limit %.4g s", dt, limit);
  return msg;
}

std::string_view to_string(DashpotMode m) {
  return common::name_of(kDashpotModeNames, m);
}
std::string_view to_string(RollingModel m) {
  return common::name_of(kRollingModelNames, m);
}
DashpotMode dashpot_mode_from_string(std::string_view s) {
  if (const auto v = common::value_named(kDashpotModeNames, s)) return *v;
  throw DemError("unknown dashpot mode '" + std::string(s) + "' (" + common::name_list(kDashpotModeNames) +
                 ")");
}
RollingModel rolling_model_from_string(std::string_view s) {
  if (const auto v = common::value_named(kRollingModelNames, s)) return *v;
  throw DemError("unknown rolling model '" + std::string(s) + "' (" + common::name_list(kRollingModelNames) +
                 ")");
}

}  // namespace dem
