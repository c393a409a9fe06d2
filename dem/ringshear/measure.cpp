#include "dem/ringshear/measure.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <type_traits>

#include "dem/averaging.hpp"
#include "dem/common/csv.hpp"
#include "dem/common/files.hpp"
#include "dem/common/strings.hpp"
#include "dem/diagnostics.hpp"

namespace dem::ringshear {

const std::vector<std::string>& sample_columns() {
  static const std::vector<std::string> c = [] {
    std::vector<std::string> n;
    Sample{}.visit_fields([&](const char* k, const double&, const char*) { n.emplace_back(k); });
    return n;
  }();
  return c;
}

double Sample::get(const std::string& name) const {
  const double* found = nullptr;
  visit_fields([&](const char* k, const double& f, const char*) {
    if (!found && name == k) found = &f;
  });
  if (!found) throw std::out_of_range("no time-series column " + name);
  return *found;
}

std::vector<double> sample_column(const std::vector<Sample>& s, const std::string& name) {
  std::vector<double> out;
  out.reserve(s.size());
  for (const Sample& x : s) out.push_back(x.get(name));
  return out;
}

std::string series_csv(const std::vector<Sample>& s) {
  std::string o;
  const auto& cols = sample_columns();
  for (std::size_t k = 0; k < cols.size(); ++k) o += (k ? "," : "") + cols[k];
  o += "\n";
  for (const Sample& x : s) {
    bool first = true;
    x.visit_fields([&](const char*, const double& v, const char*) {
      o += (first ? "" : ",") + common::number_text(v);
      first = false;
    });
    o += "\n";
  }
  return o;
}

namespace {

// A cell as common::parse_number reads it (an empty cell: NaN); false when it is not a number.
bool cell_number(const std::string& cell, double& v) {
  v = common::parse_number(cell);
  const auto b = cell.find_first_not_of(" \t");
  if (!std::isnan(v) || b == std::string::npos) return true;
  const char* start = cell.c_str() + b;  // "nan" is a number, "1.5x" is not
  char* end = nullptr;
  std::strtod(start, &end);
  if (end == start) return false;
  while (*end == ' ' || *end == '\t') ++end;
  return *end == '\0';
}

// The records of a CSV text with a header, every row as wide as the header.
std::vector<std::vector<std::string>> table_records(const std::string& text) {
  auto recs = common::parse_csv(text);
  if (recs.empty()) throw std::runtime_error("empty (no header)");
  for (std::size_t r = 1; r < recs.size(); ++r)
    if (recs[r].size() != recs[0].size())
      throw std::runtime_error("row " + std::to_string(r) + " has " + std::to_string(recs[r].size()) +
                               " cells, the header " + std::to_string(recs[0].size()));
  return recs;
}

// The header's column of `name`, or -1.
long column_of(const std::vector<std::string>& header, const std::string& name) {
  const auto it = std::find(header.begin(), header.end(), name);
  return it == header.end() ? -1 : static_cast<long>(it - header.begin());
}

double number_at(const std::vector<std::vector<std::string>>& recs, std::size_t r, long col) {
  double v = 0.0;
  if (!cell_number(recs[r][static_cast<std::size_t>(col)], v))
    throw std::runtime_error("row " + std::to_string(r) + ", column " +
                             recs[0][static_cast<std::size_t>(col)] + ": '" +
                             recs[r][static_cast<std::size_t>(col)] + "' is not a number");
  return v;
}

}  // namespace

std::vector<Sample> parse_series_csv(const std::string& text, std::vector<std::string>* absent) {
  const auto recs = table_records(text);
  std::vector<long> at;  // the text's column of each field, -1 when it has none
  for (const auto& name : sample_columns()) {
    at.push_back(column_of(recs[0], name));
    if (at.back() < 0 && absent) absent->push_back(name);
  }
  std::vector<Sample> out;
  out.reserve(recs.size() - 1);
  for (std::size_t r = 1; r < recs.size(); ++r) {
    Sample x{};
    std::size_t k = 0;
    x.visit_fields([&](const char*, double& f, const char*) {
      const long c = at[k++];
      f = c < 0 ? std::numeric_limits<double>::quiet_NaN() : number_at(recs, r, c);
    });
    out.push_back(x);
  }
  return out;
}

std::vector<Sample> read_series_csv(const std::string& path) {
  std::string text;
  try {
    text = common::read_text(path);
  } catch (const std::exception& e) {
    throw DemError(e.what());
  }
  std::vector<std::string> absent;
  std::vector<Sample> out;
  try {
    out = parse_series_csv(text, &absent);
  } catch (const std::exception& e) {
    throw DemError(path + ": " + e.what());
  }
  if (!absent.empty()) throw DemError(path + ": no column " + absent.front());
  return out;
}

std::string profile_csv(const std::vector<VelocityProfile>& profiles) {
  std::string o = "shear_strain";
  ProfileRow{}.visit_fields([&](const char* k, const auto&, const char*) { o += std::string(",") + k; });
  o += "\n";
  for (const VelocityProfile& p : profiles)
    for (const ProfileRow& r : p.rows) {
      o += common::number_text(p.shear_strain);
      r.visit_fields([&](const char*, const auto& f, const char*) {
        if constexpr (std::is_same_v<std::decay_t<decltype(f)>, int>)
          o += "," + std::to_string(f);
        else
          o += "," + common::number_text(f);
      });
      o += "\n";
    }
  return o;
}

std::vector<VelocityProfile> parse_profile_csv(const std::string& text) {
  const auto recs = table_records(text);
  auto column = [&](const std::string& name) {
    const long c = column_of(recs[0], name);
    if (c < 0) throw std::runtime_error("no column " + name);
    return c;
  };
  const long strain = column("shear_strain");
  std::vector<long> at;
  ProfileRow{}.visit_fields([&](const char* k, const auto&, const char*) { at.push_back(column(k)); });
  std::vector<VelocityProfile> out;
  for (std::size_t r = 1; r < recs.size(); ++r) {
    const double g = number_at(recs, r, strain);
    ProfileRow row{};
    std::size_t k = 0;
    row.visit_fields([&](const char*, auto& f, const char*) {
      const double v = number_at(recs, r, at[k++]);
      if constexpr (std::is_same_v<std::decay_t<decltype(f)>, int>) {
        if (!(std::trunc(v) == v && std::abs(v) < 1e9))
          throw std::runtime_error("row " + std::to_string(r) + ": count '" +
                                   recs[r][static_cast<std::size_t>(at[k - 1])] + "' is not an integer");
        f = static_cast<int>(v);
      } else {
        f = v;
      }
    });
    // consecutive rows of one strain are one profile (NaN strains compare unequal: rows of their own)
    if (out.empty() || !(out.back().shear_strain == g)) out.push_back({g, {}});
    out.back().rows.push_back(row);
  }
  return out;
}

double granular_volume(const World& w, const Cell& cell) {
  const double h = cell.top_z(w);
  return cell.area * h - cell.flange_volume(h);
}

double global_porosity(const World& w, const Cell& cell) {
  const Particles& P = w.particles;
  double vs = 0.0;
  for (Index i = 0; i < P.size(); ++i) vs += 4.0 / 3.0 * kPi * P.radius[i] * P.radius[i] * P.radius[i];
  return 1.0 - vs / granular_volume(w, cell);
}

Sample take_sample(const World& w, const Cell& cell, const RingShearConfig& cfg, const ShearReference& ref,
                   double servo_error) {
  const Particles& P = w.particles;
  Sample s{};
  const double h = cell.top_z(w);
  const double theta = cell.bottom_angle(w) - ref.theta0;
  const double sgn = cfg.loading.shear_rate >= 0.0 ? 1.0 : -1.0;
  s.time_s = w.time - ref.time0;
  s.theta_deg = theta * 180.0 / kPi;
  s.shear_strain = std::abs(theta) * cfg.mean_radius() / ref.h0;
  s.vol_strain = (ref.h0 - h) / ref.h0;
  s.height_mm = h * 1e3;
  const double sigma_n = cell.sigma_top(w);
  s.sigma_n_kPa = sigma_n * 1e-3;
  const double r1 = cell.r_in, r2 = cell.r_out;
  // a sector carries ring_fraction of the full ring's torque: scaled to the full ring
  const double tau_factor = 3.0 / (2.0 * kPi * (r2 * r2 * r2 - r1 * r1 * r1)) / cell.ring_fraction;
  // the balls resist the bottom platen's rotation (torque against omega) and drag the top along
  s.tau_bottom_kPa = -sgn * cell.torque_bottom(w) * tau_factor * 1e-3;
  s.tau_top_kPa = sgn * cell.torque_top(w) * tau_factor * 1e-3;

  // contact stress, ball-ball and ball-wall contacts (see measure.hpp): in the shear zone between the
  // flange tips (the columns q, p, sigma_zz, tau_theta_z), and over the whole gap (sigma_zz_gap, q_bb)
  StressOptions so;
  so.frame = StressFrame::cylindrical;
  const StressSums gap = contact_stress_sums(w, so);
  const double r_max = 0.5 * cfg.specimen.diameter * (1.0 + cfg.specimen.radius_spread);
  so.slab_lo = cell.flange_height + r_max;
  so.slab_hi = h - cell.flange_height - r_max;
  so.use_slab = so.slab_hi > so.slab_lo;
  const StressSums zone = so.use_slab ? contact_stress_sums(w, so) : gap;
  const Mat3 sig = (zone.ball_ball + zone.walls) /
                   (so.use_slab ? cell.area * (so.slab_hi - so.slab_lo) : granular_volume(w, cell));
  s.q_kPa = deviatoric_stress_q(sig) * 1e-3;
  s.p_kPa = mean_stress_p(sig) * 1e-3;
  s.sigma_zz_kPa = -sig(2, 2) * 1e-3;
  // tension-positive sigma: the material above drags the lower part against the rotation, so
  // sigma_theta_z < 0 for omega > 0; reported positive in the shear sense.
  s.tau_thetaz_kPa = -sgn * 0.5 * (sig(1, 2) + sig(2, 1)) * 1e-3;
  s.sigma_zz_gap_kPa = -(gap.ball_ball + gap.walls)(2, 2) / granular_volume(w, cell) * 1e-3;
  // the ball-ball-only average over area x h of earlier versions (reads low: no wall half-branches)
  s.q_bb_kPa = deviatoric_stress_q(gap.ball_ball / (cell.area * h)) * 1e-3;

  s.porosity = global_porosity(w, cell);

  // coordination numbers
  const Index n = P.size();
  std::vector<int> nc(n, 0);
  std::int64_t contacts = 0;
  for_each_active_pair(w, [&](Index i, Index j, Index) {
    ++nc[i];
    ++nc[j];
    ++contacts;
  });
  s.cn = n > 0 ? 2.0 * double(contacts) / double(n) : 0.0;
  std::int64_t n0 = 0, n1 = 0;
  for (int c : nc) {
    n0 += c == 0;
    n1 += c == 1;
  }
  const double denom = double(n - n0 - n1);
  s.cn_mech = denom > 0 ? (2.0 * double(contacts) - double(n1)) / denom : 0.0;

  // measurement spheres at mid-height, evenly around the ring at the mean radius
  const int nr = cfg.output.rve_count;
  if (nr > 0) {
    const double rm = cfg.output.rve_radius;
    double vsolid = 0.0, csum = 0.0;
    std::int64_t inside = 0;
    for (int k = 0; k < nr; ++k) {
      const double phi = w.periodic.enabled ? w.periodic.theta0 + w.periodic.angle * (k + 0.5) / nr
                                            : 2.0 * kPi * (k + 0.5) / nr;
      const Vec3 c(cfg.mean_radius() * std::cos(phi), cfg.mean_radius() * std::sin(phi), 0.5 * h);
      vsolid += solid_volume_in_sphere(w, c, rm);
      for (Index i = 0; i < n; ++i)
        if ((P.x[i] - c).squaredNorm() < rm * rm) {
          csum += nc[i];
          ++inside;
        }
    }
    s.porosity_rve = 1.0 - vsolid / (nr * 4.0 / 3.0 * kPi * rm * rm * rm);
    s.cn_rve = inside > 0 ? csum / double(inside) : 0.0;
  }

  s.kinetic_energy_J = kinetic_energy(w);
  s.unbalanced_ratio = unbalanced_force_ratio(w);
  const double gamma_dot = std::abs(cfg.omega()) * cfg.mean_radius() / ref.h0;
  s.inertial_number =
      sigma_n > 0 ? gamma_dot * cfg.specimen.diameter / std::sqrt(sigma_n / cfg.specimen.density) : 0.0;
  s.servo_error_kPa = servo_error * 1e-3;
  s.tau_over_sigma = s.sigma_n_kPa != 0.0 ? s.tau_bottom_kPa / s.sigma_n_kPa : 0.0;
  return s;
}

std::vector<ProfileRow> velocity_profile(const World& w, const Cell& cell, double omega, int bins) {
  const Particles& P = w.particles;
  const double h = cell.top_z(w);
  std::vector<double> sum(bins, 0.0), rel(bins, 0.0);
  std::vector<int> cnt(bins, 0);
  for (Index i = 0; i < P.size(); ++i) {
    const Vec3& x = P.x[i];
    const double rho = std::hypot(x.x(), x.y());
    if (rho <= 0.0) continue;
    const Vec3 et(-x.y() / rho, x.x() / rho, 0.0);
    const double vt = P.v[i].dot(et);
    int b = static_cast<int>(x.z() / h * bins);
    b = std::max(0, std::min(bins - 1, b));
    sum[b] += vt;
    rel[b] += omega != 0.0 ? vt / (omega * rho) : 0.0;
    ++cnt[b];
  }
  std::vector<ProfileRow> out;
  for (int b = 0; b < bins; ++b) {
    const double zc = (b + 0.5) * h / bins;
    out.push_back({zc * 1e3, (b + 0.5) / bins, cnt[b] ? sum[b] / cnt[b] * 1e3 : 0.0,
                   cnt[b] ? rel[b] / cnt[b] : 0.0, cnt[b]});
  }
  return out;
}

}  // namespace dem::ringshear
