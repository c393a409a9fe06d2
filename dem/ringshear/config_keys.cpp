// The cache keys of a case: hashes of the schema's fields by the phase that reads them
// (config_schema.hpp), over the views the deposit and the specimen see.
#include <cstdio>
#include <optional>
#include <string>

#include "dem/common/enum_names.hpp"
#include "dem/contact_params.hpp"
#include "dem/hash.hpp"
#include "dem/ringshear/config_schema.hpp"
#include "dem/ringshear/config_toml.hpp"

namespace dem::ringshear {

using namespace schema;

namespace {

// Bump when the preparation protocol changes, so that cached specimens of an older protocol are not
// reused.
const std::string kPreparationVersion = "prep-4\n";  // prep-4: dt for 12 contacts per ball

std::string hex_hash(const std::string& s) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(fnv1a(s)));
  return b;
}

}  // namespace

std::string config_hash(const RingShearConfig& c) {
  return hex_hash(kPreparationVersion + filtered_toml(c, [](Phase p) { return p != Phase::none; }));
}

std::string deposit_key(const RingShearConfig& case_config) {
  const RingShearConfig v = deposit_view(case_config);
  std::string text = filtered_toml(v, [](Phase p) { return p == Phase::deposit; });
  // a free fall with rolling resistance also reads the rolling model (a field of the specimen phase);
  // without it, the key is what it always was
  if (v.preparation.deposit_ball_ball_mu_r)
    text += "deposit_rolling_model = \"" +
            std::string(common::name_of(kRollingModelNames, v.contact.rolling)) + "\"\n";
  return hex_hash(kPreparationVersion + text);
}

std::string specimen_key(const RingShearConfig& case_config) {
  return hex_hash(kPreparationVersion + filtered_toml(preparation_view(case_config), [](Phase p) {
                    return p == Phase::deposit || p == Phase::specimen;
                  }));
}

RingShearConfig preparation_view(const RingShearConfig& c) {
  RingShearConfig v = c;
  auto take = [](std::optional<double>& from, double& to) {
    if (from) to = *from;
    from.reset();
  };
  take(v.preparation.ball_ball_mu, v.contact.ball_ball.mu);
  take(v.preparation.ball_ball_mu_r, v.contact.ball_ball.mu_r);
  take(v.preparation.ball_wall_mu, v.contact.ball_wall.mu);
  take(v.preparation.ball_wall_mu_r, v.contact.ball_wall.mu_r);
  // a deposit friction equal to the friction of the later phases says nothing: drop it, so that the
  // specimen key is that of the plain protocol
  auto& p = v.preparation;
  if (p.deposit_ball_ball_mu && *p.deposit_ball_ball_mu == v.contact.ball_ball.mu)
    p.deposit_ball_ball_mu.reset();
  if (p.deposit_ball_wall_mu && *p.deposit_ball_wall_mu == v.contact.ball_wall.mu)
    p.deposit_ball_wall_mu.reset();
  return v;
}

RingShearConfig deposit_view(const RingShearConfig& c) {
  RingShearConfig v = preparation_view(c);
  auto take = [](std::optional<double>& from, double& to) {
    if (from) to = *from;
    from.reset();
  };
  take(v.preparation.deposit_ball_ball_mu, v.contact.ball_ball.mu);
  take(v.preparation.deposit_ball_wall_mu, v.contact.ball_wall.mu);
  // kept set (it is the deposit key's only record of it): ensure_deposit reads it
  if (v.preparation.deposit_ball_ball_mu_r) v.contact.ball_ball.mu_r = *v.preparation.deposit_ball_ball_mu_r;
  return v;
}

}  // namespace dem::ringshear
