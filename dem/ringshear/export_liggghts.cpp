#include "dem/ringshear/export_liggghts.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "dem/common/files.hpp"

namespace dem::ringshear {

namespace {

struct Tri {
  Vec3 a, b, c;
};
using Mesh = std::vector<Tri>;

std::string g17(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// Adds the quad a-b-c-d (counter-clockwise seen from its outer normal `out`) as two triangles, each
// oriented so that its normal points along `out`.
void quad(Mesh& m, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, const Vec3& out) {
  auto add = [&](const Vec3& p, const Vec3& q, const Vec3& r) {
    if ((q - p).cross(r - p).dot(out) >= 0.0) {
      m.push_back({p, q, r});
    } else {
      m.push_back({p, r, q});
    }
  };
  add(a, b, c);
  add(a, c, d);
}

int segments(double length, double size) {
  return std::max(1, static_cast<int>(std::ceil(length / size - 1e-9)));
}

Vec3 polar(double r, double phi, double z) {
  return Vec3(r * std::cos(phi), r * std::sin(phi), z);
}

// Annulus r_in..r_out at height z, normal +-z (up = true: +z).
void annulus(Mesh& m, double r_in, double r_out, double z, int n_phi, int n_r, bool up) {
  const Vec3 out(0, 0, up ? 1.0 : -1.0);
  for (int j = 0; j < n_phi; ++j) {
    const double p0 = 2.0 * kPi * j / n_phi, p1 = 2.0 * kPi * (j + 1) / n_phi;
    for (int i = 0; i < n_r; ++i) {
      const double r0 = r_in + (r_out - r_in) * i / n_r, r1 = r_in + (r_out - r_in) * (i + 1) / n_r;
      quad(m, polar(r0, p0, z), polar(r1, p0, z), polar(r1, p1, z), polar(r0, p1, z), out);
    }
  }
}

// Cylinder of radius r from z0 to z1; the balls are outside (inner cylinder) or inside (outer).
void cylinder(Mesh& m, double r, double z0, double z1, int n_phi, int n_z, bool balls_inside) {
  for (int j = 0; j < n_phi; ++j) {
    const double p0 = 2.0 * kPi * j / n_phi, p1 = 2.0 * kPi * (j + 1) / n_phi;
    const double pm = 0.5 * (p0 + p1);
    const Vec3 out = (balls_inside ? -1.0 : 1.0) * Vec3(std::cos(pm), std::sin(pm), 0.0);
    for (int i = 0; i < n_z; ++i) {
      const double za = z0 + (z1 - z0) * i / n_z, zb = z0 + (z1 - z0) * (i + 1) / n_z;
      quad(m, polar(r, p0, za), polar(r, p1, za), polar(r, p1, zb), polar(r, p0, zb), out);
    }
  }
}

// Flange k: the project's box (cell.cpp) between z0 and z1, its free face at z_free (= z1 for a bottom
// flange, z0 for a top one). Faces against the plate and the cylinders are left out.
void flange(Mesh& m, const CellConfig& c, int k, double z0, double z1, bool free_up, double piece) {
  const double phi = 2.0 * kPi * k / c.flanges;
  const Vec3 er(std::cos(phi), std::sin(phi), 0.0), et(-std::sin(phi), std::cos(phi), 0.0);
  const double ht = 0.5 * c.flange_thickness;
  const int n_l = segments(c.outer_radius - c.inner_radius, piece);
  const int n_h = 1;
  auto at = [&](double r, double t, double z) { return Vec3(r * er + t * et + Vec3(0, 0, z)); };
  for (int i = 0; i < n_l; ++i) {
    const double ra = c.inner_radius + (c.outer_radius - c.inner_radius) * i / n_l;
    const double rb = c.inner_radius + (c.outer_radius - c.inner_radius) * (i + 1) / n_l;
    for (int s : {-1, 1})  // side faces
      for (int h = 0; h < n_h; ++h) {
        const double za = z0 + (z1 - z0) * h / n_h, zb = z0 + (z1 - z0) * (h + 1) / n_h;
        quad(m, at(ra, s * ht, za), at(rb, s * ht, za), at(rb, s * ht, zb), at(ra, s * ht, zb), s * et);
      }
    const double zf = free_up ? z1 : z0;  // free face
    quad(m, at(ra, -ht, zf), at(rb, -ht, zf), at(rb, ht, zf), at(ra, ht, zf), Vec3(0, 0, free_up ? 1 : -1));
  }
}

void write_stl(const std::string& path, const std::string& name, const Mesh& m) {
  std::string o = "solid " + name + "\n";
  for (const Tri& t : m) {
    const Vec3 n = (t.b - t.a).cross(t.c - t.a).normalized();
    o += "  facet normal " + g17(n.x()) + " " + g17(n.y()) + " " + g17(n.z()) + "\n    outer loop\n";
    for (const Vec3* p : {&t.a, &t.b, &t.c})
      o += "      vertex " + g17(p->x()) + " " + g17(p->y()) + " " + g17(p->z()) + "\n";
    o += "    endloop\n  endfacet\n";
  }
  o += "endsolid " + name + "\n";
  common::write_file_atomic(path, o);
}

// Segments of the circumference of radius r no longer than `size`, a multiple of the flange count (the
// flanges then sit at the same place in every mesh).
int circumference_segments(double r, double size, int flanges) {
  const int f = std::max(1, flanges);
  return f * segments(2.0 * kPi * r, size * f);
}

}  // namespace

LiggghtsExport write_liggghts(const World& w, const Cell& cell, const RingShearConfig& cfg,
                              const std::string& dir, const std::string& label) {
  if (cfg.cell.sector_deg != 360.0)
    throw DemError("export-liggghts: the LIGGGHTS deck models the full ring; cell.sector_deg is " +
                   g17(cfg.cell.sector_deg));
  std::filesystem::create_directories(dir);
  const Particles& P = w.particles;
  const CellConfig& c = cfg.cell;
  const double d = cfg.specimen.diameter;
  const double top = cell.top_z(w);
  LiggghtsExport ex;
  ex.particles = static_cast<std::size_t>(P.size());
  ex.h0 = top;

  // box: the annulus with a margin; in z from below the bottom platen to a diameter above the cylinders
  const double margin = 2e-3;
  const double z_cyl = top + 2.0 * d;  // cylinders reach above the top platen (it may rise while sheared)
  const double xlo = -c.outer_radius - margin, xhi = c.outer_radius + margin;
  const double zlo = -margin, zhi = z_cyl + margin;

  // --- balls (ids 1..N in the order of the persistent ids)
  std::vector<Index> order(static_cast<std::size_t>(P.size()));
  for (Index i = 0; i < P.size(); ++i) order[static_cast<std::size_t>(i)] = i;
  std::sort(order.begin(), order.end(), [&](Index a, Index b) { return P.id[a] < P.id[b]; });
  std::string data =
      "LIGGGHTS data file: ring-shear specimen " + label + " (written by study export-liggghts)\n\n";
  data += std::to_string(P.size()) + " atoms\n2 atom types\n\n";
  data += g17(xlo) + " " + g17(xhi) + " xlo xhi\n" + g17(xlo) + " " + g17(xhi) + " ylo yhi\n" + g17(zlo) +
          " " + g17(zhi) + " zlo zhi\n\nAtoms\n\n";
  for (std::size_t k = 0; k < order.size(); ++k) {
    const Index i = order[k];
    const double vol = 4.0 / 3.0 * kPi * P.radius[i] * P.radius[i] * P.radius[i];
    data += std::to_string(k + 1) + " 1 " + g17(2.0 * P.radius[i]) + " " + g17(P.mass[i] / vol) + " " +
            g17(P.x[i].x()) + " " + g17(P.x[i].y()) + " " + g17(P.x[i].z()) + "\n";
  }
  data += "\nVelocities\n\n";
  for (std::size_t k = 0; k < order.size(); ++k) {
    const Index i = order[k];
    data += std::to_string(k + 1) + " " + g17(P.v[i].x()) + " " + g17(P.v[i].y()) + " " + g17(P.v[i].z()) +
            " " + g17(P.w[i].x()) + " " + g17(P.w[i].y()) + " " + g17(P.w[i].z()) + "\n";
  }
  common::write_file_atomic(dir + "/specimen.data", data);

  // --- meshes, as coarse as the geometry allows: LIGGGHTS' cost grows with the triangles of a moving
  // mesh (measured on the smoke cell: 1080 triangles per platen took 2.3x the CPU time of 216)
  const int n_plate = std::max(1, c.flanges) * segments(36.0, double(std::max(1, c.flanges)));  // <= 10 deg
  const int n_r = segments(c.outer_radius - c.inner_radius, 0.025);
  const double flange_piece = 0.025;  // along the radius
  const double chord = 2e-3;          // cylinders, along the circumference
  Mesh bottom, topm, inner, outer;
  annulus(bottom, c.inner_radius, c.outer_radius, 0.0, n_plate, n_r, true);
  for (int k = 0; k < c.flanges; ++k) flange(bottom, c, k, 0.0, c.flange_height, true, flange_piece);
  annulus(topm, c.inner_radius, c.outer_radius, top, n_plate, n_r, false);
  for (int k = 0; k < c.flanges; ++k) flange(topm, c, k, top - c.flange_height, top, false, flange_piece);
  const int n_z = segments(z_cyl, 0.03);
  cylinder(inner, c.inner_radius, 0.0, z_cyl, circumference_segments(c.inner_radius, chord, c.flanges), n_z,
           false);
  cylinder(outer, c.outer_radius, 0.0, z_cyl, circumference_segments(c.outer_radius, chord, c.flanges), n_z,
           true);
  write_stl(dir + "/bottom.stl", "bottom", bottom);
  write_stl(dir + "/top.stl", "top", topm);
  write_stl(dir + "/inner.stl", "inner", inner);
  write_stl(dir + "/outer.stl", "outer", outer);
  ex.triangles = bottom.size() + topm.size() + inner.size() + outer.size();

  // --- variables: cell, loading, Table 1 for LIGGGHTS
  const ContactModel model = cfg.contact_model(true);
  const double r0 = 0.5 * d;
  const double m_ball = cfg.specimen.density * 4.0 / 3.0 * kPi * r0 * r0 * r0;
  // PFC dashpot c = 2 beta sqrt(m_c k); LIGGGHTS hooke/stiffness (absolute_damping off) F = gamma m_eff v
  // with m_eff = m_i m_j / (m_i + m_j) (ball-wall: m_i), so gamma = c / m_eff = 2 beta sqrt(k / m_eff)
  // (exact for the monodisperse specimen)
  auto gamma = [](double beta, double k, double m_eff) { return 2.0 * beta * std::sqrt(k / m_eff); };
  const LinearParams& bb = model.ball_ball;
  const LinearParams& bw = model.ball_wall;
  std::string v = "# written by study export-liggghts: " + label + "\n";
  auto var = [&](const std::string& name, double x, const std::string& note) {
    v += "variable " + name + " equal " + g17(x) + (note.empty() ? "" : "  # " + note) + "\n";
  };
  var("n_balls", double(P.size()), "");
  var("xlo", xlo, "box [m]");
  var("xhi", xhi, "");
  var("zlo", zlo, "");
  var("zhi", zhi, "");
  var("r_in", c.inner_radius, "cell [m]");
  var("r_out", c.outer_radius, "");
  var("r_mean", cfg.mean_radius(), "R_m of gamma = theta R_m / h0");
  var("flange_height", c.flange_height, "");
  var("flange_thickness", c.flange_thickness, "");
  var("flanges", c.flanges, "per platen");
  var("area", cell.area, "annulus [m2]");
  var("h0", top, "top platen height at the start of shear [m]");
  var("diameter", d, "[m]");
  var("m_ball", m_ball, "[kg]");
  var("sigma_n", cfg.loading.normal_stress, "[Pa]");
  var("F_target", cfg.loading.normal_stress * cell.area, "sigma_n x area [N]");
  var("omega", cfg.omega(), "bottom platen [rad/s], + = counter-clockwise about +z");
  var("servo_alpha", cfg.servo.gain_factor, "alpha of G = alpha A / (k_n,wall N_c dt)");
  var("servo_vmax", cfg.servo.max_speed, "[m/s]");
  var("nc_top", double(std::max(1, cell.top_contacts(w))), "contacts on the top group at export");
  var("dt_project", w.dt, "the project's timestep [s]");
  var("kn_bb", bb.kn, "Table 1 ball-ball [N/m]");
  var("kt_bb", bb.ks, "");
  var("mu_bb", bb.mu, "");
  var("mur_bb", model.rolling == RollingModel::none ? 0.0 : bb.mu_r, "");
  var("gamman_bb", gamma(bb.beta_n, bb.kn, 0.5 * m_ball), "2 beta_n sqrt(kn / m_eff), m_eff = m/2 [1/s]");
  var("gammat_bb", gamma(bb.beta_s, bb.ks, 0.5 * m_ball), "2 beta_s sqrt(ks / m_eff) [1/s]");
  var("kn_bw", bw.kn, "Table 1 ball-wall [N/m]");
  var("kt_bw", bw.ks, "");
  var("mu_bw", bw.mu, "");
  var("mur_bw", model.rolling == RollingModel::none ? 0.0 : bw.mu_r, "");
  var("gamman_bw", gamma(bw.beta_n, bw.kn, m_ball), "m_eff = m [1/s]");
  var("gammat_bw", gamma(bw.beta_s, bw.ks, m_ball), "");
  common::write_file_atomic(dir + "/specimen.in", v);
  return ex;
}

}  // namespace dem::ringshear
