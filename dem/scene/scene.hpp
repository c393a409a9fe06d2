// Verification scenes as data: a TOML file describes particles (explicitly, as lattices or as random
// clouds), walls with rigid motions, contact parameters, gravity (and timed changes of it), the
// duration and what to record. `dem scene FILE.toml` runs one and the Catch2 tests run the same
// files. Format reference: tests/verification/README.md.
#pragma once

#include <string>
#include <vector>

#include "dem/world.hpp"

namespace dem::scene {

struct Event {
  double time = 0.0;  // [s]
  bool set_gravity = false;
  Vec3 gravity{0, 0, 0};
};

struct Measure {
  std::string name;    // printed as name=value
  std::string kind;    // "restitution"
  Index particle = 0;  // persistent id
  Index other = -1;    // persistent id of the partner, -1 = a wall (at rest)
  Vec3 axis{0, 0, 1};  // direction of the normal velocity
};

struct Scene {
  std::string file;
  std::string name;
  World world;
  double duration = 0.0;          // [s]
  std::int64_t record_every = 1;  // steps between recorded samples
  std::vector<Index> record;      // persistent ids to record (empty = all, up to 64)
  std::vector<Event> events;      // sorted by time
  std::vector<Measure> measures;
};

struct Sample {
  double time;
  std::vector<Vec3> x, v, w;  // per recorded particle
};

struct Result {
  std::vector<Index> recorded;  // persistent ids, column order
  std::vector<Sample> samples;
  std::vector<std::string> wall_names;
  std::vector<std::vector<Vec3>> wall_force;   // [sample][wall] force on the wall [N]
  std::vector<std::vector<Vec3>> wall_torque;  // [sample][wall] torque about its axis point [N m]
  double first_contact_time = -1.0;            // start of the first step with an active contact [s]
  double last_contact_time = -1.0;             // end of the last step with an active contact [s]
  double max_overlap = 0.0;                    // largest overlap of any contact over the run [m]
  std::int64_t steps = 0;
  StepStatus status = StepStatus::ok;
  std::vector<std::pair<std::string, double>> measured;  // measures, evaluated at the end
  World final_world;

  double contact_duration() const { return last_contact_time - first_contact_time; }
};

// Throws common::InputError (file, line, key) on bad input.
Scene load_scene(const std::string& path);
Result run_scene(Scene scene);
// trajectory.csv, walls.csv, summary.csv in dir (created).
void write_outputs(const Scene& scene, const Result& r, const std::string& dir);

}  // namespace dem::scene
