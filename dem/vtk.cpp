#include "dem/vtk.hpp"

#include <cmath>
#include <sstream>
#include <vector>

#include "dem/common/files.hpp"

namespace dem {

namespace {
void write_file(const std::string& path, const std::string& text) {
  try {
    common::write_file_atomic(path, text);
  } catch (const common::FileError& e) {
    throw DemError(e.what());  // the engine's one error type (dem/types.hpp)
  }
}
}  // namespace

void write_particles_vtp(const std::string& path, const World& w) {
  const Particles& P = w.particles;
  std::ostringstream o;
  o.precision(9);
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
    << "<PolyData><Piece NumberOfPoints=\"" << P.size() << "\" NumberOfVerts=\"" << P.size()
    << "\">\n<Points>"
    << "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (Index i = 0; i < P.size(); ++i) o << P.x[i].x() << " " << P.x[i].y() << " " << P.x[i].z() << "\n";
  o << "</DataArray></Points>\n<PointData Scalars=\"radius\">\n";
  o << "<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
  for (Index i = 0; i < P.size(); ++i) o << P.radius[i] << "\n";
  o << "</DataArray>\n<DataArray type=\"Int32\" Name=\"id\" format=\"ascii\">\n";
  for (Index i = 0; i < P.size(); ++i) o << P.id[i] << "\n";
  for (auto [name, arr] : {std::pair{"velocity", &P.v}, std::pair{"angular_velocity", &P.w}}) {
    o << "</DataArray>\n<DataArray type=\"Float64\" Name=\"" << name
      << "\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (const Vec3& v : *arr) o << v.x() << " " << v.y() << " " << v.z() << "\n";
  }
  o << "</DataArray>\n</PointData>\n<Verts><DataArray type=\"Int64\" Name=\"connectivity\" "
       "format=\"ascii\">\n";
  for (Index i = 0; i < P.size(); ++i) o << i << "\n";
  o << "</DataArray><DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (Index i = 0; i < P.size(); ++i) o << i + 1 << "\n";
  o << "</DataArray></Verts>\n</Piece></PolyData></VTKFile>\n";
  write_file(path, o.str());
}

namespace {
struct Mesh {
  std::vector<Vec3> pts;
  std::vector<std::vector<long>> polys;
  std::vector<int> wall;
  void quad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, int id) {
    const long k = static_cast<long>(pts.size());
    pts.insert(pts.end(), {a, b, c, d});
    polys.push_back({k, k + 1, k + 2, k + 3});
    wall.push_back(id);
  }
};
Vec3 ortho(const Vec3& n) {
  return n.unitOrthogonal();
}
}  // namespace

void write_walls_vtp(const std::string& path, const World& w, double extent) {
  Mesh m;
  const int seg = 72;
  for (std::size_t k = 0; k < w.walls.size(); ++k) {
    const Wall& wall = w.walls[k];
    const Mat3 q = wall.rotation;
    const Vec3 ap0 = wall.motion.axis_point;
    auto pose = [&](const Vec3& x0) { return Vec3(ap0 + wall.offset + q * (x0 - ap0)); };
    const int id = static_cast<int>(k);
    if (auto* p = std::get_if<PlaneWall>(&wall.shape)) {
      const Vec3 a = ortho(p->normal), b = p->normal.cross(a);
      m.quad(pose(p->point + extent * (a + b)), pose(p->point + extent * (-a + b)),
             pose(p->point + extent * (-a - b)), pose(p->point + extent * (a - b)), id);
    } else if (auto* an = std::get_if<AnnularPlate>(&wall.shape)) {
      const Vec3 a = ortho(an->normal), b = an->normal.cross(a);
      for (int s = 0; s < seg; ++s) {
        const double t0 = 2 * kPi * s / seg, t1 = 2 * kPi * (s + 1) / seg;
        const Vec3 e0 = std::cos(t0) * a + std::sin(t0) * b, e1 = std::cos(t1) * a + std::sin(t1) * b;
        m.quad(pose(an->center + an->r_in * e0), pose(an->center + an->r_out * e0),
               pose(an->center + an->r_out * e1), pose(an->center + an->r_in * e1), id);
      }
    } else if (auto* c = std::get_if<CylinderWall>(&wall.shape)) {
      const Vec3 a = ortho(c->axis), b = c->axis.cross(a);
      const double z0 = std::max(c->z_min, -extent), z1 = std::min(c->z_max, extent);
      for (int s = 0; s < seg; ++s) {
        const double t0 = 2 * kPi * s / seg, t1 = 2 * kPi * (s + 1) / seg;
        const Vec3 e0 = c->radius * (std::cos(t0) * a + std::sin(t0) * b);
        const Vec3 e1 = c->radius * (std::cos(t1) * a + std::sin(t1) * b);
        m.quad(pose(c->base + z0 * c->axis + e0), pose(c->base + z0 * c->axis + e1),
               pose(c->base + z1 * c->axis + e1), pose(c->base + z1 * c->axis + e0), id);
      }
    } else if (auto* bx = std::get_if<BoxWall>(&wall.shape)) {
      auto corner = [&](int sx, int sy, int sz) {
        return pose(bx->center + bx->axes * Vec3(sx * bx->half.x(), sy * bx->half.y(), sz * bx->half.z()));
      };
      m.quad(corner(-1, -1, -1), corner(1, -1, -1), corner(1, 1, -1), corner(-1, 1, -1), id);
      m.quad(corner(-1, -1, 1), corner(1, -1, 1), corner(1, 1, 1), corner(-1, 1, 1), id);
      m.quad(corner(-1, -1, -1), corner(1, -1, -1), corner(1, -1, 1), corner(-1, -1, 1), id);
      m.quad(corner(-1, 1, -1), corner(1, 1, -1), corner(1, 1, 1), corner(-1, 1, 1), id);
      m.quad(corner(-1, -1, -1), corner(-1, 1, -1), corner(-1, 1, 1), corner(-1, -1, 1), id);
      m.quad(corner(1, -1, -1), corner(1, 1, -1), corner(1, 1, 1), corner(1, -1, 1), id);
    }
  }
  std::ostringstream o;
  o.precision(9);
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
    << "<PolyData><Piece NumberOfPoints=\"" << m.pts.size() << "\" NumberOfPolys=\"" << m.polys.size()
    << "\">\n"
    << "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const Vec3& p : m.pts) o << p.x() << " " << p.y() << " " << p.z() << "\n";
  o << "</DataArray></Points>\n<CellData Scalars=\"wall\"><DataArray type=\"Int32\" Name=\"wall\" "
       "format=\"ascii\">\n";
  for (int id : m.wall) o << id << "\n";
  o << "</DataArray></CellData>\n<Polys><DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  long off = 0;
  for (const auto& p : m.polys)
    for (long v : p) o << v << "\n";
  o << "</DataArray><DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (const auto& p : m.polys) o << (off += static_cast<long>(p.size())) << "\n";
  o << "</DataArray></Polys>\n</Piece></PolyData></VTKFile>\n";
  write_file(path, o.str());
}

}  // namespace dem
