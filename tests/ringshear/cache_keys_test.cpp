// Cache-key completeness (dem/ringshear/config_toml.hpp): for every key of the schema (valid_keys(),
// so a key added later is covered without editing this test), a valid change of its value on the smoke
// case must change the case's config hash (except the two keys that cannot change results), and must
// change the specimen key and the deposit key exactly when the preparation depends on the key.
//
// What the preparation depends on is written out here from dem/ringshear/specimen.cpp, independently of
// the filters in config_toml.cpp: the deposit (cloud, free fall under gravity, no rolling resistance, at
// the deposit friction) reads the seed, the cell, the specimen, the contact law without rolling
// resistance, the numerics and the deposit's own settings; the specimen (platen, equilibration with
// rolling resistance, servo to sigma_n) reads all of that plus the rolling model and mu_r, every
// preparation and servo setting and the normal stress. The emod_* / kratio keys only act with
// stiffness_input = "deformability", but both keys include them (conservative: a key may only ever
// over-approximate what the preparation reads, never miss a key).
#include <catch2/catch.hpp>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "dem/common/toml_input.hpp"
#include "dem/ringshear/config_toml.hpp"

using namespace dem::ringshear;

namespace {

const std::string kBase = std::string(RINGSHEAR_SOURCE_DIR) + "/sweeps/smoke.toml";

bool in_section(const std::string& key, const std::string& section) {
  return key.rfind(section + ".", 0) == 0 && key.find('.', section.size() + 1) == std::string::npos;
}

bool deposit_depends_on(const std::string& k) {
  static const std::set<std::string> keys{
      "case.seed",
      "contact.dashpot_mode",
      "contact.stiffness_input",
      "contact.emod_ball_ball_Pa",
      "contact.emod_ball_wall_Pa",
      "contact.kratio",
      "preparation.deposit_local_damping",
      "preparation.deposit_ratio",
      "preparation.deposit_max_time_s",
      // the preparation friction (and the deposit's own) replace the case's friction in the free fall
      "preparation.ball_ball_mu",
      "preparation.ball_wall_mu",
      "preparation.deposit_ball_ball_mu",
      "preparation.deposit_ball_wall_mu",
      // rolling friction in the free fall (unset in the base: the paper's deposit has none)
      "preparation.deposit_ball_ball_mu_r",
  };
  if (keys.count(k)) return true;
  if (in_section(k, "cell") || in_section(k, "specimen")) return true;
  if (in_section(k, "contact.ball_ball") || in_section(k, "contact.ball_wall"))
    return k.substr(k.rfind('.') + 1) != "mu_r";  // the free fall has no rolling resistance
  if (in_section(k, "numerics")) return k != "numerics.max_overlap_ratio";  // a guard of the shear only
  return false;
}

bool specimen_depends_on(const std::string& k) {
  if (deposit_depends_on(k)) return true;
  if (k == "contact.rolling_model" || k == "loading.normal_stress_kPa") return true;
  if (in_section(k, "contact.ball_ball") || in_section(k, "contact.ball_wall")) return true;
  return in_section(k, "preparation") || in_section(k, "servo");
}

bool results_depend_on(const std::string& k) {
  return k != "case.name" && k != "output.progress_seconds";
}

// "section.key" -> value text, from the resolved config as TOML.
std::map<std::string, std::string> resolved_values(const RingShearConfig& c) {
  std::map<std::string, std::string> v;
  std::istringstream in(to_toml(c));
  std::string line, section;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (line[0] == '[') {
      section = line.substr(1, line.find(']') - 1);
      continue;
    }
    const auto eq = line.find(" = ");
    if (eq != std::string::npos) v[section + "." + line.substr(0, eq)] = line.substr(eq + 3);
  }
  return v;
}

