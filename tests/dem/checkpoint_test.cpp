// Checkpoints (dem/checkpoint.hpp): N steps + save + load + M steps is bitwise identical to N + M steps
// uninterrupted, including Verlet-list rebuilds after the load; the user blob round-trips; damaged files
// throw dem::DemError with a message naming the problem; saves are atomic (temp file + rename).
//
// Scene: tests/verification/cloud_poly_overlap.toml (150 polydisperse overlapping balls, random
// velocities and spins, gravity, rolling resistance, a translating lid and a rotating paddle): contact
// histories on every kind of contact and a rebuild every few steps.
#include "dem/checkpoint.hpp"

#include <omp.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "dem/scene/scene.hpp"
#include "dem/world.hpp"

namespace fs = std::filesystem;

namespace {

std::string scene_path(const std::string& name) {
  return std::string(RINGSHEAR_SOURCE_DIR) + "/tests/verification/" + name;
}

// A fresh directory under the system temp dir, removed at the end of the test case.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& tag) {
    path = fs::temp_directory_path() / ("ringshear_" + tag + "_" + std::to_string(::getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string file(const std::string& name) const { return (path / name).string(); }
};

struct ThreadCount {
  int old;
  explicit ThreadCount(int n) : old(omp_get_max_threads()) { omp_set_num_threads(n); }
  ~ThreadCount() { omp_set_num_threads(old); }
  ThreadCount(const ThreadCount&) = delete;
  ThreadCount& operator=(const ThreadCount&) = delete;
};

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}
void write_bytes(const std::string& path, const std::string& data) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(data.data(), static_cast<std::streamsize>(data.size()));
}

// Message of the dem::DemError thrown by load_checkpoint, or "" (and a failed check) if none.
std::string load_error(const std::string& path) {
  try {
    (void)dem::load_checkpoint(path);
  } catch (const dem::DemError& e) {
    return e.what();
  } catch (const std::exception& e) {
    FAIL_CHECK("load_checkpoint threw a non-DemError: " << e.what());
    return "";
  }
  FAIL_CHECK("load_checkpoint of a damaged file did not throw");
  return "";
}

int count_bitwise_differences(const std::vector<dem::Vec3>& a, const std::vector<dem::Vec3>& b) {
  if (a.size() != b.size()) return -1;
  int d = 0;
  for (std::size_t k = 0; k < a.size(); ++k)
    d += !(a[k].x() == b[k].x() && a[k].y() == b[k].y() && a[k].z() == b[k].z());
  return d;
}

}  // namespace

TEST_CASE("N steps + save + load + M steps is bitwise identical to N + M steps", "[dem][checkpoint]") {
  const ThreadCount one(1);
  const TempDir dir("ckpt_restart");
  const std::string ck = dir.file("state.ckpt");
  const std::int64_t N = 120, M = 150;

  dem::World ref = dem::scene::load_scene(scene_path("cloud_poly_overlap.toml")).world;
  REQUIRE(dem::run_steps(ref, N + M) == dem::StepStatus::ok);

  dem::World a = dem::scene::load_scene(scene_path("cloud_poly_overlap.toml")).world;
  REQUIRE(dem::run_steps(a, N) == dem::StepStatus::ok);
  // histories of every kind are live at the save point
  REQUIRE(dem::active_pair_contacts(a) > 50);
  REQUIRE(dem::active_wall_contacts(a) > 10);
  int shear_histories = 0, rolling_histories = 0;
  for (std::size_t p = 0; p < a.nb.pair_hist.size(); ++p) {
    shear_histories += a.nb.pair_active[p] && a.nb.pair_hist[p].fs.norm() > 0.0;
    rolling_histories += a.nb.pair_active[p] && a.nb.pair_hist[p].mr.norm() > 0.0;
  }
  REQUIRE(shear_histories > 10);
  REQUIRE(rolling_histories > 10);
  REQUIRE(a.walls.back().angle != 0.0);  // the paddle has turned

  std::string blob("servo state\0\x01\xff", 15);
  for (int k = 0; k < 1000; ++k) blob.push_back(static_cast<char>(k * 37));
  dem::save_checkpoint(ck, a, blob);
  std::string blob_back;
  dem::World b = dem::load_checkpoint(ck, &blob_back);
  CHECK(blob_back == blob);
  CHECK(dem::state_hash(b) == dem::state_hash(a));
  CHECK(b.step_count == N);
  CHECK(b.time == a.time);
  CHECK(b.walls.size() == a.walls.size());
  CHECK(b.profile.rebuilds == 0);  // the profile is not part of the state

  REQUIRE(dem::run_steps(b, M) == dem::StepStatus::ok);
  REQUIRE(dem::run_steps(a, M) == dem::StepStatus::ok);
  WARN("rebuilds after the load: " << b.profile.rebuilds << " in " << M << " steps; hash " << std::hex
                                   << dem::state_hash(b) << " vs uninterrupted " << dem::state_hash(ref));
  CHECK(b.profile.rebuilds >= 5);  // the restored lists were used, then rebuilt several times
  CHECK(dem::state_hash(b) == dem::state_hash(ref));
  CHECK(dem::state_hash(a) == dem::state_hash(ref));
  CHECK(b.particles.id == ref.particles.id);
  CHECK(count_bitwise_differences(b.particles.x, ref.particles.x) == 0);
  CHECK(count_bitwise_differences(b.particles.v, ref.particles.v) == 0);
  CHECK(count_bitwise_differences(b.particles.w, ref.particles.w) == 0);
  CHECK(b.time == ref.time);
  CHECK(b.step_count == N + M);
  for (std::size_t k = 0; k < ref.walls.size(); ++k) {
    CHECK(b.walls[k].angle == ref.walls[k].angle);
    CHECK(count_bitwise_differences({b.walls[k].offset, b.walls[k].force},
                                    {ref.walls[k].offset, ref.walls[k].force}) == 0);
  }
}

