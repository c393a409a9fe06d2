#include "dem/particles.hpp"

namespace dem {

Index Particles::add_sphere(const Vec3& pos, double r, double rho, const Vec3& vel, const Vec3& omega) {
  if (!(r > 0.0) || !(rho > 0.0)) throw DemError("add_sphere: radius and density must be > 0");
  const double m = rho * 4.0 / 3.0 * kPi * r * r * r;
  const Index new_id = size();
  x.push_back(pos);
  v.push_back(vel);
  w.push_back(omega);
  f.push_back(Vec3::Zero());
  t.push_back(Vec3::Zero());
  radius.push_back(r);
  mass.push_back(m);
  inv_mass.push_back(1.0 / m);
  inv_inertia.push_back(1.0 / (0.4 * m * r * r));
  id.push_back(new_id);
  return new_id;
}

namespace {
template <class T>
void apply_perm(std::vector<T>& a, const std::vector<Index>& perm, std::vector<T>& scratch) {
  scratch.resize(a.size());
  for (std::size_t k = 0; k < perm.size(); ++k) scratch[k] = a[static_cast<std::size_t>(perm[k])];
  a.swap(scratch);
}
}  // namespace

void Particles::permute(const std::vector<Index>& perm) {
  std::vector<Vec3> sv;
  std::vector<double> sd;
  std::vector<Index> si;
  apply_perm(x, perm, sv);
  apply_perm(v, perm, sv);
  apply_perm(w, perm, sv);
  apply_perm(f, perm, sv);
  apply_perm(t, perm, sv);
  apply_perm(radius, perm, sd);
  apply_perm(mass, perm, sd);
  apply_perm(inv_mass, perm, sd);
  apply_perm(inv_inertia, perm, sd);
  apply_perm(id, perm, si);
}

std::vector<Index> Particles::slot_of_id() const {
  std::vector<Index> s(id.size(), -1);
  for (Index k = 0; k < size(); ++k) s[static_cast<std::size_t>(id[k])] = k;
  return s;
}

}  // namespace dem