// Candidate new values for a key with current value text `v` ("" when unset), in order of preference.
std::vector<std::string> candidates(const std::string& key, const std::string& v) {
  static const std::map<std::string, std::vector<std::string>> strings{
      {"case.name", {"\"other\""}},
      {"contact.rolling_model", {"\"constant_torque\"", "\"none\""}},
      {"contact.dashpot_mode", {"\"no_tension\"", "\"slip\""}},
      {"contact.stiffness_input", {"\"deformability\""}},
  };
  if (auto it = strings.find(key); it != strings.end()) return it->second;
  if (v.empty()) return {"0.3", "0.1"};  // an unset optional number (preparation friction)
  if (v.front() == '[') return {"[0.01, 0.05]", "[0.02]"};
  if (v == "true" || v == "false") return {v == "true" ? "false" : "true"};
  if (v.find_first_of(".eE") == std::string::npos) {  // integer
    const long long i = std::stoll(v);
    return {std::to_string(i + 1), std::to_string(i - 1)};
  }
  const double x = std::stod(v);
  if (x == 0.0) return {"1e-7", "0.01", "0.1"};
  return {toml_number(x * 1.05), toml_number(x * 0.95), toml_number(x * 0.5)};
}

}  // namespace

TEST_CASE(
    "every config key moves the config hash, and the specimen / deposit keys exactly when the "
    "preparation depends on it",
    "[ringshear][cache]") {
  const RingShearConfig base = read_config(kBase);
  const std::string h0 = config_hash(base), s0 = specimen_key(base), d0 = deposit_key(base);
  const auto values = resolved_values(base);
  const auto keys = valid_keys();
  REQUIRE(keys.size() > 60);
  int checked = 0, specimen_keys = 0, deposit_keys = 0;
  for (const std::string& key : keys) {
    INFO("key " << key);
    const auto it = values.find(key);
    const std::string current = it == values.end() ? "" : it->second;
    std::optional<RingShearConfig> changed;
    std::string used, last_error;
    for (const std::string& v : candidates(key, current)) {
      try {
        changed = read_config(kBase, {{key, v}});
        used = v;
        break;
      } catch (const common::InputError& e) {
        last_error = e.what();
      }
    }
    INFO("from " << (current.empty() ? "(unset)" : current) << " to " << used << " " << last_error);
    REQUIRE(changed);  // every key must have a valid change, or it is not covered
    CHECK((config_hash(*changed) != h0) == results_depend_on(key));
    CHECK((specimen_key(*changed) != s0) == specimen_depends_on(key));
    CHECK((deposit_key(*changed) != d0) == deposit_depends_on(key));
    ++checked;
    specimen_keys += specimen_depends_on(key);
    deposit_keys += deposit_depends_on(key);
  }
  CHECK(checked == static_cast<int>(keys.size()));
  // the classification is not vacuous: some keys in each class, some out of both
  CHECK(deposit_keys > 10);
  CHECK(specimen_keys > deposit_keys);
  CHECK(checked > specimen_keys);
}

TEST_CASE("a free fall with rolling resistance also reads the rolling model and its mu_r",
          "[ringshear][cache]") {
  const RingShearConfig plain = read_config(kBase);
  const RingShearConfig rr = read_config(kBase, {{"preparation.deposit_ball_ball_mu_r", "0.35"}});
  // without it, the deposit reads neither
  CHECK(deposit_key(read_config(kBase, {{"contact.rolling_model", "\"none\""}})) == deposit_key(plain));
  CHECK(deposit_key(read_config(kBase, {{"contact.ball_ball.mu_r", "0.2"}})) == deposit_key(plain));
  // with it, it reads the rolling model (a field of the specimen phase) but not the case's own mu_r
  CHECK(deposit_key(rr) != deposit_key(plain));
  CHECK(deposit_key(read_config(kBase, {{"preparation.deposit_ball_ball_mu_r", "0.35"},
                                        {"contact.rolling_model", "\"none\""}})) != deposit_key(rr));
  CHECK(deposit_key(read_config(kBase, {{"preparation.deposit_ball_ball_mu_r", "0.35"},
                                        {"contact.ball_ball.mu_r", "0.2"}})) == deposit_key(rr));
  // and the deposit runs at its value
  CHECK(deposit_view(rr).contact.ball_ball.mu_r == 0.35);
  CHECK(deposit_view(plain).contact.ball_ball.mu_r == plain.contact.ball_ball.mu_r);
}