TEST_CASE("checkpoint user blob: empty and binary blobs round-trip", "[dem][checkpoint]") {
  const TempDir dir("ckpt_blob");
  dem::World w;
  w.particles.add_sphere({0, 0, 0}, 1e-3, 2600, {1, 2, 3});
  w.dt = 1e-6;
  const std::string ck = dir.file("w.ckpt");
  dem::save_checkpoint(ck, w);
  std::string u = "not empty";
  dem::World back = dem::load_checkpoint(ck, &u);
  CHECK(u.empty());
  CHECK(back.particles.v[0] == dem::Vec3(1, 2, 3));
  CHECK(back.dt == 1e-6);
  const std::string big(1 << 16, '\0');
  dem::save_checkpoint(ck, w, big);
  (void)dem::load_checkpoint(ck, &u);
  CHECK(u == big);
  (void)dem::load_checkpoint(ck);  // the blob may be ignored
}

TEST_CASE("damaged checkpoints throw DemError naming the problem", "[dem][checkpoint]") {
  const ThreadCount one(1);
  const TempDir dir("ckpt_damaged");
  dem::World w = dem::scene::load_scene(scene_path("cloud_mono_box.toml")).world;
  REQUIRE(dem::run_steps(w, 5) == dem::StepStatus::ok);
  const std::string good = dir.file("good.ckpt");
  dem::save_checkpoint(good, w, "user");
  const std::string data = read_bytes(good);
  REQUIRE(data.size() > 1000);
  REQUIRE(data.substr(0, 8) == "RSHRCKPT");

  SECTION("truncated file") {
    const std::string p = dir.file("truncated.ckpt");
    write_bytes(p, data.substr(0, data.size() - 100));
    const std::string msg = load_error(p);
    INFO(msg);
    CHECK(msg.find("truncated") != std::string::npos);
    CHECK(msg.find(p) != std::string::npos);
  }
  SECTION("file cut inside the header") {
    const std::string p = dir.file("short.ckpt");
    write_bytes(p, data.substr(0, 6));
    const std::string msg = load_error(p);
    INFO(msg);
    CHECK(msg.find("too short") != std::string::npos);
  }
  SECTION("empty file") {
    const std::string p = dir.file("empty.ckpt");
    write_bytes(p, "");
    const std::string msg = load_error(p);
    INFO(msg);
    CHECK(msg.find(p) != std::string::npos);
  }
  SECTION("one flipped byte in the payload") {
    for (const std::size_t at : {std::size_t{30}, data.size() / 2, data.size() - 9}) {
      std::string bad = data;
      bad[at] = static_cast<char>(bad[at] ^ 0x10);
      const std::string p = dir.file("flipped.ckpt");
      write_bytes(p, bad);
      const std::string msg = load_error(p);
      INFO("byte " << at << ": " << msg);
      CHECK(msg.find("checksum mismatch") != std::string::npos);
      CHECK(msg.find(p) != std::string::npos);
    }
  }
  SECTION("wrong magic") {
    std::string bad = data;
    bad[0] = 'X';
    const std::string p = dir.file("magic.ckpt");
    write_bytes(p, bad);
    const std::string msg = load_error(p);
    INFO(msg);
    CHECK(msg.find("bad magic") != std::string::npos);
    CHECK(msg.find(p) != std::string::npos);
  }
  SECTION("wrong format version") {
    std::string bad = data;
    bad[8] = static_cast<char>(dem::kCheckpointVersion + 7);
    const std::string p = dir.file("version.ckpt");
    write_bytes(p, bad);
    const std::string msg = load_error(p);
    INFO(msg);
    CHECK(msg.find("format version " + std::to_string(dem::kCheckpointVersion + 7)) != std::string::npos);
  }
  SECTION("missing file") {
    const std::string p = dir.file("does_not_exist.ckpt");
    const std::string msg = load_error(p);
    INFO(msg);
    CHECK(msg.find("cannot open") != std::string::npos);
    CHECK(msg.find(p) != std::string::npos);
  }
  // the undamaged file still loads
  CHECK(dem::state_hash(dem::load_checkpoint(good)) == dem::state_hash(w));
}

TEST_CASE("checkpoint saves are atomic: no temp file left, old file replaced whole", "[dem][checkpoint]") {
  const ThreadCount one(1);
  const TempDir dir("ckpt_atomic");
  dem::World w = dem::scene::load_scene(scene_path("cloud_mono_box.toml")).world;
  const std::string ck = dir.file("run.ckpt");
  for (int k = 0; k < 3; ++k) {
    REQUIRE(dem::run_steps(w, 4) == dem::StepStatus::ok);
    dem::save_checkpoint(ck, w, "save " + std::to_string(k));
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir.path)) names.push_back(e.path().filename().string());
    INFO("directory holds: " << names.size() << " entries");
    REQUIRE(names.size() == 1);
    CHECK(names[0] == "run.ckpt");
    std::string u;
    const dem::World back = dem::load_checkpoint(ck, &u);
    CHECK(u == "save " + std::to_string(k));
    CHECK(back.step_count == 4 * (k + 1));
    CHECK(dem::state_hash(back) == dem::state_hash(w));
  }
  // a save that cannot be written throws and leaves nothing behind
  const std::string bad = (dir.path / "no_such_dir" / "x.ckpt").string();
  CHECK_THROWS_AS(dem::save_checkpoint(bad, w), dem::DemError);
  CHECK(!fs::exists(dir.path / "no_such_dir"));
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path)) ++entries;
  CHECK(entries == 1);
}
