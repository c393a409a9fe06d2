// Bad scene input (dem/scene/scene.hpp, dem/common/toml_input.hpp): every error is a
// common::InputError whose message is "file:line: key: what" and names the full key; unknown keys
// come with the closest valid key. The small bad files are written to a temp dir.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

#include "dem/common/toml_input.hpp"
#include "dem/scene/scene.hpp"

namespace fs = std::filesystem;

namespace {

// P0 ball above a floor; every variant below edits one line of it.
const std::string kGood = R"([scene]
duration_s = 1.0e-3
gravity_m_per_s2 = [0.0, 0.0, -9.81]

[contact]
rolling = "none"

[contact.ball_ball]
kn_N_per_m = 6.3e4
ks_N_per_m = 6.0e4
mu = 0.5

[contact.ball_wall]
kn_N_per_m = 6.3e4
ks_N_per_m = 6.0e4
mu = 0.5

[[particle]]
position_m = [0.0, 0.0, 0.0015]
radius_m = 1.5e-3
velocity_m_per_s = [0.0, 0.0, -0.1]

[[wall]]
name = "floor"
type = "plane"
)";

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("ringshear_scene_input_" + std::to_string(::getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

std::string write_scene(const TempDir& dir, const std::string& name, const std::string& content) {
  const std::string p = (dir.path / name).string();
  std::ofstream(p) << content;
  return p;
}

// `content` with the first occurrence of `from` replaced by `to` (which must exist).
std::string edit(const std::string& content, const std::string& from, const std::string& to) {
  const auto at = content.find(from);
  REQUIRE(at != std::string::npos);
  return content.substr(0, at) + to + content.substr(at + from.size());
}

// 1-based line of the first occurrence of s.
int line_of(const std::string& content, const std::string& s) {
  const auto at = content.find(s);
  REQUIRE(at != std::string::npos);
  return 1 + static_cast<int>(std::count(content.begin(), content.begin() + static_cast<long>(at), '\n'));
}

struct Caught {
  std::string what, file, key;
  int line = -1;
};

std::optional<Caught> load_error(const std::string& path) {
  try {
    (void)dem::scene::load_scene(path);
  } catch (const common::InputError& e) {
    return Caught{e.what(), e.file, e.key, e.line};
  } catch (const std::exception& e) {
    FAIL_CHECK("load_scene threw something else than InputError: " << e.what());
    return std::nullopt;
  }
  FAIL_CHECK("load_scene accepted a bad file");
  return std::nullopt;
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

}  // namespace

TEST_CASE("the unedited scene loads", "[dem][scene][input]") {
  const TempDir dir;
  const dem::scene::Scene s = dem::scene::load_scene(write_scene(dir, "good.toml", kGood));
  CHECK(s.world.particles.size() == 1);
  CHECK(s.world.walls.size() == 1);
  CHECK(s.duration == 1e-3);
  CHECK(s.world.model.ball_ball.kn == 6.3e4);
}

TEST_CASE("unknown key: file, line, full key and the closest valid key", "[dem][scene][input]") {
  const TempDir dir;
  SECTION("misspelt optional key in [[particle]]") {
    const std::string text = edit(kGood, "velocity_m_per_s", "velocty_m_per_s");
    const std::string p = write_scene(dir, "typo_velocity.toml", text);
    const auto e = load_error(p);
    REQUIRE(e);
    INFO(e->what);
    CHECK(e->line == line_of(text, "velocty_m_per_s"));
    CHECK(e->key == "particle[0].velocty_m_per_s");
    CHECK(contains(e->what, p + ":" + std::to_string(e->line) + ": particle[0].velocty_m_per_s"));
    CHECK(contains(e->what, "unknown key"));
    CHECK(contains(e->what, "particle[0].velocity_m_per_s"));
  }
  SECTION("raduis_m for radius_m (a required key)") {
    // The user typed raduis_m; the message must name that key and its line and suggest radius_m,
    // not only report radius_m as missing at the line of the table header.
    const std::string text = edit(kGood, "radius_m", "raduis_m");
    const std::string p = write_scene(dir, "typo_radius.toml", text);
    const auto e = load_error(p);
    REQUIRE(e);
    INFO(e->what);
    const std::string line = std::to_string(line_of(text, "raduis_m"));
    CHECK(line == "20");
    CHECK(contains(e->what, p));
    CHECK((contains(e->what, ":" + line + ":") || contains(e->what, "line " + line)));
    CHECK(contains(e->what, "particle[0].raduis_m"));
    CHECK(contains(e->what, "radius_m"));
  }
  SECTION("misspelt key in [scene]") {
    const std::string text = edit(kGood, "gravity_m_per_s2", "gravity_m_per_s");
    const auto e = load_error(write_scene(dir, "typo_gravity.toml", text));
    REQUIRE(e);
    INFO(e->what);
    CHECK(e->line == 3);
    CHECK(e->key == "scene.gravity_m_per_s");
    CHECK(contains(e->what, "scene.gravity_m_per_s2"));
  }
  SECTION("misspelt key in a nested table") {
    const std::string text =
        edit(kGood, "mu = 0.5\n\n[contact.ball_wall]", "muu = 0.5\n\n[contact.ball_wall]");
    const auto e = load_error(write_scene(dir, "typo_mu.toml", text));
    REQUIRE(e);
    INFO(e->what);
    CHECK(e->line == line_of(text, "muu"));
    CHECK(e->key == "contact.ball_ball.muu");
    CHECK(contains(e->what, "did you mean 'contact.ball_ball.mu"));
  }
  SECTION("misspelt array of tables [[partcle]]") {
    const std::string text = kGood + "\n[[partcle]]\nradius_m = 1.0e-3\n";
    const auto e = load_error(write_scene(dir, "typo_table.toml", text));
    REQUIRE(e);
    INFO(e->what);
    CHECK(e->key == "partcle");
    CHECK(e->line == line_of(text, "[[partcle]]"));
    CHECK(contains(e->what, "'particle'"));
  }
}

TEST_CASE("wrong value types", "[dem][scene][input]") {
  const TempDir dir;
  struct Case {
    std::string from, to, key, what;
  };
  const Case cases[] = {
      {"radius_m = 1.5e-3", "radius_m = \"1.5e-3\"", "particle[0].radius_m", "expected a number"},
      {"position_m = [0.0, 0.0, 0.0015]", "position_m = [0.0, 0.0]", "particle[0].position_m",
       "array of 3 numbers"},
      {"position_m = [0.0, 0.0, 0.0015]", "position_m = [0.0, \"a\", 0.0015]", "particle[0].position_m",
       "array of 3 numbers"},
      {"rolling = \"none\"", "rolling = 0", "contact.rolling", "expected a string"},
      {"duration_s = 1.0e-3", "duration_s = 1.0e-3\nfixed_particles = 1", "scene.fixed_particles",
       "expected true or false"},
      {"duration_s = 1.0e-3", "duration_s = 1.0e-3\nrecord = [0, 0.5]", "scene.record", "array of integers"},
      {"duration_s = 1.0e-3", "duration_s = 1.0e-3\nrecord_every = 2.5", "scene.record_every",
       "expected an integer"},
      {"[contact.ball_ball]\n", "[contact.ball_ball]\nbeta_n = nan\n", "contact.ball_ball.beta_n", "finite"},
  };
  int k = 0;
  for (const Case& c : cases) {
    const std::string text = edit(kGood, c.from, c.to);
    const std::string p = write_scene(dir, "type_" + std::to_string(k++) + ".toml", text);
    const auto e = load_error(p);
    REQUIRE(e);
    INFO(e->what);
    CHECK(e->key == c.key);
    CHECK(contains(e->what, c.what));
    CHECK(contains(e->what, p + ":"));
    CHECK(e->line > 0);
  }
}

TEST_CASE("out-of-range values: negative stiffness, friction, radius", "[dem][scene][input]") {
  const TempDir dir;
  struct Case {
    std::string from, to, key, what;
  };
  const Case cases[] = {
      {"kn_N_per_m = 6.3e4", "kn_N_per_m = -6.3e4", "contact.ball_ball.kn_N_per_m", "must be > 0"},
      {"ks_N_per_m = 6.0e4", "ks_N_per_m = -1.0", "contact.ball_ball.ks_N_per_m", "must be >= 0"},
      {"mu = 0.5\n\n[[particle]]", "mu = -0.1\n\n[[particle]]", "contact.ball_wall.mu", "must be >= 0"},
      {"radius_m = 1.5e-3", "radius_m = -1.5e-3", "particle[0].radius_m", "must be > 0"},
      {"duration_s = 1.0e-3", "duration_s = 0.0", "scene.duration_s", "must be > 0"},
  };
  int k = 0;
  for (const Case& c : cases) {
    const std::string text = edit(kGood, c.from, c.to);
    const std::string p = write_scene(dir, "range_" + std::to_string(k++) + ".toml", text);
    const auto e = load_error(p);
    REQUIRE(e);
    INFO(e->what);
    CHECK(e->key == c.key);
    CHECK(contains(e->what, c.what));
    CHECK(e->line == line_of(text, c.to.substr(0, c.to.find('\n'))));
  }
}

TEST_CASE("a dt above the stability limit is rejected, one below accepted", "[dem][scene][input]") {
  // P0 ball-wall: sqrt(m / kn) = 2.4154e-5 s; the scene accepts dt up to half of it, 1.2077e-5 s.
  const TempDir dir;
  const double m = 2600 * 4.0 / 3.0 * dem::kPi * 1.5e-3 * 1.5e-3 * 1.5e-3;
  const double limit = 0.5 * std::sqrt(m / 6.3e4);
  CHECK(limit == Approx(1.2077e-5).epsilon(1e-4));
  {
    const std::string text = edit(kGood, "duration_s = 1.0e-3", "duration_s = 1.0e-3\ndt_s = 2.0e-5");
    const std::string p = write_scene(dir, "dt_big.toml", text);
    const auto e = load_error(p);
    REQUIRE(e);
    INFO(e->what);
    CHECK(e->key == "scene.dt_s");
    CHECK(contains(e->what, p));
    CHECK(contains(e->what, "stability limit"));
  }
  {
    const std::string text = edit(kGood, "duration_s = 1.0e-3", "duration_s = 1.0e-3\ndt_s = 1.2e-5");
    const dem::scene::Scene s = dem::scene::load_scene(write_scene(dir, "dt_ok.toml", text));
    CHECK(s.world.dt == 1.2e-5);
  }
  {
    const std::string text = edit(kGood, "duration_s = 1.0e-3", "duration_s = 1.0e-3\ndt_s = -1.0e-6");
    const auto e = load_error(write_scene(dir, "dt_negative.toml", text));
    REQUIRE(e);
    CHECK(e->key == "scene.dt_s");
  }
}

TEST_CASE("missing required keys and tables", "[dem][scene][input]") {
  const TempDir dir;
  struct Case {
    std::string from, to, key, what;
  };
  const Case cases[] = {
      {"duration_s = 1.0e-3\n", "", "scene.duration_s", "missing"},
      {"radius_m = 1.5e-3\n", "", "particle[0].radius_m", "missing"},
      {"kn_N_per_m = 6.3e4\n", "", "contact.ball_ball.kn_N_per_m", "missing"},
      {"[scene]\nduration_s = 1.0e-3\ngravity_m_per_s2 = [0.0, 0.0, -9.81]\n", "", "scene",
       "missing [scene]"},
  };
  int k = 0;
  for (const Case& c : cases) {
    const std::string text = edit(kGood, c.from, c.to);
    const std::string p = write_scene(dir, "missing_" + std::to_string(k++) + ".toml", text);
    const auto e = load_error(p);
    REQUIRE(e);
    INFO(e->what);
    CHECK(e->key == c.key);
    CHECK(contains(e->what, c.what));
    CHECK(contains(e->what, p));
  }
  SECTION("no [contact] table at all") {
    const auto from = kGood.find("[contact]"), to = kGood.find("[[particle]]");
    const std::string text = kGood.substr(0, from) + kGood.substr(to);
    const auto e = load_error(write_scene(dir, "no_contact.toml", text));
    REQUIRE(e);
    INFO(e->what);
    CHECK(e->key == "contact");
    CHECK(contains(e->what, "missing [contact]"));
  }
  SECTION("a wall without type") {
    const std::string text = edit(kGood, "type = \"plane\"\n", "");
    const auto e = load_error(write_scene(dir, "wall_type.toml", text));
    REQUIRE(e);
    INFO(e->what);
    CHECK(e->key == "wall[0].type");
  }
  SECTION("no particles at all") {
    const std::string text = edit(kGood,
                                  "[[particle]]\nposition_m = [0.0, 0.0, 0.0015]\nradius_m = 1.5e-3\n"
                                  "velocity_m_per_s = [0.0, 0.0, -0.1]\n",
                                  "");
    const auto e = load_error(write_scene(dir, "no_particles.toml", text));
    REQUIRE(e);
    CHECK(contains(e->what, "no particles"));
  }
  SECTION("TOML syntax error carries the line") {
    const std::string text = edit(kGood, "mu = 0.5", "mu = = 0.5");
    const auto e = load_error(write_scene(dir, "syntax.toml", text));
    REQUIRE(e);
    INFO(e->what);
    CHECK(e->line == line_of(text, "mu = = 0.5"));
    CHECK(contains(e->what, "syntax"));
  }
}
