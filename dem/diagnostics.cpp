#include "dem/diagnostics.hpp"

#include <algorithm>
#include <cmath>

namespace dem {

double kinetic_energy(const World& w) {
  const Particles& P = w.particles;
  double e = 0.0;
  for (Index i = 0; i < P.size(); ++i)
    e += 0.5 * P.mass[i] * P.v[i].squaredNorm() + 0.5 / P.inv_inertia[i] * P.w[i].squaredNorm();
  return e;
}

double unbalanced_force_ratio(const World& w) {
  const Particles& P = w.particles;
  const NeighbourData& nb = w.nb;
  double f_net = 0.0;
  for (Index i = 0; i < P.size(); ++i) f_net += P.f[i].norm();
  double f_contact = 0.0;
  std::int64_t nc = 0;
  for (std::size_t p = 0; p < nb.pair_active.size(); ++p)
    if (nb.pair_active[p]) {
      f_contact += nb.pair_force[p].norm();
      ++nc;
    }
  for (std::size_t q = 0; q < nb.wall_active.size(); ++q)
    if (nb.wall_active[q]) {
      f_contact += nb.wall_force[q].norm();
      ++nc;
    }
  if (nc == 0 || f_contact == 0.0 || P.size() == 0) return 0.0;
  return (f_net / P.size()) / (f_contact / static_cast<double>(nc));
}

double max_overlap_ratio(const World& w) {
  const Particles& P = w.particles;
  const NeighbourData& nb = w.nb;
  double m = 0.0;
  if (!nb.valid) return 0.0;
  for (Index i = 0; i < P.size(); ++i) {
    for (Index p = nb.row_start[i]; p < nb.row_start[i + 1]; ++p) {
      if (!nb.pair_active[p]) continue;
      const Index j = nb.pair_j[p];
      const double delta = P.radius[i] + P.radius[j] - (P.x[i] - P.x[j]).norm();
      m = std::max(m, delta / std::min(P.radius[i], P.radius[j]));
    }
    for (Index q = nb.wall_start[i]; q < nb.wall_start[i + 1]; ++q) {
      if (!nb.wall_active[q]) continue;
      const double delta = P.radius[i] - (P.x[i] - nb.wall_point[q]).norm();
      m = std::max(m, delta / P.radius[i]);
    }
  }
  return m;
}

std::optional<Index> find_non_finite(const World& w) {
  const Particles& P = w.particles;
  for (Index i = 0; i < P.size(); ++i)
    if (!P.x[i].allFinite() || !P.v[i].allFinite() || !P.w[i].allFinite()) return i;
  return std::nullopt;
}

}  // namespace dem
