#include "dem/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <type_traits>
#include <utility>

#include "dem/common/files.hpp"
#include "dem/hash.hpp"

namespace dem {

namespace {

constexpr char kMagic[8] = {'R', 'S', 'H', 'R', 'C', 'K', 'P', 'T'};

// Counts the bytes (Sizer), then writes them into one buffer of that size (Writer): a 10 MB checkpoint
// was built by appends that grew the string again and again and then copied it once more (37 ms).
struct Sizer {
  std::size_t size = 0;
  template <class T>
  void pod(const T&) {
    size += sizeof(T);
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    size += sizeof(std::uint64_t) + v.size() * sizeof(T);
  }
  void str(const std::string& s) { size += sizeof(std::uint64_t) + s.size(); }
};

struct Writer {
  std::string out;
  template <class T>
  void pod(const T& v) {
    out.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    pod(static_cast<std::uint64_t>(v.size()));
    if (!v.empty()) out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void str(const std::string& s) {
    pod(static_cast<std::uint64_t>(s.size()));
    out.append(s);
  }
};

struct Reader {
  const std::string& in;
  std::size_t pos = 0;
  void need(std::size_t n) {
    if (pos + n > in.size()) throw DemError("checkpoint payload truncated");
  }
  template <class T>
  void pod(T& v) {
    need(sizeof(T));
    std::memcpy(static_cast<void*>(&v), in.data() + pos, sizeof(T));
    pos += sizeof(T);
  }
  template <class T>
  void vec(std::vector<T>& v) {
    std::uint64_t n = 0;
    pod(n);
    need(n * sizeof(T));
    v.resize(n);
    if (n) std::memcpy(static_cast<void*>(v.data()), in.data() + pos, n * sizeof(T));
    pos += n * sizeof(T);
  }
  void str(std::string& s) {
    std::uint64_t n = 0;
    pod(n);
    need(n);
    s.assign(in.data() + pos, n);
    pos += n;
  }
};

// Vec3/Mat3 are plain arrays of doubles; ContactHistory is two Vec3.
static_assert(sizeof(Vec3) == 3 * sizeof(double));
static_assert(sizeof(ContactHistory) == 6 * sizeof(double));
static_assert(sizeof(NeighbourData::ColumnLoad) == 6 * sizeof(double));

template <class Out>
void write_world(Out& o, const World& w) {
  o.pod(w.time);
  o.pod(w.step_count);
  o.pod(w.dt);
  o.pod(w.gravity);
  o.pod(w.model);
  o.pod(w.neighbour);
  o.pod(w.fixed_particles);
  o.pod(w.periodic);
  const Particles& P = w.particles;
  o.vec(P.x);
  o.vec(P.v);
  o.vec(P.w);
  o.vec(P.f);
  o.vec(P.t);
  o.vec(P.radius);
  o.vec(P.mass);
  o.vec(P.inv_mass);
  o.vec(P.inv_inertia);
  o.vec(P.id);
  o.pod(static_cast<std::uint64_t>(w.walls.size()));
  for (const Wall& wall : w.walls) {
    o.str(wall.name);
    o.pod(static_cast<std::uint32_t>(wall.shape.index()));
    std::visit([&](const auto& s) { o.pod(s); }, wall.shape);
    o.pod(wall.motion);
    o.pod(wall.offset);
    o.pod(wall.angle);
    o.pod(wall.rotation);
    o.pod(wall.force);
    o.pod(wall.torque);
    o.pod(wall.contacts);
  }
  const NeighbourData& nb = w.nb;
  o.vec(nb.row_start);
  o.vec(nb.pair_j);
  o.vec(nb.pair_hist);
  o.vec(nb.pair_active);
  o.vec(nb.pair_force);
  o.vec(nb.pair_torque_i);
  o.vec(nb.col_start);
  o.vec(nb.pair_col);
  o.vec(nb.col_load);
  o.vec(nb.pair_image);
  o.vec(nb.wall_start);
  o.vec(nb.wall_id);
  o.vec(nb.wall_hist);
  o.vec(nb.wall_active);
  o.vec(nb.wall_force);
  o.vec(nb.wall_point);
  o.vec(nb.wall_torque);
  o.vec(nb.wall_image);
  o.vec(nb.x_ref);
  o.vec(nb.wall_offset_ref);
  o.vec(nb.wall_angle_ref);
  o.pod(nb.skin);
  o.pod(nb.valid);
}

template <std::size_t I = 0>
void read_shape(Reader& r, std::uint32_t index, WallShape& shape) {
  if constexpr (I < std::variant_size_v<WallShape>) {
    if (index == I) {
      std::variant_alternative_t<I, WallShape> s;
      r.pod(s);
      shape = s;
      return;
    }
    read_shape<I + 1>(r, index, shape);
  } else {
    throw DemError("checkpoint: unknown wall shape index " + std::to_string(index));
  }
}

void read_world(Reader& r, World& w) {
  r.pod(w.time);
  r.pod(w.step_count);
  r.pod(w.dt);
  r.pod(w.gravity);
  r.pod(w.model);
  r.pod(w.neighbour);
  r.pod(w.fixed_particles);
  r.pod(w.periodic);
  Particles& P = w.particles;
  r.vec(P.x);
  r.vec(P.v);
  r.vec(P.w);
  r.vec(P.f);
  r.vec(P.t);
  r.vec(P.radius);
  r.vec(P.mass);
  r.vec(P.inv_mass);
  r.vec(P.inv_inertia);
  r.vec(P.id);
  std::uint64_t nw = 0;
  r.pod(nw);
  w.walls.resize(nw);
  for (Wall& wall : w.walls) {
    r.str(wall.name);
    std::uint32_t idx = 0;
    r.pod(idx);
    read_shape(r, idx, wall.shape);
    r.pod(wall.motion);
    r.pod(wall.offset);
    r.pod(wall.angle);
    r.pod(wall.rotation);
    r.pod(wall.force);
    r.pod(wall.torque);
    r.pod(wall.contacts);
  }
  NeighbourData& nb = w.nb;
  r.vec(nb.row_start);
  r.vec(nb.pair_j);
  r.vec(nb.pair_hist);
  r.vec(nb.pair_active);
  r.vec(nb.pair_force);
  r.vec(nb.pair_torque_i);
  r.vec(nb.col_start);
  r.vec(nb.pair_col);
  r.vec(nb.col_load);
  r.vec(nb.pair_image);
  r.vec(nb.wall_start);
  r.vec(nb.wall_id);
  r.vec(nb.wall_hist);
  r.vec(nb.wall_active);
  r.vec(nb.wall_force);
  r.vec(nb.wall_point);
  r.vec(nb.wall_torque);
  r.vec(nb.wall_image);
  r.vec(nb.x_ref);
  r.vec(nb.wall_offset_ref);
  r.vec(nb.wall_angle_ref);
  r.pod(nb.skin);
  r.pod(nb.valid);
}

}  // namespace

std::string checkpoint_bytes(const World& w, const std::string& user) {
  Sizer size;
  write_world(size, w);
  size.str(user);
  Writer file;
  const std::size_t header = sizeof(kMagic) + sizeof(kCheckpointVersion) + sizeof(std::uint64_t);
  file.out.reserve(header + size.size + sizeof(std::uint64_t));
  file.out.append(kMagic, sizeof(kMagic));
  file.pod(kCheckpointVersion);
  file.pod(static_cast<std::uint64_t>(size.size));
  write_world(file, w);
  file.str(user);
  if (file.out.size() != header + size.size) throw DemError("checkpoint: payload size mismatch");
  file.pod(fnv1a(file.out.data() + header, size.size));
  return std::move(file.out);
}

void save_checkpoint(const std::string& path, const World& w, const std::string& user) {
  try {
    common::write_file_atomic(path, checkpoint_bytes(w, user));
  } catch (const common::FileError& e) {
    throw DemError(e.what());  // the engine's one error type (dem/types.hpp)
  }
}

World load_checkpoint(const std::string& path, std::string* user) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw DemError("cannot open checkpoint " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string data = ss.str();
  const std::size_t head = sizeof(kMagic) + sizeof(std::uint32_t) + sizeof(std::uint64_t);
  if (data.size() < head + sizeof(std::uint64_t) || std::memcmp(data.data(), kMagic, sizeof(kMagic)) != 0)
    throw DemError("checkpoint " + path + ": not a ringshear checkpoint (bad magic or too short)");
  std::uint32_t version = 0;
  std::memcpy(&version, data.data() + sizeof(kMagic), sizeof(version));
  if (version != kCheckpointVersion)
    throw DemError("checkpoint " + path + ": format version " + std::to_string(version) +
                   ", this build reads " + std::to_string(kCheckpointVersion));
  std::uint64_t size = 0;
  std::memcpy(&size, data.data() + sizeof(kMagic) + sizeof(version), sizeof(size));
  if (data.size() != head + size + sizeof(std::uint64_t))
    throw DemError("checkpoint " + path + ": truncated (expected " + std::to_string(head + size + 8) +
                   " bytes, found " + std::to_string(data.size()) + ")");
  const std::string payload = data.substr(head, size);
  std::uint64_t sum = 0;
  std::memcpy(&sum, data.data() + head + size, sizeof(sum));
  if (sum != fnv1a(payload)) throw DemError("checkpoint " + path + ": checksum mismatch (file corrupted)");
  World w;
  Reader r{payload};
  read_world(r, w);
  std::string u;
  r.str(u);
  if (user) *user = std::move(u);
  return w;
}

}  // namespace dem
