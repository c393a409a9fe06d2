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
  // all ball-ball contacts, then all ball-wall contacts (this order of the sum is part of the results)
  for_each_active_pair(w, [&](Index, Index, Index p) {
    f_contact += nb.pair_force[p].norm();
    ++nc;
  });
  for_each_active_wall_contact(w, [&](Index, Index, Index q) {
    f_contact += nb.wall_force[q].norm();
    ++nc;
  });
  if (nc == 0 || f_contact == 0.0 || P.size() == 0) return 0.0;
  return (f_net / P.size()) / (f_contact / static_cast<double>(nc));
}

double max_overlap_ratio(const World& w) {
  const Particles& P = w.particles;
  const NeighbourData& nb = w.nb;
  double m = 0.0;
  if (!nb.valid) return 0.0;
  for_each_active_contact(
      w,
      [&](Index i, Index j, Index p) {
        const double delta =
            P.radius[i] + P.radius[j] - (P.x[i] - image_position(w, j, nb.pair_image[p])).norm();
        m = std::max(m, delta / std::min(P.radius[i], P.radius[j]));
      },
      [&](Index i, Index, Index q) {
        const double delta = P.radius[i] - (image_position(w, i, nb.wall_image[q]) - nb.wall_point[q]).norm();
        m = std::max(m, delta / P.radius[i]);
      });
  return m;
}

std::optional<Index> find_non_finite(const World& w) {
  const Particles& P = w.particles;
  for (Index i = 0; i < P.size(); ++i)
    if (!P.x[i].allFinite() || !P.v[i].allFinite() || !P.w[i].allFinite()) return i;
  return std::nullopt;
}

}  // namespace dem
